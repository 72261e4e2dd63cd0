//! The breakpoints of a cumulative count, refined by the likelihood of its increments.
//!
//! A least-squares broken stick on a cumulative count treats its errors as independent, but
//! the error of a count is a random walk (each increment is a Poisson draw, and the
//! cumulative sum carries every earlier draw). Least squares then places a breakpoint where
//! the walk happens to bend: measured on a synthetic record with a rate rise from 20 to 800
//! per unit stress at 45 % of the peak, 2.3 points late. The increments themselves are
//! independent, so the right estimate of where a rate changes is the maximum of the Poisson
//! likelihood of the increments under a rate that is constant between breakpoints
//! (the change-point model of Worsley 1986, "Confidence regions and tests for a change-point
//! in a sequence of exponential family random variables", Biometrika 73, 91–104). Its
//! log-likelihood is, up to a constant, `Σ_segments C·ln(C/L)` with C the count and L the
//! abscissa length of a segment, and each segment's rate is C/L.
//!
//! The segment count stays the least-squares fit's BIC choice ([`crate::segmented::select`]);
//! this refines where the segments meet. The model is still a continuous broken stick: the
//! cumulative of a piecewise-constant rate.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

use crate::segmented::{Segmented, quantile};

/// Sweeps of the coordinate-wise ascent before it stops even if a breakpoint still moves.
const MAX_SWEEPS: usize = 50;

/// Refines the breakpoints of `fit`, a segmented fit of the cumulative count `count` against
/// the non-decreasing `x`, to data abscissae that maximise the Poisson likelihood of the
/// increments, one breakpoint at a time between its neighbours (each segment keeps
/// `fit.min_len` points) until none moves. The slopes become the segments' mean rates.
pub fn refine(x: &[f64], count: &[f64], fit: &Segmented) -> Segmented {
    if fit.breakpoints.is_empty() || x.len() != count.len() || x.len() < 2 {
        return fit.clone();
    }
    let gap = gap(fit);
    let mut t = indices(x, &fit.breakpoints, gap);
    ascend(x, count, &mut t, gap);
    model(x, count, &t, fit)
}

/// Percentile intervals (at `level`) of the refined breakpoints from a moving-block bootstrap
/// of the increments' Pearson residuals about the refined fit `fit`, each replicate refined
/// from the fit's breakpoints. A count's scatter grows with its rate (a Poisson variance
/// equals its mean), so the residuals are resampled divided by √(expected increment) and put
/// back multiplied by it: raw residuals from the fast segments, dropped into the quiet start,
/// would fill it with counts it never had and pull the replicate's CI to the first rows.
/// Blocks of √n increments keep the bursts' clustering. Deterministic per `seed`;
/// `resamples == 0` gives degenerate intervals.
pub fn bootstrap(
    x: &[f64],
    count: &[f64],
    fit: &Segmented,
    resamples: usize,
    seed: u64,
    level: f64,
) -> Vec<(f64, f64)> {
    let nb = fit.breakpoints.len();
    if resamples == 0 || nb == 0 || x.len() != count.len() || x.len() < 3 {
        return fit.breakpoints.iter().map(|&b| (b, b)).collect();
    }
    let gap = gap(fit);
    let start = indices(x, &fit.breakpoints, gap);
    let expected: Vec<f64> = x.windows(2).map(|w| (fit.predict(w[1]) - fit.predict(w[0])).max(0.0)).collect();
    let residuals: Vec<f64> = count
        .windows(2)
        .zip(&expected)
        .map(|(w, &e)| if e > 0.0 { ((w[1] - w[0]) - e) / e.sqrt() } else { 0.0 })
        .collect();
    let nd = residuals.len();
    let block = ((nd as f64).sqrt().round() as usize).clamp(1, nd);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut samples: Vec<Vec<f64>> = vec![Vec::with_capacity(resamples); nb];
    let mut drawn = Vec::with_capacity(nd + block);
    for _ in 0..resamples {
        drawn.clear();
        while drawn.len() < nd {
            let s = rng.random_range(0..=nd - block);
            drawn.extend_from_slice(&residuals[s..s + block]);
        }
        let mut replicate = Vec::with_capacity(nd + 1);
        let mut acc = count[0];
        replicate.push(acc);
        for (&e, r) in expected.iter().zip(&drawn) {
            acc += e + e.sqrt() * r;
            replicate.push(acc);
        }
        let mut t = start.clone();
        ascend(x, &replicate, &mut t, gap);
        for (j, &i) in t.iter().enumerate() {
            samples[j].push(x[i]);
        }
    }
    let level = if level.is_finite() { level.clamp(0.0, 1.0) } else { 0.95 };
    samples
        .iter_mut()
        .map(|s| {
            s.sort_by(f64::total_cmp);
            (quantile(s, (1.0 - level) / 2.0), quantile(s, (1.0 + level) / 2.0))
        })
        .collect()
}

/// The fewest index steps between breakpoints: a segment of `min_len` points, its ends
/// included.
fn gap(fit: &Segmented) -> usize {
    fit.min_len.max(2) - 1
}

/// The data index nearest each breakpoint, kept `gap` apart and from both ends.
fn indices(x: &[f64], breakpoints: &[f64], gap: usize) -> Vec<usize> {
    let n = x.len();
    let mut t: Vec<usize> = breakpoints
        .iter()
        .map(|&b| {
            let i = x.partition_point(|&v| v < b).clamp(1, n - 1);
            if i > 1 && (x[i] - b) > (b - x[i - 1]) { i - 1 } else { i }
        })
        .collect();
    let nb = t.len();
    for j in 0..nb {
        let low = if j == 0 { gap } else { t[j - 1] + gap };
        t[j] = t[j].max(low).min((n - 1).saturating_sub(gap * (nb - j)));
    }
    t
}

