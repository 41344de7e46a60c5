//! `compare`: one scene on both engines side by side, and how far they drift apart.
//!
//! The scene is [`crate::scenes::biaxial_box`]: a hexagonally packed box compressed by its
//! top wall, side walls on servo control, with a bonded chain on top. Every `--every` steps
//! it prints and records the largest position and bond-force differences, the wall stresses
//! of each engine and each engine's wall time, into `compare_engines.csv` and
//! `compare_engines.png`. `--bench` instead times a dense box of `--n` disks on both engines.

use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;

use super::options::parse_count;
use super::{CliError, CliResult, Runnable};
use crate::model::WallControl;
use crate::plot::{save_multi_png, LegendPosition, LinePlot};
use crate::scenes::{biaxial_box, dense_box};
use crate::{vec2, Engine, EngineKind, Model, RapierEngine, ReferenceEngine};

type Res<T> = std::result::Result<T, CliError>;

/// One scene on both engines side by side: differences in positions, wall stresses and bond
/// forces over time.
#[derive(Debug, Parser)]
pub struct CompareArgs {
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/compare_engines", value_parser = super::options::parse_out_dir)]
    pub out: PathBuf,
    /// Steps to run.
    #[arg(long, value_name = "N", default_value = "6000")]
    pub steps: u64,
    /// Steps between records.
    #[arg(long, value_name = "N", default_value = "200", value_parser = parse_count, allow_negative_numbers = true)]
    pub every: usize,
    /// Columns of disks in the box.
    #[arg(long, value_name = "C", default_value = "20", value_parser = parse_count, allow_negative_numbers = true)]
    pub cols: usize,
    /// Rows of disks in the box.
    #[arg(long, value_name = "R", default_value = "15", value_parser = parse_count, allow_negative_numbers = true)]
    pub rows: usize,
    /// Without the bonded chain on top.
    #[arg(long)]
    pub no_chain: bool,
    /// Time a dense box on both engines instead.
    #[arg(long)]
    pub bench: bool,
    /// Disks of the dense box of `--bench`.
    #[arg(long, value_name = "N", default_value = "5000", value_parser = parse_count, allow_negative_numbers = true)]
    pub n: usize,
    /// Timed steps of `--bench`.
    #[arg(long, value_name = "N", default_value = "500", value_parser = parse_count, allow_negative_numbers = true)]
    pub bench_steps: usize,
}

impl Runnable for CompareArgs {
    fn run(self) -> CliResult {
        if self.bench {
            bench(&self)
        } else {
            compare(&self)
        }
    }
}

fn io(e: impl std::fmt::Display) -> CliError {
    CliError::file(e.to_string())
}

/// The largest distance between the same disk in the two engines (m).
fn max_position_difference(a: &dyn Engine, b: &dyn Engine) -> f64 {
    let (pa, pb) = (&a.world().particles.pos, &b.world().particles.pos);
    pa.iter().zip(pb).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max)
}

/// The largest difference of a bond's normal or shear force (N/m).
fn max_bond_difference(a: &dyn Engine, b: &dyn Engine) -> f64 {
    let (ba, bb) = (&a.world().bonds, &b.world().bonds);
    let n = ba.fn_.iter().zip(&bb.fn_).map(|(x, y)| (x - y).abs());
    let s = ba.fs.iter().zip(&bb.fs).map(|(x, y)| (x - y).abs());
    n.chain(s).fold(0.0, f64::max)
}

