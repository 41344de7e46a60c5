//! Line plots: x–y series drawn as lines, dashed lines or markers, with a legend.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axes::{auto_range, check_range, clip_polyline, AxisRange, Mesh};
use super::error::{de, DrawResult};
use super::legend::{draw_legend, draw_marker, legend_width, LegendEntry, LegendPosition, Marker};
use super::multi::{render_multi_rgb, render_multi_svg, save_multi_png};
use super::style::{scale, Colour, FONT};
use super::PlotError;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// Solid line through the points.
    #[default]
    Line,
    /// Dashed line (e.g. for theory curves).
    Dashed,
    /// Markers only.
    Markers,
    /// Solid line with markers.
    LineMarkers,
}

/// One curve of a [`LinePlot`].
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; an empty label gives no legend entry.
    pub label: String,
    /// The (x, y) points, drawn in order.
    pub points: Vec<(f64, f64)>,
    /// Line / marker style.
    pub style: SeriesStyle,
    /// Colour ([`Colour::Auto`] picks a palette entry by position).
    pub colour: Colour,
}

impl Series {
    /// A series with automatic colour.
    pub fn new(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>, style: SeriesStyle) -> Self {
        Series { label: label.into(), points: points.into_iter().collect(), style, colour: Colour::Auto }
    }

    /// Sets the colour.
    pub fn colour(mut self, colour: Colour) -> Self {
        self.colour = colour;
        self
    }
}

/// An x–y plot of one or more series, built with chained calls.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    /// Title above the plot; empty for none.
    pub title: String,
    /// x-axis caption.
    pub x_label: String,
    /// y-axis caption.
    pub y_label: String,
    /// The curves, drawn in order.
    pub series: Vec<Series>,
    /// Fixed x range, or `None` for automatic.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range, or `None` for automatic.
    pub y_range: Option<(f64, f64)>,
    /// Legend placement.
    pub legend: LegendPosition,
}

