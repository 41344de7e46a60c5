//! The lab tests as commands (`soilbag soil-biaxial`, ...), which the examples of the same
//! names run too: the paper's four, and the stacked shear and the wall beyond it.

use std::path::{Path, PathBuf};

use clap::Parser;

use super::options::{parse_engine, parse_kpa, parse_preset, parse_seconds, Engines, PictureArgs};
use super::{CliError, CliResult, Runnable};
use crate::engine::EngineKind;
use crate::lab::bag_friction::{run_friction, write_friction_outputs, BagFriction};
use crate::lab::bag_tensile::{run_tensile, write_tensile_outputs, BagTensile};
use crate::lab::checkpoint::DEFAULT_SECONDS;
use crate::lab::context::RunContext;
use crate::lab::soil_biaxial::{run_biaxial, write_biaxial_outputs, BiaxialSummary, SoilBiaxial};
use crate::lab::soilbag::{
    read_soilbag_summary, run_soilbag_with_contrast, SoilPhi, Soilbag, SoilbagConfig, SoilbagSummary,
};
use crate::lab::soilbag_wall::{run_wall, write_wall_outputs, SoilbagWall};
use crate::lab::stacked_shear::{run_stacked, write_stacked_outputs, StackedShear};
use crate::lab::{LabTest, Preset};
use crate::output::write_json;

/// The paper campaign's soil test, whose friction angles the paper preset's theory lines take.
pub const COMMITTED_SOIL_SUMMARY: &str = "validation/paper/soil_biaxial/reference/summary.json";

/// How an output folder stands for a command's run.
#[derive(Debug, PartialEq)]
enum Claim {
    /// Run (anew, or on from its checkpoints).
    Run,
    /// The run there is finished: nothing to compute.
    Finished,
}

/// Makes `dir` ready for a run of `cfg`, which `config.json` there records: refuses earlier
/// results unless `force`, and unfinished checkpoints unless `resume` with the same
/// configuration; `resume` on a finished run (its `summary.json` and no checkpoints) is
/// [`Claim::Finished`]. A folder that holds only the record of a run that did not finish
/// (no results, no checkpoints) is run again, with a note.
fn claim(dir: &Path, cfg: &impl serde::Serialize, force: bool, resume: bool) -> Result<Claim, CliError> {
    let (config_file, checkpoints, summary) =
        (dir.join("config.json"), dir.join("checkpoints"), dir.join("summary.json"));
    let cfg_text = serde_json::to_string_pretty(cfg).map_err(|e| CliError::file(e.to_string()))?;
    if resume {
        let held = std::fs::read_to_string(&config_file).map_err(|_| {
            CliError::input(format!("{}: nothing to resume (no config.json); run without --resume", dir.display()))
        })?;
        if held.trim_end() != cfg_text.trim_end() {
            return Err(CliError::input(format!(
                "{}: the run there had other settings ({}); resume it with the options it was started with, or \
                 start a new one with --force or --out DIR",
                dir.display(),
                config_file.display()
            )));
        }
        return Ok(if summary.exists() && !checkpoints.exists() { Claim::Finished } else { Claim::Run });
    }
    if summary.exists() && !force {
        return Err(CliError::input(format!(
            "{}: the output folder already holds results ({}); pass --force to overwrite them, --resume to see \
             them, or --out DIR for another folder",
            dir.display(),
            summary.display()
        )));
    }
    if checkpoints.exists() {
        if !force {
            return Err(CliError::input(format!(
                "{}: holds the checkpoints of an unfinished run; pass --resume to continue it, --force to start \
                 again, or --out DIR for another folder",
                dir.display()
            )));
        }
        std::fs::remove_dir_all(&checkpoints).map_err(|e| CliError::file(format!("{}: {e}", checkpoints.display())))?;
    } else if config_file.exists() && !summary.exists() {
        eprintln!("{}: holds only the record of a run that did not finish; running again there", dir.display());
    }
    std::fs::create_dir_all(dir).map_err(|e| CliError::file(format!("{}: {e}", dir.display())))?;
    write_json(&config_file, cfg)?;
    Ok(Claim::Run)
}

/// A finished run's checkpoints would only resume a finished run: they go.
fn finished(dir: &Path) {
    let _ = std::fs::remove_dir_all(dir.join("checkpoints"));
}

