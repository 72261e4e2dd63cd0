//! The Brazilian (diametral compression) test: fistPkg `dc.fis` (brief §4.2). A disc is
//! squeezed between two flat platens that approach at a constant rate until the force has
//! dropped after its peak; the indirect tensile strength follows from the peak force.

use super::damping_frame::End;
use super::loading::{Record, ToFailure};
use super::outcome::{Outcome, Progress, Summary};
use super::record::{Cracks, History};
use super::seating::Seating;
use super::servo::Servo;
use super::split_origin::split_origin;
use crate::acoustic::AcousticSettings;
use crate::check::{check, fraction, positive, record_every, wrong_shape};
use crate::shape::Shape;
use crate::specimen::Specimen;
use glam::DVec2;
use rockdem_engine::{EngineError, LinearProps, Wall, World, measure};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::time::Instant;

/// History columns of the Brazilian test, units in the names.
pub const COLUMNS: [&str; 10] = [
    "step",
    "time_s",
    "platen_displacement_m",
    "axial_force_n",
    "tensile_stress_pa",
    "cracks_total",
    "cracks_tension",
    "cracks_shear",
    "kinetic_energy_j",
    "strain_energy_j",
];

/// Settings of the Brazilian test.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BrazilianSettings {
    /// Nominal strain rate ε̇ (1/s): each platen moves at `½ ε̇ D` (fistPkg `dc.fis`).
    pub strain_rate: f64,
    /// The test stops once the force has fallen to this fraction of its peak (fistPkg
    /// examples 0.8).
    pub post_peak: f64,
    /// The loading jaws.
    pub jaws: Jaws,
    /// Width of flat platens (m); `None` for the disc diameter (fistPkg example w = D).
    pub platen_width: Option<f64>,
    /// Friction coefficient of the platen contacts (the platens' other properties are the
    /// material's wall properties). Not zero: a bumpy disc squeezed between frictionless
    /// flat platens is in unstable equilibrium, like an ellipse pressed along its long axis;
    /// measured on a 28 mm synthetic-rock disc, it rolled out of load at 20 % of the peak,
    /// dumping its strain energy into spin, and kept doing so. Friction at both platens
    /// forbids the rotation, as in the lab (steel on rock, μ ≈ 0.5).
    pub platen_friction: f64,
    /// Platen stress of seating (Pa): small, so that the disc can roll into equilibrium
    /// before it is loaded.
    pub seating_stress: f64,
    /// Unbalanced-force ratio that ends seating (fistPkg `dc_ARatLimit` 1e-5).
    pub seating_ratio: f64,
    /// Step cap of seating; the test goes on from wherever seating got to.
    pub seating_max_steps: u64,
    /// Steps between history rows (and between the stop checks).
    pub record_every: u64,
    /// Safety stop: the test ends when the platen closure reaches this fraction of D even
    /// without a post-peak drop.
    pub max_strain: f64,
    /// The acoustic-emission mode (`[ae]`), off by default.
    pub acoustic: Option<AcousticSettings>,
}

impl Default for BrazilianSettings {
    /// ε̇ = 1 /s (measured, synthetic rock, dt ≈ 1e-7 s): a 28 mm disc peaks at a closure of
    /// 2e-3 D after 2.0e4 steps and ends at 2.2e4; a 50 mm disc (2,085 grains) peaks at
    /// 3.5e-3 D and ends at 3.7e4 steps. The inertial number is 3e-5, far below 1e-3
    /// (brief §2.6); the 50 mm disc's pre-peak crack bursts still reach KE/SE ≈ 5 %, so a
    /// careful run should halve the rate (`--check-rate`).
    fn default() -> Self {
        BrazilianSettings {
            strain_rate: 1.0,
            post_peak: 0.8,
            jaws: Jaws::Curved,
            platen_width: None,
            platen_friction: 0.5,
            seating_stress: 20e3,
            seating_ratio: 1e-5,
            seating_max_steps: 20_000,
            record_every: 10,
            max_strain: 0.02,
            acoustic: None,
        }
    }
}

