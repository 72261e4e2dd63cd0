//! Crack initiation (CI) and crack damage (CD) thresholds read from the strains of a
//! compression test (flat-joint notes §6.1–6.4): crack volumetric strain (Martin & Chandler
//! 1994), volumetric strain reversal, lateral strain response (Nicksiar & Martin 2012) and
//! moving point regression (Eberhardt et al. 1998).
//!
//! Every method reads only the pre-peak branch (the points up to and including the first
//! maximum of the stress, as in [`crate::elastic`]) and answers with an [`Outcome`]: the
//! threshold, or the reason the method cannot give one. The reasons matter as much as the
//! values: a fully bonded flat-joint material reverses its volumetric strain only at the
//! peak (§6, caveat after Vallejos et al.), and a report must say "no reversal before the
//! peak" rather than print a CD equal to the peak strength.
//!
//! Conventions (those of `rockdem-lab`'s compression machine): stress and strain are
//! compression positive; ε_a is the axial strain, ε_r the lateral strain (negative when the
//! specimen bulges), and the volumetric strain is ε_v = ε_a + ε_r in 2D (areal strain) or
//! ε_v = ε_a + 2ε_r for 3D laboratory data ([`Dim`]), so ε_v grows while the specimen
//! compacts and falls once it dilates. `stress` is the axial or the deviator stress; the
//! thresholds are reported in the same stress and as a percentage of its peak.
//!
//! Tolerances are fixed, named constants ([`REFERENCE_BAND`], [`NOISE_FACTOR`],
//! [`CRACK_VOLUMETRIC_REL_TOL`], [`MOVING_POINT_REL_TOL`]) rather than arguments, so the
//! thresholds of different specimens and of laboratory files are read by one rule.

use crate::elastic::{median, peak_index, slope};
use serde::Serialize;

/// Lower and upper fractions of the peak stress that delimit the reference ("linear
/// elastic") range, where the crack volumetric strain has its plateau and the moving-window
/// slopes their initial value.
///
/// 10 % leaves out most of the crack closure of low-porosity rock; 40 % stays below the usual
/// CI of 0.42–0.47 of the UCS (0.50–0.54 confined). The reference value is the *median* over
/// the band, so it is still exact when up to half of the band lies beyond CI, i.e. for any
/// CI above 25 % of the peak.
pub const REFERENCE_BAND: (f64, f64) = (0.10, 0.40);

/// Fewest points (or moving windows) the reference band must hold for its median and its
/// scatter to mean anything; below this a method answers [`Outcome::NotFound`].
pub const MIN_REFERENCE_POINTS: usize = 5;

/// A departure must exceed this many standard deviations of the scatter in the reference
/// band (estimated robustly as 1.4826 × the median absolute deviation). The notes (§6.1)
/// suggest "2σ of the noise in the linear range"; since a threshold is the start of the
/// *final* run of departing points (a sustained departure), isolated 2σ excursions in the
/// linear range cannot trigger it.
pub const NOISE_FACTOR: f64 = 2.0;

/// Crack volumetric strain tolerance as a fraction of the range (max − min) of ε_v,crack
/// over the pre-peak branch; it governs noise-free data, where the scatter term is zero.
///
/// A crack term that grows like (σ − σ_ci)² crosses a tolerance r·range at
/// σ_ci + √r·(σ_peak − σ_ci), so the CI it reports lags by √r of the post-CI range: 7 % of
/// it for r = 0.005 (about 4 % of the peak for CI at 45 %). A smaller r would lag less on
/// ideal curves but turn a slightly mis-fitted E or ν (a tilted plateau) into an early CI.
pub const CRACK_VOLUMETRIC_REL_TOL: f64 = 0.005;

/// Moving point regression tolerance as a fraction of the magnitude of the reference slope:
/// the slope has left its constant value once it differs from it by more than 5 %. On a
/// slope that changes linearly after CI (a quadratic crack strain) this lags CI by 5 % of
/// the stress over which the crack term alone would double the slope.
pub const MOVING_POINT_REL_TOL: f64 = 0.05;

/// Dimension of the data, which fixes how the lateral strain enters the volumetric strain.
///
/// A 2D (plane, unit thickness) model has one lateral direction: ε_v = ε_a + ε_r (areal
/// strain). A cylindrical laboratory specimen has two: ε_v = ε_a + 2ε_r.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Dim {
    /// Plane model (rockdem's own tests): one lateral strain.
    Two,
    /// Laboratory cylinder (or a 3D model): two equal lateral strains.
    Three,
}

