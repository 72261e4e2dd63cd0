//! Strength envelopes: exact data give back the parameters they were made from, noisy
//! Hoek-Brown data land within their statistical error, the equivalent Mohr-Coulomb is the
//! closed form of Hoek, Carranza-Torres & Corkum (2002), and bad input is refused with the
//! point it is about.

use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use rand_distr::{Distribution, Normal};
use rockdem_analysis::envelope::{
    EnvelopeError, HoekBrown, equivalent_mohr_coulomb, hoek_brown, local_mi, mohr_coulomb,
};

const MPA: f64 = 1e6;

fn rel(a: f64, b: f64) -> f64 {
    if a == b { 0.0 } else { (a - b).abs() / a.abs().max(b.abs()) }
}

fn assert_rel(got: f64, want: f64, tol: f64, what: &str) {
    assert!(rel(got, want) <= tol, "{what}: got {got}, want {want} (relative error {:e})", rel(got, want));
}

/// σ1 of intact Hoek-Brown, written out as in the brief.
fn hb(sigma_ci: f64, mi: f64, s3: f64) -> f64 {
    s3 + sigma_ci * (mi * s3 / sigma_ci + 1.0).sqrt()
}

#[test]
fn exact_mohr_coulomb_data_give_back_c_and_phi() {
    for (c, phi_deg) in [(5.0 * MPA, 35.0), (0.8 * MPA, 22.5), (30.0 * MPA, 55.0)] {
        let phi = f64::to_radians(phi_deg);
        let k = (1.0 + phi.sin()) / (1.0 - phi.sin());
        let ucs = 2.0 * c * phi.cos() / (1.0 - phi.sin());
        let s3: Vec<f64> = [0.0, 2.0, 5.0, 10.0, 20.0].iter().map(|v| v * MPA).collect();
        let s1: Vec<f64> = s3.iter().map(|x| ucs + k * x).collect();
        let mc = mohr_coulomb(&s3, &s1).unwrap();
        assert_eq!(mc.points, 5);
        assert_rel(mc.cohesion, c, 1e-12, "c");
        assert_rel(mc.phi, phi, 1e-12, "phi");
        assert_rel(mc.ucs, ucs, 1e-12, "sigma_c");
        assert_rel(mc.slope, k, 1e-12, "k");
        assert!((1.0 - mc.r_squared).abs() <= 1e-12, "R² = {}", mc.r_squared);
        // Uniaxial tension (σ1 = 0 on the line) and the apex c·cot φ (σ1 = σ3).
        assert_rel(mc.tensile_strength, 2.0 * c * phi.cos() / (1.0 + phi.sin()), 1e-12, "σt");
        assert_rel(mc.tensile_apex, c / phi.tan(), 1e-12, "c cot φ");
        assert_rel(mc.sigma1(-mc.tensile_apex), -mc.tensile_apex, 1e-12, "apex lies on σ1 = σ3");
        assert!(mc.sigma1(-mc.tensile_strength).abs() <= 1e-12 * ucs);
    }
}

#[test]
fn two_points_are_enough_for_mohr_coulomb_and_an_imperfect_fit_has_r2_below_one() {
    let mc = mohr_coulomb(&[0.0, 10.0], &[50.0, 90.0]).unwrap();
    assert_rel(mc.slope, 4.0, 1e-15, "k");
    assert_rel(mc.phi.sin(), 3.0 / 5.0, 1e-15, "sin φ");
    let mc = mohr_coulomb(&[0.0, 5.0, 10.0], &[50.0, 75.0, 90.0]).unwrap();
    assert!(mc.r_squared < 1.0 && mc.r_squared > 0.9, "{}", mc.r_squared);
}

#[test]
fn noise_free_hoek_brown_data_give_back_sigma_ci_and_mi() {
    for (sigma_ci, mi) in [(80.0 * MPA, 15.0), (12.0 * MPA, 7.0), (220.0 * MPA, 28.0), (40.0 * MPA, 1.5)] {
        let s3: Vec<f64> = (0..9).map(|i| i as f64 * sigma_ci / 32.0).collect();
        let s1: Vec<f64> = s3.iter().map(|&x| hb(sigma_ci, mi, x)).collect();
        let fit = hoek_brown(&s3, &s1).unwrap();
        assert_rel(fit.sigma_ci, sigma_ci, 1e-6, "σci");
        assert_rel(fit.mi, mi, 1e-6, "mi");
        assert!(fit.r_squared > 1.0 - 1e-12, "R² = {}", fit.r_squared);
        assert!(fit.rms_residual <= 1e-9 * sigma_ci);
        // σ1 = 0 at σ3 = −σt and σ1 = σ3 at the apex.
        assert_rel(fit.tensile_strength, sigma_ci * ((mi * mi + 4.0).sqrt() - mi) / 2.0, 1e-6, "σt");
        assert!(fit.sigma1(-fit.tensile_strength).abs() <= 1e-9 * sigma_ci);
        assert_rel(fit.tensile_apex, sigma_ci / mi, 1e-6, "apex");
    }
}

