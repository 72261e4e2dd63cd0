//! The global search on analytic stand-ins whose optimum is known: it finds the global
//! optimum of a response with several local minima, where Nelder-Mead from the start stops in
//! a local one; a killed global search resumes to the same result without rerunning a test;
//! the Latin hypercube fills every slice of every axis; and the Kriging model reproduces
//! what it was fitted to and predicts between.

use proptest::prelude::*;
use rockdem_lab::calibration::design::{latin_hypercube, min_distance};
use rockdem_lab::calibration::driver::{Budget, Lab, LabFailure, Problem, Search, Varied, calibrate};
use rockdem_lab::calibration::journal::Journal;
use rockdem_lab::calibration::kriging::Kriging;
use rockdem_lab::calibration::parameter::Parameter;
use rockdem_lab::calibration::target::{Property, Target, TestId};
use rockdem_lab::calibration::virtual_lab::TestResult;
use std::cell::Cell;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const MPA: f64 = 1e6;

/// Where the optimum is, in the unit cube of the three varied parameters.
const OPTIMUM: [f64; 3] = [0.8, 0.25, 0.7];

/// A rippled response: each property is 1 at the optimum and rises away from it along a
/// quadratic bowl with a cosine ripple, which puts a local minimum of the objective half a
/// ripple away from the optimum along each axis, between it and the start.
fn property(u: &[f64], k: usize) -> f64 {
    let dx = u[k] - OPTIMUM[k];
    let ripple = 1.0 - (2.0 * PI * 1.6 * dx).cos();
    1.0 + 0.6 * dx * dx + 0.5 * ripple + 0.05 * (u[(k + 1) % 3] - OPTIMUM[(k + 1) % 3])
}

/// The unit-cube coordinates of the parameter values (logarithmic between the bounds).
fn unit(p: &Problem, x: &[f64]) -> Vec<f64> {
    p.varied.iter().zip(x).map(|(v, &x)| (x / v.lower).ln() / (v.upper / v.lower).ln()).collect()
}

struct Rippled {
    problem: Problem,
    calls: Cell<usize>,
    fail_after: Option<usize>,
}

impl Lab for Rippled {
    fn run(&self, x: &[f64], jobs: &[(TestId, u64)]) -> Result<Vec<TestResult>, LabFailure> {
        if self.fail_after.is_some_and(|n| self.calls.get() + jobs.len() > n) {
            return Err(LabFailure::Stopped("killed".into()));
        }
        self.calls.set(self.calls.get() + jobs.len());
        let u = unit(&self.problem, x);
        Ok(jobs
            .iter()
            .map(|&(t, _)| {
                let TestId::Compression { sigma3 } = t else { panic!("compression only") };
                let k = (sigma3 / MPA).round() as usize - 1;
                TestResult {
                    peak: MPA * property(&u, k),
                    youngs_modulus: None,
                    poissons_ratio: None,
                    quasi_static: true,
                    wall_clock_s: 0.0,
                }
            })
            .collect())
    }
}

