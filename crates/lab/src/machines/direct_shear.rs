//! Direct shear of a split shear box under constant normal load (CNL) or constant normal
//! stiffness (CNS) (brief §4.4: fistPkg has no shear test, so this is the brief's proposed
//! design, informed by the PFC shear-band model's normal-stress servo and by Bahaaddini et
//! al. 2013).
//!
//! Stages: the six box walls are put just touching the specimen; the top wall is servoed to
//! σn until the stress is at target and the model is in equilibrium (seating); the lower box
//! then moves in +x at the shear velocity while the upper box is held horizontally and the
//! top wall keeps servoing σn (CNL) or σn0 + k·δn (CNS).

use super::damping_frame;
use super::outcome::{Outcome, Progress, Summary};
use super::peak::Peak;
use super::quasi_static::{QuasiStatic, inertial_number};
use super::record::{Cracks, History, kinetic_ratio_before_peak};
use super::seating::Seating;
use super::servo::Servo;
use crate::acoustic::AcousticSettings;
use crate::check::{check, fraction, wrong_shape};
use crate::shape::{Shape, Zone};
use crate::specimen::Specimen;
use glam::DVec2;
use rockdem_engine::{EngineError, Wall, World, measure};
use std::collections::BTreeMap;
use std::time::Instant;

/// The servo's wall-velocity limit as a multiple of the shear velocity: fistPkg limits its
/// servo to 20 × the loading velocity (brief §2.7), fast enough to follow dilation, which
/// moves the top wall at most at `v_s·tan ψ`.
pub const SERVO_VELOCITY_FACTOR: f64 = 20.0;
/// Steps between unbalanced-ratio checks while seating, when recording is sparser.
const SEATING_CHECK: u64 = 100;
/// A post-peak stop needs a peak of at least this fraction of σn, so that noise in the first
/// records cannot end the test.
const MIN_PEAK_FOR_STOP: f64 = 0.1;
/// The post-peak speed-up starts once τ has fallen to this fraction of its peak: far enough
/// past the peak that the peak, and CI and CD before it, were all read at the shear velocity.
pub const SPEED_UP_DROP: f64 = 0.8;

/// History columns of a direct shear test, units in the names.
pub const COLUMNS: [&str; 17] = [
    "step",
    "time_s",
    "shear_displacement_m",
    "normal_displacement_m",
    "shear_stress_pa",
    "shear_stress_nominal_pa",
    "normal_stress_pa",
    "normal_stress_target_pa",
    "shear_force_upper_n",
    "shear_force_lower_n",
    "cracks_total",
    "cracks_tension",
    "cracks_shear",
    "kinetic_energy_j",
    "kinetic_energy_relative_j",
    "strain_energy_j",
    "normal_stress_error_max",
];

/// How a direct shear test is run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DirectShearSettings {
    /// Normal stress σn (CNL) or the initial σn0 (CNS), compression positive (Pa).
    pub normal_stress: f64,
    /// CNS normal stiffness k (Pa/m): the target is `σn0 + k·δn`, δn the upward motion of
    /// the top wall since the start of shearing (dilation positive). `None`: CNL.
    pub normal_stiffness: Option<f64>,
    /// Velocity of the lower box in +x (m/s).
    pub shear_velocity: f64,
    /// Velocity the lower box speeds up to (m/s), ramped over `ramp_steps`, once τ has fallen
    /// to [`SPEED_UP_DROP`] of its peak. The peak and the thresholds need a quasi-static
    /// rate; the long slide to the residual strength, a broken block's friction, does not need
    /// it as much. `None` (or the shear velocity itself): the shear velocity throughout.
    pub post_peak_velocity: Option<f64>,
    /// Gap between the upper and lower boxes' side walls at the split plane (m). `None`:
    /// 0.5·D_avg, the lower end of the brief's 0.5–1 D_avg, enough that grains cannot jam
    /// between the wall ends (Bahaaddini et al. 2013) while the shear zone stays narrow.
    pub box_gap: Option<f64>,
    /// Shearing stops at this displacement of the lower box (m). `None`: 0.1·W (brief §4.4).
    pub max_shear_displacement: Option<f64>,
    /// Fraction α of the stress error the servo removes per update (fistPkg 0.5).
    pub servo_alpha: f64,
    /// Steps over which the lower box's velocity ramps up linearly from 0 to the shear
    /// velocity: a sudden start sends a shock through the specimen whose kinetic energy
    /// spoils the quasi-static check and the normal-stress control.
    pub ramp_steps: u64,
    /// Steps between servo updates (1: every step, as fistPkg's servo).
    pub servo_every: u64,
    /// Steps between history records.
    pub record_every: u64,
    /// Seating ends when σn is at target (1e-2) and the unbalanced ratio is at most this
    /// (fistPkg 1e-5).
    pub seating_ratio: f64,
    /// Seating ends after this many steps even if the ratio was not reached (reported as
    /// `seating_unbalanced_ratio`).
    pub seating_max_steps: u64,
    /// Stop when τ ≤ f·τ_peak after the peak; `None`: run to the maximum displacement.
    pub post_peak: Option<f64>,
    /// The acoustic-emission mode (`[ae]`), off by default.
    pub acoustic: Option<AcousticSettings>,
}

