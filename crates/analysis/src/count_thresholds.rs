//! Crack initiation (CI) and crack damage (CD) from a cumulative crack count or AE-hit count
//! (brief §6.5 and §6.6).
//!
//! The cumulative count against stress (or strain, displacement, time) is nearly flat before
//! CI, grows about linearly during stable cracking and accelerates beyond CD (Martin &
//! Chandler 1994; Eberhardt et al. 1998 read the same breaks from AE rates). Instead of
//! drawing the lines by eye, the pre-peak count curve is fitted by a continuous piecewise
//! linear model with optimised breakpoints, the number of segments is chosen by BIC, and the
//! thresholds are read from the slope sequence with an explicit rule that rejects transient
//! bursts (a short run of cracking that stops again is not the onset of *stable* growth).
//! Uncertainty comes from a moving-block bootstrap of the count *increments*
//! ([`segmented::bootstrap_cumulative`]): the error of a cumulative count accumulates like a
//! random walk, so the independent-residual bootstrap ([`segmented::bootstrap`]) would give
//! intervals many times too narrow.
//!
//! Long histories cost nothing extra to the caller: the breakpoint search decimates to
//! [`segmented::SEARCH_POINTS`] points by uniform index sampling and then refines on all
//! points (see [`segmented`]), so a 10⁴-point history takes a fraction of a second.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::count_rates;
use crate::segmented::{self, Segmented};

/// Why a count-threshold analysis could not run. Each variant names the offending index,
/// because these inputs are usually long logs where "invalid data" alone is useless.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AnalysisError {
    /// The series do not have the same length.
    #[error("length mismatch: {series} has {got} values but the abscissa has {expected}")]
    LengthMismatch { series: &'static str, expected: usize, got: usize },
    /// Too few points up to the peak for a two-segment fit with the minimum segment length.
    #[error("too few points: {got} up to and including the peak, need at least {need}")]
    TooFewPoints { got: usize, need: usize },
    /// A NaN or infinity.
    #[error("non-finite value {value} in {series} at index {index}")]
    NonFinite { series: &'static str, index: usize, value: f64 },
    /// The abscissa must be non-decreasing up to the peak.
    #[error("abscissa decreases at index {index} ({value} after {previous}); it must be non-decreasing")]
    AbscissaNotMonotone { index: usize, previous: f64, value: f64 },
    /// A cumulative count cannot decrease.
    #[error(
        "cumulative count decreases at index {index} ({value} after {previous}); counts must not decrease"
    )]
    CountDecreasing { index: usize, previous: f64, value: f64 },
    /// The abscissa has no spread up to the peak, so no slope can be fitted.
    #[error("abscissa has no spread up to the peak (all values equal {value})")]
    NoSpread { value: f64 },
}

/// Settings of [`count_thresholds`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CountOptions {
    /// Largest number of segments BIC may choose (default 6, the most the fit takes: flat,
    /// stable growth and unstable growth, plus a burst and its return and a spike before the
    /// peak).
    pub max_segments: usize,
    /// Minimum points per segment; 0 (the default) means `max(5, n/50)` with n the number of
    /// points up to the peak, so that a segment is never a handful of points of noise.
    pub min_len: usize,
    /// Bootstrap resamples for the intervals (default 200; 0 gives degenerate intervals). The
    /// resampling is a moving-block bootstrap of the count increments, see
    /// [`segmented::bootstrap_cumulative`].
    pub resamples: usize,
    /// Seed of the bootstrap generator: the same seed gives the same intervals.
    pub seed: u64,
    /// Confidence level of the percentile intervals (default 0.95).
    pub level: f64,
    /// A segment whose slope rises above the previous one is a transient burst when the next
    /// segment keeps at most this fraction of the rise: `s_{j+1} − s_{j−1} ≤ tol·(s_j − s_{j−1})`
    /// (default 0.25). Relative to the rise rather than to `s_{j−1}`, because before CI the
    /// count is nearly flat and `s_{j−1} ≈ 0` would make a multiplicative tolerance vanish.
    pub burst_tolerance: f64,
    /// ... and when that return to the earlier rate lasts at least this fraction of the
    /// abscissa up to the peak (default 0.15): a burst is followed by sustained growth at the
    /// earlier rate well before the peak, so a jump whose return runs into the peak is an
    /// acceleration, never a burst.
    pub burst_return: f64,
    /// CD's segment must be steeper than the stable stage's mean rate (from CI to the
    /// segment) by at least this fraction (default 0.5): the random-walk error of a
    /// cumulative count makes a segmented fit split the stable stage into pieces whose rates
    /// differ by up to about 35 %, and such a marginal rise is not the second acceleration.
    pub cd_min_rise: f64,
}

impl Default for CountOptions {
    fn default() -> Self {
        CountOptions {
            max_segments: 6,
            min_len: 0,
            resamples: 200,
            seed: 0x00C0_FFEE,
            level: 0.95,
            burst_tolerance: 0.25,
            burst_return: 0.15,
            cd_min_rise: 0.5,
        }
    }
}