fn problem(search: Search, evaluations: usize) -> Problem {
    let vary = |parameter| Varied { parameter, lower: 1.0, upper: 10.0, start: 1.0 };
    Problem {
        varied: vec![
            vary(Parameter::FlatJointFriction),
            vary(Parameter::FlatJointStiffnessRatio),
            vary(Parameter::LinearFriction),
        ],
        targets: (1..=3)
            .map(|k| Target {
                name: "peak".into(),
                property: Property::Peak { sigma3: k as f64 * MPA },
                value: MPA,
                weight: 1.0,
            })
            .collect(),
        envelope_sigma3: Vec::new(),
        seeds: vec![1],
        budget: Budget { evaluations, wall_clock_s: None },
        stage_iterations: 4,
        stage_tolerance: 0.01,
        search,
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("calibration_search").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir.join("journal.jsonl")
}

fn run(search: Search, evaluations: usize, name: &str) -> (Vec<f64>, f64) {
    let p = problem(search, evaluations);
    let lab = Rippled { problem: p.clone(), calls: Cell::new(0), fail_after: None };
    let mut journal = Journal::create(&scratch(name));
    let result = calibrate(&p, &lab, &mut journal, &mut |_| {}).unwrap();
    (unit(&p, &result.best.x), result.best.objective)
}

const GLOBAL: Search = Search::Global { design: 10, polish: 0.3, seed: 1 };

#[test]
fn the_global_search_finds_the_optimum_that_nelder_mead_from_the_start_misses() {
    let (local, local_objective) = run(Search::Staged, 60, "local");
    assert!(
        local_objective > 1e-3,
        "the stand-in should trap Nelder-Mead from the start, but it reached {local:?} ({local_objective:e})"
    );
    let (global, global_objective) = run(GLOBAL, 60, "global");
    for (k, (got, want)) in global.iter().zip(OPTIMUM).enumerate() {
        assert!((got - want).abs() < 0.02, "parameter {k}: {got} against the optimum {want} ({global:?})");
    }
    assert!(global_objective < 1e-4, "objective {global_objective:e} at {global:?}");
}

#[test]
fn a_killed_global_search_resumes_to_the_same_result_without_rerunning_tests() {
    let p = problem(GLOBAL, 30);
    let lab = |fail_after| Rippled { problem: p.clone(), calls: Cell::new(0), fail_after };
    let whole = lab(None);
    let uninterrupted = calibrate(&p, &whole, &mut Journal::create(&scratch("whole")), &mut |_| {}).unwrap();
    // Killed in the design, then among the proposals.
    for kill_at in [12, 45] {
        let path = scratch(&format!("killed-{kill_at}"));
        let killed = lab(Some(kill_at));
        assert!(calibrate(&p, &killed, &mut Journal::create(&path), &mut |_| {}).is_err());
        let resumed_lab = lab(None);
        let resumed = calibrate(&p, &resumed_lab, &mut Journal::open(&path).unwrap(), &mut |_| {}).unwrap();
        assert_eq!(resumed.best.x, uninterrupted.best.x, "killed at {kill_at}");
        assert_eq!(resumed.best.objective.to_bits(), uninterrupted.best.objective.to_bits());
        assert_eq!(resumed.history.len(), uninterrupted.history.len());
        // No completed test ran twice.
        assert_eq!(killed.calls.get() + resumed_lab.calls.get(), whole.calls.get(), "killed at {kill_at}");
    }
}

proptest! {
    /// Every one of the n equal slices of every axis holds exactly one point, and the design
    /// does not depend on anything but its seed.
    #[test]
    fn a_latin_hypercube_fills_every_slice_of_every_axis(n in 1usize..40, d in 1usize..8, seed in 0u64..1000) {
        let design = latin_hypercube(n, d, seed);
        prop_assert_eq!(design.len(), n);
        for axis in 0..d {
            let mut slices: Vec<usize> = design.iter().map(|p| (p[axis] * n as f64).floor() as usize).collect();
            slices.sort_unstable();
            prop_assert_eq!(slices, (0..n).collect::<Vec<_>>());
        }
        prop_assert_eq!(design, latin_hypercube(n, d, seed));
    }
}

#[test]
fn the_maximin_design_is_better_spread_than_a_typical_hypercube() {
    // In 2D, 10 points: a random hypercube's closest pair is typically ~0.05 apart.
    let design = latin_hypercube(10, 2, 7);
    assert!(min_distance(&design) > 0.12, "{}", min_distance(&design));
}

#[test]
fn kriging_reproduces_its_points_and_predicts_a_smooth_function_between_them() {
    let f = |u: &[f64]| (3.0 * u[0]).sin() + u[1] * u[1];
    let points = latin_hypercube(30, 2, 3);
    let y: Vec<f64> = points.iter().map(|u| f(u)).collect();
    let model = Kriging::fit(&points, &y).unwrap();
    for (u, v) in points.iter().zip(&y) {
        let p = model.predict(u);
        assert!((p.mean - v).abs() < 1e-2, "at {u:?}: {} against {v}", p.mean);
        assert!(p.sd < 0.05, "at a fitted point the error is small: {}", p.sd);
    }
    for u in latin_hypercube(50, 2, 99) {
        let p = model.predict(&u);
        assert!((p.mean - f(&u)).abs() < 0.05, "at {u:?}: {} against {}", p.mean, f(&u));
    }
    let far = model.predict(&[3.0, 3.0]);
    assert!(far.sd > 0.1, "far from the data the model is uncertain: {}", far.sd);
}

/// A biaxial series that follows intact Hoek-Brown exactly, with σci and mi the two varied
/// parameters (in MPa and as a number).
struct HoekBrownSeries;

impl Lab for HoekBrownSeries {
    fn run(&self, x: &[f64], jobs: &[(TestId, u64)]) -> Result<Vec<TestResult>, LabFailure> {
        let hb = rockdem_analysis::envelope::HoekBrown::new(x[0], x[1]);
        Ok(jobs
            .iter()
            .map(|&(t, _)| {
                let TestId::Compression { sigma3 } = t else { panic!("compression only") };
                TestResult {
                    peak: hb.sigma1(sigma3),
                    youngs_modulus: None,
                    poissons_ratio: None,
                    quasi_static: true,
                    wall_clock_s: 0.0,
                }
            })
            .collect())
    }
}

#[test]
fn the_table_4_objective_of_an_exact_hoek_brown_series_is_zero_at_the_truth() {
    use rockdem_analysis::envelope::{HoekBrown, default_sigma3_max, equivalent_mohr_coulomb};
    let (sigma_ci, mi) = (14.23 * MPA, 9.83);
    let truth = HoekBrown::new(sigma_ci, mi);
    let eq = equivalent_mohr_coulomb(&truth, default_sigma3_max(&truth));
    let target = |property, value| Target { name: "t".into(), property, value, weight: 1.0 };
    let targets = vec![
        target(Property::Ucs, sigma_ci),
        target(Property::SigmaCi, sigma_ci),
        target(Property::Mi, mi),
        target(Property::EquivalentCohesion, eq.cohesion),
        target(Property::EquivalentFrictionAngle, eq.phi),
    ];
    let run_at = |start: [f64; 2]| {
        let p = Problem {
            varied: vec![
                Varied {
                    parameter: Parameter::Cohesion,
                    lower: 5.0 * MPA,
                    upper: 30.0 * MPA,
                    start: start[0],
                },
                Varied { parameter: Parameter::FlatJointFriction, lower: 2.0, upper: 30.0, start: start[1] },
            ],
            targets: targets.clone(),
            envelope_sigma3: [0.0, 0.5, 1.0, 2.0, 4.0].iter().map(|s| s * MPA).collect(),
            seeds: vec![1],
            budget: Budget { evaluations: 1, wall_clock_s: None },
            stage_iterations: 1,
            stage_tolerance: 0.01,
            search: Search::Global { design: 1, polish: 0.0, seed: 1 },
        };
        let mut journal = Journal::create(&scratch(&format!("table4-{}", start[1])));
        calibrate(&p, &HoekBrownSeries, &mut journal, &mut |_| {}).unwrap().best
    };
    let at_truth = run_at([sigma_ci, mi]);
    assert!(at_truth.objective < 1e-16, "{at_truth:?}");
    let off = run_at([sigma_ci, 1.2 * mi]);
    assert!(off.objective > 1e-4, "a series with a larger mi is not a match: {off:?}");
}
