//! The stacked-shear test's `summary.json`: per bag type, each vertical stress's peak and
//! residual `tau / sigma_v`, and the envelopes' friction angles.

use serde::{Deserialize, Serialize};

use super::result::{mean_of, residual_window, LimitCheck, ShearCurve, ShearRecord, StackedShearResult};
use crate::lab::bag::BagSpacing;
use crate::output::nan;

/// The summary of one bag type in `summary.json`; its lists follow `sigma_v_kpa`. Where a
/// stack burst while loaded, its settlement, tension and loading steps are those at the
/// burst.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShearBagSummary {
    /// The vertical stresses (kPa).
    #[serde(default)]
    pub sigma_v_kpa: Vec<f64>,
    /// Whether each shear reached steady sliding; its residual is read only then.
    #[serde(default)]
    pub steady: Vec<bool>,
    /// Whether each shear reached its peak (steady after it, or fallen from it); its peak is
    /// read only then.
    #[serde(default)]
    pub peak_reached: Vec<bool>,
    /// The largest record of `tau / sigma_v` of each shear, its peak reached or not.
    #[serde(default, deserialize_with = "nan::list")]
    pub largest_tau_over_sigma: Vec<f64>,
    /// Of the upper frame's travel at the end, the shares taken by the upper bag's skin
    /// sliding under the top plate, by the upper bag's distortion (its top skin against its
    /// bottom skin: the soil's shear and its sliding inside the skin), by the interface's
    /// slip, and by the lower bag's distortion (its top skin's travel), in that order.
    #[serde(default, deserialize_with = "nan::list")]
    pub travel_shares: Vec<f64>,
    /// Peak `tau / sigma_v`: the largest mean over the peak window, where reached.
    #[serde(deserialize_with = "nan::list")]
    pub peak_tau_over_sigma: Vec<f64>,
    /// Mean `tau / sigma_v` over the whole travel.
    #[serde(deserialize_with = "nan::list")]
    pub mean_tau_over_sigma: Vec<f64>,
    /// Residual `tau / sigma_v`: over the steady window, where steady.
    #[serde(deserialize_with = "nan::list")]
    pub residual_tau_over_sigma: Vec<f64>,
    /// The residual less the top plate's rise per travel (the friction the sliding
    /// dissipates, the vertical load's work taken out).
    #[serde(deserialize_with = "nan::list")]
    pub residual_energy_corrected: Vec<f64>,
    /// Angle of the peak envelope (line through the origin), degrees.
    #[serde(deserialize_with = "nan::f64")]
    pub friction_angle_deg: f64,
    /// Its centred R².
    #[serde(deserialize_with = "nan::f64")]
    pub friction_r2: f64,
    /// Angle of the residual envelope, degrees.
    #[serde(deserialize_with = "nan::f64")]
    pub residual_friction_angle_deg: f64,
    /// The least-squares line `tau = c + sigma_v tan(phi)` through the peaks: `c` (kPa),
    /// `phi` (degrees) and its R² (NaN in runs before it was fitted).
    #[serde(default = "nan::absent", deserialize_with = "nan::f64")]
    pub coulomb_cohesion_kpa: f64,
    /// See `coulomb_cohesion_kpa`.
    #[serde(default = "nan::absent", deserialize_with = "nan::f64")]
    pub coulomb_friction_angle_deg: f64,
    /// See `coulomb_cohesion_kpa`.
    #[serde(default = "nan::absent", deserialize_with = "nan::f64")]
    pub coulomb_r2: f64,
    /// Pusher travel at the peak (m).
    #[serde(deserialize_with = "nan::list")]
    pub displacement_at_peak_m: Vec<f64>,
    /// How far the top plate sank while it loaded the stack (m).
    #[serde(deserialize_with = "nan::list")]
    pub settlement_m: Vec<f64>,
    /// The bags' mean bond tension when loaded (N/m).
    #[serde(deserialize_with = "nan::list")]
    pub loaded_mean_tension_n_per_m: Vec<f64>,
    /// The upper bag's rotation at the end (degrees, anticlockwise).
    #[serde(deserialize_with = "nan::list")]
    pub final_rotation_deg: Vec<f64>,
    /// Its horizontal displacement at the end (m).
    #[serde(deserialize_with = "nan::list")]
    pub final_upper_dx_m: Vec<f64>,
    /// Bonds broken by the end.
    pub bonds_broken: Vec<usize>,
    /// How far the bags' surfaces slid on one another by the end (m): the upper skin's
    /// displacement where it touches the lower bag less the lower skin's where it touches
    /// the upper.
    #[serde(deserialize_with = "nan::list")]
    pub final_interface_slip_m: Vec<f64>,
    /// Over the last quarter of the travel, the mean share of the interface's normal force
    /// at the Coulomb limit.
    #[serde(deserialize_with = "nan::list")]
    pub residual_interface_sliding_share: Vec<f64>,
    /// Over the same quarter, the mean of the interface's resistance through its contacts'
    /// friction and through their normals, each over its vertical force.
    #[serde(deserialize_with = "nan::list")]
    pub residual_interface_friction_part: Vec<f64>,
    /// See `residual_interface_friction_part`.
    #[serde(deserialize_with = "nan::list")]
    pub residual_interface_normal_part: Vec<f64>,
    /// The interface's horizontal extent when loaded and at the end (m).
    #[serde(deserialize_with = "nan::list")]
    pub loaded_interface_width_m: Vec<f64>,
    /// See `loaded_interface_width_m`.
    #[serde(deserialize_with = "nan::list")]
    pub final_interface_width_m: Vec<f64>,
    /// Whether each stack burst while the top plate loaded it: then its measures of the shear
    /// are NaN (`null`) and the envelopes leave it out.
    #[serde(default)]
    pub burst_while_loaded: Vec<bool>,
    /// Whether a bag's skin tore while each stack was sheared: its shear ended there, its
    /// peak counts where it was reached before, and it has no residual.
    #[serde(default)]
    pub torn_while_sheared: Vec<bool>,
    /// The travel at which it tore (m), `null` where the skins held.
    #[serde(default)]
    pub torn_at_travel_m: Vec<Option<f64>>,
    /// Disks of each stack.
    pub disks: Vec<usize>,
    /// Steps of the loading and of the shear.
    pub loading_steps: Vec<u64>,
    /// See `loading_steps`.
    pub shear_steps: Vec<u64>,
    /// Time step (s).
    pub dt_s: f64,
    /// Wall-clock time of each shear (s).
    #[serde(deserialize_with = "nan::list")]
    pub wall_seconds: Vec<f64>,
}

