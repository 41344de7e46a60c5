//! The soilbag's quasi-static study (docs/MODEL.md §4.4): the paper soilbag's strength at
//! the first break for several damping settings, each from a fast loading down by halvings
//! of the rate, so that the zero-rate strength can be read where the settings meet, and the
//! cheapest setting within reach of it chosen for the preset. The runs are those of the
//! convergence study's machinery ([`super::convergence::run_case`]), in their own folder;
//! `summary.json` lists them with the energy the numerical damping took, the zero-rate
//! estimates and the preset chosen.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::convergence::{run_dir, StudyCase, StudyRun};
use crate::error::{Error, Result};
use crate::lab::soilbag::{read_soilbag_summary, SoilPhi};
use crate::output::{ensure_dir, rewrite_summary, write_json};
use crate::plot::{LegendPosition, LinePlot};

/// The study's group name, in each case.
pub const GROUP: &str = "quasi_static";

/// The damping settings: local damping and the dashpots' critical damping ratio (contacts
/// and bonds). PFC's 0.7 is the old preset's, studied in the convergence study.
pub const SETTINGS: [(f64, f64); 3] = [(0.3, 0.0), (0.1, 0.0), (0.0, 0.05)];

/// The rates, fastest first: each a halving of the one before.
pub const RATES: [f64; 3] = [0.2, 0.1, 0.05];

/// The pressures of the first part of the study (kPa): the lowest, where the rate matters
/// most, and the highest.
pub const PRESSURES: [f64; 2] = [25.0, 100.0];

/// The candidate for the preset: local damping, dashpot ratio and strain rate (1/s). Its
/// runs get three seeds at every pressure.
pub const CANDIDATE: (f64, f64, f64) = (0.0, 0.05, 0.2);

/// The seeds of the candidate's runs (the first is the packing every other run has).
pub const SEEDS: [u64; 3] = [1, 2, 3];

/// The candidate slowed near the first break: from the record where the largest tension
/// reaches this fraction of the strength, at the candidate's rate over this divisor. The
/// dashpots' drag follows the rate, and the strength is read at the break; 0.7 of the
/// strength is reached 0.06-0.08 of strain before it at the candidate's rate.
pub const SLOWED: (f64, u32) = (0.7, 2);

/// More seeds of the candidate at its rate and at half of it, at 100 kPa: there the
/// three seeds' means at the two rates differ by 2.7% with a standard error as large as
/// half of it, and the slowed runs match the candidate's rate, so whether the rate changes
/// the strength at all needs more first breaks.
pub const MORE_SEEDS: [u64; 3] = [4, 5, 6];

/// The preset's rate (1/s), chosen from the runs above by the rate effect common to all
/// four pressures ([`zero_rates`]): the rate at which it costs less than 2% of the
/// strength, with at most 2.5 million steps to the first break at every pressure
/// (1.6 times the 1.14-1.34 million of 0.2 /s). Every seed at every pressure, so that the
/// preset is judged on its own runs.
pub const PRESET_RATE: f64 = 0.125;

/// Every pressure of the paper's test (kPa).
pub const ALL_PRESSURES: [f64; 4] = [25.0, 50.0, 75.0, 100.0];