/// Prints the main results of test `T`'s finished run in `dir` (its headline keys).
fn print_finished<T: LabTest>(dir: &Path) -> CliResult {
    let s = T::table_summary(&T::read_summary(dir)?);
    println!("{}: the run there is finished, nothing to compute; its results:", dir.display());
    for key in T::HEADLINE {
        println!("  {key} = {}", s.get(*key).map_or_else(|| "-".to_string(), |v| v.to_string()));
    }
    Ok(())
}

/// The options every lab-test command shares.
#[derive(Debug, clap::Args)]
pub struct LabArgs {
    /// The engine.
    #[arg(long, default_value = "reference", value_parser = parse_engine)]
    pub engine: EngineKind,
    /// The paper's test, or a small quick one (seconds to minutes).
    #[arg(long, default_value = "paper", value_parser = parse_preset)]
    pub preset: Preset,
    /// Output folder [default: out/TEST, e.g. out/bag_tensile].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Overwrite the results (and checkpoints) of an earlier run in the output folder.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Continue an interrupted run in the output folder from its checkpoints (same options;
    /// the short bag tests start again); on a finished run, print its results.
    #[arg(long)]
    pub resume: bool,
    /// Wall time between checkpoints of a long test (s); 0 checkpoints at every record.
    #[arg(long, value_name = "S", default_value_t = DEFAULT_SECONDS, value_parser = parse_seconds)]
    pub checkpoint_seconds: f64,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// Pictures while it runs.
    #[command(flatten)]
    pub pictures: PictureArgs,
}

impl LabArgs {
    /// The output folder (`--out` or `out/TEST`) claimed for `cfg` and the run context of
    /// test `T` there (checkpoints and the wall-speed guard for a long test); `None` when
    /// `--resume` finds the run finished (its results printed).
    fn start<T: LabTest>(&self, cfg: &T::Config) -> Result<Option<(PathBuf, RunContext)>, CliError> {
        let dir = self.out.clone().unwrap_or_else(|| PathBuf::from("out").join(T::NAME));
        if claim(&dir, cfg, self.force, self.resume)? == Claim::Finished {
            print_finished::<T>(&dir)?;
            return Ok(None);
        }
        let mut ctx = RunContext { quiet: self.quiet, ..RunContext::default() };
        if T::CHECKPOINTED {
            ctx = ctx.checkpointed(&dir.join("checkpoints"), self.checkpoint_seconds);
        }
        Ok(Some((dir, ctx)))
    }
}

/// The soil biaxial test of the paper (§2.1, Figs. 1-3): four confining pressures, the s-t
/// fit and the friction angle.
#[derive(Debug, Parser)]
pub struct SoilBiaxialArgs {
    /// The options of every lab test.
    #[command(flatten)]
    pub lab: LabArgs,
    /// Start from this packing instead of packing one: a CSV with columns x, y, r (m) found
    /// by name, other columns ignored (every run writes its own as packing.csv); the box is
    /// the disks' bounding box.
    #[arg(long, value_name = "FILE.csv")]
    pub packing: Option<PathBuf>,
}

impl Runnable for SoilBiaxialArgs {
    fn run(self) -> CliResult {
        let a = &self.lab;
        let mut cfg = SoilBiaxial::preset(a.preset, a.engine);
        cfg.specimen.packing = self.packing.as_ref().map(|p| p.display().to_string());
        let Some((out, mut ctx)) = a.start::<SoilBiaxial>(&cfg)? else { return Ok(()) };
        let out = &out;
        let pictures = a.pictures.options().attach(&mut ctx.observers);
        eprintln!(
            "soil biaxial test, {} preset, {} engine, pressures {:?} kPa -> {}",
            cfg.preset,
            a.engine.name(),
            cfg.confining_kpa,
            out.display()
        );
        let r = run_biaxial(&cfg, &ctx, Some(out))?;
        pictures.finish()?;
        write_biaxial_outputs(&r, out)?;
        finished(out);
        println!("{} disks, porosity {:.4}, dt {:.3e} s", r.n_particles, r.porosity, r.dt);
        println!("{:>8} {:>10} {:>10} {:>10} {:>9}", "p (kPa)", "peak t", "final t", "final s", "I");
        for c in &r.curves {
            println!(
                "{:>8} {:>10.2} {:>10.2} {:>10.2} {:>9.1e}",
                c.confining_kpa, c.peak_deviator_kpa, c.final_deviator_kpa, c.final_mean_kpa, c.inertial_number
            );
        }
        println!(
            "sin(phi) = {:.4} (paper 0.273), phi = {:.2} deg (paper 15.84), R2 = {:.4}",
            r.sin_phi, r.phi_deg, r.fit_r2
        );
        println!("wall time {:.1} s; outputs in {}", r.wall_seconds, out.display());
        Ok(())
    }
}

