//! The soilbag's convergence study (docs/MODEL.md §4.4): is the paper soilbag's loading
//! quasi-static? Each run is the soilbag test (or its unbagged contrast) at one pressure
//! with one setting changed: the strain rate halved, the damping, the density scaling of a
//! half-size bag, the packing's seed, or a stiff bag. Runs checkpoint and resume, so the
//! study can go on over several sessions; `summary.json` lists every finished run.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{git_state, utc_now};
use crate::engine::EngineKind;
use crate::error::{Error, Result};
use crate::lab::context::RunContext;
use crate::lab::soilbag::run::{contrast_of, CONTRAST_STRAIN};
use crate::lab::soilbag::{
    read_soilbag_summary, run_soilbag, write_soilbag_outputs, SlowNearBreak, SoilPhi, Soilbag, SoilbagConfig,
    SoilbagSummary,
};
use crate::lab::LabTest;
use crate::output::{ensure_dir, rewrite_summary, write_json};
use crate::plot::{LegendPosition, LinePlot};

/// Size of the study's figure (pixels), a third wider for the legend beside the plot.
const FIGURE_SIZE: (u32, u32) = (1200, 650);

/// Halving the rate must change sigma1 at the first break by less than this.
pub const RATE_TOLERANCE: f64 = 0.03;

/// One run of the study: what it changes from the paper preset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyCase {
    /// A name for its folder, e.g. `bagged_paper_25kpa_rate0.05`.
    pub name: String,
    /// The part of the study it belongs to: `rate`, `damping`, `scaling`, `seed`, `stiff_bag`.
    pub group: String,
    /// `bagged` or `unbagged` (the very same grains without the bag).
    pub specimen: String,
    /// `paper` (B x H = 0.2 x 0.1 m) or `half` (0.1 x 0.05 m, the paper's 0.2 mm bag disks).
    pub size: String,
    /// Confining pressure (kPa).
    pub confining_kpa: f64,
    /// Axial strain rate (1/s).
    pub strain_rate: f64,
    /// Local damping coefficient.
    pub local_damping: f64,
    /// Critical damping ratio of contact dashpots (0: none).
    pub contact_damping: f64,
    /// Density scaling of the bag disks.
    pub density_scaling: bool,
    /// Seed of the packing.
    pub seed: u64,
    /// Normal and shear stiffness of the bag's bonds (N/m/m).
    pub bond_kn: f64,
    /// The rate's slowing near the first break: the largest tension's fraction of the
    /// strength it starts at, and the divisor of the rate (none: one rate throughout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slow_near_break: Option<(f64, u32)>,
}

/// The soil's porosity in the half-size bag: its smaller box keeps the grains looser by its
/// walls, and at the paper's 0.16 they fit only with a mean overlap of 0.69% of their radius
/// (0.5% allowed). The scaling group compares two half-size runs with each other, so both
/// have it.
pub const HALF_SIZE_POROSITY: f64 = 0.165;

/// The study's base rate (1/s), the paper's: every group but the rate group runs at it.
pub const STUDY_BASE_RATE: f64 = 0.1;

/// The strain rate the convergence study chose for the old preset (1/s): the fastest of its
/// rates at which halving it changed sigma1 at the first break by less than 3% at 25 and
/// 100 kPa.
pub const CONVERGED_RATE: f64 = 0.025;

/// The paper soilbag as the studies run it: PFC's local damping 0.7 in consolidation and
/// compression, no dashpots, at [`CONVERGED_RATE`]. The preset has since moved to the
/// setting the quasi-static study chose; the studies keep this one as their base, so that
/// their runs' names, configurations and checkpoints stay what they were.
pub fn study_preset(engine: EngineKind) -> SoilbagConfig {
    let mut c = SoilbagConfig::paper(engine);
    c.loading.local_damping = crate::paper::LOCAL_DAMPING;
    c.loading.consolidation_local_damping = None;
    c.loading.strain_rate = CONVERGED_RATE;
    c.contact_damping = 0.0;
    c
}

impl StudyCase {
    /// Whether the case compresses with local damping `local` and dashpots `dashpot`.
    pub(crate) fn damped(&self, local: f64, dashpot: f64) -> bool {
        self.local_damping == local && self.contact_damping == dashpot
    }