impl Dim {
    /// Volumetric strain from the axial and the lateral strain (compression positive).
    pub fn volumetric(self, eps_a: f64, eps_r: f64) -> f64 {
        match self {
            Dim::Two => eps_a + eps_r,
            Dim::Three => eps_a + 2.0 * eps_r,
        }
    }

    /// Elastic volumetric strain under an axial (or deviator) stress increment `stress` at
    /// constant lateral stress, for the Young's modulus `e` and Poisson's ratio `nu` fitted
    /// from the same test's axial and lateral strains.
    ///
    /// 3D: (1 − 2ν)σ/E (Martin & Chandler 1994). 2D: (1 − ν)σ/E, the plane-stress form of
    /// the notes (§6, ε_v,el = (1 − ν)(σ_a + σ_r)/E with σ_r constant). With E = dσ/dε_a and
    /// ν = −dε_r/dε_a fitted from the test itself (see [`crate::elastic::least_squares_modulus`]
    /// and [`crate::elastic::least_squares_poisson`]) this form is exact for plane strain
    /// too: those fits return the apparent in-plane constants E' = E/(1 − ν²) and
    /// ν' = ν/(1 − ν), and (1 − ν')/E' = (1 + ν)(1 − 2ν)/E is the plane-strain areal
    /// compliance. Material constants of a 3D rock must be converted that way before being
    /// passed for plane-strain 2D data.
    pub fn elastic_volumetric(self, stress: f64, e: f64, nu: f64) -> f64 {
        match self {
            Dim::Two => (1.0 - nu) * stress / e,
            Dim::Three => (1.0 - 2.0 * nu) * stress / e,
        }
    }
}

/// Volumetric strain series ([`Dim::volumetric`]) over the common length of the inputs.
pub fn volumetric_strain(eps_a: &[f64], eps_r: &[f64], dim: Dim) -> Vec<f64> {
    eps_a.iter().zip(eps_r).map(|(&a, &r)| dim.volumetric(a, r)).collect()
}

/// The answer of a threshold method: the value, or why the method cannot give one.
///
/// Not a `Result`: "no volumetric strain reversal before the peak" is a finding about the
/// specimen (a well-bonded flat-joint material reverses only at the peak), not a failure of
/// the analysis, and it belongs in the side-by-side report with the thresholds that were
/// found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Outcome<T> {
    /// The method found its threshold.
    Found(T),
    /// The method cannot give a threshold on these data, and says why.
    NotFound {
        /// Human-readable reason, e.g. "no volumetric strain reversal before the peak".
        why: String,
    },
}

impl<T> Outcome<T> {
    fn not_found(why: impl Into<String>) -> Self {
        Outcome::NotFound { why: why.into() }
    }

    /// The threshold, if found.
    pub fn found(&self) -> Option<&T> {
        match self {
            Outcome::Found(t) => Some(t),
            Outcome::NotFound { .. } => None,
        }
    }

    /// The reason nothing was found, if nothing was.
    pub fn why(&self) -> Option<&str> {
        match self {
            Outcome::Found(_) => None,
            Outcome::NotFound { why } => Some(why),
        }
    }

    /// Converts into an `Option`, dropping the reason.
    pub fn into_found(self) -> Option<T> {
        match self {
            Outcome::Found(t) => Some(t),
            Outcome::NotFound { .. } => None,
        }
    }
}

/// A threshold read from a test series, as the domain asks it to be reported: a stress and
/// a percentage of the peak strength, plus where it sits in the series.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Threshold {
    /// Stress at the threshold, in the units (and axial/deviator choice) of the input.
    pub stress: f64,
    /// 100 × stress / peak stress of the same series.
    pub percent_of_peak: f64,
    /// Index of the threshold point in the input series.
    pub index: usize,
    /// Value at that point of the strain series the method examined: ε_v for the
    /// volumetric reversal and the crack volumetric strain (the total, not the crack part),
    /// ε_r for the lateral strain response, the given strain for the moving point
    /// regression.
    pub strain: f64,
}

