//! What the stacked-shear test records and gives: a record of a shear, the curve of one
//! shear (or how its stack burst), the series of one bag type with its envelopes, and the
//! result of a campaign; and the measures its files and summary share.

use serde::{Deserialize, Serialize};

use crate::contact::BreakCause;
use crate::dynamics::BondBreak;
use crate::engine::EngineKind;
use crate::error::Error;
use crate::fit::{fit_line, fit_through_origin};
use crate::lab::bag::BagSpacing;
use crate::output::nan;

use super::StackedShearConfig;

/// One record of a shear: the plates' forces averaged over the steps since the last record,
/// the rest at the record's step.
///
/// What reads the interface or a soil is NaN when there is nothing to read (the bags do not
/// touch); the interface's width is NaN too in the checkpoints of runs that did not record it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShearRecord {
    /// Shear step (0 when the pusher starts).
    pub step: u64,
    /// The pusher's travel (m).
    pub shear_displacement_m: f64,
    /// The horizontal force of the pusher and the top plate together over the bags' width
    /// as built (kPa).
    pub tau_kpa: f64,
    /// The top plate's force over the same width (kPa).
    pub sigma_v_kpa: f64,
    /// `tau / sigma_v`: the ratio of the two forces.
    #[serde(deserialize_with = "nan::f64")]
    pub tau_over_sigma: f64,
    /// The upper bag's horizontal displacement (its disks' centroid, m).
    pub upper_dx_m: f64,
    /// The upper bag's vertical displacement (m).
    pub upper_dy_m: f64,
    /// The upper bag's rotation (degrees, anticlockwise): the least-squares turn of its skin
    /// about its centroid.
    pub upper_rotation_deg: f64,
    /// The top plate's rise since the shear started (m; negative: it sank).
    pub top_dy_m: f64,
    /// Bonds broken so far, in both bags.
    pub bonds_broken: usize,
    /// The mean horizontal displacement since the shear started of the upper bag's skin
    /// disks that touch the top plate, of those that touch the lower bag, and of the lower
    /// bag's that touch the upper (m): the second less the third is the interface's slip.
    #[serde(deserialize_with = "nan::f64")]
    pub upper_top_dx_m: f64,
    /// See `upper_top_dx_m`.
    #[serde(deserialize_with = "nan::f64")]
    pub upper_bottom_dx_m: f64,
    /// See `upper_top_dx_m`.
    #[serde(deserialize_with = "nan::f64")]
    pub lower_top_dx_m: f64,
    /// The share of the interface's normal force carried by contacts at the Coulomb limit.
    #[serde(deserialize_with = "nan::f64")]
    pub interface_sliding_share: f64,
    /// The lower bag's horizontal force against the upper bag through the interface's
    /// friction, and through its contacts' normals, each over the interface's vertical
    /// force: their sum is the interface's `tau / sigma_v`.
    #[serde(deserialize_with = "nan::f64")]
    pub interface_friction_part: f64,
    /// See `interface_friction_part`.
    #[serde(deserialize_with = "nan::f64")]
    pub interface_normal_part: f64,
    /// The mobilised friction angle of the upper and of the lower bag's soil (degrees):
    /// `asin` of its mean stress's Mohr radius over centre.
    #[serde(deserialize_with = "nan::f64")]
    pub upper_soil_phi_deg: f64,
    /// See `upper_soil_phi_deg`.
    #[serde(deserialize_with = "nan::f64")]
    pub lower_soil_phi_deg: f64,
    /// The interface's horizontal extent (m): from the first to the last contact point
    /// between the bags; NaN when they do not touch.
    #[serde(default = "nan::absent", deserialize_with = "nan::f64")]
    pub interface_width_m: f64,
}

