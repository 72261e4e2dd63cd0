//! The calibration driver: a start (the practitioners' staged start, or a global search), then
//! a joint Nelder-Mead refinement of all targets, with every test cached in the journal.
//!
//! Global search ([`Search::Global`]): a maximin Latin hypercube over the whole box
//! ([`super::design`]), then proposals from Kriging models of each measured property
//! ([`super::kriging`]) until the budget kept for the polish is reached, then Nelder-Mead from
//! the best point found. See [`Session::global`].
//!
//! Staged start (brief §7.4; domain notes): tension (σc → tensile strength), elasticity
//! (E* → E, κ* → ν), compressive strength (c → UCS), friction (φb → the most confined peak).
//! Each stage moves only its parameters, by a secant step in log space on its own targets,
//! and runs only the tests those targets need, so it is cheap. The couplings it ignores (σc
//! also raises the UCS, c the confined peaks) are left to the refinement, which minimises the
//! weighted mean squared relative error of all targets with Nelder-Mead (argmin) in
//! normalised log coordinates: derivative-free, as a DEM objective is noisy at the scale of a
//! finite-difference step, and frugal in evaluations once started near the optimum.
//!
//! Everything is deterministic: the specimens are fixed by their seeds (common random
//! numbers, so two parameter sets are compared on the same packings) and Nelder-Mead has no
//! randomness. A resumed calibration therefore replays the same path, answering every test
//! from the journal, and continues where the killed one stopped.

use super::journal::{Entry, EvaluationRecord, Journal, JournalError, TestRecord, same};
use super::parameter::Parameter;
use super::target::{Property, Target, TestId};
use super::virtual_lab::TestResult;
use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;
use rockdem_analysis::envelope;
use std::cell::RefCell;
use std::time::Instant;

/// A parameter the calibration varies, within its bounds.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Varied {
    /// Which parameter.
    pub parameter: Parameter,
    /// Lower bound (SI), > 0.
    pub lower: f64,
    /// Upper bound (SI), > `lower`.
    pub upper: f64,
    /// Starting value (SI): the material's; within the bounds for the staged start.
    pub start: f64,
}

/// When to stop.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Budget {
    /// Most evaluations.
    pub evaluations: usize,
    /// Most wall-clock seconds, summed over resumed sessions.
    pub wall_clock_s: Option<f64>,
}

/// Everything the driver needs besides the tests themselves.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// The varied parameters.
    pub varied: Vec<Varied>,
    /// The targets.
    pub targets: Vec<Target>,
    /// The confinements of the envelope targets (c, φ, σci, mi), Pa.
    pub envelope_sigma3: Vec<f64>,
    /// Specimen seeds; each test runs once per seed and the results are averaged.
    pub seeds: Vec<u64>,
    /// The budget.
    pub budget: Budget,
    /// Most evaluations per stage of the staged start.
    pub stage_iterations: usize,
    /// A stage ends once each of its targets is within this relative error.
    pub stage_tolerance: f64,
    /// How the refinement is started.
    pub search: Search,
}

/// Where the joint Nelder-Mead refinement starts from.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Search {
    /// The practitioners' staged start from the material's values: cheap, local.
    Staged,
    /// A global search over the whole box: a space-filling design, then Kriging-guided
    /// proposals; the refinement polishes its best point.
    Global {
        /// Evaluations of the space-filling design.
        design: usize,
        /// Fraction of the budget (evaluations and wall clock) kept for the polish.
        polish: f64,
        /// Seed of the design and of the proposals' candidate points.
        seed: u64,
    },
}

/// Runs virtual tests for a parameter set: the driver's only access to the model, so that a
/// cheap analytic stand-in can test it.
pub trait Lab {
    /// Runs each `(test, seed)` job at parameter values `x` (in the order of
    /// [`Problem::varied`]) and returns the results in job order.
    fn run(&self, x: &[f64], jobs: &[(TestId, u64)]) -> Result<Vec<TestResult>, LabFailure>;
}

