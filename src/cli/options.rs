//! Options that several commands share, with the value parsers that turn a bad value into a
//! message naming the option and what is allowed.

use std::path::PathBuf;

use clap::ValueEnum;

use crate::engine::EngineKind;
use crate::lab::Preset;
use crate::render::observers::PictureOptions;
use crate::render::vtk::VtkFormat;

/// `reference` or `rapier`.
pub fn parse_engine(s: &str) -> Result<EngineKind, String> {
    EngineKind::parse(s).map_err(|_| "allowed: reference or rapier".to_string())
}

/// `paper` or `quick`.
pub fn parse_preset(s: &str) -> Result<Preset, String> {
    Preset::parse(s).map_err(|_| "allowed: paper or quick".to_string())
}

/// A whole number >= 1.
pub fn parse_count(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err("allowed: a whole number >= 1".into()),
    }
}

/// A finite number of seconds >= 0.
pub fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err("allowed: a finite number of seconds >= 0".into()),
    }
}

/// A finite pressure > 0 (kPa).
pub fn parse_kpa(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err("allowed: a finite pressure in kPa > 0".into()),
    }
}

/// An output folder: a new one or an existing folder, not a file.
pub fn parse_out_dir(s: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(s);
    if p.exists() && !p.is_dir() {
        return Err("that is a file; allowed: a folder for the results (new, or an existing folder)".into());
    }
    Ok(p)
}

/// One engine or both, for the commands that can compare them.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum Engines {
    /// The Rapier-based engine.
    Rapier,
    /// The hand-written reference solver.
    Reference,
    /// Both, one after the other.
    Both,
}

impl Engines {
    /// The engines to run, in order.
    pub fn list(self) -> Vec<EngineKind> {
        match self {
            Engines::Rapier => vec![EngineKind::Rapier],
            Engines::Reference => vec![EngineKind::Reference],
            Engines::Both => vec![EngineKind::Reference, EngineKind::Rapier],
        }
    }
}

/// The pictures a lab test can write while it runs.
#[derive(Clone, Debug, Default, clap::Parser)]
pub struct PictureArgs {
    /// Write a VTK series (ParaView) of every case into this folder: TEST_CASE/*.vtp,
    /// TEST_CASE_PART.pvd for each part (disks, bonds, contacts, walls), TEST_CASE.pvd for all.
    #[arg(long, value_name = "DIR", help_heading = "Pictures")]
    pub vtk: Option<PathBuf>,
    /// Save every N-th record point in the VTK series.
    #[arg(long, value_name = "N", default_value = "1", value_parser = parse_count, allow_negative_numbers = true, help_heading = "Pictures")]
    pub vtk_every: usize,
    /// How the VTK files store their arrays: binary (zlib-compressed, base64; smaller and
    /// exact) or ascii (numbers as text).
    #[arg(long, value_name = "FORMAT", default_value = "binary", help_heading = "Pictures")]
    pub vtk_format: VtkFormat,
    /// Animate every case into a GIF named after this file (FILE_CASE.gif).
    #[arg(long, value_name = "FILE.gif", value_parser = parse_gif, help_heading = "Pictures")]
    pub animate: Option<PathBuf>,
    /// Draw every N-th record point into the animation.
    #[arg(long, value_name = "N", default_value = "1", value_parser = parse_count, allow_negative_numbers = true, help_heading = "Pictures")]
    pub animate_every: usize,
    /// Write PNG and SVG stills (start, before the first break, end) into this folder.
    #[arg(long, value_name = "DIR", help_heading = "Pictures")]
    pub snapshots: Option<PathBuf>,
}

fn parse_gif(s: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(s);
    match p.extension().and_then(|e| e.to_str()) {
        Some("gif") => Ok(p),
        _ => Err("the file name must end in .gif".into()),
    }
}

impl PictureArgs {
    /// The observers' options.
    pub fn options(&self) -> PictureOptions {
        PictureOptions {
            vtk: self.vtk.clone(),
            vtk_every: self.vtk_every,
            vtk_format: self.vtk_format,
            animate: self.animate.clone(),
            animate_every: self.animate_every,
            snapshots: self.snapshots.clone(),
        }
    }
}