/// Every run of the study, in the order that settles the preset soonest: each setting at
/// the fastest rate; the candidate's seeds at every pressure (the scatter every later
/// comparison needs) and the candidate at twice its rate; then the candidate's halvings,
/// then the other settings' (local damping converges slowly, and its runs cost most).
pub fn plan() -> Vec<StudyCase> {
    let case = |p: f64, (local, dashpot): (f64, f64), rate: f64, seed: u64| {
        let mut c = StudyCase::base(GROUP, p);
        c.strain_rate = rate;
        c.local_damping = local;
        c.contact_damping = dashpot;
        c.seed = seed;
        c.named()
    };
    let (local, dashpot, fast) = CANDIDATE;
    let mut settings = SETTINGS.to_vec();
    settings.sort_by_key(|s| *s != (local, dashpot));
    let mut out = Vec::new();
    let mut push = |c: StudyCase| {
        if !out.iter().any(|o: &StudyCase| o.name == c.name) {
            out.push(c);
        }
    };
    for &setting in &settings {
        for p in PRESSURES {
            push(case(p, setting, RATES[0], SEEDS[0]));
        }
    }
    for seed in SEEDS {
        for p in ALL_PRESSURES {
            push(case(p, (local, dashpot), fast, seed));
        }
    }
    // The candidate at twice its rate: whether a faster preset would do.
    for p in PRESSURES {
        push(case(p, (local, dashpot), 2.0 * fast, SEEDS[0]));
    }
    // Each halving of the candidate's setting, then of the others (slow to converge).
    for &setting in &settings {
        for rate in &RATES[1..] {
            for p in PRESSURES {
                push(case(p, setting, *rate, SEEDS[0]));
            }
        }
    }
    // The candidate's other seeds at half its rate: one first break is one event, so the
    // rate's effect is judged on the seeds' means, not on one specimen's series.
    for seed in &SEEDS[1..] {
        for p in PRESSURES {
            push(case(p, (local, dashpot), 0.5 * fast, *seed));
        }
    }
    // The candidate slowed near the break, on the seeds of the half rate's runs: each pair
    // of one seed differs only after the slowing.
    for seed in SEEDS {
        for p in PRESSURES {
            let mut c = case(p, (local, dashpot), fast, seed);
            c.slow_near_break = Some(SLOWED);
            push(c.named());
        }
    }
    // More seeds at 100 kPa, each at the candidate's rate and at half of it.
    for seed in MORE_SEEDS {
        for rate in [fast, 0.5 * fast] {
            push(case(PRESSURES[1], (local, dashpot), rate, seed));
        }
    }
    // The half rate at the middle pressures, every seed: at 25 kPa halving the rate changed
    // the seeds' mean within their scatter, at 100 kPa not; where between does it start?
    for seed in SEEDS {
        for p in [ALL_PRESSURES[1], ALL_PRESSURES[2]] {
            push(case(p, (local, dashpot), 0.5 * fast, seed));
        }
    }
    for seed in SEEDS {
        for p in ALL_PRESSURES {
            push(case(p, (local, dashpot), PRESET_RATE, seed));
        }
    }
    out
}

/// A zero-rate estimate at one pressure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ZeroRate {
    /// Confining pressure (kPa).
    pub confining_kpa: f64,
    /// sigma1 at the first break extrapolated to zero rate (kPa).
    pub sigma1_kpa: f64,
    /// Its uncertainty (kPa).
    pub uncertainty_kpa: f64,
    /// How it was found.
    pub method: String,
}

/// The candidate's seeds at one pressure and rate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedScatter {
    /// Confining pressure (kPa).
    pub confining_kpa: f64,
    /// Axial strain rate (1/s).
    #[serde(default)]
    pub strain_rate: f64,
    /// Its slowing near the first break ([`SLOWED`]), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slow_near_break: Option<(f64, u32)>,
    /// The seeds run.
    pub seeds: Vec<u64>,
    /// sigma1 at the first break of each (kPa).
    pub sigma1_kpa: Vec<f64>,
    /// Their mean (kPa).
    pub mean_kpa: f64,
    /// Their sample standard deviation (kPa).
    pub std_kpa: f64,
}

/// The candidate's setting at each pressure and rate with runs: its rate, half of it, and
/// its rate slowed near the break.
fn seed_scatter(runs: &[StudyRun]) -> Vec<SeedScatter> {
    let (local, dashpot, fast) = CANDIDATE;
    let mut out = Vec::new();
    let loadings = [(fast, None), (PRESET_RATE, None), (0.5 * fast, None), (fast, Some(SLOWED))];
    for (p, (rate, slow)) in ALL_PRESSURES.iter().flat_map(|&p| loadings.map(|l| (p, l))) {
        let mut these: Vec<&StudyRun> = runs
            .iter()
            .filter(|r| {
                r.case.confining_kpa == p
                    && r.case.damped(local, dashpot)
                    && r.case.strain_rate == rate
                    && r.case.slow_near_break == slow
            })
            .collect();
        these.sort_by_key(|r| r.case.seed);
        if these.is_empty() {
            continue;
        }
        let sigma1: Vec<f64> = these.iter().map(|r| r.sigma1_at_first_break_kpa).collect();
        let (mean, sd) = crate::fit::mean_and_sample_sd(&sigma1);
        out.push(SeedScatter {
            confining_kpa: p,
            strain_rate: rate,
            slow_near_break: slow,
            seeds: these.iter().map(|r| r.case.seed).collect(),
            sigma1_kpa: sigma1,
            mean_kpa: mean,
            std_kpa: sd,
        });
    }
    out
}