/// Why a [`Lab`] returned no results.
#[derive(Clone, Debug, PartialEq)]
pub enum LabFailure {
    /// The model cannot be built or tested at these values (a packing that does not
    /// converge, an unstable test): the point is discarded and the calibration goes on.
    Untestable(String),
    /// The lab itself stopped (interrupted, out of resources): so does the calibration,
    /// and `--resume` continues it.
    Stopped(String),
}

/// Why the calibration ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Stop {
    /// Nelder-Mead's simplex collapsed: converged.
    Converged,
    /// The evaluation budget was used up.
    Evaluations,
    /// The wall-clock budget was used up.
    WallClock,
}

/// The result: the best complete evaluation and how the run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibrated {
    /// The complete evaluation with the lowest objective.
    pub best: EvaluationRecord,
    /// Every evaluation, in order (the convergence history).
    pub history: Vec<EvaluationRecord>,
    /// Why it stopped.
    pub stop: Stop,
}

/// Errors of a calibration.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// A virtual test failed.
    #[error("a virtual test failed at {x:?}: {why}")]
    Lab {
        /// The parameter values.
        x: Vec<f64>,
        /// What the test said.
        why: String,
    },
    /// The journal could not be read or written.
    #[error(transparent)]
    Journal(#[from] JournalError),
    /// `--resume` on a journal that another calibration wrote.
    #[error(
        "the journal does not belong to this calibration: its evaluation {index} was at {journal:?}, \
         this calibration asks for {now:?} (start a new output folder, or resume with the file that wrote it)"
    )]
    Mismatch {
        /// The evaluation.
        index: usize,
        /// Its parameters in the journal.
        journal: Vec<f64>,
        /// Its parameters now.
        now: Vec<f64>,
    },
    /// The budget ended before any evaluation measured every target.
    #[error("the budget ended before one evaluation measured every target: raise the budget")]
    NothingComplete,
}

/// An evaluation refused or failed: the budget, or an error.
enum Halt {
    Budget(Stop),
    Failed(CalibrationError),
}

impl From<CalibrationError> for Halt {
    fn from(e: CalibrationError) -> Self {
        Halt::Failed(e)
    }
}

impl From<JournalError> for Halt {
    fn from(e: JournalError) -> Self {
        Halt::Failed(e.into())
    }
}

/// Runs the calibration, appending to `journal`, which may hold a killed run's entries to
/// replay (`--resume`); `observe` sees each evaluation as it completes (replayed ones too).
pub fn calibrate(
    problem: &Problem,
    lab: &dyn Lab,
    journal: &mut Journal,
    observe: &mut dyn FnMut(&EvaluationRecord),
) -> Result<Calibrated, CalibrationError> {
    let replay: Vec<EvaluationRecord> = journal.evaluations().cloned().collect();
    let offset = replay.last().map_or(0.0, |r| r.elapsed_s);
    let started = Instant::now();
    let mut s = Session { problem, lab, journal, replay, offset, started, history: Vec::new(), observe };
    let stop = match s.run() {
        Ok(stop) => stop,
        Err(Halt::Budget(stop)) => stop,
        Err(Halt::Failed(e)) => return Err(e),
    };
    let best = s
        .history
        .iter()
        .filter(|r| r.complete)
        .min_by(|a, b| a.objective.total_cmp(&b.objective))
        .cloned()
        .ok_or(CalibrationError::NothingComplete)?;
    Ok(Calibrated { best, history: s.history, stop })
}

struct Session<'a> {
    problem: &'a Problem,
    lab: &'a dyn Lab,
    journal: &'a mut Journal,
    replay: Vec<EvaluationRecord>,
    offset: f64,
    started: Instant,
    history: Vec<EvaluationRecord>,
    observe: &'a mut dyn FnMut(&EvaluationRecord),
}

