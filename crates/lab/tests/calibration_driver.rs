//! The calibration driver on a cheap analytic stand-in for the virtual tests, whose optimum
//! is known: it converges there, a killed and resumed calibration ends exactly as an
//! uninterrupted one without rerunning a completed test, and a journal of another
//! calibration is refused.

use rockdem_lab::calibration::driver::{
    Budget, CalibrationError, Lab, LabFailure, Problem, Search, Stop, Varied, calibrate,
};
use rockdem_lab::calibration::journal::{Entry, EvaluationRecord, Journal};
use rockdem_lab::calibration::parameter::Parameter;
use rockdem_lab::calibration::target::{Property, Target, TestId};
use rockdem_lab::calibration::virtual_lab::TestResult;
use std::cell::Cell;
use std::path::{Path, PathBuf};

const MPA: f64 = 1e6;
const GPA: f64 = 1e9;

/// Macro-properties as smooth, coupled functions of (E*, κ*, σc, c, φb), with a small
/// seed-dependent scatter, as a bonded-particle material roughly behaves: E ∝ E*, ν rises
/// with κ*, the tensile strength mostly follows σc, the UCS mostly c, and the confined peaks
/// grow with σ3 at a rate set by φb.
struct StandIn {
    calls: Cell<usize>,
    /// After this many test runs, every run fails (a killed calibration).
    fail_after: Option<usize>,
    /// Tests fail (the model cannot be made) where σc is above this.
    untestable_above: f64,
}

impl StandIn {
    fn new(fail_after: Option<usize>) -> Self {
        StandIn { calls: Cell::new(0), fail_after, untestable_above: f64::INFINITY }
    }
}

fn response(x: &[f64], test: TestId, seed: u64) -> TestResult {
    let [e, k, st, c, phi] = x[..] else { panic!("five parameters") };
    let noise = 1.0 + 0.004 * ((seed as f64) * 1.7).sin();
    let ucs = (1.4 * c + 0.6 * st) * noise;
    let peak = match test {
        TestId::Compression { sigma3 } => {
            ucs + sigma3 * (1.0 + 2.5 * phi.sin()) * (1.0 + 0.02 * (sigma3 / MPA))
        }
        TestId::Brazilian => (0.35 * st + 0.02 * c) * noise,
        TestId::DirectTension => 0.45 * st * noise,
    };
    let compression = matches!(test, TestId::Compression { .. });
    TestResult {
        peak,
        youngs_modulus: compression.then_some(0.85 * e * (1.0 + 0.05 * (k - 2.0)) * noise),
        poissons_ratio: compression.then_some(0.08 * k.powf(0.7)),
        quasi_static: true,
        wall_clock_s: 0.0,
    }
}

impl Lab for StandIn {
    fn run(&self, x: &[f64], jobs: &[(TestId, u64)]) -> Result<Vec<TestResult>, LabFailure> {
        let n = self.calls.get();
        if self.fail_after.is_some_and(|limit| n + jobs.len() > limit) {
            return Err(LabFailure::Stopped("killed".into()));
        }
        // A corner of the space where the model cannot be made, as a packing that does not
        // converge.
        if x[2] > self.untestable_above {
            return Err(LabFailure::Untestable(format!("no packing at sigma_c = {:.3e} Pa", x[2])));
        }
        self.calls.set(n + jobs.len());
        Ok(jobs.iter().map(|&(t, s)| response(x, t, s)).collect())
    }
}

/// The optimum: the parameters the targets were generated from (seed-averaged).
const OPTIMUM: [f64; 5] = [8.0 * GPA, 2.6, 4.5 * MPA, 9.0 * MPA, 0.9];

