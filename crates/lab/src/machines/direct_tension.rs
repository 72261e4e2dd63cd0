//! The direct tension test: fistPkg `tt.fis` (brief §4.3). The grains of the two grips are
//! given prescribed velocities that pull the bar apart; there are no walls, so the axial
//! stress comes from measurement circles in the body, checked against the grip reaction.

use super::damping_frame::End;
use super::loading::{Record, ToFailure};
use super::outcome::{Outcome, Progress, Summary};
use super::record::{Cracks, History};
use crate::acoustic::AcousticSettings;
use crate::check::{fraction, positive, record_every, wrong_shape};
use crate::shape::{Shape, Zone};
use crate::specimen::Specimen;
use glam::DVec2;
use rockdem_engine::measure::{self, Region};
use rockdem_engine::{EngineError, Fixity, World};
use std::collections::BTreeMap;
use std::time::Instant;

/// History columns of the direct tension test, units in the names.
pub const COLUMNS: [&str; 10] = [
    "step",
    "time_s",
    "axial_strain",
    "axial_stress_pa",
    "grip_stress_pa",
    "cracks_total",
    "cracks_tension",
    "cracks_shear",
    "kinetic_energy_j",
    "strain_energy_j",
];

/// Settings of the direct tension test.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DirectTensionSettings {
    /// Nominal strain rate ε̇ (1/s): each grip moves at `½ ε̇ H` (fistPkg `tt.fis`).
    pub strain_rate: f64,
    /// The test stops once the circle stress has fallen to this fraction of its peak
    /// (fistPkg examples 0.8).
    pub post_peak: f64,
    /// Steps between history rows (and between the stop checks).
    pub record_every: u64,
    /// Safety stop: the test ends at this axial strain even without a post-peak drop.
    pub max_strain: f64,
    /// The acoustic-emission mode (`[ae]`), off by default.
    pub acoustic: Option<AcousticSettings>,
}

impl Default for DirectTensionSettings {
    /// ε̇ = 0.2 /s (measured, synthetic rock, dt ≈ 1e-7 s): a 50 × 100 mm bar peaks at a
    /// strain of 2.5e-4 and ends within 1.4e4 steps, a 20 × 40 mm bar at 3.2e-4 and 1.7e4
    /// steps; the inertial number is about 6e-6 (quasi-static limit 1e-3, brief §2.6).
    fn default() -> Self {
        DirectTensionSettings {
            strain_rate: 0.2,
            post_peak: 0.8,
            record_every: 10,
            max_strain: 0.01,
            acoustic: None,
        }
    }
}

impl DirectTensionSettings {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), EngineError> {
        positive("strain_rate", self.strain_rate)?;
        fraction("post_peak", self.post_peak)?;
        record_every(self.record_every)?;
        positive("max_strain", self.max_strain)?;
        self.acoustic.as_ref().map_or(Ok(()), AcousticSettings::validate)
    }
}

/// Axial stress from a grip reaction: the force `F` (N, tension positive) the body exerts
/// on a grip over the bar's cross-section `W·t`. It is the stress a testing machine's load
/// cell would report, independent of the measurement circles (brief §2.6 check 2).
pub fn grip_stress(force: f64, width: f64, thickness: f64) -> f64 {
    force / (width * thickness)
}

/// The three measurement circles along the axis (fistPkg `tt.fis` uses circles in the
/// body): diameter 0.8 W, the outer ones' far edges spanning 0.8 of the body length
/// `H − 2 t_g`, so that none reaches a grip. When the body is too short for that, one
/// radius of 0.4 × the body length is used for all three, centred.
pub fn measurement_circles(width: f64, height: f64, grip: f64) -> [Region; 3] {
    let body = height - 2.0 * grip;
    let radius = (0.4 * width).min(0.4 * body);
    let c = (0.4 * body - radius).max(0.0);
    [-c, 0.0, c].map(|y| Region::Circle { centre: DVec2::new(0.0, y), radius })
}

