//! The contact laws of docs/MODEL.md §2 as small pure functions shared by both engines, and
//! the store of per-contact history.
//!
//! Conventions: for a pair `(i, j)` the unit normal `n` points from `i` to `j` (from the
//! wall to the disk for a wall contact), the tangent is `t = perp(n)`, the normal force
//! `fn` is positive in compression and the force on `j` is `fn n + fs t` (minus that on `i`).

pub mod store;

pub use store::ContactStore;

use crate::math::Lanes;
use crate::model::{BondParams, ContactParams};

/// Result of the linear contact law for one step.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct LinearForce {
    /// Normal force (N/m), >= 0.
    pub fn_: f64,
    /// Elastic shear force (N/m) after the Coulomb cap: the history carried to the next step.
    pub fs: f64,
    /// Shear force including the shear dashpot (N/m): what acts this step.
    pub fs_total: f64,
    /// True when the contact slides (`|fs| = mu fn`).
    pub sliding: bool,
    /// Energy the slip dissipated this step (J/m), zero unless sliding: the work the pair did
    /// on the shear spring less what the spring stored.
    pub slip: f64,
    /// Energy the dashpots dissipated this step (J/m).
    pub dashpot: f64,
}

/// The linear contact model: normal spring (compression only), incremental shear spring
/// capped at `mu fn`, and optional dashpots (`DASHPOTS`; with `false` their ratios are taken
/// as zero and their terms skipped, as a table without dashpots allows).
///
/// `overlap` > 0 is the overlap (m); `fs_prev` the shear force of the last step; `vn` the
/// rate at which the overlap grows and `vt` the relative tangential velocity of `j` with
/// respect to `i` (m/s), whose product with the step `dt` (s) is this step's shear
/// displacement; `m_eff` the effective mass of the pair (used only by the dashpots).
#[inline(always)]
pub fn linear_contact<const DASHPOTS: bool>(
    p: &ContactParams,
    overlap: f64,
    fs_prev: f64,
    (vn, vt): (f64, f64),
    dt: f64,
    m_eff: f64,
) -> LinearForce {
    let shear_increment = vt * dt;
    let elastic = p.kn * overlap;
    let (mut fn_, mut dashpot) = (elastic, 0.0);
    if DASHPOTS && p.normal_damping > 0.0 {
        // A dashpot that may slow separation but never pulls the disks together.
        fn_ = (elastic + 2.0 * p.normal_damping * (m_eff * p.kn).sqrt() * vn).max(0.0);
        dashpot = (fn_ - elastic) * vn * dt;
    }
    let fs_trial = fs_prev - p.ks * shear_increment;
    let cap = p.mu * fn_;
    if fs_trial.abs() > cap {
        // PFC switches the shear dashpot off while sliding.
        let fs = cap.copysign(fs_trial);
        let slip = -0.5 * (fs_prev + fs) * shear_increment - (fs * fs - fs_prev * fs_prev) / (2.0 * p.ks);
        LinearForce { fn_, fs, fs_total: fs, sliding: true, slip, dashpot }
    } else if DASHPOTS && p.shear_damping > 0.0 {
        let damp = -2.0 * p.shear_damping * (m_eff * p.ks).sqrt() * vt;
        dashpot -= damp * shear_increment;
        LinearForce { fn_, fs: fs_trial, fs_total: fs_trial + damp, sliding: false, slip: 0.0, dashpot }
    } else {
        LinearForce { fn_, fs: fs_trial, fs_total: fs_trial, sliding: false, slip: 0.0, dashpot }
    }
}

/// The energy a contact's springs hold (J/m) with normal force `fn_` and elastic shear
/// force `fs`.
#[inline]
pub fn spring_energy(kn: f64, ks: f64, fn_: f64, fs: f64) -> f64 {
    fn_ * fn_ / (2.0 * kn) + fs * fs / (2.0 * ks)
}

/// Why a bond broke.
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum BreakCause {
    /// Its tension exceeded the tensile strength.
    Tension,
    /// Its shear force exceeded the shear strength.
    Shear,
}

impl BreakCause {
    /// The force that broke it, in words: `tension` or `shear`.
    pub fn name(self) -> &'static str {
        match self {
            BreakCause::Tension => "tension",
            BreakCause::Shear => "shear",
        }
    }
}