impl Session<'_> {
    fn run(&mut self) -> Result<Stop, Halt> {
        let mut x: Vec<f64> = self.problem.varied.iter().map(|v| v.start).collect();
        match self.problem.search {
            Search::Staged => {
                for (stage, pairs) in stages(self.problem) {
                    x = self.stage(stage, &pairs, x)?;
                }
            }
            Search::Global { design, polish, seed } => x = self.global(design, polish, seed)?,
        }
        self.refine(x)
    }

    /// The global search: `design` evaluations, the start (when it is inside the bounds) and
    /// a maximin Latin hypercube over the unit cube of the varied parameters (log-scaled
    /// between their bounds), then one proposal at a
    /// time from Kriging models, until `1 − polish` of the budget is used. Returns the best
    /// complete point, where the polish starts.
    ///
    /// Each measured property (the mean over the seeds, in logarithms) gets its own Kriging
    /// model: the properties are smooth in the parameters while the objective, a sum of
    /// squares of them, is not, and each property informs every target it enters. A proposal
    /// minimises an optimistic objective: each property is taken, within β predicted standard
    /// deviations of its mean, at the value nearest its target (a lower confidence bound, Cox &
    /// John 1997, on each term). β falls from 2 to 0 as the search's budget is used (the
    /// larger of its evaluation and wall-clock fractions), from exploring the box to refining
    /// the best region; points already measured are not proposed again.
    fn global(&mut self, design: usize, polish: f64, seed: u64) -> Result<Vec<f64>, Halt> {
        let p = self.problem;
        let all: Vec<usize> = (0..p.targets.len()).collect();
        let d = p.varied.len();
        // The starting material is the first point of the design when it is inside the box.
        let start = to_units(&p.varied, &p.varied.iter().map(|v| v.start).collect::<Vec<f64>>());
        let mut points: Vec<Vec<f64>> = Vec::new();
        if start.iter().all(|u| (0.0..=1.0).contains(u)) {
            points.push(start);
        }
        points.extend(super::design::latin_hypercube(design - points.len().min(design), d, seed));
        for u in &points {
            self.evaluate("design", &from_unit(&p.varied, u), &all)?;
        }
        // The search's share of the budget, in evaluations and in wall-clock time. Time is
        // read from the journalled evaluations, not the clock, so a resumed search takes the
        // path the killed one took.
        let evaluations = ((1.0 - polish) * p.budget.evaluations as f64).floor() as usize;
        let wall_clock = p.budget.wall_clock_s.map(|w| (1.0 - polish) * w);
        let now = |s: &Self| s.history.last().map_or(0.0, |r| r.elapsed_s);
        let (n0, t0) = (self.history.len(), now(self));
        let mut k = 0;
        loop {
            let by_count = (self.history.len() - n0) as f64 / evaluations.saturating_sub(n0).max(1) as f64;
            let by_time = wall_clock.map_or(0.0, |w| (now(self) - t0) / (w - t0).max(f64::MIN_POSITIVE));
            let used = by_count.max(by_time);
            if used >= 1.0 {
                break;
            }
            let beta = 2.0 * (1.0 - used);
            let Some(u) = self.propose(beta, seed.wrapping_add(1 + k as u64)) else { break };
            self.evaluate("search", &from_unit(&p.varied, &u), &all)?;
            k += 1;
        }
        self.history
            .iter()
            .filter(|r| r.complete)
            .min_by(|a, b| a.objective.total_cmp(&b.objective))
            .map(|r| r.x.clone())
            .ok_or(Halt::Failed(CalibrationError::NothingComplete))
    }

    /// The next point of the global search: the minimum of the optimistic objective over a
    /// seeded Latin hypercube of candidates and the measured points, each of the best few
    /// polished by Nelder-Mead on the models. `None` when no model can be fitted.
    fn propose(&self, beta: f64, seed: u64) -> Option<Vec<f64>> {
        let p = self.problem;
        let measured: Vec<&EvaluationRecord> = self.history.iter().filter(|r| r.failed.is_none()).collect();
        let models: Vec<Option<super::kriging::Kriging>> = (0..p.targets.len())
            .map(|k| {
                let (u, y): (Vec<Vec<f64>>, Vec<f64>) = measured
                    .iter()
                    .filter_map(|r| {
                        let a = r.achieved[k].filter(|a| *a > 0.0)?;
                        Some((to_units(&p.varied, &r.x), a.ln()))
                    })
                    .unzip();
                super::kriging::Kriging::fit(&u, &y)
            })
            .collect();
        if models.iter().any(Option::is_none) {
            return None;
        }
        let models: Vec<super::kriging::Kriging> = models.into_iter().flatten().collect();
        let surrogate = Surrogate { targets: &p.targets, models: &models, beta };
        let d = p.varied.len();
        let taken: Vec<Vec<f64>> = self.history.iter().map(|r| to_units(&p.varied, &r.x)).collect();
        let mut candidates = super::design::latin_hypercube(PROPOSAL_CANDIDATES, d, seed);
        candidates.extend(taken.iter().cloned());
        let mut scored: Vec<(f64, Vec<f64>)> =
            candidates.into_iter().map(|u| (surrogate.at(&u), u)).collect();
        scored.sort_by(|a, b| a.0.total_cmp(&b.0));
        let fresh = |u: &[f64]| taken.iter().all(|t| super::design::distance(t, u) > MIN_SPACING);
        let mut best: Option<(f64, Vec<f64>)> = None;
        for (_, u) in scored.iter().take(POLISHED_CANDIDATES) {
            let polished = surrogate.minimise(u).unwrap_or_else(|| u.clone());
            for v in [polished, u.clone()] {
                let value = surrogate.at(&v);
                if fresh(&v) && best.as_ref().is_none_or(|(b, _)| value < *b) {
                    best = Some((value, v));
                }
            }
        }
        // Every good candidate was measured already: take the best unmeasured one.
        best.map(|(_, u)| u).or_else(|| scored.into_iter().map(|(_, u)| u).find(|u| fresh(u)))
    }

    /// The targets measured by the tests that `targets` need.
    fn measured_with(&self, targets: &[usize]) -> Vec<usize> {
        let p = self.problem;
        let tests: Vec<TestId> =
            targets.iter().flat_map(|&k| p.targets[k].property.tests(&p.envelope_sigma3)).collect();
        (0..p.targets.len())
            .filter(|&k| p.targets[k].property.tests(&p.envelope_sigma3).iter().all(|t| tests.contains(t)))
            .collect()
    }

    /// One stage of the staged start: secant steps in log space, each parameter on its own
    /// target, until all are within the tolerance or the stage's evaluations are used.
    fn stage(&mut self, name: &str, pairs: &[Pair], mut x: Vec<f64>) -> Result<Vec<f64>, Halt> {
        let own: Vec<usize> = pairs.iter().flat_map(|(_, t)| t.iter().copied()).collect();
        let measured = self.measured_with(&own);
        let mut previous: Vec<Option<(f64, f64)>> = vec![None; pairs.len()];
        let mut good = x.clone();
        for _ in 0..self.problem.stage_iterations {
            let r = self.evaluate(name, &x, &measured)?;
            // A step into a region where a test fails goes back to the last point that ran.
            if r.failed.is_some() {
                return Ok(good);
            }
            good = x.clone();
            let mut done = true;
            let mut next = x.clone();
            for (j, (i, targets)) in pairs.iter().enumerate() {
                let i = *i;
                // The mean log ratio of achieved to target over the pair's targets: with
                // several, the one parameter is set to their least-squares compromise.
                let ratios: Vec<f64> = targets
                    .iter()
                    .filter_map(|&t| {
                        r.achieved[t].filter(|a| *a > 0.0).map(|a| a / self.problem.targets[t].value)
                    })
                    .collect();
                if ratios.len() < targets.len() {
                    continue;
                }
                if ratios.iter().any(|q| (q - 1.0).abs() > self.problem.stage_tolerance) {
                    done = false;
                }
                let (lx, lr) = (x[i].ln(), ratios.iter().map(|q| q.ln()).sum::<f64>() / ratios.len() as f64);
                let slope = match previous[j] {
                    Some((px, pr)) if (lx - px).abs() > 1e-9 && (lr - pr) / (lx - px) > 0.05 => {
                        ((lr - pr) / (lx - px)).min(10.0)
                    }
                    _ => initial_slope(self.problem.varied[i].parameter),
                };
                previous[j] = Some((lx, lr));
                let step = (-lr / slope).clamp(-MAX_STEP, MAX_STEP);
                let v = &self.problem.varied[i];
                next[i] = (lx + step).exp().clamp(v.lower, v.upper);
            }
            if done {
                break;
            }
            x = next;
        }
        Ok(x)
    }

    /// The joint refinement from `x`.
    fn refine(&mut self, x: Vec<f64>) -> Result<Stop, Halt> {
        let all: Vec<usize> = (0..self.problem.targets.len()).collect();
        let varied = self.problem.varied.clone();
        let u0: Vec<f64> = varied.iter().zip(&x).map(|(v, &x)| to_unit(v, x)).collect();
        let mut simplex = vec![u0.clone()];
        for (i, v) in varied.iter().enumerate() {
            let delta = SIMPLEX_STEP.ln() / (v.upper / v.lower).ln();
            let mut u = u0.clone();
            u[i] = if u[i] + delta <= 1.0 { u[i] + delta } else { u[i] - delta };
            simplex.push(u);
        }
        let halt = RefCell::new(None);
        // Each iteration costs at least one evaluation, so the budget ends it first.
        let iterations = self.problem.budget.evaluations as u64 + 1;
        let result = {
            let cost = Cost { session: RefCell::new(self), all, varied, halt: &halt };
            let solver = NelderMead::new(simplex).with_sd_tolerance(SD_TOLERANCE).expect("a valid simplex");
            Executor::new(cost, solver).configure(|c| c.max_iters(iterations)).run().map(|_| ())
        };
        match (result, halt.into_inner()) {
            (_, Some(halt)) => Err(halt),
            (Ok(_), None) => Ok(Stop::Converged),
            (Err(e), None) => Err(Halt::Failed(CalibrationError::Lab { x: Vec::new(), why: e.to_string() })),
        }
    }

    /// Evaluates the targets `which` at `x`: runs the tests not yet in the journal, records
    /// them, and records the evaluation (or checks it against the journal when replaying).
    fn evaluate(&mut self, stage: &str, x: &[f64], which: &[usize]) -> Result<EvaluationRecord, Halt> {
        let p = self.problem;
        let index = self.history.len();
        let replaying = index < self.replay.len();
        if !replaying {
            if index >= p.budget.evaluations {
                return Err(Halt::Budget(Stop::Evaluations));
            }
            if p.budget.wall_clock_s.is_some_and(|limit| self.elapsed() >= limit) {
                return Err(Halt::Budget(Stop::WallClock));
            }
        }
        let mut tests: Vec<TestId> = Vec::new();
        for &k in which {
            for t in p.targets[k].property.tests(&p.envelope_sigma3) {
                if !tests.contains(&t) {
                    tests.push(t);
                }
            }
        }
        let jobs: Vec<(TestId, u64)> =
            tests.iter().flat_map(|&t| p.seeds.iter().map(move |&s| (t, s))).collect();
        let missing: Vec<(TestId, u64)> =
            jobs.iter().copied().filter(|&(t, s)| self.journal.find_test(x, t, s).is_none()).collect();
        // A failed test is journalled with its evaluation, so a replay does not run it again.
        let mut failed = if replaying { self.replay[index].failed.clone() } else { None };
        if !missing.is_empty() && failed.is_none() {
            match self.lab.run(x, &missing) {
                Ok(results) => {
                    for (&(test, seed), result) in missing.iter().zip(results) {
                        self.journal.append(Entry::Test(TestRecord { x: x.to_vec(), test, seed, result }))?;
                    }
                }
                Err(LabFailure::Untestable(why)) => failed = Some(why),
                Err(LabFailure::Stopped(why)) => {
                    return Err(Halt::Failed(CalibrationError::Lab { x: x.to_vec(), why }));
                }
            }
        }
        let mut achieved = vec![None; p.targets.len()];
        let mut spread = vec![None; p.targets.len()];
        if failed.is_none() {
            let result = |t: TestId, s: u64| self.journal.find_test(x, t, s).expect("run above");
            for &k in which {
                let values: Vec<f64> = p
                    .seeds
                    .iter()
                    .filter_map(|&s| property(&p.targets[k].property, &p.envelope_sigma3, |t| result(t, s)))
                    .collect();
                if values.len() == p.seeds.len() {
                    let (m, sd) = mean_sd(&values);
                    achieved[k] = Some(m);
                    spread[k] = Some(sd);
                }
            }
        }
        let objective = if failed.is_some() { f64::INFINITY } else { objective(&p.targets, &achieved) };
        let record = EvaluationRecord {
            index,
            stage: stage.to_string(),
            x: x.to_vec(),
            complete: achieved.iter().all(Option::is_some),
            achieved,
            spread,
            objective,
            elapsed_s: if replaying { self.replay[index].elapsed_s } else { self.elapsed() },
            failed,
        };
        if replaying {
            if !same(&self.replay[index].x, x) {
                return Err(Halt::Failed(CalibrationError::Mismatch {
                    index,
                    journal: self.replay[index].x.clone(),
                    now: x.to_vec(),
                }));
            }
        } else {
            self.journal.append(Entry::Evaluation(record.clone()))?;
        }
        (self.observe)(&record);
        self.history.push(record.clone());
        Ok(record)
    }

    fn elapsed(&self) -> f64 {
        self.offset + self.started.elapsed().as_secs_f64()
    }
}