/// A transient burst: the count rate rose and then fell back (almost) to its earlier value,
/// so it is not the onset of stable crack growth. Reported so that the rejection is visible.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Burst {
    /// Abscissa where the burst starts (a breakpoint).
    pub start: f64,
    /// Abscissa where it ends (the next breakpoint).
    pub end: f64,
    /// Count rate during the burst.
    pub slope: f64,
    /// Count rate of the segment before.
    pub slope_before: f64,
    /// Count rate of the segment after.
    pub slope_after: f64,
}

/// One threshold, located on the abscissa and translated to stress.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Threshold {
    /// Breakpoint abscissa (in the units of `x`).
    pub abscissa: f64,
    /// Stress linearly interpolated at `abscissa` (equal to it when x is the stress).
    pub stress: f64,
    /// `100·stress/peak_stress`, the form in which thresholds are compared between rocks.
    pub percent_of_peak: f64,
    /// Bootstrap percentile interval of the abscissa.
    pub interval: (f64, f64),
    /// Stress at the interval ends (sorted low to high).
    pub stress_interval: (f64, f64),
}

/// Result of [`count_thresholds`]: the thresholds, why one is missing, and the fit they come
/// from, so that a plot can show the evidence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CountThresholds {
    /// Crack initiation, or `None` (see `why_not`).
    pub ci: Option<Threshold>,
    /// Crack damage, or `None` (see `why_not`).
    pub cd: Option<Threshold>,
    /// Human-readable reasons for each missing threshold.
    pub why_not: Vec<String>,
    /// Slope increases rejected as transient bursts.
    pub rejected_bursts: Vec<Burst>,
    /// The BIC-selected segmented fit of the count up to the peak.
    pub fit: Segmented,
    /// Maximum stress (first occurrence).
    pub peak_stress: f64,
    /// Index of `peak_stress`; points after it are ignored.
    pub peak_index: usize,
}

