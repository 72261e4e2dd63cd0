//! Strength envelopes from triaxial (biaxial in 2D) peak strengths: linear Mohr-Coulomb,
//! Hoek-Brown for intact rock, and the equivalent Mohr-Coulomb of a Hoek-Brown fit (Hoek,
//! Carranza-Torres & Corkum 2002).
//!
//! Sign convention (rock mechanics): **compression positive**. `sigma3` is the confining
//! (minor principal) stress, `sigma1` the major principal stress at peak, both ≥ 0 here,
//! with σ1 ≥ σ3. Every tensile strength is reported as a **positive magnitude**: the
//! envelope reaches the tensile stress −σt. Stresses come out in the unit they went in (the
//! command line passes pascals); angles are in radians.
//!
//! Two tensile intercepts are reported because they answer different questions:
//! * `tensile_strength`: **uniaxial** tension, the point of the envelope with σ1 = 0 and
//!   σ3 = −σt. This is the one comparable with a direct-tension test (and, via ≈ 0.77, with a
//!   Brazilian test). For Mohr-Coulomb σt = σc/k; for Hoek-Brown σt = σci·(√(mi² + 4) − mi)/2
//!   (Hoek & Brown 1980).
//! * `tensile_apex`: **equal biaxial** tension, σ1 = σ3 = −σt, the apex of the envelope. For
//!   Mohr-Coulomb it is c·cot φ = c/tan φ (where the Mohr-Coulomb line meets τ = 0); for
//!   Hoek-Brown σci/mi (the s·σci/mb of Hoek et al. 2002).
//!
//! Both are extrapolations of a fit to compressive data: Mohr-Coulomb is well known to
//! overestimate the tensile strength of rock, which is why a tension cut-off is used.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why an envelope could not be fitted. `index` is the 0-based position of the offending
/// point in the slices.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum EnvelopeError {
    /// Fewer points than the criterion needs (2 for Mohr-Coulomb, 3 for Hoek-Brown).
    #[error("{criterion} needs at least {needed} points, got {got}")]
    TooFewPoints {
        /// "Mohr-Coulomb" or "Hoek-Brown".
        criterion: &'static str,
        /// Minimum number of points.
        needed: usize,
        /// Number given.
        got: usize,
    },
    /// `sigma3` and `sigma1` differ in length.
    #[error("sigma3 has {sigma3} values but sigma1 has {sigma1}")]
    LengthMismatch {
        /// Length of `sigma3`.
        sigma3: usize,
        /// Length of `sigma1`.
        sigma1: usize,
    },
    /// A value is NaN or infinite.
    #[error("point {index}: {variable} = {value} is not a finite number")]
    NonFinite {
        /// 0-based point.
        index: usize,
        /// "sigma3" or "sigma1".
        variable: &'static str,
        /// The value.
        value: f64,
    },
    /// A confining stress is negative (tensile); the fits take compressive confinement only.
    #[error(
        "point {index}: sigma3 = {sigma3} is negative (tension); the envelopes are fitted to sigma3 >= 0"
    )]
    NegativeSigma3 {
        /// 0-based point.
        index: usize,
        /// The value.
        sigma3: f64,
    },
    /// σ1 is below σ3, so it is not the major principal stress.
    #[error("point {index}: sigma1 = {sigma1} is below sigma3 = {sigma3}")]
    Sigma1BelowSigma3 {
        /// 0-based point.
        index: usize,
        /// Its σ3.
        sigma3: f64,
        /// Its σ1.
        sigma1: f64,
    },
    /// All points share one σ3: no envelope can be drawn through one confinement.
    #[error("all points have the same sigma3 ({sigma3}); an envelope needs at least two confinements")]
    NoSpread {
        /// The common σ3.
        sigma3: f64,
    },
    /// The fitted strength does not rise with confinement (k ≤ 1, so φ ≤ 0; or mi ≤ 0).
    #[error("{criterion}: the strength does not rise with confinement ({parameter} = {value})")]
    NotFrictional {
        /// "Mohr-Coulomb" or "Hoek-Brown".
        criterion: &'static str,
        /// "k" or "mi".
        parameter: &'static str,
        /// Its fitted value.
        value: f64,
    },
    /// The Hoek-Brown least squares did not converge.
    #[error("the Hoek-Brown least squares did not converge in {iterations} iterations")]
    NoConvergence {
        /// Iterations done.
        iterations: usize,
    },
}