/// Candidate points of each proposal of the global search.
const PROPOSAL_CANDIDATES: usize = 2000;
/// Of those, how many are polished by Nelder-Mead on the surrogate.
const POLISHED_CANDIDATES: usize = 4;
/// A proposal closer than this (in the unit cube) to a measured point is not made.
const MIN_SPACING: f64 = 0.02;

/// Largest change of a parameter in one secant step (a factor of 2).
const MAX_STEP: f64 = std::f64::consts::LN_2;
/// The initial simplex moves each parameter by this factor from the staged start.
const SIMPLEX_STEP: f64 = 1.05;
/// Nelder-Mead stops when the objective values of the simplex have this standard deviation.
const SD_TOLERANCE: f64 = 1e-7;

/// The expected d ln(property)/d ln(parameter) before two points measure it: strengths,
/// moduli and the confined peaks (against φb, measured on the synthetic rock) scale about
/// linearly with their micro-parameter; ν and the sliding friction's peak respond more weakly.
fn initial_slope(p: Parameter) -> f64 {
    match p {
        Parameter::FlatJointStiffnessRatio | Parameter::LinearStiffnessRatio => 0.5,
        Parameter::FlatJointFriction | Parameter::LinearFriction => 0.5,
        _ => 1.0,
    }
}

/// A stage's varied parameter (index) and the targets (indices) it is set from.
type Pair = (usize, Vec<usize>);

