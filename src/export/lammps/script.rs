//! The LAMMPS input script: the settings, groups, pair table, bonds, the disks' motion, the
//! walls with their stresses and servos, bond breaks, and the history and final outputs.

use std::fmt::Write as _;

use super::mapping::Mapping;
use super::{num, LammpsOptions};
use crate::error::Result;
use crate::math::Vec2;
use crate::model::{ContactParams, Span, WallControl};

impl Mapping<'_> {
    /// The input script and the columns of its CSV outputs.
    pub(super) fn input_script(&self, opts: &LammpsOptions) -> Result<(String, Vec<String>)> {
        let mut s = String::new();
        self.header(&mut s, opts);
        let classes = self.groups(&mut s, opts);
        self.pair_table(&mut s);
        self.motion(&mut s);
        self.walls(&mut s, &classes, opts);
        let servo_cmds = self.servos(&mut s, opts);
        let header = self.outputs(&mut s, opts, &servo_cmds)?;
        Ok((s, header))
    }

    /// The comments on the mapping and what differs, and the global settings.
    fn header(&self, s: &mut String, opts: &LammpsOptions) {
        let Mapping { w, btypes, notes, .. } = self;
        let p = &w.particles;
        let dt = w.dt();
        let rmax = p.radius.iter().cloned().fold(0.0, f64::max);
        let rmin = p.radius.iter().cloned().fold(f64::MAX, f64::min);
        // The input script.
        let skin = w.settings.skin.unwrap_or(0.5 * rmin);
        let dmax_bond = btypes.iter().map(|b| b.1 + b.2 / b.0).fold(0.0, f64::max);
        let cutoff = (2.0 * rmax + skin).max(3.0 * dmax_bond + skin);
        let _ = writeln!(s, "# {} -- written by soilbag {} (docs/LAMMPS.md)", opts.name, env!("CARGO_PKG_VERSION"));
        let _ = writeln!(s, "# For LAMMPS 29 Sep 2021 (Debian's lmp; packages GRANULAR, MOLECULE). Run:");
        let _ = writeln!(s, "#   lmp -in {0}    or    mpirun -np 2 lmp -in {0}", format_args!("in.{}", opts.name));
        let _ = writeln!(
            s,
            "# Output: history.csv (a row every {} steps), final.csv (the last step; none after a halt).",
            opts.output_every
        );
        let _ = writeln!(s, "#");
        let _ = writeln!(s, "# Mapping: SI units per metre of thickness (forces N/m, stiffnesses N/m/m, masses kg/m).");
        let _ =
            writeln!(s, "# Masses are the model's (density scaling included), written as the density m/(4/3 pi r^3),");
        let _ = writeln!(s, "# since LAMMPS makes a 2-d sphere's mass from its volume; fix nve/sphere disc gives the");
        let _ = writeln!(s, "# disk's inertia m r^2/2. Contacts: pair granular hooke kn 0 + tangential linear_history");
        let _ = writeln!(s, "# ks 0 mu (no dashpot), per pair of groups. Bonds: harmonic K = kn_b/2 at r0 = d0 (the");
        let _ = writeln!(s, "# distance at bonding), fix bond/break at r0 + T/kn_b; special_bonds 0 1 1 keeps bonded");
        let _ =
            writeln!(s, "# pairs out of the contacts. Walls: planes through their segments (fix wall/gran/region).");
        let _ = writeln!(s, "#");
        let _ = writeln!(s, "# Not the same as soilbag's engines (compare with the matching settings there):");
        let _ = writeln!(
            s,
            "#  - integration is velocity Verlet (ours leapfrog): same trajectory, velocities at t, not t-dt/2;"
        );
        let _ =
            writeln!(s, "#  - the contact point's lever arm for spin is r (ours r - overlap/2): differs by overlap/r;");
        let _ = writeln!(s, "#  - walls are infinite planes (ours segments), in contact with every disk of a type;");
        let _ = writeln!(s, "#  - no local (Cundall) damping: it is absent from this release;");
        let _ = writeln!(s, "#  - bonds have no shear spring and no shear strength;");
        let _ = writeln!(
            s,
            "#  - a servo wall's velocity is set every servo_every steps, its proportional gain divided by that"
        );
        let _ = writeln!(s, "#    number (ours: every step);");
        for note in notes.iter() {
            let _ = writeln!(s, "#  - {note};");
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "dimension 2\nunits si\natom_style hybrid sphere bond\nboundary m m p");
        let _ = writeln!(s, "comm_modify vel yes cutoff {}", num(cutoff));
        let _ = writeln!(s, "read_data data.{}", opts.name);
        let _ = writeln!(s, "special_bonds lj/coul 0.0 1.0 1.0");
        let _ = writeln!(s, "neighbor {} bin\nneigh_modify delay 0 every 1 check yes", num(skin));
        let _ = writeln!(s, "timestep {}\n", num(dt));
    }

    /// The contact of wall `k` with the disks of type `t`: its `wall/gran/region` model, or
    /// none where our wall is a segment that never reaches them.
    fn wall_contact(&self, k: usize, t: usize, opts: &LammpsOptions) -> Option<String> {
        let Mapping { w, type_group, .. } = self;
        let group = crate::model::GroupId(type_group[t] as u16);
        if opts.wall_skips.contains(&(k, group)) {
            return None;
        }
        Some(granular(w.pairs.get(w.walls[k].group, group)))
    }

    /// A group per class of the types present that every wall meets alike (one fix per wall
    /// and class: LAMMPS allows 32 groups, and a wall of nine bags has 45 types), and per
    /// class of motion; returns the classes of types, each in order.
    fn groups(&self, s: &mut String, opts: &LammpsOptions) -> Vec<Vec<usize>> {
        let Mapping { w, classes, type_group, type_of, .. } = self;
        let ntypes = type_group.len();
        let mut present = vec![false; ntypes];
        for &t in type_of.iter() {
            present[t] = true;
        }
        let mut alike: Vec<(Vec<Option<String>>, Vec<usize>)> = Vec::new();
        for t in (0..ntypes).filter(|&t| present[t]) {
            let seen: Vec<Option<String>> = (0..w.walls.len()).map(|k| self.wall_contact(k, t, opts)).collect();
            match alike.iter_mut().find(|(sig, _)| *sig == seen) {
                Some((_, types)) => types.push(t),
                None => alike.push((seen, vec![t])),
            }
        }
        let type_classes: Vec<Vec<usize>> = alike.into_iter().map(|(_, types)| types).collect();
        let _ = writeln!(
            s,
            "# groups: types the walls meet alike (our groups) and classes of prescribed motion (molecule IDs)"
        );
        for types in &type_classes {
            let ids: Vec<String> = types.iter().map(|t| (t + 1).to_string()).collect();
            let mut names: Vec<&str> = types.iter().map(|&t| w.groups[type_group[t]].name.as_str()).collect();
            names.dedup();
            let _ = writeln!(s, "group t{} type {}   # {}", types[0] + 1, ids.join(" "), names.join(", "));
        }
        let mut integrated = vec!["0".to_string()];
        for (k, c) in classes.iter().enumerate() {
            let _ = writeln!(s, "group c{0} molecule == {0}", k + 1);
            if !(c.fix_x && c.fix_y) {
                integrated.push((k + 1).to_string());
            }
        }
        let _ = writeln!(s, "group integrated molecule {}", integrated.join(" "));
        type_classes
    }

    /// The pair table, the excluded type pairs and the bond styles.
    fn pair_table(&self, s: &mut String) {
        let Mapping { w, btypes, type_group, excluded, .. } = self;
        let ntypes = type_group.len();
        // Pair table.
        let _ = writeln!(s, "\npair_style granular");
        for a in 0..ntypes {
            for b in a..ntypes {
                let (ga, gb) = (type_group[a], type_group[b]);
                let c = w.pairs.get(crate::model::GroupId(ga as u16), crate::model::GroupId(gb as u16));
                let _ = writeln!(s, "pair_coeff {} {} {}", a + 1, b + 1, granular(c));
            }
        }
        for &(a, b) in excluded.iter() {
            let _ = writeln!(s, "neigh_modify exclude type {} {}", a + 1, b + 1);
        }
        if !btypes.is_empty() {
            let _ = writeln!(s, "\nbond_style harmonic");
            for (t, &(kn, d0, _)) in btypes.iter().enumerate() {
                let _ = writeln!(s, "bond_coeff {} {} {}", t + 1, num(0.5 * kn), num(d0));
            }
        } else {
            let _ = writeln!(s, "\nbond_style zero\nbond_coeff *");
        }
    }

    /// The integration and the prescribed motion and loads of each class.
    fn motion(&self, s: &mut String) {
        let classes = &self.classes;
        // Motion of the disks.
        let _ = writeln!(s, "\nfix integrate integrated nve/sphere disc");
        for (k, c) in classes.iter().enumerate() {
            let g = format!("c{}", k + 1);
            if c.fix_x && c.fix_y {
                let _ = writeln!(s, "fix move{} {g} move linear {} {} 0", k + 1, num(c.vel.x), num(c.vel.y));
            } else if c.fix_x || c.fix_y {
                let fx = if c.fix_x { "0".to_string() } else { "NULL".to_string() };
                let fy = if c.fix_y { "0".to_string() } else { "NULL".to_string() };
                let _ = writeln!(s, "fix hold{} {g} setforce {fx} {fy} NULL", k + 1);
            }
            if c.force != Vec2::zeros() && !(c.fix_x && c.fix_y) {
                let fx = if c.fix_x { 0.0 } else { c.force.x };
                let fy = if c.fix_y { 0.0 } else { c.force.y };
                let _ = writeln!(s, "fix load{} {g} addforce {} {} 0", k + 1, num(fx), num(fy));
            }
        }
    }

    /// Each wall's region, its contacts with each class of types, its force, span and stress.
    fn walls(&self, s: &mut String, classes: &[Vec<usize>], opts: &LammpsOptions) {
        let Mapping { w, type_group, .. } = self;
        // Walls.
        let nw = w.walls.len();
        if nw > 0 {
            let _ = writeln!(s, "\n# walls: the plane through each segment, normal into the specimen");
        }
        for (k, wall) in w.walls.iter().enumerate() {
            let id = format!("w{k}");
            match wall.control {
                WallControl::Fixed => {
                    let _ = writeln!(s, "variable {id}_dx equal 0\nvariable {id}_dy equal 0");
                }
                WallControl::Velocity(v) => {
                    let _ = writeln!(
                        s,
                        "variable {id}_dx equal {}*step*dt\nvariable {id}_dy equal {}*step*dt",
                        num(v.x),
                        num(v.y)
                    );
                }
                WallControl::Servo(_) => {
                    // Position = base + velocity (step - s0) dt; base, velocity, s0 updated by the
                    // servo. It starts at the wall's velocity and integral of this state.
                    let _ = writeln!(
                        s,
                        "variable {id}_bx equal 0\nvariable {id}_by equal 0\nvariable {id}_vx equal {}\n\
                         variable {id}_vy equal {}\nvariable {id}_s0 equal 0\nvariable {id}_I equal {}\n\
                         variable {id}_dx equal v_{id}_bx+v_{id}_vx*(step-v_{id}_s0)*dt\n\
                         variable {id}_dy equal v_{id}_by+v_{id}_vy*(step-v_{id}_s0)*dt",
                        num(wall.velocity.x),
                        num(wall.velocity.y),
                        num(wall.servo_integral)
                    );
                }
            }
            let mv = match wall.control {
                WallControl::Fixed => String::new(),
                _ => format!(" move v_{id}_dx v_{id}_dy NULL"),
            };
            let _ = writeln!(
                s,
                "region {id} plane {} {} 0 {} {} 0 side in{mv} units box   # {}",
                num(wall.a.x),
                num(wall.a.y),
                num(wall.inward.x),
                num(wall.inward.y),
                wall.name
            );
            let mut fsum = (Vec::new(), Vec::new(), Vec::new());
            for types in classes {
                let t = types[0];
                let Some(model) = self.wall_contact(k, t, opts) else {
                    let _ = writeln!(
                        s,
                        "# {id} does not touch t{} ({}): our wall is a segment it never reaches",
                        t + 1,
                        w.groups[type_group[t]].name
                    );
                    continue;
                };
                let c = w.pairs.get(wall.group, crate::model::GroupId(type_group[t] as u16));
                let _ = writeln!(
                    s,
                    "fix {id}_t{} t{} wall/gran/region granular {model} region {id} contacts",
                    t + 1,
                    t + 1
                );
                let _ = writeln!(
                    s,
                    "compute {id}_t{0} t{0} reduce sum f_{id}_t{0}[2] f_{id}_t{0}[3] f_{id}_t{0}[1]",
                    t + 1
                );
                fsum.0.push(format!("c_{id}_t{}[1]", t + 1));
                fsum.1.push(format!("c_{id}_t{}[2]", t + 1));
                fsum.2.push(format!("{}*c_{id}_t{}[3]", num(c.kn), t + 1));
            }
            let or0 = |v: &Vec<String>| if v.is_empty() { "0".to_string() } else { v.join("+") };
            // The force the wall puts on the disks, and the summed kn of its contacts.
            let _ = writeln!(s, "variable {id}_fx equal {}", or0(&fsum.0));
            let _ = writeln!(s, "variable {id}_fy equal {}", or0(&fsum.1));
            let _ = writeln!(s, "variable {id}_kn equal {}", or0(&fsum.2));
        }
        // Spans and stresses (a second pass: a span may name later walls).
        for (k, wall) in w.walls.iter().enumerate() {
            let id = format!("w{k}");
            let span = match wall.span {
                Span::Own => num(wall.length()),
                Span::Fixed(l) => num(l),
                Span::Between(a, b) => {
                    let (wa, wb) = (&w.walls[a], &w.walls[b]);
                    let (ma, mb, na) = (wa.midpoint(), wb.midpoint(), wa.inward);
                    format!(
                        "abs(({}+v_w{b}_dx-v_w{a}_dx)*{}+({}+v_w{b}_dy-v_w{a}_dy)*{})",
                        num(mb.x - ma.x),
                        num(na.x),
                        num(mb.y - ma.y),
                        num(na.y)
                    )
                }
            };
            let _ = writeln!(s, "variable {id}_span equal {span}");
            // Ours: -(force of the disks on the wall) . inward / span = (force on the disks) . inward / span.
            let _ = writeln!(
                s,
                "variable {id}_stress equal (v_{id}_fx*{}+v_{id}_fy*{})/v_{id}_span",
                num(wall.inward.x),
                num(wall.inward.y)
            );
        }
    }

    /// The servo walls' variables; returns the commands that update them between runs.
    fn servos(&self, s: &mut String, opts: &LammpsOptions) -> Vec<String> {
        let w = self.w;
        // Servo walls: every servo_every steps, v = G (e / servo_every + I/Ti) along -inward, capped
        // (held for servo_every steps, the proportional part would overshoot at the full gain; the
        // integral acts over Ti, long against the update interval, and keeps its full weight),
        // G = alpha span / (k dt) (docs/MODEL.md §4.1).
        let m = opts.servo_every.max(1);
        let mut servo_cmds: Vec<String> = Vec::new();
        for (k, wall) in w.walls.iter().enumerate() {
            let WallControl::Servo(sv) = wall.control else { continue };
            let id = format!("w{k}");
            let kexpr = match sv.stiffness_per_length {
                Some(kl) => format!("{}*v_{id}_span", num(kl)),
                None => format!("(v_{id}_kn+(v_{id}_kn==0)*{})", num(w.pairs.max_kn_of(wall.group))),
            };
            let integral = match sv.integral_time {
                Some(ti) => format!("+v_{id}_I/{}", num(ti)),
                None => String::new(),
            };
            let _ = writeln!(s, "variable {id}_e equal v_{id}_stress-{}", num(sv.target_stress));
            let _ = writeln!(
                s,
                "variable {id}_want equal {}*v_{id}_span/({kexpr}*dt)*(v_{id}_e/{m}{integral})",
                num(sv.alpha)
            );
            // Capped without min/max or ternary, which this release lacks: (a>b) is 1 or 0.
            let _ = writeln!(
                s,
                "variable {id}_speed equal v_{id}_want+(v_{id}_want>{0})*({0}-v_{id}_want)+(v_{id}_want<-{0})*(-{0}-v_{id}_want)",
                num(sv.max_speed)
            );
            servo_cmds.push(format!("variable {id}_bx equal $(v_{id}_dx)"));
            servo_cmds.push(format!("variable {id}_by equal $(v_{id}_dy)"));
            servo_cmds.push(format!("variable {id}_s0 equal $(step)"));
            let carry = sv.carry_velocity;
            servo_cmds.push(format!("variable {id}_vx equal $(-v_{id}_speed*{}+{})", num(wall.inward.x), num(carry.x)));
            servo_cmds.push(format!("variable {id}_vy equal $(-v_{id}_speed*{}+{})", num(wall.inward.y), num(carry.y)));
            if sv.integral_time.is_some() {
                servo_cmds
                    .push(format!("variable {id}_I equal $(v_{id}_I+(v_{id}_want==v_{id}_speed)*v_{id}_e*{m}*dt)"));
            }
        }
        servo_cmds
    }

    /// Bond breaks, the outputs and the run; returns the columns of the CSV outputs.
    fn outputs(&self, s: &mut String, opts: &LammpsOptions, servo_cmds: &[String]) -> Result<Vec<String>> {
        let Mapping { w, btypes, bond_rows, .. } = self;
        let n = w.particles.len();
        let m = opts.servo_every.max(1);
        // Bond breaks.
        if !btypes.is_empty() {
            let _ = writeln!(s, "\n# a bond breaks when its tension kn_b (r - r0) exceeds the tensile strength");
            for (t, &(kn, d0, ts)) in btypes.iter().enumerate() {
                let _ = writeln!(s, "fix break{} all bond/break 1 {} {}", t + 1, t + 1, num(d0 + ts / kn));
            }
        }
        let _ = writeln!(s, "\nfix plane all enforce2d");

        // Output.
        let mut cols: Vec<(String, String)> = vec![("step".into(), "step".into()), ("time_s".into(), "step*dt".into())];
        for (k, wall) in w.walls.iter().enumerate() {
            cols.push((format!("{}_stress_kpa", wall.name), format!("v_w{k}_stress/1000")));
            cols.push((format!("{}_span_m", wall.name), format!("v_w{k}_span")));
        }
        let bonds_col = cols.len();
        cols.push(("bonds_intact".into(), "bonds".into()));
        for c in &opts.columns {
            cols.push((c.name.clone(), super::substitute_atoms(&c.expr, n)?));
        }
        let _ = writeln!(s, "\n# outputs: one equal-style variable per column");
        let mut fmt = Vec::new();
        for (k, (name, expr)) in cols.iter().enumerate() {
            let _ = writeln!(s, "variable out{k} equal {expr}   # {name}");
            fmt.push(format!("${{out{k}}}"));
        }
        let header: Vec<String> = cols.iter().map(|c| c.0.clone()).collect();
        let _ = writeln!(
            s,
            "fix history all print {} \"{}\" file history.csv screen no title \"{}\"",
            opts.output_every,
            fmt.join(","),
            header.join(",")
        );
        // Thermo shows the history's columns.
        let thermo: Vec<String> = (2..cols.len()).map(|k| format!("v_out{k}")).collect();
        let _ = writeln!(s, "thermo {}\nthermo_style custom step {}", opts.output_every.max(1000), thermo.join(" "));
        if opts.halt_on_break && !bond_rows.is_empty() {
            let _ = writeln!(s, "fix halt all halt 1 v_out{bonds_col} < {} error soft", bond_rows.len());
        }
        let _ = writeln!(s);
        if servo_cmds.is_empty() {
            let _ = writeln!(s, "run {}", opts.steps);
        } else {
            let quoted: Vec<String> = servo_cmds.iter().map(|c| format!("\"{c}\"")).collect();
            let _ = writeln!(s, "run {} every {m} {}", opts.steps, quoted.join(" "));
        }
        // After a halt the walls' computes are stale (fix print did not run at that step) and
        // LAMMPS refuses to evaluate them between runs, even after `run 0` or `run 1`: a deck
        // that halts at the first break writes no final.csv; its history.csv ends there.
        if !opts.halt_on_break || bond_rows.is_empty() {
            let _ = writeln!(s, "\nprint \"{}\" file final.csv screen no", header.join(","));
            let _ = writeln!(s, "print \"{}\" append final.csv screen no", fmt.join(","));
        }
        Ok(header)
    }
}

