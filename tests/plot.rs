//! Tests of the headless PNG and SVG plotting module.

use std::fs;
use std::path::PathBuf;

use soilbag::plot::svg_beside;
use soilbag::plot::{
    render_multi_rgb, save_multi_png, viridis, Colour, LegendPosition, LinePlot, PlotError, SegmentPlot, Series,
    SeriesStyle, ValueSegment,
};

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

/// A fresh, empty directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("soilbag-plot-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn curve(k: f64) -> Vec<(f64, f64)> {
    (0..40)
        .map(|i| {
            let x = i as f64 * 0.15;
            (x, k * (1.0 - (-x).exp()))
        })
        .collect()
}

fn sample(title: &str) -> LinePlot {
    LinePlot::new(title, "axial strain (%)", "deviator stress (kPa)")
        .line("50 kPa", curve(100.0))
        .line_markers("100 kPa", curve(180.0))
        .markers("200 kPa", curve(300.0))
        .dashed("theory", curve(320.0))
}

/// Checks the signature and IHDR of a PNG file and returns its bytes.
fn assert_png(path: &PathBuf, width: u32, height: u32) -> Vec<u8> {
    assert!(path.exists(), "{} was not written", path.display());
    let bytes = fs::read(path).unwrap();
    assert_eq!(bytes[..8], PNG_SIGNATURE, "not a PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), (width, height));
    assert!(bytes.len() > 2_000, "PNG implausibly small: {} bytes", bytes.len());
    assert!(bytes.len() < (width * height * 3) as usize + 10_000, "PNG implausibly large: {} bytes", bytes.len());
    assert_eq!(&bytes[bytes.len() - 8..bytes.len() - 4], b"IEND");
    bytes
}

#[test]
fn line_plot_writes_valid_png() {
    let dir = temp_dir("line");
    let path = dir.join("line.png");
    sample("Biaxial compression").save_png(&path, 800, 600).unwrap();
    assert_png(&path, 800, 600);
}

#[test]
fn title_text_is_rendered() {
    let dir = temp_dir("title");
    let (a, b) = (dir.join("with.png"), dir.join("without.png"));
    sample("Biaxial compression").save_png(&a, 640, 480).unwrap();
    sample("").save_png(&b, 640, 480).unwrap();
    let (a, b) = (assert_png(&a, 640, 480), assert_png(&b, 640, 480));
    assert_ne!(a, b, "title made no difference to the image");

    // The title's black glyphs appear in the top centre of the image; the
    // grid there is light grey and no sample series is black.
    let with = sample("Biaxial compression").render_rgb(640, 480).unwrap();
    let without = sample("").render_rgb(640, 480).unwrap();
    let (w, h) = (dark_pixels(&with, 640, 200..440, 0..30), dark_pixels(&without, 640, 200..440, 0..30));
    assert!(w > 100 && h < 10, "dark pixels with title {w}, without {h}");
}

/// Near-black pixels of an RGB buffer `width` wide within the given columns and rows.
fn dark_pixels(rgb: &[u8], width: usize, cols: std::ops::Range<usize>, rows: std::ops::Range<usize>) -> usize {
    rows.flat_map(|y| cols.clone().map(move |x| 3 * (y * width + x)))
        .filter(|&i| rgb[i] < 100 && rgb[i + 1] < 100 && rgb[i + 2] < 100)
        .count()
}

#[test]
fn legend_labels_are_rendered() {
    let labelled = sample("t").render_rgb(640, 480).unwrap();
    let hidden = sample("t").legend(LegendPosition::Hidden).render_rgb(640, 480).unwrap();
    assert_ne!(labelled, hidden);
}

#[test]
fn output_is_deterministic() {
    let dir = temp_dir("determinism");
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    sample("Same").save_png(&a, 500, 400).unwrap();
    sample("Same").save_png(&b, 500, 400).unwrap();
    assert_eq!(fs::read(a).unwrap(), fs::read(b).unwrap());
}

#[test]
fn empty_series_is_an_error_not_a_panic() {
    let dir = temp_dir("empty");
    let path = dir.join("empty.png");
    let plot = LinePlot::new("Empty", "x", "y").line("nothing", Vec::new());
    let err = plot.save_png(&path, 400, 300).unwrap_err();
    assert!(matches!(err, PlotError::Empty(_)), "{err:?}");
    assert!(err.to_string().contains("nothing"), "{err}");
    assert!(!path.exists(), "a failed plot must not leave a file");

    let none = LinePlot::new("None", "x", "y");
    assert!(matches!(none.save_png(&path, 400, 300), Err(PlotError::Empty(_))));
    assert!(matches!(save_multi_png(&[], 2, &path, 400, 300), Err(PlotError::Empty(_))));
}

#[test]
fn non_finite_points_are_rejected() {
    let plot = LinePlot::new("NaN", "x", "y").line("bad", vec![(0.0, 1.0), (1.0, f64::NAN)]);
    let err = plot.render_rgb(400, 300).unwrap_err();
    assert!(matches!(err, PlotError::NonFinite(_)), "{err:?}");
    let plot = LinePlot::new("inf", "x", "y").markers("bad", vec![(f64::INFINITY, 1.0)]);
    assert!(matches!(plot.render_rgb(400, 300), Err(PlotError::NonFinite(_))));
}

#[test]
fn bad_arguments_are_rejected() {
    let dir = temp_dir("bad-args");
    let plot = sample("t");
    assert!(matches!(plot.clone().x_range(2.0, 1.0).render_rgb(400, 300), Err(PlotError::InvalidInput(_))));
    assert!(matches!(plot.clone().y_range(0.0, f64::NAN).render_rgb(400, 300), Err(PlotError::NonFinite(_))));
    assert!(matches!(plot.render_rgb(0, 300), Err(PlotError::InvalidInput(_))));
    assert!(matches!(plot.render_rgb(70, 70), Err(PlotError::InvalidInput(_))));
    assert!(matches!(plot.save_png(dir.join("plot.jpg"), 400, 300), Err(PlotError::InvalidInput(_))));
    assert!(matches!(
        save_multi_png(std::slice::from_ref(&plot), 0, dir.join("p.png"), 400, 300),
        Err(PlotError::InvalidInput(_))
    ));
}

#[test]
fn unwritable_path_names_the_path() {
    let dir = temp_dir("unwritable");
    let path = dir.join("no-such-dir").join("plot.png");
    let err = sample("t").save_png(&path, 400, 300).unwrap_err();
    assert!(matches!(err, PlotError::Draw { .. }), "{err:?}");
    assert!(err.to_string().contains("no-such-dir"), "{err}");
}

#[test]
fn single_point_and_constant_series_plot() {
    let dir = temp_dir("single");
    let path = dir.join("single.png");
    LinePlot::new("One point", "x", "y").line("p", vec![(1.0, 2.0)]).save_png(&path, 400, 300).unwrap();
    assert_png(&path, 400, 300);
    let flat = LinePlot::new("Flat", "x", "y").line("zero", vec![(0.0, 0.0), (0.0, 0.0)]);
    flat.render_rgb(400, 300).unwrap();
}

#[test]
fn explicit_ranges_and_small_images_do_not_panic() {
    let plot = sample("Zoom")
        .series(Series::new("red", curve(50.0), SeriesStyle::LineMarkers).colour(Colour::Rgb(200, 0, 0)))
        .x_range(1.0, 3.0)
        .y_range(50.0, 200.0);
    plot.render_rgb(800, 600).unwrap();
    for (w, h) in [(120, 100), (200, 150), (3000, 200)] {
        plot.render_rgb(w, h).unwrap();
    }
}

#[test]
fn automatic_ranges_include_zero_and_data() {
    let ((x0, x1), (y0, y1)) = sample("r").ranges().unwrap();
    assert_eq!(x0, 0.0);
    assert!(x1 > 5.85);
    assert_eq!(y0, 0.0);
    assert!(y1 > 320.0 * (1.0 - (-5.85f64).exp()));
    let far = LinePlot::new("far", "x", "y").line("", vec![(100.0, -5.0), (101.0, -6.0)]);
    let ((x0, x1), (y0, y1)) = far.ranges().unwrap();
    assert!(x0 > 90.0 && x0 < 100.0 && x1 > 101.0);
    assert!(y0 < -6.0 && y1 > -5.0 && y1 < 0.0);
}

#[test]
fn multi_panel_png() {
    let dir = temp_dir("multi");
    let path = dir.join("multi.png");
    let panels = [sample("Rapier"), sample("Reference"), sample("Third")];
    save_multi_png(&panels, 2, &path, 1200, 900).unwrap();
    assert_png(&path, 1200, 900);
    let one = render_multi_rgb(&panels[..1], 1, 600, 450).unwrap();
    assert_eq!(one, panels[0].render_rgb(600, 450).unwrap());
    let err = save_multi_png(&[sample("ok"), LinePlot::new("bad", "x", "y")], 2, &path, 800, 400).unwrap_err();
    assert!(matches!(err, PlotError::Empty(_)));
}

fn ellipse(n: usize) -> Vec<ValueSegment> {
    let e = |t: f64| (0.4 * t.cos(), 0.1 + 0.12 * t.sin());
    (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            let b = (i + 1) as f64 / n as f64 * std::f64::consts::TAU;
            (e(a), e(b), 5.0 + 3.0 * (2.0 * a).cos())
        })
        .collect()
}

