//! Observers that turn running lab tests into pictures: a VTK series (`--vtk`), an
//! animated GIF (`--animate`) and PNG/SVG stills (`--snapshots`), one set per case.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use super::gif::GifWriter;
use super::vtk::{VtkFormat, VtkSeries, PARTS};
use super::{render_rgb, save_png, save_svg, Scene, Style};
use crate::error::{Error, Result};
use crate::lab::observe::{Frame, Observer, Observers};

/// Per-case state behind its own lock, so that cases running in parallel threads do not
/// wait for each other.
struct PerCase<T>(Mutex<HashMap<String, Arc<Mutex<T>>>>);

impl<T> Default for PerCase<T> {
    fn default() -> Self {
        PerCase(Mutex::new(HashMap::new()))
    }
}

impl<T> PerCase<T> {
    fn get(&self, key: &str, make: impl FnOnce() -> Result<T>) -> Result<Arc<Mutex<T>>> {
        let mut m = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(s) = m.get(key) {
            return Ok(s.clone());
        }
        let s = Arc::new(Mutex::new(make()?));
        m.insert(key.to_string(), s.clone());
        Ok(s)
    }

    fn drain(&self) -> Vec<(String, T)> {
        let mut m = self.0.lock().unwrap_or_else(|e| e.into_inner());
        let mut v: Vec<(String, T)> = m
            .drain()
            .filter_map(|(k, s)| {
                Arc::try_unwrap(s).ok().map(|s| (k, s.into_inner().unwrap_or_else(|e| e.into_inner())))
            })
            .collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }
}

fn case_name(frame: &Frame<'_>) -> String {
    format!("{}_{}", frame.test, frame.case)
}

/// Writes every `every`-th record point of each case as a VTK series:
/// `DIR/TEST_CASE/*.vtp`, `DIR/TEST_CASE_PART.pvd` for each part and `DIR/TEST_CASE.pvd`.
pub struct VtkObserver {
    dir: PathBuf,
    every: usize,
    format: VtkFormat,
    cases: PerCase<(usize, VtkSeries)>,
}

impl VtkObserver {
    /// Writes into `dir` every `every`-th frame (1 = all), its arrays in `format`.
    pub fn new(dir: impl Into<PathBuf>, every: usize, format: VtkFormat) -> Self {
        VtkObserver { dir: dir.into(), every: every.max(1), format, cases: PerCase::default() }
    }

    /// The `.pvd` files of all parts written and the number of states in each.
    pub fn finish(&self) -> Vec<(PathBuf, usize)> {
        self.cases.drain().into_iter().map(|(_, (_, s))| (s.pvd().to_path_buf(), s.len())).collect()
    }
}

impl Observer for VtkObserver {
    fn observe(&self, frame: &Frame<'_>) -> Result<()> {
        let name = case_name(frame);
        let state = self.cases.get(&name, || Ok((0, VtkSeries::create(&self.dir, &name, self.format)?)))?;
        let mut s = state.lock().unwrap_or_else(|e| e.into_inner());
        if s.0 % self.every == 0 {
            s.1.save(frame.world)?;
        }
        s.0 += 1;
        Ok(())
    }
}

/// The width (px) of animations.
pub const ANIMATION_WIDTH: u32 = 640;
/// The largest height (px) of animations: taller specimens are drawn narrower.
pub const MAX_ANIMATION_HEIGHT: u32 = 720;

struct Animation {
    path: PathBuf,
    style: Style,
    writer: Option<GifWriter>,
    seen: usize,
    broken: bool,
    /// The last frame not drawn (skipped by `every`), drawn at the end.
    skipped: Option<Scene>,
}

/// Draws every `every`-th record point of each case (and the first with a broken bond,
/// and the last) into an animated GIF, `FILE_STEM_CASE.gif` beside `FILE`.
pub struct AnimationObserver {
    file: PathBuf,
    every: usize,
    cases: PerCase<Animation>,
}

impl AnimationObserver {
    /// Animates into files named after `file`, every `every`-th frame.
    pub fn new(file: impl Into<PathBuf>, every: usize) -> Self {
        AnimationObserver { file: file.into(), every: every.max(1), cases: PerCase::default() }
    }

