//! Unconfined (UCS) and confined (biaxial, the 2D "triaxial") compression between rigid
//! platens, after fistPkg `ct.fis` (brief §4.1): seat the specimen, then close the platens
//! at a constant strain rate while the side faces are held at σ3, by a flexible membrane
//! or by servoed lateral walls, until the deviator stress has fallen to a fraction of its
//! peak.
//!
//! Sign convention: stresses and strains are compression positive. ε_a = (H0 − H)/H0 from
//! the platen separation; ε_r = (W0 − W)/W0, so lateral expansion is negative; the areal
//! ("volumetric") strain of 2D is ε_v = ε_a + ε_r, negative when the specimen dilates; and
//! ν = −dε_r/dε_a is positive for a bulging specimen.

use super::damping_frame::{self, End};
use super::membrane::Membrane;
use super::outcome::{Outcome, Progress, Summary};
use super::peak::Peak;
use super::quasi_static::{QuasiStatic, inertial_number};
use super::record::{CrackCounts, Cracks, History, kinetic_ratio_before_peak};
use super::seating::Seating;
use super::servo::Servo;
use crate::acoustic::AcousticSettings;
use crate::check::{check, fraction};
use crate::specimen::Specimen;
use glam::DVec2;
use rockdem_analysis::elastic;
use rockdem_engine::measure::{self, Region};
use rockdem_engine::{EngineError, Wall, World};
use std::collections::BTreeMap;

/// Settings of a compression test. Stresses and strains compression positive.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CompressionSettings {
    /// Confining stress σ3 (Pa); 0 gives a UCS test with free side faces.
    pub confinement: f64,
    /// What holds the side faces at σ3 in a confined test.
    pub lateral: Lateral,
    /// Axial strain rate ε̇ (1/s); each platen moves at ½ ε̇ H0 (fistPkg). Default 0.5 /s,
    /// measured on the 53 × 125 mm synthetic-rock UCS: dt 9.6e-8 s, peak at ε_a 3.3e-3 after
    /// ~7e4 steps, inertial number 7e-6 (limit 1e-3) and KE/SE 0.004 (limit 0.01). The KE
    /// ratio grows as ε̇², so about 0.7 /s is the fastest rate that still passes it; fistPkg's
    /// 0.05 /s would take ten times the steps.
    pub strain_rate: f64,
    /// The test stops once, after the peak, the deviator stress is at most this fraction of
    /// its peak (fistPkg examples 0.8).
    pub post_peak: f64,
    /// Axial seating stress of a UCS test (Pa; fistPkg `ct_Pc` 100 kPa, about 1 % of the
    /// synthetic rock's UCS; scale it to ~1 % of the expected strength for other rocks).
    pub seating_stress: f64,
    /// Seating ends when the walls are within 1e-2 of their target and the mean unbalanced
    /// force ratio is at most this (fistPkg `ct_ARatLimit` 1e-5).
    pub seating_ratio: f64,
    /// Step cap of the seating stage; loading starts anyway when it is reached, and the
    /// summary records `seating_converged` = 0. Default 20,000: the servo is at target within
    /// a few hundred steps, but an unconfined bonded specimen at 100 kPa creeps towards a
    /// ratio of 1e-5 only slowly (not reached in 25,000 steps at 53 × 125 mm), and seating
    /// should not cost more than the loading.
    pub seating_max_steps: u64,
    /// Safety stop: the largest axial strain the loading may reach.
    pub max_strain: f64,
    /// Steps between history rows (and progress reports).
    pub record_every: u64,
    /// Servo gain fraction α (fistPkg 0.5, brief §2.7).
    pub servo_alpha: f64,
    /// Fractions of the peak deviator stress between which the secant modulus and Poisson's
    /// ratio are fitted (brief §4.1: the linear part, e.g. 10–50 %).
    pub modulus_range: (f64, f64),
    /// The acoustic-emission mode (`[ae]`), off by default.
    pub acoustic: Option<AcousticSettings>,
}

impl Default for CompressionSettings {
    fn default() -> Self {
        CompressionSettings {
            confinement: 0.0,
            lateral: Lateral::Membrane,
            strain_rate: 0.5,
            post_peak: 0.8,
            seating_stress: 100e3,
            seating_ratio: 1e-5,
            seating_max_steps: 20_000,
            max_strain: 0.05,
            record_every: 50,
            servo_alpha: 0.5,
            modulus_range: (0.1, 0.5),
            acoustic: None,
        }
    }
}