/// CI from the crack volumetric strain, with the curve and the numbers that produced it so
/// that the pick can be plotted and checked.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrackVolumetric {
    /// Crack initiation: the start of the sustained dilatant departure of ε_v,crack from
    /// its plateau.
    pub ci: Threshold,
    /// ε_v,crack = ε_v − ε_v,el for the points 0..=peak.
    pub curve: Vec<f64>,
    /// Plateau level: the median of ε_v,crack over [`REFERENCE_BAND`].
    pub plateau: f64,
    /// Departure tolerance used (strain): the largest of [`CRACK_VOLUMETRIC_REL_TOL`] ×
    /// range, [`NOISE_FACTOR`] × the robust scatter over the band, and a round-off floor.
    pub tolerance: f64,
}

/// Moving point regression of one strain series against stress (Eberhardt et al. 1998).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MovingPoint {
    /// Number of consecutive points in each least-squares window (the result depends on
    /// it, so it is always reported; §6.4 asks for a sensitivity sweep).
    pub window: usize,
    /// Index of the centre point (start + window/2) of each window with a defined slope.
    pub centres: Vec<usize>,
    /// Least-squares slope dε/dσ of each window, aligned with `centres`.
    pub slopes: Vec<f64>,
    /// Initial (linear range) slope: the median of the slopes whose centre lies in
    /// [`REFERENCE_BAND`].
    pub reference_slope: f64,
    /// Departure tolerance on the slope: the largest of [`MOVING_POINT_REL_TOL`] ×
    /// |reference slope|, [`NOISE_FACTOR`] × the robust scatter over the band, and a
    /// round-off floor.
    pub tolerance: f64,
    /// First window of the final run whose slope differs from the reference by more than
    /// the tolerance: CI when the strain is lateral.
    pub departure: Outcome<Threshold>,
    /// First window of the final run whose slope has lost the sign of the reference slope:
    /// CD when the strain is volumetric (dε_v/dσ = 0, compaction turning into dilation).
    pub sign_change: Outcome<Threshold>,
}

/// CI and CD by moving point regression of the lateral and the volumetric strain.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MovingPointThresholds {
    /// Window size used for both series.
    pub window: usize,
    /// CI: the lateral-strain slope leaves its initial value.
    pub ci: Outcome<Threshold>,
    /// CD: the volumetric-strain slope changes sign.
    pub cd: Outcome<Threshold>,
}

/// Index of the peak, after checking that the pre-peak branch has at least `min_points`
/// points, a positive peak and finite values in every series.
fn pre_peak(stress: &[f64], series: &[&[f64]], min_points: usize) -> Result<usize, String> {
    let n = series.iter().fold(stress.len(), |n, s| n.min(s.len()));
    if n == 0 {
        return Err("no data".into());
    }
    let Some(p) = peak_index(&stress[..n]) else { return Err("no finite stress".into()) };
    if stress[p] <= 0.0 {
        return Err(format!("the peak stress {} is not positive (compression is positive)", stress[p]));
    }
    if p + 1 < min_points {
        return Err(format!("fewer than {min_points} points up to the peak ({} points)", p + 1));
    }
    for s in std::iter::once(stress).chain(series.iter().copied()) {
        if let Some(i) = (0..=p).find(|&i| !s[i].is_finite()) {
            return Err(format!("non-finite value at index {i} before the peak"));
        }
    }
    Ok(p)
}

fn threshold(stress: &[f64], strain: &[f64], i: usize, peak: f64) -> Threshold {
    Threshold { stress: stress[i], percent_of_peak: 100.0 * stress[i] / peak, index: i, strain: strain[i] }
}

/// Median and robust standard deviation (1.4826 × median absolute deviation) of `v`,
/// which must not be empty.
fn median_and_scatter(v: &[f64]) -> (f64, f64) {
    let mut w = v.to_vec();
    let med = median(&mut w);
    let mut dev: Vec<f64> = v.iter().map(|x| (x - med).abs()).collect();
    (med, 1.4826 * median(&mut dev))
}

/// Start of the final run of `true` that reaches the end of `out`: the first point of a
/// departure that is sustained up to the peak. `None` if the last element is `false`.
fn final_run_start(out: &[bool]) -> Option<usize> {
    if !*out.last()? {
        return None;
    }
    Some(out.iter().rposition(|&o| !o).map_or(0, |i| i + 1))
}

/// Round-off floor for a tolerance on values of magnitude up to `scale`: below it a
/// "departure" is arithmetic noise of exactly linear data, not a signal.
fn round_off(scale: f64) -> f64 {
    1e-9 * scale
}

fn band_label() -> String {
    format!("{:.0}–{:.0} % of the peak", 100.0 * REFERENCE_BAND.0, 100.0 * REFERENCE_BAND.1)
}

