//! Checkpoints of the long lab tests: at a record point (where the running averages have
//! just been reset) a test hands its [`World`] and its driver state (phase, step counter,
//! records so far, peak and break bookkeeping) to a store; a later run of the same test
//! with the same store starts from the last one and ends with the same bits.
//!
//! The tests only encode and decode; where the bytes go (files, memory) is the store's
//! business: [`FileStore`] keeps them as files in a folder. Floats are written by `serde_json` with `float_roundtrip` parsing, so every
//! `f64` comes back exactly.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, Once, OnceLock};
use std::time::Instant;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::dynamics::World;
use crate::error::{Error, Result};

/// Wall time between checkpoints of a long test, unless a command or file says otherwise
/// (s): every command, experiment file and study takes the same.
pub const DEFAULT_SECONDS: f64 = 300.0;

/// What a case stopped by a signal says: where it is, and how it goes on.
pub const STOPPED: &str = "stopped by a signal (SIGINT or SIGTERM) after saving its checkpoint; the same command with \
                           --resume continues it";

/// Set by SIGINT or SIGTERM once [`stop_on_signals`] has been called.
fn stop_flag() -> &'static Arc<AtomicBool> {
    static STOP: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    STOP.get_or_init(Arc::default)
}

/// Whether a signal has asked the running long tests to stop.
pub fn stop_requested() -> bool {
    stop_flag().load(Ordering::SeqCst)
}

/// From now on, SIGINT and SIGTERM (Ctrl-C, a batch scheduler's end of job) ask the running
/// long tests to stop: each case saves a checkpoint at its next record point, whatever its
/// interval, and fails with [`STOPPED`]; a second signal ends the process at once. Called
/// by every run that checkpoints ([`crate::lab::context::RunContext::checkpointed`]).
pub fn stop_on_signals() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            // The shutdown first: it looks at the flag before the second handler sets it.
            let _ = signal_hook::flag::register_conditional_shutdown(signal, 128 + signal, Arc::clone(stop_flag()));
            let _ = signal_hook::flag::register(signal, Arc::clone(stop_flag()));
        }
    });
}

/// The version of the checkpoint format. 2: the biaxial tests' driver state is the shared
/// compression driver's (`lab::compression`), with the box walls named.
pub const FORMAT: u32 = 2;

/// Where checkpoints go and come from.
pub trait CheckpointStore: Send + Sync {
    /// Whether a checkpoint of `case` of `test` is wanted now (called at every record point).
    fn due(&self, test: &str, case: &str) -> bool;
    /// Keeps `bytes` as the latest checkpoint of `case` of `test`.
    fn save(&self, test: &str, case: &str, bytes: &[u8]) -> Result<()>;
    /// The latest checkpoint of `case` of `test`, if any.
    fn load(&self, test: &str, case: &str) -> Result<Option<Vec<u8>>>;
}

/// The checkpoint store of a test's run, in its [`crate::lab::context::RunContext`] (none
/// by default).
#[derive(Clone, Default)]
pub struct Checkpoints(Option<Arc<dyn CheckpointStore>>);

#[derive(Serialize)]
struct Out<'a, D> {
    format: u32,
    test: &'a str,
    case: &'a str,
    driver: &'a D,
    world: &'a World,
}

#[derive(Deserialize)]
struct In<D> {
    format: u32,
    test: String,
    case: String,
    driver: D,
    world: World,
}

impl Checkpoints {
    /// No checkpoints.
    pub fn none() -> Self {
        Checkpoints(None)
    }

    /// Checkpoints into `store`.
    pub fn new(store: Arc<dyn CheckpointStore>) -> Self {
        Checkpoints(Some(store))
    }

    /// True when a store is attached.
    pub fn is_enabled(&self) -> bool {
        self.0.is_some()
    }

    /// Whether a checkpoint is wanted now.
    pub fn due(&self, test: &str, case: &str) -> bool {
        self.0.as_ref().is_some_and(|s| s.due(test, case))
    }

    /// Saves `world` and `driver` as the latest checkpoint of `case`; once a signal has
    /// asked the run to stop ([`stop_on_signals`]), the case stops there with [`STOPPED`].
    pub fn save<D: Serialize>(&self, test: &str, case: &str, world: &World, driver: &D) -> Result<()> {
        let Some(store) = &self.0 else { return Ok(()) };
        let bytes = encode(test, case, world, driver)?;
        store.save(test, case, &bytes)?;
        if stop_requested() {
            return Err(Error::NotReached {
                what: format!("the end of {test} {case}"),
                detail: STOPPED.into(),
                setting: None,
            });
        }
        Ok(())
    }