/// The lateral boundary of a confined test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Lateral {
    /// A flexible membrane ([`membrane`]), as the jacket of a laboratory triaxial cell: the
    /// side faces may bulge and offset along a shear band.
    Membrane,
    /// Rigid walls servoed to σ3 (fistPkg `ct.fis`): the side faces stay straight.
    Walls,
}

impl CompressionSettings {
    /// Checks every field, naming the first one out of range.
    pub fn validate(&self) -> Result<(), EngineError> {
        check("confinement", self.confinement, self.confinement >= 0.0, "a stress >= 0")?;
        check("strain_rate", self.strain_rate, self.strain_rate > 0.0, "a rate > 0")?;
        fraction("post_peak", self.post_peak)?;
        check("seating_stress", self.seating_stress, self.seating_stress > 0.0, "a stress > 0")?;
        check("seating_ratio", self.seating_ratio, self.seating_ratio > 0.0, "a ratio > 0")?;
        let steps = self.seating_max_steps as f64;
        check("seating_max_steps", steps, self.seating_max_steps > 0, "a step count > 0")?;
        check(
            "max_strain",
            self.max_strain,
            self.max_strain > 0.0 && self.max_strain < 1.0,
            "a strain in (0, 1)",
        )?;
        check("record_every", self.record_every as f64, self.record_every > 0, "a step count > 0")?;
        check(
            "servo_alpha",
            self.servo_alpha,
            self.servo_alpha > 0.0 && self.servo_alpha <= 1.0,
            "a gain in (0, 1]",
        )?;
        let (lo, hi) = self.modulus_range;
        check("modulus_range.lo", lo, (0.0..1.0).contains(&lo), "a fraction in [0, 1)")?;
        check("modulus_range.hi", hi, hi > lo && hi <= 1.0, "a fraction in (lo, 1]")?;
        self.acoustic.as_ref().map_or(Ok(()), AcousticSettings::validate)
    }
}

/// The history columns, units in the names.
pub const COLUMNS: [&str; 16] = [
    "step",
    "time_s",
    "axial_strain",
    "lateral_strain",
    "volumetric_strain",
    "axial_stress_pa",
    "lateral_stress_pa",
    "deviator_stress_pa",
    "circle_axial_stress_pa",
    "cracks_total",
    "cracks_tension",
    "cracks_shear",
    "kinetic_energy_j",
    "strain_energy_j",
    "unbalanced_ratio",
    "circle_lateral_stress_pa",
];

/// Steps between equilibrium checks while seating.
const SEAT_CHECK: u64 = 100;
/// The servo velocity limit as a multiple of the platen loading velocity (fistPkg 20).
const V_LIMIT_FACTOR: f64 = 20.0;
/// Relative tolerance of the servo targets (fistPkg 1e-2).
const SERVO_TOLERANCE: f64 = 1e-2;

/// The walls of the machine. Indices into `World::walls`.
#[derive(Clone, Copy, Debug)]
struct Rig {
    bottom: usize,
    top: usize,
    /// Lateral walls (left, right) of a confined test.
    lateral: Option<(usize, usize)>,
}

impl Rig {
    fn height(&self, w: &World) -> f64 {
        w.walls[self.top].a.y - w.walls[self.bottom].a.y
    }
    fn lateral_gap(&self, w: &World) -> Option<f64> {
        self.lateral.map(|(l, r)| w.walls[r].a.x - w.walls[l].a.x)
    }
}

/// Grains whose surfaces lie within this many mean diameters of the left or right face, in
/// the middle half of the height, form the lateral-strain gauge of a UCS test.
const GAUGE_BAND: f64 = 1.5;

/// The lateral gauge of an unconfined test: the grains of a band at each side face, in the
/// middle half of the height. ε_r follows from the change of the distance between the mean
/// x of the two bands (fistPkg measures it with circles; bands avoid the circles' missing
/// edge strip).
struct Gauge {
    left: Vec<usize>,
    right: Vec<usize>,
}

impl Gauge {
    fn new(w: &World, d_avg: f64) -> Self {
        let (min, max) = w.particles.bounds();
        let quarter = 0.25 * (max.y - min.y);
        let centre_y = 0.5 * (min.y + max.y);
        let p = &w.particles;
        let mid = |i: usize| (p.pos[i].y - centre_y).abs() <= quarter;
        let left = (0..p.len())
            .filter(|&i| mid(i) && p.pos[i].x - p.radius[i] <= min.x + GAUGE_BAND * d_avg)
            .collect();
        let right = (0..p.len())
            .filter(|&i| mid(i) && p.pos[i].x + p.radius[i] >= max.x - GAUGE_BAND * d_avg)
            .collect();
        Gauge { left, right }
    }