/// CD as the stress at the maximum of ε_v before the peak: where compaction turns into
/// dilation, dε_v/dσ = 0 (notes §6.2; the CD of Martin & Chandler 1994 and of the 2D
/// flat-joint Rewan sandstone model, CD/UCS = 0.83).
///
/// The arg-max is taken on the data as given; noisy laboratory records should be smoothed
/// first (moving average or local regression, §6.2), or read with
/// [`moving_point_thresholds`], whose window is the smoothing. `NotFound` when the maximum
/// is at the peak (the reversal, if any, comes with failure — typical of a fully bonded
/// flat-joint material) or at the first point (no compaction branch).
pub fn volumetric_reversal(stress: &[f64], eps_v: &[f64]) -> Outcome<Threshold> {
    let p = match pre_peak(stress, &[eps_v], 3) {
        Ok(p) => p,
        Err(why) => return Outcome::not_found(why),
    };
    let m = (0..=p).fold(0, |m, i| if eps_v[i] > eps_v[m] { i } else { m });
    if m == p {
        Outcome::not_found("no volumetric strain reversal before the peak: ε_v is largest at the peak")
    } else if m == 0 {
        Outcome::not_found("ε_v is largest at the first point: the specimen dilates from the start")
    } else {
        Outcome::Found(threshold(stress, eps_v, m, stress[p]))
    }
}

/// ε_v,crack = ε_v − ε_v,el for every point of the common length of the inputs
/// (Martin & Chandler 1994), with ε_v from [`Dim::volumetric`] and ε_v,el from
/// [`Dim::elastic_volumetric`].
///
/// Separate from [`crack_volumetric_strain`] so the curve can be plotted even when no CI is
/// found; the strains and the stress must start from the same reference state (a constant
/// offset only shifts the plateau, which is measured, not assumed to be zero).
pub fn crack_volumetric_curve(
    stress: &[f64],
    eps_a: &[f64],
    eps_r: &[f64],
    dim: Dim,
    e: f64,
    nu: f64,
) -> Vec<f64> {
    stress
        .iter()
        .zip(eps_a.iter().zip(eps_r))
        .map(|(&s, (&a, &r))| dim.volumetric(a, r) - dim.elastic_volumetric(s, e, nu))
        .collect()
}

/// CI from the crack volumetric strain (Martin & Chandler 1994; notes §6.1): the end of the
/// flat part of ε_v,crack, the strain the elastic constants do not explain.
///
/// After crack closure ε_v,crack is flat; once cracks open it falls (compression positive:
/// crack volume is dilation). The rule:
/// 1. plateau L = median of ε_v,crack over the pre-peak points in [`REFERENCE_BAND`]
///    (at least [`MIN_REFERENCE_POINTS`]);
/// 2. tolerance τ = max([`CRACK_VOLUMETRIC_REL_TOL`] × (max − min of ε_v,crack before the
///    peak), [`NOISE_FACTOR`] × robust scatter in the band, 10⁻⁹ × max |ε_v|);
/// 3. a point departs when L − ε_v,crack > τ (dilatant side only: closure at the start
///    lies below the plateau too, but the curve climbs back into the tolerance);
/// 4. CI = the first point of the final run of departing points, i.e. of the departure
///    that is sustained up to the peak.
///
/// The result hinges on E and ν (`e`, `nu`): fit them over the linear range with
/// [`crate::elastic::least_squares_modulus`] and [`crate::elastic::least_squares_poisson`]
/// (notes: 10–50 % of the peak, or the window of the segmented regression, §6.6).
pub fn crack_volumetric_strain(
    stress: &[f64],
    eps_a: &[f64],
    eps_r: &[f64],
    dim: Dim,
    e: f64,
    nu: f64,
) -> Outcome<CrackVolumetric> {
    if !(e.is_finite() && e > 0.0 && nu.is_finite()) {
        return Outcome::not_found(format!("E = {e} must be positive and ν = {nu} finite"));
    }
    let p = match pre_peak(stress, &[eps_a, eps_r], MIN_REFERENCE_POINTS) {
        Ok(p) => p,
        Err(why) => return Outcome::not_found(why),
    };
    let peak = stress[p];
    let curve = crack_volumetric_curve(&stress[..=p], &eps_a[..=p], &eps_r[..=p], dim, e, nu);
    let eps_v = volumetric_strain(&eps_a[..=p], &eps_r[..=p], dim);
    let (lo, hi) = (REFERENCE_BAND.0 * peak, REFERENCE_BAND.1 * peak);
    let band: Vec<f64> = (0..=p).filter(|&i| stress[i] >= lo && stress[i] <= hi).map(|i| curve[i]).collect();
    if band.len() < MIN_REFERENCE_POINTS {
        return Outcome::not_found(format!(
            "fewer than {MIN_REFERENCE_POINTS} points in the linear range ({}): {} points",
            band_label(),
            band.len()
        ));
    }
    let (plateau, scatter) = median_and_scatter(&band);
    let range = curve.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - curve.iter().copied().fold(f64::INFINITY, f64::min);
    let scale = eps_v.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let tolerance = (CRACK_VOLUMETRIC_REL_TOL * range).max(NOISE_FACTOR * scatter).max(round_off(scale));
    let out: Vec<bool> = curve.iter().map(|&c| plateau - c > tolerance).collect();
    if out.iter().all(|&o| o) {
        return Outcome::not_found("ε_v,crack has no plateau: every point lies below the band median");
    }
    match final_run_start(&out) {
        Some(i) => Outcome::Found(CrackVolumetric {
            ci: threshold(stress, &eps_v, i, peak),
            curve,
            plateau,
            tolerance,
        }),
        None => Outcome::not_found(format!(
            "ε_v,crack does not fall below its plateau by more than {tolerance:.3e} up to the peak \
             (no crack-induced dilation)"
        )),
    }
}