/// The paper preset's setting, and how it meets the study's criteria: its seeds' mean
/// within 2% of the zero-rate strength at every pressure, the damping at most 2% of the
/// walls' work up to the first break, at most 2.5 million steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PresetChoice {
    /// Local damping while compressed.
    pub local_damping: f64,
    /// Critical damping ratio of the contact and bond dashpots.
    pub contact_damping: f64,
    /// Axial strain rate (1/s), or the rate law.
    pub strain_rate: String,
    /// The pressures with a zero-rate estimate (kPa).
    pub confining_kpa: Vec<f64>,
    /// The preset's seeds' mean over the zero-rate strength at each of them, less 1.
    pub relative_to_zero_rate: Vec<f64>,
    /// The zero-rate estimate's own uncertainty over its value at each of them.
    pub zero_rate_relative_uncertainty: Vec<f64>,
    /// The preset's seeds' standard deviation over their mean at each of them.
    pub seeds_relative_std: Vec<f64>,
    /// The largest share of the walls' work the damping took up to the first break in the
    /// preset's runs.
    pub largest_damping_share: f64,
    /// The most steps to the first break in the preset's runs.
    pub most_steps_to_first_break: u64,
}

impl PresetChoice {
    /// The paper preset's setting against the study's `runs`, `seeds` and `zero_rate`.
    fn of(runs: &[StudyRun], seeds: &[SeedScatter], zero_rate: &[ZeroRate]) -> PresetChoice {
        let paper = crate::lab::soilbag::SoilbagConfig::paper(crate::engine::EngineKind::Reference);
        let (local, dashpot, rate) = (paper.loading.local_damping, paper.contact_damping, paper.loading.strain_rate);
        let slow = paper.slow_near_break.map(|s| (s.at_tension_fraction, s.rate_divisor));
        let setting = |c: &StudyCase| c.damped(local, dashpot) && c.strain_rate == rate && c.slow_near_break == slow;
        let preset_runs = runs.iter().filter(|r| setting(&r.case));
        let (mut share, mut steps) = (0.0_f64, 0_u64);
        for r in preset_runs {
            share = share.max(r.damping_energy_share_at_break);
            steps = steps.max(r.steps_to_first_break);
        }
        let mut choice = PresetChoice {
            local_damping: local,
            contact_damping: dashpot,
            strain_rate: match slow {
                Some((f, n)) => format!("{rate}, {} from a tension of {f} of the strength", rate / n as f64),
                None => format!("{rate}"),
            },
            confining_kpa: Vec::new(),
            relative_to_zero_rate: Vec::new(),
            zero_rate_relative_uncertainty: Vec::new(),
            seeds_relative_std: Vec::new(),
            largest_damping_share: share,
            most_steps_to_first_break: steps,
        };
        // The zero-rate estimates fit every seed: the preset's seeds' mean is compared with
        // them, so that one first break's scatter does not decide.
        for z in zero_rate {
            let at_rate = seeds
                .iter()
                .find(|s| s.confining_kpa == z.confining_kpa && s.strain_rate == rate && s.slow_near_break == slow);
            if let Some(s) = at_rate {
                choice.confining_kpa.push(z.confining_kpa);
                choice.relative_to_zero_rate.push(s.mean_kpa / z.sigma1_kpa - 1.0);
                choice.zero_rate_relative_uncertainty.push(z.uncertainty_kpa / z.sigma1_kpa);
                choice.seeds_relative_std.push(s.std_kpa / s.mean_kpa);
            }
        }
        choice
    }
}

/// The study's summary file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct QuasiStaticSummary {
    /// Every finished run.
    pub runs: Vec<StudyRun>,
    /// The zero-rate strength at each pressure with enough runs.
    pub zero_rate: Vec<ZeroRate>,
    /// The candidate's seeds at each pressure, at its rate and at half of it: the scatter
    /// the comparisons are judged by, and the rate's effect on the seeds' mean.
    #[serde(default)]
    pub seeds: Vec<SeedScatter>,
    /// The paper preset's setting and how it meets the criteria.
    pub preset: Option<PresetChoice>,
}