    /// The file a case goes to.
    pub fn path_for(&self, case: &str) -> PathBuf {
        let stem = self.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "run".into());
        self.file.with_file_name(format!("{stem}_{case}.gif"))
    }

    /// Finishes every GIF: the files and their frame counts.
    pub fn finish(&self) -> Result<Vec<(PathBuf, usize)>> {
        let mut out = Vec::new();
        for (_, mut a) in self.cases.drain() {
            if let Some(scene) = a.skipped.take() {
                a.draw(&scene)?;
            }
            if let Some(w) = a.writer.take() {
                out.push((a.path.clone(), w.finish(250)?));
            }
        }
        Ok(out)
    }
}

impl Animation {
    fn draw(&mut self, scene: &Scene) -> Result<()> {
        // The view is fixed for the whole run, so that the picture does not jump; it only
        // grows when the specimen leaves it.
        let extent = scene.extent();
        match (self.style.view, extent) {
            (None, Some(e)) => self.style.view = Some(e.padded(0.15, 0.06)),
            (Some(v), Some(e)) if !v.contains(&e) => self.style.view = Some(v.union(&e.padded(0.03, 0.03))),
            _ => {}
        }
        if self.writer.is_none() {
            let (mut w, mut h) = super::image_size(scene, &self.style);
            // A tall specimen is drawn narrower, so that frames stay small to store and view.
            if h > MAX_ANIMATION_HEIGHT {
                self.style.width = (w * MAX_ANIMATION_HEIGHT / h).max(420);
                (w, h) = super::image_size(scene, &self.style);
            }
            self.style.height = Some(h);
            if let Some(dir) = self.path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
            }
            self.writer = Some(GifWriter::create(&self.path, w, h, 10)?);
        }
        let (_, _, rgb) = render_rgb(scene, &self.style);
        self.writer.as_mut().map(|w| w.push_rgb(&rgb)).unwrap_or(Ok(()))
    }
}

impl Observer for AnimationObserver {
    fn observe(&self, frame: &Frame<'_>) -> Result<()> {
        let name = case_name(frame);
        let state = self.cases.get(&name, || {
            Ok(Animation {
                path: self.path_for(frame.case),
                style: Style { width: ANIMATION_WIDTH, ..Style::default() },
                writer: None,
                seen: 0,
                broken: false,
                skipped: None,
            })
        })?;
        let mut a = state.lock().unwrap_or_else(|e| e.into_inner());
        let scene = Scene::from_frame(frame);
        let first_break = !a.broken && !frame.world.bonds.breaks.is_empty();
        a.broken |= first_break;
        if a.seen % self.every == 0 || first_break {
            // The moment before the first break, too, even if it was to be skipped.
            if let Some(before) = a.skipped.take().filter(|_| first_break) {
                a.draw(&before)?;
            }
            a.skipped = None;
            a.draw(&scene)?;
        } else {
            a.skipped = Some(scene);
        }
        a.seen += 1;
        Ok(())
    }
}

#[derive(Default)]
struct Stills {
    broken: bool,
    /// The frame before, to show the moment before the first break.
    last: Option<Scene>,
    written: Vec<PathBuf>,
}

/// PNG and SVG stills of each case: at the start, at the last record point before the
/// first broken bond (the bag at its tightest), at the first with one, and at the end, as
/// `DIR/TEST_CASE_{start,prebreak,break,end}.{png,svg}`.
pub struct SnapshotObserver {
    dir: PathBuf,
    cases: PerCase<Stills>,
}

impl SnapshotObserver {
    /// Stills into `dir`.
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        SnapshotObserver { dir: dir.into(), cases: PerCase::default() }
    }

    fn save(&self, scene: &Scene, name: &str, what: &str) -> Result<Vec<PathBuf>> {
        std::fs::create_dir_all(&self.dir).map_err(|e| Error::io(&self.dir, e))?;
        let style = Style::default();
        let png = self.dir.join(format!("{name}_{what}.png"));
        let svg = png.with_extension("svg");
        save_png(scene, &style, &png)?;
        save_svg(scene, &style, &svg)?;
        Ok(vec![png, svg])
    }

    /// Writes the last states: every file written.
    pub fn finish(&self) -> Result<Vec<PathBuf>> {
        let mut out = Vec::new();
        for (name, mut s) in self.cases.drain() {
            if let Some(scene) = s.last.take() {
                s.written.extend(self.save(&scene, &name, "end")?);
            }
            out.extend(s.written);
        }
        Ok(out)
    }
}