/// One shear: a bag type at one vertical stress.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShearCurve {
    /// The bag type.
    pub bag: BagSpacing,
    /// Target vertical stress (kPa).
    pub sigma_v_target_kpa: f64,
    /// The records, from the loaded state.
    pub records: Vec<ShearRecord>,
    /// Whether the shear reached steady sliding (the configuration's `steady_window` and
    /// `steady_change`) before its largest travel.
    #[serde(default)]
    pub steady: bool,
    /// Whether it reached its peak: it went on to steady sliding, or fell from the peak by
    /// more than `steady_change` of it over a last `steady_window` that starts after it.
    #[serde(default)]
    pub peak_reached: bool,
    /// The largest record of `tau / sigma_v` (NaN without records), reached or not.
    #[serde(default = "nan::absent", deserialize_with = "nan::f64")]
    pub largest_tau_over_sigma: f64,
    /// The largest mean `tau / sigma_v` over the configuration's peak window; NaN when the
    /// peak was not reached.
    #[serde(deserialize_with = "nan::f64")]
    pub peak_tau_over_sigma: f64,
    /// The mean `tau` and `sigma_v` (kPa) over that window (NaN when not reached).
    #[serde(deserialize_with = "nan::f64")]
    pub peak_tau_kpa: f64,
    /// See `peak_tau_kpa`.
    #[serde(deserialize_with = "nan::f64")]
    pub peak_sigma_v_kpa: f64,
    /// The travel at the end of that window (m).
    pub displacement_at_peak_m: f64,
    /// `tau / sigma_v` of steady sliding, over the last `steady_window` of travel: the mean
    /// frame force over the mean top plate force; NaN when the shear was not steady.
    #[serde(deserialize_with = "nan::f64")]
    pub residual_tau_over_sigma: f64,
    /// The same less the top plate's rise per travel over that window: the friction the
    /// sliding dissipates, with the work done on (or by) the vertical load taken out.
    #[serde(deserialize_with = "nan::f64")]
    pub residual_energy_corrected: f64,
    /// How far the top plate sank while it loaded the stack (m).
    pub settlement_m: f64,
    /// The bags' mean bond tension when loaded (N/m).
    pub loaded_mean_tension_n_per_m: f64,
    /// Steps of the loading.
    pub loading_steps: u64,
    /// Steps of the shear.
    pub shear_steps: u64,
    /// Disks and bonds of the stack.
    pub disks: usize,
    /// See `disks`.
    pub bonds: usize,
    /// Time step (s).
    pub dt_s: f64,
    /// Wall-clock time of the build, loading and shear (s).
    pub wall_seconds: f64,
    /// How the bags burst while the top plate loaded them, if they did: then there are no
    /// records, the peak and residual are NaN and the envelopes leave the shear out, and
    /// `loading_steps`, `settlement_m` and `loaded_mean_tension_n_per_m` are at the burst.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub burst: Option<StackBurst>,
    /// How a bag's skin tore while the stack was sheared, if it did: the shear ended at the
    /// record that saw the first broken bond, and its records end there.
    #[serde(default)]
    pub torn: Option<StackTear>,
}

/// How a stack burst while the top plate loaded it: its first broken bond, and where the
/// loading stood when the break was seen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StackBurst {
    /// Steps of the loading.
    pub loading_steps: u64,
    /// Why the bond broke.
    pub cause: BreakCause,
    /// Its tension and shear force when it broke (N/m).
    pub tension_n_per_m: f64,
    /// See `tension_n_per_m`.
    pub shear_n_per_m: f64,
    /// The top plate's stress (kPa).
    pub top_plate_kpa: f64,
    /// How far the top plate had sunk (m).
    pub sunk_m: f64,
    /// The bags' mean bond tension (N/m).
    pub mean_tension_n_per_m: f64,
    /// Bonds broken by then.
    pub bonds_broken: usize,
}

/// How a bag's skin tore while the stack was sheared: its first broken bond, and where the
/// shear stood at the record that saw it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StackTear {
    /// The upper frame's travel at that record (m).
    pub travel_m: f64,
    /// The world's step of the break.
    pub step: u64,
    /// Why the bond broke.
    pub cause: BreakCause,
    /// Its tension and shear force when it broke (N/m).
    pub tension_n_per_m: f64,
    /// See `tension_n_per_m`.
    pub shear_n_per_m: f64,
    /// Where it broke (m).
    pub x_m: f64,
    /// See `x_m`.
    pub y_m: f64,
    /// `tau / sigma_v` and the vertical stress (kPa) at that record.
    pub tau_over_sigma: f64,
    /// See `tau_over_sigma`.
    pub sigma_v_kpa: f64,
}