/// The zero-rate estimate of one setting's series `(rate, sigma1)`, at least two rates, each
/// a halving of the one before: Richardson's extrapolation for a first-order error (the
/// viscous drag of dashpots and the damping's mean drag both grow with the rate), `2
/// s(r) - s(2r)` from the two slowest, with the last change as its uncertainty; with three
/// rates, the last change's ratio to the one before is reported too.
fn richardson(series: &[(f64, f64)]) -> Option<(f64, f64, Option<f64>)> {
    let n = series.len();
    if n < 2 {
        return None;
    }
    let (slow, fast) = (series[n - 1].1, series[n - 2].1);
    let q = (n >= 3).then(|| (slow - fast) / (fast - series[n - 3].1));
    Some((2.0 * slow - fast, (slow - fast).abs(), q))
}

/// The first seed's runs of one damping setting `(local, dashpot)` at pressure `p`, as
/// `(rate, sigma1 at the first break)`, fastest first.
fn first_seed_series(runs: &[StudyRun], p: f64, (local, dashpot): (f64, f64)) -> Vec<(f64, f64)> {
    let mut series: Vec<(f64, f64)> = runs
        .iter()
        .filter(|r| {
            r.case.confining_kpa == p
                && r.case.damped(local, dashpot)
                && r.case.seed == SEEDS[0]
                && r.case.slow_near_break.is_none()
        })
        .map(|r| (r.case.strain_rate, r.sigma1_at_first_break_kpa))
        .collect();
    series.sort_by(|a, b| b.0.total_cmp(&a.0));
    series
}

/// The candidate setting's runs at pressure `p` at its rate and slower, every seed, not
/// slowed near the break, as `(rate, sigma1 at the first break)`.
fn candidate_runs(runs: &[StudyRun], p: f64) -> Vec<(f64, f64)> {
    let (local, dashpot, rate) = CANDIDATE;
    runs.iter()
        .filter(|r| {
            r.case.confining_kpa == p
                && r.case.damped(local, dashpot)
                && r.case.strain_rate <= rate
                && r.case.slow_near_break.is_none()
        })
        .map(|r| (r.case.strain_rate, r.sigma1_at_first_break_kpa))
        .collect()
}

/// The fit of `sigma1 = S_p (1 - c r)` through the candidate's runs at every pressure
/// ([`candidate_runs`]), with the pressures it covers and the number of runs.
fn common_rate_effect(runs: &[StudyRun]) -> Option<(Vec<f64>, usize, crate::fit::CommonRelativeSlope)> {
    let (pressures, groups): (Vec<f64>, Vec<Vec<(f64, f64)>>) =
        ALL_PRESSURES.into_iter().map(|p| (p, candidate_runs(runs, p))).filter(|(_, g)| !g.is_empty()).unzip();
    let n = groups.iter().map(Vec::len).sum();
    crate::fit::common_relative_slope(&groups).map(|f| (pressures, n, f))
}