#[test]
fn segment_plot_png() {
    let dir = temp_dir("segments");
    let path = dir.join("bag.png");
    let plot = SegmentPlot::new("Bag outline", "tension (kN/m)").segments(ellipse(48));
    plot.save_png(&path, 800, 500).unwrap();
    assert_png(&path, 800, 500);
    let again = dir.join("bag2.png");
    plot.save_png(&again, 800, 500).unwrap();
    assert_eq!(fs::read(&path).unwrap(), fs::read(&again).unwrap());

    // Constant value, free aspect, fixed value range: all fine.
    SegmentPlot::new("", "T").segment((0.0, 0.0), (1.0, 0.0), 2.0).equal_aspect(false).render_rgb(400, 300).unwrap();
    SegmentPlot::new("", "T").segments(ellipse(10)).value_range(0.0, 4.0).render_rgb(400, 300).unwrap();
}

#[test]
fn segment_plot_errors() {
    let empty = SegmentPlot::new("none", "T");
    assert!(matches!(empty.render_rgb(400, 300), Err(PlotError::Empty(_))));
    let nan = SegmentPlot::new("nan", "T").segment((0.0, 0.0), (1.0, 1.0), f64::NAN);
    assert!(matches!(nan.render_rgb(400, 300), Err(PlotError::NonFinite(_))));
}