impl Default for DirectShearSettings {
    /// 1 MPa CNL at 0.0625 m/s to 20 % past the peak, then 0.25 m/s. Measured on the main
    /// example (calibrated synthetic rock, 100 × 50 mm, σn = 0.51 MPa, seed 1, damped in the
    /// boxes' frames), the peak is 2.353, 2.400, 2.677 and 2.717 MPa at 0.25, 0.125, 0.0625
    /// and 0.03125 m/s: 0.0625 m/s is the fastest rate whose peak moves by less than 2 % at
    /// half of it. The time step on the synthetic rock is ≈ 8.4e-8 s, so the 0.3 mm to 20 %
    /// past the peak take ~60k steps, and the rest of 5 mm at 0.25 m/s ~220k.
    fn default() -> Self {
        DirectShearSettings {
            normal_stress: 1e6,
            normal_stiffness: None,
            shear_velocity: 0.0625,
            post_peak_velocity: Some(0.25),
            box_gap: None,
            max_shear_displacement: None,
            servo_alpha: 0.5,
            ramp_steps: 2000,
            servo_every: 1,
            record_every: 100,
            seating_ratio: 1e-5,
            seating_max_steps: 50_000,
            post_peak: None,
            acoustic: None,
        }
    }
}

impl DirectShearSettings {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), EngineError> {
        check("normal_stress", self.normal_stress, self.normal_stress > 0.0, "a stress > 0")?;
        if let Some(k) = self.normal_stiffness {
            check("normal_stiffness", k, k >= 0.0, "a stiffness >= 0 (Pa/m)")?;
        }
        check("shear_velocity", self.shear_velocity, self.shear_velocity > 0.0, "a velocity > 0")?;
        if let Some(v) = self.post_peak_velocity {
            check("post_peak_velocity", v, v > 0.0 && v.is_finite(), "a velocity > 0")?;
        }
        if let Some(g) = self.box_gap {
            check("box_gap", g, g > 0.0, "a length > 0")?;
        }
        if let Some(d) = self.max_shear_displacement {
            check("max_shear_displacement", d, d > 0.0, "a length > 0")?;
        }
        let a = self.servo_alpha;
        check("servo_alpha", a, a > 0.0 && a <= 1.0, "a fraction in (0, 1]")?;
        check("servo_every", self.servo_every as f64, self.servo_every >= 1, "at least 1 step")?;
        check("record_every", self.record_every as f64, self.record_every >= 1, "at least 1 step")?;
        check("seating_ratio", self.seating_ratio, self.seating_ratio > 0.0, "a ratio > 0")?;
        if let Some(f) = self.post_peak {
            fraction("post_peak", f)?;
        }
        self.acoustic.as_ref().map_or(Ok(()), AcousticSettings::validate)
    }
}

/// The CNS normal-stress target `σn0 + k·δn` (Pa), δn the dilation (m, upward positive) and
/// k the normal stiffness (Pa/m): the rock around a joint resists its opening like a spring.
pub fn cns_target(sigma_n0: f64, k: f64, dilation: f64) -> f64 {
    sigma_n0 + k * dilation
}