    fn distance(&self, w: &World) -> f64 {
        let mean =
            |set: &[usize]| set.iter().map(|&i| w.particles.pos[i].x).sum::<f64>() / set.len().max(1) as f64;
        mean(&self.right) - mean(&self.left)
    }
}

/// Adds the platens and, for a confined test, the lateral walls, each touching the bounding
/// box and overhanging it by half its side so that no grain slips round an end.
fn build_rig(w: &mut World, props: rockdem_engine::LinearProps, confined: bool) -> Rig {
    let (min, max) = w.particles.bounds();
    let ext = 0.5 * (max - min);
    let bottom =
        w.add_wall(Wall::new(DVec2::new(min.x - ext.x, min.y), DVec2::new(max.x + ext.x, min.y), props));
    let top =
        w.add_wall(Wall::new(DVec2::new(min.x - ext.x, max.y), DVec2::new(max.x + ext.x, max.y), props));
    let lateral = confined.then(|| {
        let l =
            w.add_wall(Wall::new(DVec2::new(min.x, min.y - ext.y), DVec2::new(min.x, max.y + ext.y), props));
        let r =
            w.add_wall(Wall::new(DVec2::new(max.x, min.y - ext.y), DVec2::new(max.x, max.y + ext.y), props));
        (l, r)
    });
    w.invalidate();
    Rig { bottom, top, lateral }
}

/// The measurement circles of fistPkg: three along the axis, diameter 0.8 W, at the centre
/// and H/4 above and below it (closer when the specimen is squat, so they stay inside).
fn circles(width: f64, height: f64) -> [Region; 3] {
    let radius = 0.4 * width;
    let off = (0.25 * height).min(0.5 * height - 0.5 * width).max(0.0);
    [-off, 0.0, off].map(|y| Region::Circle { centre: DVec2::new(0.0, y), radius })
}

/// Axial and lateral stress averaged over the circles, compression positive (Pa).
fn circle_stress(w: &World, regions: &[Region; 3]) -> (f64, f64) {
    let (mut a, mut r) = (0.0, 0.0);
    for reg in regions {
        let s = measure::average_stress(w, *reg);
        a -= s.y_axis.y;
        r -= s.x_axis.x;
    }
    (a / 3.0, r / 3.0)
}

