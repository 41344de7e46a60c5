//! Biaxial compression of a soilbag (docs/MODEL.md §4.4, paper §4, Figs. 8-10): a closed bag
//! of overlapping bonded disks filled with soil, between four frictionless walls; servo side
//! walls hold the confining pressure while the top and bottom walls compress the bag at a
//! constant rate until the bag breaks.
//!
//! The test in files of one job each: the configuration and presets here, the filling in
//! [`build`], what it records and gives in [`records`], the compression as the driver runs
//! it in [`compression`], the runs in [`run`], the summary, the theory lines and
//! the merge of campaign folders in [`summary`], the CSV files and figures in [`figures`],
//! and the test as the campaign and the experiments run it in [`test`].

pub mod build;
pub mod compression;
pub mod figures;
pub mod records;
pub mod run;
pub mod summary;
pub mod test;

pub use build::{build_soilbag, SoilbagModel};
pub use figures::{draw_fig9, merge_soilbag_outputs, write_contrast_outputs, write_soilbag_outputs};
pub use records::{SoilbagCurve, SoilbagRecord, SoilbagResult, TensionSnapshot};
pub use run::{consolidated_soilbag, contrast_of, run_soilbag, run_soilbag_pressure, run_soilbag_with_contrast};
pub use summary::{read_soilbag_summary, SoilbagSummary};
pub use test::Soilbag;

use serde::{Deserialize, Serialize};

use super::bag::{paper_bond, BagSpacing};
use super::compression::Loading;
use super::plan::{most_radius_per_step, refuse_certainly_too_fast};
use super::soil_biaxial::BiaxialSummary;
use super::specimen::SpecimenConfig;
use crate::engine::EngineKind;
use crate::error::{check_positive, Error, Result};
use crate::model::{BondParams, ContactParams, GroupId, PairTable, Servo, WallControl};
use crate::output::fingerprint;
use crate::paper;

/// Groups of a soilbag model.
pub const SOIL: GroupId = GroupId(0);
/// The bag's disks.
pub const BAG: GroupId = GroupId(1);
/// The walls.
pub const WALL: GroupId = GroupId(2);

/// The soil's friction angle at one confining pressure, from the soil biaxial test: what
/// the theory lines (b)-(d) of Fig. 9 take at that pressure.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilPhi {
    /// Confining pressure of the soil test (kPa).
    pub confining_kpa: f64,
    /// `asin(t/s)` of the residual state (degrees), as the paper takes the soil's strength:
    /// at the strain the bag reaches (see [`SoilPhi::from_biaxial`]).
    pub residual_phi_deg: f64,
    /// `asin(t/s)` at the peak of `t` (degrees), with `s = sigma2 + t` there.
    pub peak_phi_deg: f64,
}

impl SoilPhi {
    /// The friction angles per pressure of a soil biaxial test's summary: the residual one
    /// over the bag's strain at its first break
    /// ([`BAG_BREAK_WINDOW`](crate::lab::soil_biaxial::BAG_BREAK_WINDOW)) where the test
    /// reached it, else over the test's last `residual_window`.
    pub fn from_biaxial(s: &BiaxialSummary) -> Vec<SoilPhi> {
        let bag = crate::lab::soil_biaxial::BAG_BREAK_WINDOW;
        let at_bag = s.phi_windows.iter().find(|w| (w.from_strain, w.to_strain) == (bag.from, bag.to));
        (0..s.confining_kpa.len())
            .map(|k| {
                let (p, t_peak) = (s.confining_kpa[k], s.peak_deviator_kpa[k]);
                let residual = match at_bag {
                    Some(w) => w.phi_deg[k],
                    None => (s.final_deviator_kpa[k] / s.final_mean_kpa[k]).asin().to_degrees(),
                };
                SoilPhi {
                    confining_kpa: p,
                    residual_phi_deg: residual,
                    peak_phi_deg: (t_peak / (p + t_peak)).asin().to_degrees(),
                }
            })
            .collect()
    }