/// The bag tensile test (Fig. 4): a strip of overlapping bonded disks pulled to failure; its
/// stiffness against the analytic one and its strength.
#[derive(Debug, Parser)]
pub struct BagTensileArgs {
    /// The options of every lab test.
    #[command(flatten)]
    pub lab: LabArgs,
}

impl Runnable for BagTensileArgs {
    fn run(self) -> CliResult {
        let a = &self.lab;
        let cfg = BagTensile::preset(a.preset, a.engine);
        let Some((out, mut ctx)) = a.start::<BagTensile>(&cfg)? else { return Ok(()) };
        let pictures = a.pictures.options().attach(&mut ctx.observers);
        let r = run_tensile(&cfg, &ctx)?;
        pictures.finish()?;
        write_tensile_outputs(&r, &out)?;
        finished(&out);
        println!("bag tensile test, {} engine, preset {}", a.engine.name(), a.preset.name());
        println!("  strip: {} disks, spacing {:.3e} m, length {:.4} m", r.disks, r.spacing, r.initial_length);
        println!(
            "  pull {:.2e} m/s per end; wave crosses the strip {:.0} times per unit strain; dt = {:.3e} s, {} steps",
            cfg.pull_speed, r.wave_crossings_per_unit_strain, r.dt, r.steps
        );
        println!(
            "  stiffness {:.3} N/m (analytic {:.3} N/m, {:+.3e} relative), R^2 = {:.8}",
            r.stiffness,
            r.analytic_stiffness,
            (r.stiffness - r.analytic_stiffness) / r.analytic_stiffness,
            r.linearity_r2
        );
        println!(
            "  strength {:.3} N/m at strain {:.5}; {} bond(s) broken; premature: {}",
            r.strength, r.strain_at_break, r.bonds_broken, r.premature_break
        );
        println!("  reaction vs bond force: max mismatch {:.2e} of the strength", r.max_reaction_bond_mismatch);
        println!("  wall time {:.2} s; outputs in {}", r.wall_seconds, out.display());
        Ok(())
    }
}

/// The interface friction test of two bag layers (Figs. 5-6): overlapping against
/// non-overlapping bag disks.
#[derive(Debug, Parser)]
pub struct BagFrictionArgs {
    /// The options of every lab test.
    #[command(flatten)]
    pub lab: LabArgs,
}

impl Runnable for BagFrictionArgs {
    fn run(self) -> CliResult {
        let a = &self.lab;
        let cfg = BagFriction::preset(a.preset, a.engine);
        let Some((out, mut ctx)) = a.start::<BagFriction>(&cfg)? else { return Ok(()) };
        let pictures = a.pictures.options().attach(&mut ctx.observers);
        let r = run_friction(&cfg, &ctx)?;
        pictures.finish()?;
        write_friction_outputs(&r, &out)?;
        finished(&out);
        println!(
            "bag interface friction, {} engine, preset {} (forces in N per metre of thickness)",
            a.engine.name(),
            a.preset.name()
        );
        for s in &r.series {
            println!("  {:?}:", s.bag);
            for (f, p) in s.fn_n.iter().zip(&s.fs_peak_n) {
                println!("    Fn = {f:6.2} N/m  peak Fs = {p:8.4} N/m  Fs/Fn = {:.4}", p / f);
            }
            println!(
                "    mu_eff = {:.4} (through origin, R^2 = {:.5}); free line: Fs = {:.4} + {:.4} Fn (R^2 = {:.5})",
                s.mu_eff, s.r2, s.line_intercept, s.line_slope, s.line_r2
            );
        }
        let broken: usize = r.runs.iter().map(|x| x.bonds_broken).sum();
        let on = r.runs.iter().all(|x| x.upper_stayed_on_lower);
        println!("  bonds broken: {broken}; upper strip stayed on the lower one: {on}");
        println!("  wall time {:.1} s; outputs in {}", r.wall_seconds, out.display());
        Ok(())
    }
}