/// CI by the lateral strain response (Nicksiar & Martin 2012; notes §6.3), with the
/// reference chord from the first point to the peak.
///
/// Uses the lateral strain alone, so it needs no E or ν and no choice of linear range —
/// the reason its authors proposed it for the ISRM suggested methods. Where a CD is known
/// the chord may end there instead: [`lateral_strain_response_to`].
pub fn lateral_strain_response(stress: &[f64], eps_r: &[f64]) -> Outcome<Threshold> {
    match pre_peak(stress, &[eps_r], 3) {
        Ok(p) => lateral_strain_response_to(stress, eps_r, p),
        Err(why) => Outcome::not_found(why),
    }
}

/// Lateral strain response with the reference chord from the first point to the point
/// `end` (the peak, or CD as Nicksiar & Martin prefer when it is available): CI is the
/// stress of the largest Δε_r = |ε_r − ε_r,chord| over 0..=end.
///
/// The maximum is where the curve's tangent is parallel to the chord. That is CI exactly
/// when the crack-induced lateral strain starts with a kink (a slope jump); when it starts
/// smoothly, like c·(σ − σ_ci)², the maximum lies later, at
/// σ_ci + (σ_end − σ_ci)²/(2σ_end) for a chord from σ = 0 — a bias of the method, not of
/// this implementation. `NotFound` when `end` is past the peak or too close to the start,
/// or when the curve does not leave the chord (linear lateral strain).
pub fn lateral_strain_response_to(stress: &[f64], eps_r: &[f64], end: usize) -> Outcome<Threshold> {
    let p = match pre_peak(stress, &[eps_r], 3) {
        Ok(p) => p,
        Err(why) => return Outcome::not_found(why),
    };
    if end > p || end < 2 {
        return Outcome::not_found(format!(
            "the chord end {end} must lie between index 2 and the peak ({p})"
        ));
    }
    let (s0, e0) = (stress[0], eps_r[0]);
    let ds = stress[end] - s0;
    if ds <= 0.0 {
        return Outcome::not_found("the stress at the chord end is not above the first stress");
    }
    let k = (eps_r[end] - e0) / ds;
    let diff = |i: usize| (eps_r[i] - (e0 + k * (stress[i] - s0))).abs();
    let m = (0..=end).fold(0, |m, i| if diff(i) > diff(m) { i } else { m });
    let scale = (0..=end).fold(0.0_f64, |a, i| a.max(eps_r[i].abs()));
    if diff(m) <= round_off(scale) {
        return Outcome::not_found("the lateral strain is linear in stress: it never leaves the chord");
    }
    Outcome::Found(threshold(stress, eps_r, m, stress[p]))
}