/// The mean of `f` over the records of the last `window` of each curve's travel, the window
/// of its residual.
fn tail_means(curves: &[&ShearCurve], window: f64, f: impl Fn(&ShearRecord) -> f64) -> Vec<f64> {
    curves
        .iter()
        .map(|c| {
            let tail = residual_window(&c.records, window);
            tail.iter().map(|r| f(r)).sum::<f64>() / tail.len() as f64
        })
        .collect()
}

/// The shares of the travel at the end of `c` ([`ShearBagSummary::travel_shares`]),
/// flattened curve by curve (NaN for a stack without records).
fn travel_shares(curves: &[&ShearCurve]) -> Vec<f64> {
    curves
        .iter()
        .flat_map(|c| match c.records.last() {
            Some(r) if r.shear_displacement_m > 0.0 => {
                let d = r.shear_displacement_m;
                [
                    (d - r.upper_top_dx_m) / d,
                    (r.upper_top_dx_m - r.upper_bottom_dx_m) / d,
                    (r.upper_bottom_dx_m - r.lower_top_dx_m) / d,
                    r.lower_top_dx_m / d,
                ]
            }
            _ => [f64::NAN; 4],
        })
        .collect()
}

impl ShearBagSummary {
    fn of(curves: &[&ShearCurve], series: &super::result::ShearSeries, window: f64) -> Self {
        let last = |c: &ShearCurve| c.records.last().copied();
        ShearBagSummary {
            sigma_v_kpa: series.sigma_v_kpa.clone(),
            steady: curves.iter().map(|c| c.steady).collect(),
            peak_reached: curves.iter().map(|c| c.peak_reached).collect(),
            largest_tau_over_sigma: curves.iter().map(|c| c.largest_tau_over_sigma).collect(),
            travel_shares: travel_shares(curves),
            peak_tau_over_sigma: series.peak_tau_over_sigma.clone(),
            mean_tau_over_sigma: curves.iter().map(|c| mean_of(&c.records)).collect(),
            residual_tau_over_sigma: series.residual_tau_over_sigma.clone(),
            residual_energy_corrected: curves.iter().map(|c| c.residual_energy_corrected).collect(),
            friction_angle_deg: series.friction_angle_deg,
            friction_r2: series.friction_r2,
            residual_friction_angle_deg: series.residual_friction_angle_deg,
            coulomb_cohesion_kpa: series.coulomb_cohesion_kpa,
            coulomb_friction_angle_deg: series.coulomb_friction_angle_deg,
            coulomb_r2: series.coulomb_r2,
            displacement_at_peak_m: curves.iter().map(|c| c.displacement_at_peak_m).collect(),
            settlement_m: curves.iter().map(|c| c.settlement_m).collect(),
            loaded_mean_tension_n_per_m: curves.iter().map(|c| c.loaded_mean_tension_n_per_m).collect(),
            final_rotation_deg: curves.iter().map(|c| last(c).map_or(f64::NAN, |r| r.upper_rotation_deg)).collect(),
            final_upper_dx_m: curves.iter().map(|c| last(c).map_or(f64::NAN, |r| r.upper_dx_m)).collect(),
            bonds_broken: curves.iter().map(|c| c.bonds_broken()).collect(),
            final_interface_slip_m: curves
                .iter()
                .map(|c| last(c).map_or(f64::NAN, |r| r.upper_bottom_dx_m - r.lower_top_dx_m))
                .collect(),
            residual_interface_sliding_share: tail_means(curves, window, |r| r.interface_sliding_share),
            residual_interface_friction_part: tail_means(curves, window, |r| r.interface_friction_part),
            residual_interface_normal_part: tail_means(curves, window, |r| r.interface_normal_part),
            loaded_interface_width_m: curves
                .iter()
                .map(|c| c.records.first().map_or(f64::NAN, |r| r.interface_width_m))
                .collect(),
            final_interface_width_m: curves.iter().map(|c| last(c).map_or(f64::NAN, |r| r.interface_width_m)).collect(),
            burst_while_loaded: curves.iter().map(|c| c.burst.is_some()).collect(),
            torn_while_sheared: curves.iter().map(|c| c.torn.is_some()).collect(),
            torn_at_travel_m: curves.iter().map(|c| c.torn.map(|t| t.travel_m)).collect(),
            disks: curves.iter().map(|c| c.disks).collect(),
            loading_steps: curves.iter().map(|c| c.loading_steps).collect(),
            shear_steps: curves.iter().map(|c| c.shear_steps).collect(),
            dt_s: curves.first().map_or(0.0, |c| c.dt_s),
            wall_seconds: curves.iter().map(|c| c.wall_seconds).collect(),
        }
    }
}

