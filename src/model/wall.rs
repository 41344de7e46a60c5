//! Rigid straight walls and how they move.

use serde::{Deserialize, Serialize};

use super::GroupId;
use crate::math::Vec2;

/// How a wall moves.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum WallControl {
    /// At rest.
    Fixed,
    /// Translates at a constant velocity (m/s).
    Velocity(Vec2),
    /// Moves along its inward normal to hold a target stress.
    Servo(Servo),
}

/// Servo control: `v = G (e + I / Ti)` away from the specimen, with the stress error
/// `e = sigma_measured - sigma_target`, its time integral `I` (only with an integral time
/// `Ti`) and PFC's gain `G = alpha A / (k dt)` (docs/MODEL.md §4.1), the speed capped.
/// `k` is the sum of the normal stiffnesses of the wall's contacts (`kn Nc`) unless
/// `stiffness_per_length` gives the stiffness the wall really meets.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Servo {
    /// Target compressive stress (Pa).
    pub target_stress: f64,
    /// Gain factor `alpha_s`, between 0 and 1.
    pub alpha: f64,
    /// Largest wall speed (m/s).
    pub max_speed: f64,
    /// The stiffness the wall meets per metre of its span (N/m per metre of thickness and of
    /// span), when the wall's own contacts overstate it: a bag of many tiny stiff disks on a
    /// wall sums to far more than the soil behind it offers. `k` is this times the span.
    pub stiffness_per_length: Option<f64>,
    /// Integral time `Ti` (s) of a proportional-integral servo: a proportional servo whose
    /// wall must keep moving (a dilating specimen, a widening bag) lags its target by
    /// `v / G`; the integral removes that lag. `None`: proportional only, as in PFC.
    pub integral_time: Option<f64>,
    /// A velocity the wall moves at besides the servo's (m/s): a shear box's top cap, carried
    /// along with its upper frame while it holds the normal stress. Zero for a plain servo.
    #[serde(default)]
    pub carry_velocity: Vec2,
}

impl Servo {
    /// A proportional servo with the gain from the wall's contacts.
    pub fn new(target_stress: f64, alpha: f64, max_speed: f64) -> Self {
        Servo {
            target_stress,
            alpha,
            max_speed,
            stiffness_per_length: None,
            integral_time: None,
            carry_velocity: Vec2::zeros(),
        }
    }
}

/// The length over which a wall's force is spread to give its stress.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Span {
    /// The wall's own segment length.
    Own,
    /// The current distance between two other walls (e.g. a side wall's stress uses the
    /// distance between the top and bottom walls).
    Between(usize, usize),
    /// A fixed length (m).
    Fixed(f64),
}

/// A rigid straight wall: the segment `a`-`b`, touched from both sides.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// A name for outputs (e.g. "top").
    pub name: String,
    /// One end (m).
    pub a: Vec2,
    /// The other end (m).
    pub b: Vec2,
    /// Unit normal pointing into the specimen; a servo moves the wall along it and the
    /// wall's stress is the force along it.
    pub inward: Vec2,
    /// The group of the wall, for the pair table.
    pub group: GroupId,
    /// How it moves.
    pub control: WallControl,
    /// The length its stress is measured over.
    pub span: Span,
    /// Its current velocity (m/s), set by the control each step.
    pub velocity: Vec2,
    /// A servo's integral of its stress error over time (Pa s); zero for other controls.
    #[serde(default)]
    pub servo_integral: f64,
}

impl Wall {
    /// A fixed wall from `a` to `b` with inward normal `inward` (normalised here).
    pub fn new(name: &str, a: Vec2, b: Vec2, inward: Vec2, group: GroupId) -> Self {
        Wall {
            name: name.to_string(),
            a,
            b,
            inward: inward.normalize(),
            group,
            control: WallControl::Fixed,
            span: Span::Own,
            velocity: Vec2::zeros(),
            servo_integral: 0.0,
        }
    }

    /// Segment length (m).
    pub fn length(&self) -> f64 {
        (self.b - self.a).norm()
    }

    /// Midpoint (m).
    pub fn midpoint(&self) -> Vec2 {
        0.5 * (self.a + self.b)
    }

    /// The closest point of the segment to `p`.
    #[inline]
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        let ab = self.b - self.a;
        let t = ((p - self.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
        self.a + t * ab
    }

    /// Moves the wall by `d`.
    pub fn translate(&mut self, d: Vec2) {
        self.a += d;
        self.b += d;
    }
}