    /// The paper preset's case at `confining_kpa`, bagged, at the study's base rate.
    pub(crate) fn base(group: &str, confining_kpa: f64) -> StudyCase {
        let c = study_preset(EngineKind::Reference);
        StudyCase {
            name: String::new(),
            group: group.into(),
            specimen: "bagged".into(),
            size: "paper".into(),
            confining_kpa,
            strain_rate: STUDY_BASE_RATE,
            local_damping: c.loading.local_damping,
            contact_damping: 0.0,
            density_scaling: c.density_scaling,
            seed: c.soil.seed,
            bond_kn: c.bond.kn,
            slow_near_break: None,
        }
        .named()
    }

    /// Names the case by what it changes from the paper preset.
    pub(crate) fn named(mut self) -> StudyCase {
        let p = study_preset(EngineKind::Reference);
        let mut name = format!("{}_{}_{}kpa_rate{}", self.specimen, self.size, self.confining_kpa, self.strain_rate);
        if self.local_damping != p.loading.local_damping {
            name += &format!("_local{}", self.local_damping);
        }
        if self.contact_damping > 0.0 {
            name += &format!("_dashpot{}", self.contact_damping);
        }
        if self.density_scaling != p.density_scaling {
            name += if self.density_scaling { "_scaled" } else { "_unscaled" };
        }
        if self.seed != p.soil.seed {
            name += &format!("_seed{}", self.seed);
        }
        if self.bond_kn != p.bond.kn {
            name += &format!("_bondkn{:e}", self.bond_kn);
        }
        if let Some((fraction, divisor)) = self.slow_near_break {
            name += &format!("_slow{fraction}x{divisor}");
        }
        self.name = name;
        self
    }

    /// The soilbag configuration of this case on `engine`.
    pub fn config(&self, engine: EngineKind) -> SoilbagConfig {
        let mut c = study_preset(engine);
        c.confining_kpa = vec![self.confining_kpa];
        c.loading.strain_rate = self.strain_rate;
        // Without local damping nothing damps the bag's bonds: the specimen is built and
        // consolidated with the preset's local damping, and compressed with dashpots only;
        // the quasi-static study consolidates every setting so, to start them alike.
        let alike = self.group == super::quasi_static::GROUP;
        if (alike || self.contact_damping > 0.0) && self.local_damping != c.loading.local_damping {
            c.loading.consolidation_local_damping = Some(c.loading.local_damping);
        }
        c.loading.local_damping = self.local_damping;
        c.contact_damping = self.contact_damping;
        c.density_scaling = self.density_scaling;
        c.soil.seed = self.seed;
        c.bond.kn = self.bond_kn;
        c.bond.ks = self.bond_kn;
        c.slow_near_break = self
            .slow_near_break
            .map(|(at_tension_fraction, rate_divisor)| SlowNearBreak { at_tension_fraction, rate_divisor });
        if self.size == "half" {
            c.bag_b *= 0.5;
            c.bag_h *= 0.5;
            c.soil.porosity = HALF_SIZE_POROSITY;
        }
        if self.specimen == "unbagged" {
            contrast_of(&c)
        } else {
            c
        }
    }
}

/// Every run of the study, in the order they are worth running.
pub fn plan() -> Vec<StudyCase> {
    let mut out = Vec::new();
    // Rate: the paper soilbag and its unbagged flat specimen at 25 and 100 kPa, each halving.
    for rate in [0.1, 0.05, 0.025] {
        for p in [25.0, 100.0] {
            for specimen in ["bagged", "unbagged"] {
                let mut c = StudyCase::base("rate", p);
                c.strain_rate = rate;
                c.specimen = specimen.into();
                out.push(c.named());
            }
        }
    }
    // The bagged soilbag at 25 kPa still moved 4.4% from 0.05 to 0.025 /s: one more halving.
    let mut slow = StudyCase::base("rate", 25.0);
    slow.strain_rate = 0.0125;
    slow.specimen = "bagged".into();
    out.push(slow.named());
    // Damping at 50 kPa: PFC's local 0.7 (the preset), 0.1, and none with contact dashpots.
    out.push(StudyCase::base("damping", 50.0));
    let mut low = StudyCase::base("damping", 50.0);
    low.local_damping = 0.1;
    out.push(low.named());
    let mut dashpots = StudyCase::base("damping", 50.0);
    dashpots.local_damping = 0.0;
    dashpots.contact_damping = 0.3;
    out.push(dashpots.named());
    // Density scaling: a half-size bag with the paper's disks, scaled and not.
    for scaled in [true, false] {
        let mut c = StudyCase::base("scaling", 50.0);
        c.size = "half".into();
        c.density_scaling = scaled;
        out.push(c.named());
    }
    // Seeds at 50 kPa (seed 1 is the damping group's preset run).
    for seed in [2, 3] {
        let mut c = StudyCase::base("seed", 50.0);
        c.seed = seed;
        out.push(c.named());
    }
    // The stiff-bag control: bonds ten times stiffer, 4% stretch at 400 N/m.
    for p in [25.0, 50.0, 75.0, 100.0] {
        let mut c = StudyCase::base("stiff_bag", p);
        c.bond_kn = 1e8;
        out.push(c.named());
    }
    out
}