fn problem(evaluations: usize) -> Problem {
    let seeds = vec![1, 2];
    let mean = |t: TestId, f: &dyn Fn(&TestResult) -> f64| {
        seeds.iter().map(|&s| f(&response(&OPTIMUM, t, s))).sum::<f64>() / seeds.len() as f64
    };
    let ucs = TestId::Compression { sigma3: 0.0 };
    let mut targets = vec![
        target("ucs", Property::Ucs, mean(ucs, &|r| r.peak)),
        target("youngs_modulus", Property::YoungsModulus, mean(ucs, &|r| r.youngs_modulus.unwrap())),
        target("poissons_ratio", Property::PoissonsRatio, mean(ucs, &|r| r.poissons_ratio.unwrap())),
        target("brazilian_strength", Property::BrazilianStrength, mean(TestId::Brazilian, &|r| r.peak)),
    ];
    for s3 in [1.0 * MPA, 4.0 * MPA] {
        let t = TestId::Compression { sigma3: s3 };
        targets.push(target("peak", Property::Peak { sigma3: s3 }, mean(t, &|r| r.peak)));
    }
    let vary = |parameter, start: f64, lower: f64, upper: f64| Varied { parameter, lower, upper, start };
    Problem {
        varied: vec![
            vary(Parameter::FlatJointModulus, 5.0 * GPA, 2.0 * GPA, 20.0 * GPA),
            vary(Parameter::FlatJointStiffnessRatio, 1.8, 1.0, 4.0),
            vary(Parameter::TensileStrength, 3.0 * MPA, 1.0 * MPA, 10.0 * MPA),
            vary(Parameter::Cohesion, 6.0 * MPA, 2.0 * MPA, 30.0 * MPA),
            vary(Parameter::FrictionAngle, 0.6, 0.2, 1.3),
        ],
        targets,
        envelope_sigma3: Vec::new(),
        seeds,
        budget: Budget { evaluations, wall_clock_s: None },
        stage_iterations: 4,
        stage_tolerance: 0.01,
        search: Search::Staged,
    }
}

fn target(name: &str, property: Property, value: f64) -> Target {
    Target { name: name.into(), property, value, weight: 1.0 }
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("calibration_driver").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir.join("journal.jsonl")
}

#[test]
fn the_driver_converges_to_the_known_optimum() {
    let path = scratch("converge");
    let mut journal = Journal::create(&path);
    let c = calibrate(&problem(150), &StandIn::new(None), &mut journal, &mut |_| {}).unwrap();
    let errors: Vec<f64> = c
        .best
        .achieved
        .iter()
        .zip(&problem(1).targets)
        .map(|(a, t)| 100.0 * (a.unwrap() - t.value).abs() / t.value)
        .collect();
    assert!(errors.iter().all(|e| *e < 0.5), "errors {errors:?} % at {:?}", c.best.x);
    for (x, o) in c.best.x.iter().zip(OPTIMUM) {
        assert!((x / o - 1.0).abs() < 0.02, "{:?} vs {OPTIMUM:?}", c.best.x);
    }
    // The staged start came first, in the practitioners' order, then the refinement.
    let stages: Vec<&str> = c.history.iter().map(|r| r.stage.as_str()).collect();
    let first = |s| stages.iter().position(|x| *x == s).unwrap();
    assert!(first("tension") < first("elasticity") && first("elasticity") < first("compression"));
    assert!(first("compression") < first("friction") && first("friction") < first("refinement"));
    // The staged start alone (the first point of the refinement) gets within a few per cent
    // RMS; the refinement polishes.
    let staged = c.history.iter().find(|r| r.stage == "refinement").unwrap();
    assert!(staged.objective.sqrt() < 0.05, "staged RMS error {}", staged.objective.sqrt());
    assert!(c.best.objective < 0.01 * staged.objective, "{} vs {}", c.best.objective, staged.objective);
    std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
}

#[test]
fn the_budget_stops_the_driver_with_its_best_complete_evaluation() {
    let path = scratch("budget");
    let c = calibrate(&problem(25), &StandIn::new(None), &mut Journal::create(&path), &mut |_| {}).unwrap();
    assert_eq!(c.stop, Stop::Evaluations);
    assert_eq!(c.history.len(), 25);
    let best = c.history.iter().filter(|r| r.complete).map(|r| r.objective).fold(f64::INFINITY, f64::min);
    assert_eq!(c.best.objective, best);
    assert!(c.best.complete);
    // Too small a budget for any complete evaluation is an error, not a silent answer.
    let err =
        calibrate(&problem(2), &StandIn::new(None), &mut Journal::create(&scratch("tiny")), &mut |_| {})
            .unwrap_err();
    assert!(matches!(err, CalibrationError::NothingComplete), "{err}");
    std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
}