/// Beyond the paper: two stacked soilbags under a vertical stress, the upper one pushed over
/// the lower one; peak and residual interface friction of overlapping and non-overlapping
/// bags, and their envelopes.
#[derive(Debug, Parser)]
pub struct StackedShearArgs {
    /// The options of every lab test.
    #[command(flatten)]
    pub lab: LabArgs,
}

impl Runnable for StackedShearArgs {
    fn run(self) -> CliResult {
        let a = &self.lab;
        let cfg = StackedShear::preset(a.preset, a.engine);
        let Some((out, mut ctx)) = a.start::<StackedShear>(&cfg)? else { return Ok(()) };
        let pictures = a.pictures.options().attach(&mut ctx.observers);
        let r = run_stacked(&cfg, &ctx, Some(&out))?;
        pictures.finish()?;
        write_stacked_outputs(&r, &out)?;
        finished(&out);
        println!(
            "stacked soilbags in shear, {} engine, preset {} (stresses over the bags' width as built)",
            a.engine.name(),
            a.preset.name()
        );
        for s in &r.series {
            println!("  {}:", s.bag.name());
            for c in r.curves.iter().filter(|c| c.bag == s.bag) {
                if let Some(b) = &c.burst {
                    println!("    sigma_v = {:6.2} kPa  burst while loaded: {}", c.sigma_v_target_kpa, b.describe());
                    continue;
                }
                println!(
                    "    sigma_v = {:6.2} kPa  peak tau/sigma_v = {:.4} at {:.2} mm  residual {:.4}  sank {:.2} mm",
                    c.sigma_v_target_kpa,
                    c.peak_tau_over_sigma,
                    1e3 * c.displacement_at_peak_m,
                    c.residual_tau_over_sigma,
                    1e3 * c.settlement_m
                );
            }
            println!(
                "    envelope: peak {:.2} deg (R^2 = {:.4}), residual {:.2} deg; peaks' line c = {:.3} kPa, phi = {:.2} \
                 deg (R^2 = {:.4})",
                s.friction_angle_deg,
                s.friction_r2,
                s.residual_friction_angle_deg,
                s.coulomb_cohesion_kpa,
                s.coulomb_friction_angle_deg,
                s.coulomb_r2
            );
        }
        println!(
            "  interface mu = {}; wall time {:.1} s; outputs in {}",
            cfg.interface_mu,
            r.wall_seconds,
            out.display()
        );
        Ok(())
    }
}

/// Beyond the paper: a wall of soilbags (three courses of three) loaded by a top plate;
/// how the load spreads through it, and what one machine takes to run it. For a run that
/// checkpoints, use `soilbag run soilbag_wall_paper`.
#[derive(Debug, Parser)]
pub struct SoilbagWallArgs {
    /// The options of every lab test.
    #[command(flatten)]
    pub lab: LabArgs,
}

impl Runnable for SoilbagWallArgs {
    fn run(self) -> CliResult {
        let a = &self.lab;
        let cfg = SoilbagWall::preset(a.preset, a.engine);
        let Some((out, mut ctx)) = a.start::<SoilbagWall>(&cfg)? else { return Ok(()) };
        let pictures = a.pictures.options().attach(&mut ctx.observers);
        let r = run_wall(&cfg, &ctx, Some(&out))?;
        pictures.finish()?;
        write_wall_outputs(&r, &out)?;
        finished(&out);
        println!(
            "a {} x {} wall of soilbags, {} engine, preset {} (stresses over the wall's width as built)",
            cfg.rows,
            cfg.columns,
            a.engine.name(),
            a.preset.name()
        );
        for c in &r.cases {
            let state = match (c.settled, c.burst) {
                (_, Some((row, column))) => format!("a bag burst (course {row}, place {column})"),
                (true, _) => "settled".to_string(),
                _ => "not settled".to_string(),
            };
            println!(
                "  sigma_v = {:.2} kPa: {state} after {} steps, sank {:.2} mm; {} disks at {:.3e} particle-steps/s \
                 (build {:.0} s, loading {:.0} s)",
                c.sigma_v_target_kpa,
                c.loading_steps,
                1e3 * c.settlement_m,
                c.disks,
                c.particle_steps_per_second,
                c.build_seconds,
                c.loading_seconds
            );
            for row in (0..cfg.rows).rev() {
                let t: Vec<String> =
                    c.bags.iter().filter(|b| b.row == row).map(|b| format!("{:6.1}", b.mean_tension_n_per_m)).collect();
                println!("    course {row}: mean skin tension {} N/m", t.join(" "));
            }
        }
        println!("  wall time {:.1} s; outputs in {}", r.wall_seconds, out.display());
        Ok(())
    }
}

