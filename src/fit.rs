//! Least-squares fits of results: a line through the origin, a free line, and R²; the mean
//! and scatter of repeated runs.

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

/// The intercept of the least-squares line `y = a + b x` and its standard error, from the
/// residuals' scatter (`None` with fewer than three points, or all at one `x`). Returns
/// `(a, se_a, b, se_b)`.
pub fn intercept_with_error(points: &[(f64, f64)]) -> Option<(f64, f64, f64, f64)> {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    if points.len() < 3 || sxx <= 0.0 {
        return None;
    }
    let (a, b, _) = fit_line(points);
    let ss_res: f64 = points.iter().map(|(x, y)| (y - a - b * x).powi(2)).sum();
    let s2 = ss_res / (n - 2.0);
    let se_b = (s2 / sxx).sqrt();
    let se_a = (s2 * (1.0 / n + mx * mx / sxx)).sqrt();
    Some((a, se_a, b, se_b))
}

/// The mean of `values` and their sample standard deviation (0 with one value).
pub fn mean_and_sample_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = if n > 1.0 { values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (mean, var.sqrt())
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

    #[test]
    fn the_intercepts_error_matches_the_textbook_case() {
        // y = 1, 2, 2, 3 at x = 0..3: a = 1.1, b = 0.6, residuals -0.1 0.3 -0.3 0.1,
        // s^2 = 0.2 / 2, Sxx = 5: se_b = sqrt(0.02), se_a = sqrt(0.1 (1/4 + 2.25/5)).
        let pts = [(0.0, 1.0), (1.0, 2.0), (2.0, 2.0), (3.0, 3.0)];
        let (a, se_a, b, se_b) = intercept_with_error(&pts).unwrap();
        assert!((a - 1.1).abs() < 1e-12 && (b - 0.6).abs() < 1e-12);
        assert!((se_b - 0.02_f64.sqrt()).abs() < 1e-12);
        assert!((se_a - (0.1 * (0.25 + 0.45_f64)).sqrt()).abs() < 1e-12);
        assert!(intercept_with_error(&pts[..2]).is_none());
        assert!(intercept_with_error(&[(1.0, 1.0), (1.0, 2.0), (1.0, 3.0)]).is_none());
    }

    #[test]
    fn the_sample_sd_divides_by_n_less_one() {
        // 1, 2, 3, 6: mean 3, squares 4 + 1 + 0 + 9 = 14 over 3.
        let (m, sd) = mean_and_sample_sd(&[1.0, 2.0, 3.0, 6.0]);
        assert!((m - 3.0).abs() < 1e-12 && (sd - (14.0_f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(mean_and_sample_sd(&[4.0]), (4.0, 0.0));
    }
}
