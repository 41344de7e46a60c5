//! The vector type of the core and the few 2D helpers the laws need.

/// A 2D vector (metres, newtons, metres per second, ...).
pub type Vec2 = nalgebra::Vector2<f64>;

/// Builds a [`Vec2`].
#[inline]
pub fn vec2(x: f64, y: f64) -> Vec2 {
    Vec2::new(x, y)
}

/// The vector turned a quarter turn anticlockwise: the contact tangent of a normal.
#[inline]
pub fn perp(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// The scalar (z) component of the cross product `a x b`.
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The velocity `omega x r` of a point at offset `r` on a body spinning at `omega`.
#[inline]
pub fn spin_velocity(omega: f64, r: Vec2) -> Vec2 {
    Vec2::new(-omega * r.y, omega * r.x)
}

/// The two lanes of a [`Vec2`], for the per-disk passes: `x` and `y` computed by one
/// instruction each, with the same bits as the scalar operations.
pub type Lanes = wide::f64x2;

/// `v` as two lanes.
#[inline(always)]
pub fn lanes(v: Vec2) -> Lanes {
    Lanes::new([v.x, v.y])
}

/// Two lanes as a [`Vec2`].
#[inline(always)]
pub fn from_lanes(l: Lanes) -> Vec2 {
    let [x, y] = l.to_array();
    Vec2::new(x, y)
}
