//! The `soilbag` binary: bundled experiments pass `check`, each kind of bad input gets its
//! located message and exit code, an unstable run is reported with a suggested fix, an
//! output folder with results is refused unless forced, and an interrupted run resumed
//! from its checkpoint ends with the same summary as an uninterrupted one.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use soilbag::experiment::bundled::BUNDLED;
use soilbag::experiment::{self, Source};
use soilbag::lab::bag_friction::{BagFriction, FrictionConfig};
use soilbag::lab::bag_tensile::{BagTensile, TensileConfig};
use soilbag::lab::soil_biaxial::{BiaxialConfig, SoilBiaxial};
use soilbag::lab::soilbag::{Soilbag, SoilbagConfig};
use soilbag::lab::soilbag_wall::{SoilbagWall, SoilbagWallConfig};
use soilbag::lab::stacked_shear::{StackedShear, StackedShearConfig};
use soilbag::lab::{LabTest, Registered};
use soilbag::EngineKind;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_soilbag"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("soilbag_cli_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn every_bundled_experiment_passes_check() {
    let root = env!("CARGO_MANIFEST_DIR");
    for (name, _) in BUNDLED {
        let file = format!("{root}/experiments/{name}.toml");
        let o = run(&["check", "--no-estimate", &file]);
        assert!(o.status.success(), "{file}: {}", stderr(&o));
        assert!(stdout(&o).contains(": ok:"), "{}", stdout(&o));
        // By name, from anywhere.
        let o = bin().args(["check", "--no-estimate", name]).current_dir(std::env::temp_dir()).output().unwrap();
        assert!(o.status.success(), "{name}: {}", stderr(&o));
    }
    let o = run(&["list"]);
    assert!(o.status.success());
    for (name, _) in BUNDLED {
        assert!(stdout(&o).contains(name), "list lacks {name}");
    }
}

#[test]
fn bundled_paper_and_quick_files_are_the_presets() {
    let e = EngineKind::Reference;
    fn config<T: LabTest + Registered>(name: &str) -> T::Config {
        let exp = experiment::load(name).unwrap();
        assert_eq!(exp.test(), T::KIND, "{name}");
        exp.points[0].config::<T>().unwrap()
    }
    assert_eq!(config::<SoilBiaxial>("soil_biaxial_paper"), BiaxialConfig::paper(e));
    assert_eq!(config::<SoilBiaxial>("soil_biaxial_quick"), BiaxialConfig::quick(e));
    assert_eq!(config::<BagTensile>("bag_tensile_paper"), TensileConfig::paper());
    assert_eq!(config::<BagTensile>("bag_tensile_quick"), TensileConfig::quick());
    assert_eq!(config::<BagFriction>("bag_friction_paper"), FrictionConfig::paper());
    assert_eq!(config::<BagFriction>("bag_friction_quick"), FrictionConfig::quick());
    // The paper soilbag's file runs the unbagged contrast too.
    let mut with_contrast = SoilbagConfig::paper(e);
    with_contrast.contrast = true;
    assert_eq!(config::<Soilbag>("soilbag_paper"), with_contrast);
    assert_eq!(config::<Soilbag>("soilbag_quick"), SoilbagConfig::quick(e));
    assert_eq!(config::<StackedShear>("stacked_shear_paper"), StackedShearConfig::paper(e));
    assert_eq!(config::<StackedShear>("stacked_shear_quick"), StackedShearConfig::quick(e));
    assert_eq!(config::<SoilbagWall>("soilbag_wall_paper"), SoilbagWallConfig::paper(e));
    assert_eq!(config::<SoilbagWall>("soilbag_wall_quick"), SoilbagWallConfig::quick(e));
    // The strong-skin stack is the paper's with eight times the bonds' stiffness and
    // strength, at the soilbag test's pressures, its top plate's servo at a third of the gain.
    let mut want = StackedShearConfig::paper(e);
    want.sigma_v_kpa = vec![25.0, 50.0, 75.0, 100.0];
    want.bag.loading.servo_alpha = 0.3;
    let b = &mut want.bag.bond;
    (b.kn, b.ks, b.tensile_strength, b.shear_strength) =
        (8.0 * b.kn, 8.0 * b.ks, 8.0 * b.tensile_strength, 8.0 * b.shear_strength);
    assert_eq!(config::<StackedShear>("stacked_shear_strong"), want);
    let sweep = experiment::load("sweep_tensile_strength").unwrap();
    let strengths: Vec<f64> =
        sweep.points.iter().map(|p| p.config::<BagTensile>().unwrap().bond.tensile_strength).collect();
    assert_eq!(strengths, vec![200.0, 400.0, 800.0]);
}