/// The stages of the staged start, in the practitioners' order: each a name and its pairs,
/// for the pairs this problem has.
fn stages(p: &Problem) -> Vec<(&'static str, Vec<Pair>)> {
    let param = |q: Parameter| p.varied.iter().position(|v| v.parameter == q);
    let target = |f: &dyn Fn(&Property) -> bool| p.targets.iter().position(|t| f(&t.property));
    // The confined peaks, from the least to the most confined.
    let mut confined: Vec<(usize, f64)> = p
        .targets
        .iter()
        .enumerate()
        .filter_map(|(k, t)| match t.property {
            Property::Peak { sigma3 } if sigma3 > 0.0 => Some((k, sigma3)),
            _ => None,
        })
        .collect();
    confined.sort_by(|a, b| a.1.total_cmp(&b.1));
    let top_peak = confined
        .last()
        .map(|&(k, _)| k)
        .or_else(|| target(&|q| matches!(q, Property::FrictionAngle | Property::Mi)));
    let ucs = target(&|q| matches!(q, Property::Ucs | Property::Peak { sigma3: 0.0 }));
    let tension = target(&|q| matches!(q, Property::BrazilianStrength))
        .or_else(|| target(&|q| *q == Property::DirectTensionStrength));
    // The friction angle moves every confined peak about in proportion (measured on the
    // synthetic rock: d ln σ1/d ln φb ≈ 1 at 0.5 and at 4 MPa), so it is set to make the mean
    // log error of all confined peaks zero, their least-squares compromise; the shape of the
    // envelope (and the sliding friction) is the refinement's. Setting the angle from the
    // least confined peak and the sliding friction from the most confined one, in turn, left
    // the synthetic rock's refinement to start 24 % RMS off; matching the most confined peak
    // alone, 11 %.
    let friction_targets: Vec<usize> = if confined.is_empty() {
        top_peak.into_iter().collect()
    } else {
        confined.iter().map(|&(k, _)| k).collect()
    };
    let friction = param(Parameter::FrictionAngle).or_else(|| param(Parameter::FlatJointFriction));
    let one = |t: Option<usize>| t.into_iter().collect::<Vec<usize>>();
    let candidates = [
        ("tension", vec![(param(Parameter::TensileStrength), one(tension))]),
        (
            "elasticity",
            vec![
                (param(Parameter::FlatJointModulus), one(target(&|q| *q == Property::YoungsModulus))),
                (param(Parameter::FlatJointStiffnessRatio), one(target(&|q| *q == Property::PoissonsRatio))),
            ],
        ),
        ("compression", vec![(param(Parameter::Cohesion), one(ucs))]),
        ("friction", vec![(friction, friction_targets)]),
    ];
    candidates
        .into_iter()
        .map(|(name, pairs)| {
            let pairs: Vec<Pair> =
                pairs.into_iter().filter_map(|(i, t)| Some((i?, t)).filter(|(_, t)| !t.is_empty())).collect();
            (name, pairs)
        })
        .filter(|(_, pairs)| !pairs.is_empty())
        .collect()
}

