//! The friction test's `summary.json`: per bag type, the runs' peaks, the fitted lines and
//! `mu_eff`.

use serde::{Deserialize, Serialize};

use super::run::{FrictionResult, FrictionRun};
use crate::lab::bag::BagSpacing;

/// The summary of one bag type in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrictionBagSummary {
    /// Bonds broken over all its runs (should be none).
    pub bonds_broken: usize,
    /// Disks in the lower and upper strips.
    pub disks_lower_upper: Option<(usize, usize)>,
    /// Time step (s).
    pub dt_s: Option<f64>,
    /// Normal forces (N/m).
    pub fn_n: Vec<f64>,
    /// Peak pusher forces (N/m).
    pub fs_peak_n: Vec<f64>,
    /// Intercept of the free line fit (N/m).
    pub line_intercept_n: f64,
    /// R² of the free line fit.
    pub line_r2: f64,
    /// Slope of the free line fit.
    pub line_slope: f64,
    /// Slope of the line through the origin: the apparent friction coefficient.
    pub mu_eff: f64,
    /// Centred R² of that line.
    pub r2: f64,
    /// Steps of each run (settling and push).
    pub steps_per_run: Option<u64>,
    /// Pusher travel at the peak, per normal force (m).
    pub travel_at_peak_m: Vec<f64>,
    /// True if the upper strip stayed on the lower one in every run.
    pub upper_stayed_on_lower: bool,
}

/// The summary written as `summary.json` (fields in the order the file has them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrictionSummary {
    /// Engine name.
    pub engine: String,
    /// The interface friction coefficient given.
    pub interface_mu_input: f64,
    /// Local damping coefficient.
    pub local_damping: f64,
    /// The non-overlapping bag, if it was run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub non_overlapping: Option<FrictionBagSummary>,
    /// The overlapping bag, if it was run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlapping: Option<FrictionBagSummary>,
    /// Pusher speed (m/s).
    pub push_speed_m_per_s: f64,
    /// The units of the forces.
    pub units: String,
    /// Length of the upper strip in disk spacings.
    pub upper_spacings: usize,
    /// Wall-clock time of all runs (s).
    pub wall_seconds: f64,
}

impl FrictionSummary {
    /// The summary of bag type `bag`, if it was run.
    pub fn bag(&self, bag: BagSpacing) -> Option<&FrictionBagSummary> {
        match bag {
            BagSpacing::Overlapping => self.overlapping.as_ref(),
            BagSpacing::NonOverlapping => self.non_overlapping.as_ref(),
        }
    }
}

impl FrictionResult {
    /// The summary of this result.
    pub fn summary(&self) -> FrictionSummary {
        let mut summary = FrictionSummary {
            engine: self.engine.name().into(),
            interface_mu_input: self.config.interface_mu,
            local_damping: self.config.local_damping,
            non_overlapping: None,
            overlapping: None,
            push_speed_m_per_s: self.config.push_speed,
            units: "forces per metre of thickness: fn_n and fs_peak_n in N/m (N for a 1 m slice)".into(),
            upper_spacings: self.config.upper_spacings,
            wall_seconds: self.wall_seconds,
        };
        for s in &self.series {
            let runs: Vec<&FrictionRun> = self.runs.iter().filter(|x| x.bag == s.bag).collect();
            let b = FrictionBagSummary {
                bonds_broken: runs.iter().map(|x| x.bonds_broken).sum(),
                disks_lower_upper: runs.first().map(|x| x.disks),
                dt_s: runs.first().map(|x| x.dt),
                fn_n: s.fn_n.clone(),
                fs_peak_n: s.fs_peak_n.clone(),
                line_intercept_n: s.line_intercept,
                line_r2: s.line_r2,
                line_slope: s.line_slope,
                mu_eff: s.mu_eff,
                r2: s.r2,
                steps_per_run: runs.first().map(|x| x.steps),
                travel_at_peak_m: runs.iter().map(|x| x.travel_at_peak).collect(),
                upper_stayed_on_lower: runs.iter().all(|x| x.upper_stayed_on_lower),
            };
            match s.bag {
                BagSpacing::Overlapping => summary.overlapping = Some(b),
                BagSpacing::NonOverlapping => summary.non_overlapping = Some(b),
            }
        }
        summary
    }
}
