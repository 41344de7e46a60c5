//! The soilbag test's summary (`summary.json`), its theory lines, and the merge of runs made
//! a few pressures at a time.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::records::SoilbagResult;
use super::SoilPhi;
use crate::dynamics::largest_balance_error;
use crate::error::{Error, Result};
use crate::lab::theory;

/// The summary written as `summary.json`. Every list holds one value per pressure, in the
/// order of `confining_kpa`. The theory lines of Fig. 9 are the Matsuoka-Liu strength
/// `sigma1 = Kp sigma2 + (2T/B)(Kp B/H - 1)` taken four ways: (a) the paper's phi with B and
/// H as built, (b) phi of this project's soil test at that pressure, (c) as (b) with B and H
/// at the first break, (d) as (c) with the bag's measured mean tension in place of T; lines
/// (b)-(d) and the peak-phi line take the side stress measured over the strength window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagSummary {
    /// Engine name.
    pub engine: String,
    /// Preset.
    pub preset: String,
    /// With a bag?
    pub with_bag: bool,
    /// Confining pressures (kPa).
    pub confining_kpa: Vec<f64>,
    /// Strength: sigma1 averaged over `strength_window` of axial strain just before the first
    /// bond break (kPa); without a bag, over the window before the end.
    pub sigma1_at_break_kpa: Vec<f64>,
    /// The peak of record-averaged sigma1 (kPa).
    pub sigma1_peak_kpa: Vec<f64>,
    /// `(sigma1 - sigma2)/2` over the strength window (kPa).
    pub deviator_at_break_kpa: Vec<f64>,
    /// Axial strain at the first break.
    pub axial_strain_at_break: Vec<f64>,
    /// Whether the bag broke at each pressure.
    pub broke: Vec<bool>,
    /// Line (a): the paper's phi (`phi_deg_used`), B and H as built, at the target sigma2 (kPa).
    pub theory_sigma1_kpa: Vec<f64>,
    /// Side stress averaged over the strength window (kPa).
    pub sigma2_at_break_kpa: Vec<f64>,
    /// Line (a) at the measured side stress (kPa).
    pub theory_sigma1_at_measured_sigma2_kpa: Vec<f64>,
    /// Line (b): phi of the soil test at that pressure, B and H as built (kPa).
    pub theory_soil_phi_kpa: Vec<f64>,
    /// Line (c): as (b) with B and H at the first break (kPa).
    pub theory_failure_geometry_kpa: Vec<f64>,
    /// Line (d): as (c) with the measured mean tension at the first break for T (kPa).
    pub theory_measured_tension_kpa: Vec<f64>,
    /// The soil's peak phi at that pressure, B and H as built (kPa): the stiff bag's line.
    pub theory_peak_phi_kpa: Vec<f64>,
    /// The soil's residual friction angle at each pressure, of lines (b)-(d) (degrees).
    pub phi_deg_per_pressure: Vec<f64>,
    /// The soil's peak friction angle at each pressure (degrees).
    pub peak_phi_deg_per_pressure: Vec<f64>,
    /// Where the per-pressure angles come from: "soil test", or "phi_deg" when no soil test
    /// was given (then they all equal `phi_deg_used`).
    pub phi_source: String,
    /// Largest relative deviation of sigma2 from its target up to the first break.
    pub sigma2_max_deviation: Vec<f64>,
    /// B: the distance between the side walls at the first break (m).
    pub bag_b_at_break_m: Vec<f64>,
    /// H: the distance between the top and bottom walls at the first break (m).
    pub bag_h_at_break_m: Vec<f64>,
    /// Mean tension of the bag at the first break (N/m).
    pub mean_tension_at_break_n_per_m: Vec<f64>,
    /// The mobilised K of the two mid-cuts at the first break.
    pub mobilised_k_at_break: Vec<f64>,
    /// The unbalanced-force ratio at the first break.
    pub unbalanced_force_ratio_at_break: Vec<f64>,
    /// Porosity in the bag after its consolidation, at the start of compression.
    pub porosity_in_bag: Vec<f64>,
    /// Compression steps to the first break (all of them if none broke).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub steps_to_first_break: Vec<u64>,
    /// The share of the walls' work that local damping and dashpots took up to the first
    /// break: what tells a quasi-static setting (docs/MODEL.md §3.6).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub damping_energy_share_at_break: Vec<f64>,
    /// The energy balance's largest relative error over the run (`largest_balance_error`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub energy_balance_error: Vec<f64>,
    /// Why a pressure's run ended before its last step (unstable after the first break,
    /// whose measurements stand), or empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ended_early: Vec<String>,
    /// Mean tension of the bag after its consolidation (N/m).
    pub mean_tension_after_consolidation_n_per_m: Vec<f64>,
    /// Grains left out at the bag's rounded corners.
    pub grains_left_out: Vec<usize>,
    /// The strength's window of axial strain before the first break.
    pub strength_window: f64,
    /// Friction angle of line (a) (degrees).
    pub phi_deg_used: f64,
    /// Its Kp.
    pub kp: f64,
    /// Apparent cohesion of line (a) (kPa).
    pub apparent_cohesion_kpa: f64,
    /// Bag width as built (m).
    pub bag_b_m: f64,
    /// Bag height as built (m).
    pub bag_h_m: f64,
    /// Bag tensile strength (N/m).
    pub tensile_strength_n_per_m: f64,
    /// Largest tension carried per pressure (N/m).
    pub max_tension_n_per_m: Vec<f64>,
    /// Bag disks.
    pub n_bag_particles: usize,
    /// Soil disks.
    pub n_soil_particles: usize,
    /// Soil porosity as built, before the bag's consolidation.
    pub porosity: Vec<f64>,
    /// Time step (s).
    #[serde(alias = "dt")]
    pub dt_s: f64,
    /// Density scaling used.
    pub density_scaling: bool,
    /// Inertial number per pressure.
    pub inertial_number: Vec<f64>,
    /// Wall-clock time of this run (s); a run resumed from a checkpoint counts from the resume.
    pub wall_seconds: f64,
    /// [`super::SoilbagConfig::fingerprint`] of the run.
    pub config_fingerprint: String,
    /// The soil seeds run at each pressure: `sigma1_at_break_kpa` is their mean, every other
    /// per-pressure field the first seed's run (empty lists where not recorded).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub seeds: Vec<Vec<u64>>,
    /// sigma1 at the first break of each seed at each pressure (kPa).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sigma1_at_break_per_seed_kpa: Vec<Vec<f64>>,
    /// The seeds' sample standard deviation of sigma1 at the first break (kPa; 0 with one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sigma1_at_break_std_kpa: Vec<f64>,
}

