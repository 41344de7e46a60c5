//! Pictures and VTK output: what is written can be read back and shows the state.

use std::fs;
use std::path::PathBuf;

use soilbag::lab::observe::{Frame, Observer};
use soilbag::render::observers::AnimationObserver;
use soilbag::render::raster::{distinct_colours, read_png_rgb};
use soilbag::render::vtk::{read_pvd, read_vtp, VtkFormat, VtkSeries, BLOCK_SIZE, PARTS};
use soilbag::render::{colours, save_png, save_svg, Scene, Style};
use soilbag::{Engine, ReferenceEngine, World};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("soilbag-render-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// A compressed box of soil with a bonded chain under the top wall, one bond marked broken.
fn loaded_world() -> (ReferenceEngine, World) {
    let m = soilbag::scenes::biaxial_box(8, 6, 7, 0.05, 1e5, true).unwrap();
    let mut e = ReferenceEngine::new(&m).unwrap();
    e.run(1500).unwrap();
    let mut w = e.world().clone();
    w.bonds.broken[3] = true;
    (e, w)
}

#[test]
fn vtk_series_reads_back_with_its_counts_and_values() {
    let dir = temp_dir("vtk");
    let (mut e, w) = loaded_world();
    assert!(!w.contacts.is_empty() && w.bonds.len() > 10);
    let mut series = VtkSeries::create(&dir, "box", VtkFormat::Binary).unwrap();
    let mut ascii = VtkSeries::create(&dir.join("ascii"), "box", VtkFormat::Ascii).unwrap();
    series.save(&w).unwrap();
    ascii.save(&w).unwrap();
    e.run(10).unwrap();
    series.save(e.world()).unwrap();
    ascii.save(e.world()).unwrap();
    assert_eq!(series.len(), 2);

    let n = w.particles.len();
    let disks = read_vtp(&dir.join("box/disks_000000.vtp")).unwrap();
    assert_eq!((disks.points, disks.verts, disks.lines), (n, n, 0));
    let (c, pts) = disks.array("Points").unwrap();
    assert_eq!((c, pts.len()), (3, 3 * n));
    assert_eq!(pts[3 * 5 + 1], w.particles.pos[5].y);
    let (_, radius) = disks.array("radius").unwrap();
    assert_eq!(radius, w.particles.radius.as_slice());
    let (c, vel) = disks.array("velocity").unwrap();
    assert_eq!((c, vel[3 * 7]), (3, w.particles.vel[7].x));
    let (_, rot) = disks.array("rotation").unwrap();
    assert_eq!(rot[2], w.particles.rot[2]);
    assert!(disks.array("angular_velocity").is_some());
    let (_, group) = disks.array("group").unwrap();
    assert_eq!(group[n - 1], w.particles.group[n - 1].0 as f64);

    let bonds = read_vtp(&dir.join("box/bonds_000000.vtp")).unwrap();
    assert_eq!((bonds.points, bonds.lines), (2 * w.bonds.len(), w.bonds.len()));
    let (_, broken) = bonds.array("broken").unwrap();
    assert_eq!(broken.iter().sum::<f64>(), 1.0);
    assert_eq!(broken[3], 1.0);
    let (_, fnb) = bonds.array("normal_force").unwrap();
    assert_eq!(fnb[0], w.bonds.fn_[0]);
    let (_, conn) = bonds.array("connectivity").unwrap();
    assert_eq!(&conn[..4], &[0.0, 1.0, 2.0, 3.0]);

    let recs = w.contact_records();
    let contacts = read_vtp(&dir.join("box/contacts_000000.vtp")).unwrap();
    assert_eq!((contacts.points, contacts.lines), (2 * recs.len(), recs.len()));
    let (_, f) = contacts.array("normal_force").unwrap();
    let (_, s) = contacts.array("shear_force").unwrap();
    assert_eq!(f, recs.iter().map(|r| r.normal_force).collect::<Vec<_>>().as_slice());
    assert_eq!(s[recs.len() - 1], recs[recs.len() - 1].shear_force);
    assert!(f.iter().all(|&x| x >= 0.0) && f.iter().any(|&x| x > 0.0));
    let (_, wall) = contacts.array("wall").unwrap();
    assert!(wall.contains(&1.0) && wall.contains(&0.0));

    let walls = read_vtp(&dir.join("box/walls_000001.vtp")).unwrap();
    assert_eq!(walls.lines, 4);

    let pvd = read_pvd(&dir.join("box.pvd")).unwrap();
    assert_eq!(pvd.len(), 8);
    assert_eq!(pvd[0], (w.time, 0, "box/disks_000000.vtp".to_string()));
    assert_eq!(pvd[7].0, e.world().time);
    assert_eq!(pvd[7].2, "box/walls_000001.vtp");
    for (_, _, file) in &pvd {
        assert!(dir.join(file).is_file(), "{file}");
    }

    // One collection per part, each listing that part's files at their times.
    let times = [w.time, e.world().time];
    assert!(times[1] > times[0]);
    assert_eq!(series.part_pvds().len(), 4);
    for (part, name) in PARTS.iter().enumerate() {
        let path = dir.join(format!("box_{name}.pvd"));
        assert_eq!(series.part_pvds()[part], path);
        let expected: Vec<_> = (0..2).map(|k| (times[k], 0, format!("box/{name}_{k:06}.vtp"))).collect();
        assert_eq!(read_pvd(&path).unwrap(), expected, "{name}");
        // The ASCII series has the same arrays with the same numbers.
        for k in 0..2 {
            let file = format!("box/{name}_{k:06}.vtp");
            let (b, a) = (read_vtp(&dir.join(&file)).unwrap(), read_vtp(&dir.join("ascii").join(&file)).unwrap());
            assert_eq!(b, a, "{file}");
            assert!(a.arrays.len() > 4, "{file}: {} arrays", a.arrays.len());
        }
    }
    let size = |p: PathBuf| fs::metadata(p).unwrap().len();
    let (b, a) = (size(dir.join("box/disks_000000.vtp")), size(dir.join("ascii/box/disks_000000.vtp")));
    assert!(3 * b < 2 * a, "binary {b} bytes, ASCII {a} bytes");
}

/// The `DataArray` named `name` in a `.vtp` text: its opening tag and its body.
fn data_array<'a>(text: &'a str, name: &str) -> (&'a str, &'a str) {
    let at = text.find(&format!("Name=\"{name}\"")).unwrap();
    let open = text[..at].rfind("<DataArray").unwrap();
    let end = at + text[at..].find('>').unwrap();
    let close = end + text[end..].find("</DataArray>").unwrap();
    (&text[open..end], &text[end + 1..close])
}