/// Runs a direct tension test on a tension-bar specimen: grips fixed in velocity and spin,
/// pulled apart at `½ ε̇ H` each, until the circle stress falls to `post_peak` × its peak
/// (or the strain reaches `max_strain`).
pub fn run(
    specimen: Specimen,
    s: &DirectTensionSettings,
    progress: &mut dyn FnMut(Progress),
) -> Result<Outcome, EngineError> {
    let start = Instant::now();
    s.validate()?;
    let Shape::TensionBar { width, height, grip } = specimen.shape else {
        return Err(wrong_shape("a tension-bar specimen for the direct tension test"));
    };
    let mut specimen = specimen;
    let zones = specimen.zones.clone();
    let w = &mut specimen.world;
    let t = w.params.thickness;
    let v = 0.5 * s.strain_rate * height;
    for (i, z) in zones.iter().enumerate() {
        let vy = match z {
            Zone::TopGrip => v,
            Zone::BottomGrip => -v,
            _ => continue,
        };
        w.particles.fixity[i] = Fixity::ALL;
        w.particles.vel[i] = DVec2::new(0.0, vy);
        w.particles.spin[i] = 0.0;
    }
    let circles = measurement_circles(width, height, grip);

    super::extent::enclose(w)?;
    let mut cracks = Cracks::new(w, s.acoustic.as_ref(), &specimen.material, &specimen.report);
    let time0 = w.time;
    let mut history = History::new(&COLUMNS);
    let loading =
        ToFailure { record_every: s.record_every, post_peak: s.post_peak, max_strain: s.max_strain };
    // The grips' faces pull apart at ±v: the mean flow of the body.
    let face = 0.5 * height - grip;
    let flow = (End { y: -face, v: -v }, End { y: face, v });
    let failed = loading.run(w, &mut cracks, &mut history, progress, flow, |w, steps, counts| {
        let elapsed = w.time - time0;
        let strain = 2.0 * v * elapsed / height;
        let stress = circle_stress(w, &circles);
        let grip = grip_stress(top_grip_pull(w, &zones), width, t);
        let row = vec![
            steps as f64,
            elapsed,
            strain,
            stress,
            grip,
            counts.total as f64,
            counts.tension as f64,
            counts.shear as f64,
            body_kinetic_energy(w),
            measure::strain_energy(w),
        ];
        Record { row, stress, strain }
    })?;

    let row = &history.rows[failed.peak.at.index];
    let sigma_t = failed.peak.value;
    let dt = w.dt()?;
    let quasi_static = failed.quasi_static(&history, 3, s.strain_rate, w, specimen.report.grain_density);
    let mut moduli = BTreeMap::new();
    let pre_peak = &history.rows[..=failed.peak.at.index];
    let (strain, stress): (Vec<f64>, Vec<f64>) = pre_peak.iter().map(|r| (r[2], r[3])).unzip();
    // Brief §4.1: the linear part, 10–50 % of the peak.
    if let Some(e) = rockdem_analysis::elastic::secant_fit(&stress, &strain, 0.1, 0.5) {
        moduli.insert("youngs_modulus_secant_pa".into(), e);
    }
    let mut conditions = BTreeMap::new();
    conditions.insert("strain_rate_per_s".into(), s.strain_rate);
    conditions.insert("width_m".into(), width);
    conditions.insert("height_m".into(), height);
    conditions.insert("grip_m".into(), grip);
    conditions.insert("thickness_m".into(), t);
    conditions.insert("peak_force_n".into(), sigma_t * width * t);
    conditions.insert("grip_stress_at_peak_pa".into(), row[4]);
    conditions.insert("axial_strain_at_peak".into(), row[2]);
    conditions.insert("post_peak_reached".into(), if failed.post_peak_reached { 1.0 } else { 0.0 });
    conditions.insert("grains".into(), w.particles.len() as f64);
    let summary = Summary {
        test: "direct_tension".into(),
        seed: specimen.report.seed,
        peak_strength_pa: sigma_t,
        moduli,
        conditions,
        cracks: cracks.counts,
        cracks_before_peak: failed.peak.at.cracks,
        steps: failed.steps,
        timestep_s: dt,
        wall_clock_s: start.elapsed().as_secs_f64(),
        quasi_static,
    };
    Ok(cracks.into_outcome(summary, history, specimen))
}

/// Kinetic energy of the grains outside the grips (J). The grips' prescribed motion is not
/// inertia of the specimen: counted, it alone is 1 % of the strain energy at 10 % of the
/// peak of a 50 × 100 mm bar and would fail the quasi-static check (brief §2.6) by itself.
fn body_kinetic_energy(w: &World) -> f64 {
    let p = &w.particles;
    (0..p.len())
        .filter(|&i| p.fixity[i] != Fixity::ALL)
        .map(|i| 0.5 * p.mass[i] * p.vel[i].length_squared() + 0.5 * p.inertia[i] * p.spin[i] * p.spin[i])
        .sum()
}

/// Mean σyy of the circles, tension positive (Pa).
fn circle_stress(w: &World, circles: &[Region]) -> f64 {
    circles.iter().map(|&c| measure::average_stress(w, c).y_axis.y).sum::<f64>() / circles.len() as f64
}

/// The pull of the body on the top grip (N, tension positive): minus the y-sum of the forces
/// on top-grip grains from grains outside the grips.
fn top_grip_pull(w: &World, zones: &[Zone]) -> f64 {
    let mut fy = 0.0;
    for (c, l) in w.contacts().iter().zip(w.loads()) {
        if c.is_wall() {
            continue;
        }
        let (zi, zj) = (zones[c.i as usize], zones[c.j as usize]);
        let grip = |z: Zone| z == Zone::TopGrip || z == Zone::BottomGrip;
        // The load's force acts on piece 2; piece 1 gets the opposite.
        if zj == Zone::TopGrip && !grip(zi) {
            fy += l.force.y;
        } else if zi == Zone::TopGrip && !grip(zj) {
            fy -= l.force.y;
        }
    }
    -fy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circles_stay_in_the_body() {
        for (w, h, g) in [(0.05, 0.1, 0.01), (0.02, 0.04, 0.004), (0.05, 0.06, 0.02)] {
            for c in measurement_circles(w, h, g) {
                let Region::Circle { centre, radius } = c else { unreachable!() };
                assert!(centre.y.abs() + radius <= 0.5 * h - g + 1e-12);
                assert!(radius <= 0.4 * w + 1e-12);
            }
        }
    }
}