impl SoilbagSummary {
    /// This summary with the seed lists filled for a run that did not record them (its
    /// seed `seed` where known, its own sigma1 the one value), so that every list has one
    /// entry per pressure.
    fn with_seed_lists(&self, seed: Option<u64>) -> SoilbagSummary {
        let mut s = self.clone();
        let n = s.confining_kpa.len();
        if s.seeds.len() != n || s.sigma1_at_break_per_seed_kpa.len() != n || s.sigma1_at_break_std_kpa.len() != n {
            s.seeds = vec![seed.into_iter().collect(); n];
            s.sigma1_at_break_per_seed_kpa = s.sigma1_at_break_kpa.iter().map(|&x| vec![x]).collect();
            s.sigma1_at_break_std_kpa = vec![0.0; n];
        }
        s
    }

    /// Adds the runs `others` (named by their folders) of this summary's configuration with
    /// other soil seeds: `seed_of` tells a run's seed from its folder and summary (`None`:
    /// not a run of this configuration); `own_seed` is this summary's, for a run that did
    /// not record it. At each pressure `sigma1_at_break_kpa`
    /// becomes the seeds' mean and `sigma1_at_break_std_kpa` their sample standard
    /// deviation; a pressure this summary lacks, or a seed given twice, is refused.
    pub fn add_seeds(
        &mut self,
        others: &[(String, SoilbagSummary)],
        seed_of: impl Fn(&str, &SoilbagSummary) -> Option<u64>,
        own_seed: u64,
    ) -> Result<()> {
        *self = self.with_seed_lists(Some(own_seed));
        for (name, o) in others {
            let Some(seed) = seed_of(name, o) else {
                return Err(Error::invalid(
                    format!("{name}/summary.json: config_fingerprint"),
                    &o.config_fingerprint,
                    format!("a run of {}'s configuration with another soil seed", self.preset),
                ));
            };
            for (k, &p) in o.confining_kpa.iter().enumerate() {
                let Some(j) = self.confining_kpa.iter().position(|&q| q == p) else {
                    return Err(Error::invalid(
                        format!("{name}/summary.json: confining_kpa"),
                        p,
                        format!("one of the campaign's pressures {:?} kPa", self.confining_kpa),
                    ));
                };
                let value = o.sigma1_at_break_kpa[k];
                if let Some(i) = self.seeds[j].iter().position(|&x| x == seed) {
                    // The same run added again: nothing to add.
                    if self.sigma1_at_break_per_seed_kpa[j].get(i) == Some(&value) {
                        continue;
                    }
                    return Err(Error::invalid(
                        format!("{name}: seed"),
                        seed,
                        format!("a seed not already run at {p} kPa ({:?}) with another result", self.seeds[j]),
                    ));
                }
                self.seeds[j].push(seed);
                self.sigma1_at_break_per_seed_kpa[j].push(value);
            }
        }
        for (j, values) in self.sigma1_at_break_per_seed_kpa.iter().enumerate() {
            (self.sigma1_at_break_kpa[j], self.sigma1_at_break_std_kpa[j]) = crate::fit::mean_and_sample_sd(values);
        }
        Ok(())
    }