fn compare(args: &CompareArgs) -> Res<()> {
    let model = biaxial_box(args.cols, args.rows, 7, 0.1, 2e5, !args.no_chain)?;
    let mut engines: [Box<dyn Engine>; 2] = [EngineKind::Reference.build(&model)?, EngineKind::Rapier.build(&model)?];
    let w = engines[0].world();
    crate::outln!(
        "{} disks, {} bonds, dt = {:.4e} s (critical estimate {:.4e} s), {} steps",
        w.particles.len(),
        w.bonds.len(),
        w.dt(),
        w.step_info.critical,
        args.steps
    );
    let names = ["bottom", "top", "left", "right"];
    crate::outln!(
        "{:>7} {:>10} {:>10} {:>10} | {:>11} {:>11} | {:>11} {:>11} | {:>9} {:>9}",
        "step",
        "time (s)",
        "max dx (m)",
        "max dF",
        "top ref",
        "top rapier",
        "left ref",
        "left rapier",
        "ref (s)",
        "rapier (s)"
    );
    std::fs::create_dir_all(&args.out).map_err(io)?;
    let csv_path = args.out.join("compare_engines.csv");
    let mut csv = csv::Writer::from_path(&csv_path).map_err(io)?;
    let mut header =
        vec!["step".to_string(), "time_s".into(), "max_position_diff_m".into(), "max_bond_force_diff".into()];
    for e in ["reference", "rapier"] {
        header.extend(names.iter().map(|n| format!("{n}_stress_{e}_pa")));
    }
    header.extend(["wall_time_reference_s".into(), "wall_time_rapier_s".into()]);
    csv.write_record(&header).map_err(io)?;

    let mut seconds = [0.0_f64; 2];
    let (mut stress, mut diff) = ([[Vec::new(), Vec::new()], [Vec::new(), Vec::new()]], Vec::new());
    let mut done = 0;
    while done < args.steps {
        let n = (args.every as u64).min(args.steps - done);
        for (k, e) in engines.iter_mut().enumerate() {
            let t0 = Instant::now();
            e.run(n)?;
            seconds[k] += t0.elapsed().as_secs_f64();
        }
        done += n;
        let (a, b) = (engines[0].as_ref(), engines[1].as_ref());
        let (dx, df) = (max_position_difference(a, b), max_bond_difference(a, b));
        let t = a.world().time;
        let s: Vec<[f64; 4]> =
            engines.iter().map(|e| std::array::from_fn(|w| e.world().wall_stress(w))).collect::<Vec<_>>();
        crate::outln!(
            "{done:>7} {t:>10.4e} {dx:>10.2e} {df:>10.2e} | {:>11.4e} {:>11.4e} | {:>11.4e} {:>11.4e} | {:>9.3} {:>9.3}",
            s[0][1], s[1][1], s[0][2], s[1][2], seconds[0], seconds[1]
        );
        let mut row = vec![done.to_string(), t.to_string(), dx.to_string(), df.to_string()];
        row.extend(s.iter().flatten().map(|v| v.to_string()));
        row.extend(seconds.iter().map(|v| v.to_string()));
        csv.write_record(&row).map_err(io)?;
        for k in 0..2 {
            stress[k][0].push((t, s[k][1]));
            stress[k][1].push((t, s[k][2]));
        }
        diff.push((t, dx));
    }
    csv.flush().map_err(io)?;
    for (k, e) in engines.iter().enumerate() {
        crate::outln!(
            "{:>9}: {:.3} s, {:.1} us per step",
            e.kind().name(),
            seconds[k],
            seconds[k] / args.steps.max(1) as f64 * 1e6
        );
    }
    let to_kpa = |v: &Vec<(f64, f64)>| v.iter().map(|&(t, s)| (t * 1e3, s * 1e-3)).collect::<Vec<_>>();
    // Each panel's legend beside it (a third wider each), where it covers no curve.
    let stresses = LinePlot::new("Wall stresses", "time (ms)", "stress (kPa)")
        .legend(LegendPosition::Right)
        .line("top, reference", to_kpa(&stress[0][0]))
        .dashed("top, rapier", to_kpa(&stress[1][0]))
        .line("left, reference", to_kpa(&stress[0][1]))
        .dashed("left, rapier", to_kpa(&stress[1][1]));
    let positions = LinePlot::new(
        "Largest position difference, rapier vs reference",
        "time (ms)",
        "max |x_rapier - x_reference| (m)",
    )
    .line_markers("max position difference", diff.iter().map(|&(t, d)| (t * 1e3, d)))
    .legend(LegendPosition::Right);
    let png = args.out.join("compare_engines.png");
    save_multi_png(&[stresses, positions], 2, &png, 2133, 600).map_err(io)?;
    crate::outln!("wrote {} and {}", csv_path.display(), png.display());
    Ok(())
}

/// Times `steps` steps of `e` after a short warm-up; returns microseconds per step.
fn time_engine(e: &mut dyn Engine, steps: u64) -> Res<f64> {
    e.run(20)?;
    let t0 = Instant::now();
    e.run(steps)?;
    Ok(t0.elapsed().as_secs_f64() / steps as f64 * 1e6)
}

fn bench(args: &CompareArgs) -> Res<()> {
    let (mut model, _) = dense_box(args.n, 1)?;
    model.walls[1].control = WallControl::Velocity(vec2(0.0, -0.05));
    let model: Model = model;
    let n = model.particles.len();
    crate::outln!("dense box of {n} disks, {} timed steps per engine", args.bench_steps as u64);
    let mut reference = ReferenceEngine::new(&model)?;
    let us_ref = time_engine(&mut reference, args.bench_steps as u64)?;
    crate::outln!(
        "reference: {us_ref:8.1} us/step, {:.3e} particle-steps/s ({} neighbour-list rebuilds)",
        n as f64 / us_ref * 1e6,
        reference.rebuilds()
    );
    let mut rapier = RapierEngine::new(&model)?;
    let us_rap = time_engine(&mut rapier, args.bench_steps as u64)?;
    let (pairs, wall_pairs) = rapier.candidate_pairs();
    crate::outln!(
        "rapier:    {us_rap:8.1} us/step, {:.3e} particle-steps/s ({pairs} + {wall_pairs} candidate pairs, {} detections, \
         skin {:.3e} m)",
        n as f64 / us_rap * 1e6,
        rapier.detections(),
        rapier.skin()
    );
    crate::outln!(
        "max position difference after {} steps: {:e} m; dt = {:.4e} s",
        args.bench_steps as u64 + 20,
        max_position_difference(&reference, &rapier),
        reference.world().dt()
    );
    Ok(())
}