#[test]
fn the_fit_does_not_depend_on_the_stress_unit() {
    let s3 = [0.0, 1.0, 2.5, 4.0, 7.0];
    let s1 = [21.0, 30.5, 37.0, 45.2, 55.0];
    let in_mpa = hoek_brown(&s3, &s1).unwrap();
    let in_pa = hoek_brown(&s3.map(|v| v * MPA), &s1.map(|v| v * MPA)).unwrap();
    assert_rel(in_pa.sigma_ci, in_mpa.sigma_ci * MPA, 1e-9, "σci");
    assert_rel(in_pa.mi, in_mpa.mi, 1e-9, "mi");
    assert_rel(in_pa.r_squared, in_mpa.r_squared, 1e-9, "R²");
}

/// The start of the fit, Hoek's linearisation (σ1 − σ3)² = σci² + mi·σci·σ3, for comparison.
fn linearised(s3: &[f64], s1: &[f64]) -> (f64, f64) {
    let n = s3.len() as f64;
    let y: Vec<f64> = s3.iter().zip(s1).map(|(a, b)| (b - a) * (b - a)).collect();
    let (mx, my) = (s3.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = s3.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = s3.iter().map(|a| (a - mx) * (a - mx)).sum();
    let slope = sxy / sxx;
    let sigma_ci = (my - slope * mx).sqrt();
    (sigma_ci, slope / sigma_ci)
}

fn sse(sigma_ci: f64, mi: f64, s3: &[f64], s1: &[f64]) -> f64 {
    s3.iter().zip(s1).map(|(&x, &y)| (y - hb(sigma_ci, mi, x)).powi(2)).sum()
}

/// Noisy data: σci = 100 MPa, mi = 10, 26 confinements 0..25 MPa, Gaussian noise of
/// sd = 1 MPa on σ1 (about 1 % of it). The tolerance is statistical: for least squares with
/// Gaussian noise the estimates are (to first order) normal about the truth with covariance
/// sd²·(JᵀJ)⁻¹, J the Jacobian at the true parameters (computed here independently of the
/// library). 4 standard errors leave a chance of 6e-5 per parameter and seed to fail with a
/// correct fit; the seeds are fixed, so the test is deterministic.
#[test]
fn noisy_hoek_brown_data_land_within_four_standard_errors() {
    let (sigma_ci, mi, sd) = (100.0 * MPA, 10.0, 1.0 * MPA);
    let s3: Vec<f64> = (0..26).map(|i| i as f64 * MPA).collect();
    let (mut a, mut b, mut d) = (0.0, 0.0, 0.0);
    for &x in &s3 {
        let g = (sigma_ci * sigma_ci + mi * sigma_ci * x).sqrt();
        let (j0, j1) = ((2.0 * sigma_ci + mi * x) / (2.0 * g), sigma_ci * x / (2.0 * g));
        a += j0 * j0;
        b += j0 * j1;
        d += j1 * j1;
    }
    let det = a * d - b * b;
    let (se_ci, se_mi) = ((sd * sd * d / det).sqrt(), (sd * sd * a / det).sqrt());
    // About 0.46 MPa and 0.11 for this design (0.5 % and 1 %): the test does check something.
    assert!(se_ci < 0.02 * sigma_ci && se_mi < 0.05 * mi, "{se_ci} {se_mi}");
    let noise = Normal::new(0.0, sd).unwrap();
    for seed in 0..20 {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let s1: Vec<f64> = s3.iter().map(|&x| hb(sigma_ci, mi, x) + noise.sample(&mut rng)).collect();
        let fit = hoek_brown(&s3, &s1).unwrap();
        assert!((fit.sigma_ci - sigma_ci).abs() <= 4.0 * se_ci, "seed {seed}: σci {}", fit.sigma_ci);
        assert!((fit.mi - mi).abs() <= 4.0 * se_mi, "seed {seed}: mi {}", fit.mi);
        assert!(fit.r_squared > 0.99 && fit.r_squared < 1.0, "seed {seed}: R² {}", fit.r_squared);
        // The reported errors estimate the same thing from the residuals (24 degrees of
        // freedom: the estimate of sd is within ±50 % with overwhelming probability).
        assert!(fit.sigma_ci_std_error > 0.5 * se_ci && fit.sigma_ci_std_error < 1.5 * se_ci, "seed {seed}");
        assert!(fit.mi_std_error > 0.5 * se_mi && fit.mi_std_error < 1.5 * se_mi, "seed {seed}");
        // Least squares on σ1 beats the linearised start it came from, and is a minimum:
        // nudging either parameter raises the squared residuals.
        let (ci0, mi0) = linearised(&s3, &s1);
        let best = sse(fit.sigma_ci, fit.mi, &s3, &s1);
        assert!(best <= sse(ci0, mi0, &s3, &s1), "seed {seed}");
        for (dc, dm) in [(1e-4, 0.0), (-1e-4, 0.0), (0.0, 1e-4), (0.0, -1e-4)] {
            let nudged = sse(fit.sigma_ci * (1.0 + dc), fit.mi * (1.0 + dm), &s3, &s1);
            assert!(nudged >= best, "seed {seed}: not a minimum");
        }
        assert!(fit.iterations < 50, "seed {seed}: {} iterations", fit.iterations);
    }
}

/// The closed form of Hoek, Carranza-Torres & Corkum (2002) with s = 1 and a = 0.5 worked
/// out by hand: (s + mb·σ3n)^(a−1) = 1/√(1 + mi·σ3n), 6a = 3, 2(1 + a)(2 + a) = 7.5,
/// (1 + a)(2 + a) = 3.75, (1 + 2a)s = 2, 1 − a = 0.5.
fn hcc_by_hand(sigma_ci: f64, mi: f64, sigma3_max: f64) -> (f64, f64) {
    let n = sigma3_max / sigma_ci;
    let root = (1.0 + mi * n).sqrt();
    let t = 3.0 * mi / root;
    let phi = (t / (7.5 + t)).asin();
    let c = sigma_ci * (2.0 + 0.5 * mi * n) / root / (3.75 * (1.0 + t / 3.75).sqrt());
    (phi, c)
}

#[test]
fn the_equivalent_mohr_coulomb_is_the_closed_form() {
    for (sigma_ci, mi) in [(60.0 * MPA, 12.0), (13.0 * MPA, 9.5), (200.0 * MPA, 30.0), (25.0 * MPA, 2.0)] {
        let hb = HoekBrown::new(sigma_ci, mi);
        for sigma3_max in [sigma_ci / 4.0, 0.0, 0.05 * sigma_ci, sigma_ci] {
            let eq = equivalent_mohr_coulomb(&hb, sigma3_max);
            let (phi, c) = hcc_by_hand(sigma_ci, mi, sigma3_max);
            let what = format!("σci {sigma_ci}, mi {mi}, σ3max {sigma3_max}");
            assert_rel(eq.phi, phi, 1e-9, &format!("φ' ({what})"));
            assert_rel(eq.cohesion, c, 1e-9, &format!("c' ({what})"));
            assert_rel(eq.sigma3n, sigma3_max / sigma_ci, 1e-15, "σ3n");
            assert_eq!(eq.sigma3_max, sigma3_max);
            let ucs = 2.0 * c * phi.cos() / (1.0 - phi.sin());
            assert_rel(eq.ucs, ucs, 1e-9, &format!("σc ({what})"));
            assert_rel(eq.slope, (1.0 + phi.sin()) / (1.0 - phi.sin()), 1e-9, "k");
            assert_rel(eq.tensile_strength, ucs / eq.slope, 1e-9, "σt");
            assert_rel(eq.tensile_apex, c / phi.tan(), 1e-9, "apex");
        }
        // A wider range reaches the flatter part of the curve: a smaller φ'.
        let narrow = equivalent_mohr_coulomb(&hb, 0.1 * sigma_ci);
        let wide = equivalent_mohr_coulomb(&hb, 0.5 * sigma_ci);
        assert!(wide.phi < narrow.phi, "σci {sigma_ci}, mi {mi}");
    }
}

/// What the closed form stands for: the continuous least-squares line σ1 = σc + k·σ3 through
/// the Hoek-Brown curve over σt < σ3 < σ3max, σt = −σci/mi (Hoek et al. 2002 fit "over the
/// range σt < σ3 < σ'3max"). Integrated here by the midpoint rule on 200 000 intervals; the
/// square root's kink at the apex limits that to about 1e-7.
#[test]
fn the_equivalent_mohr_coulomb_is_the_least_squares_line_from_the_apex_to_sigma3_max() {
    for (sigma_ci, mi, fraction) in [(1.0, 10.0, 0.25), (50.0, 20.0, 0.1), (13.0, 6.0, 0.5)] {
        let sigma3_max = fraction * sigma_ci;
        let eq = equivalent_mohr_coulomb(&HoekBrown::new(sigma_ci, mi), sigma3_max);
        let lo = -sigma_ci / mi;
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|i| lo + (sigma3_max - lo) * (i as f64 + 0.5) / n as f64).collect();
        let ys: Vec<f64> = xs.iter().map(|&x| hb(sigma_ci, mi, x)).collect();
        let (mx, my) = (xs.iter().sum::<f64>() / n as f64, ys.iter().sum::<f64>() / n as f64);
        let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
        let k = sxy / sxx;
        assert_rel(eq.slope, k, 1e-6, "k");
        assert_rel(eq.ucs, my - k * mx, 1e-6, "σc");
    }
}