impl LinePlot {
    /// An empty plot with the given title and axis captions.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        LinePlot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            x_range: None,
            y_range: None,
            legend: LegendPosition::default(),
        }
    }

    /// Adds a series.
    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Adds a solid line.
    pub fn line(self, label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.series(Series::new(label, points, SeriesStyle::Line))
    }

    /// Adds a dashed line.
    pub fn dashed(self, label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.series(Series::new(label, points, SeriesStyle::Dashed))
    }

    /// Adds markers without a line.
    pub fn markers(self, label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.series(Series::new(label, points, SeriesStyle::Markers))
    }

    /// Adds a line with markers.
    pub fn line_markers(self, label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.series(Series::new(label, points, SeriesStyle::LineMarkers))
    }

    /// Fixes the x range.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixes the y range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Sets the legend placement.
    pub fn legend(mut self, position: LegendPosition) -> Self {
        self.legend = position;
        self
    }

    /// Checks the data and returns the (x, y) axis ranges that would be used.
    pub fn ranges(&self) -> Result<(AxisRange, AxisRange), PlotError> {
        let name = |s: &Series, i: usize| {
            if s.label.is_empty() {
                format!("series #{i}")
            } else {
                format!("series #{i} \"{}\"", s.label)
            }
        };
        if self.series.is_empty() {
            return Err(PlotError::Empty(format!("plot \"{}\" has no series", self.title)));
        }
        for (i, s) in self.series.iter().enumerate() {
            if s.points.is_empty() {
                return Err(PlotError::Empty(format!("{} of plot \"{}\" has no points", name(s, i), self.title)));
            }
            if let Some(k) = s.points.iter().position(|p| !(p.0.is_finite() && p.1.is_finite())) {
                return Err(PlotError::NonFinite(format!(
                    "point {k} {:?} of {} in plot \"{}\"",
                    s.points[k],
                    name(s, i),
                    self.title
                )));
            }
        }
        let all = || self.series.iter().flat_map(|s| s.points.iter());
        let inside = |v: f64, r: Option<(f64, f64)>| r.is_none_or(|(lo, hi)| lo <= v && v <= hi);
        let x = match self.x_range {
            Some(r) => check_range(r, "x")?,
            None => auto_range(all().filter(|p| inside(p.1, self.y_range)).map(|p| p.0)),
        };
        let y = match self.y_range {
            Some(r) => check_range(r, "y")?,
            None => auto_range(all().filter(|p| inside(p.0, self.x_range)).map(|p| p.1)),
        };
        if !(x.1 - x.0).is_finite() || !(y.1 - y.0).is_finite() {
            return Err(PlotError::NonFinite(format!("axis span overflows in plot \"{}\"", self.title)));
        }
        Ok((x, y))
    }

    /// Writes the plot as a PNG (the path must end in `.png`), and the same figure as SVG
    /// beside it (the name ending in `.svg`).
    pub fn save_png(&self, path: impl AsRef<Path>, width: u32, height: u32) -> Result<(), PlotError> {
        save_multi_png(std::slice::from_ref(self), 1, path, width, height)
    }

    /// Renders the plot to an RGB buffer (`width * height * 3` bytes, row-major).
    pub fn render_rgb(&self, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
        render_multi_rgb(std::slice::from_ref(self), 1, width, height)
    }

    /// Renders the plot as SVG text: the drawing of [`LinePlot::render_rgb`], on `width` by
    /// `height` user units.
    pub fn render_svg(&self, width: u32, height: u32) -> Result<String, PlotError> {
        render_multi_svg(std::slice::from_ref(self), 1, width, height)
    }

    pub(super) fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let ((x0, x1), (y0, y1)) = self.ranges().map_err(|e| e.to_string())?;
        let (w, h) = area.dim_in_pixel();
        let s = scale(w, h);
        let px = |v: f64| (v * s).round().max(1.0) as u32;

        // The legend's rows, known before anything is drawn: a legend beside the plot takes
        // its room first.
        let entries: Vec<LegendEntry> = self
            .series
            .iter()
            .enumerate()
            .filter(|(_, series)| !series.label.is_empty())
            .map(|(i, series)| {
                let n = series.points.len();
                let has_markers = matches!(series.style, SeriesStyle::Markers | SeriesStyle::LineMarkers) || n == 1;
                LegendEntry {
                    label: series.label.clone(),
                    colour: series.colour.resolve(i),
                    line: series.style != SeriesStyle::Markers && n > 1,
                    dashed: series.style == SeriesStyle::Dashed,
                    marker: has_markers.then_some(Marker::for_index(i)),
                }
            })
            .collect();
        let beside = self.legend == LegendPosition::Right && !entries.is_empty();
        let (area, side) = if beside {
            // The title over the whole width, then the plot and the legend side by side.
            let below = if self.title.is_empty() {
                area.clone()
            } else {
                area.titled(&self.title, (FONT, px(22.0))).map_err(de)?
            };
            let room = legend_width(area, &entries, s)?.min(w as i32 / 2);
            let (plot, side) = below.split_horizontally(w as i32 - room);
            (plot, Some(side))
        } else {
            (area.clone(), None)
        };
        let area = &area;

        let mut builder = ChartBuilder::on(area);
        builder.margin(px(12.0)).margin_right(px(22.0)).x_label_area_size(px(48.0)).y_label_area_size(px(70.0));
        if !self.title.is_empty() && !beside {
            builder.caption(&self.title, (FONT, px(22.0)));
        }
        let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(de)?;
        let mesh = Mesh { x_label: &self.x_label, y_label: &self.y_label, grid: (0.12, 0.04), ticks: 8 };
        mesh.draw(&mut chart, ((x0, x1), (y0, y1)), s)?;

        let lw = px(2.0);
        let r = px(4.0) as i32;
        for (i, series) in self.series.iter().enumerate() {
            let colour = series.colour.resolve(i);
            let line_style = colour.stroke_width(lw);
            let pts = &series.points;
            let marker = Marker::for_index(i);
            let has_line = series.style != SeriesStyle::Markers;
            // A single point has no line to draw: show it as a marker.
            let has_markers = matches!(series.style, SeriesStyle::Markers | SeriesStyle::LineMarkers) || pts.len() == 1;
            let dashed = series.style == SeriesStyle::Dashed;

            if has_line && pts.len() > 1 {
                // plotters clamps out-of-range points onto the frame; clip instead.
                for run in clip_polyline(pts, (x0, x1), (y0, y1)) {
                    if dashed {
                        chart
                            .draw_series(DashedLineSeries::new(run, px(9.0) as i32, px(6.0) as i32, line_style))
                            .map_err(de)?;
                    } else {
                        chart.draw_series(LineSeries::new(run, line_style)).map_err(de)?;
                    }
                }
            }
            if has_markers {
                // Markers are drawn in pixel space so every shape matches the legend.
                let plot_area = chart.plotting_area();
                let pixels = plot_area.strip_coord_spec();
                let (ox, oy) = pixels.get_base_pixel();
                let (tx, ty) = (1e-9 * (x1 - x0), 1e-9 * (y1 - y0));
                for &p in pts {
                    if p.0 < x0 - tx || p.0 > x1 + tx || p.1 < y0 - ty || p.1 > y1 + ty {
                        continue;
                    }
                    let (bx, by) = plot_area.map_coordinate(&p);
                    draw_marker(&pixels, (bx - ox, by - oy), marker, colour, lw, r)?;
                }
            }
        }

        match side {
            // Beside the plot, level with its top.
            Some(side) => draw_legend(&side.margin(px(12.0), 0, 0, 0), &entries, LegendPosition::UpperLeft, s)?,
            None if self.legend != LegendPosition::Hidden && !entries.is_empty() => {
                draw_legend(&chart.plotting_area().strip_coord_spec(), &entries, self.legend, s)?
            }
            None => {}
        }
        Ok(())
    }
}
