//! What moves a disk after the force loops: its load, locally damped, and its share of the
//! step's energy. Both engines call these in their pass over the disks, so both move the
//! disks by the same bits.

use crate::contact::{local_damping, local_damping_lanes};
use crate::math::{from_lanes, lanes, Lanes, Vec2};
use crate::model::Fixity;

/// What moves a disk this step: its contact force plus its external force, and its torque,
/// each free degree of freedom locally damped against the velocity `v`, `w` (`DAMPED`, with
/// `alpha`); a prescribed one is not damped, its force is the reaction. Both engines call
/// this in their pass over the disks after the forces, so both move them by the same bits.
#[inline(always)]
pub(crate) fn disk_load<const DAMPED: bool>(
    alpha: f64,
    (force, external, torque): (Vec2, Vec2, f64),
    (v, w): (Vec2, f64),
    fix: Fixity,
) -> (Vec2, f64) {
    let f = lanes(force) + lanes(external);
    let f = if !DAMPED {
        f
    } else if fix.x || fix.y {
        let (damped, f) = (local_damping_lanes(alpha, f, lanes(v)).to_array(), f.to_array());
        Lanes::new([if fix.x { f[0] } else { damped[0] }, if fix.y { f[1] } else { damped[1] }])
    } else {
        local_damping_lanes(alpha, f, lanes(v))
    };
    let t = if DAMPED && !fix.rotation { local_damping(alpha, torque, w) } else { torque };
    (from_lanes(f), t)
}

/// One disk's share of a step's energy, as `[damping, external]` sums of force times
/// `v0 + v1` and torque times `w0 + w1` (the caller halves them and multiplies by the step,
/// block by block): what local damping took (the undamped load less what moved the disk)
/// and, with `GENERAL`, what external forces and prescribed velocities put in (a prescribed
/// degree of freedom's contact force is a reaction the prescription works against). `sums`
/// are the force loops' sums, `moved` what `disk_load` made of them; leapfrog's kinetic
/// energy changes by exactly what moved the disk times `(v0 + v1) / 2 dt`.
#[inline(always)]
pub(crate) fn disk_energy<const GENERAL: bool, const DAMPED: bool>(
    (sum_f, external, sum_t): (Vec2, Vec2, f64),
    (f, t): (Vec2, f64),
    (v0, v1): (Vec2, Vec2),
    (w0, w1): (f64, f64),
    fix: Fixity,
) -> [f64; 2] {
    let (vs, ws) = (lanes(v0) + lanes(v1), w0 + w1);
    let damping = if DAMPED {
        let [x, y] = ((lanes(sum_f) + lanes(external) - lanes(f)) * vs).to_array();
        x + y + (sum_t - t) * ws
    } else {
        0.0
    };
    let input = if GENERAL {
        let [vx, vy] = vs.to_array();
        let part = |fixed: bool, sum: f64, ext: f64, v: f64| if fixed { -sum * v } else { ext * v };
        part(fix.x, sum_f.x, external.x, vx)
            + part(fix.y, sum_f.y, external.y, vy)
            + if fix.rotation { -sum_t * ws } else { 0.0 }
    } else {
        0.0
    };
    [damping, input]
}
