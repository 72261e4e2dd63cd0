//! Ordinary Kriging: a Gaussian-process model of one measured property over the unit cube,
//! the surrogate of the global search.
//!
//! The model is the DACE predictor of Sacks, Welch, Mitchell & Wynn (1989) as used in
//! efficient global optimisation (Jones, Schonlau & Welch 1998): a constant mean plus a
//! stationary process with the anisotropic Gaussian correlation
//! R(x, x') = exp(−Σₖ θₖ (xₖ − x'ₖ)²), and a nugget λ on the diagonal, because a DEM property
//! at a parameter set is itself noisy (a bond more or less breaks; the seeds are few). The
//! correlation lengths θ and the nugget are chosen by maximum likelihood with the mean and
//! process variance concentrated out (Forrester, Sóbester & Keane 2008, ch. 2), by
//! Nelder-Mead in log coordinates from a fixed start, so a fit is deterministic.
//!
//! A hand-written model, not a crate: the Gaussian-process crates measured here (egobox-gp)
//! add minutes of build time for a model of at most a few hundred points.

use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;

/// Bounds of log10 θₖ (the unit cube's axes are of length 1, so θ = 1 is a correlation
/// length of the whole range, θ = 300 one of a twentieth).
const LOG_THETA: (f64, f64) = (-2.0, 2.5);
/// Bounds of log10 λ, relative to the process variance.
const LOG_NUGGET: (f64, f64) = (-6.0, -0.5);
/// Nelder-Mead iterations of the likelihood search.
const FIT_ITERATIONS: u64 = 400;

/// A fitted Kriging model of one property.
#[derive(Clone, Debug)]
pub struct Kriging {
    points: Vec<Vec<f64>>,
    theta: Vec<f64>,
    nugget: f64,
    mean: f64,
    variance: f64,
    /// Lower Cholesky factor of the correlation matrix (with the nugget).
    chol: Vec<Vec<f64>>,
    /// R⁻¹(y − μ1).
    weights: Vec<f64>,
    /// R⁻¹1 and 1ᵀR⁻¹1, for the variance of the estimated mean.
    r_inv_one: Vec<f64>,
    one_r_inv_one: f64,
}

/// A prediction: mean and standard deviation of the property at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    /// Predicted value.
    pub mean: f64,
    /// Its standard error (≥ 0).
    pub sd: f64,
}

impl Kriging {
    /// Fits a model to the values `y` at `points` (in the unit cube). `None` with fewer than
    /// two points or when no correlation matrix could be factored.
    pub fn fit(points: &[Vec<f64>], y: &[f64]) -> Option<Kriging> {
        let n = points.len();
        if n < 2 || y.len() != n || y.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let d = points[0].len();
        let likelihood = Likelihood { points, y };
        // Start at a correlation length of a third of each axis and a small nugget; the
        // simplex steps by a factor of ten in each.
        let start: Vec<f64> = std::iter::repeat_n(1.0, d).chain([-3.0]).collect();
        let mut simplex = vec![start.clone()];
        for i in 0..=d {
            let mut p = start.clone();
            p[i] += 1.0;
            simplex.push(p);
        }
        let solver = NelderMead::new(simplex).with_sd_tolerance(1e-6).ok()?;
        let best = Executor::new(likelihood, solver)
            .configure(|c| c.max_iters(FIT_ITERATIONS))
            .run()
            .ok()
            .and_then(|r| r.state.best_param)
            .unwrap_or(start);
        let (theta, nugget) = hyper(&best);
        Kriging::with(points, y, theta, nugget)
    }

