//! The LAMMPS data file: the box, one mass line per type, the atoms with their diameter,
//! density and molecule ID, their velocities, and the bonds.

use std::fmt::Write as _;

use super::mapping::Mapping;
use super::num;
use crate::math::Vec2;

impl Mapping<'_> {
    /// The data file of the deck `name`.
    pub(super) fn data_file(&self, name: &str) -> String {
        let Mapping { w, class_of, btypes, bond_rows, type_group, type_of, .. } = self;
        let p = &w.particles;
        let n = p.len();
        let ntypes = type_group.len();
        // The box: disks and walls, with room to move.
        let (mut lo, mut hi) = (Vec2::new(f64::MAX, f64::MAX), Vec2::new(f64::MIN, f64::MIN));
        let rmax = p.radius.iter().cloned().fold(0.0, f64::max);
        for i in 0..n {
            let r = p.radius[i];
            lo = Vec2::new(lo.x.min(p.pos[i].x - r), lo.y.min(p.pos[i].y - r));
            hi = Vec2::new(hi.x.max(p.pos[i].x + r), hi.y.max(p.pos[i].y + r));
        }
        let pad = 0.05 * (hi - lo).max() + 2.0 * rmax;
        let (lo, hi) = (lo - Vec2::new(pad, pad), hi + Vec2::new(pad, pad));

        // The data file.
        let mut d = String::new();
        let _ = writeln!(d, "LAMMPS data file written by soilbag {}: {}\n", env!("CARGO_PKG_VERSION"), name);
        let _ = writeln!(
            d,
            "{n} atoms\n{ntypes} atom types\n{} bonds\n{} bond types\n",
            bond_rows.len(),
            btypes.len().max(1)
        );
        let _ = writeln!(
            d,
            "{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n",
            num(lo.x),
            num(hi.x),
            num(lo.y),
            num(hi.y),
            num(-rmax),
            num(rmax)
        );
        let _ = writeln!(d, "Masses\n");
        for t in 0..ntypes {
            let _ = writeln!(d, "{} 1.0", t + 1);
        }
        let _ = writeln!(d, "\nAtoms # hybrid\n");
        for i in 0..n {
            let r = p.radius[i];
            let rho = p.mass[i] / (4.0 / 3.0 * std::f64::consts::PI * r * r * r);
            let _ = writeln!(
                d,
                "{} {} {} {} 0 {} {} {}",
                i + 1,
                type_of[i] + 1,
                num(p.pos[i].x),
                num(p.pos[i].y),
                num(2.0 * r),
                num(rho),
                class_of[i]
            );
        }
        let _ = writeln!(d, "\nVelocities\n");
        for i in 0..n {
            let _ = writeln!(d, "{} {} {} 0 0 0 {}", i + 1, num(p.vel[i].x), num(p.vel[i].y), num(p.omega[i]));
        }
        if !bond_rows.is_empty() {
            let _ = writeln!(d, "\nBonds\n");
            for (k, &(t, i, j)) in bond_rows.iter().enumerate() {
                let _ = writeln!(d, "{} {} {} {}", k + 1, t + 1, i + 1, j + 1);
            }
        }
        d
    }
}