impl BrazilianSettings {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), EngineError> {
        positive("strain_rate", self.strain_rate)?;
        fraction("post_peak", self.post_peak)?;
        if let Some(w) = self.platen_width {
            positive("platen_width", w)?;
            let flat = self.jaws == Jaws::Flat;
            check("platen_width", w, flat, "no width with curved jaws, whose width is 1.5 R (or flat jaws)")?;
        }
        let mu = self.platen_friction;
        check("platen_friction", mu, mu >= 0.0, "a friction coefficient ≥ 0")?;
        positive("seating_stress", self.seating_stress)?;
        positive("seating_ratio", self.seating_ratio)?;
        record_every(self.record_every)?;
        positive("max_strain", self.max_strain)?;
        self.acoustic.as_ref().map_or(Ok(()), AcousticSettings::validate)
    }
}

/// How the disc is loaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Jaws {
    /// Flat platens (fistPkg `dc.fis`, ASTM D3967). A carved disc touches them at one or
    /// two grains, which can crush before the disc splits: measured on the 50 mm
    /// synthetic-rock disc, seed 1 failed at 0.84 MPa with every crack within 5 mm of a
    /// platen, seed 2 split at 1.55 MPa.
    Flat,
    /// Curved jaws of radius 1.5 × the disc radius, the ISRM suggested method (ISRM 1978,
    /// "Suggested methods for determining tensile strength of rock materials", Int. J. Rock
    /// Mech. Min. Sci. 15, 99–103): the load spreads over a contact arc of about 10° at
    /// failure, so the disc splits from its centre. Each jaw is a polyline of
    /// [`JAW_SEGMENTS`] chords spanning ±[`JAW_HALF_ANGLE`] of the jaw's circle.
    Curved,
}

/// Chords per curved jaw: 1.2 mm each on a 50 mm disc, about one grain.
pub const JAW_SEGMENTS: usize = 32;

/// Half the angle a curved jaw spans on its own circle (rad): 30°, a jaw as wide as 1.5 R.
pub const JAW_HALF_ANGLE: f64 = PI / 6.0;

/// Jaw radius over disc radius (ISRM 1978).
pub const JAW_RADIUS_RATIO: f64 = 1.5;

/// The indirect (Brazilian) tensile strength `σt = 2F/(π D t)` (Pa) of a disc of diameter D
/// and thickness t under the diametral force F: the tensile stress at the disc centre of
/// the elastic solution for two opposite line loads (Hondros; brief §4.2, ISRM).
pub fn brazilian_strength(force: f64, diameter: f64, thickness: f64) -> f64 {
    2.0 * force / (PI * diameter * thickness)
}