/// The zero-rate estimates at each pressure: the level `S_p` of `sigma1 = S_p (1 - c r)`
/// fitted through the candidate setting's runs at its rate and slower, every seed, at all
/// four pressures together, one relative rate effect `c` for all, with the level's
/// standard error as its uncertainty. One first break is one event, and its scatter between
/// runs (other seeds, or one packing at another rate) is as large as the rate's effect, so
/// one pressure's runs alone leave their own slope uncertain by more than its size (the
/// intercept of each pressure's own line, written beside, is uncertain by 1.5-3%), and a
/// two-point extrapolation of one series only amplifies the scatter; the four pressures'
/// paired halvings agree within their errors, so they share the slope. Each setting's
/// Richardson extrapolation of the first seed's series is written beside it, the evidence
/// that the settings share the limit. Without such runs, the mean of the Richardson
/// estimates stands in.
fn zero_rates(runs: &[StudyRun]) -> Vec<ZeroRate> {
    let (c_local, c_dashpot, c_rate) = CANDIDATE;
    let common = common_rate_effect(runs);
    let mut out = Vec::new();
    for p in ALL_PRESSURES {
        let mut estimates = Vec::new();
        let mut notes = Vec::new();
        for (local, dashpot) in SETTINGS {
            if let Some((s0, u, q)) = richardson(&first_seed_series(runs, p, (local, dashpot))) {
                estimates.push((s0, u));
                let q = q.map_or(String::new(), |q| format!(", last change / the one before {q:.2}"));
                notes.push(format!("local {local} dashpot {dashpot}: {s0:.2} +- {u:.2} kPa{q}"));
            }
        }
        let candidate = candidate_runs(runs, p);
        let own_line = crate::fit::intercept_with_error(&candidate).map_or(String::new(), |(a, se_a, b, se_b)| {
            format!(
                "; this pressure's {} runs alone: intercept {a:.2} +- {se_a:.2} kPa (slope {b:.1} +- {se_b:.1} kPa per 1/s)",
                candidate.len()
            )
        });
        let richardsons = if notes.is_empty() {
            String::new()
        } else {
            format!("; each setting's Richardson extrapolation of seed {}: {}", SEEDS[0], notes.join("; "))
        };
        let fitted =
            common.as_ref().and_then(|(ps, n, f)| ps.iter().position(|&q| q == p).map(|k| (k, ps.len(), *n, f)));
        if let Some((k, covered, n, f)) = fitted {
            out.push(ZeroRate {
                confining_kpa: p,
                sigma1_kpa: f.levels[k],
                uncertainty_kpa: f.level_errors[k],
                method: format!(
                    "level S of sigma1 = S (1 - c r) fitted to the {n} runs of local damping {c_local}, dashpots \
                     {c_dashpot} at {c_rate} /s and slower, every seed, at {covered} pressures together, one c for \
                     all (c = {:.3} +- {:.3} per 1/s: {PRESET_RATE} /s costs {:.1} +- {:.1}% of the strength, \
                     {c_rate} /s {:.1} +- {:.1}%; residual sd {:.2} kPa), its standard error as the \
                     uncertainty{own_line}{richardsons}",
                    f.slope,
                    f.slope_error,
                    100.0 * f.slope * PRESET_RATE,
                    100.0 * f.slope_error * PRESET_RATE,
                    100.0 * f.slope * c_rate,
                    100.0 * f.slope_error * c_rate,
                    f.residual_sd
                ),
            });
            continue;
        }
        if estimates.is_empty() {
            continue;
        }
        let mean = estimates.iter().map(|e| e.0).sum::<f64>() / estimates.len() as f64;
        let (lo, hi) = estimates.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), e| (a.min(e.0), b.max(e.0)));
        let own = estimates.iter().map(|e| e.1).fold(0.0, f64::max);
        out.push(ZeroRate {
            confining_kpa: p,
            sigma1_kpa: mean,
            uncertainty_kpa: (0.5 * (hi - lo)).max(own),
            method: format!(
                "mean of the settings' Richardson extrapolations{richardsons}; the larger of their half spread and the \
                 largest own uncertainty"
            ),
        });
    }
    out
}

