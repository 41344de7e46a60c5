//! The contact laws of docs/MODEL.md §2 as small pure functions shared by both engines, and
//! the store of per-contact history.
//!
//! Conventions: for a pair `(i, j)` the unit normal `n` points from `i` to `j` (from the
//! wall to the disk for a wall contact), the tangent is `t = perp(n)`, the normal force
//! `fn` is positive in compression and the force on `j` is `fn n + fs t` (minus that on `i`).

pub mod store;

pub use store::ContactStore;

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
}

/// The linear contact model: normal spring (compression only), incremental shear spring
/// capped at `mu fn`, and optional dashpots.
///
/// `overlap` > 0 is the overlap (m); `shear_increment` the relative tangential displacement
/// of `j` with respect to `i` during this step (m); `fs_prev` the shear force of the last
/// step; `vn` the rate at which the overlap grows and `vt` the relative tangential velocity
/// (m/s, used only by the dashpots); `m_eff` the effective mass of the pair.
#[inline]
pub fn linear_contact(
    p: &ContactParams,
    overlap: f64,
    shear_increment: f64,
    fs_prev: f64,
    vn: f64,
    vt: f64,
    m_eff: f64,
) -> LinearForce {
    let mut fn_ = p.kn * overlap;
    if p.normal_damping > 0.0 {
        // A dashpot that may slow separation but never pulls the disks together.
        fn_ = (fn_ + 2.0 * p.normal_damping * (m_eff * p.kn).sqrt() * vn).max(0.0);
    }
    let fs_trial = fs_prev - p.ks * shear_increment;
    let cap = p.mu * fn_;
    if fs_trial.abs() > cap {
        // PFC switches the shear dashpot off while sliding.
        let fs = cap.copysign(fs_trial);
        LinearForce { fn_, fs, fs_total: fs, sliding: true }
    } else {
        let damp = if p.shear_damping > 0.0 { -2.0 * p.shear_damping * (m_eff * p.ks).sqrt() * vt } else { 0.0 };
        LinearForce { fn_, fs: fs_trial, fs_total: fs_trial + damp, sliding: false }
    }
}

/// Why a bond broke.
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum BreakCause {
    /// Its tension exceeded the tensile strength.
    Tension,
    /// Its shear force exceeded the shear strength.
    Shear,
}

/// Result of the bond law for one step.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum BondForce {
    /// The bond holds and carries these forces (N/m; `fn_ < 0` is tension).
    Intact {
        /// Normal force, compression positive.
        fn_: f64,
        /// Shear force.
        fs: f64,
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
/// strength, breaks it.
#[inline]
pub fn contact_bond(p: &BondParams, d: f64, d0: f64, shear_increment: f64, fs_prev: f64) -> BondForce {
    let fn_ = p.kn * (d0 - d);
    let fs = fs_prev - p.ks * shear_increment;
    if -fn_ > p.tensile_strength {
        BondForce::Broken { cause: BreakCause::Tension, fn_, fs }
    } else if fs.abs() > p.shear_strength {
        BondForce::Broken { cause: BreakCause::Shear, fn_, fs }
    } else {
        BondForce::Intact { fn_, fs }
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
        let f = linear_contact(&P, 1e-6, 0.0, 0.0, 0.0, 0.0, 1.0);
        assert_eq!(f.fn_, 100.0);
        assert_eq!(f.fs, 0.0);
    }

    #[test]
    fn shear_caps_at_coulomb() {
        // 1e-6 m of slip would give 50 N, the cap is 0.2 * 100 N = 20 N.
        let f = linear_contact(&P, 1e-6, 1e-6, 0.0, 0.0, 0.0, 1.0);
        assert!(f.sliding);
        assert_eq!(f.fs, -20.0);
        let f = linear_contact(&P, 1e-6, 1e-7, 0.0, 0.0, 0.0, 1.0);
        assert!(!f.sliding);
        assert!((f.fs + 5.0).abs() < 1e-12);
    }

    #[test]
    fn bond_breaks_strictly_above_strength() {
        // A stretch of 2^-15 m gives exactly 1e7 / 32768 N, so "at" and "above" are exact.
        let stretch = 2f64.powi(-15);
        let strength = 1e7 * stretch;
        let b = BondParams { kn: 1e7, ks: 1e7, tensile_strength: strength, shear_strength: strength };
        assert!(matches!(contact_bond(&b, 0.5 + stretch, 0.5, 0.0, 0.0), BondForce::Intact { .. }));
        let above = 0.5 + stretch * (1.0 + 1e-9);
        assert!(matches!(contact_bond(&b, above, 0.5, 0.0, 0.0), BondForce::Broken { cause: BreakCause::Tension, .. }));
        assert!(matches!(contact_bond(&b, 0.5, 0.5, -stretch, 0.0), BondForce::Intact { .. }));
        let sheared = contact_bond(&b, 0.5, 0.5, -stretch * (1.0 + 1e-9), 0.0);
        assert!(matches!(sheared, BondForce::Broken { cause: BreakCause::Shear, .. }));
    }

    #[test]
    fn damping_opposes_velocity() {
        assert_eq!(local_damping(0.7, 10.0, 1.0), 3.0);
        assert_eq!(local_damping(0.7, 10.0, -1.0), 17.0);
        assert_eq!(local_damping(0.7, -10.0, -1.0), -3.0);
        assert_eq!(local_damping(0.7, -10.0, 0.0), -10.0);
    }
}