#[test]
fn a_killed_calibration_resumes_to_the_same_result_without_rerunning_tests() {
    let p = problem(40);
    let whole = StandIn::new(None);
    let uninterrupted = calibrate(&p, &whole, &mut Journal::create(&scratch("whole")), &mut |_| {}).unwrap();

    for kill_at in [7, 31, 90] {
        let path = scratch(&format!("killed-{kill_at}"));
        let killed = StandIn::new(Some(kill_at));
        let err = calibrate(&p, &killed, &mut Journal::create(&path), &mut |_| {}).unwrap_err();
        assert!(err.to_string().contains("killed"), "{err}");
        // What the file holds is all there is after a kill.
        let mut journal = Journal::open(&path).unwrap();
        let tests_on_disk = journal.entries().iter().filter(|e| matches!(e, Entry::Test(_))).count();
        assert_eq!(tests_on_disk, killed.calls.get());
        let resumed_lab = StandIn::new(None);
        let resumed = calibrate(&p, &resumed_lab, &mut journal, &mut |_| {}).unwrap();
        // The same path and result, bit for bit (only the wall-clock times differ).
        let key = |r: &EvaluationRecord| (r.index, r.x.clone(), r.achieved.clone(), r.objective.to_bits());
        assert_eq!(key(&resumed.best), key(&uninterrupted.best), "killed at {kill_at}");
        assert_eq!(resumed.stop, uninterrupted.stop);
        assert_eq!(resumed.history.len(), uninterrupted.history.len());
        for (a, b) in resumed.history.iter().zip(&uninterrupted.history) {
            assert_eq!(key(a), key(b), "killed at {kill_at}");
        }
        // No completed test ran twice.
        assert_eq!(killed.calls.get() + resumed_lab.calls.get(), whole.calls.get(), "killed at {kill_at}");
        let reread = Journal::open(&path).unwrap();
        assert_eq!(reread.evaluations().count(), uninterrupted.history.len());
        std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
    }
}

/// A parameter set where the model cannot be made is discarded, not fatal: the tension
/// stage steps back from it, the refinement treats it as infinitely bad, the calibration
/// still converges, and a resumed run replays the failures without running them again.
#[test]
fn untestable_points_are_discarded_and_replayed() {
    // The optimum's σc is 4.5 MPa, just below the edge; the tension stage's third point
    // (4.67 MPa) lies beyond it.
    let edge = 4.6 * MPA;
    let lab = StandIn { untestable_above: edge, ..StandIn::new(None) };
    let path = scratch("untestable");
    let c = calibrate(&problem(150), &lab, &mut Journal::create(&path), &mut |_| {}).unwrap();
    let failed: Vec<&EvaluationRecord> = c.history.iter().filter(|r| r.failed.is_some()).collect();
    assert!(
        !failed.is_empty(),
        "no point above 5 MPa was tried: {:?}",
        c.history.iter().map(|r| r.x[2]).collect::<Vec<_>>()
    );
    for r in &failed {
        assert!(r.x[2] > edge && r.objective == f64::INFINITY && !r.complete);
        assert!(r.achieved.iter().all(Option::is_none));
        assert!(r.failed.as_deref().unwrap().contains("no packing"));
    }
    for (x, o) in c.best.x.iter().zip(OPTIMUM) {
        assert!((x / o - 1.0).abs() < 0.02, "{:?} vs {OPTIMUM:?}", c.best.x);
    }
    let replay_lab = StandIn { untestable_above: edge, ..StandIn::new(None) };
    let again =
        calibrate(&problem(150), &replay_lab, &mut Journal::open(&path).unwrap(), &mut |_| {}).unwrap();
    assert_eq!(replay_lab.calls.get(), 0, "a replay runs nothing");
    assert_eq!(again.history.len(), c.history.len());
    assert_eq!(again.best.x, c.best.x);
    std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
}

#[test]
fn a_journal_of_another_calibration_is_refused() {
    let path = scratch("other");
    calibrate(&problem(25), &StandIn::new(None), &mut Journal::create(&path), &mut |_| {}).unwrap();
    let mut other = problem(25);
    other.varied[0].start *= 1.1;
    let err =
        calibrate(&other, &StandIn::new(None), &mut Journal::open(&path).unwrap(), &mut |_| {}).unwrap_err();
    assert!(matches!(err, CalibrationError::Mismatch { index: 0, .. }), "{err}");
    assert!(err.to_string().contains("does not belong"), "{err}");
    std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
}

#[test]
fn a_malformed_journal_names_the_line() {
    let path = scratch("malformed");
    std::fs::write(&path, "{\"Test\": 3}\n").unwrap();
    let err = Journal::open(&path).unwrap_err().to_string();
    assert!(err.contains("journal.jsonl") && err.contains("line 1"), "{err}");
    std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
}