impl EnvelopeError {
    /// The 0-based point the error is about, if it is about one.
    pub fn index(&self) -> Option<usize> {
        match *self {
            EnvelopeError::NonFinite { index, .. }
            | EnvelopeError::NegativeSigma3 { index, .. }
            | EnvelopeError::Sigma1BelowSigma3 { index, .. } => Some(index),
            _ => None,
        }
    }
}

/// A linear Mohr-Coulomb envelope σ1 = σc + k·σ3 fitted by least squares (residuals in σ1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MohrCoulomb {
    /// Number of points fitted.
    pub points: usize,
    /// Intercept σc: the unconfined compressive strength of the line.
    pub ucs: f64,
    /// Slope k = (1 + sin φ)/(1 − sin φ) (the passive coefficient).
    pub slope: f64,
    /// Friction angle φ = asin((k − 1)/(k + 1)), radians.
    pub phi: f64,
    /// Cohesion c = σc·(1 − sin φ)/(2 cos φ).
    pub cohesion: f64,
    /// Coefficient of determination of σ1.
    pub r_squared: f64,
    /// Uniaxial tensile strength implied by the line, σt = σc/k (σ1 = 0), positive.
    pub tensile_strength: f64,
    /// Equal-biaxial tensile strength, the apex c·cot φ = σc/(k − 1) (σ1 = σ3), positive.
    pub tensile_apex: f64,
}

impl MohrCoulomb {
    /// σ1 at peak for a confinement σ3.
    pub fn sigma1(&self, sigma3: f64) -> f64 {
        self.ucs + self.slope * sigma3
    }
}

/// A Hoek-Brown envelope of intact rock (s = 1, a = 0.5),
/// σ1 = σ3 + σci·√(mi·σ3/σci + 1), fitted by nonlinear least squares (residuals in σ1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HoekBrown {
    /// Number of points fitted.
    pub points: usize,
    /// Uniaxial compressive strength of the intact rock, σci.
    pub sigma_ci: f64,
    /// The intact-rock constant mi.
    pub mi: f64,
    /// Coefficient of determination of σ1.
    pub r_squared: f64,
    /// Root mean square of the σ1 residuals.
    pub rms_residual: f64,
    /// Standard error of σci from the linearised covariance s²·(JᵀJ)⁻¹, s² = SSE/(n − 2).
    pub sigma_ci_std_error: f64,
    /// Standard error of mi, likewise.
    pub mi_std_error: f64,
    /// Levenberg-Marquardt iterations taken.
    pub iterations: usize,
    /// Uniaxial tensile strength σt = σci·(√(mi² + 4) − mi)/2 (σ1 = 0), positive.
    pub tensile_strength: f64,
    /// Equal-biaxial tensile strength σci/mi (σ1 = σ3), positive.
    pub tensile_apex: f64,
}

impl HoekBrown {
    /// A Hoek-Brown envelope from σci and mi, for evaluating it or for
    /// [`equivalent_mohr_coulomb`]; the statistics of the fit are zero.
    pub fn new(sigma_ci: f64, mi: f64) -> HoekBrown {
        HoekBrown {
            points: 0,
            sigma_ci,
            mi,
            r_squared: 1.0,
            rms_residual: 0.0,
            sigma_ci_std_error: 0.0,
            mi_std_error: 0.0,
            iterations: 0,
            tensile_strength: sigma_ci * ((mi * mi + 4.0).sqrt() - mi) / 2.0,
            tensile_apex: sigma_ci / mi,
        }
    }

    /// σ1 at peak for a confinement σ3.
    pub fn sigma1(&self, sigma3: f64) -> f64 {
        hb_sigma1(self.sigma_ci, self.mi, sigma3)
    }
}