/// The main job: biaxial compression of the paper's soilbag (§4, Figs. 8-10), its strength
/// at the first bond break beside the Matsuoka-Liu theory, and the same soil without a bag.
/// Checkpoints as it goes: an interrupted run continues with `--resume`.
#[derive(Debug, Parser)]
pub struct SoilbagArgs {
    /// The engine, or both one after the other.
    #[arg(long, value_enum, default_value = "rapier")]
    pub engine: Engines,
    /// Confining pressures (kPa), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "50", value_parser = parse_kpa)]
    pub confining: Vec<f64>,
    /// The paper's soilbag, or a small quick one (minutes, not converged).
    #[arg(long, default_value = "paper", value_parser = parse_preset)]
    pub preset: Preset,
    /// Output folder (one subfolder per engine).
    #[arg(long, default_value = "out/soilbag_biaxial")]
    pub out: PathBuf,
    /// The soil test's summary.json whose friction angle per pressure the theory lines take
    /// [default for the paper preset: the committed campaign's soil test, if present].
    #[arg(long, value_name = "FILE")]
    pub soil_summary: Option<PathBuf>,
    /// Overwrite the results (and checkpoints) of an earlier run in the output folder.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Continue an interrupted run in the output folder from its checkpoints (same options);
    /// on a finished run, print its results.
    #[arg(long)]
    pub resume: bool,
    /// Wall time between checkpoints (s); 0 checkpoints at every record.
    #[arg(long, value_name = "S", default_value_t = DEFAULT_SECONDS, value_parser = parse_seconds)]
    pub checkpoint_seconds: f64,
    /// Start at once, without first building each case and timing a few hundred of its
    /// steps to print what the run will do and how long it should take.
    #[arg(long)]
    pub no_estimate: bool,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// Pictures while it runs.
    #[command(flatten)]
    pub pictures: PictureArgs,
}

/// Reads the friction angles of a soil test's `summary.json`.
pub fn read_soil_summary(path: &Path) -> Result<BiaxialSummary, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| CliError::file(format!("{}: {e}", path.display())))?;
    serde_json::from_str(&text)
        .map_err(|e| CliError::input(format!("{}: not a soil biaxial test's summary.json: {e}", path.display())))
}

impl Runnable for SoilbagArgs {
    fn run(self) -> CliResult {
        let soil_summary = self.soil_summary.clone().or_else(|| {
            let committed = Path::new(COMMITTED_SOIL_SUMMARY);
            (self.preset == Preset::Paper && committed.exists()).then(|| committed.to_path_buf())
        });
        let soil = match &soil_summary {
            Some(path) => {
                let s = read_soil_summary(path)?;
                eprintln!(
                    "soil friction angles from {} (phi = {:.2} deg over all pressures)",
                    path.display(),
                    s.phi_deg
                );
                Some(s)
            }
            None => None,
        };
        let engines = self.engine.list();
        let several = engines.len() > 1;
        for engine in engines {
            let mut cfg = Soilbag::preset(self.preset, engine);
            cfg.confining_kpa = self.confining.clone();
            if let Some(s) = &soil {
                cfg.soil_phi = SoilPhi::from_biaxial(s);
            }
            let out = self.out.join(engine.name());
            if claim(&out, &cfg, self.force, self.resume)? == Claim::Finished {
                println!("{}: the run there is finished, nothing to compute; its results:", out.display());
                let nobag = read_soilbag_summary(&out.join("no_bag"))?;
                print_soilbag_table(&cfg, &read_soilbag_summary(&out)?, &nobag);
                continue;
            }
            let mut ctx = RunContext { quiet: self.quiet, ..RunContext::default() }
                .checkpointed(&out.join("checkpoints"), self.checkpoint_seconds);
            let options = self.pictures.options();
            let options = if several { options.tagged(engine.name()) } else { options };
            let pics = options.attach(&mut ctx.observers);
            eprintln!(
                "soilbag biaxial test: {} preset, {} engine, B = {} m, H = {} m, sigma2 = {:?} kPa, strain rate \
                 {} /s; outputs in {}{}",
                cfg.preset,
                engine.name(),
                cfg.bag_b,
                cfg.bag_h,
                cfg.confining_kpa,
                cfg.loading.strain_rate,
                out.display(),
                if self.resume { " (resumed from its checkpoints)" } else { "" }
            );
            if !self.no_estimate && !self.resume {
                print_estimates(&cfg, engine)?;
            }
            let extra = soil.as_ref().map(|s| (s.phi_deg, "measured"));
            let (bagged, nobag) = run_soilbag_with_contrast(&cfg, &ctx, &out, extra)?;
            pics.finish()?;
            finished(&out);
            print_soilbag_table(&cfg, &bagged.summary(), &nobag.summary());
        }
        Ok(())
    }
}

