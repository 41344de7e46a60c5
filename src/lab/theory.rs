//! The Matsuoka-Liu (2003) strength of a soilbag in two dimensions (paper §4.1,
//! docs/MODEL.md §5).
//!
//! At failure `sigma1 + 2T/B = Kp (sigma2 + 2T/H)`, so
//! `sigma1 = Kp sigma2 + (2T/B)(Kp B/H - 1)`, and the bag acts as an apparent cohesion
//! `c = T / (B sqrt(Kp)) (Kp B/H - 1)` of a material with the soil's friction angle.
//!
//! The paper prints `Kp = (1 + tan phi) / (1 - tan phi)`: a typo. The passive coefficient
//! of the Mohr-Coulomb form it compares with is `Kp = (1 + sin phi)/(1 - sin phi) =
//! tan^2(45 deg + phi/2)`, which is what is implemented here (docs/MODEL.md §6.1).

/// `Kp = (1 + sin phi) / (1 - sin phi)` for `phi` in degrees.
pub fn kp(phi_deg: f64) -> f64 {
    let s = phi_deg.to_radians().sin();
    (1.0 + s) / (1.0 - s)
}

/// Major principal stress at failure (Pa) for confining `sigma2` (Pa), bag tension `t`
/// (N/m), bag width `b` and height `h` (m).
pub fn sigma1_at_failure(phi_deg: f64, sigma2: f64, t: f64, b: f64, h: f64) -> f64 {
    let k = kp(phi_deg);
    k * sigma2 + 2.0 * t / b * (k * b / h - 1.0)
}

/// The apparent cohesion the bag tension gives (Pa).
pub fn apparent_cohesion(phi_deg: f64, t: f64, b: f64, h: f64) -> f64 {
    let k = kp(phi_deg);
    t / (b * k.sqrt()) * (k * b / h - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kp_is_the_passive_coefficient() {
        // phi = 30 deg: Kp = (1 + 0.5) / (1 - 0.5) = 3 = tan^2(60 deg).
        assert!((kp(30.0) - 3.0).abs() < 1e-12);
        assert!((kp(30.0) - 60f64.to_radians().tan().powi(2)).abs() < 1e-12);
        assert!((kp(0.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn strength_matches_hand_computed_values() {
        // phi = 30 deg, sigma2 = 50 kPa, T = 400 N/m, B = 0.2 m, H = 0.1 m:
        // sigma1 = 3 * 50e3 + (800 / 0.2) * (3 * 2 - 1) = 150e3 + 20e3 = 170 kPa.
        assert!((sigma1_at_failure(30.0, 50e3, 400.0, 0.2, 0.1) - 170e3).abs() < 1e-6);
        // c = 400 / (0.2 sqrt 3) * 5 = 5773.5 Pa, and sigma1 = Kp sigma2 + 2 c sqrt(Kp).
        let c = apparent_cohesion(30.0, 400.0, 0.2, 0.1);
        assert!((c - 400.0 / (0.2 * 3f64.sqrt()) * 5.0).abs() < 1e-9);
        assert!((3.0 * 50e3 + 2.0 * c * 3f64.sqrt() - 170e3).abs() < 1e-6);
        // The paper's phi = 15.84 deg (sin phi = 0.273): Kp = 1.2730 / 0.7270 = 1.751.
        assert!((kp(15.84) - 1.751).abs() < 1e-3);
    }

    #[test]
    fn a_bag_narrower_than_h_over_kp_adds_no_strength() {
        let k = kp(15.84);
        let b = 0.1 / k;
        assert!(apparent_cohesion(15.84, 400.0, b, 0.1).abs() < 1e-9);
    }
}