/// The equivalent Mohr-Coulomb parameters of a Hoek-Brown envelope for confinements up to
/// σ3max (Hoek, Carranza-Torres & Corkum 2002, their equations 13 and 14).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EquivalentMc {
    /// The upper end of the confinement range, σ3max.
    pub sigma3_max: f64,
    /// σ3n = σ3max/σci.
    pub sigma3n: f64,
    /// Friction angle φ', radians.
    pub phi: f64,
    /// Cohesion c'.
    pub cohesion: f64,
    /// Slope k = (1 + sin φ')/(1 − sin φ') of σ1 = σc + k·σ3.
    pub slope: f64,
    /// Unconfined compressive strength of the line, σc = 2c'·cos φ'/(1 − sin φ').
    pub ucs: f64,
    /// Uniaxial tensile strength of the line, σc/k = 2c'·cos φ'/(1 + sin φ'), positive.
    pub tensile_strength: f64,
    /// Equal-biaxial tensile strength, c'·cot φ', positive.
    pub tensile_apex: f64,
}

/// Checks the points: lengths, count, finite values, σ3 ≥ 0, σ1 ≥ σ3, and two or more
/// distinct σ3.
fn check_points(
    sigma3: &[f64],
    sigma1: &[f64],
    criterion: &'static str,
    needed: usize,
) -> Result<(), EnvelopeError> {
    if sigma3.len() != sigma1.len() {
        return Err(EnvelopeError::LengthMismatch { sigma3: sigma3.len(), sigma1: sigma1.len() });
    }
    if sigma3.len() < needed {
        return Err(EnvelopeError::TooFewPoints { criterion, needed, got: sigma3.len() });
    }
    for (index, (&s3, &s1)) in sigma3.iter().zip(sigma1).enumerate() {
        if !s3.is_finite() {
            return Err(EnvelopeError::NonFinite { index, variable: "sigma3", value: s3 });
        }
        if !s1.is_finite() {
            return Err(EnvelopeError::NonFinite { index, variable: "sigma1", value: s1 });
        }
        if s3 < 0.0 {
            return Err(EnvelopeError::NegativeSigma3 { index, sigma3: s3 });
        }
        if s1 < s3 {
            return Err(EnvelopeError::Sigma1BelowSigma3 { index, sigma3: s3, sigma1: s1 });
        }
    }
    if sigma3.iter().all(|&s| s == sigma3[0]) {
        return Err(EnvelopeError::NoSpread { sigma3: sigma3[0] });
    }
    Ok(())
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// 1 − SSE/SST of `y` (1 when both vanish, 0 when only SST does).
fn r_squared(y: &[f64], sse: f64) -> f64 {
    let my = mean(y);
    let sst: f64 = y.iter().map(|v| (v - my) * (v - my)).sum();
    if sst > 0.0 {
        1.0 - sse / sst
    } else if sse == 0.0 {
        1.0
    } else {
        0.0
    }
}

/// Least-squares line y = a + b·x on centred sums: (a, b).
fn line_fit(x: &[f64], y: &[f64]) -> (f64, f64) {
    let (mx, my) = (mean(x), mean(y));
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

/// Fits the linear Mohr-Coulomb envelope σ1 = σc + k·σ3 to peak strengths by ordinary least
/// squares on σ1, and converts it to c and φ: φ = asin((k − 1)/(k + 1)),
/// c = σc·(1 − sin φ)/(2 cos φ).
///
/// Needs two or more points with at least two distinct σ3, and k > 1 (a positive friction
/// angle). See the module notes for the two tensile strengths.
pub fn mohr_coulomb(sigma3: &[f64], sigma1: &[f64]) -> Result<MohrCoulomb, EnvelopeError> {
    const CRITERION: &str = "Mohr-Coulomb";
    check_points(sigma3, sigma1, CRITERION, 2)?;
    let (ucs, k) = line_fit(sigma3, sigma1);
    if k.is_nan() || k <= 1.0 {
        return Err(EnvelopeError::NotFrictional { criterion: CRITERION, parameter: "k", value: k });
    }
    let sin_phi = (k - 1.0) / (k + 1.0);
    let phi = sin_phi.asin();
    let cohesion = ucs * (1.0 - sin_phi) / (2.0 * phi.cos());
    let sse: f64 = sigma3.iter().zip(sigma1).map(|(&x, &y)| (y - ucs - k * x).powi(2)).sum();
    Ok(MohrCoulomb {
        points: sigma3.len(),
        ucs,
        slope: k,
        phi,
        cohesion,
        r_squared: r_squared(sigma1, sse),
        tensile_strength: ucs / k,
        tensile_apex: ucs / (k - 1.0),
    })
}

/// σ1 of intact Hoek-Brown: σ3 + √(σci² + mi·σci·σ3) (the same as σ3 + σci·√(mi·σ3/σci + 1)
/// for σci > 0).
fn hb_sigma1(sigma_ci: f64, mi: f64, sigma3: f64) -> f64 {
    sigma3 + (sigma_ci * sigma_ci + mi * sigma_ci * sigma3).sqrt()
}

/// Most Levenberg-Marquardt iterations before giving up.
pub const HB_MAX_ITERATIONS: usize = 200;

/// Relative parameter step below which the Hoek-Brown fit has converged.
const HB_STEP_TOLERANCE: f64 = 1e-12;

/// Cosine between the residual vector and the columns of the Jacobian below which the fit is
/// at a stationary point (MINPACK's `gtol` test).
const HB_GRADIENT_TOLERANCE: f64 = 1e-10;

/// Residuals y − f, Jacobian columns ∂f/∂u and ∂f/∂m, and the SSE at (u, m) in scaled units;
/// `None` where the square root's argument is not positive or u ≤ 0.
fn hb_model(x: &[f64], y: &[f64], u: f64, m: f64) -> Option<(Vec<f64>, Vec<[f64; 2]>, f64)> {
    if u <= 0.0 || !u.is_finite() || !m.is_finite() {
        return None;
    }
    let mut r = Vec::with_capacity(x.len());
    let mut jac = Vec::with_capacity(x.len());
    let mut sse = 0.0;
    for (&xi, &yi) in x.iter().zip(y) {
        let g2 = u * u + m * u * xi;
        if g2 <= 0.0 {
            return None;
        }
        let g = g2.sqrt();
        let ri = yi - (xi + g);
        r.push(ri);
        jac.push([(2.0 * u + m * xi) / (2.0 * g), u * xi / (2.0 * g)]);
        sse += ri * ri;
    }
    Some((r, jac, sse))
}

/// Solves the symmetric 2×2 system [[a, b], [b, d]]·x = rhs, or `None` if it is singular.
fn solve2(a: f64, b: f64, d: f64, rhs: [f64; 2]) -> Option<[f64; 2]> {
    let det = a * d - b * b;
    if det.is_finite() && det > f64::EPSILON * (a * d).abs() && det != 0.0 {
        Some([(d * rhs[0] - b * rhs[1]) / det, (a * rhs[1] - b * rhs[0]) / det])
    } else {
        None
    }
}

/// Normal matrix JᵀJ as (a, b, d) and gradient Jᵀr.
fn normal_equations(r: &[f64], jac: &[[f64; 2]]) -> (f64, f64, f64, [f64; 2]) {
    let (mut a, mut b, mut d, mut g) = (0.0, 0.0, 0.0, [0.0; 2]);
    for (ri, j) in r.iter().zip(jac) {
        a += j[0] * j[0];
        b += j[0] * j[1];
        d += j[1] * j[1];
        g[0] += j[0] * ri;
        g[1] += j[1] * ri;
    }
    (a, b, d, g)
}

/// Largest cosine between the residuals and a Jacobian column (0 at a stationary point).
fn gradient_cosine(a: f64, d: f64, g: [f64; 2], sse: f64) -> f64 {
    if sse == 0.0 {
        return 0.0;
    }
    let c0 = if a > 0.0 { g[0].abs() / (a * sse).sqrt() } else { 0.0 };
    let c1 = if d > 0.0 { g[1].abs() / (d * sse).sqrt() } else { 0.0 };
    c0.max(c1)
}

/// Fits the intact-rock Hoek-Brown envelope σ1 = σ3 + σci·√(mi·σ3/σci + 1) (s = 1, a = 0.5)
/// to peak strengths by nonlinear least squares on σ1.
///
/// The start is Hoek's linearisation: (σ1 − σ3)² = σci² + mi·σci·σ3 is a straight line in
/// σ3, whose intercept gives σci² and slope mi·σci. From there Levenberg-Marquardt with the
/// analytic Jacobian (∂σ1/∂σci = (2σci + mi·σ3)/(2g), ∂σ1/∂mi = σci·σ3/(2g), with
/// g = √(σci² + mi·σci·σ3)) and Marquardt's diagonal damping minimises the squared σ1
/// residuals. Stresses are scaled by the largest σ1 inside, so the result does not depend on
/// the unit. Needs three or more points with at least two distinct σ3, and gives mi > 0.
pub fn hoek_brown(sigma3: &[f64], sigma1: &[f64]) -> Result<HoekBrown, EnvelopeError> {
    const CRITERION: &str = "Hoek-Brown";
    check_points(sigma3, sigma1, CRITERION, 3)?;
    let n = sigma3.len();
    let scale = sigma1.iter().fold(0.0f64, |a, &b| a.max(b));
    let x: Vec<f64> = sigma3.iter().map(|v| v / scale).collect();
    let y: Vec<f64> = sigma1.iter().map(|v| v / scale).collect();

    // Start: the linearisation, or a plain guess where its intercept is not positive.
    let lin: Vec<f64> = x.iter().zip(&y).map(|(a, b)| (b - a) * (b - a)).collect();
    let (intercept, slope) = line_fit(&x, &lin);
    let mut u = if intercept > 0.0 { intercept.sqrt() } else { mean(&y) - mean(&x) };
    if u.is_nan() || u <= 0.0 {
        u = 1.0;
    }
    let mut m = if slope > 0.0 { slope / u } else { 1.0 };
    let Some((mut r, mut jac, mut sse)) = hb_model(&x, &y, u, m).or_else(|| {
        m = 1.0;
        hb_model(&x, &y, u, m)
    }) else {
        return Err(EnvelopeError::NoConvergence { iterations: 0 });
    };

    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < HB_MAX_ITERATIONS {
        let (a, b, d, g) = normal_equations(&r, &jac);
        if sse <= 1e-30 * n as f64 || gradient_cosine(a, d, g, sse) <= HB_GRADIENT_TOLERANCE {
            converged = true;
            break;
        }
        iterations += 1;
        let mut accepted = None;
        while lambda <= 1e16 {
            let step = solve2(a * (1.0 + lambda), b, d * (1.0 + lambda), g);
            if let Some([du, dm]) = step
                && let Some(next) = hb_model(&x, &y, u + du, m + dm)
                && next.2 < sse
            {
                accepted = Some((du, dm, next));
                lambda = (lambda / 10.0).max(1e-12);
                break;
            }
            lambda *= 10.0;
        }
        let Some((du, dm, next)) = accepted else {
            // No damped step lowers the SSE: a minimum to working precision if the gradient
            // is negligible there.
            converged = gradient_cosine(a, d, g, sse) <= 1e-6;
            break;
        };
        u += du;
        m += dm;
        (r, jac, sse) = next;
        if du.abs() <= HB_STEP_TOLERANCE * u.abs() && dm.abs() <= HB_STEP_TOLERANCE * m.abs().max(1e-3) {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(EnvelopeError::NoConvergence { iterations });
    }
    if m <= 0.0 {
        return Err(EnvelopeError::NotFrictional { criterion: CRITERION, parameter: "mi", value: m });
    }

    let (a, b, d, _) = normal_equations(&r, &jac);
    let s2 = if n > 2 { sse / (n - 2) as f64 } else { 0.0 };
    let det = a * d - b * b;
    let (var_u, var_m) = if det > 0.0 { (s2 * d / det, s2 * a / det) } else { (f64::NAN, f64::NAN) };
    let sigma_ci = u * scale;
    Ok(HoekBrown {
        points: n,
        sigma_ci,
        mi: m,
        r_squared: r_squared(&y, sse),
        rms_residual: (sse / n as f64).sqrt() * scale,
        sigma_ci_std_error: var_u.sqrt() * scale,
        mi_std_error: var_m.sqrt(),
        iterations,
        tensile_strength: sigma_ci * ((m * m + 4.0).sqrt() - m) / 2.0,
        tensile_apex: sigma_ci / m,
    })
}

/// The Mohr-Coulomb line equivalent to an intact Hoek-Brown envelope (mb = mi, s = 1,
/// a = 0.5) for confinements up to `sigma3_max` (Hoek, Carranza-Torres & Corkum 2002):
///
/// with σ3n = σ3max/σci and t = 6·a·mb·(s + mb·σ3n)^(a−1),
/// φ' = asin( t / (2(1 + a)(2 + a) + t) ),
/// c' = σci·[(1 + 2a)s + (1 − a)·mb·σ3n]·(s + mb·σ3n)^(a−1) / ((1 + a)(2 + a)·√(1 + t/((1 + a)(2 + a)))).
///
/// Hoek et al. fit the line to the Hoek-Brown curve over σt < σ3 < σ3max, with σt = −σci/mi
/// the apex: the closed form is the continuous least-squares line in the (σ3, σ1) plane over
/// that range (the tests check this numerically). So the range includes the tensile part of
/// the curve, not just 0..σ3max. σ3max is the caller's: σci/4 is the usual choice for
/// intact-rock testing. It should be ≥ 0; otherwise the fields may be NaN.
pub fn equivalent_mohr_coulomb(hb: &HoekBrown, sigma3_max: f64) -> EquivalentMc {
    const A: f64 = 0.5;
    const S: f64 = 1.0;
    let mb = hb.mi;
    let sigma3n = sigma3_max / hb.sigma_ci;
    let power = (S + mb * sigma3n).powf(A - 1.0);
    let t = 6.0 * A * mb * power;
    let sin_phi = t / (2.0 * (1.0 + A) * (2.0 + A) + t);
    let phi = sin_phi.asin();
    let cohesion = hb.sigma_ci * ((1.0 + 2.0 * A) * S + (1.0 - A) * mb * sigma3n) * power
        / ((1.0 + A) * (2.0 + A) * (1.0 + t / ((1.0 + A) * (2.0 + A))).sqrt());
    let cos_phi = phi.cos();
    let ucs = 2.0 * cohesion * cos_phi / (1.0 - sin_phi);
    EquivalentMc {
        sigma3_max,
        sigma3n,
        phi,
        cohesion,
        slope: (1.0 + sin_phi) / (1.0 - sin_phi),
        ucs,
        tensile_strength: 2.0 * cohesion * cos_phi / (1.0 + sin_phi),
        tensile_apex: cohesion * cos_phi / sin_phi,
    }
}

/// The usual upper end of the equivalent Mohr-Coulomb range for intact rock, σ3max = σci/4
/// (Hoek, Carranza-Torres & Corkum 2002): the default of `rockdem envelope` and the range of
/// the calibration's equivalent c and φ, so the two read a series alike.
pub fn default_sigma3_max(hb: &HoekBrown) -> f64 {
    hb.sigma_ci / 4.0
}

/// The local Hoek-Brown mi of each confined test, mi(σ3) = (σci/σ3)·[((σ1 − σ3)/σci)² − 1]:
/// the mi that the intact Hoek-Brown curve through σci would need to pass through that
/// point. It falls with σ3 for a concave series (a steep start, a flat tail) and rises for a
/// convex one, so it shows the shape of an envelope whatever its level. `None` at σ3 = 0.
pub fn local_mi(sigma_ci: f64, sigma3: &[f64], sigma1: &[f64]) -> Vec<Option<f64>> {
    sigma3
        .iter()
        .zip(sigma1)
        .map(|(&s3, &s1)| (s3 > 0.0).then(|| sigma_ci / s3 * (((s1 - s3) / sigma_ci).powi(2) - 1.0)))
        .collect()
}