    /// The angle (residual, or peak) at pressure `p` (kPa) from a table sorted by pressure:
    /// linear between the tested pressures, the nearest one's outside them.
    pub fn interpolate(table: &[SoilPhi], p: f64, peak: bool) -> Option<f64> {
        let angle = |s: &SoilPhi| if peak { s.peak_phi_deg } else { s.residual_phi_deg };
        let (first, last) = (table.first()?, table.last()?);
        if p <= first.confining_kpa {
            return Some(angle(first));
        }
        if p >= last.confining_kpa {
            return Some(angle(last));
        }
        let k = table.windows(2).position(|w| p <= w[1].confining_kpa)?;
        let (a, b) = (&table[k], &table[k + 1]);
        let f = (p - a.confining_kpa) / (b.confining_kpa - a.confining_kpa);
        Some(angle(a) + f * (angle(b) - angle(a)))
    }
}

/// A soilbag campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilbagConfig {
    /// Preset name, for outputs.
    pub preset: String,
    /// Bag width B (m), outside to outside.
    pub bag_b: f64,
    /// Bag height H (m).
    pub bag_h: f64,
    /// Radius of the bag's rounded corners (m), at the disks' centre line.
    pub corner_radius: f64,
    /// Radius of the bag disks (m).
    pub bag_disk_radius: f64,
    /// Spacing of the bag disks.
    pub bag_spacing: BagSpacing,
    /// The bag's bonds.
    pub bond: BondParams,
    /// False runs the same soil without a bag, for contrast.
    pub with_bag: bool,
    /// The soil (its width and height are set from the bag).
    pub soil: SpecimenConfig,
    /// Confining pressures (kPa).
    pub confining_kpa: Vec<f64>,
    /// Loading settings.
    pub loading: Loading,
    /// Give up if the bag has not broken by this axial strain (also the end without a bag).
    pub max_strain: f64,
    /// After the first break, compress until sigma1 has dropped by
    /// [`compression::POST_BREAK_DROP`], or at most this much more strain (the release travels
    /// round the bag at the bag's wave speed).
    pub post_break_strain: f64,
    /// The strength is sigma1 averaged over this much axial strain just before the first
    /// bond breaks (one record alone is too noisy).
    #[serde(default = "default_strength_window")]
    pub strength_window: f64,
    /// Tension around the bag is saved every this much axial strain.
    pub snapshot_strain: f64,
    /// Slow the compression near the first break (docs/MODEL.md §4.4); `None`: one rate
    /// throughout. Left out of the JSON when `None`, so that configurations' fingerprints
    /// stay those of committed runs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slow_near_break: Option<SlowNearBreak>,
    /// Scale the bag disks' masses so that the soil's time step is stable.
    pub density_scaling: bool,
    /// Critical damping ratio of viscous dashpots on every disk pair and beside every bond,
    /// normal and shear (0: none, the paper's model; with local damping off, the setting
    /// other codes share; a bond that breaks then rings down instead of snapping the chain);
    /// the walls' contacts stay elastic (see [`SoilbagConfig::pairs`]).
    #[serde(default)]
    pub contact_damping: f64,
    /// Friction angle of the paper's theory line (degrees): line (a).
    pub phi_deg: f64,
    /// The soil's friction angle per pressure from this project's soil test, for the theory
    /// lines (b)-(d); empty: `phi_deg` at every pressure.
    #[serde(default)]
    pub soil_phi: Vec<SoilPhi>,
    /// Engine.
    pub engine: EngineKind,
    /// Also run the very same grains without the bag ([`run::contrast_of`]), for Fig. 8's
    /// contrast. Not part of the run's own configuration: left out of its JSON when false
    /// and of its fingerprint.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub contrast: bool,
}

fn default_strength_window() -> f64 {
    0.01
}