#[test]
fn viridis_endpoints() {
    assert_eq!(viridis(0.0), (68, 1, 84));
    assert_eq!(viridis(1.0), (253, 231, 37));
    assert_eq!(viridis(-3.0), viridis(0.0));
    assert_eq!(viridis(7.0), viridis(1.0));
    assert_eq!(viridis(f64::NAN), viridis(0.0));
}

#[test]
fn every_png_has_the_same_figure_as_svg_beside_it() {
    let dir = temp_dir("svg");
    let line = dir.join("line.png");
    sample("Biaxial compression").save_png(&line, 800, 600).unwrap();
    let seg = dir.join("bag.png");
    SegmentPlot::new("Bag outline", "tension (kN/m)").segments(ellipse(48)).save_png(&seg, 700, 500).unwrap();
    let multi = dir.join("multi.png");
    save_multi_png(&[sample("Rapier"), sample("Reference")], 2, &multi, 1200, 500).unwrap();
    for (png, title, width) in
        [(&line, "Biaxial compression", 800), (&seg, "Bag outline", 700), (&multi, "Reference", 1200)]
    {
        let path = svg_beside(png);
        assert_eq!(path.extension().unwrap(), "svg");
        let svg = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let head = svg.trim_start();
        assert!(head.starts_with("<svg") || head.starts_with("<?xml"), "{}", &head[..head.len().min(60)]);
        assert!(svg.trim_end().ends_with("</svg>"), "a whole SVG document");
        assert!(svg.contains(&format!("width=\"{width}\"")), "its size");
        assert!(svg.contains(title), "the title as text");
        assert!(svg.contains("<polyline") || svg.contains("<path") || svg.contains("<line"), "drawn lines");
    }
    // A figure that cannot be drawn writes neither file.
    let bad = dir.join("bad.png");
    assert!(LinePlot::new("bad", "x", "y").save_png(&bad, 400, 300).is_err());
    assert!(!bad.exists() && !svg_beside(&bad).exists());
}