/// Decodes a compressed binary array by hand: the base64 header of UInt64 words [blocks,
/// block size, last block size, compressed sizes...], then the base64 of the zlib blocks.
fn inflate_array(body: &str) -> (Vec<u64>, Vec<u8>) {
    use base64::Engine as _;
    use std::io::Read as _;
    let b64 = base64::engine::general_purpose::STANDARD;
    let words = |b: &[u8]| b.chunks_exact(8).map(|w| u64::from_le_bytes(w.try_into().unwrap())).collect::<Vec<_>>();
    let blocks = words(&b64.decode(&body[..32]).unwrap())[0] as usize;
    let header_len = (8 * (3 + blocks)).div_ceil(3) * 4;
    let header = words(&b64.decode(&body[..header_len]).unwrap());
    let data = b64.decode(&body[header_len..]).unwrap();
    assert_eq!(header.len(), 3 + blocks);
    assert_eq!(header[3..].iter().sum::<u64>() as usize, data.len());
    let mut out = Vec::new();
    let mut at = 0;
    for size in &header[3..] {
        flate2::read::ZlibDecoder::new(&data[at..at + *size as usize]).read_to_end(&mut out).unwrap();
        at += *size as usize;
    }
    (header, out)
}

#[test]
fn binary_arrays_are_zlib_blocks_behind_a_base64_header() {
    let dir = temp_dir("vtk-binary");
    let (_, w) = loaded_world();
    let mut series = VtkSeries::create(&dir, "box", VtkFormat::Binary).unwrap();
    series.save(&w).unwrap();
    let text = fs::read_to_string(dir.join("box/disks_000000.vtp")).unwrap();
    let file_tag = &text[text.find("<VTKFile").unwrap()..][..200];
    assert!(file_tag.contains(r#"compressor="vtkZLibDataCompressor""#) && file_tag.contains(r#"header_type="UInt64""#));
    assert!(!text.contains(r#"format="ascii""#));

    let (tag, body) = data_array(&text, "radius");
    assert!(tag.contains(r#"type="Float64""#) && tag.contains(r#"format="binary""#), "{tag}");
    let n = w.particles.len();
    let (header, raw) = inflate_array(body);
    assert_eq!(header[..3], [1, BLOCK_SIZE as u64, 8 * n as u64]);
    let radius: Vec<f64> = raw.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect();
    assert_eq!(radius, w.particles.radius);

    let (_, raw) = inflate_array(data_array(&text, "group").1);
    let group: Vec<i32> = raw.chunks_exact(4).map(|b| i32::from_le_bytes(b.try_into().unwrap())).collect();
    assert_eq!(group, w.particles.group.iter().map(|g| g.0 as i32).collect::<Vec<_>>());

    let (_, raw) = inflate_array(data_array(&text, "velocity").1);
    let vel: Vec<f64> = raw.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect();
    assert_eq!(vel, w.particles.vel.iter().flat_map(|v| [v.x, v.y, 0.0]).collect::<Vec<_>>());

    // Arrays longer than a block are split: full blocks, then the rest.
    let long: Vec<u8> = (0..3 * BLOCK_SIZE + 100).map(|k| (k * 7 % 251) as u8).collect();
    let (header, raw) = inflate_array(&soilbag::render::vtk::encode_binary(&long));
    assert_eq!(header[..3], [4, BLOCK_SIZE as u64, 100]);
    assert_eq!(raw, long);
    assert_eq!(soilbag::render::vtk::decode_binary(&soilbag::render::vtk::encode_binary(&long)).unwrap(), long);
    // An empty array has no block.
    assert_eq!(inflate_array(&soilbag::render::vtk::encode_binary(&[])).0, [0, BLOCK_SIZE as u64, 0]);
}

#[test]
fn stills_show_disks_force_chains_and_bonds() {
    let dir = std::env::temp_dir().join("soilbag-render-stills");
    fs::create_dir_all(&dir).unwrap();
    let (_, w) = loaded_world();
    let mut scene = Scene::from_world(&w, "box");
    scene.breaks.push(w.particles.pos[w.bonds.i[3] as usize]);
    assert_eq!(scene.disks.len(), w.particles.len());
    assert!(scene.contacts.len() > 20, "{}", scene.contacts.len());
    let png = dir.join("box.png");
    save_png(&scene, &Style::default(), &png).unwrap();
    let (width, height, rgb) = read_png_rgb(&png).unwrap();
    assert_eq!(width, 640);
    assert!(height > 200 && height < 1200, "{height}");
    assert!(distinct_colours(&rgb) > 50, "{} colours", distinct_colours(&rgb));
    let has = |c: [u8; 3]| rgb.chunks_exact(3).filter(|p| *p == c).count();
    assert!(has(colours::SOIL) > 1000, "soil fill");
    let reddish = rgb.chunks_exact(3).filter(|p| p[0] as i32 - p[1] as i32 > 80 && p[0] < 200).count();
    assert!(reddish > 300, "force chains: {reddish} px");
    assert!(has(colours::BROKEN) > 10, "break marker");

    let svg_path = dir.join("box.svg");
    save_svg(&scene, &Style::default(), &svg_path).unwrap();
    let svg = fs::read_to_string(&svg_path).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.matches("<circle").count() > scene.disks.len(), "disks, legend and break ring");
    let lines = svg.matches("<line").count();
    assert!(lines > scene.contacts.len() / 2 + scene.bonds.len() - 1, "{lines} lines");
    assert!(svg.contains("bond tension (N/m)") && svg.contains("box"));
}

#[test]
fn an_animation_has_a_frame_per_record_point() {
    let dir = temp_dir("gif");
    let m = soilbag::scenes::biaxial_box(8, 6, 7, 0.05, 1e5, true).unwrap();
    let mut e = ReferenceEngine::new(&m).unwrap();
    let anim = AnimationObserver::new(dir.join("run.gif"), 2);
    for k in 0..7 {
        e.run(100).unwrap();
        let frame = Frame {
            test: "box",
            case: "a",
            world: e.world(),
            strain: 0.01 * k as f64,
            sigma1_kpa: 0.0,
            sigma2_kpa: 0.0,
        };
        anim.observe(&frame).unwrap();
    }
    let written = anim.finish().unwrap();
    // Frames 0, 2, 4, 6 (every second); the last one is a drawn one.
    assert_eq!(written, vec![(dir.join("run_a.gif"), 4)]);
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts.read_info(fs::File::open(dir.join("run_a.gif")).unwrap()).unwrap();
    assert_eq!(d.width(), 640);
    let mut frames = 0;
    while let Some(f) = d.read_next_frame().unwrap() {
        frames += 1;
        assert!(f.delay > 0);
    }
    assert_eq!(frames, 4);
}

#[test]
fn picture_options_on_a_lab_test_write_every_output_and_leave_the_physics_alone() {
    use clap::Parser;
    use soilbag::cli::options::PictureArgs;
    use soilbag::lab::bag_tensile::{run_tensile, TensileConfig};
    use soilbag::lab::context::RunContext;

    let dir = temp_dir("lab");
    let d = |s: &str| dir.join(s).to_string_lossy().into_owned();
    let argv = ["--vtk", &d("vtk"), "--vtk-every", "20", "--animate", &d("strip.gif"), "--animate-every", "10"];
    let argv = argv.iter().map(|s| s.to_string()).chain(["--snapshots".to_string(), d("stills")]);
    let opts = PictureArgs::try_parse_from(std::iter::once("test".to_string()).chain(argv)).unwrap().options();
    assert_eq!((opts.vtk_every, opts.animate_every, opts.vtk_format), (20, 10, VtkFormat::Binary));
    let ascii = PictureArgs::try_parse_from(["test", "--vtk", "x", "--vtk-format", "ascii"]).unwrap();
    assert_eq!(ascii.options().vtk_format, VtkFormat::Ascii);
    assert!(PictureArgs::try_parse_from(["test", "--vtk-format", "xml"]).is_err());

    let cfg = TensileConfig::quick();
    let plain = run_tensile(&cfg, &RunContext::default()).unwrap();
    let mut ctx = RunContext::default();
    let pictures = opts.attach(&mut ctx.observers);
    let watched = run_tensile(&cfg, &ctx).unwrap();
    pictures.finish().unwrap();
    assert_eq!(watched.curve, plain.curve, "observers only read the state");
    assert_eq!((watched.strength, watched.bonds_broken), (plain.strength, plain.bonds_broken));

    let records = plain.curve.len();
    let pvd = read_pvd(&dir.join("vtk/bag_tensile_strip.pvd")).unwrap();
    assert!(records > 40, "{records} records");
    assert_eq!(pvd.len(), 4 * records.div_ceil(20), "{records} records, every 20th saved, 4 parts each");
    let disks = read_pvd(&dir.join("vtk/bag_tensile_strip_disks.pvd")).unwrap();
    assert_eq!(disks.len(), records.div_ceil(20));
    assert!(disks.windows(2).all(|p| p[1].0 > p[0].0), "times increase");
    assert_eq!(disks.last().unwrap().2, format!("bag_tensile_strip/disks_{:06}.vtp", disks.len() - 1));
    let bonds = read_vtp(&dir.join("vtk/bag_tensile_strip/bonds_000000.vtp")).unwrap();
    assert_eq!(bonds.lines, plain.disks - 1);
    let gif = fs::metadata(dir.join("strip_strip.gif")).unwrap().len();
    assert!(gif > 10_000 && gif < 4_000_000, "{gif} bytes");
    for what in ["start", "prebreak", "break", "end"] {
        for ext in ["png", "svg"] {
            let f = dir.join(format!("stills/bag_tensile_strip_{what}.{ext}"));
            assert!(f.is_file(), "{}", f.display());
        }
    }
}

/// `pvpython`, where it is on PATH (Debian's package paraview; `.ci/run` installs it).
fn pvpython() -> Option<&'static str> {
    let found = std::process::Command::new("pvpython").arg("--version").output();
    found.is_ok_and(|o| o.status.success()).then_some("pvpython")
}

#[test]
fn paraview_reads_the_binary_series_as_the_ascii_one() {
    let dir = temp_dir("paraview");
    let m = soilbag::scenes::biaxial_box(8, 6, 7, 0.05, 1e5, true).unwrap();
    let mut e = ReferenceEngine::new(&m).unwrap();
    let mut binary = VtkSeries::create(&dir.join("binary"), "box", VtkFormat::Binary).unwrap();
    let mut ascii = VtkSeries::create(&dir.join("ascii"), "box", VtkFormat::Ascii).unwrap();
    // The first state has no contact yet: empty arrays are read too.
    for steps in [0, 1500, 10, 300] {
        e.run(steps).unwrap();
        let mut w = e.world().clone();
        w.bonds.broken[3] = steps == 300;
        binary.save(&w).unwrap();
        ascii.save(&w).unwrap();
    }
    let Some(pv) = pvpython() else {
        println!("SKIP: pvpython not found (apt-get install paraview); the series is in {}", dir.display());
        return;
    };
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/check_paraview.py");
    let out = std::process::Command::new(pv)
        .args([script, &dir.join("binary/box.pvd").to_string_lossy(), "--against"])
        .arg(dir.join("ascii/box.pvd"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    println!("{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "pvpython scripts/check_paraview.py failed");
    assert!(text.contains("PASS") && !text.contains("FAIL") && !text.contains("SKIP"));
}

#[test]
fn paraview_reads_a_quick_soilbag_series() {
    let Some(pv) = pvpython() else {
        println!("SKIP: pvpython not found (apt-get install paraview)");
        return;
    };
    let dir = temp_dir("paraview_soilbag");
    let (out, vtk) = (dir.join("run"), dir.join("vtk"));
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_soilbag"))
        .args(["soilbag-biaxial", "--preset", "quick", "--engine", "reference", "--no-estimate", "--quiet"])
        .arg("--out")
        .arg(&out)
        .arg("--vtk")
        .arg(&vtk)
        .args(["--vtk-every", "10"])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/check_paraview.py");
    let check = std::process::Command::new(pv).arg(script).arg(vtk.join("soilbag_50kpa.pvd")).output().unwrap();
    let text = String::from_utf8_lossy(&check.stdout);
    println!("{text}{}", String::from_utf8_lossy(&check.stderr));
    assert!(check.status.success(), "pvpython scripts/check_paraview.py failed");
    // The Glyph check is among them: its bounds are float32, its tolerance too.
    assert!(text.contains("PASS") && text.contains("Glyph") && !text.contains("FAIL"), "{text}");
}
