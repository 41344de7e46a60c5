//! Least-squares fits of results: a line through the origin, a free line, and R².

/// Least-squares slope of `y = k x` through the origin and its (centred) R².
pub fn fit_through_origin(points: &[(f64, f64)]) -> (f64, f64) {
    let sxy: f64 = points.iter().map(|(x, y)| x * y).sum();
    let sxx: f64 = points.iter().map(|(x, _)| x * x).sum();
    let k = sxy / sxx;
    (k, r_squared(points, |x| k * x))
}

/// Least-squares line `y = a + b x`: returns `(a, b, R²)`.
pub fn fit_line(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    (a, b, r_squared(points, |x| a + b * x))
}

/// `1 - SS_res / SS_tot` of a model against points, with the total about the mean of y.
pub fn r_squared(points: &[(f64, f64)], model: impl Fn(f64) -> f64) -> f64 {
    let n = points.len() as f64;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let ss_tot: f64 = points.iter().map(|(_, y)| (y - my) * (y - my)).sum();
    let ss_res: f64 = points.iter().map(|(x, y)| (y - model(*x)).powi(2)).sum();
    if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else if ss_res == 0.0 {
        1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_recover_exact_lines() {
        let pts: Vec<(f64, f64)> = (1..6).map(|i| (i as f64, 0.3 * i as f64)).collect();
        let (k, r2) = fit_through_origin(&pts);
        assert!((k - 0.3).abs() < 1e-12 && (r2 - 1.0).abs() < 1e-12);
        let pts: Vec<(f64, f64)> = (1..6).map(|i| (i as f64, 2.0 + 0.5 * i as f64)).collect();
        let (a, b, r2) = fit_line(&pts);
        assert!((a - 2.0).abs() < 1e-12 && (b - 0.5).abs() < 1e-12 && (r2 - 1.0).abs() < 1e-12);
    }
}
