//! The command line as a user meets it: `--help` and `--version` everywhere, `--key=value`,
//! one exit-code scheme, refusals that name the option and what is allowed, results never
//! overwritten without `--force`, JSON that parses, packings read by their header names.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_soilbag")).args(args).output().expect("the binary runs")
}

fn text(o: &Output) -> (String, String) {
    (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("soilbag_front_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const SUBCOMMANDS: [&str; 11] = [
    "soil-biaxial",
    "bag-tensile",
    "bag-friction",
    "soilbag-biaxial",
    "list",
    "check",
    "run",
    "validate",
    "convergence",
    "bench",
    "compare",
];

#[test]
fn help_and_version_work_everywhere_and_show_the_defaults() {
    let o = run(&["--help"]);
    let (out, _) = text(&o);
    assert!(o.status.success());
    for c in SUBCOMMANDS {
        assert!(out.contains(c), "top-level help lists {c}:\n{out}");
    }
    assert!(out.contains("Exit codes"), "{out}");
    let o = run(&["--version"]);
    assert!(o.status.success());
    assert!(text(&o).0.contains(env!("CARGO_PKG_VERSION")));
    for c in SUBCOMMANDS {
        for h in ["--help", "-h"] {
            let o = run(&[c, h]);
            let (out, err) = text(&o);
            assert!(o.status.success(), "{c} {h}: {err}");
            assert!(out.contains("Usage:"), "{c} {h}: {out}");
        }
    }
    // The main job's defaults are shown, not hidden.
    let (out, _) = text(&run(&["soilbag-biaxial", "--help"]));
    for want in ["[default: rapier]", "[default: 50]", "[default: paper]", "--resume", "--force"] {
        assert!(out.contains(want), "{want}:\n{out}");
    }
    // `soilbag` is an alias of the main job's subcommand.
    assert!(run(&["soilbag", "--help"]).status.success());
}

#[test]
fn every_lab_command_runs_rapier_by_default_and_names_its_own_folders() {
    for (c, name) in [
        ("soil-biaxial", "soil_biaxial"),
        ("bag-tensile", "bag_tensile"),
        ("bag-friction", "bag_friction"),
        ("soilbag-biaxial", "soilbag_biaxial"),
        ("stacked-shear", "stacked_shear"),
        ("soilbag-wall", "soilbag_wall"),
    ] {
        let (out, _) = text(&run(&[c, "--help"]));
        assert!(out.contains("[default: rapier]"), "{c}:\n{out}");
        for folder in [format!("out/{name},"), format!("out/{name}_quick ")] {
            assert!(out.contains(&folder), "{c} --help names {folder}:\n{out}");
        }
    }
}

#[test]
fn bad_options_are_input_errors_that_say_what_is_allowed() {
    let cases: [(&[&str], &str); 7] = [
        (&["bag-tensile", "--preset", "huge"], "paper or quick"),
        (&["bag-tensile", "--engine=warp"], "reference or rapier"),
        (&["compare", "--steps", "abc"], "--steps"),
        (&["bench", "--threads", "0"], ">= 1"),
        (&["soilbag-biaxial", "--confining", "25,-5"], "kPa > 0"),
        (&["bag-tensile", "--vtk-every", "0"], ">= 1"),
        (&["nonsense"], "unrecognized subcommand"),
    ];
    for (args, want) in cases {
        let o = run(args);
        let (_, err) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    let o = run(&["bag-tensile", "--animate", "film.mp4"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains(".gif"));
}

#[test]
fn each_message_names_the_option_its_value_and_what_is_allowed() {
    let readme = concat!(env!("CARGO_MANIFEST_DIR"), "/README.md");
    let cases: [(&[&str], &[&str]); 5] = [
        (&["soilbag-biaxial", "--confining", "-50"], &["'-50'", "--confining", "finite pressure in kPa > 0"]),
        (&["soilbag-biaxial", "--confining", "inf"], &["'inf'", "finite pressure in kPa > 0"]),
        (&["bag-tensile", "--checkpoint-seconds", "-1"], &["'-1'", "--checkpoint-seconds", "finite number of seconds"]),
        (&["bag-tensile", "--vtk-every", "-2"], &["'-2'", "--vtk-every", ">= 1"]),
        (&["bag-tensile", "--out", readme], &["--out", "README.md", "a file", "folder"]),
    ];
    for (args, want) in cases {
        let o = run(args);
        let (_, err) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for w in want {
            assert!(err.contains(w), "{args:?} says {w}: {err}");
        }
        assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
    }
}

#[test]
fn help_is_a_command_with_help_of_its_own() {
    for args in [&["help", "--help"][..], &["help"], &["help", "run"], &["help", "export", "lammps"]] {
        let o = run(args);
        let (out, err) = text(&o);
        assert!(o.status.success(), "{args:?}: {err}");
        assert!(out.contains("Usage: soilbag"), "{args:?}: {out}");
    }
    assert!(text(&run(&["help", "run"])).0.contains("Usage: soilbag run"));
    let o = run(&["help", "fly"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("allowed: soil-biaxial"), "{}", text(&o).1);
}

#[test]
fn a_missing_input_file_is_a_file_error_whichever_option_names_it() {
    let d = scratch("missing");
    let missing_toml = d.join("nowhere.toml");
    let missing_csv = d.join("nowhere.csv");
    for args in [
        vec!["check", missing_toml.to_str().unwrap()],
        vec!["run", missing_toml.to_str().unwrap()],
        vec!["bench", "--packing", missing_csv.to_str().unwrap(), "--steps", "5"],
    ] {
        let o = run(&args);
        let (_, err) = text(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("nowhere."), "{args:?}: {err}");
    }
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::process::Stdio;
    // Over 100 KB of output, more than a pipe holds: the program meets the closed pipe
    // however late the reader's end goes.
    let mut child = Command::new(env!("CARGO_BIN_EXE_soilbag"))
        .arg("check")
        .arg("--no-estimate")
        .args(std::iter::repeat_n("soilbag_paper", 100))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader goes away before the first line: every line printed meets a closed pipe.
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{err}");
    assert!(!o.status.success(), "a closed pipe is not a success: {:?}", o.status);
}

#[test]
fn a_test_command_takes_key_equals_value_and_keeps_earlier_results() {
    let d = scratch("keep");
    let out = d.join("tensile");
    let out_arg = format!("--out={}", out.display());
    let o = run(&["bag-tensile", "--preset=quick", &out_arg]);
    let (stdout, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(stdout.contains("stiffness"), "{stdout}");
    let first = std::fs::read_to_string(out.join("summary.json")).unwrap();
    // The folder says what made it.
    let made: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(made["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(made["engine"], "rapier");
    assert!(made["command"][1] == "bag-tensile" && made["command"][2] == "--preset=quick", "{made}");
    let started = made["started_utc"].as_str().unwrap();
    assert!(started.len() == 20 && started.ends_with('Z'), "{started}");
    assert!(made["commit"].as_str().is_some_and(|c| !c.is_empty()), "{made}");
    // So does its summary, with the same record.
    let summary: serde_json::Value = serde_json::from_str(&first).unwrap();
    assert_eq!(summary["provenance"], made, "summary.json's provenance is run.json's");
    let o = run(&["bag-tensile", "--preset=quick", &out_arg]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("already holds results") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read_to_string(out.join("summary.json")).unwrap(), first);
    let o = run(&["bag-tensile", "--preset=quick", &out_arg, "--force"]);
    assert!(o.status.success(), "{}", text(&o).1);
}

#[test]
fn the_main_job_refuses_to_resume_a_run_it_does_not_have() {
    let d = scratch("resume");
    let o = run(&["soilbag-biaxial", "--preset", "quick", "--out", d.to_str().unwrap(), "--resume"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("nothing to resume"), "{err}");
    let o = run(&["soilbag-biaxial", "--resume", "--force"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("cannot be used with"), "{}", text(&o).1);
}

fn write(dir: &Path, name: &str, body: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p.display().to_string()
}

/// A small square lattice of touching disks, as CSV with the columns in another order and
/// an extra column.
fn lattice_csv() -> String {
    let r = 0.001;
    let mut s = String::from("id,r,y,x\n");
    for k in 0..36 {
        let (i, j) = (k % 6, k / 6);
        s += &format!("{k},{r},{},{}\n", r + 2.0 * r * j as f64, r + 2.0 * r * i as f64);
    }
    s
}

#[test]
fn bench_reads_a_packing_by_header_and_prints_json_that_parses() {
    let d = scratch("packing");
    let file = write(&d, "odd \"name\".csv", &lattice_csv());
    let o = run(&["bench", "--packing", &file, "--steps", "20", "--json", "--engine", "reference"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let line: serde_json::Value = serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("{e}: {out}"));
    assert_eq!(line["particles"], 36);
    assert_eq!(line["steps"], 20);
    assert!(line["scene"].as_str().unwrap().contains("odd \"name\""));
    assert!(line["wall_stress_kpa"]["top"].as_f64().unwrap().is_finite());
    let o = run(&["bench", "--packing", &file, "--steps", "0"]);
    assert_eq!(o.status.code(), Some(2));
}

/// `bench --checkpoint` steps the world a run saved: both engines continue it with the same
/// bits from where it stood (a mixed scene of disks, bonds and walls, stepped 300 times first).
#[test]
fn bench_continues_a_checkpoint_alike_on_both_engines() {
    use soilbag::Engine;
    let d = scratch("bench_checkpoint");
    let m = soilbag::scenes::mixed_scene(3).unwrap();
    let mut e = soilbag::ReferenceEngine::new(&m).unwrap();
    e.run(300).unwrap();
    let bytes = soilbag::lab::checkpoint::encode("soil_biaxial", "50kpa", e.world(), &serde_json::json!({})).unwrap();
    let file = d.join("soil_biaxial_50kpa.json");
    std::fs::write(&file, bytes).unwrap();
    let o = run(&["bench", "--checkpoint", file.to_str().unwrap(), "--steps", "50", "--digest", "--json"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let digests: Vec<&str> =
        err.lines().filter(|l| l.starts_with("digest ")).map(|l| l.rsplit(' ').next().unwrap()).collect();
    assert_eq!(digests.len(), 2, "{err}");
    assert_eq!(digests[0], digests[1], "the engines part from the saved state: {err}");
    let lines: Vec<serde_json::Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert!(lines.iter().all(|l| l["particles"] == e.world().particles.len() as u64), "{out}");
    // A file that is no checkpoint is refused by name.
    let bad = write(&d, "bad.json", "{}");
    let o = run(&["bench", "--checkpoint", &bad, "--steps", "5"]);
    let (_, err) = text(&o);
    assert!(!o.status.success() && err.contains("bad.json"), "{err}");
}

#[test]
fn bad_packings_are_located_by_row_and_column() {
    let d = scratch("bad_packing");
    let cases = [
        ("empty.csv", "x,y,r\n", "at least one disk"),
        ("header.csv", "a,b,c\n1,2,3\n", "columns named x, y and r"),
        ("cell.csv", "x,y,r\n0,0,0.001\n0.01,zero,0.001\n", "row 3, column 2 (y)"),
        ("radius.csv", "x,y,r\n0,0,-0.001\n", "row 2, column 3 (r)"),
        ("overlap.csv", "x,y,r\n0,0,0.001\n0.001,0,0.001\n", "rows 2 and 3 overlap"),
    ];
    for (name, body, want) in cases {
        let file = write(&d, name, body);
        let o = run(&["bench", "--packing", &file, "--steps", "5"]);
        let (_, err) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(want), "{name}: {err}");
    }
}

#[test]
fn validate_on_an_empty_folder_is_an_error_not_zero_checks_passed() {
    let d = scratch("validate");
    let o = run(&["validate", "--quick", "--report-only", "--dir", d.to_str().unwrap()]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{out}{err}");
    assert!(err.contains("no runs"), "{err}");
}

#[test]
fn a_sweep_csv_keeps_small_values_exactly_and_names_the_swept_key_with_its_unit() {
    let d = scratch("sweep_csv");
    let file = write(
        &d,
        "radii.toml",
        "test = \"bag_tensile\"\npreset = \"quick\"\n\n[sweep]\n\"bag_tensile.disk_radius\" = [4e-5, 5e-5]\n",
    );
    let out = d.join("out");
    let o = run(&["run", &file, "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", text(&o).1);
    let mut rdr = csv::Reader::from_path(out.join("summary.csv")).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header[0], "bag_tensile.disk_radius_m");
    // And a figure with both points' curves, one of the strength against the swept radius,
    // each with its SVG.
    assert!(std::fs::metadata(out.join("sweep_tensile_curves.png")).unwrap().len() > 10_000);
    for f in ["sweep_tensile_curves.svg", "sweep_bag_tensile_strength.png", "sweep_bag_tensile_strength.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let svg = std::fs::read_to_string(out.join("sweep_bag_tensile_strength.svg")).unwrap();
    assert!(svg.contains("disk_radius (m)") && svg.contains("strip strength (N/m)"), "its axes");
    let rows: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 2);
    // The swept values come back exactly (they were 0.0000 and 0.0001 at 4 decimals).
    assert_eq!(rows[0][0].parse::<f64>().unwrap(), 4e-5);
    assert_eq!(rows[1][0].parse::<f64>().unwrap(), 5e-5);
    // Every headline value is its summary's, to the last bit; counts are integers.
    let combined: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for (k, row) in rows.iter().enumerate() {
        let s = &combined["runs"][k]["summary"];
        for (c, name) in header.iter().enumerate().skip(1) {
            let want = &s[name.as_str()];
            if let Some(x) = want.as_f64() {
                assert_eq!(row[c].parse::<f64>().unwrap(), x, "{name}");
            }
            if want.is_u64() {
                assert!(row[c].parse::<u64>().is_ok(), "{name} = {}", &row[c]);
            }
        }
    }
}

/// The summary without its wall-clock times and its provenance (another command line, run
/// at another time).
fn summary_without_times(path: &Path) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.retain(|k, _| !k.contains("wall_seconds") && k != "provenance");
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    strip(&mut v);
    v
}

#[test]
fn the_main_job_killed_and_resumed_ends_as_an_uninterrupted_one() {
    let d = scratch("main_job");
    let (whole, cut) = (d.join("whole"), d.join("cut"));
    let args = |out: &Path| {
        ["soilbag-biaxial", "--preset", "quick", "--engine", "reference", "--out", out.to_str().unwrap()]
            .map(String::from)
            .to_vec()
    };
    let o = Command::new(env!("CARGO_BIN_EXE_soilbag")).args(args(&whole)).output().unwrap();
    assert!(o.status.success(), "{}", text(&o).1);
    assert!(!whole.join("reference/checkpoints").exists(), "a finished run keeps no checkpoints");
    // Before it starts, it says what it will do and how long that should take.
    let err = text(&o).1;
    for want in ["what it will do", "soilbag 50 kPa: ", "soilbag without its bag 50 kPa: ", " steps (", "in all about"]
    {
        assert!(err.contains(want), "no {want:?} in\n{err}");
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_soilbag"))
        .args(args(&cut))
        .args(["--checkpoint-seconds", "0"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = cut.join("reference/checkpoints/soilbag_50kpa.json");
    let start = std::time::Instant::now();
    while !checkpoint.exists() {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before its first checkpoint");
        assert!(start.elapsed().as_secs() < 600, "no checkpoint after 10 minutes");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // The same command again is refused: it would throw the checkpoints away.
    let o = Command::new(env!("CARGO_BIN_EXE_soilbag")).args(args(&cut)).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("--resume"), "{}", text(&o).1);
    let o = Command::new(env!("CARGO_BIN_EXE_soilbag")).args(args(&cut)).arg("--resume").output().unwrap();
    assert!(o.status.success(), "{}", text(&o).1);
    for f in ["reference/summary.json", "reference/no_bag/summary.json"] {
        assert_eq!(summary_without_times(&whole.join(f)), summary_without_times(&cut.join(f)), "{f}");
    }
    for f in ["reference/soilbag_50kpa.csv", "reference/nobag_50kpa.csv", "reference/tension_50kpa.csv"] {
        assert_eq!(std::fs::read(whole.join(f)).unwrap(), std::fs::read(cut.join(f)).unwrap(), "{f}");
    }
    // On the finished run, --resume reports its results and computes nothing.
    let before = std::fs::read(whole.join("reference/summary.json")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_soilbag")).args(args(&whole)).arg("--resume").output().unwrap();
    assert!(o.status.success(), "{}", text(&o).1);
    assert!(text(&o).0.contains("finished, nothing to compute") && text(&o).0.contains("s2 target"), "{}", text(&o).0);
    assert_eq!(std::fs::read(whole.join("reference/summary.json")).unwrap(), before);
    // Other options than the run's are refused.
    let mut other = args(&cut);
    other[2] = "paper".into();
    let o = Command::new(env!("CARGO_BIN_EXE_soilbag")).args(other).arg("--resume").output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("other settings"), "{}", text(&o).1);
}