impl Observer for SnapshotObserver {
    fn observe(&self, frame: &Frame<'_>) -> Result<()> {
        let name = case_name(frame);
        let state = self.cases.get(&name, || Ok(Stills::default()))?;
        let mut s = state.lock().unwrap_or_else(|e| e.into_inner());
        let scene = Scene::from_frame(frame);
        if s.last.is_none() {
            let w = self.save(&scene, &name, "start")?;
            s.written.extend(w);
        }
        if !s.broken && !frame.world.bonds.breaks.is_empty() {
            s.broken = true;
            if let Some(before) = &s.last {
                let w = self.save(before, &name, "prebreak")?;
                s.written.extend(w);
            }
            let w = self.save(&scene, &name, "break")?;
            s.written.extend(w);
        }
        s.last = Some(scene);
        Ok(())
    }
}

/// Which pictures a lab test writes while it runs (the command line's `--vtk`, `--animate`,
/// `--snapshots`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PictureOptions {
    /// Folder of the VTK series.
    pub vtk: Option<PathBuf>,
    /// Every how many record points a VTK state is saved.
    pub vtk_every: usize,
    /// How the VTK files store their arrays.
    pub vtk_format: VtkFormat,
    /// Base name of the animations.
    pub animate: Option<PathBuf>,
    /// Every how many record points a frame is drawn.
    pub animate_every: usize,
    /// Folder of the stills.
    pub snapshots: Option<PathBuf>,
}

/// The attached observers, to be finished after the run.
#[derive(Default)]
pub struct Pictures {
    vtk: Option<Arc<VtkObserver>>,
    animation: Option<Arc<AnimationObserver>>,
    snapshots: Option<Arc<SnapshotObserver>>,
}

impl PictureOptions {
    /// The same options with `tag` (an engine name, when a run compares engines) in every
    /// path, so that runs do not overwrite each other's files.
    pub fn tagged(&self, tag: &str) -> PictureOptions {
        let mut o = self.clone();
        o.vtk = o.vtk.map(|d| d.join(tag));
        o.snapshots = o.snapshots.map(|d| d.join(tag));
        o.animate = o.animate.map(|f| {
            let stem = f.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            f.with_file_name(format!("{stem}_{tag}.gif"))
        });
        o
    }

    /// Adds the asked-for observers to `observers`.
    pub fn attach(&self, observers: &mut Observers) -> Pictures {
        let mut p = Pictures::default();
        if let Some(d) = &self.vtk {
            let o = Arc::new(VtkObserver::new(d, self.vtk_every, self.vtk_format));
            observers.push(o.clone());
            p.vtk = Some(o);
        }
        if let Some(f) = &self.animate {
            let o = Arc::new(AnimationObserver::new(f, self.animate_every));
            observers.push(o.clone());
            p.animation = Some(o);
        }
        if let Some(d) = &self.snapshots {
            let o = Arc::new(SnapshotObserver::new(d));
            observers.push(o.clone());
            p.snapshots = Some(o);
        }
        p
    }
}

impl Pictures {
    /// Finishes the files of every case seen so far and prints what was written. Call it
    /// after the runs (more runs may follow with the same observers; they start new files).
    pub fn finish(&self) -> Result<()> {
        if let Some(v) = &self.vtk {
            for (pvd, n) in v.finish() {
                let parts = pvd.with_extension("").display().to_string();
                crate::errln!(
                    "VTK series: {} ({n} states; one part each in {parts}_{{{}}}.pvd)",
                    pvd.display(),
                    PARTS.join(",")
                );
            }
        }
        if let Some(a) = &self.animation {
            for (path, n) in a.finish()? {
                crate::errln!("animation: {} ({n} frames, {})", path.display(), size_text(&path));
            }
        }
        if let Some(s) = &self.snapshots {
            for path in s.finish()? {
                crate::errln!("snapshot: {}", path.display());
            }
        }
        Ok(())
    }
}

fn size_text(path: &Path) -> String {
    match std::fs::metadata(path) {
        Ok(m) if m.len() >= 1 << 20 => format!("{:.1} MB", m.len() as f64 / (1u64 << 20) as f64),
        Ok(m) => format!("{} kB", m.len() / 1024),
        Err(_) => "?".into(),
    }
}