/// A property from the test results of one seed; `None` when a test gave no value.
fn property(p: &Property, sigma3: &[f64], result: impl Fn(TestId) -> TestResult) -> Option<f64> {
    let ucs = || result(TestId::Compression { sigma3: 0.0 });
    match *p {
        Property::Ucs => Some(ucs().peak),
        Property::YoungsModulus => ucs().youngs_modulus,
        Property::PoissonsRatio => ucs().poissons_ratio,
        Property::BrazilianStrength => Some(result(TestId::Brazilian).peak),
        Property::DirectTensionStrength => Some(result(TestId::DirectTension).peak),
        Property::Peak { sigma3 } => Some(result(TestId::Compression { sigma3 }).peak),
        _ => {
            let s1: Vec<f64> =
                sigma3.iter().map(|&s| result(TestId::Compression { sigma3: s }).peak).collect();
            envelope_property(p, sigma3, &s1)
        }
    }
    .filter(|v| v.is_finite())
}

/// An envelope property of a biaxial series, read as `rockdem envelope` reads a laboratory
/// file: least-squares Mohr-Coulomb and Hoek-Brown, and the equivalent Mohr-Coulomb of the
/// Hoek-Brown fit up to the default σ3max.
pub fn envelope_property(p: &Property, sigma3: &[f64], sigma1: &[f64]) -> Option<f64> {
    let hb = || envelope::hoek_brown(sigma3, sigma1).ok();
    let equivalent = || hb().map(|h| envelope::equivalent_mohr_coulomb(&h, envelope::default_sigma3_max(&h)));
    match p {
        Property::Cohesion => envelope::mohr_coulomb(sigma3, sigma1).ok().map(|m| m.cohesion),
        Property::FrictionAngle => envelope::mohr_coulomb(sigma3, sigma1).ok().map(|m| m.phi),
        Property::SigmaCi => hb().map(|h| h.sigma_ci),
        Property::Mi => hb().map(|h| h.mi),
        Property::EquivalentCohesion => equivalent().map(|e| e.cohesion),
        Property::EquivalentFrictionAngle => equivalent().map(|e| e.phi),
        _ => None,
    }
}