/// Prints what each case of the soilbag run and its contrast will do, and how long it
/// should take here (see [`crate::lab::plan`]).
fn print_estimates(cfg: &SoilbagConfig, engine: crate::engine::EngineKind) -> CliResult {
    use crate::lab::plan::{estimate, human_duration, reset_peak_memory};
    eprintln!("what it will do (each case built and timed for a few hundred steps here; --no-estimate skips this):");
    let mut plan = cfg.clone();
    plan.contrast = true;
    let (mut total, mut longest) = (0.0f64, 0.0f64);
    reset_peak_memory();
    for case in Soilbag::plan(&plan)? {
        let e = estimate(&case, engine)?;
        eprintln!("  {}: {}", e.label, e.details());
        total += e.seconds;
        longest = longest.max(e.seconds);
    }
    // Every case runs on a thread of its own, side by side.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    eprintln!(
        "  in all about {} of one core; side by side on this machine's {cores} cores about {}, now",
        human_duration(total),
        human_duration(longest.max(total / cores as f64))
    );
    Ok(())
}

/// Prints the soilbag run's table from its summaries, the bagged specimen's and its
/// contrast's: what a finished run reports again on `--resume`.
fn print_soilbag_table(cfg: &SoilbagConfig, s: &SoilbagSummary, nobag: &SoilbagSummary) {
    println!(
        "\n{} engine, {} preset: {} soil disks, {} bag disks, dt = {:.3e} s{}",
        cfg.engine.name(),
        cfg.preset,
        s.n_soil_particles,
        s.n_bag_particles,
        s.dt_s,
        if s.density_scaling { " (bag density scaled)" } else { "" }
    );
    println!(
        "{:>9} {:>9} {:>9} {:>8} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>9} {:>9}",
        "s2 target", "s2", "s1", "s1 peak", "(a)", "(b)", "(c)", "(d)", "strain", "B x H", "mean T", "no bag s1"
    );
    for k in 0..s.confining_kpa.len() {
        println!(
            "{:>9} {:>9.2} {:>9.2} {:>8.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>8.4} {:>8} {:>9.1} {:>9.2}{}",
            s.confining_kpa[k],
            s.sigma2_at_break_kpa[k],
            s.sigma1_at_break_kpa[k],
            s.sigma1_peak_kpa[k],
            s.theory_sigma1_at_measured_sigma2_kpa[k],
            s.theory_soil_phi_kpa[k],
            s.theory_failure_geometry_kpa[k],
            s.theory_measured_tension_kpa[k],
            s.axial_strain_at_break[k],
            format!("{:.3}x{:.3}", s.bag_b_at_break_m[k], s.bag_h_at_break_m[k]),
            s.mean_tension_at_break_n_per_m[k],
            nobag.sigma1_peak_kpa[k],
            if s.broke[k] { "" } else { "  (bag did not break)" }
        );
    }
    println!(
        "stresses in kPa, B and H in m, T in N/m; s1 and s2 averaged over {} of axial strain before the first bond \
         break; theory (a) paper phi, B x H as built; (b) soil test phi at that pressure ({}); (c) as (b), B x H at \
         the break; (d) as (c), the mean tension for T",
        cfg.strength_window, s.phi_source
    );
    println!(
        "theory with phi = {} deg (Kp = {:.3}); wall time {:.1} s",
        s.phi_deg_used,
        s.kp,
        s.wall_seconds + nobag.wall_seconds
    );
}