/// One finished run, as `summary.json` lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyRun {
    /// The case.
    #[serde(flatten)]
    pub case: StudyCase,
    /// Bagged: sigma1 averaged over the strength window before the first break; unbagged:
    /// over the same window before `unbagged_strain` (kPa).
    pub sigma1_at_first_break_kpa: f64,
    /// The peak of sigma1 (kPa).
    pub sigma1_peak_kpa: f64,
    /// sigma2 over the same window (kPa).
    pub sigma2_at_break_kpa: f64,
    /// Axial strain of the first break (unbagged: the end).
    pub axial_strain_at_break: f64,
    /// Largest deviation of sigma2 from the target up to the first break.
    pub sigma2_max_deviation: f64,
    /// The unbalanced-force ratio at the first break.
    pub unbalanced_force_ratio_at_break: f64,
    /// Porosity in the bag at the start of compression.
    pub porosity_in_bag: f64,
    /// B and H at the first break (m).
    pub bag_b_at_break_m: f64,
    /// See above.
    pub bag_h_at_break_m: f64,
    /// Mean bag tension at the first break (N/m).
    #[serde(default)]
    pub mean_tension_at_break_n_per_m: f64,
    /// The mobilised K of the two mid-cuts at the first break.
    #[serde(default)]
    pub mobilised_k_at_break: f64,
    /// The soil's friction angle at this pressure of lines (b)-(d) (degrees), and where it
    /// comes from ("soil test", or "phi_deg": the paper's).
    #[serde(default)]
    pub phi_deg: f64,
    /// See above.
    #[serde(default)]
    pub phi_source: String,
    /// Line (a) of the theory at the measured sigma2 (kPa).
    #[serde(default)]
    pub theory_paper_kpa: f64,
    /// Line (c) of the theory (kPa).
    pub theory_failure_geometry_kpa: f64,
    /// Line (d) (kPa).
    #[serde(default)]
    pub theory_measured_tension_kpa: f64,
    /// Time step (s).
    #[serde(alias = "dt")]
    pub dt_s: f64,
    /// Compression steps to the first break.
    #[serde(default)]
    pub steps_to_first_break: u64,
    /// The share of the walls' work that local damping and dashpots took up to the first
    /// break.
    #[serde(default)]
    pub damping_energy_share_at_break: f64,
    /// The energy balance's largest relative error over the run.
    #[serde(default)]
    pub energy_balance_error: f64,
    /// Why the run ended before its last step (unstable after the first break), or empty.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub ended_early: String,
    /// Wall-clock time of the run's last part (s): a run resumed from a checkpoint counts
    /// from the resume.
    pub wall_seconds: f64,
    /// Engine.
    pub engine: String,
    /// Commit of the code, and whether it had uncommitted changes.
    pub commit: String,
    /// See above.
    pub dirty: bool,
    /// When it finished (UTC).
    pub finished_utc: String,
}