#[test]
fn bad_points_are_refused_with_the_point_they_are_about() {
    use EnvelopeError::*;
    let e = mohr_coulomb(&[1.0], &[5.0]).unwrap_err();
    assert_eq!(e, TooFewPoints { criterion: "Mohr-Coulomb", needed: 2, got: 1 });
    let e = hoek_brown(&[0.0, 1.0], &[5.0, 9.0]).unwrap_err();
    assert_eq!(e, TooFewPoints { criterion: "Hoek-Brown", needed: 3, got: 2 });
    assert_eq!(e.to_string(), "Hoek-Brown needs at least 3 points, got 2");
    assert_eq!(mohr_coulomb(&[0.0, 1.0], &[5.0]).unwrap_err(), LengthMismatch { sigma3: 2, sigma1: 1 });

    let e = hoek_brown(&[0.0, 1.0, f64::NAN], &[5.0, 9.0, 12.0]).unwrap_err();
    assert!(matches!(e, NonFinite { index: 2, variable: "sigma3", .. }), "{e:?}");
    let e = mohr_coulomb(&[0.0, 1.0], &[f64::INFINITY, 9.0]).unwrap_err();
    assert!(matches!(e, NonFinite { index: 0, variable: "sigma1", .. }), "{e:?}");
    assert_eq!(e.index(), Some(0));

    let e = hoek_brown(&[0.0, 1.0, -2.0], &[5.0, 9.0, 12.0]).unwrap_err();
    assert_eq!(e, NegativeSigma3 { index: 2, sigma3: -2.0 });
    assert!(e.to_string().starts_with("point 2: sigma3 = -2 is negative"), "{e}");

    let e = mohr_coulomb(&[0.0, 10.0, 5.0], &[20.0, 8.0, 30.0]).unwrap_err();
    assert_eq!(e, Sigma1BelowSigma3 { index: 1, sigma3: 10.0, sigma1: 8.0 });
    assert_eq!(e.to_string(), "point 1: sigma1 = 8 is below sigma3 = 10");

    let e = hoek_brown(&[3.0, 3.0, 3.0], &[20.0, 21.0, 22.0]).unwrap_err();
    assert_eq!(e, NoSpread { sigma3: 3.0 });
    assert_eq!(e.index(), None);

    // Strength falling with confinement: no friction angle, no mi.
    let e = mohr_coulomb(&[0.0, 5.0, 10.0], &[30.0, 25.0, 20.0]).unwrap_err();
    assert!(matches!(e, NotFrictional { parameter: "k", .. }), "{e:?}");
    let e = hoek_brown(&[0.0, 5.0, 10.0], &[30.0, 25.0, 20.0]).unwrap_err();
    assert!(matches!(e, NotFrictional { parameter: "mi", .. }), "{e:?}");
}