/// The compression's rate near the first break: the dashpots' drag is proportional to the
/// rate, and the strength is read at the break, so only the strain before it needs the
/// slow rate (docs/MODEL.md §4.4).
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SlowNearBreak {
    /// From the first record whose largest bond tension reaches this fraction of the bond
    /// strength (0 < f < 1) ...
    pub at_tension_fraction: f64,
    /// ... the platens move at the loading's rate over this (an integer >= 1, so that the
    /// records stay on the full rate's steps).
    pub rate_divisor: u32,
}

/// What [`SoilbagConfig::fingerprint`] appends to the configuration's JSON: the run context
/// as the configuration used to carry it.
const FINGERPRINT_TAIL: &str = ",\"parallel\":true,\"quiet\":false";

/// Integral time of the paper soilbag's servo (s): long against the hundreds of steps the
/// wall stress needs to answer a wall move (so the servo does not oscillate: 2,900 steps
/// here), short against a record (0.0025 of strain, 0.02 s at the preset's rate), so the lag
/// of a proportional servo is gone within one. Chosen at 0.1 /s (0.0005 of strain there) and
/// kept at the slower rates of the convergence study, which ran with it.
pub const SERVO_INTEGRAL_TIME: f64 = 5e-3;

/// The paper preset's axial strain rate (1/s), chosen by the quasi-static study
/// (docs/MODEL.md §4.4): without local damping, with dashpots of [`PAPER_CONTACT_DAMPING`],
/// the strength at the first break falls by the same share of itself at every pressure as
/// the rate rises, 0.159 +- 0.067 of it per 1/s (44 runs); at this rate that is 2.0 +- 0.8%,
/// in 1.85-2.15 million steps to the first break.
pub const PAPER_STRAIN_RATE: f64 = 0.125;

/// The paper preset's dashpots: critical damping ratio on every contact and bond, normal
/// and shear, in place of PFC's local damping during compression (which drags on a bag
/// that flows coherently as a viscosity would, docs/MODEL.md §3.6). They take under 1% of
/// the walls' work up to the first break.
pub const PAPER_CONTACT_DAMPING: f64 = 0.05;

impl SoilbagConfig {
    /// The paper's soilbag: B = 0.2 m, H = 0.1 m, 0.2 mm overlapping bag disks, 400 N/m,
    /// the soil of the soil biaxial test at porosity 0.16, at 50 kPa.
    pub fn paper(engine: EngineKind) -> Self {
        let mut loading = Loading::standard();
        // The bag widens fast as it flattens: the side walls must be free to follow.
        loading.servo_max_speed = 1.0;
        loading.servo_integral_time = Some(SERVO_INTEGRAL_TIME);
        loading.record_strain = 0.0025;
        loading.strain_rate = PAPER_STRAIN_RATE;
        // Compression has dashpots only; building and consolidation keep PFC's local damping,
        // which brings the packed bag to rest in a few tens of thousands of steps.
        loading.local_damping = 0.0;
        loading.consolidation_local_damping = Some(paper::LOCAL_DAMPING);
        SoilbagConfig {
            preset: "paper".into(),
            bag_b: 0.2,
            bag_h: 0.1,
            corner_radius: 3e-3,
            bag_disk_radius: 0.5 * paper::BAG_DIAMETER,
            bag_spacing: BagSpacing::Overlapping,
            bond: paper_bond(),
            with_bag: true,
            soil: SpecimenConfig::paper(),
            confining_kpa: vec![50.0],
            loading,
            max_strain: 0.6,
            post_break_strain: 0.1,
            strength_window: default_strength_window(),
            snapshot_strain: 0.01,
            slow_near_break: None,
            density_scaling: true,
            contact_damping: PAPER_CONTACT_DAMPING,
            phi_deg: paper::PHI_DEG,
            soil_phi: Vec::new(),
            engine,
            contrast: false,
        }
    }

