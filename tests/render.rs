//! Pictures and VTK output: what is written can be read back and shows the state.

use std::fs;
use std::path::PathBuf;

use soilbag::lab::observe::{Frame, Observer};
use soilbag::render::observers::AnimationObserver;
use soilbag::render::raster::{distinct_colours, read_png_rgb};
use soilbag::render::vtk::{read_pvd, read_vtp, VtkSeries};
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
    let mut series = VtkSeries::create(&dir, "box").unwrap();
    series.save(&w).unwrap();
    e.run(10).unwrap();
    series.save(e.world()).unwrap();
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
    assert_eq!((opts.vtk_every, opts.animate_every), (20, 10));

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