/// Tsuji's fit of the damping coefficient to the coefficient of restitution `e`, as LAMMPS's
/// `damping tsuji` evaluates it: the normal dashpot is `alpha(e) sqrt(m_eff kn) vn`.
fn tsuji_alpha(e: f64) -> f64 {
    1.2728 - 4.2783 * e + 11.087 * e.powi(2) - 22.348 * e.powi(3) + 27.467 * e.powi(4) - 18.022 * e.powi(5)
        + 4.8218 * e.powi(6)
}

/// The coefficient of restitution for which Tsuji's fit gives `alpha` (0 < alpha < 1.2728),
/// by bisection: the fit falls from 1.27 at `e = 0` to 0 near `e = 1`.
fn tsuji_restitution(alpha: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if tsuji_alpha(mid) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The `granular` model of a contact: Hooke's normal spring and the linear tangential
/// history; where it has dashpots, LAMMPS's `damping tsuji`, whose normal dashpot
/// `alpha sqrt(m_eff kn) vn` is ours, `2 beta sqrt(m_eff kn) vn`, with each contact's own
/// mass, given the restitution that makes `alpha = 2 beta`, and `limit_damping`, which keeps
/// the normal force from pulling, as ours does; the tangential dashpot is the normal one's
/// coefficient times `xgammat`, ours with `beta_s sqrt(ks) / (beta_n sqrt(kn))`.
fn granular(c: &ContactParams) -> String {
    if c.normal_damping > 0.0 {
        let e = tsuji_restitution(2.0 * c.normal_damping);
        let xgt = c.shear_damping / c.normal_damping * (c.ks / c.kn).sqrt();
        format!(
            "hooke {} {} tangential linear_history {} {} {} damping tsuji limit_damping",
            num(c.kn),
            num(e),
            num(c.ks),
            num(xgt),
            num(c.mu)
        )
    } else {
        format!(
            "hooke {} {} tangential linear_history {} {} {} damping mass_velocity",
            num(c.kn),
            num(0.0),
            num(c.ks),
            num(0.0),
            num(c.mu)
        )
    }
}