impl StudyRun {
    /// Sets the results from the run's soilbag summary (one pressure).
    pub(crate) fn take_results(&mut self, s: &SoilbagSummary) {
        self.sigma1_at_first_break_kpa = s.sigma1_at_break_kpa[0];
        self.sigma1_peak_kpa = s.sigma1_peak_kpa[0];
        self.sigma2_at_break_kpa = s.sigma2_at_break_kpa[0];
        self.axial_strain_at_break = s.axial_strain_at_break[0];
        self.sigma2_max_deviation = s.sigma2_max_deviation[0];
        self.unbalanced_force_ratio_at_break = s.unbalanced_force_ratio_at_break[0];
        self.porosity_in_bag = s.porosity_in_bag[0];
        self.bag_b_at_break_m = s.bag_b_at_break_m[0];
        self.bag_h_at_break_m = s.bag_h_at_break_m[0];
        self.mean_tension_at_break_n_per_m = s.mean_tension_at_break_n_per_m[0];
        self.mobilised_k_at_break = s.mobilised_k_at_break[0];
        self.phi_deg = s.phi_deg_per_pressure[0];
        self.phi_source = s.phi_source.clone();
        self.theory_paper_kpa = s.theory_sigma1_at_measured_sigma2_kpa[0];
        self.theory_failure_geometry_kpa = s.theory_failure_geometry_kpa[0];
        self.theory_measured_tension_kpa = s.theory_measured_tension_kpa[0];
        self.dt_s = s.dt_s;
        let first = |v: &[f64]| v.first().copied().unwrap_or(0.0);
        self.steps_to_first_break = s.steps_to_first_break.first().copied().unwrap_or(0);
        self.damping_energy_share_at_break = first(&s.damping_energy_share_at_break);
        self.energy_balance_error = first(&s.energy_balance_error);
        self.ended_early = s.ended_early.first().cloned().unwrap_or_default();
        self.wall_seconds = s.wall_seconds;
    }
}

/// The study's summary file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StudySummary {
    /// The unbagged specimens' strength is taken at this axial strain.
    pub unbagged_strain: f64,
    /// Halving the rate must change sigma1 by less than this fraction.
    pub rate_tolerance: f64,
    /// Every finished run.
    pub runs: Vec<StudyRun>,
}

/// Where a case's outputs go under the study's folder `root`.
pub fn run_dir(root: &Path, case: &StudyCase) -> PathBuf {
    root.join("runs").join(&case.name)
}

/// Runs `case` on `engine` into `root/runs/NAME/` with checkpoints in `checkpoints/NAME/`
/// every `checkpoint_seconds`; a case with checkpoints there resumes; a finished one (its
/// `study_run.json` written) is skipped. Returns its line of the summary.
pub fn run_case(
    case: &StudyCase,
    engine: EngineKind,
    root: &Path,
    checkpoints: &Path,
    checkpoint_seconds: f64,
    soil_phi: &[SoilPhi],
) -> Result<StudyRun> {
    let dir = run_dir(root, case);
    if let Ok(text) = std::fs::read_to_string(dir.join("study_run.json")) {
        return serde_json::from_str(&text).map_err(|e| Error::io(dir.join("study_run.json"), e));
    }
    let mut cfg = case.config(engine);
    cfg.soil_phi = soil_phi.to_vec();
    // What `check` refuses before building, refused before the folder is made.
    Soilbag::check(&cfg)?;
    // Before the run writes anything: its outputs may be tracked files themselves.
    let (commit, dirty) = git_state();
    crate::output::provenance::mark_start();
    ensure_dir(&dir)?;
    let store = checkpoints.join(&case.name);
    let ctx = RunContext { parallel: false, ..RunContext::default() }.checkpointed(&store, checkpoint_seconds);
    let r = run_soilbag(&cfg, &ctx, Some(&dir))?;
    write_soilbag_outputs(&r, &dir, None, None)?;
    let mut run = StudyRun {
        case: case.clone(),
        sigma1_at_first_break_kpa: 0.0,
        sigma1_peak_kpa: 0.0,
        sigma2_at_break_kpa: 0.0,
        axial_strain_at_break: 0.0,
        sigma2_max_deviation: 0.0,
        unbalanced_force_ratio_at_break: 0.0,
        porosity_in_bag: 0.0,
        bag_b_at_break_m: 0.0,
        bag_h_at_break_m: 0.0,
        mean_tension_at_break_n_per_m: 0.0,
        mobilised_k_at_break: 0.0,
        phi_deg: 0.0,
        phi_source: String::new(),
        theory_paper_kpa: 0.0,
        theory_failure_geometry_kpa: 0.0,
        theory_measured_tension_kpa: 0.0,
        dt_s: 0.0,
        steps_to_first_break: 0,
        damping_energy_share_at_break: 0.0,
        energy_balance_error: 0.0,
        ended_early: String::new(),
        wall_seconds: 0.0,
        engine: engine.name().into(),
        commit,
        dirty,
        finished_utc: utc_now(),
    };
    run.take_results(&read_soilbag_summary(&dir)?);
    write_json(dir.join("study_run.json"), &run)?;
    if store.exists() {
        std::fs::remove_dir_all(&store).map_err(|e| Error::io(&store, e))?;
    }
    Ok(run)
}