    /// A small, fast version for tests and demonstrations: B = 0.1 m, H = 0.05 m, bag disks
    /// of 0.5 mm (so a stiffer strip, kn x spacing = 2500 N/m, that breaks at 16% stretch),
    /// porosity 0.17, with the paper preset's damping at 1 /s, eight times its rate: at
    /// 50 kPa five seeds give sigma1 at the first break 108.4 +- 3.2 kPa there, 106.8 +- 3.5
    /// at 0.5 /s and 111.4 +- 1.6 at 0.25 /s: no trend above the seeds' scatter, and 1 /s
    /// within 3% of the slowest (`validation/studies/soilbag_quasi_static/quick/`).
    pub fn quick(engine: EngineKind) -> Self {
        let mut c = Self::paper(engine);
        c.preset = "quick".into();
        c.bag_b = 0.1;
        c.bag_h = 0.05;
        c.bag_disk_radius = 0.25e-3;
        c.soil.porosity = 0.17;
        c.loading.strain_rate = 1.0;
        // 0.0005 of axial strain, as the paper preset's at 0.1 /s.
        c.loading.servo_integral_time = Some(0.1 * SERVO_INTEGRAL_TIME);
        c.loading.record_strain = 0.005;
        c.strength_window = 0.02;
        c.snapshot_strain = 0.02;
        c
    }

    /// A fingerprint of everything that shapes the results but the pressures (64-bit FNV-1a
    /// of the configuration as JSON), so runs of one configuration at other pressures can be
    /// told from runs of another one.
    ///
    /// The JSON is the configuration's as it was written when it still carried the run
    /// context, whose last two fields were `"parallel":true,"quiet":false` for every
    /// fingerprint: they are appended, so the fingerprints in committed runs still hold.
    pub fn fingerprint(&self) -> String {
        let mut c = self.clone();
        c.confining_kpa.clear();
        c.contrast = false;
        let json = serde_json::to_string(&c).unwrap_or_default();
        let body = json.strip_suffix('}').unwrap_or(&json);
        fingerprint(&format!("{body}{FINGERPRINT_TAIL}}}"))
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        if let Some(p) = &self.soil.packing {
            return Err(Error::invalid(
                "soil.packing",
                p,
                "not set: the soilbag's soil is packed to fill its bag (a packing file can start the soil biaxial test)",
            ));
        }
        check_positive("bag_b", self.bag_b)?;
        check_positive("bag_h", self.bag_h)?;
        check_positive("bag_disk_radius", self.bag_disk_radius)?;
        check_positive("corner_radius", self.corner_radius)?;
        if !(self.corner_radius < 0.5 * self.bag_h.min(self.bag_b)) {
            return Err(Error::invalid("corner_radius", self.corner_radius, "less than half the bag's smaller side"));
        }
        if !(self.corner_radius > self.bag_disk_radius) {
            return Err(Error::invalid(
                "corner_radius",
                self.corner_radius,
                format!(
                    "more than bag_disk_radius = {} (the bag's inner surface is rounded too)",
                    self.bag_disk_radius
                ),
            ));
        }
        self.bond.validate("bond")?;
        self.loading.validate()?;
        if self.confining_kpa.is_empty() {
            return Err(Error::invalid("confining_kpa", "[]", "at least one pressure"));
        }
        for (k, p) in self.confining_kpa.iter().enumerate() {
            crate::lab::specimen::check_confining(format!("confining_kpa[{k}]"), *p, self.soil.soil.kn)?;
        }
        if !(self.max_strain > 0.0 && self.max_strain < 0.9) {
            return Err(Error::invalid("max_strain", self.max_strain, "0 < strain < 0.9"));
        }
        if !(self.strength_window > 0.0 && self.strength_window < self.max_strain) {
            return Err(Error::invalid("strength_window", self.strength_window, "0 < window < max_strain"));
        }
        if !(self.contact_damping >= 0.0 && self.contact_damping < 1.0) {
            return Err(Error::invalid("contact_damping", self.contact_damping, "0 <= ratio < 1"));
        }
        check_positive("snapshot_strain", self.snapshot_strain)?;
        if let Some(s) = self.slow_near_break {
            if !(s.at_tension_fraction > 0.0 && s.at_tension_fraction < 1.0) {
                return Err(Error::invalid(
                    "slow_near_break.at_tension_fraction",
                    s.at_tension_fraction,
                    "0 < fraction < 1",
                ));
            }
            if s.rate_divisor < 1 {
                return Err(Error::invalid("slow_near_break.rate_divisor", s.rate_divisor, "an integer >= 1"));
            }
        }
        check_positive("phi_deg", self.phi_deg)?;
        for (k, s) in self.soil_phi.iter().enumerate() {
            check_positive(format!("soil_phi[{k}].confining_kpa"), s.confining_kpa)?;
            check_positive(format!("soil_phi[{k}].residual_phi_deg"), s.residual_phi_deg)?;
            check_positive(format!("soil_phi[{k}].peak_phi_deg"), s.peak_phi_deg)?;
            if k > 0 && !(s.confining_kpa > self.soil_phi[k - 1].confining_kpa) {
                return Err(Error::invalid(
                    format!("soil_phi[{k}].confining_kpa"),
                    s.confining_kpa,
                    "pressures in ascending order, each once",
                ));
            }
        }
        Ok(())
    }
    /// The largest `r_min / dt` (m/s) the built bag can have, known from the configuration
    /// alone ([`crate::lab::plan::most_radius_per_step`]): with density scaling the soil's
    /// disks set the step, and the bag's disks, of radius `bag_disk_radius`, may be the
    /// smallest. `None` without density scaling, where the bag's disks set the step too,
    /// with their bonds: the scene is then only checked as built.
    pub fn most_radius_per_step(&self) -> Option<f64> {
        if !self.density_scaling {
            return None;
        }
        let smallest = if self.with_bag { (2.0 * self.bag_disk_radius / self.soil.grading.dmin).min(1.0) } else { 1.0 };
        let safety = crate::model::Settings::default().safety;
        Some(smallest * most_radius_per_step(&self.pairs(), SOIL, self.soil.density, safety))
    }