/// CI and CD from a cumulative count `count` against an abscissa `x`, with `stress` used to
/// locate the peak and to express the thresholds as stresses.
///
/// Only points up to and including the first maximum of `stress` are used (the thresholds are
/// pre-peak concepts, Martin & Chandler 1994). The segment count is the BIC choice of a
/// least-squares broken stick on the count; the breakpoints are then moved to the maximum of
/// the Poisson likelihood of the count's increments ([`count_rates::refine`]), and the slopes
/// are the segments' mean rates `s_0 … s_{K−1}`, with breakpoints `b_1 … b_{K−1}`:
/// * segment j is a **transient burst** if its rate rises (`s_j > s_{j−1}`), the next segment
///   returns to the earlier rate (`s_{j+1} − s_{j−1} ≤ burst_tolerance·(s_j − s_{j−1})`), and
///   that return lasts at least `burst_return` of the abscissa up to the peak. An acceleration
///   that runs into the peak is never a burst (the published direct-shear study's example of
///   a burst is a temporary jump far from the peak that "cannot be attributed to" CI);
/// * **CI** is the first breakpoint `b_i` with `s_i > s_{i−1}` whose segment is not a burst
///   and after which every rate stays `≥ s_{i−1}` (sustained increase);
/// * **CD** is the onset of the *first* acceleration after CI that is not a burst and whose
///   rate is at least `1 + cd_min_rise` times the stable stage's mean rate from CI to it (the
///   second break of brief §6.5). Later jumps inside the CD stage, such as a spike just before
///   the peak, do not move it, and a marginal last rise does not take it.
///
/// Validation (errors name the index): equal lengths, all values finite, and — up to the
/// peak, so stress can serve as abscissa — a non-decreasing abscissa and count.
pub fn count_thresholds(
    x: &[f64],
    count: &[f64],
    stress: &[f64],
    o: &CountOptions,
) -> Result<CountThresholds, AnalysisError> {
    let n = x.len();
    for (series, s) in [("count", count), ("stress", stress)] {
        if s.len() != n {
            return Err(AnalysisError::LengthMismatch { series, expected: n, got: s.len() });
        }
    }
    for (series, s) in [("abscissa", x), ("count", count), ("stress", stress)] {
        if let Some(index) = s.iter().position(|v| !v.is_finite()) {
            return Err(AnalysisError::NonFinite { series, index, value: s[index] });
        }
    }
    if n == 0 {
        return Err(AnalysisError::TooFewPoints { got: 0, need: 10 });
    }
    let peak_index = (0..n).fold(0, |b, i| if stress[i] > stress[b] { i } else { b });
    let peak_stress = stress[peak_index];
    let np = peak_index + 1;
    let (x, count, stress) = (&x[..np], &count[..np], &stress[..np]);
    for i in 1..np {
        if x[i] < x[i - 1] {
            return Err(AnalysisError::AbscissaNotMonotone { index: i, previous: x[i - 1], value: x[i] });
        }
        if count[i] < count[i - 1] {
            return Err(AnalysisError::CountDecreasing { index: i, previous: count[i - 1], value: count[i] });
        }
    }
    let ml = if o.min_len == 0 { (np / 50).max(5) } else { o.min_len.max(2) };
    if np < 2 * ml {
        return Err(AnalysisError::TooFewPoints { got: np, need: 2 * ml });
    }
    if x[np - 1] == x[0] {
        return Err(AnalysisError::NoSpread { value: x[0] });
    }
    let max_seg = o.max_segments.clamp(1, segmented::MAX_SEGMENTS);
    let fit = segmented::select(x, count, max_seg, ml).ok_or(AnalysisError::NoSpread { value: x[0] })?;
    let fit = count_rates::refine(x, count, &fit);

    let s = &fit.slopes;
    let b = &fit.breakpoints;
    let k = s.len();
    let mut why_not = Vec::new();
    // The segment j spans [b[j − 1], b[j]]; the last one ends at the peak.
    let end = |j: usize| if j + 1 < k { b[j] } else { x[np - 1] };
    let range = x[np - 1] - x[0];
    let is_burst = |j: usize| {
        j >= 1
            && j + 1 < k
            && s[j] > s[j - 1]
            && s[j + 1] - s[j - 1] <= o.burst_tolerance * (s[j] - s[j - 1])
            && end(j + 1) - b[j] >= o.burst_return * range
    };
    let rejected_bursts: Vec<Burst> = (1..k)
        .filter(|&j| is_burst(j))
        .map(|j| Burst {
            start: b[j - 1],
            end: b[j],
            slope: s[j],
            slope_before: s[j - 1],
            slope_after: s[j + 1],
        })
        .collect();

    // Segment index (≥ 1) whose onset is CI / CD; breakpoint b[j − 1].
    let ci_seg = if k == 1 {
        why_not.push(
            "CI: BIC selected a single straight segment, so the count rate never changes up to the peak"
                .into(),
        );
        None
    } else {
        let found =
            (1..k).find(|&j| s[j] > s[j - 1] && !is_burst(j) && s[j..].iter().all(|&v| v >= s[j - 1]));
        if found.is_none() {
            why_not.push(format!(
                "CI: none of the {} breakpoints starts a sustained rate increase (each rise is a burst or is \
                 followed by a rate below the one before it)",
                k - 1
            ));
        }
        found
    };
    let cd_seg = match ci_seg {
        None => {
            why_not.push("CD: no CI, so no later rate increase to read".into());
            None
        }
        Some(c) => {
            // The stable stage's mean rate from CI to the start of segment j.
            let stable = |j: usize| {
                let (a, e) = (b[c - 1], b[j - 1]);
                if e > a { (fit.predict(e) - fit.predict(a)) / (e - a) } else { s[c] }
            };
            let first = (c + 1..k)
                .find(|&j| s[j] > s[j - 1] && !is_burst(j) && s[j] >= (1.0 + o.cd_min_rise) * stable(j));
            if first.is_none() {
                why_not.push(format!(
                    "CD: no segment after CI rises {:.0} % or more above the stable stage's rate without \
                     being a burst ({} segment(s) selected by BIC); the count does not accelerate a second \
                     time before the peak",
                    100.0 * o.cd_min_rise,
                    k
                ));
            }
            first
        }
    };

    let intervals = if ci_seg.is_some() || cd_seg.is_some() {
        count_rates::bootstrap(x, count, &fit, o.resamples, o.seed, o.level)
    } else {
        Vec::new()
    };
    let make = |j: usize| {
        let a = b[j - 1];
        let st = interp(x, stress, a);
        let interval = intervals.get(j - 1).copied().unwrap_or((a, a));
        let (s0, s1) = (interp(x, stress, interval.0), interp(x, stress, interval.1));
        Threshold {
            abscissa: a,
            stress: st,
            percent_of_peak: 100.0 * st / peak_stress,
            interval,
            stress_interval: (s0.min(s1), s0.max(s1)),
        }
    };
    Ok(CountThresholds {
        ci: ci_seg.map(make),
        cd: cd_seg.map(make),
        why_not,
        rejected_bursts,
        peak_stress,
        peak_index,
        fit,
    })
}

/// Linear interpolation of `y` at `a` on a non-decreasing `x` (clamped to the ends; at tied
/// abscissae the last point of the tie).
fn interp(x: &[f64], y: &[f64], a: f64) -> f64 {
    let n = x.len();
    if a <= x[0] {
        return y[0];
    }
    if a >= x[n - 1] {
        return y[n - 1];
    }
    let i = x.partition_point(|&v| v <= a); // x[i-1] <= a < x[i]
    let (x0, x1, y0, y1) = (x[i - 1], x[i], y[i - 1], y[i]);
    if x1 > x0 { y0 + (a - x0) / (x1 - x0) * (y1 - y0) } else { y0 }
}