/// Result of the bond law for one step.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum BondForce {
    /// The bond holds and carries these forces (N/m; `fn_ < 0` is tension).
    Intact {
        /// Elastic normal force, compression positive: the history, and what the strength
        /// is checked against.
        fn_: f64,
        /// Elastic shear force.
        fs: f64,
        /// Normal force with the dashpot: what acts this step.
        fn_total: f64,
        /// Shear force with the dashpot.
        fs_total: f64,
        /// Energy the dashpots dissipated this step (J/m).
        dashpot: f64,
    },
    /// The bond broke this step; the forces it would have carried are given for the log.
    Broken {
        /// What broke it.
        cause: BreakCause,
        /// The normal force it would have carried.
        fn_: f64,
        /// The shear force it would have carried.
        fs: f64,
    },
}

/// The linear contact bond. The normal force uses the reference distance `d0` (the
/// centre distance at bonding), `fn = kn (d0 - d)`, so a bond is force free where it was
/// made, whatever its overlap; the shear force is incremental without a Coulomb cap.
/// Tension strictly above the tensile strength, or shear strictly above the shear
/// strength, breaks it; the strengths are those of the springs, so the dashpots
/// (`DASHPOTS`, ratios of the bond's own; with `false` taken as zero) add to the forces that
/// act but not to the ones checked. `(vn, vt)`, `dt` and `m_eff` as for [`linear_contact`].
#[inline(always)]
pub fn contact_bond<const DASHPOTS: bool>(
    p: &BondParams,
    d: f64,
    d0: f64,
    fs_prev: f64,
    (vn, vt): (f64, f64),
    dt: f64,
    m_eff: f64,
) -> BondForce {
    let shear_increment = vt * dt;
    let fn_ = p.kn * (d0 - d);
    let fs = fs_prev - p.ks * shear_increment;
    if -fn_ > p.tensile_strength {
        BondForce::Broken { cause: BreakCause::Tension, fn_, fs }
    } else if fs.abs() > p.shear_strength {
        BondForce::Broken { cause: BreakCause::Shear, fn_, fs }
    } else if DASHPOTS && (p.normal_damping > 0.0 || p.shear_damping > 0.0) {
        let cn = 2.0 * p.normal_damping * (m_eff * p.kn).sqrt();
        let cs = 2.0 * p.shear_damping * (m_eff * p.ks).sqrt();
        let (dn, ds) = (cn * vn, -cs * vt);
        let dashpot = dn * vn * dt - ds * shear_increment;
        BondForce::Intact { fn_, fs, fn_total: fn_ + dn, fs_total: fs + ds, dashpot }
    } else {
        BondForce::Intact { fn_, fs, fn_total: fn_, fs_total: fs, dashpot: 0.0 }
    }
}

/// Local (Cundall) damping of one degree of freedom: `f - alpha |f| sign(v)`, and `f`
/// itself when `v` is zero.
///
/// Computed as `f - copysign(alpha |f|, v)` with one select, which is bit for bit
/// `f - alpha |f|` for `v > 0` and `f + alpha |f|` for `v < 0` (IEEE `a - (-b)` is `a + b`):
/// the sign of a disk's velocity is as good as random, so branches on it are mispredicted
/// half the time.
#[inline]
pub fn local_damping(alpha: f64, f: f64, v: f64) -> f64 {
    let g = f - (alpha * f.abs()).copysign(v);
    if v.abs() > 0.0 {
        g
    } else {
        f
    }
}

/// [`local_damping`] of both components of a force `f` at the velocity `v`, with its bits:
/// `alpha |f|` has no sign, so its copy with `v`'s sign is an or of `v`'s sign bit.
#[inline]
pub fn local_damping_lanes(alpha: f64, f: Lanes, v: Lanes) -> Lanes {
    let sign = Lanes::splat(-0.0);
    let g = f - ((Lanes::splat(alpha) * f.abs()) | (v & sign));
    v.abs().simd_gt(Lanes::splat(0.0)).select(g, f)
}