    /// The model with given correlation parameters.
    fn with(points: &[Vec<f64>], y: &[f64], theta: Vec<f64>, nugget: f64) -> Option<Kriging> {
        let n = points.len();
        let r: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| correlation(&theta, &points[i], &points[j]) + if i == j { nugget } else { 0.0 })
                    .collect()
            })
            .collect();
        let chol = cholesky(&r)?;
        let ones = vec![1.0; n];
        let r_inv_one = solve(&chol, &ones);
        let one_r_inv_one: f64 = r_inv_one.iter().sum();
        let r_inv_y = solve(&chol, y);
        let mean = r_inv_y.iter().sum::<f64>() / one_r_inv_one;
        let centred: Vec<f64> = y.iter().map(|v| v - mean).collect();
        let weights = solve(&chol, &centred);
        let variance = centred.iter().zip(&weights).map(|(a, b)| a * b).sum::<f64>() / n as f64;
        Some(Kriging {
            points: points.to_vec(),
            theta,
            nugget,
            mean,
            variance: variance.max(0.0),
            chol,
            weights,
            r_inv_one,
            one_r_inv_one,
        })
    }

    /// The prediction at `x`: the best linear unbiased predictor and its mean squared error
    /// (with the nugget, which is the noise of a new measurement there).
    pub fn predict(&self, x: &[f64]) -> Prediction {
        let r: Vec<f64> = self.points.iter().map(|p| correlation(&self.theta, x, p)).collect();
        let mean = self.mean + r.iter().zip(&self.weights).map(|(a, b)| a * b).sum::<f64>();
        let r_inv_r = solve(&self.chol, &r);
        let rr: f64 = r.iter().zip(&r_inv_r).map(|(a, b)| a * b).sum();
        let u = 1.0 - r.iter().zip(&self.r_inv_one).map(|(a, b)| a * b).sum::<f64>();
        let mse = self.variance * (1.0 + self.nugget - rr + u * u / self.one_r_inv_one);
        Prediction { mean, sd: mse.max(0.0).sqrt() }
    }

    /// The fitted correlation parameters θₖ, one per axis.
    pub fn theta(&self) -> &[f64] {
        &self.theta
    }
}

/// θ and the nugget from the log10 coordinates of the likelihood search, held in bounds.
fn hyper(p: &[f64]) -> (Vec<f64>, f64) {
    let d = p.len() - 1;
    let theta = p[..d].iter().map(|v| 10f64.powf(v.clamp(LOG_THETA.0, LOG_THETA.1))).collect();
    (theta, 10f64.powf(p[d].clamp(LOG_NUGGET.0, LOG_NUGGET.1)))
}

fn correlation(theta: &[f64], a: &[f64], b: &[f64]) -> f64 {
    (-theta.iter().zip(a.iter().zip(b)).map(|(t, (x, y))| t * (x - y) * (x - y)).sum::<f64>()).exp()
}

/// The concentrated negative log-likelihood, (n/2)·ln σ̂² + ½·ln|R|, of the log10 θ and
/// nugget; a penalty outside the bounds draws the simplex back.
struct Likelihood<'a> {
    points: &'a [Vec<f64>],
    y: &'a [f64],
}

impl CostFunction for Likelihood<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let d = p.len() - 1;
        let outside: f64 = p
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let (lo, hi) = if i < d { LOG_THETA } else { LOG_NUGGET };
                (v - v.clamp(lo, hi)).powi(2)
            })
            .sum();
        let (theta, nugget) = hyper(p);
        let Some(k) = Kriging::with(self.points, self.y, theta, nugget) else {
            return Ok(1e30);
        };
        let n = self.y.len() as f64;
        let log_det: f64 = 2.0 * k.chol.iter().enumerate().map(|(i, row)| row[i].ln()).sum::<f64>();
        let nll = 0.5 * n * k.variance.max(1e-300).ln() + 0.5 * log_det;
        Ok(nll + 1e3 * outside)
    }
}

/// The lower Cholesky factor of a symmetric positive definite matrix, or `None`.
fn cholesky(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = a.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            if i == j {
                if s <= 0.0 || !s.is_finite() {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    Some(l)
}

/// Solves (L Lᵀ) x = b.
fn solve(l: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut z = vec![0.0; n];
    for i in 0..n {
        z[i] = (b[i] - (0..i).map(|k| l[i][k] * z[k]).sum::<f64>()) / l[i][i];
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        x[i] = (z[i] - (i + 1..n).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
    }
    x
}