    /// The latest checkpoint of `case`, if the store has one. Every checkpointed case asks
    /// this first, before it builds anything: once a signal has asked the run to stop, a
    /// case that has not begun stops here instead of building and loading a specimen that
    /// the next signal would lose.
    pub fn load<D: DeserializeOwned>(&self, test: &str, case: &str) -> Result<Option<(World, D)>> {
        let Some(store) = &self.0 else { return Ok(None) };
        if stop_requested() {
            return Err(Error::NotReached {
                what: format!("the start of {test} {case}"),
                detail:
                    "stopped by a signal (SIGINT or SIGTERM) before it began; the same command with --resume runs it"
                        .into(),
                setting: None,
            });
        }
        match store.load(test, case)? {
            None => Ok(None),
            Some(bytes) => decode(test, case, &bytes).map(Some),
        }
    }
}

/// The bytes of a checkpoint.
pub fn encode<D: Serialize>(test: &str, case: &str, world: &World, driver: &D) -> Result<Vec<u8>> {
    serde_json::to_vec(&Out { format: FORMAT, test, case, driver, world })
        .map_err(|e| Error::io(format!("checkpoint of {test} {case}"), e))
}

/// A checkpoint from its bytes, checked to be of `case` of `test`.
pub fn decode<D: DeserializeOwned>(test: &str, case: &str, bytes: &[u8]) -> Result<(World, D)> {
    let what = format!("checkpoint of {test} {case}");
    let c: In<D> = serde_json::from_slice(bytes).map_err(|e| {
        Error::io(
            &what,
            format!(
                "unreadable: {e} (a checkpoint of another version of the test does not resume: delete it and the \
                 case starts again)"
            ),
        )
    })?;
    if c.format != FORMAT || c.test != test || c.case != case {
        return Err(Error::io(
            &what,
            format!("holds format {} of {} {}, expected format {FORMAT}", c.format, c.test, c.case),
        ));
    }
    validate_named(&what, &c.world)?;
    Ok((c.world, c.driver))
}

/// The world of the checkpoint file `path`, whatever test and case saved it (its driver
/// state is not read), checked as [`decode`] checks it: for continuing a run's state outside
/// its test, e.g. timing the step of a real run (`soilbag bench --checkpoint`).
pub fn read_world(path: &std::path::Path) -> Result<World> {
    let what = format!("checkpoint {}", path.display());
    let bytes = std::fs::read(path).map_err(|e| Error::io(&what, e))?;
    let c: In<serde::de::IgnoredAny> =
        serde_json::from_slice(&bytes).map_err(|e| Error::io(&what, format!("unreadable: {e}")))?;
    if c.format != FORMAT {
        return Err(Error::io(&what, format!("holds format {}, expected format {FORMAT}", c.format)));
    }
    validate_named(&what, &c.world)?;
    Ok(c.world)
}

/// [`validate_world`], a refusal naming the checkpoint `what` before the field. Checked as
/// an experiment file is: a disk, a bond or a contact law that could not be built is refused
/// here, not met later as an unstable run or a panic.
fn validate_named(what: &str, w: &World) -> Result<()> {
    validate_world(w).map_err(|e| match e {
        Error::InvalidInput { field, value, allowed } => {
            Error::InvalidInput { field: format!("{what}: {field}"), value, allowed }
        }
        e => e,
    })
}

/// Checks a world read back from a checkpoint as a model is checked before it is built: its
/// disks, its groups' contact table, its bonds (lengths, disk indices, parameters, rest
/// lengths), the per-disk force arrays and the time step.
fn validate_world(w: &World) -> Result<()> {
    use crate::error::check_positive;
    w.particles.validate(w.groups.len())?;
    let names: Vec<String> = w.groups.iter().map(|g| g.name.clone()).collect();
    if w.pairs.n_groups() != names.len() {
        return Err(Error::invalid(
            "pairs",
            format!("{} groups", w.pairs.n_groups()),
            format!("a table for the world's {} groups", names.len()),
        ));
    }
    w.pairs.validate(&names)?;
    let n = w.particles.len();
    for (name, len) in [("force", w.force.len()), ("torque", w.torque.len())] {
        if len != n {
            return Err(Error::invalid(name, format!("{len} entries"), format!("{n} entries, one per disk")));
        }
    }
    let b = &w.bonds;
    let m = b.i.len();
    for (name, len) in [
        ("bonds.j", b.j.len()),
        ("bonds.d0", b.d0.len()),
        ("bonds.fn_", b.fn_.len()),
        ("bonds.fs", b.fs.len()),
        ("bonds.broken", b.broken.len()),
        ("bonds.params", b.params.len()),
    ] {
        if len != m {
            return Err(Error::invalid(name, format!("{len} entries"), format!("{m} entries, one per bond")));
        }
    }
    for k in 0..m {
        let (i, j) = (b.i[k] as usize, b.j[k] as usize);
        if i >= n || j >= n || i == j {
            return Err(Error::invalid(
                format!("bonds[{k}]"),
                format!("({i}, {j})"),
                format!("two different existing disks (< {n})"),
            ));
        }
        check_positive(format!("bonds[{k}].d0"), b.d0[k])?;
        b.params[k].validate(&format!("bonds[{k}].params"))?;
    }
    check_positive("step_info.dt", w.step_info.dt)
}