    /// Refuses, from the configuration alone, a loading certainly too fast for the time
    /// step ([`SoilbagConfig::most_radius_per_step`]). Between the platens stand the bag's
    /// two walls of disks and at least half the smallest grain (a grain pressed into both
    /// box walls by half its radius would have stopped the consolidation).
    pub fn check_loading_speed(&self) -> Result<()> {
        let Some(radius_per_step) = self.most_radius_per_step() else { return Ok(()) };
        let walls_of_disks = if self.with_bag { 4.0 * self.bag_disk_radius } else { 0.0 };
        let h = walls_of_disks + 0.5 * self.soil.grading.dmin;
        refuse_certainly_too_fast(&self.loading.wall_speeds(h), radius_per_step)
    }

    /// Checks that the soil, packed inside the bag (B - 4 rb by H - 4 rb, as
    /// [`build_soilbag`] packs it), is a specimen that can be packed: an error names `bag_b`
    /// or `bag_h`.
    pub fn check_soil_fits(&self) -> Result<()> {
        let mut soil = self.soil.clone();
        let band = if self.with_bag { 4.0 * self.bag_disk_radius } else { 0.0 };
        soil.width = self.bag_b - band;
        soil.height = self.bag_h - band;
        soil.validate().map_err(|e| match e {
            Error::InvalidInput { field, value, allowed } if field.starts_with("specimen.width") => Error::invalid(
                "bag_b",
                self.bag_b,
                format!("larger than the bag's band 4 x bag_disk_radius ({value} m inside: {allowed})"),
            ),
            Error::InvalidInput { field, value, allowed } if field.starts_with("specimen.height") => Error::invalid(
                "bag_h",
                self.bag_h,
                format!("larger than the bag's band 4 x bag_disk_radius ({value} m inside: {allowed})"),
            ),
            e => e,
        })
    }