/// Runs a UCS (`s.confinement` = 0) or biaxial test on `specimen`; `progress` is called every
/// record step.
pub fn run(
    specimen: Specimen,
    s: &CompressionSettings,
    progress: &mut dyn FnMut(Progress),
) -> Result<Outcome, EngineError> {
    s.validate()?;
    let started = std::time::Instant::now();
    let mut specimen = specimen;
    let confined = s.confinement > 0.0;
    let walled = confined && s.lateral == Lateral::Walls;
    let d_avg = specimen.material.grains.mean_diameter();
    let rho = specimen.report.grain_density;
    let w = &mut specimen.world;
    let rig = build_rig(w, specimen.material.wall, walled);
    let (min, max) = w.particles.bounds();
    let (width_start, height_start) = (max.x - min.x, max.y - min.y);
    let v_load = 0.5 * s.strain_rate * height_start;
    let v_max = V_LIMIT_FACTOR * v_load;
    let servo =
        |walls, target| Servo { walls, target, alpha: s.servo_alpha, v_max, tolerance: SERVO_TOLERANCE };
    let axial_target = if confined { s.confinement } else { s.seating_stress };
    let axial = servo(vec![(rig.bottom, DVec2::NEG_Y), (rig.top, DVec2::Y)], axial_target);
    let lateral = rig.lateral.map(|(l, r)| servo(vec![(l, DVec2::NEG_X), (r, DVec2::X)], s.confinement));
    let mut membrane = (confined && !walled).then(|| Membrane::new(d_avg));
    // The membrane is glued to the grains of the faces as they are at the start, like a
    // jacket; its forces follow those grains every step, at `pressure`.
    if let Some(m) = membrane.as_mut() {
        m.relocate(w, w.walls[rig.bottom].a.y, w.walls[rig.top].a.y);
    }
    let mut hold = |w: &mut World, pressure: f64| {
        if let Some(m) = membrane.as_mut() {
            let (bottom, top) = (w.walls[rig.bottom].a.y, w.walls[rig.top].a.y);
            m.apply(w, pressure, bottom, top);
        }
    };
    super::extent::enclose(w)?;
    let mut cracks = Cracks::new(w, s.acoustic.as_ref(), &specimen.material, &specimen.report);

    // Seating: servo every wall pair to its target until at target and in equilibrium.
    let seating = Seating {
        check_every: SEAT_CHECK,
        max_steps: s.seating_max_steps,
        check_at_cap: false,
        ratio_limit: s.seating_ratio,
    };
    // The membrane follows the platen stress up to σ3, as a cell's pressure is raised with
    // the axial load: applied at once, σ3 would strike the free specimen as a shock.
    let mut platen_stress = 0.0f64;
    let seated = seating.run(w, &mut cracks, progress, |w, _| {
        hold(w, platen_stress.clamp(0.0, s.confinement));
        w.cycle()?;
        let dt = w.dt()?;
        let h = rig.height(w);
        let width = rig.lateral_gap(w).unwrap_or(width_start);
        let sa = axial.update(w, &[width, width], dt);
        platen_stress = sa;
        let sl = lateral.as_ref().map(|l| l.update(w, &[h, h], dt));
        Ok((sa, axial.at_target(sa) && sl.is_none_or(|x| lateral.as_ref().is_some_and(|l| l.at_target(x)))))
    })?;
    cracks.take(w);

    // Loading: zero the strains, close the platens at ½ ε̇ H0 each.
    let h0 = rig.height(w);
    let gauge = (!walled).then(|| Gauge::new(w, d_avg));
    let lateral_length = |w: &World| match (&gauge, rig.lateral_gap(w)) {
        (_, Some(gap)) => gap,
        (Some(g), None) => g.distance(w),
        (None, None) => unreachable!("a test has lateral walls or a gauge"),
    };
    let l0 = lateral_length(w);
    let (wmin, wmax) = w.particles.bounds();
    let width0 = rig.lateral_gap(w).unwrap_or(wmax.x - wmin.x);
    let regions = circles(width0, h0);
    let v = 0.5 * s.strain_rate * h0;
    w.walls[rig.bottom].velocity = DVec2::new(0.0, v);
    w.walls[rig.top].velocity = DVec2::new(0.0, -v);
    let (step0, time0) = (w.step, w.time);
    let mut history = History::new(&COLUMNS);
    let t = w.params.thickness;

    // Stresses and strains now: (ε_a, ε_r, σ_a, σ_r).
    let state = |w: &World| {
        let ea = (h0 - rig.height(w)) / h0;
        let er = (l0 - lateral_length(w)) / l0;
        // Loaded length of the platens: the lateral walls' gap, or the initial width grown
        // with the gauge strain.
        let width = rig.lateral_gap(w).unwrap_or(width0 * (1.0 - er));
        let sa = 0.5 * (w.walls[rig.bottom].force.dot(DVec2::NEG_Y) + w.walls[rig.top].force.dot(DVec2::Y))
            / (width * t);
        // The membrane applies σ3 exactly; walls are measured.
        let sr = rig.lateral.map_or(s.confinement, |(l, r)| {
            let h = rig.height(w);
            0.5 * (w.walls[l].force.dot(DVec2::NEG_X) + w.walls[r].force.dot(DVec2::X)) / (h * t)
        });
        (ea, er, sa, sr)
    };
    let record = |w: &World, history: &mut History, counts: &CrackCounts| {
        let (ea, er, sa, sr) = state(w);
        let (ca, cr) = circle_stress(w, &regions);
        history.push(vec![
            (w.step - step0) as f64,
            w.time - time0,
            ea,
            er,
            ea + er,
            sa,
            sr,
            sa - sr,
            ca,
            counts.total as f64,
            counts.tension as f64,
            counts.shear as f64,
            measure::kinetic_energy(w),
            measure::strain_energy(w),
            measure::unbalanced_ratio(w),
            cr,
        ]);
    };
    record(w, &mut history, &cracks.counts);
    let start_dev = {
        let (_, _, sa, sr) = state(w);
        sa - sr
    };
    // Tracked every step, with the step and axial strain it was reached at.
    let mut peak = Peak::above(f64::NEG_INFINITY, (0u64, 0.0));
    loop {
        hold(w, s.confinement);
        // The platens close at ±v: the mean flow the damping is measured from.
        let (yb, yt) = (w.walls[rig.bottom].a.y, w.walls[rig.top].a.y);
        damping_frame::axial_flow(w, End { y: yb, v }, End { y: yt, v: -v });
        cracks.cycle(w)?;
        let k = w.step - step0;
        if let Some(l) = &lateral {
            let dt = w.dt()?;
            let h = rig.height(w);
            l.update(w, &[h, h], dt);
        }
        let (ea, _, sa, sr) = state(w);
        let dev = sa - sr;
        peak.update(dev, (w.step, ea));
        // A peak counts once it is well above the seating stress, where failure must be.
        let failed = peak.value > start_dev + 10.0 * s.seating_stress && peak.fallen_to(dev, s.post_peak);
        let done = failed || ea >= s.max_strain;
        if k.is_multiple_of(s.record_every) || done {
            cracks.take(w);
            record(w, &mut history, &cracks.counts);
            let fraction = Some((ea / s.max_strain).clamp(0.0, 1.0));
            progress(Progress {
                phase: "loading",
                step: k,
                stress: dev,
                cracks: &cracks.events,
                fraction,
                world: w,
            });
            super::interrupt::check(w)?;
        }
        if done {
            break;
        }
    }
    damping_frame::clear(w);
    let steps = w.step - step0;
    let dt = w.dt()?;

    // Elastic constants from the recorded deviator curve.
    let col = |name| history.column(name).expect("a history column");
    let (dev, ea, er) = (col("deviator_stress_pa"), col("axial_strain"), col("lateral_strain"));
    let (lo, hi) = s.modulus_range;
    let nan = f64::NAN;
    let mut moduli = BTreeMap::new();
    moduli.insert(
        "youngs_modulus_tangent_pa".into(),
        elastic::tangent_modulus_at(&dev, &ea, 0.5).unwrap_or(nan),
    );
    moduli.insert("youngs_modulus_secant_pa".into(), elastic::secant_fit(&dev, &ea, lo, hi).unwrap_or(nan));
    moduli.insert("poissons_ratio".into(), elastic::poissons_ratio(&er, &ea, &dev, lo, hi).unwrap_or(nan));

    // Quasi-static: KE/SE between half the peak and the peak, over the rows up to the
    // peak's step (the peak itself may fall between rows).
    let (peak_step, strain_at_peak) = peak.at;
    let peak_k = (peak_step - step0) as f64;
    let to_peak = history.rows.partition_point(|r| r[0] <= peak_k);
    let ratio = kinetic_ratio_before_peak(&history.rows[..to_peak], 7, peak.value, 12, 13);
    let peak = peak.value;
    let sigma1 = s.confinement + peak;
    let quasi_static = QuasiStatic::judge(inertial_number(s.strain_rate, d_avg, rho, sigma1), ratio);

    let mut conditions = BTreeMap::new();
    conditions.insert("confinement_pa".into(), s.confinement);
    conditions.insert("strain_rate_per_s".into(), s.strain_rate);
    conditions.insert("membrane".into(), if confined && !walled { 1.0 } else { 0.0 });
    conditions.insert("peak_deviator_pa".into(), peak);
    conditions.insert("axial_strain_at_peak".into(), strain_at_peak);
    conditions.insert("seating_steps".into(), seated.steps as f64);
    conditions.insert("seating_converged".into(), if seated.converged { 1.0 } else { 0.0 });
    conditions.insert("final_axial_strain".into(), ea.last().copied().unwrap_or(nan));
    let summary = Summary {
        test: if confined { "biaxial" } else { "ucs" }.into(),
        seed: specimen.report.seed,
        peak_strength_pa: sigma1,
        moduli,
        conditions,
        cracks: cracks.counts,
        cracks_before_peak: cracks.up_to(peak_step),
        steps,
        timestep_s: dt,
        wall_clock_s: started.elapsed().as_secs_f64(),
        quasi_static,
    };
    Ok(cracks.into_outcome(summary, history, specimen))
}

/// Runs one test per confining stress in `sigma3`, each on a fresh clone of `specimen` (a
/// strength envelope needs ≥ 3 confinements, brief §4.1).
pub fn run_confinements(
    specimen: &Specimen,
    s: &CompressionSettings,
    sigma3: &[f64],
    progress: &mut dyn FnMut(Progress),
) -> Result<Vec<Outcome>, EngineError> {
    sigma3
        .iter()
        .map(|&c| run(specimen.clone(), &CompressionSettings { confinement: c, ..*s }, &mut *progress))
        .collect()
}
