//! Messages that name the key, the value and the allowed range.

use std::process::Command;

fn check(text: &str, name: &str) -> (Option<i32>, String) {
    let dir = std::env::temp_dir().join(format!("soilbag_messages_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_soilbag"))
        .args(["check", "--no-estimate", "--brief"])
        .arg(&file)
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn a_strain_rate_far_above_quasi_static_is_taken_with_a_warning_naming_the_key_and_the_range() {
    let file =
        |rate: f64| format!("test = \"soilbag\"\npreset = \"quick\"\n\n[soilbag.loading]\nstrain_rate = {rate:?}\n");
    let (code, err) = check(&file(1000.0), "fast");
    assert_eq!(code, Some(0), "{err}");
    let warning = err.lines().find(|l| l.starts_with("warning:")).unwrap_or_else(|| panic!("no warning: {err}"));
    assert!(warning.contains("fast.toml:5:"), "the line of the key: {warning}");
    assert!(warning.contains("soilbag.loading.strain_rate = 1000 /s"), "{warning}");
    assert!(warning.contains("quasi-static") && warning.contains("0.05 to 1 /s"), "{warning}");
    // The quick preset's own rate, and a soil test at its rate: no warning.
    let (code, err) = check(&file(1.0), "quick");
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("warning"), "{err}");
    let (_, err) =
        check("test = \"soil_biaxial\"\npreset = \"quick\"\n\n[soil_biaxial.loading]\nstrain_rate = 50.0\n", "soil");
    assert!(err.contains("warning:") && err.contains("soil_biaxial.loading.strain_rate = 50 /s"), "{err}");
}

#[test]
fn the_exit_codes_readme_lists_are_the_ones_help_prints() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_soilbag")).arg("--help").output().unwrap();
    let help = String::from_utf8_lossy(&o.stdout).replace('\n', " ");
    let codes = [
        (soilbag::cli::exit::OK, "done"),
        (soilbag::cli::exit::FILE, "a file could not be read or written"),
        (soilbag::cli::exit::INPUT, "bad input or a refused command"),
        (soilbag::cli::exit::RUN, "a failed run (unstable"),
        (soilbag::cli::exit::CHECKS, "validation checks that do not pass"),
        (soilbag::cli::exit::STOPPED, "a long run stopped by SIGINT or SIGTERM"),
    ];
    let flat = |t: &str| t.split_whitespace().collect::<Vec<_>>().join(" ");
    let (help, readme) = (flat(&help), flat(&readme));
    for (code, what) in codes {
        let said = format!("{code} {what}");
        assert!(help.contains(&said), "--help lacks \"{said}\": {help}");
        assert!(readme.contains(&said), "README.md lacks \"{said}\"");
    }
}

#[test]
fn a_confining_pressure_the_grains_cannot_carry_is_refused_with_its_range() {
    // 1e9 kPa would press each grain into its neighbours by many radii: refused before
    // anything is built, naming the key, the value and the stress the grains allow.
    let file = |p: &str| format!("test = \"soilbag\"\npreset = \"quick\"\n\n[soilbag]\nconfining_kpa = [{p}]\n");
    let (code, err) = check(&file("1e9"), "huge");
    assert_ne!(code, Some(0), "{err}");
    assert!(err.contains("soilbag.confining_kpa[0]") && err.contains("1000000000"), "{err}");
    assert!(err.contains("at most 5000 kPa") && err.contains("kn"), "{err}");
    assert!(!err.contains("TimeStep"), "no API names: {err}");
    let (code, err) = check(&file("100.0"), "paper_range");
    assert_eq!(code, Some(0), "{err}");
}