proptest::proptest! {
    /// On an exact intact Hoek-Brown series, the local mi at every confinement is the mi the
    /// series was made with; at σ3 = 0 there is none.
    #[test]
    fn local_mi_of_an_exact_hoek_brown_series_is_its_mi(
        sigma_ci in 1.0f64..200.0,
        mi in 2.0f64..35.0,
    ) {
        let s3: Vec<f64> = [0.0, 0.5, 1.0, 2.0, 4.0].iter().map(|v| v * sigma_ci / 10.0).collect();
        let s1: Vec<f64> = s3.iter().map(|&x| hb(sigma_ci, mi, x)).collect();
        let local = local_mi(sigma_ci, &s3, &s1);
        proptest::prop_assert!(local[0].is_none());
        for m in &local[1..] {
            proptest::prop_assert!(rel(m.unwrap(), mi) < 1e-9, "{m:?} against {mi}");
        }
    }
}

#[test]
fn local_mi_falls_on_a_concave_series_and_rises_on_a_convex_one() {
    let s3 = [0.0, 1.0, 2.0, 4.0];
    // Concave: Hoek-Brown with σci 14, mi 10, then each point lowered more the more confined.
    let concave: Vec<f64> = s3.iter().map(|&x| hb(14.0, 10.0, x) - 0.3 * x * x).collect();
    // Convex: a straight line σ1 = 14 + 4.5·σ3 bends up against any Hoek-Brown curve.
    let convex: Vec<f64> = s3.iter().map(|&x| 14.0 + 4.5 * x).collect();
    let falls = local_mi(14.0, &s3, &concave);
    let rises = local_mi(14.0, &s3, &convex);
    for k in 1..3 {
        assert!(falls[k + 1].unwrap() < falls[k].unwrap(), "concave: {falls:?}");
        assert!(rises[k + 1].unwrap() > rises[k].unwrap(), "convex: {rises:?}");
    }
}