impl StackTear {
    /// The tear seen in `records` (the first record with a broken bond, `breaks[0]` the
    /// first break of the bond log), with the records after that one dropped: a shear goes
    /// on no further than the record that saw its skin tear (a checkpoint from before this
    /// rule may hold more).
    pub fn seen_in(records: &mut Vec<ShearRecord>, breaks: &[BondBreak]) -> Option<StackTear> {
        let k = records.iter().position(|r| r.bonds_broken > 0)?;
        let b = breaks.first()?;
        records.truncate(k + 1);
        let r = &records[k];
        Some(StackTear {
            travel_m: r.shear_displacement_m,
            step: b.step,
            cause: b.cause,
            tension_n_per_m: -b.normal_force,
            shear_n_per_m: b.shear_force.abs(),
            x_m: b.position.x,
            y_m: b.position.y,
            tau_over_sigma: r.tau_over_sigma,
            sigma_v_kpa: r.sigma_v_kpa,
        })
    }

    /// What happened, in words.
    pub fn describe(&self) -> String {
        format!(
            "a bond of the skins broke in {} after {:.2} mm of travel (tension {:.1} N/m, shear {:.1} N/m, at ({:.4}, \
             {:.4}) m; tau/sigma_v = {:.3} at sigma_v = {:.2} kPa): the bag tore while sheared, and the shear ends there",
            self.cause.name(),
            1e3 * self.travel_m,
            self.tension_n_per_m,
            self.shear_n_per_m,
            self.x_m,
            self.y_m,
            self.tau_over_sigma,
            self.sigma_v_kpa
        )
    }
}

impl ShearCurve {
    /// Bonds broken by the end of the shear, or by the burst of a stack that burst.
    pub fn bonds_broken(&self) -> usize {
        self.records.last().map_or(self.burst.map_or(0, |b| b.bonds_broken), |r| r.bonds_broken)
    }
}

impl StackBurst {
    /// What happened, in words.
    pub fn describe(&self) -> String {
        format!(
            "a bond broke in {} after {} steps of loading (tension {:.1} N/m, shear {:.1} N/m; the top plate at {:.2} \
             kPa, sunk {:.2} mm): the bags burst before they were sheared",
            self.cause.name(),
            self.loading_steps,
            self.tension_n_per_m,
            self.shear_n_per_m,
            self.top_plate_kpa,
            1e3 * self.sunk_m
        )
    }

    /// The burst as an error, for those who need the stack loaded (the LAMMPS export).
    pub fn error(&self, sigma_v: f64) -> Error {
        Error::NotReached {
            what: format!("a stack of two bags under {:.1} kPa", sigma_v / 1e3),
            detail: self.describe(),
            setting: Some("sigma_v_kpa"),
        }
    }
}

/// The shears of one bag type and the envelopes through their peaks and residuals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShearSeries {
    /// The bag type.
    pub bag: BagSpacing,
    /// Target vertical stresses (kPa).
    pub sigma_v_kpa: Vec<f64>,
    /// Peak and residual `tau / sigma_v`, one per vertical stress.
    pub peak_tau_over_sigma: Vec<f64>,
    /// See `peak_tau_over_sigma`.
    pub residual_tau_over_sigma: Vec<f64>,
    /// The angle of the line through the origin fitted to the peaks (`tau` against
    /// `sigma_v`, both the window's means), degrees.
    pub friction_angle_deg: f64,
    /// Its centred R².
    pub friction_r2: f64,
    /// The same through the residuals (`tau / sigma_v` at the target stress), degrees.
    pub residual_friction_angle_deg: f64,
    /// The least-squares line `tau = c + sigma_v tan(phi)` through the peaks (kPa, degrees,
    /// its R²): where `tau / sigma_v` falls as `sigma_v` grows, the bags resist distortion
    /// with a part that does not grow with the load, which a line through the origin hides.
    pub coulomb_cohesion_kpa: f64,
    /// See `coulomb_cohesion_kpa`.
    pub coulomb_friction_angle_deg: f64,
    /// See `coulomb_cohesion_kpa`.
    pub coulomb_r2: f64,
}

