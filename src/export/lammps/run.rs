//! Running `lmp` on a deck and reading back the CSV files it writes.

use std::path::{Path, PathBuf};

use super::LammpsDeck;
use crate::error::{Error, Result};

/// A CSV written by the deck (`history.csv`, `final.csv`): its header and rows.
pub fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let mut rdr = csv::Reader::from_path(path).map_err(|e| Error::io(path, e))?;
    let header: Vec<String> =
        rdr.headers().map_err(|e| Error::io(path, e))?.iter().map(|s| s.trim().to_string()).collect();
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| Error::io(path, e))?;
        rows.push(rec.iter().map(|v| v.trim().parse::<f64>().unwrap_or(f64::NAN)).collect());
    }
    Ok((header, rows))
}

/// The `lmp` binary on PATH, if any.
pub fn lmp_on_path() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|d| d.join("lmp")).find(|p| p.is_file())
}

/// Runs `lmp -in in.NAME` in `dir` (under `nice`, and `mpirun -np ranks` for more than one
/// rank), its screen output into `dir/screen.txt`.
pub fn run_lmp(dir: &Path, deck: &LammpsDeck, ranks: usize) -> Result<()> {
    let screen = std::fs::File::create(dir.join("screen.txt")).map_err(|e| Error::io(dir.join("screen.txt"), e))?;
    let mut cmd = std::process::Command::new("nice");
    if ranks > 1 {
        cmd.args(["mpirun", "--oversubscribe", "-np", &ranks.to_string()]);
        // Open MPI refuses root unless told twice; CI containers run as root.
        if running_as_root() {
            cmd.env("OMPI_ALLOW_RUN_AS_ROOT", "1").env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
        }
    }
    cmd.args(["lmp", "-nocite", "-log", "log.lammps", "-in", &deck.input_file()]);
    cmd.current_dir(dir).stdout(screen.try_clone().map_err(|e| Error::io(dir, e))?).stderr(screen);
    let status = cmd.status().map_err(|e| Error::io("lmp", e))?;
    if !status.success() {
        return Err(Error::invalid("lmp", status, format!("a successful run (see {}/screen.txt)", dir.display())));
    }
    Ok(())
}

/// The file a finished run leaves beside the deck: the number of ranks it ran on.
const FINISHED: &str = "finished_ranks.txt";

/// Writes `deck` into `dir` and runs it on `ranks` ranks ([`run_lmp`]), unless `dir` already
/// holds a finished run of this very deck (data file and input script byte for byte) on as
/// many ranks: LAMMPS gives the same output for them, so that run is kept. Returns whether
/// LAMMPS ran.
pub fn run_lmp_once(dir: &Path, deck: &LammpsDeck, ranks: usize) -> Result<bool> {
    let same = |name: String, text: &str| std::fs::read_to_string(dir.join(name)).is_ok_and(|t| t == text);
    let finished = std::fs::read_to_string(dir.join(FINISHED)).is_ok_and(|t| t.trim() == ranks.to_string());
    if finished && same(deck.data_file(), &deck.data) && same(deck.input_file(), &deck.input) {
        return Ok(false);
    }
    // A run that may not finish must not be taken for a finished one.
    let marker = dir.join(FINISHED);
    if marker.exists() {
        std::fs::remove_file(&marker).map_err(|e| Error::io(&marker, e))?;
    }
    deck.write(dir)?;
    run_lmp(dir, deck, ranks)?;
    std::fs::write(&marker, format!("{ranks}\n")).map_err(|e| Error::io(&marker, e))?;
    Ok(true)
}

/// True when this process runs as root (uid 0, from /proc).
fn running_as_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("Uid:")).map(|l| l.split_whitespace().nth(1) == Some("0")))
        .unwrap_or(false)
}

/// The named column of a CSV read by [`read_csv`].
pub fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Result<Vec<f64>> {
    let k = header
        .iter()
        .position(|h| h == name)
        .ok_or_else(|| Error::invalid("column", name, format!("one of {header:?}")))?;
    Ok(rows.iter().map(|r| r[k]).collect())
}

/// The step at which the deck's `fix halt` stopped the run (its first bond break), read from
/// `dir/log.lammps`; `None` when it ran to its end. The break lies between two rows of
/// `history.csv`, which only this step places.
pub fn halt_step(dir: &Path) -> Result<Option<u64>> {
    let path = dir.join("log.lammps");
    let log = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    Ok(parse_halt_step(&log))
}

/// The step of `Fix halt condition for fix-id ID met on step N with value V` in a log.
fn parse_halt_step(log: &str) -> Option<u64> {
    log.lines()
        .filter(|l| l.contains("Fix halt condition"))
        .find_map(|l| l.split(" on step ").nth(1)?.split_whitespace().next()?.parse().ok())
}

#[cfg(test)]
mod tests {
    use super::parse_halt_step;

    #[test]
    fn the_halt_step_is_read_from_the_log() {
        let log = "Step v_out2\n  114900 97.1\n\
                   Fix halt condition for fix-id halt met on step 114941 with value 16549 (src/fix_halt.cpp:240)\n\
                   Loop time of 80.2 on 1 procs";
        assert_eq!(parse_halt_step(log), Some(114941));
        assert_eq!(parse_halt_step("Loop time of 80.2 on 1 procs for 2000 steps"), None);
    }
}