/// Mean and sample standard deviation (0 for one value), as every seed spread is quoted.
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 { v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (m, var.sqrt())
}

/// Weighted mean squared relative error of the measured targets (0 when none is).
pub fn objective(targets: &[Target], achieved: &[Option<f64>]) -> f64 {
    let (mut sum, mut weights) = (0.0, 0.0);
    for (t, a) in targets.iter().zip(achieved) {
        if let Some(a) = a {
            sum += t.weight * ((a - t.value) / t.value).powi(2);
            weights += t.weight;
        }
    }
    if weights > 0.0 { sum / weights } else { 0.0 }
}

/// A parameter value as a coordinate in [0, 1], logarithmic between the bounds.
fn to_unit(v: &Varied, x: f64) -> f64 {
    (x / v.lower).ln() / (v.upper / v.lower).ln()
}

/// The point of the unit cube of parameter values `x`.
fn to_units(varied: &[Varied], x: &[f64]) -> Vec<f64> {
    varied.iter().zip(x).map(|(v, &x)| to_unit(v, x)).collect()
}

/// The parameter values at a point of the unit cube (held in it).
fn from_unit(varied: &[Varied], u: &[f64]) -> Vec<f64> {
    varied.iter().zip(u).map(|(v, &u)| v.lower * (v.upper / v.lower).powf(u.clamp(0.0, 1.0))).collect()
}