/// The split shear box around a specimen: six walls and where they are, so the geometry can
/// be checked before a run. Indices are those the walls get in the specimen's world.
#[derive(Clone, Debug, PartialEq)]
pub struct ShearBox {
    /// The walls, in index order from `first`.
    pub walls: Vec<Wall>,
    /// Index of the first wall in the world (the specimen's walls come before).
    pub first: usize,
    /// Bottom wall (lower box).
    pub bottom: usize,
    /// Lower box, left side wall.
    pub lower_left: usize,
    /// Lower box, right side wall.
    pub lower_right: usize,
    /// Top wall (upper box; servoed).
    pub top: usize,
    /// Upper box, left side wall.
    pub upper_left: usize,
    /// Upper box, right side wall.
    pub upper_right: usize,
    /// Nominal contact length W (the shape's width) (m).
    pub width: f64,
    /// Height H of the shape (m).
    pub height: f64,
    /// The split plane's y (m).
    pub split_plane_y: f64,
    /// Gap between the side walls' ends at the split plane (m).
    pub gap: f64,
    /// Maximum shear displacement (m).
    pub max_shear_displacement: f64,
    /// Bounding box of the discs, radii included: lower-left and upper-right corners (m).
    pub bounds: (DVec2, DVec2),
}

impl ShearBox {
    /// Walls of the lower box, which moves in +x.
    pub fn lower(&self) -> [usize; 3] {
        [self.bottom, self.lower_left, self.lower_right]
    }

    /// Walls of the upper box, held horizontally and moving vertically with the top wall.
    pub fn upper(&self) -> [usize; 3] {
        [self.top, self.upper_left, self.upper_right]
    }
}

/// Builds the shear box of a shear-block specimen. The walls just touch the outermost grains
/// (bounding box of the discs with their radii; of each half's discs for the side walls), so
/// seating starts without overlap. Side
/// walls reach 2·r_max beyond the top and bottom walls, and these 2·r_max beyond the sides
/// (plus the maximum shear displacement on the +x side), so no grain escapes at a corner
/// while the lower box moves.
pub fn shear_box(specimen: &Specimen, s: &DirectShearSettings) -> Result<ShearBox, EngineError> {
    let Shape::ShearBlock { width, height } = specimen.shape else {
        return Err(wrong_shape("a shear-block specimen (--shape shear-block:WxH)"));
    };
    let p = &specimen.world.particles;
    if p.is_empty() {
        return Err(EngineError::InvalidParameter { name: "particles", value: 0.0, expected: "a specimen" });
    }
    let bounds = |zone: Option<Zone>| {
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        for ((&x, &r), &z) in p.pos.iter().zip(&p.radius).zip(&specimen.zones) {
            if zone.is_none_or(|zone| zone == z) {
                lo = lo.min(x - DVec2::splat(r));
                hi = hi.max(x + DVec2::splat(r));
            }
        }
        (lo, hi)
    };
    let (lo, hi) = bounds(None);
    // Each half's side walls touch that half's outermost grains, so the lower box pushes
    // its half from the first step instead of travelling through a gap.
    let (lower_lo, lower_hi) = bounds(Some(Zone::Lower));
    let (upper_lo, upper_hi) = bounds(Some(Zone::Upper));
    let gap = s.box_gap.unwrap_or(p.mean_radius());
    let s_max = s.max_shear_displacement.unwrap_or(0.1 * width);
    let ext = 2.0 * p.max_radius();
    let props = specimen.material.wall;
    let half = 0.5 * gap;
    let wall = |a: (f64, f64), b: (f64, f64)| Wall::new(DVec2::new(a.0, a.1), DVec2::new(b.0, b.1), props);
    let walls = vec![
        wall((lo.x - ext, lo.y), (hi.x + ext + s_max, lo.y)),
        wall((lower_lo.x, lo.y - ext), (lower_lo.x, -half)),
        wall((lower_hi.x, lo.y - ext), (lower_hi.x, -half)),
        wall((lo.x - ext, hi.y), (hi.x + ext + s_max, hi.y)),
        wall((upper_lo.x, half), (upper_lo.x, hi.y + ext)),
        wall((upper_hi.x, half), (upper_hi.x, hi.y + ext)),
    ];
    let first = specimen.world.walls.len();
    Ok(ShearBox {
        walls,
        first,
        bottom: first,
        lower_left: first + 1,
        lower_right: first + 2,
        top: first + 3,
        upper_left: first + 4,
        upper_right: first + 5,
        width,
        height,
        split_plane_y: 0.0,
        gap,
        max_shear_displacement: s_max,
        bounds: (lo, hi),
    })
}

/// Least-squares slope of y on x; NaN with fewer than two distinct x.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    rockdem_analysis::elastic::slope(x, y).unwrap_or(f64::NAN)
}

