//! Least-squares fits of results: a line through the origin, a free line, and R²; groups
//! that share one relative slope; the mean and scatter of repeated runs.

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

/// Groups of points fitted together as `y = s_g (1 - c x)`: a level `s_g` of its own for each
/// group and one relative slope `c` for all (see [`common_relative_slope`]).
#[derive(Clone, Debug, PartialEq)]
pub struct CommonRelativeSlope {
    /// Each group's level `s_g`, its value at `x = 0`.
    pub levels: Vec<f64>,
    /// Their standard errors.
    pub level_errors: Vec<f64>,
    /// The common relative slope `c`.
    pub slope: f64,
    /// Its standard error.
    pub slope_error: f64,
    /// The residuals' standard deviation, `sqrt(SS_res / (n - groups - 1))`.
    pub residual_sd: f64,
}

/// Least squares of `y = s_g (1 - c x)` over the groups of points (Gauss-Newton from
/// `c = 0`), the standard errors from the residuals' scatter and the Jacobian at the
/// optimum. `None` with fewer points than parameters plus one, a group without points, or
/// no spread of `x` to tell the slope by.
pub fn common_relative_slope(groups: &[Vec<(f64, f64)>]) -> Option<CommonRelativeSlope> {
    use nalgebra::{DMatrix, DVector};
    let g = groups.len();
    let n: usize = groups.iter().map(Vec::len).sum();
    let x0 = groups.first()?.first()?.0;
    let spread = groups.iter().flatten().any(|p| p.0 != x0);
    if groups.iter().any(Vec::is_empty) || n < g + 2 || !spread {
        return None;
    }
    let mut theta = DVector::from_iterator(
        g + 1,
        groups.iter().map(|q| q.iter().map(|p| p.1).sum::<f64>() / q.len() as f64).chain([0.0]),
    );
    let jacobian = |theta: &DVector<f64>| {
        let (mut j, mut r) = (DMatrix::zeros(n, g + 1), DVector::zeros(n));
        let mut row = 0;
        for (k, q) in groups.iter().enumerate() {
            for &(x, y) in q {
                j[(row, k)] = 1.0 - theta[g] * x;
                j[(row, g)] = -theta[k] * x;
                r[row] = y - theta[k] * (1.0 - theta[g] * x);
                row += 1;
            }
        }
        (j, r)
    };
    for _ in 0..100 {
        let (j, r) = jacobian(&theta);
        let step = (j.transpose() * &j).try_inverse()? * j.transpose() * r;
        theta += &step;
        if step.amax() <= 1e-14 * theta.amax() {
            break;
        }
    }
    let (j, r) = jacobian(&theta);
    let cov = (j.transpose() * &j).try_inverse()?;
    let s2 = r.norm_squared() / (n - g - 1) as f64;
    Some(CommonRelativeSlope {
        levels: theta.rows(0, g).iter().copied().collect(),
        level_errors: (0..g).map(|k| (s2 * cov[(k, k)]).sqrt()).collect(),
        slope: theta[g],
        slope_error: (s2 * cov[(g, g)]).sqrt(),
        residual_sd: s2.sqrt(),
    })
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
    fn a_common_relative_slope_is_recovered_with_its_error() {
        // Exact: two groups at levels 60 and 190, both 15% lower per unit of x.
        let exact: Vec<Vec<(f64, f64)>> = [60.0, 190.0]
            .iter()
            .map(|s| [0.05, 0.1, 0.2].iter().map(|&x| (x, s * (1.0 - 0.15 * x))).collect())
            .collect();
        let f = common_relative_slope(&exact).unwrap();
        assert!((f.levels[0] - 60.0).abs() < 1e-9 && (f.levels[1] - 190.0).abs() < 1e-9);
        assert!((f.slope - 0.15).abs() < 1e-12 && f.residual_sd < 1e-9);
        // With scatter the errors are those of the linear fit it becomes when there is one
        // group: y = s - (s c) x, so s is the line's intercept with the intercept's error.
        let one = vec![vec![(0.0, 1.0), (1.0, 2.0), (2.0, 2.0), (3.0, 3.0)]];
        let f = common_relative_slope(&one).unwrap();
        let (a, se_a, b, _) = intercept_with_error(&one[0]).unwrap();
        assert!((f.levels[0] - a).abs() < 1e-9 && (f.level_errors[0] - se_a).abs() < 1e-9);
        assert!((f.slope + b / a).abs() < 1e-9);
        // c = -b/a, so its error is the line's carried through that map: with s^2 = 0.1,
        // Sxx = 5 and mean x 1.5, var a = 0.07, var b = 0.02, cov(a, b) = -0.03.
        let (dc_da, dc_db) = (b / (a * a), -1.0 / a);
        let var_c = dc_da * dc_da * 0.07 + dc_db * dc_db * 0.02 + 2.0 * dc_da * dc_db * -0.03;
        assert!((f.slope_error - var_c.sqrt()).abs() < 1e-9, "{} against {}", f.slope_error, var_c.sqrt());
        assert!(common_relative_slope(&[vec![(0.1, 1.0)], vec![(0.2, 1.0)]]).is_none());
        assert!(common_relative_slope(&[vec![(0.1, 1.0), (0.1, 1.1), (0.1, 0.9)]]).is_none());
    }

    #[test]
    fn the_sample_sd_divides_by_n_less_one() {
        // 1, 2, 3, 6: mean 3, squares 4 + 1 + 0 + 9 = 14 over 3.
        let (m, sd) = mean_and_sample_sd(&[1.0, 2.0, 3.0, 6.0]);
        assert!((m - 3.0).abs() < 1e-12 && (sd - (14.0_f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(mean_and_sample_sd(&[4.0]), (4.0, 0.0));
    }
}