#[test]
fn the_usage_page_example_passes_check() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/USAGE.md")).unwrap();
    let start = readme.find("```toml\n").expect("docs/USAGE.md has a TOML example") + "```toml\n".len();
    let end = start + readme[start..].find("```").unwrap();
    let d = scratch("readme");
    let file = write(&d, "example.toml", &readme[start..end]);
    let o = run(&["check", &file]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("3 runs"), "{}", stdout(&o));
}

/// `check` on `text` fails with exit code 2 and a message containing every one of `want`.
fn check_fails(dir: &Path, name: &str, text: &str, want: &[&str]) {
    let file = write(dir, name, text);
    let o = run(&["check", &file]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{name}: {err}");
    for w in want {
        assert!(err.contains(w), "{name}: expected '{w}' in: {err}");
    }
}

#[test]
fn bad_input_gets_file_line_key_and_what_is_allowed() {
    let d = scratch("bad_input");
    check_fails(
        &d,
        "unknown.toml",
        "test = \"soilbag\"\npreset = \"quick\"\n\n[soilbag]\nbag_b = 0.1\nbag_width = 3\n",
        &["unknown.toml:6:", "soilbag.bag_width", "unknown key `bag_width`", "allowed:", "`bag_b`"],
    );
    check_fails(
        &d,
        "wrong_type.toml",
        "test = \"soilbag\"\n\n[soilbag.bond]\ntensile_strength = \"strong\"\n",
        &["wrong_type.toml:4:", "soilbag.bond.tensile_strength", "allowed a number"],
    );
    check_fails(
        &d,
        "range.toml",
        "test = \"soilbag\"\npreset = \"quick\"\n\n[soilbag.bond]\nkn = 1e7\ntensile_strength = -4\n",
        &["range.toml:6:", "soilbag.bond.tensile_strength = -4", "allowed a finite number > 0"],
    );
    check_fails(
        &d,
        "list.toml",
        "test = \"soil_biaxial\"\n[soil_biaxial]\nconfining_kpa = [50, -3]\n",
        &["list.toml:3:", "soil_biaxial.confining_kpa[1] = -3", "allowed"],
    );
    check_fails(
        &d,
        "porosity.toml",
        "test = \"soil_biaxial\"\n[soil_biaxial.specimen]\nporosity = 0.05\n",
        &["porosity.toml:3:", "soil_biaxial.specimen.porosity = 0.05", "allowed >= 0.0931"],
    );
    check_fails(
        &d,
        "engine.toml",
        "test = \"soilbag\"\nengine = \"bullet\"\n",
        &["engine.toml:2:", "engine", "rapier"],
    );
    check_fails(&d, "no_test.toml", "preset = \"quick\"\n", &["no_test.toml", "missing key `test`"]);
    check_fails(
        &d,
        "stacked_rate.toml",
        "test = \"stacked_shear\"\n\n[stacked_shear.bag.loading]\nstrain_rate = 0.1\n",
        &["stacked_rate.toml:4:", "stacked_shear.bag.loading.strain_rate", "shear_speed"],
    );
    check_fails(
        &d,
        "stacked_range.toml",
        "test = \"stacked_shear\"\n\n[stacked_shear.bag]\nbag_b = -0.2\n",
        &["stacked_range.toml:4:", "stacked_shear.bag.bag_b = -0.2", "allowed"],
    );
    check_fails(&d, "syntax.toml", "test = \"soilbag\"\n[soilbag\n", &["syntax.toml:2:"]);
    check_fails(
        &d,
        "section.toml",
        "test = \"soil_biaxial\"\n\n[soilbag]\nbag_b = 1.0\n",
        &["section.toml:3:", "[soilbag]", "[soil_biaxial]"],
    );
    check_fails(
        &d,
        "sweep_type.toml",
        "test = \"bag_tensile\"\n[sweep]\n\"bag_tensile.bond.tensile_strength\" = [200, \"x\"]\n",
        &["sweep_type.toml:3:", "bag_tensile.bond.tensile_strength", "allowed a number"],
    );
    check_fails(
        &d,
        "sweep_key.toml",
        "test = \"bag_tensile\"\n[sweep]\nbag_tensile.bond.strenght = [200, 300]\n",
        &["sweep_key.toml:3:", "unknown key `strenght`"],
    );
    check_fails(
        &d,
        "sweep_range.toml",
        "test = \"bag_tensile\"\n\n[sweep]\n\"bag_tensile.bond.tensile_strength\" = [200, -300]\n",
        &["sweep_range.toml:4:", "bag_tensile.bond.tensile_strength = -300", "allowed a finite number > 0"],
    );
    // Not a file and not a bundled name.
    let o = run(&["check", "no_such_experiment"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("soilbag list"), "{}", stderr(&o));
    // Bad command lines.
    assert_eq!(run(&[]).status.code(), Some(2));
    assert_eq!(run(&["fly"]).status.code(), Some(2));
    assert_eq!(run(&["run", "soilbag_quick", "--speed", "3"]).status.code(), Some(2));
}

/// A small soil biaxial test that takes seconds.
const SMALL_BIAXIAL: &str = r#"test = "soil_biaxial"
preset = "quick"
parallel = false

[soil_biaxial]
confining_kpa = [50.0]
final_strain = 0.05
residual_window = 0.005

[soil_biaxial.specimen]
width = 0.03
height = 0.06
porosity = 0.2

[soil_biaxial.loading]
record_strain = 0.001
"#;

#[test]
fn check_shows_the_resolved_configuration_and_what_each_case_will_cost() {
    // Every quick experiment: built, timed, and its cases' estimates printed.
    for (name, _) in BUNDLED.iter().filter(|(n, _)| n.ends_with("_quick")) {
        let o = run(&["check", name]);
        let out = stdout(&o);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let test = name.trim_end_matches("_quick");
        assert!(out.contains(&format!("[{test}")), "{name}: no resolved configuration\n{out}");
        let cases = out.lines().filter(|l| l.contains(" disks, ") && l.contains(" steps (")).count();
        assert!(cases >= 1, "{name}: no case estimates\n{out}");
        assert!(out.contains("particle-steps/s here") && out.contains("in all about"), "{out}");
    }
}

#[test]
fn check_refuses_a_loading_the_time_step_cannot_follow() {
    // The quick soilbag at 1e6 /s would move its platens by several bag-disk radii per step.
    let d = scratch("too_fast");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/soilbag_quick.toml"))
        .unwrap()
        .replace("strain_rate = 1.0", "strain_rate = 1e6");
    let file = write(&d, "too_fast.toml", &text);
    let o = run(&["check", "--brief", &file]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("too_fast.toml:"), "{err}");
    assert!(err.contains("soilbag.loading.strain_rate = 1000000: allowed at most"), "{err}");
    assert!(err.contains("of the smallest disk radius"), "{err}");
}

#[test]
fn check_locates_a_porosity_that_cannot_be_reached_before_anything_runs() {
    let d = scratch("porosity_check");
    let file = write(&d, "dense.toml", &SMALL_BIAXIAL.replace("porosity = 0.2", "porosity = 0.12"));
    let o = run(&["check", "--brief", &file]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("dense.toml:13:") && err.contains("could not reach porosity 0.12"), "{err}");
}

#[test]
fn a_porosity_that_cannot_be_reached_is_located() {
    let d = scratch("porosity");
    let text = SMALL_BIAXIAL.replace("porosity = 0.2", "porosity = 0.12");
    let file = write(&d, "dense.toml", &text);
    let out = d.join("out");
    let o = run(&["run", &file, "--out", out.to_str().unwrap(), "--quiet"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("dense.toml:13:"), "{err}");
    assert!(err.contains("soil_biaxial.specimen.porosity"), "{err}");
    assert!(err.contains("could not reach porosity 0.12"), "{err}");
    assert!(err.contains("raise specimen.porosity"), "{err}");
}

#[test]
fn an_unstable_run_names_particle_step_and_fix() {
    let d = scratch("unstable");
    // 3000 /s: inside what check allows, but no specimen follows it (the preset's dashpots
    // keep a run at 1000 /s together, with a deviator a hundred times the soil's).
    let text = SMALL_BIAXIAL.replace("record_strain = 0.001", "record_strain = 0.001\nstrain_rate = 3000.0");
    let file = write(&d, "wild.toml", &text);
    let out = d.join("out");
    let o = run(&["run", &file, "--out", out.to_str().unwrap(), "--quiet"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("wild.toml"), "{err}");
    assert!(err.contains("unstable at step"), "{err}");
    assert!(err.contains("particle "), "{err}");
    assert!(err.contains("suggested fix:"), "{err}");
    assert!(err.contains("soil_biaxial.loading.strain_rate"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // So fast that the platens would pass through the disks unseen: refused before anything
    // is built, as check refuses it, and no folder made.
    let text = SMALL_BIAXIAL.replace("record_strain = 0.001", "record_strain = 0.001\nstrain_rate = 1e5");
    let file = write(&d, "wilder.toml", &text);
    let out2 = d.join("out2");
    let o = run(&["run", &file, "--out", out2.to_str().unwrap(), "--quiet"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("wilder.toml:"), "{err}");
    assert!(err.contains("soil_biaxial.loading.strain_rate = 100000: allowed at most"), "{err}");
    assert!(!out2.exists(), "{err}");
}

#[test]
fn run_refuses_a_loading_the_time_step_cannot_follow_as_check_does_before_building() {
    // The brief's case: the quick soilbag at 1e6 /s. `run` used to build the bag,
    // consolidate it and fail unstable, leaving a folder that blocked a rerun.
    let d = scratch("too_fast_run");
    let out = d.join("out");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/soilbag_quick.toml"))
        .unwrap()
        .replace("strain_rate = 1.0", "strain_rate = 1e6")
        .replace("dir = \"out/soilbag_quick\"", &format!("dir = {:?}", out.display().to_string()));
    let file = write(&d, "too_fast.toml", &text);
    let checked = run(&["check", "--brief", &file]);
    let ran = run(&["run", &file, "--quiet"]);
    let err = stderr(&ran);
    assert_eq!(ran.status.code(), Some(2), "{err}");
    assert_eq!(checked.status.code(), Some(2), "{}", stderr(&checked));
    let refusal = |text: &str| text.lines().find(|l| l.contains("error:")).map(String::from);
    assert!(refusal(&err).is_some(), "{err}");
    assert_eq!(refusal(&err), refusal(&stderr(&checked)));
    assert!(err.contains("soilbag.loading.strain_rate = 1000000: allowed at most"), "{err}");
    // Refused while the file was read, before the folder and the build.
    assert!(!out.exists(), "{err}");
}

#[test]
fn a_folder_with_results_is_refused_unless_forced() {
    let d = scratch("refuse");
    let out = d.join("out");
    let o = run(&["run", "bag_tensile_quick", "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("summary.json").is_file());
    assert!(stdout(&o).contains("strength_n_per_m"), "{}", stdout(&o));
    let o = run(&["run", "bag_tensile_quick", "--out", out.to_str().unwrap(), "--quiet"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("already holds results") && err.contains("--force"), "{err}");
    let o = run(&["run", "bag_tensile_quick", "--out", out.to_str().unwrap(), "--quiet", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Resuming a complete run redoes nothing.
    let o = run(&["run", "--resume", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("already complete"), "{}", stdout(&o));
    // An edited experiment does not resume.
    let edited = std::fs::read_to_string(out.join("experiment.toml")).unwrap() + "\n# edited\n";
    std::fs::write(out.join("experiment.toml"), edited).unwrap();
    std::fs::remove_file(out.join(".complete")).unwrap();
    let o = run(&["run", "--resume", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("changed since the run started"), "{}", stderr(&o));
    // Nothing to resume.
    let o = run(&["run", "--resume", d.join("nowhere").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nothing to resume"), "{}", stderr(&o));
}

/// The summary without its wall-clock times and its provenance.
fn summary_without_times(dir: &Path) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.remove("wall_seconds");
                // Another command line (--resume), started at another time.
                m.remove("provenance");
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    strip(&mut v);
    v
}

/// Runs `file` into `dir` with a checkpoint at every record, kills the process once the
/// first checkpoint is there, then resumes it.
fn interrupt_and_resume(file: &str, dir: &Path) {
    let mut child = bin()
        .args(["run", file, "--out", dir.to_str().unwrap(), "--quiet", "--checkpoint-seconds", "0"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let has_checkpoint = || {
        walk(dir)
            .iter()
            .any(|p| p.extension().is_some_and(|e| e == "json") && p.to_string_lossy().contains("checkpoints"))
    };
    while !has_checkpoint() {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before its first checkpoint");
        assert!(start.elapsed() < Duration::from_secs(600), "no checkpoint after 10 minutes");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!dir.join("summary.json").exists(), "the run finished before it was killed");
    let o = run(&["run", "--resume", dir.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(walk(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

#[test]
fn an_interrupted_and_resumed_run_ends_as_an_uninterrupted_one() {
    let d = scratch("resume_biaxial");
    let file = write(&d, "small.toml", SMALL_BIAXIAL);
    let (whole, cut) = (d.join("whole"), d.join("cut"));
    let o = run(&["run", &file, "--out", whole.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    interrupt_and_resume(&file, &cut);
    assert_eq!(summary_without_times(&whole), summary_without_times(&cut));
    let csv = |d: &Path| std::fs::read_to_string(d.join("biaxial_50kpa.csv")).unwrap();
    assert_eq!(csv(&whole), csv(&cut));
    assert!(!cut.join("checkpoints").exists(), "checkpoints are removed when the run completes");
}

#[test]
fn an_interrupted_and_resumed_soilbag_sweep_ends_as_an_uninterrupted_one() {
    let d = scratch("resume_soilbag");
    let text = r#"test = "soilbag"
preset = "quick"

[soilbag]
bag_b = 0.04
bag_h = 0.02
corner_radius = 2e-3
max_strain = 0.05
snapshot_strain = 0.01

[soilbag.soil]
porosity = 0.2

[soilbag.loading]
record_strain = 0.002

[sweep]
"soilbag.bond.tensile_strength" = [300.0, 400.0]
"#;
    let file = write(&d, "bags.toml", text);
    let (whole, cut) = (d.join("whole"), d.join("cut"));
    let o = run(&["run", &file, "--out", whole.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("bond.tensile_strength=300.0") && out.contains("sigma1_at_break_kpa"), "{out}");
    assert!(whole.join("summary.csv").is_file());
    assert!(whole.join("sweep_soilbag_curves.png").is_file());
    interrupt_and_resume(&file, &cut);
    assert_eq!(summary_without_times(&whole), summary_without_times(&cut));
}

/// A seeded generator of mutated TOML: bytes deleted, duplicated, swapped, replaced by
/// TOML's own punctuation, keys and values from other files, lines shuffled.
struct Mutator(u64);

impl Mutator {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn mutate(&mut self, text: &str, pool: &[&str]) -> String {
        const BITS: [&str; 24] = [
            "[",
            "]",
            "=",
            "\"",
            "'",
            ",",
            ".",
            "\n",
            "#",
            "-",
            "1e309",
            "nan",
            "inf",
            "-0",
            "0",
            "[[x]]",
            "{}",
            "true",
            "1979-05-27",
            "\"\"\"",
            "1_000",
            "0x10",
            "[soilbag]",
            "18446744073709551616",
        ];
        let mut s: Vec<char> = text.chars().collect();
        for _ in 0..1 + self.below(4) {
            let at = self.below(s.len() + 1);
            match self.below(7) {
                0 if !s.is_empty() => {
                    let len = 1 + self.below(8);
                    let end = (at + len).min(s.len());
                    s.drain(at.min(end)..end);
                }
                1 => {
                    let b = BITS[self.below(BITS.len())];
                    s.splice(at..at, b.chars());
                }
                2 => {
                    // A line from another file.
                    let other = pool[self.below(pool.len())];
                    let lines: Vec<&str> = other.lines().collect();
                    let l = lines[self.below(lines.len())];
                    let ins = format!("\n{l}\n");
                    s.splice(at..at, ins.chars());
                }
                3 if s.len() > 1 => {
                    let b = self.below(s.len());
                    let a = at.min(s.len() - 1);
                    s.swap(a, b);
                }
                4 => {
                    // Swap two lines.
                    let t: String = s.iter().collect();
                    let mut lines: Vec<&str> = t.lines().collect();
                    if lines.len() > 1 {
                        let (a, b) = (self.below(lines.len()), self.below(lines.len()));
                        lines.swap(a, b);
                    }
                    s = lines.join("\n").chars().collect();
                }
                5 => {
                    // A number changed.
                    let t: String = s.iter().collect();
                    if let Some(p) = t.find(|c: char| c.is_ascii_digit()) {
                        let rep = ["-1", "0", "1e12", "-1e-300", "2.5", "99999999999"][self.below(6)];
                        let q = t[p..]
                            .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e'))
                            .map_or(t.len(), |k| p + k);
                        s = format!("{}{}{}", &t[..p], rep, &t[q..]).chars().collect();
                    }
                }
                _ => {
                    let c = char::from_u32(self.below(0x250) as u32).unwrap_or('?');
                    if at < s.len() {
                        s[at] = c;
                    } else {
                        s.push(c);
                    }
                }
            }
        }
        s.into_iter().collect()
    }
}

#[test]
fn malformed_and_random_toml_never_panics() {
    let pool: Vec<&str> = BUNDLED.iter().map(|(_, t)| *t).collect();
    let mut m = Mutator(0x005e_ed0f_5011_ba65);
    let (mut ok, mut rejected) = (0, 0);
    for k in 0..3000 {
        let base = pool[k % pool.len()];
        let mut text = m.mutate(base, &pool);
        if k % 5 == 0 {
            text = m.mutate(&text, &pool);
        }
        let source = Source { file: format!("fuzz_{k}.toml"), text: text.clone() };
        let outcome = std::panic::catch_unwind(|| experiment::parse("fuzz", source));
        match outcome {
            Ok(Ok(_)) => ok += 1,
            Ok(Err(e)) => {
                assert!(e.to_string().starts_with(&format!("fuzz_{k}.toml")), "{e}");
                rejected += 1;
            }
            Err(_) => panic!("parsing panicked on:\n{text}"),
        }
    }
    assert!(ok > 100 && rejected > 100, "{ok} accepted, {rejected} rejected");
    // Random bytes, and the binary's exit codes on a few mutants: 0 or 2, never a panic.
    let d = scratch("fuzz");
    for k in 0..12 {
        let text: String = (0..200).map(|_| char::from_u32(m.below(0x80) as u32).unwrap_or(' ')).collect();
        let junk = if k % 2 == 0 { text } else { m.mutate(pool[k % pool.len()], &pool) };
        let file = write(&d, &format!("junk_{k}.toml"), &junk);
        let o = run(&["check", &file]);
        assert!(matches!(o.status.code(), Some(0) | Some(2)), "{:?}: {}", o.status, stderr(&o));
    }
}

#[test]
fn a_small_stacked_shear_runs_from_its_file_and_its_summary_has_the_issue_s_keys() {
    let d = scratch("stacked_run");
    let text = r#"test = "stacked_shear"
preset = "quick"

[stacked_shear]
bag_types = ["overlapping"]
sigma_v_kpa = [2.0]
max_shear_displacement = 1e-3
record_displacement = 2.5e-4
peak_window = 5e-4
steady_window = 1e-3

[stacked_shear.bag]
bag_b = 0.04
bag_h = 0.02
corner_radius = 2e-3

[stacked_shear.bag.soil]
porosity = 0.2
"#;
    let file = write(&d, "stacked.toml", text);
    let out = d.join("out");
    let o = run(&["run", &file, "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["sigma_v_kpa"], serde_json::json!([2.0]));
    let bag = &s["overlapping"];
    assert_eq!(bag["sigma_v_kpa"], serde_json::json!([2.0]));
    // A peak is read only where it was reached, a residual only where the shear was steady.
    for (key, reached) in [("peak_tau_over_sigma", "peak_reached"), ("residual_tau_over_sigma", "steady")] {
        let v = bag[key].as_array().unwrap_or_else(|| panic!("{key}: {s}"));
        let r = bag[reached].as_array().unwrap_or_else(|| panic!("{reached}: {s}"));
        assert_eq!((v.len(), r.len()), (1, 1), "{key}");
        assert_eq!(
            v[0].as_f64().is_some_and(f64::is_finite),
            r[0].as_bool().unwrap(),
            "{key}: {v:?}, {reached}: {r:?}"
        );
    }
    assert!(bag["largest_tau_over_sigma"][0].as_f64().unwrap() > 0.0);
    for key in ["friction_angle_deg", "friction_r2", "coulomb_cohesion_kpa", "coulomb_friction_angle_deg"] {
        assert!(bag.get(key).is_some(), "{key}: {s}");
    }
    assert_eq!(bag["travel_shares"].as_array().unwrap().len(), 4);
    assert!(s.get("non_overlapping").is_none());
    assert_eq!((s["framed"].as_bool(), s["bag_soil_mu"].as_f64()), (Some(true), Some(0.16)));
    assert!(s["frame_gap_m"].as_f64().unwrap() > 0.0);
    // The limit check ran the overlapping bags only.
    let limit = &s["limit_check"];
    assert!(limit["overlapping_mu"].as_f64().unwrap() > 0.0 && limit["non_overlapping_mu"].is_null(), "{limit}");
    assert!(limit["passes"].is_boolean());
    let curve = std::fs::read_to_string(out.join("shear_overlapping_2kpa.csv")).unwrap();
    assert_eq!(curve.lines().count(), 6, "a header and five records: {curve}");
}

#[test]
fn a_run_stopped_by_sigint_saves_a_checkpoint_exits_with_5_and_resumes_to_the_same_end() {
    let d = scratch("sigint");
    // Long enough that the signal comes while it compresses.
    // Two pressures one after the other: the second must not begin once the signal came.
    let text = SMALL_BIAXIAL
        .replace("final_strain = 0.05", "final_strain = 0.15")
        .replace("confining_kpa = [50.0]", "confining_kpa = [50.0, 60.0]");
    let file = write(&d, "small.toml", &text);
    let (whole, cut) = (d.join("whole"), d.join("cut"));
    let o = run(&["run", &file, "--out", whole.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // A checkpoint interval longer than the run: the signal's checkpoint is the only one.
    let mut child = bin()
        .args(["run", &file, "--out", cut.to_str().unwrap(), "--quiet", "--checkpoint-seconds", "3600"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let log = cut.join("biaxial_50kpa.csv");
    let start = Instant::now();
    while std::fs::read_to_string(&log).map_or(0, |t| t.lines().count()) < 4 {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it compressed");
        assert!(start.elapsed() < Duration::from_secs(600), "no compression after 10 minutes");
        std::thread::sleep(Duration::from_millis(10));
    }
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(5), "{err}");
    assert!(err.contains("stopped by a signal") && err.contains("--resume"), "{err}");
    assert!(cut.join("checkpoints/soil_biaxial_50kpa.json").is_file(), "{err}");
    // The second pressure stopped before it began: nothing of it was built or written.
    assert!(!cut.join("biaxial_60kpa.csv").exists() && !cut.join("checkpoints/soil_biaxial_60kpa.json").exists());
    assert!(!cut.join("summary.json").exists());
    let o = run(&["run", "--resume", cut.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(summary_without_times(&whole), summary_without_times(&cut));
    for kpa in [50, 60] {
        let csv = |d: &Path| std::fs::read_to_string(d.join(format!("biaxial_{kpa}kpa.csv"))).unwrap();
        assert_eq!(csv(&whole), csv(&cut), "{kpa} kPa");
    }
}
