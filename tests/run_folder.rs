//! A run folder that explains itself: `log.txt` with everything the run printed, each file
//! written once, and the logging itself.

use std::path::PathBuf;
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("soilbag_folder_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn what_is_printed_while_a_log_is_open_is_in_it_and_a_resumed_run_adds_to_it() {
    use soilbag::output::log::{close, open, LOG_FILE};
    let dir = scratch("log");
    open(&dir, false).unwrap();
    soilbag::outln!("result {}", 42);
    soilbag::errln!("a progress line");
    assert_eq!(close(), Some(dir.join(LOG_FILE)));
    soilbag::outln!("not logged");
    open(&dir, true).unwrap();
    soilbag::errln!("resumed");
    close();
    let text = std::fs::read_to_string(dir.join(LOG_FILE)).unwrap();
    assert_eq!(text, "result 42\na progress line\nresumed\n");
    open(&dir, false).unwrap();
    close();
    assert_eq!(std::fs::read_to_string(dir.join(LOG_FILE)).unwrap(), "", "a new run starts a new log");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_experiment_run_logs_its_results_table_and_what_it_printed_on_stderr() {
    let dir = scratch("tensile");
    let o = Command::new(env!("CARGO_BIN_EXE_soilbag"))
        .args(["run", "bag_tensile_quick", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let log = std::fs::read_to_string(dir.join("log.txt")).expect("log.txt in the run folder");
    let stdout = String::from_utf8_lossy(&o.stdout);
    for line in stdout.lines().filter(|l| !l.trim().is_empty()) {
        assert!(log.contains(line), "stdout line {line:?} not in log.txt:\n{log}");
    }
    assert!(log.contains("strength_n_per_m"), "the results table: {log}");
    assert!(log.contains("[tensile reference]"), "its progress notes: {log}");
    let _ = std::fs::remove_dir_all(&dir);
}