/// Rewrites `root/summary.json` and the rate figure from every finished run under `root`,
/// the theory lines taking the soil's friction angles `soil_phi`.
pub fn write_summary(root: &Path, soil_phi: &[SoilPhi]) -> Result<QuasiStaticSummary> {
    let mut runs = Vec::new();
    for case in plan() {
        let dir = run_dir(root, &case);
        let Ok(text) = std::fs::read_to_string(dir.join("study_run.json")) else { continue };
        let mut run: StudyRun = serde_json::from_str(&text).map_err(|e| Error::io(dir.join("study_run.json"), e))?;
        let mut s = read_soilbag_summary(&dir)?;
        let wall_seconds = run.wall_seconds;
        s.apply_soil_phi(soil_phi);
        run.take_results(&s);
        run.wall_seconds = wall_seconds;
        rewrite_summary(&dir, &s)?;
        write_json(dir.join("study_run.json"), &run)?;
        runs.push(run);
    }
    let (zero_rate, seeds) = (zero_rates(&runs), seed_scatter(&runs));
    let preset = Some(PresetChoice::of(&runs, &seeds, &zero_rate));
    let s = QuasiStaticSummary { zero_rate, seeds, runs, preset };
    ensure_dir(root)?;
    write_json(root.join("summary.json"), &s)?;
    let mut fig = LinePlot::new(
        "Paper soilbag: strength at the first break against the rate",
        "axial strain rate (1/s)",
        "sigma1 at the first break (kPa)",
    );
    for (local, dashpot) in SETTINGS {
        for p in PRESSURES {
            let pts = first_seed_series(&s.runs, p, (local, dashpot));
            if !pts.is_empty() {
                fig = fig.line_markers(
                    format!("{p} kPa, local damping {local}, dashpots {dashpot}, seed {}", SEEDS[0]),
                    pts,
                );
            }
        }
    }
    let (local, dashpot, _) = CANDIDATE;
    let means = |slowed: bool| -> Vec<(f64, f64)> {
        s.seeds
            .iter()
            .filter(|m| m.seeds.len() > 1 && m.slow_near_break.is_some() == slowed)
            .map(|m| (m.strain_rate / m.slow_near_break.map_or(1.0, |(_, n)| n as f64), m.mean_kpa))
            .collect()
    };
    if !means(false).is_empty() {
        fig = fig.markers(format!("seeds' mean, local damping {local}, dashpots {dashpot}"), means(false));
    }
    if !means(true).is_empty() {
        let (f, n) = SLOWED;
        fig =
            fig.markers(format!("seeds' mean, {} /s, slowed {n}x from {f} of the strength", CANDIDATE.2), means(true));
    }
    // The fit the zero-rate strengths come from, drawn to zero rate.
    if let Some((pressures, _, f)) = common_rate_effect(&s.runs) {
        for (k, p) in pressures.iter().enumerate() {
            let line = [0.0, CANDIDATE.2].map(|r| (r, f.levels[k] * (1.0 - f.slope * r)));
            fig = fig.dashed(format!("{p} kPa: S (1 - c r), one c for every pressure"), line.to_vec());
        }
    }
    let path = root.join("fig_rate.png");
    let top = s.runs.iter().map(|r| r.sigma1_at_first_break_kpa).fold(0.0, f64::max);
    fig.y_range(0.0, 1.1 * top)
        .legend(LegendPosition::Right)
        .save_png(&path, 1400, 700)
        .map_err(|e| Error::io(&path, e))?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn richardson_removes_a_first_order_error() {
        // s(r) = 60 + 100 r: the extrapolation is exact, and the changes halve.
        let series: Vec<(f64, f64)> = [0.2, 0.1, 0.05].iter().map(|&r| (r, 60.0 + 100.0 * r)).collect();
        let (s0, u, q) = richardson(&series).unwrap();
        assert!((s0 - 60.0).abs() < 1e-12 && (u - 5.0).abs() < 1e-12 && (q.unwrap() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_plan_names_each_run_once() {
        let p = plan();
        let mut names: Vec<&str> = p.iter().map(|c| c.name.as_str()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), p.len());
        // The candidate's two first pressures at the first seed are runs of the rate series.
        let seeds = SEEDS.len() * ALL_PRESSURES.len() - PRESSURES.len();
        let faster = PRESSURES.len();
        let halved = (SEEDS.len() - 1) * PRESSURES.len();
        let slowed = SEEDS.len() * PRESSURES.len();
        let more = 2 * MORE_SEEDS.len();
        let middle = 2 * SEEDS.len();
        let preset = SEEDS.len() * ALL_PRESSURES.len();
        let constant = RATES.len() * SETTINGS.len() * PRESSURES.len() + seeds + faster + halved;
        assert_eq!(p.len(), constant + slowed + more + middle + preset);
        // Every run passes the checks `run_case` makes before it builds.
        for c in &p {
            let cfg = c.config(crate::engine::EngineKind::Reference);
            <crate::lab::soilbag::Soilbag as crate::lab::LabTest>::check(&cfg)
                .unwrap_or_else(|e| panic!("{}: {e}", c.name));
        }
    }

    #[test]
    fn the_paper_preset_is_the_studys_preset() {
        use crate::engine::EngineKind;
        use crate::lab::soilbag::SoilbagConfig;
        let c = plan()
            .into_iter()
            .find(|c| c.contact_damping > 0.0 && c.strain_rate == PRESET_RATE && c.seed == SEEDS[0])
            .unwrap();
        let preset = SoilbagConfig::paper(EngineKind::Reference);
        assert_eq!(c.config(EngineKind::Reference).fingerprint(), preset.fingerprint());
    }
}