    /// The theory's sigma1 at failure (kPa) for `sigma2` (kPa), friction angle `phi`, bag
    /// tension `t` (N/m) and size `b` x `h` (m); without a bag, no tension.
    fn theory_kpa(&self, phi_deg: f64, sigma2_kpa: f64, t: f64, b: f64, h: f64) -> f64 {
        let t = if self.with_bag { t } else { 0.0 };
        theory::sigma1_at_failure(phi_deg, sigma2_kpa * 1e3, t, b, h) / 1e3
    }

    /// Sets the soil's friction angles per pressure from `soil_phi` (a soil test's; empty:
    /// `phi_deg_used` everywhere) and the theory lines that take them, (b)-(d) and the
    /// peak-phi line, from the summary's own measured fields: so a run's summary can be
    /// given the soil test's angles after the run.
    pub fn apply_soil_phi(&mut self, soil_phi: &[SoilPhi]) {
        let n = self.confining_kpa.len();
        let angle = |p: f64, peak: bool| SoilPhi::interpolate(soil_phi, p, peak).unwrap_or(self.phi_deg_used);
        let phi: Vec<f64> = self.confining_kpa.iter().map(|&p| angle(p, false)).collect();
        let peak: Vec<f64> = self.confining_kpa.iter().map(|&p| angle(p, true)).collect();
        let (t, b, h) = (self.tensile_strength_n_per_m, self.bag_b_m, self.bag_h_m);
        let line =
            |k: usize, phi: f64, t: f64, b: f64, h: f64| self.theory_kpa(phi, self.sigma2_at_break_kpa[k], t, b, h);
        let (bb, hb) = (&self.bag_b_at_break_m, &self.bag_h_at_break_m);
        let soil_phi_line: Vec<f64> = (0..n).map(|k| line(k, phi[k], t, b, h)).collect();
        let failure_geometry: Vec<f64> = (0..n).map(|k| line(k, phi[k], t, bb[k], hb[k])).collect();
        let measured_tension: Vec<f64> =
            (0..n).map(|k| line(k, phi[k], self.mean_tension_at_break_n_per_m[k], bb[k], hb[k])).collect();
        let peak_line: Vec<f64> = (0..n).map(|k| line(k, peak[k], t, b, h)).collect();
        self.theory_soil_phi_kpa = soil_phi_line;
        self.theory_failure_geometry_kpa = failure_geometry;
        self.theory_measured_tension_kpa = measured_tension;
        self.theory_peak_phi_kpa = peak_line;
        self.phi_deg_per_pressure = phi;
        self.peak_phi_deg_per_pressure = peak;
        self.phi_source = if soil_phi.is_empty() { "phi_deg" } else { "soil test" }.into();
    }
}