/// Coordinate-wise ascent of the Poisson log-likelihood over the breakpoint indices `t`, kept
/// `gap` apart.
fn ascend(x: &[f64], y: &[f64], t: &mut [usize], gap: usize) {
    let n = x.len();
    let segment = |a: usize, e: usize| {
        let (c, l) = (y[e] - y[a], x[e] - x[a]);
        if c > 0.0 && l > 0.0 { c * (c / l).ln() } else { 0.0 }
    };
    for _ in 0..MAX_SWEEPS {
        let mut moved = false;
        for j in 0..t.len() {
            let a = if j == 0 { 0 } else { t[j - 1] };
            let e = if j + 1 < t.len() { t[j + 1] } else { n - 1 };
            let (lo, hi) = (a + gap, e.saturating_sub(gap));
            if lo > hi {
                continue;
            }
            let mut best = (t[j], segment(a, t[j]) + segment(t[j], e));
            for i in lo..=hi {
                let ll = segment(a, i) + segment(i, e);
                if ll > best.1 {
                    best = (i, ll);
                }
            }
            if best.0 != t[j] {
                t[j] = best.0;
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
}

/// The broken stick through the count at the breakpoint indices `t`, with `fit`'s bookkeeping.
fn model(x: &[f64], y: &[f64], t: &[usize], fit: &Segmented) -> Segmented {
    let n = x.len();
    let ends: Vec<usize> =
        std::iter::once(0).chain(t.iter().copied()).chain(std::iter::once(n - 1)).collect();
    let slopes: Vec<f64> = ends
        .windows(2)
        .map(|w| {
            let l = x[w[1]] - x[w[0]];
            if l > 0.0 { (y[w[1]] - y[w[0]]) / l } else { 0.0 }
        })
        .collect();
    let mut out = Segmented {
        breakpoints: t.iter().map(|&i| x[i]).collect(),
        intercept: y[0] - slopes[0] * x[0],
        slopes,
        sse: 0.0,
        ..fit.clone()
    };
    out.sse = x.iter().zip(y).map(|(&xi, &yi)| (yi - out.predict(xi)).powi(2)).sum();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::segmented;
    use proptest::prelude::*;

    /// A count with rates 1, 10 and 3 per unit, breaking at x = 30 and 70 (on data points).
    fn three_rates() -> (Vec<f64>, Vec<f64>) {
        let x: Vec<f64> = (0..=100).map(f64::from).collect();
        let y = x
            .iter()
            .map(|&v: &f64| v.min(30.0) + 10.0 * (v.min(70.0) - 30.0).max(0.0) + 3.0 * (v - 70.0).max(0.0))
            .collect();
        (x, y)
    }

    #[test]
    fn a_start_off_the_breaks_climbs_to_them_and_the_rates_are_exact() {
        let (x, y) = three_rates();
        let start = segmented::Segmented {
            breakpoints: vec![24.0, 77.5],
            slopes: vec![1.0, 1.0, 1.0],
            intercept: 0.0,
            sse: 0.0,
            tss: 1.0,
            n: x.len(),
            min_len: 5,
        };
        let f = refine(&x, &y, &start);
        assert_eq!(f.breakpoints, [30.0, 70.0]);
        for (got, want) in f.slopes.iter().zip([1.0, 10.0, 3.0]) {
            assert!((got - want).abs() < 1e-12, "{:?}", f.slopes);
        }
        assert!(f.sse < 1e-18, "{}", f.sse);
        let a = bootstrap(&x, &y, &f, 30, 9, 0.9);
        assert_eq!(a, bootstrap(&x, &y, &f, 30, 9, 0.9));
        // A noise-free count has zero residuals: every replicate is the count itself.
        assert_eq!(a, [(30.0, 30.0), (70.0, 70.0)]);
    }

    proptest! {
        /// Refinement never lowers the Poisson likelihood of the least-squares breakpoints
        /// and keeps segments of min_len points (5: four steps).
        #[test]
        fn refinement_raises_the_likelihood(
            rates in prop::collection::vec(0.0..50.0f64, 60..200),
        ) {
            let x: Vec<f64> = (0..rates.len()).map(|i| i as f64).collect();
            let mut y = vec![0.0];
            for r in &rates[1..] {
                y.push(y.last().unwrap() + r.floor());
            }
            let fit = segmented::fit(&x, &y, 3, 5).unwrap();
            let refined = refine(&x, &y, &fit);
            let ll = |b: &[f64]| {
                let t = indices(&x, b, 4);
                let ends: Vec<usize> =
                    std::iter::once(0).chain(t.iter().copied()).chain(std::iter::once(x.len() - 1)).collect();
                ends.windows(2)
                    .map(|w| {
                        let (c, l) = (y[w[1]] - y[w[0]], x[w[1]] - x[w[0]]);
                        if c > 0.0 && l > 0.0 { c * (c / l).ln() } else { 0.0 }
                    })
                    .sum::<f64>()
            };
            prop_assert!(ll(&refined.breakpoints) >= ll(&fit.breakpoints) - 1e-9);
            prop_assert!(refined.breakpoints.windows(2).all(|w| w[1] - w[0] >= 4.0));
        }
    }
}