/// Runs a Brazilian test on a disc specimen: platens tangent to the top and bottom grains,
/// seating to equilibrium, then loading at `½ ε̇ D` per platen until the force falls to
/// `post_peak` × its peak (or the closure reaches `max_strain`·D).
pub fn run(
    specimen: Specimen,
    s: &BrazilianSettings,
    progress: &mut dyn FnMut(Progress),
) -> Result<Outcome, EngineError> {
    let start = Instant::now();
    s.validate()?;
    let Shape::Disc { diameter } = specimen.shape else {
        return Err(wrong_shape("a disc specimen for the Brazilian test"));
    };
    let mut specimen = specimen;
    let w = &mut specimen.world;
    let t = w.params.thickness;
    let props = LinearProps { friction: s.platen_friction, ..specimen.material.wall };
    let (bottom, top, width) = match s.jaws {
        Jaws::Flat => {
            let width = s.platen_width.unwrap_or(diameter);
            (flat_platen(w, width, -1.0, props), flat_platen(w, width, 1.0, props), width)
        }
        Jaws::Curved => {
            let radius = JAW_RADIUS_RATIO * 0.5 * diameter;
            let width = 2.0 * radius * JAW_HALF_ANGLE.sin();
            (curved_jaw(w, radius, -1.0, props), curved_jaw(w, radius, 1.0, props), width)
        }
    };

    // Seating: the platens are servoed to a small stress until the disc is in equilibrium.
    // A disc between frictionless flat platens is in equilibrium only when the top and
    // bottom contact resultants lie on one vertical line; seated at one grain each, it rolls
    // under load, dumping its strain energy into motion. Seating lets it roll into place at a
    // negligible force.
    let v = 0.5 * s.strain_rate * diameter;
    let walls: Vec<_> =
        bottom.iter().map(|&k| (k, DVec2::NEG_Y)).chain(top.iter().map(|&k| (k, DVec2::Y))).collect();
    // The servo's stress is the mean over its walls of force/(length·t): with each jaw's
    // width shared among its segments it is the jaw force over width·t, as for a platen.
    let lengths = vec![width / bottom.len() as f64; walls.len()];
    let servo = Servo { walls, target: s.seating_stress, alpha: 0.5, v_max: 20.0 * v, tolerance: 1e-2 };
    super::extent::enclose(w)?;
    let mut cracks = Cracks::new(w, s.acoustic.as_ref(), &specimen.material, &specimen.report);
    // Checked every record step; seating runs in whole record steps, so the cap is rounded up.
    let seating = Seating {
        check_every: s.record_every,
        max_steps: s.seating_max_steps.checked_next_multiple_of(s.record_every).unwrap_or(u64::MAX),
        check_at_cap: false,
        ratio_limit: s.seating_ratio,
    };
    let seated = seating.run(w, &mut cracks, progress, |w, _| {
        let dt = w.dt()?;
        let stress = servo.update(w, &lengths, dt);
        w.cycle()?;
        Ok((stress, servo.at_target(stress)))
    })?;

    // Loading.
    for (&k, sign) in bottom.iter().map(|k| (k, 1.0)).chain(top.iter().map(|k| (k, -1.0))) {
        w.walls[k].velocity = DVec2::new(0.0, sign * v);
    }
    let (b, tp) = (bottom[0], top[0]);
    let (disp0_b, disp0_t) = (w.walls[b].disp.y, w.walls[tp].disp.y);
    let time0 = w.time;
    let mut history = History::new(&COLUMNS);
    let loading =
        ToFailure { record_every: s.record_every, post_peak: s.post_peak, max_strain: s.max_strain };
    // The jaws close at ±v on the disc's top and bottom: the mean flow of the disc.
    let flow = (End { y: -0.5 * diameter, v }, End { y: 0.5 * diameter, v: -v });
    let failed = loading.run(w, &mut cracks, &mut history, progress, flow, |w, steps, counts| {
        let closure = (w.walls[b].disp.y - disp0_b) - (w.walls[tp].disp.y - disp0_t);
        let force = axial_force(w, &bottom, &top);
        let stress = brazilian_strength(force, diameter, t);
        let row = vec![
            steps as f64,
            w.time - time0,
            closure,
            force,
            stress,
            counts.total as f64,
            counts.tension as f64,
            counts.shear as f64,
            measure::kinetic_energy(w),
            measure::strain_energy(w),
        ];
        Record { row, stress, strain: closure / diameter }
    })?;

    let row = &history.rows[failed.peak.at.index];
    let peak_force = row[3];
    let sigma_t = failed.peak.value;
    let dt = w.dt()?;
    let quasi_static = failed.quasi_static(&history, 4, s.strain_rate, w, specimen.report.grain_density);
    let mut conditions = BTreeMap::new();
    conditions.insert("strain_rate_per_s".into(), s.strain_rate);
    conditions.insert("diameter_m".into(), diameter);
    conditions.insert("thickness_m".into(), t);
    conditions.insert("curved_jaws".into(), if s.jaws == Jaws::Curved { 1.0 } else { 0.0 });
    conditions.insert("platen_width_m".into(), width);
    conditions.insert("platen_friction".into(), s.platen_friction);
    conditions.insert("seating_stress_pa".into(), s.seating_stress);
    conditions.insert("peak_force_n".into(), peak_force);
    conditions.insert("platen_displacement_at_peak_m".into(), row[2]);
    conditions.insert("seating_steps".into(), seated.steps as f64);
    conditions.insert("seating_ratio".into(), seated.ratio);
    conditions.insert("post_peak_reached".into(), if failed.post_peak_reached { 1.0 } else { 0.0 });
    conditions.insert("grains".into(), w.particles.len() as f64);
    let cracks_before_peak = failed.peak.at.cracks;
    if let Some(o) = split_origin(&cracks.events, cracks_before_peak, DVec2::ZERO, 0.5 * diameter) {
        conditions.insert("split_origin_along_over_r".into(), o.along);
        conditions.insert("split_origin_across_over_r".into(), o.across);
        conditions.insert("central_split".into(), if o.central { 1.0 } else { 0.0 });
    }
    let summary = Summary {
        test: "brazilian".into(),
        seed: specimen.report.seed,
        peak_strength_pa: sigma_t,
        moduli: BTreeMap::new(),
        conditions,
        cracks: cracks.counts,
        cracks_before_peak,
        steps: failed.steps,
        timestep_s: dt,
        wall_clock_s: start.elapsed().as_secs_f64(),
        quasi_static,
    };
    Ok(cracks.into_outcome(summary, history, specimen))
}