/// Moving point regression (Eberhardt et al. 1998; notes §6.4): the least-squares slope
/// dε/dσ of `strain` against `stress` over every run of `window` consecutive pre-peak
/// points, with the two events the method reads from it.
///
/// Strain against stress (a compliance), not the reverse: the volumetric slope passes
/// through zero at CD, where a stiffness would be infinite. The initial value is the median
/// slope over [`REFERENCE_BAND`] (robust to crack closure below and to CI inside the band);
/// `departure` and `sign_change` are the starts of the final runs of windows that leave
/// it by more than the tolerance, or lose its sign, so a threshold is a *sustained* change.
/// A window's slope is attributed to its centre point, so a window of k points blurs a
/// threshold over about ±k/2 points; sweep `window` to see how much that matters.
///
/// Outer `NotFound` only when the regression itself cannot be done (window under 2 points,
/// too few points, too few windows in the band).
pub fn moving_point_regression(stress: &[f64], strain: &[f64], window: usize) -> Outcome<MovingPoint> {
    if window < 2 {
        return Outcome::not_found(format!("the window must hold at least 2 points, not {window}"));
    }
    let p = match pre_peak(stress, &[strain], window) {
        Ok(p) => p,
        Err(why) => return Outcome::not_found(why),
    };
    let peak = stress[p];
    let (mut centres, mut slopes) = (Vec::new(), Vec::new());
    for start in 0..=p + 1 - window {
        let r = start..start + window;
        if let Some(s) = slope(&stress[r.clone()], &strain[r]) {
            centres.push(start + window / 2);
            slopes.push(s);
        }
    }
    let (lo, hi) = (REFERENCE_BAND.0 * peak, REFERENCE_BAND.1 * peak);
    let band: Vec<f64> = centres
        .iter()
        .zip(&slopes)
        .filter(|&(&c, _)| stress[c] >= lo && stress[c] <= hi)
        .map(|(_, &s)| s)
        .collect();
    if band.len() < MIN_REFERENCE_POINTS {
        return Outcome::not_found(format!(
            "fewer than {MIN_REFERENCE_POINTS} windows of {window} points centred in the linear range ({}): {}",
            band_label(),
            band.len()
        ));
    }
    let (reference_slope, scatter) = median_and_scatter(&band);
    let scale = slopes.iter().fold(0.0_f64, |m, s| m.max(s.abs()));
    let tolerance =
        (MOVING_POINT_REL_TOL * reference_slope.abs()).max(NOISE_FACTOR * scatter).max(round_off(scale));
    let last = format!("{:.1} % of the peak", 100.0 * stress[*centres.last().unwrap_or(&0)] / peak);
    let at = |k: usize| threshold(stress, strain, centres[k], peak);

    let out: Vec<bool> = slopes.iter().map(|s| (s - reference_slope).abs() > tolerance).collect();
    let departure = match final_run_start(&out) {
        Some(k) => Outcome::Found(at(k)),
        None => Outcome::not_found(format!(
            "the slope stays within {tolerance:.3e} of its initial value {reference_slope:.3e} up to the last \
             window (centred at {last})"
        )),
    };
    let sign = reference_slope.signum();
    let sign_change = if reference_slope == 0.0 {
        Outcome::not_found("the initial slope is zero, so it has no sign to lose")
    } else {
        let out: Vec<bool> = slopes.iter().map(|&s| s * sign <= 0.0).collect();
        match final_run_start(&out) {
            Some(k) => Outcome::Found(at(k)),
            None => Outcome::not_found(format!(
                "the slope keeps the sign of its initial value up to the last window (centred at {last}): no \
                 reversal before the peak"
            )),
        }
    };
    Outcome::Found(MovingPoint {
        window,
        centres,
        slopes,
        reference_slope,
        tolerance,
        departure,
        sign_change,
    })
}

/// CI and CD of one test by moving point regression with one window: CI where the
/// lateral-strain slope leaves its initial value, CD where the volumetric-strain slope
/// changes sign (Eberhardt et al. 1998). If the regression cannot be done, both carry the
/// reason.
pub fn moving_point_thresholds(
    stress: &[f64],
    eps_r: &[f64],
    eps_v: &[f64],
    window: usize,
) -> MovingPointThresholds {
    let pick = |strain: &[f64], lateral: bool| match moving_point_regression(stress, strain, window) {
        Outcome::Found(m) => {
            if lateral {
                m.departure
            } else {
                m.sign_change
            }
        }
        Outcome::NotFound { why } => Outcome::NotFound { why },
    };
    MovingPointThresholds { window, ci: pick(eps_r, true), cd: pick(eps_v, false) }
}