/// The global search's view of the objective: Kriging models of the log of each target's
/// property, and the optimism β (in predicted standard deviations).
struct Surrogate<'a> {
    targets: &'a [Target],
    models: &'a [super::kriging::Kriging],
    beta: f64,
}

impl Surrogate<'_> {
    /// The optimistic objective at `u`: each property at the value within β standard
    /// deviations of its prediction that is nearest its target.
    fn at(&self, u: &[f64]) -> f64 {
        let achieved: Vec<Option<f64>> = self
            .targets
            .iter()
            .zip(self.models)
            .map(|(t, m)| {
                let p = m.predict(u);
                let spread = self.beta * p.sd;
                Some(t.value.ln().clamp(p.mean - spread, p.mean + spread).exp())
            })
            .collect();
        let outside: f64 = u.iter().map(|&x| (x - x.clamp(0.0, 1.0)).powi(2)).sum();
        objective(self.targets, &achieved) + outside
    }

    /// A local minimum of [`Surrogate::at`] from `u`, by Nelder-Mead, held in the unit cube.
    fn minimise(&self, u: &[f64]) -> Option<Vec<f64>> {
        let mut simplex = vec![u.to_vec()];
        for i in 0..u.len() {
            let mut v = u.to_vec();
            v[i] += if v[i] < 0.9 { 0.05 } else { -0.05 };
            simplex.push(v);
        }
        let solver = NelderMead::new(simplex).with_sd_tolerance(1e-10).ok()?;
        let result = Executor::new(SurrogateCost(self), solver).configure(|c| c.max_iters(300)).run().ok()?;
        result.state.best_param.map(|v| v.iter().map(|x| x.clamp(0.0, 1.0)).collect())
    }
}

struct SurrogateCost<'s, 'a>(&'s Surrogate<'a>);

impl CostFunction for SurrogateCost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(self.0.at(u))
    }
}

/// Nelder-Mead's view of the calibration: the objective of all targets at a point of the
/// unit cube, with a quadratic penalty outside it (where the parameters are held at the
/// bounds), so the simplex is drawn back inside.
struct Cost<'s, 'a> {
    session: RefCell<&'s mut Session<'a>>,
    all: Vec<usize>,
    varied: Vec<Varied>,
    halt: &'s RefCell<Option<Halt>>,
}

impl CostFunction for Cost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        // Once halted, every point is infinitely bad and costs nothing, and Nelder-Mead runs
        // out its few remaining iterations (argmin cannot be stopped from inside the cost,
        // and panics on an error while it builds the simplex).
        if self.halt.borrow().is_some() {
            return Ok(f64::INFINITY);
        }
        let penalty: f64 = u.iter().map(|&u| (u - u.clamp(0.0, 1.0)).powi(2)).sum();
        let x = from_unit(&self.varied, u);
        match self.session.borrow_mut().evaluate("refinement", &x, &self.all) {
            // An evaluation missing a target (a test that gave no value) scores only the rest,
            // which would look better than it is.
            Ok(r) if r.complete => Ok(r.objective + penalty),
            Ok(_) => Ok(f64::INFINITY),
            Err(h) => {
                *self.halt.borrow_mut() = Some(h);
                Ok(f64::INFINITY)
            }
        }
    }
}