/// The force `f` that [`local_damping`] turned into `damped` for velocity sign `v`: damping
/// changes a force's size, never its sign (`alpha < 1`), so it can be undone.
#[inline]
pub fn undamped(alpha: f64, damped: f64, v: f64) -> f64 {
    if v > 0.0 {
        damped / (1.0 - alpha * damped.signum())
    } else if v < 0.0 {
        damped / (1.0 + alpha * damped.signum())
    } else {
        damped
    }
}

/// The effective mass `m1 m2 / (m1 + m2)` of a pair.
#[inline]
pub fn effective_mass(m1: f64, m2: f64) -> f64 {
    m1 * m2 / (m1 + m2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_is_undone_exactly_enough() {
        for f in [-3.0, -1e-9, 0.0, 2.5, 7e4] {
            for v in [-1.0, 0.0, 1e-12, 4.0] {
                let back = undamped(0.7, local_damping(0.7, f, v), v);
                assert!((back - f).abs() <= 1e-15 * f.abs(), "f {f}, v {v}: {back}");
            }
        }
    }

    const P: ContactParams = ContactParams { kn: 1e8, ks: 5e7, mu: 0.2, normal_damping: 0.0, shear_damping: 0.0 };

    #[test]
    fn normal_force_is_linear_and_compressive() {
        let f = linear_contact::<true>(&P, 1e-6, 0.0, (0.0, 0.0), 1.0, 1.0);
        assert_eq!(f.fn_, 100.0);
        assert_eq!(f.fs, 0.0);
    }

    #[test]
    fn shear_caps_at_coulomb() {
        // 1e-6 m of slip would give 50 N, the cap is 0.2 * 100 N = 20 N.
        let f = linear_contact::<true>(&P, 1e-6, 0.0, (0.0, 1e-6), 1.0, 1.0);
        assert!(f.sliding);
        assert_eq!(f.fs, -20.0);
        let f = linear_contact::<true>(&P, 1e-6, 0.0, (0.0, 1e-7), 1.0, 1.0);
        assert!(!f.sliding);
        assert!((f.fs + 5.0).abs() < 1e-12);
    }

    #[test]
    fn bond_breaks_strictly_above_strength() {
        // A stretch of 2^-15 m gives exactly 1e7 / 32768 N, so "at" and "above" are exact.
        let stretch = 2f64.powi(-15);
        let strength = 1e7 * stretch;
        let b = BondParams::new(1e7, 1e7, strength, strength);
        let bond = |d: f64, shear: f64| contact_bond::<true>(&b, d, 0.5, 0.0, (0.0, shear), 1.0, 1.0);
        assert!(matches!(bond(0.5 + stretch, 0.0), BondForce::Intact { .. }));
        let above = 0.5 + stretch * (1.0 + 1e-9);
        assert!(matches!(bond(above, 0.0), BondForce::Broken { cause: BreakCause::Tension, .. }));
        assert!(matches!(bond(0.5, -stretch), BondForce::Intact { .. }));
        let sheared = bond(0.5, -stretch * (1.0 + 1e-9));
        assert!(matches!(sheared, BondForce::Broken { cause: BreakCause::Shear, .. }));
    }

    #[test]
    fn damping_of_both_lanes_has_the_bits_of_one() {
        let values = [-3.5, -0.0, 0.0, 1e-300, 2.5, 7e4, f64::INFINITY];
        for &fx in &values {
            for &fy in &values {
                for &vx in &values {
                    for &vy in &[-1.0, -0.0, 0.0, 3.0] {
                        let out = local_damping_lanes(0.7, Lanes::new([fx, fy]), Lanes::new([vx, vy])).to_array();
                        let want = [local_damping(0.7, fx, vx), local_damping(0.7, fy, vy)];
                        assert_eq!(out.map(f64::to_bits), want.map(f64::to_bits), "f ({fx}, {fy}), v ({vx}, {vy})");
                    }
                }
            }
        }
    }

    #[test]
    fn damping_opposes_velocity() {
        assert_eq!(local_damping(0.7, 10.0, 1.0), 3.0);
        assert_eq!(local_damping(0.7, 10.0, -1.0), 17.0);
        assert_eq!(local_damping(0.7, -10.0, -1.0), -3.0);
        assert_eq!(local_damping(0.7, -10.0, 0.0), -10.0);
    }
}