/// What the stacked shears measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StackedShearResult {
    /// The engine that ran them.
    pub engine: EngineKind,
    /// The configuration.
    pub config: StackedShearConfig,
    /// One series per bag type, in the order of `config.bag_types`.
    pub series: Vec<ShearSeries>,
    /// Every shear, bag type by bag type, the stresses in the order given.
    pub curves: Vec<ShearCurve>,
    /// The limit check, if it was run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit_check: Option<LimitCheck>,
    /// Its shears, bag type by bag type.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub limit_curves: Vec<ShearCurve>,
    /// Wall-clock time of all shears (s).
    pub wall_seconds: f64,
}

impl ShearSeries {
    /// The series of bag type `bag` among `curves`, its envelopes through the peaks that
    /// were reached and the residuals of the shears that were steady (a stack that burst
    /// while loaded has neither).
    pub fn of(bag: BagSpacing, curves: &[ShearCurve]) -> Self {
        let cs: Vec<&ShearCurve> = curves.iter().filter(|c| c.bag == bag).collect();
        let peaks: Vec<(f64, f64)> =
            cs.iter().filter(|c| c.peak_reached).map(|c| (c.peak_sigma_v_kpa, c.peak_tau_kpa)).collect();
        let residuals: Vec<(f64, f64)> = cs
            .iter()
            .filter(|c| c.steady)
            .map(|c| (c.sigma_v_target_kpa, c.residual_tau_over_sigma * c.sigma_v_target_kpa))
            .collect();
        let (slope, r2) = fit_through_origin(&peaks);
        let (c, tan_phi, coulomb_r2) = fit_line(&peaks);
        ShearSeries {
            bag,
            sigma_v_kpa: cs.iter().map(|c| c.sigma_v_target_kpa).collect(),
            peak_tau_over_sigma: cs.iter().map(|c| c.peak_tau_over_sigma).collect(),
            residual_tau_over_sigma: cs.iter().map(|c| c.residual_tau_over_sigma).collect(),
            friction_angle_deg: slope.atan().to_degrees(),
            friction_r2: r2,
            residual_friction_angle_deg: fit_through_origin(&residuals).0.atan().to_degrees(),
            coulomb_cohesion_kpa: c,
            coulomb_friction_angle_deg: tan_phi.atan().to_degrees(),
            coulomb_r2,
        }
    }
}

impl StackedShearResult {
    /// The series of bag type `bag`.
    pub fn series_of(&self, bag: BagSpacing) -> Option<&ShearSeries> {
        self.series.iter().find(|s| s.bag == bag)
    }
}

/// The case's name in files and frames: `overlapping_5kpa`.
pub fn case_name(bag: BagSpacing, sigma_v_kpa: f64) -> String {
    format!("{}_{}kpa", bag.name(), sigma_v_kpa)
}

/// `tau / sigma_v` over the whole travel of `records` (mean `tau` over mean `sigma_v`, the
/// record at the start left out): where the curve keeps rising and its peak is its end,
/// the steadiest measure of a shear, and the one its rate was chosen by.
pub fn mean_of(records: &[ShearRecord]) -> f64 {
    let (tau, sv) = records.iter().skip(1).fold((0.0, 0.0), |(t, s), r| (t + r.tau_kpa, s + r.sigma_v_kpa));
    tau / sv
}

/// The records of the last `window` of travel of `records` (the one at the start left out).
pub fn residual_window(records: &[ShearRecord], window: f64) -> Vec<&ShearRecord> {
    let end = records.last().map_or(0.0, |r| r.shear_displacement_m);
    // A hair under the window, so that a window of whole records takes them all.
    records.iter().skip(1).filter(|r| r.shear_displacement_m >= end - window * (1.0 + 1e-9)).collect()
}