/// Stiffness-weighted mean vertical velocity of the grains pressing on wall `k`: the wall
/// must move with them to keep its contact forces, whatever the servo corrects on top.
fn pressing_velocity(w: &World, k: usize) -> f64 {
    let p = &w.particles;
    let (mut num, mut den) = (0.0, 0.0);
    for (c, l) in super::servo::wall_contacts(w) {
        if c.j as usize == k && l.force != DVec2::ZERO {
            let kn = c.law.timestep_stiffness().0;
            num += kn * p.vel[c.i as usize].y;
            den += kn;
        }
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// Kinetic energy relative to each grain's box (lower-zone grains relative to the lower
/// box's velocity, upper ones to the upper box's): the rigid translation of the lower half
/// at v_s is not dynamics, and would swamp the quasi-static energy check.
fn relative_kinetic_energy(w: &World, zones: &[Zone], lower: DVec2, upper: DVec2) -> f64 {
    let p = &w.particles;
    let idx: Vec<usize> = (0..p.len()).collect();
    measure::ordered_sum(&idx, |&i| {
        let v = p.vel[i] - if zones[i] == Zone::Lower { lower } else { upper };
        0.5 * p.mass[i] * v.length_squared() + 0.5 * p.inertia[i] * p.spin[i] * p.spin[i]
    })
}

/// Runs a direct shear test on a shear-block specimen: seating to σn, then shearing to the
/// maximum displacement (or the post-peak stop). τ and σn are corrected for the shrinking
/// contact length W − δs (brief §4.4); the nominal τ = F_s/(W·t) is recorded too.
pub fn run(
    specimen: Specimen,
    s: &DirectShearSettings,
    progress: &mut dyn FnMut(Progress),
) -> Result<Outcome, EngineError> {
    let clock = Instant::now();
    s.validate()?;
    let sb = shear_box(&specimen, s)?;
    let mut specimen = specimen;
    let zones = specimen.zones.clone();
    let w = &mut specimen.world;
    for wall in &sb.walls {
        w.add_wall(wall.clone());
    }
    let t = w.params.thickness;
    let v_max = SERVO_VELOCITY_FACTOR * s.shear_velocity;
    let mut servo = Servo {
        walls: vec![(sb.top, DVec2::Y)],
        target: s.normal_stress,
        alpha: s.servo_alpha,
        v_max,
        tolerance: 1e-2,
    };
    // One servo update: fistPkg's proportional servo plus, while shearing, the velocity of
    // the grains pressing on the top wall. The proportional servo alone lags a dilating
    // specimen by v_dilation/G, about 1 MPa at 1 m/s of dilation on a 30 mm box; following
    // the grains removes that lag (measured on a 40 × 20 mm block at 0.25 m/s: the largest
    // recorded σn error up to the peak fell from 2.6 % to 0.15 %). The upper side walls
    // follow the top wall vertically.
    let servo_step = |w: &mut World, servo: &Servo, length: f64, follow: bool| -> Result<f64, EngineError> {
        let dt = w.dt()? * s.servo_every as f64;
        let stress = servo.update(w, &[length], dt);
        let v_follow = if follow { pressing_velocity(w, sb.top) } else { 0.0 };
        let vy = (w.walls[sb.top].velocity.y + v_follow).clamp(-servo.v_max, servo.v_max);
        for k in sb.upper() {
            w.walls[k].velocity = DVec2::new(0.0, vy);
        }
        Ok(stress)
    };
    super::extent::enclose(w)?;
    let mut cracks = Cracks::new(w, s.acoustic.as_ref(), &specimen.material, &specimen.report);

    // Seating: at least one step, checked at the cap too.
    let seating = Seating {
        check_every: s.record_every.min(SEATING_CHECK),
        max_steps: s.seating_max_steps.max(1),
        check_at_cap: true,
        ratio_limit: s.seating_ratio,
    };
    let seated = seating.run(w, &mut cracks, progress, |w, steps| {
        if steps.is_multiple_of(s.servo_every) {
            servo_step(w, &servo, sb.width, false)?;
        }
        w.cycle()?;
        let stress = servo.stress(w, &[sb.width]);
        Ok((stress, servo.at_target(stress)))
    })?;

    // Shearing.
    let ds0 = w.walls[sb.bottom].disp.x;
    let dn0 = w.walls[sb.top].disp.y;
    // The velocity ramps up from rest, and from the shear velocity to the post-peak one once
    // the speed-up has started (at step `speed_up`).
    let ramp = |k: u64| if k >= s.ramp_steps { 1.0 } else { (k + 1) as f64 / s.ramp_steps as f64 };
    let lower_velocity = |steps: u64, speed_up: Option<u64>| {
        let v = ramp(steps) * s.shear_velocity;
        let extra = match (speed_up, s.post_peak_velocity) {
            (Some(k0), Some(vp)) => ramp(steps - k0) * (vp - s.shear_velocity),
            _ => 0.0,
        };
        DVec2::new(v + extra, 0.0)
    };
    let mut speed_up: Option<u64> = None;
    let mut speed_up_displacement = f64::NAN;
    // The lower half starts moving with its box (scaled by the ramp): the quasi-static limit
    // of a slow start, without the inertial transient of accelerating half the specimen from
    // rest, which would dominate the kinetic energy of the early loading.
    let v0 = lower_velocity(0, None);
    for (v, z) in w.particles.vel.iter_mut().zip(&zones) {
        if *z == Zone::Lower {
            *v = v0;
        }
    }
    let mut history = History::new(&COLUMNS);
    let mut steps = 0u64;
    let mut max_err_since_record: f64 = 0.0;
    // The peak shear stress and its history row.
    let mut peak = Peak::above(f64::NEG_INFINITY, 0);
    let mut frames = (DVec2::NAN, DVec2::NAN);
    loop {
        let ds = w.walls[sb.bottom].disp.x - ds0;
        let dn = w.walls[sb.top].disp.y - dn0;
        let length = sb.width - ds;
        let lower_v = lower_velocity(steps, speed_up);
        for k in sb.lower() {
            w.walls[k].velocity = lower_v;
        }
        if steps.is_multiple_of(s.servo_every) {
            servo.target = match s.normal_stiffness {
                Some(k) => cns_target(s.normal_stress, k, dn),
                None => s.normal_stress,
            };
            let stress = servo_step(w, &servo, length, true)?;
            // The first update sees the forces of the last seating step.
            max_err_since_record = max_err_since_record.max(((stress - servo.target) / servo.target).abs());
        }
        let upper_v = DVec2::new(0.0, w.walls[sb.top].velocity.y);
        if frames != (lower_v, upper_v) {
            frames = (lower_v, upper_v);
            damping_frame::boxes(w, &zones, lower_v, upper_v);
        }
        cracks.cycle(w)?;
        steps += 1;
        if !steps.is_multiple_of(s.record_every) {
            continue;
        }
        cracks.take(w);
        let counts = cracks.counts;
        let ds = w.walls[sb.bottom].disp.x - ds0;
        let dn = w.walls[sb.top].disp.y - dn0;
        let length = sb.width - ds;
        let fs_upper: f64 = sb.upper().iter().map(|&k| w.walls[k].force.x).sum();
        let fs_lower: f64 = -sb.lower().iter().map(|&k| w.walls[k].force.x).sum::<f64>();
        let tau = fs_upper / (length * t);
        let sigma_n = w.walls[sb.top].force.y / (length * t);
        history.push(vec![
            w.step as f64,
            w.time,
            ds,
            dn,
            tau,
            fs_upper / (sb.width * t),
            sigma_n,
            servo.target,
            fs_upper,
            fs_lower,
            counts.total as f64,
            counts.tension as f64,
            counts.shear as f64,
            measure::kinetic_energy(w),
            relative_kinetic_energy(w, &zones, lower_v, upper_v),
            measure::strain_energy(w),
            max_err_since_record,
        ]);
        max_err_since_record = 0.0;
        peak.update(tau, history.rows.len() - 1);
        progress(Progress {
            phase: "loading",
            step: steps,
            stress: tau,
            cracks: &cracks.events,
            fraction: Some((ds / sb.max_shear_displacement).clamp(0.0, 1.0)),
            world: w,
        });
        super::interrupt::check(w)?;
        let fallen_to = |f: f64| {
            peak.value > MIN_PEAK_FOR_STOP * s.normal_stress && tau < peak.value && peak.fallen_to(tau, f)
        };
        if let Some(vp) = s.post_peak_velocity
            && speed_up.is_none()
            && fallen_to(SPEED_UP_DROP)
        {
            speed_up = Some(steps);
            speed_up_displacement = ds;
            servo.v_max = SERVO_VELOCITY_FACTOR * vp.max(s.shear_velocity);
        }
        let dropped = s.post_peak.is_some_and(fallen_to);
        if ds >= sb.max_shear_displacement || dropped {
            break;
        }
    }
    for k in sb.lower() {
        w.walls[k].velocity = DVec2::ZERO;
    }
    for k in sb.upper() {
        w.walls[k].velocity = DVec2::ZERO;
    }
    damping_frame::clear(w);
    let timestep_s = w.dt()?;

    // Results.
    let col = |name: &str| history.column(name).unwrap_or_default();
    let (step, ds, dn, tau) =
        (col("step"), col("shear_displacement_m"), col("normal_displacement_m"), col("shear_stress_pa"));
    let err = col("normal_stress_error_max");
    let (peak, tau_peak) = (peak.at, peak.value);
    let peak_step = step.get(peak).copied().unwrap_or(0.0) as u64;
    let half = (0..=peak).find(|&i| tau[i] >= 0.5 * tau_peak).unwrap_or(peak);
    let (mut xs, mut ys) = (vec![0.0], vec![0.0]);
    xs.extend_from_slice(&ds[..=half.min(ds.len().saturating_sub(1))]);
    ys.extend_from_slice(&tau[..=half.min(tau.len().saturating_sub(1))]);
    let shear_stiffness = slope(&xs, &ys);
    let post = (peak + 1).min(ds.len());
    let dilation = slope(&ds[post..], &dn[post..]).atan().to_degrees();
    let ds_end = ds.last().copied().unwrap_or(0.0);
    let tail: Vec<f64> = (0..tau.len()).filter(|&i| ds[i] >= 0.9 * ds_end).map(|i| tau[i]).collect();
    let residual = tail.iter().sum::<f64>() / tail.len() as f64;
    let (sigma, target) = (col("normal_stress_pa"), col("normal_stress_target_pa"));
    let max_err =
        (0..tau.len().min(peak + 1)).fold(0.0f64, |a, i| a.max(((sigma[i] - target[i]) / target[i]).abs()));
    let max_err_step = err.iter().take(peak + 1).fold(0.0f64, |a, &b| a.max(b));
    let ke_ratio = kinetic_ratio_before_peak(&history.rows[..=peak], 4, tau_peak, 14, 15);
    let d_avg = 2.0 * w.particles.mean_radius();
    let inertial =
        inertial_number(s.shear_velocity / sb.height, d_avg, specimen.report.grain_density, tau_peak);

    let mut moduli = BTreeMap::new();
    moduli.insert("shear_stiffness_pa_per_m".to_string(), shear_stiffness);
    moduli.insert("dilation_angle_deg".to_string(), dilation);
    let mut conditions = BTreeMap::new();
    conditions.insert("normal_stress_pa".to_string(), s.normal_stress);
    if let Some(k) = s.normal_stiffness {
        conditions.insert("normal_stiffness_pa_per_m".to_string(), k);
    }
    conditions.insert("shear_velocity_m_per_s".to_string(), s.shear_velocity);
    if let Some(vp) = s.post_peak_velocity {
        conditions.insert("post_peak_velocity_m_per_s".to_string(), vp);
        // NaN when τ never fell to the speed-up drop.
        conditions.insert("speed_up_shear_displacement_m".to_string(), speed_up_displacement);
    }
    conditions.insert("box_gap_m".to_string(), sb.gap);
    conditions.insert("split_plane_y_m".to_string(), sb.split_plane_y);
    conditions.insert("max_normal_stress_error".to_string(), max_err);
    conditions.insert("max_normal_stress_error_per_step".to_string(), max_err_step);
    conditions.insert("residual_shear_stress_pa".to_string(), residual);
    conditions.insert("peak_shear_displacement_m".to_string(), ds.get(peak).copied().unwrap_or(f64::NAN));
    conditions.insert("max_shear_displacement_m".to_string(), sb.max_shear_displacement);
    conditions.insert("seating_steps".to_string(), seated.steps as f64);
    conditions.insert("seating_unbalanced_ratio".to_string(), seated.ratio);
    let summary = Summary {
        test: "direct_shear".into(),
        seed: specimen.report.seed,
        peak_strength_pa: tau_peak,
        moduli,
        conditions,
        cracks: cracks.counts,
        cracks_before_peak: cracks.up_to(peak_step),
        steps,
        timestep_s,
        wall_clock_s: clock.elapsed().as_secs_f64(),
        quasi_static: QuasiStatic::judge(inertial, ke_ratio),
    };
    Ok(cracks.into_outcome(summary, history, specimen))
}