/// Diametral force `½(F_top − F_bottom)` from the forces of the discs on the walls of each
/// jaw, compression positive (fistPkg writes `½(F_bottom − F_top)` with its platen forces,
/// which act the other way).
fn axial_force(w: &World, bottom: &[usize], top: &[usize]) -> f64 {
    let sum = |jaw: &[usize]| jaw.iter().map(|&k| w.walls[k].force.y).sum::<f64>();
    0.5 * (sum(top) - sum(bottom))
}

/// A flat platen of `width` tangent to the lowest (`side` −1) or highest (+1) grain.
fn flat_platen(w: &mut World, width: f64, side: f64, props: LinearProps) -> Vec<usize> {
    let p = &w.particles;
    // side·y of the outermost grain edge on that side.
    let reach = (0..p.len()).map(|i| side * p.pos[i].y + p.radius[i]).fold(f64::MIN, f64::max);
    let (a, b) =
        (DVec2::new(side * 0.5 * width, side * reach), DVec2::new(-side * 0.5 * width, side * reach));
    vec![w.add_wall(Wall::new(a, b, props))]
}

/// Adds a curved jaw of `radius` below (`side` −1) or above (+1) the disc, as close as it
/// can come without overlapping a grain, and returns its walls. Its circle's centre sits on
/// the vertical axis, on the far side of the disc, and the chord vertices lie on a circle
/// larger by the sagitta, so that no chord cuts inside the jaw's circle.
pub fn curved_jaw(w: &mut World, radius: f64, side: f64, props: LinearProps) -> Vec<usize> {
    let p = &w.particles;
    // Centre height: the nearest to the disc (the lowest for the bottom jaw) whose circle
    // still holds every grain; −side·y is the height measured towards the disc.
    let nearest = (0..p.len())
        .map(|i| -side * p.pos[i].y + ((radius - p.radius[i]).powi(2) - p.pos[i].x.powi(2)).max(0.0).sqrt())
        .fold(f64::MAX, f64::min);
    let centre = -side * nearest;
    let step = 2.0 * JAW_HALF_ANGLE / JAW_SEGMENTS as f64;
    let chord = 2.0 * radius * (0.5 * step).sin();
    let vertex_radius = radius + chord * chord / (8.0 * radius);
    // Angles from the jaw's low point, taken so each wall's a → b runs with the disc on its
    // left (the same sense as the flat platens).
    let vertex = |j: usize| {
        let a = -JAW_HALF_ANGLE + j as f64 * step;
        DVec2::new(-side * vertex_radius * a.sin(), centre + side * vertex_radius * a.cos())
    };
    (0..JAW_SEGMENTS).map(|j| w.add_wall(Wall::new(vertex(j), vertex(j + 1), props))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_are_named() {
        let bad = BrazilianSettings { post_peak: 1.5, ..Default::default() };
        assert!(matches!(bad.validate(), Err(EngineError::InvalidParameter { name: "post_peak", .. })));
        let bad = BrazilianSettings { platen_width: Some(0.0), jaws: Jaws::Flat, ..Default::default() };
        assert!(matches!(bad.validate(), Err(EngineError::InvalidParameter { name: "platen_width", .. })));
        let curved = BrazilianSettings { platen_width: Some(0.05), ..Default::default() };
        assert!(matches!(curved.validate(), Err(EngineError::InvalidParameter { name: "platen_width", .. })));
        assert!(BrazilianSettings { jaws: Jaws::Flat, ..curved }.validate().is_ok());
        assert!(BrazilianSettings::default().validate().is_ok());
    }
}