/// Checkpoints as files `DIR/TEST_CASE.json`, written atomically (a temporary file, then a
/// rename), at most every `every` seconds per case.
pub struct FileStore {
    dir: PathBuf,
    every: f64,
    created: Instant,
    last: Mutex<HashMap<String, Instant>>,
}

impl FileStore {
    /// A store in `dir` (created on the first save).
    pub fn new(dir: PathBuf, every: f64) -> Self {
        FileStore { dir, every, created: Instant::now(), last: Mutex::new(HashMap::new()) }
    }

    fn path(&self, test: &str, case: &str) -> PathBuf {
        self.dir.join(format!("{test}_{case}.json"))
    }
}

impl CheckpointStore for FileStore {
    fn due(&self, test: &str, case: &str) -> bool {
        if self.every <= 0.0 || stop_requested() {
            return true;
        }
        let last = self.last.lock().map(|m| m.get(&format!("{test}/{case}")).copied()).unwrap_or(None);
        last.unwrap_or(self.created).elapsed().as_secs_f64() >= self.every
    }

    fn save(&self, test: &str, case: &str, bytes: &[u8]) -> Result<()> {
        std::fs::create_dir_all(&self.dir).map_err(|e| Error::io(&self.dir, e))?;
        let path = self.path(test, case);
        let tmp = path.with_extension("json.tmp");
        std::fs::write(&tmp, bytes).map_err(|e| Error::io(&tmp, e))?;
        std::fs::rename(&tmp, &path).map_err(|e| Error::io(&path, e))?;
        if let Ok(mut m) = self.last.lock() {
            m.insert(format!("{test}/{case}"), Instant::now());
        }
        Ok(())
    }

    fn load(&self, test: &str, case: &str) -> Result<Option<Vec<u8>>> {
        let path = self.path(test, case);
        match std::fs::read(&path) {
            Ok(b) => Ok(Some(b)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(Error::io(&path, e)),
        }
    }
}

impl std::fmt::Debug for Checkpoints {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Checkpoints({})", if self.0.is_some() { "on" } else { "off" })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_checkpoint_with_a_negative_radius_is_refused_when_read() {
        let world = World::new(&crate::scenes::hex_box(4, 4, 1).unwrap()).unwrap();
        let bytes = encode("soilbag", "50kpa", &world, &0u32).unwrap();
        assert!(decode::<u32>("soilbag", "50kpa", &bytes).is_ok());
        let mut json: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        json["world"]["particles"]["radius"][2] = serde_json::json!(-0.001);
        let err = decode::<u32>("soilbag", "50kpa", &serde_json::to_vec(&json).unwrap()).unwrap_err();
        assert!(matches!(err, Error::InvalidInput { .. }), "{err}");
        let msg = err.to_string();
        assert!(msg.contains("checkpoint of soilbag 50kpa") && msg.contains("particles[2].radius = -0.001"), "{msg}");
    }

    #[test]
    fn a_checkpoint_with_a_broken_bond_table_or_time_step_is_refused_naming_the_field() {
        let mut model = crate::scenes::hex_box(4, 4, 1).unwrap();
        let params = crate::model::BondParams::new(1e6, 1e6, 10.0, 10.0);
        model.bonds.push(crate::model::BondSpec { i: 0, j: 1, params });
        let world = World::new(&model).unwrap();
        let bytes = encode("soilbag", "50kpa", &world, &0u32).unwrap();
        assert!(decode::<u32>("soilbag", "50kpa", &bytes).is_ok());
        let refused = |edit: &dyn Fn(&mut serde_json::Value)| {
            let mut json: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            edit(&mut json);
            decode::<u32>("soilbag", "50kpa", &serde_json::to_vec(&json).unwrap()).unwrap_err().to_string()
        };
        let msg = refused(&|j| j["world"]["bonds"]["params"][0]["tensile_strength"] = serde_json::json!(-5.0));
        assert!(msg.contains("checkpoint of soilbag 50kpa: bonds[0].params.tensile_strength = -5"), "{msg}");
        let msg = refused(&|j| j["world"]["bonds"]["j"][0] = serde_json::json!(10_000));
        assert!(msg.contains("bonds[0] = (0, 10000)"), "{msg}");
        let msg = refused(&|j| j["world"]["step_info"]["dt"] = serde_json::json!(0.0));
        assert!(msg.contains("step_info.dt = 0"), "{msg}");
    }
}