/// The summary written as `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StackedShearSummary {
    /// Engine name.
    pub engine: String,
    /// Preset name.
    pub preset: String,
    /// The vertical stresses (kPa).
    pub sigma_v_kpa: Vec<f64>,
    /// The friction coefficient between the bags' disks.
    pub interface_mu_input: f64,
    /// Pusher speed (m/s).
    pub shear_speed_m_per_s: f64,
    /// The pusher's travel at the end (m).
    pub max_shear_displacement_m: f64,
    /// The travel the peak is averaged over (m).
    pub peak_window_m: f64,
    /// Local damping of the loading.
    pub local_damping: f64,
    /// Local damping of the shear.
    pub shear_local_damping: f64,
    /// The bags' width as built, over which the forces are taken as stresses (m).
    pub bag_b_m: f64,
    /// Whether each bag was held in a frame, and the frames' gap at the interface (m; null
    /// unframed).
    #[serde(default)]
    pub framed: bool,
    /// See `framed`.
    #[serde(default = "nan::absent", deserialize_with = "nan::f64")]
    pub frame_gap_m: f64,
    /// The friction coefficient between each bag's soil and its skin.
    #[serde(default)]
    pub bag_soil_mu: f64,
    /// The steady-sliding window (m) and bound (the change across it as a share of its mean).
    #[serde(default = "nan::absent", deserialize_with = "nan::f64")]
    pub steady_window_m: f64,
    /// See `steady_window_m`.
    #[serde(default = "nan::absent", deserialize_with = "nan::f64")]
    pub steady_change: f64,
    /// The limit check, if it was run: framed bags of solid soil.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit_check: Option<LimitCheck>,
    /// The non-overlapping bags, if they were run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub non_overlapping: Option<ShearBagSummary>,
    /// The overlapping bags, if they were run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlapping: Option<ShearBagSummary>,
    /// Wall-clock time of all shears (s).
    pub wall_seconds: f64,
}

impl StackedShearResult {
    /// The summary of the runs.
    pub fn summary(&self) -> StackedShearSummary {
        let c = &self.config;
        let of = |bag: BagSpacing| {
            let series = self.series_of(bag)?;
            let curves: Vec<&ShearCurve> = self.curves.iter().filter(|x| x.bag == bag).collect();
            Some(ShearBagSummary::of(&curves, series, c.steady_window))
        };
        StackedShearSummary {
            engine: self.engine.name().into(),
            preset: c.preset.clone(),
            sigma_v_kpa: c.sigma_v_kpa.clone(),
            interface_mu_input: c.interface_mu,
            shear_speed_m_per_s: c.shear_speed,
            max_shear_displacement_m: c.max_shear_displacement,
            peak_window_m: c.peak_window,
            local_damping: c.bag.loading.local_damping,
            shear_local_damping: c.shear_local_damping,
            bag_b_m: c.bag.bag_b,
            framed: c.framed,
            frame_gap_m: if c.framed { c.frame_gap } else { f64::NAN },
            bag_soil_mu: c.bag_soil_mu,
            steady_window_m: c.steady_window,
            steady_change: c.steady_change,
            limit_check: self.limit_check.clone(),
            non_overlapping: of(BagSpacing::NonOverlapping),
            overlapping: of(BagSpacing::Overlapping),
            wall_seconds: self.wall_seconds,
        }
    }
}