/// Rewrites `root/summary.json` and the rate figure from every finished run under `root`,
/// the theory lines of each taking the soil's friction angles `soil_phi` (a soil test's;
/// each run's own `summary.json` and `study_run.json` are brought up to them too).
pub fn write_study_summary(root: &Path, soil_phi: &[SoilPhi]) -> Result<StudySummary> {
    let mut runs = Vec::new();
    for case in plan() {
        let dir = run_dir(root, &case);
        let Ok(text) = std::fs::read_to_string(dir.join("study_run.json")) else { continue };
        let mut run: StudyRun = serde_json::from_str(&text).map_err(|e| Error::io(dir.join("study_run.json"), e))?;
        let mut s = read_soilbag_summary(&dir)?;
        let wall_seconds = run.wall_seconds;
        s.apply_soil_phi(soil_phi);
        run.take_results(&s);
        // A resumed run's summary counts from the resume; the study keeps what it recorded.
        run.wall_seconds = wall_seconds;
        rewrite_summary(&dir, &s)?;
        write_json(dir.join("study_run.json"), &run)?;
        runs.push(run);
    }
    runs.sort_by(|a, b| a.case.name.cmp(&b.case.name));
    let s = StudySummary { unbagged_strain: CONTRAST_STRAIN, rate_tolerance: RATE_TOLERANCE, runs };
    ensure_dir(root)?;
    write_json(root.join("summary.json"), &s)?;
    let mut fig =
        LinePlot::new("The soilbag's strength against the loading rate", "axial strain rate (1/s)", "sigma1 (kPa)");
    for specimen in ["bagged", "unbagged"] {
        for p in [25.0, 100.0] {
            let mut pts: Vec<(f64, f64)> = s
                .runs
                .iter()
                .filter(|r| r.case.group == "rate" && r.case.specimen == specimen && r.case.confining_kpa == p)
                .map(|r| (r.case.strain_rate, r.sigma1_at_first_break_kpa))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            if !pts.is_empty() {
                let at = if specimen == "bagged" {
                    "at the first break".to_string()
                } else {
                    format!("at {CONTRAST_STRAIN} strain")
                };
                fig = fig.line_markers(format!("{specimen}, {p} kPa, {at}"), pts);
            }
        }
    }
    let path = root.join("fig_rate.png");
    // The legend beside the plot: it covers no curve, and the plot needs no headroom for it.
    let top = s.runs.iter().map(|r| r.sigma1_at_first_break_kpa).fold(0.0, f64::max);
    fig.y_range(0.0, 1.1 * top)
        .legend(LegendPosition::Right)
        .save_png(&path, FIGURE_SIZE.0, FIGURE_SIZE.1)
        .map_err(|e| Error::io(&path, e))?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plan_names_each_run_once_and_changes_one_thing() {
        let p = plan();
        let mut names: Vec<&str> = p.iter().map(|c| c.name.as_str()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), p.len(), "two runs share a name");
        let paper = study_preset(EngineKind::Reference);
        // The damping group's first run is the study's preset at the study's base rate.
        let mut at_base_rate = paper.clone();
        at_base_rate.loading.strain_rate = STUDY_BASE_RATE;
        let base = &p.iter().find(|c| c.group == "damping").unwrap();
        assert_eq!(base.config(EngineKind::Reference).fingerprint(), at_base_rate.fingerprint());
        // The study's preset is the rate group's converged run.
        let rate = CONVERGED_RATE;
        let converged =
            p.iter().find(|c| c.group == "rate" && c.specimen == "bagged" && c.strain_rate == rate).unwrap();
        assert_eq!(converged.config(EngineKind::Reference).fingerprint(), paper.fingerprint());
        let half = p.iter().find(|c| c.size == "half").unwrap().config(EngineKind::Reference);
        assert_eq!((half.bag_b, half.bag_h, half.bag_disk_radius), (0.1, 0.05, paper.bag_disk_radius));
        let unbagged = p.iter().find(|c| c.specimen == "unbagged").unwrap().config(EngineKind::Reference);
        // Every run passes the checks `run_case` makes before it builds.
        for c in &p {
            Soilbag::check(&c.config(EngineKind::Reference)).unwrap_or_else(|e| panic!("{}: {e}", c.name));
        }
        assert!(!unbagged.with_bag && unbagged.max_strain == CONTRAST_STRAIN);
    }
}