impl SoilbagResult {
    /// The summary of this result.
    pub fn summary(&self) -> SoilbagSummary {
        let c = &self.config;
        let cs = &self.curves;
        let (t, b, h) = (c.bond.tensile_strength, c.bag_b, c.bag_h);
        let each = |f: &dyn Fn(&super::SoilbagCurve) -> f64| cs.iter().map(f).collect::<Vec<f64>>();
        let theory = |phi: f64, sigma2_kpa: f64| {
            let t = if c.with_bag { t } else { 0.0 };
            theory::sigma1_at_failure(phi, sigma2_kpa * 1e3, t, b, h) / 1e3
        };
        let mut s = SoilbagSummary {
            engine: c.engine.name().into(),
            preset: c.preset.clone(),
            with_bag: c.with_bag,
            confining_kpa: each(&|x| x.confining_kpa),
            sigma1_at_break_kpa: each(&|x| x.sigma1_at_break_kpa),
            sigma1_peak_kpa: each(&|x| x.sigma1_peak_kpa),
            deviator_at_break_kpa: each(&|x| 0.5 * (x.sigma1_at_break_kpa - x.sigma2_at_break_kpa)),
            axial_strain_at_break: each(&|x| x.axial_strain_at_break),
            broke: cs.iter().map(|x| x.broke).collect(),
            theory_sigma1_kpa: each(&|x| theory(c.phi_deg, x.confining_kpa)),
            sigma2_at_break_kpa: each(&|x| x.sigma2_at_break_kpa),
            theory_sigma1_at_measured_sigma2_kpa: each(&|x| theory(c.phi_deg, x.sigma2_at_break_kpa)),
            // Set from the fields below by `apply_soil_phi`.
            theory_soil_phi_kpa: Vec::new(),
            theory_failure_geometry_kpa: Vec::new(),
            theory_measured_tension_kpa: Vec::new(),
            theory_peak_phi_kpa: Vec::new(),
            phi_deg_per_pressure: Vec::new(),
            peak_phi_deg_per_pressure: Vec::new(),
            phi_source: String::new(),
            sigma2_max_deviation: each(&|x| x.sigma2_max_deviation),
            bag_b_at_break_m: each(&|x| x.at_break.bag_b_m),
            bag_h_at_break_m: each(&|x| x.at_break.bag_h_m),
            mean_tension_at_break_n_per_m: each(&|x| x.at_break.mean_tension_n_per_m),
            mobilised_k_at_break: each(&|x| x.at_break.mobilised_k),
            unbalanced_force_ratio_at_break: each(&|x| x.at_break.unbalanced_force_ratio),
            porosity_in_bag: each(&|x| x.start().porosity),
            steps_to_first_break: cs.iter().map(|x| x.at_break.step).collect(),
            ended_early: cs.iter().map(|x| x.ended_early.clone().unwrap_or_default()).collect(),
            damping_energy_share_at_break: each(&|x| x.at_break.energy().damping_share()),
            energy_balance_error: each(&|x| {
                largest_balance_error(&x.records.iter().map(|r| r.energy()).collect::<Vec<_>>())
            }),
            mean_tension_after_consolidation_n_per_m: each(&|x| x.start().mean_tension_n_per_m),
            grains_left_out: cs.iter().map(|x| x.n_left_out).collect(),
            strength_window: c.strength_window,
            phi_deg_used: c.phi_deg,
            kp: theory::kp(c.phi_deg),
            apparent_cohesion_kpa: if c.with_bag { theory::apparent_cohesion(c.phi_deg, t, b, h) / 1e3 } else { 0.0 },
            bag_b_m: b,
            bag_h_m: h,
            tensile_strength_n_per_m: t,
            max_tension_n_per_m: each(&|x| x.max_tension_n_per_m),
            n_bag_particles: cs.first().map(|x| x.n_bag).unwrap_or(0),
            n_soil_particles: cs.first().map(|x| x.n_soil).unwrap_or(0),
            porosity: each(&|x| x.porosity),
            dt_s: cs.first().map(|x| x.dt).unwrap_or(0.0),
            density_scaling: cs.iter().any(|x| x.density_scaling.is_some()),
            inertial_number: each(&|x| x.inertial_number),
            wall_seconds: self.wall_seconds,
            config_fingerprint: c.fingerprint(),
            seeds: cs.iter().map(|_| vec![c.soil.seed]).collect(),
            sigma1_at_break_per_seed_kpa: cs.iter().map(|x| vec![x.sigma1_at_break_kpa]).collect(),
            sigma1_at_break_std_kpa: cs.iter().map(|_| 0.0).collect(),
        };
        s.apply_soil_phi(&c.soil_phi);
        s
    }
}

