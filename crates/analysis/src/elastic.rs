//! Elastic constants from a compression curve (brief §4.1 item 5: E = Δσ/Δε and
//! ν = −Δε_r/Δε_a over the linear part, e.g. 10–50 % of the peak).
//!
//! All functions take aligned slices of a test history and look only at the points up to
//! and including the first maximum of `stress` (the pre-peak branch), so post-peak softening
//! never enters a modulus. They return `None` when the selection has fewer than two points
//! or no spread in the abscissa. Sign convention: compression positive for stress and axial
//! strain; lateral expansion is then a negative lateral strain, and ν comes out positive.

/// Median of `v` (sorted in place), the mean of the middle two for an even count; `v` must
/// not be empty.
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 { v[m] } else { 0.5 * (v[m - 1] + v[m]) }
}

/// Least-squares slope of `y` against `x` (the straight line fit that minimises the squared
/// residuals in y), or `None` for fewer than two points or no spread in x.
pub fn slope(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len().min(y.len());
    if n < 2 {
        return None;
    }
    let (x, y) = (&x[..n], &y[..n]);
    let mx = x.iter().sum::<f64>() / n as f64;
    let my = y.iter().sum::<f64>() / n as f64;
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    if sxx > 0.0 && sxx.is_finite() { Some(sxy / sxx) } else { None }
}

/// Index of the first maximum of `stress` (the peak), ignoring NaNs; `None` if empty.
pub fn peak_index(stress: &[f64]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, &s) in stress.iter().enumerate() {
        if s.is_finite() && best.is_none_or(|b| s > stress[b]) {
            best = Some(i);
        }
    }
    best
}

/// Indices of the pre-peak points whose stress lies in `[lo·peak, hi·peak]`.
fn pre_peak_band(stress: &[f64], lo: f64, hi: f64) -> Vec<usize> {
    let Some(p) = peak_index(stress) else { return Vec::new() };
    let peak = stress[p];
    pre_peak_between(stress, lo * peak, hi * peak)
}

/// Indices of the pre-peak points whose stress lies in the absolute range `[lo, hi]`.
fn pre_peak_between(stress: &[f64], lo: f64, hi: f64) -> Vec<usize> {
    let Some(p) = peak_index(stress) else { return Vec::new() };
    (0..=p).filter(|&i| stress[i] >= lo && stress[i] <= hi).collect()
}

/// Tangent modulus at `fraction` of the peak (E_50 for 0.5, ISRM practice): the
/// least-squares slope of stress against strain over a small window centred on the first
/// pre-peak point where the stress reaches `fraction·peak`. The window is ±max(2, p/20)
/// points, p the peak index, clipped to the pre-peak branch, so recording noise is
/// averaged over a few points without reaching into the curved parts of the curve.
pub fn tangent_modulus_at(stress: &[f64], strain: &[f64], fraction: f64) -> Option<f64> {
    let n = stress.len().min(strain.len());
    let p = peak_index(&stress[..n])?;
    let target = fraction * stress[p];
    let i = (0..=p).find(|&i| stress[i] >= target)?;
    let half = (p / 20).max(2);
    let (a, b) = (i.saturating_sub(half), (i + half).min(p));
    slope(&strain[a..=b], &stress[a..=b])
}

/// Secant (average) modulus: the least-squares slope of stress against strain over the
/// pre-peak points with stress between `lo·peak` and `hi·peak` (fistPkg-style linear part,
/// brief §4.1: 10–50 %).
pub fn secant_fit(stress: &[f64], strain: &[f64], lo: f64, hi: f64) -> Option<f64> {
    let n = stress.len().min(strain.len());
    let idx = pre_peak_band(&stress[..n], lo, hi);
    let x: Vec<f64> = idx.iter().map(|&i| strain[i]).collect();
    let y: Vec<f64> = idx.iter().map(|&i| stress[i]).collect();
    slope(&x, &y)
}

/// Poisson's ratio ν = −dε_r/dε_a: minus the least-squares slope of the lateral strain
/// against the axial strain over the pre-peak points with stress between `lo·peak` and
/// `hi·peak`. With compression-positive strains a bulging specimen has ε_r < 0, so ν > 0.
pub fn poissons_ratio(lateral: &[f64], axial: &[f64], stress: &[f64], lo: f64, hi: f64) -> Option<f64> {
    let n = stress.len().min(axial.len()).min(lateral.len());
    let idx = pre_peak_band(&stress[..n], lo, hi);
    let x: Vec<f64> = idx.iter().map(|&i| axial[i]).collect();
    let y: Vec<f64> = idx.iter().map(|&i| lateral[i]).collect();
    slope(&x, &y).map(|s| -s)
}