/// `tau / sigma_v` over the last `window` of travel of `records`, and the same less the top
/// plate's rise per travel there.
pub fn residual_of(records: &[ShearRecord], window: f64) -> (f64, f64) {
    let tail = residual_window(records, window);
    let (tau, sv) = tail.iter().fold((0.0, 0.0), |(t, s), r| (t + r.tau_kpa, s + r.sigma_v_kpa));
    let ratio = tau / sv;
    match (tail.first(), tail.last()) {
        (Some(a), Some(b)) if b.shear_displacement_m > a.shear_displacement_m => {
            (ratio, ratio - (b.top_dy_m - a.top_dy_m) / (b.shear_displacement_m - a.shear_displacement_m))
        }
        _ => (ratio, ratio),
    }
}

/// The interface-friction test's effective friction of overlapping bag disks on
/// overlapping ones, as this project measures it (`validation/paper/bag_friction/reference`,
/// the strips' peak thrust over their normal force, Fig. 6).
pub const STRIP_MU_EFF_OVERLAPPING: f64 = 0.474;

/// The same for non-overlapping bag disks.
pub const STRIP_MU_EFF_NON_OVERLAPPING: f64 = 0.848;

/// How close the limit check's interface must come to the strips' (a share of theirs).
pub const LIMIT_CHECK_TOLERANCE: f64 = 0.05;

/// The limit check: framed bags whose soil is a bonded solid, sheared by the same frames at
/// one vertical stress, so that only their skins' interface gives. Its peak `tau / sigma_v`
/// should be the strips' effective friction (Fig. 6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LimitCheck {
    /// The vertical stress (kPa).
    pub sigma_v_kpa: f64,
    /// Peak `tau / sigma_v` of the overlapping bags and of the non-overlapping ones: the
    /// largest record of their push (NaN where not run).
    #[serde(deserialize_with = "nan::f64")]
    pub overlapping_mu: f64,
    /// See `overlapping_mu`.
    #[serde(deserialize_with = "nan::f64")]
    pub non_overlapping_mu: f64,
    /// The strips' effective friction, each bag type's.
    pub strips_overlapping_mu: f64,
    /// See `strips_overlapping_mu`.
    pub strips_non_overlapping_mu: f64,
    /// The mean `tau / sigma_v` of each over the push's last spacing: sliding over the
    /// grooves, climbing and descending.
    #[serde(deserialize_with = "nan::f64")]
    pub overlapping_residual: f64,
    /// See `overlapping_residual`.
    #[serde(deserialize_with = "nan::f64")]
    pub non_overlapping_residual: f64,
    /// Whether every bag type run came within [`LIMIT_CHECK_TOLERANCE`] of the strips.
    pub passes: bool,
}

impl LimitCheck {
    /// The check of the solid-soil shears `curves` at `sigma_v_kpa`.
    pub fn of(sigma_v_kpa: f64, curves: &[ShearCurve]) -> Self {
        let of = |bag: BagSpacing| curves.iter().find(|c| c.bag == bag);
        let peak = |bag| of(bag).map_or(f64::NAN, |c| c.largest_tau_over_sigma);
        // Over the last of the push's spacings.
        let residual = |bag| {
            of(bag).map_or(f64::NAN, |c| {
                let travel = c.records.last().map_or(0.0, |r| r.shear_displacement_m);
                residual_of(&c.records, travel / super::run::LIMIT_SPACINGS).0
            })
        };
        let strips = |bag| match bag {
            BagSpacing::Overlapping => STRIP_MU_EFF_OVERLAPPING,
            BagSpacing::NonOverlapping => STRIP_MU_EFF_NON_OVERLAPPING,
        };
        let passes = !curves.is_empty()
            && curves
                .iter()
                .all(|c| (c.largest_tau_over_sigma - strips(c.bag)).abs() <= LIMIT_CHECK_TOLERANCE * strips(c.bag));
        LimitCheck {
            sigma_v_kpa,
            overlapping_mu: peak(BagSpacing::Overlapping),
            non_overlapping_mu: peak(BagSpacing::NonOverlapping),
            strips_overlapping_mu: STRIP_MU_EFF_OVERLAPPING,
            strips_non_overlapping_mu: STRIP_MU_EFF_NON_OVERLAPPING,
            overlapping_residual: residual(BagSpacing::Overlapping),
            non_overlapping_residual: residual(BagSpacing::NonOverlapping),
            passes,
        }
    }
}
