//! The main job as a command (`soilbag soilbag-biaxial`, the `soilbag_biaxial` example): the
//! paper's soilbag and its unbagged contrast on one or both engines, what it will do and how
//! long that should take, and its table beside the theory.

use std::path::{Path, PathBuf};

use clap::Parser;

use super::lab::{claim, default_out, finished, Claim};
use super::options::{parse_kpa, parse_out_dir, parse_preset, parse_seconds, Engines, PictureArgs};
use super::{CliError, CliResult, Runnable};
use crate::lab::checkpoint::DEFAULT_SECONDS;
use crate::lab::context::RunContext;
use crate::lab::soil_biaxial::BiaxialSummary;
use crate::lab::soilbag::{
    read_soilbag_summary, run_soilbag_with_contrast, SoilPhi, Soilbag, SoilbagConfig, SoilbagSummary,
};
use crate::lab::{LabTest, Preset};

/// The paper campaign's soil test, whose friction angles the paper preset's theory lines take.
pub const COMMITTED_SOIL_SUMMARY: &str = "validation/paper/soil_biaxial/reference/summary.json";

/// The main job: biaxial compression of the paper's soilbag (§4, Figs. 8-10), its strength
/// at the first bond break beside the Matsuoka-Liu theory, and the same soil without a bag.
/// Checkpoints as it goes: an interrupted run continues with `--resume`.
#[derive(Debug, Parser)]
pub struct SoilbagArgs {
    /// The engine, or both one after the other.
    #[arg(long, value_enum, default_value = "rapier")]
    pub engine: Engines,
    /// Confining pressures (kPa), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "50", value_parser = parse_kpa, allow_negative_numbers = true)]
    pub confining: Vec<f64>,
    /// The paper's soilbag, or a small quick one (minutes, not converged).
    #[arg(long, default_value = "paper", value_parser = parse_preset)]
    pub preset: Preset,
    /// Output folder, one subfolder per engine [default: out/soilbag_biaxial, or
    /// out/soilbag_biaxial_quick with --preset quick].
    #[arg(long, value_name = "DIR", value_parser = parse_out_dir)]
    pub out: Option<PathBuf>,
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
    #[arg(long, value_name = "S", default_value_t = DEFAULT_SECONDS, value_parser = parse_seconds, allow_negative_numbers = true)]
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
                crate::errln!(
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
            let out =
                self.out.clone().unwrap_or_else(|| default_out("soilbag_biaxial", self.preset)).join(engine.name());
            if claim(&out, &cfg, self.force, self.resume)? == Claim::Finished {
                crate::outln!("{}: the run there is finished, nothing to compute; its results:", out.display());
                let nobag = read_soilbag_summary(&out.join("no_bag"))?;
                let s = read_soilbag_summary(&out)?;
                // The two cases ran side by side: the longer is about the run's wall time.
                let wall = s.wall_seconds.max(nobag.wall_seconds);
                print_soilbag_table(&cfg, &s, &nobag, wall);
                continue;
            }
            crate::output::log::open(&out, self.resume)?;
            if !self.resume {
                crate::output::Provenance::now(engine.name()).write(&out)?;
            }
            let mut ctx = RunContext { quiet: self.quiet, ..RunContext::default() }
                .checkpointed(&out.join("checkpoints"), self.checkpoint_seconds);
            let options = self.pictures.options();
            let options = if several { options.tagged(engine.name()) } else { options };
            let pics = options.attach(&mut ctx.observers);
            crate::errln!(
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
            let started = std::time::Instant::now();
            let (bagged, nobag) = run_soilbag_with_contrast(&cfg, &ctx, &out, extra)?;
            pics.finish()?;
            finished(&out);
            print_soilbag_table(&cfg, &bagged.summary(), &nobag.summary(), started.elapsed().as_secs_f64());
        }
        Ok(())
    }
}

/// Prints what each case of the soilbag run and its contrast will do, and how long it
/// should take here (see [`crate::lab::plan`]).
fn print_estimates(cfg: &SoilbagConfig, engine: crate::engine::EngineKind) -> CliResult {
    use crate::lab::plan::{estimate, human_duration, reset_peak_memory};
    crate::errln!(
        "what it will do (each case built and timed for a few hundred steps here; --no-estimate skips this):"
    );
    let mut plan = cfg.clone();
    plan.contrast = true;
    let (mut total, mut longest) = (0.0f64, 0.0f64);
    reset_peak_memory();
    for case in Soilbag::plan(&plan)? {
        let e = estimate(&case, engine)?;
        crate::errln!("  {}: {}", e.label, e.details());
        total += e.seconds;
        longest = longest.max(e.seconds);
    }
    // Every case runs on a thread of its own, side by side.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    crate::errln!(
        "  in all about {} of one core; side by side on this machine's {cores} cores about {}",
        human_duration(total),
        human_duration(longest.max(total / cores as f64))
    );
    Ok(())
}

/// Prints the soilbag run's table from its summaries, the bagged specimen's and its
/// contrast's, and the run's wall time: what a finished run reports again on `--resume`.
fn print_soilbag_table(cfg: &SoilbagConfig, s: &SoilbagSummary, nobag: &SoilbagSummary, wall_seconds: f64) {
    crate::outln!(
        "\n{} engine, {} preset: {} soil disks, {} bag disks, dt = {:.3e} s{}",
        cfg.engine.name(),
        cfg.preset,
        s.n_soil_particles,
        s.n_bag_particles,
        s.dt_s,
        if s.density_scaling { " (bag density scaled)" } else { "" }
    );
    crate::outln!(
        "{:>9} {:>9} {:>9} {:>8} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>9} {:>9}",
        "s2 target",
        "s2",
        "s1",
        "s1 peak",
        "(a)",
        "(b)",
        "(c)",
        "(d)",
        "strain",
        "B x H",
        "mean T",
        "no bag s1"
    );
    for k in 0..s.confining_kpa.len() {
        crate::outln!(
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
    crate::outln!(
        "stresses in kPa, B and H in m, T in N/m; s1 and s2 averaged over {} of axial strain before the first bond \
         break; theory (a) paper phi, B x H as built; (b) soil test phi at that pressure ({}); (c) as (b), B x H at \
         the break; (d) as (c), the mean tension for T",
        cfg.strength_window,
        s.phi_source
    );
    crate::outln!(
        "theory with phi = {} deg (Kp = {:.3}); wall time {:.1} s (the bagged specimen and its contrast side by side)",
        s.phi_deg_used,
        s.kp,
        wall_seconds
    );
}