    /// The pair table of Table 1 (soil, bag, wall).
    pub fn pairs(&self) -> PairTable {
        let mut t = PairTable::new(3);
        let lin = |kn: f64, mu: f64| ContactParams::linear(kn, kn / paper::KN_OVER_KS, mu);
        t.set(SOIL, SOIL, self.soil.soil);
        t.set(BAG, BAG, lin(paper::BAG_KN, paper::BAG_MU));
        t.set(BAG, SOIL, lin(paper::BAG_SOIL_KN, paper::BAG_MU));
        t.set(BAG, WALL, lin(paper::BAG_WALL_KN, 0.0));
        t.set(SOIL, WALL, self.soil.wall);
        t.set(WALL, WALL, self.soil.wall);
        if self.contact_damping > 0.0 {
            // Disk pairs only: a servo wall meeting dashpots feels a force in proportion to its
            // own speed, which its gain (set for springs) overcorrects, 2 alpha beta sqrt(m/k)/dt
            // > 1 at these time steps; the walls' contacts stay elastic.
            for (a, b) in [(SOIL, SOIL), (BAG, BAG), (BAG, SOIL)] {
                let mut c = *t.get(a, b);
                (c.normal_damping, c.shear_damping) = (self.contact_damping, self.contact_damping);
                t.set(a, b, c);
            }
        }
        t
    }

    /// The bag's bonds: `bond` with the dashpots of `contact_damping` where it has none of
    /// its own.
    pub fn bond_params(&self) -> BondParams {
        let mut b = self.bond;
        if self.contact_damping > 0.0 && !b.has_dashpots() {
            (b.normal_damping, b.shear_damping) = (self.contact_damping, self.contact_damping);
        }
        b
    }

    /// The servo of a wall holding `target` (Pa) on a specimen of mean grain diameter
    /// `mean_diameter` (m). Behind a bag, the wall meets hundreds of stiff bag disks in series
    /// with the softer soil: the gain takes the soil's stiffness, one soil-wall contact per
    /// grain diameter of span, not the bag disks' `kn Nc`. Without a bag the wall's own
    /// contacts are the soil's, as in the soil test.
    pub fn servo(&self, target: f64, mean_diameter: f64) -> WallControl {
        let l = &self.loading;
        let mut s = Servo::new(target, l.servo_alpha, l.servo_max_speed);
        if self.with_bag {
            s.stiffness_per_length = Some(self.soil.wall.kn / mean_diameter);
        }
        s.integral_time = l.servo_integral_time;
        WallControl::Servo(s)
    }
}

/// The dotted path in the soilbag's configuration of a field that the soil's own checks
/// and runs name as the soil test does: `specimen.porosity` is `soil.porosity`,
/// `grading.dmin` is `soil.grading.dmin`.
pub fn soil_key(field: &str) -> String {
    if let Some(rest) = field.strip_prefix("specimen.") {
        format!("soil.{rest}")
    } else if let Some(rest) = field.strip_prefix("grading.") {
        format!("soil.grading.{rest}")
    } else {
        field.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fingerprints_are_those_of_the_configuration_with_its_old_run_context() {
        // Written by the quick soilbag example (reference engine) before the run context
        // left the configuration, when the preset was damped locally throughout at 1 /s:
        // the fingerprints of earlier runs still hold.
        let mut cfg = SoilbagConfig::quick(EngineKind::Reference);
        cfg.loading.local_damping = paper::LOCAL_DAMPING;
        cfg.loading.consolidation_local_damping = None;
        cfg.loading.strain_rate = 1.0;
        cfg.contact_damping = 0.0;
        assert_eq!(cfg.fingerprint(), "f634a7a0140e46b3");
        assert_eq!(run::contrast_of(&cfg).fingerprint(), "03f3562d29e7778c");
    }
}