/// Young's modulus as the least-squares slope of stress against strain over the pre-peak
/// points whose stress lies in the absolute range `[lo_stress, hi_stress]` (Pa, say).
///
/// [`secant_fit`] ties the range to the peak, which is unknown until the test has failed and
/// moves from test to test; the crack volumetric strain of Martin & Chandler (1994) needs E
/// and ν "fitted objectively" over one fixed stress window (e.g. the linear range picked
/// once by the segmented regression of the flat-joint notes §6.6, or the window a
/// laboratory standard prescribes), so the same window can be applied to every specimen of
/// a series. `None` for fewer than two points in the range or no spread in strain.
pub fn least_squares_modulus(stress: &[f64], strain: &[f64], lo_stress: f64, hi_stress: f64) -> Option<f64> {
    let n = stress.len().min(strain.len());
    let idx = pre_peak_between(&stress[..n], lo_stress, hi_stress);
    let x: Vec<f64> = idx.iter().map(|&i| strain[i]).collect();
    let y: Vec<f64> = idx.iter().map(|&i| stress[i]).collect();
    slope(&x, &y)
}

/// Poisson's ratio ν = −dε_r/dε_a as minus the least-squares slope of the lateral against
/// the axial strain over the pre-peak points whose stress lies in the absolute range
/// `[lo_stress, hi_stress]`; the argument order mirrors [`poissons_ratio`].
///
/// The companion of [`least_squares_modulus`]: the elastic volumetric strain subtracted in
/// the crack volumetric strain uses both constants, and fitting them over the same absolute
/// window keeps them consistent. Compression positive, so a bulging specimen (ε_r < 0)
/// gives ν > 0. `None` for fewer than two points in the range or no spread in ε_a.
pub fn least_squares_poisson(
    lateral: &[f64],
    axial: &[f64],
    stress: &[f64],
    lo_stress: f64,
    hi_stress: f64,
) -> Option<f64> {
    let n = stress.len().min(axial.len()).min(lateral.len());
    let idx = pre_peak_between(&stress[..n], lo_stress, hi_stress);
    let x: Vec<f64> = idx.iter().map(|&i| axial[i]).collect();
    let y: Vec<f64> = idx.iter().map(|&i| lateral[i]).collect();
    slope(&x, &y).map(|s| -s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A curve that is exactly linear, σ = E·ε, up to a peak at ε_p and then falls.
    fn curve(e: f64, peak_at: usize, n: usize) -> (Vec<f64>, Vec<f64>) {
        let strain: Vec<f64> = (0..n).map(|i| i as f64 * 1e-5).collect();
        let stress = strain
            .iter()
            .enumerate()
            .map(
                |(i, &x)| {
                    if i <= peak_at { e * x } else { e * strain[peak_at] - 3.0 * e * (x - strain[peak_at]) }
                },
            )
            .collect();
        (stress, strain)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * b.abs()
    }

    #[test]
    fn slope_of_exact_line_and_degenerate_input() {
        assert!(close(slope(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 5.0, 7.0]).unwrap(), 2.0));
        assert_eq!(slope(&[1.0], &[2.0]), None);
        assert_eq!(slope(&[1.0, 1.0], &[2.0, 3.0]), None);
    }

    #[test]
    fn peak_is_first_maximum() {
        assert_eq!(peak_index(&[0.0, 2.0, 1.0, 2.0]), Some(1));
        assert_eq!(peak_index(&[]), None);
        assert_eq!(peak_index(&[f64::NAN, 1.0]), Some(1));
    }

    #[test]
    fn moduli_of_a_linear_curve_equal_its_slope() {
        let (stress, strain) = curve(6e9, 300, 400);
        assert!(close(tangent_modulus_at(&stress, &strain, 0.5).unwrap(), 6e9));
        assert!(close(secant_fit(&stress, &strain, 0.1, 0.5).unwrap(), 6e9));
        // The post-peak branch (slope −3E) must not enter a fit over the whole range.
        assert!(close(secant_fit(&stress, &strain, 0.0, 1.0).unwrap(), 6e9));
        // At the peak itself the window is clipped to the pre-peak side.
        assert!(close(tangent_modulus_at(&stress, &strain, 1.0).unwrap(), 6e9));
    }

    #[test]
    fn tangent_follows_local_slope_of_bilinear_curve() {
        // Slope 2 up to x = 1, then slope 1 up to the peak at x = 3.
        let x: Vec<f64> = (0..=300).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|&v| if v <= 1.0 { 2.0 * v } else { 2.0 + (v - 1.0) }).collect();
        // Peak 4; 25 % (y = 1, x = 0.5) lies in the first segment, 75 % (y = 3, x = 2) in the second.
        assert!(close(tangent_modulus_at(&y, &x, 0.25).unwrap(), 2.0));
        assert!(close(tangent_modulus_at(&y, &x, 0.75).unwrap(), 1.0));
    }

    #[test]
    fn poissons_ratio_of_exact_lateral_line() {
        let (stress, axial) = curve(6e9, 300, 400);
        // Lateral expansion is negative (compression positive): ε_r = −0.2 ε_a.
        let lateral: Vec<f64> = axial.iter().map(|a| -0.2 * a).collect();
        assert!(close(poissons_ratio(&lateral, &axial, &stress, 0.1, 0.5).unwrap(), 0.2));
    }

    #[test]
    fn empty_band_gives_none() {
        let (stress, strain) = curve(1.0, 10, 20);
        assert_eq!(secant_fit(&stress, &strain, 0.61, 0.62), None);
        assert_eq!(secant_fit(&[], &[], 0.1, 0.5), None);
        assert_eq!(tangent_modulus_at(&[], &[], 0.5), None);
    }
}