/// Reads `dir/summary.json`; a summary without one of the fields is refused, naming it.
pub fn read_soilbag_summary(dir: &Path) -> Result<SoilbagSummary> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::io(&path, e))
}

impl SoilbagSummary {
    /// One summary of the pressures of all `parts` (named for the messages), in ascending
    /// order; they must be runs of one configuration at different pressures. Every list is
    /// taken per pressure; the scalars are the lowest pressure's run's, as in a run of all
    /// the pressures listed in ascending order; the wall time is the sum.
    pub fn merge(parts: &[(String, SoilbagSummary)]) -> Result<SoilbagSummary> {
        let Some((first_name, first)) = parts.first() else {
            return Err(Error::invalid("soilbag runs to merge", "none", "at least one output folder"));
        };
        for (name, s) in &parts[1..] {
            let fields = [
                ("engine", first.engine.clone(), s.engine.clone()),
                ("preset", first.preset.clone(), s.preset.clone()),
                ("with_bag", first.with_bag.to_string(), s.with_bag.to_string()),
                ("phi_deg_used", first.phi_deg_used.to_string(), s.phi_deg_used.to_string()),
                ("bag_b_m", first.bag_b_m.to_string(), s.bag_b_m.to_string()),
                ("bag_h_m", first.bag_h_m.to_string(), s.bag_h_m.to_string()),
                (
                    "tensile_strength_n_per_m",
                    first.tensile_strength_n_per_m.to_string(),
                    s.tensile_strength_n_per_m.to_string(),
                ),
                ("density_scaling", first.density_scaling.to_string(), s.density_scaling.to_string()),
                ("config_fingerprint", first.config_fingerprint.clone(), s.config_fingerprint.clone()),
            ];
            for (field, a, b) in fields {
                if a != b {
                    return Err(Error::invalid(
                        format!("{name}/summary.json: {field}"),
                        b,
                        format!("{a}, as in {first_name}: only runs of one configuration merge"),
                    ));
                }
            }
        }
        // (pressure, part, index in the part), in ascending pressure.
        let mut rows: Vec<(f64, usize, usize)> = parts
            .iter()
            .enumerate()
            .flat_map(|(i, (_, s))| s.confining_kpa.iter().enumerate().map(move |(k, &p)| (p, i, k)))
            .collect();
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(w) = rows.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(Error::invalid(
                format!("{}/summary.json: confining_kpa", parts[w[1].1].0),
                w[1].0,
                format!("a pressure not already in {}", parts[w[0].1].0),
            ));
        }
        let as_json = |s: &SoilbagSummary| {
            serde_json::to_value(s.with_seed_lists(None)).map_err(|e| Error::io("summary.json", e))
        };
        let values = parts.iter().map(|(_, s)| as_json(s)).collect::<Result<Vec<_>>>()?;
        let mut merged = values[rows.first().map(|r| r.1).unwrap_or(0)].clone();
        if let Some(fields) = merged.as_object_mut() {
            for (key, value) in fields.iter_mut() {
                if value.is_array() {
                    *value = rows.iter().map(|&(_, i, k)| values[i][key.as_str()][k].clone()).collect();
                }
            }
        }
        let mut out: SoilbagSummary = serde_json::from_value(merged).map_err(|e| Error::io("summary.json", e))?;
        out.wall_seconds = parts.iter().map(|(_, s)| s.wall_seconds).sum();
        Ok(out)
    }
}
