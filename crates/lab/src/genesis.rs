//! Material genesis by grain scaling (fistPkg, brief §3.2): a cloud at the cloud porosity,
//! the iso-state, grain scaling to the material pressure, force-free bond installation,
//! release from the vessel, carving to the shape and relaxation.

use crate::bonding;
use crate::material::{Bonding, DensityKind, Material, SizeDistribution};
use crate::packing::{Rect, random_sequential, spatial_order};
use crate::shape::Shape;
use crate::specimen::{GenesisReport, RadiusBin, Specimen};
use glam::DVec2;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use rockdem_engine::measure::{self, Region};
use rockdem_engine::{EngineError, Law, LinearProps, StepParams, Wall, World, contact};
use std::f64::consts::PI;

/// Grains of the cloud are redrawn while they would overlap an earlier one by more than this
/// fraction of the smaller diameter. fistPkg allows any overlap; the bound keeps the first
/// calming steps within the engine's stability guard (a disc may not move half its radius in
/// one step), and calming then brings the overlaps down to `calm_overlap`.
const CLOUD_OVERLAP: f64 = 0.35;
/// Calming zeroes all velocities every this many steps (fistPkg).
const CALM_EVERY: u64 = 5;
/// The largest overlap is checked every this many steps while calming (fistPkg).
const CALM_CHECK: u64 = 100;
/// Grain-scaling iterations before genesis gives up on the material pressure.
const MAX_SCALINGS: usize = 100;
/// Largest factor by which grain scaling boosts its linear estimate when the pressure lags.
const MAX_GAIN: f64 = 64.0;
/// Steps between equilibrium checks.
const CHECK_EVERY: u64 = 100;
/// Steps over which the vessel pressure is averaged while grain scaling.
const PRESSURE_MEAN_STEPS: u64 = 100;
/// Coarsest resolution without a warning: grains across the specimen (brief §3.4).
const MIN_RESOLUTION: f64 = 25.0;

/// The grains packed in their vessel at the material pressure, before bonding (the end of
/// step 3), with what packing measured.
pub struct Vessel {
    /// The frictionless grains and the four vessel walls (bottom, right, top, left).
    pub world: World,
    /// The vessel: the shape's box grown by the inverse of the grain-scaling factor.
    pub rect: Rect,
    /// Grains in the cloud.
    pub cloud_particles: usize,
    /// Cloud porosity reached, overlaps ignored.
    pub cloud_porosity: f64,
    /// Grain-scaling iterations.
    pub scaling_iterations: usize,
    /// Mean wall pressure, compression positive (Pa).
    pub pressure: f64,
    /// Steps taken.
    pub steps: u64,
}

/// Builds a specimen of `shape` from `material`, reproducibly from `seed`.
pub fn genesis(material: &Material, shape: Shape, seed: u64) -> Result<Specimen, EngineError> {
    let vessel = pack(material, shape, seed)?;
    finish(vessel, material, shape, seed)
}

/// Steps 1–3: the cloud, the iso-state and grain scaling to the material pressure.
///
/// The scale-back after grain scaling grows the vessel by a few per cent, and carving the
/// shape out of it would leave rough cut faces: on a UCS specimen the platens then first meet
/// a few proud grains, which break bonds at a fraction of the strength and split off end
/// columns (measured: a 26.5 × 62.5 mm synthetic-rock specimen failed at 1.2 MPa instead of
/// about 6 MPa). So a shape with straight faces is packed a second time, in the box that grows
/// back to the shape's own: its faces are then the vessel walls, flat as in fistPkg, and
/// within a fraction of a grain of the size asked for. A disc is carved in any case.
pub fn pack(material: &Material, shape: Shape, seed: u64) -> Result<Vessel, EngineError> {
    material.validate()?;
    shape.validate()?;
    let nominal = shape.vessel();
    let first = pack_in(material, nominal, seed)?;
    if matches!(shape, Shape::Disc { .. }) {
        return Ok(first);
    }
    let grown = first.rect.max - first.rect.min;
    pack_in(material, nominal * nominal / grown, seed)
}

/// [`pack`] in a vessel of `size`.
fn pack_in(material: &Material, size: DVec2, seed: u64) -> Result<Vessel, EngineError> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let rect = Rect { min: -0.5 * size, max: 0.5 * size };
    let mut world = cloud(material, rect, &mut rng)?;
    let cloud_particles = world.particles.len();
    let cloud_porosity = 1.0 - grain_area(&world) / (size.x * size.y);
    let mut steps = calm(&mut world, material)?;
    // Grains whose centres left the vessel while calming.
    let keep: Vec<bool> = world.particles.pos.iter().map(|&x| inside(rect, x)).collect();
    world.remove_discs(|i| keep[i]);
    let p = &material.packing;
    steps += settle(&mut world, p.ratio_limit, p.max_steps, |w| {
        vessel_pressure(w, rect).abs() <= 1e-3 * p.pressure
    })?;
    let (scaling_iterations, scale, pressure, more) = scale_to_pressure(&mut world, material, rect)?;
    steps += more;
    if scale > 1.0 {
        return Err(EngineError::InvalidParameter {
            name: "cloud_porosity",
            value: p.cloud_porosity,
            expected: "a cloud porosity below the packed porosity (the grains grew while scaling, so the \
                       packed vessel is smaller than the specimen; 0.08 suits 2D)",
        });
    }
    // Grain scaling changed the grain sizes by `scale`; scaling the whole assembly back
    // restores the material's size distribution, and in 2D keeps every stress: forces and
    // lengths both scale, as k_n = 2·min(R)·t·E*/(R1 + R2) does not depend on size. The
    // vessel grows by 1/scale and the shape is carved from it.
    let vessel = Rect { min: rect.min / scale, max: rect.max / scale };
    rescale(&mut world, 1.0 / scale);
    Ok(Vessel { world, rect: vessel, cloud_particles, cloud_porosity, scaling_iterations, pressure, steps })
}

/// Steps 4–5 and carving: grain density, bonds, release, carving to `shape`, relaxation
/// and the report.
pub fn finish(vessel: Vessel, material: &Material, shape: Shape, seed: u64) -> Result<Specimen, EngineError> {
    let Vessel {
        mut world,
        rect: vessel,
        cloud_particles,
        cloud_porosity,
        scaling_iterations,
        pressure,
        mut steps,
    } = vessel;
    let p = &material.packing;
    let vessel_size = vessel.max - vessel.min;
    let packed_porosity = measure::porosity(&world, Region::Rect { min: vessel.min, max: vessel.max });
    let grain_density = match material.grains.density_kind {
        DensityKind::Grain => material.grains.density,
        DensityKind::Bulk => material.grains.density * vessel_size.x * vessel_size.y / grain_area(&world),
    };
    for i in 0..world.particles.len() {
        world.particles.set_density(i, grain_density, material.thickness);
    }
    install(&mut world, material, seed)?;
    steps += settle(&mut world, p.ratio_limit, p.max_steps, |_| false)?;
    world.remove_walls(|_| false);
    steps += settle(&mut world, p.ratio_limit, p.max_steps, |_| false)?;
    let keep: Vec<bool> = world.particles.pos.iter().map(|&x| shape.keeps(x)).collect();
    world.remove_discs(|i| keep[i]);
    steps += settle(&mut world, p.ratio_limit, p.max_steps, |_| false)?;
    for d in world.particles.disp.iter_mut() {
        *d = DVec2::ZERO;
    }
    let zones = world.particles.pos.iter().map(|&x| shape.zone(x)).collect();
    let region = shape.region();
    let s = measure::average_stress(&world, region);
    let ratio = measure::unbalanced_ratio(&world);
    let resolution = shape.across() / (2.0 * world.particles.mean_radius());
    let mut warnings = Vec::new();
    if resolution < MIN_RESOLUTION {
        warnings.push(format!(
            "the specimen is {resolution:.1} grains across (min(W, H)/D_avg); at least {MIN_RESOLUTION} are \
             advised for compression tests and 40 for Brazilian tests and crack studies"
        ));
    }
    if ratio > p.ratio_limit {
        warnings.push(format!(
            "equilibrium not reached: unbalanced-force ratio {ratio:.2e} > {:.1e} after the step cap",
            p.ratio_limit
        ));
    }
    let report = GenesisReport {
        seed,
        particles: world.particles.len(),
        cloud_particles,
        cloud_porosity,
        packed_porosity,
        porosity: measure::porosity(&world, region),
        pressure,
        scaling_iterations,
        coordination_number: measure::coordination_number(&world),
        bond_coordination_number: bond_coordination(&world),
        bonds: bonding::count_bonds(&world),
        locked_in_stress: [s.x_axis.x, s.y_axis.y, s.y_axis.x],
        ratio,
        steps,
        grain_density,
        resolution,
        radius_histogram: histogram(&world.particles.radius, material),
        warnings,
    };
    Ok(Specimen { material: material.clone(), shape, world, zones, report })
}

fn inside(rect: Rect, x: DVec2) -> bool {
    x.x >= rect.min.x && x.x <= rect.max.x && x.y >= rect.min.y && x.y <= rect.max.y
}

fn grain_area(w: &World) -> f64 {
    w.particles.radius.iter().map(|r| PI * r * r).sum()
}

/// Step 1: grains drawn from the size distribution until their area (overlaps ignored) is
/// (1 − n_c) of the vessel's, at random positions fully inside it; frictionless vessel
/// walls (0–3: bottom, right, top, left) and linear grain contacts with the packing friction
/// (none by default, as fistPkg's grain scaling).
fn cloud(m: &Material, rect: Rect, rng: &mut Xoshiro256PlusPlus) -> Result<World, EngineError> {
    let g = &m.grains;
    let size = rect.max - rect.min;
    let target = (1.0 - m.packing.cloud_porosity) * size.x * size.y;
    let normal = match g.distribution {
        SizeDistribution::Normal { sd } if sd > 0.0 => {
            Some(Normal::new(0.5 * (g.radius_min + g.radius_max), sd).expect("validated"))
        }
        _ => None,
    };
    let draw = |rng: &mut Xoshiro256PlusPlus| match normal {
        Some(n) => (0..10_000)
            .map(|_| n.sample(rng))
            .find(|r| (g.radius_min..=g.radius_max).contains(r))
            .unwrap_or(0.5 * (g.radius_min + g.radius_max)),
        None if g.radius_max > g.radius_min => rng.random_range(g.radius_min..=g.radius_max),
        None => g.radius_min,
    };
    let mut radii = Vec::new();
    let mut area = 0.0;
    while area < target {
        let r = draw(rng);
        // Stop at whichever count lands closer to the target area.
        if area + PI * r * r - target > target - area {
            break;
        }
        area += PI * r * r;
        radii.push(r);
    }
    if radii.is_empty() || 2.0 * g.radius_max >= size.x.min(size.y) {
        return Err(EngineError::InvalidParameter {
            name: "radius_max",
            value: g.radius_max,
            expected: "grains smaller than half the specimen's smallest dimension",
        });
    }
    // Large grains first, so that the small ones fill the last free places.
    radii.sort_by(|a, b| b.total_cmp(a));
    let pos = random_sequential(&radii, rect, CLOUD_OVERLAP, rng).ok_or(EngineError::InvalidParameter {
        name: "cloud_porosity",
        value: m.packing.cloud_porosity,
        expected: "a cloud porosity the grains can be placed at (no free place found)",
    })?;
    let packing = LinearProps { friction: m.packing.friction, ..m.linear };
    let params =
        StepParams { thickness: m.thickness, local_damping: m.local_damping, ..StepParams::default() };
    let mut world = World::new(params, packing);
    let density = match g.density_kind {
        DensityKind::Grain => g.density,
        DensityKind::Bulk => g.density / (1.0 - m.packing.cloud_porosity),
    };
    for k in spatial_order(&pos, rect, 2.0 * g.radius_max) {
        world.add_disc(pos[k], radii[k], density);
    }
    let wall = LinearProps { emod: m.packing.wall_emod, kratio: 1.0, friction: 0.0 };
    let (a, b) = (rect.min, DVec2::new(rect.max.x, rect.min.y));
    let (c, d) = (rect.max, DVec2::new(rect.min.x, rect.max.y));
    for (p, q) in [(a, b), (b, c), (c, d), (d, a)] {
        world.add_wall(Wall::new(p, q, wall));
    }
    Ok(world)
}

/// Largest grain–grain overlap over the smaller diameter.
fn max_overlap_ratio(w: &World) -> f64 {
    let p = &w.particles;
    w.contacts()
        .iter()
        .filter(|c| !c.is_wall())
        .map(|c| {
            let f = contact::frame(c, p, &w.walls);
            -f.gap / (2.0 * p.radius[c.i as usize].min(p.radius[c.j as usize]))
        })
        .fold(0.0, f64::max)
}

fn zero_motion(w: &mut World) {
    let p = &mut w.particles;
    p.vel.iter_mut().for_each(|v| *v = DVec2::ZERO);
    p.spin.iter_mut().for_each(|s| *s = 0.0);
}

/// Step 2, first half: "calm" (zero all velocities every 5 steps) until the largest overlap
/// ratio is at most `calm_overlap`. Returns the steps taken.
fn calm(w: &mut World, m: &Material) -> Result<u64, EngineError> {
    let mut steps = 0;
    w.refresh()?;
    while max_overlap_ratio(w) > m.packing.calm_overlap {
        if steps >= m.packing.max_steps {
            return Err(EngineError::InvalidParameter {
                name: "calm_overlap",
                value: m.packing.calm_overlap,
                expected: "an overlap ratio calming can reach within max_steps",
            });
        }
        for _ in 0..CALM_CHECK / CALM_EVERY {
            w.run(CALM_EVERY)?;
            zero_motion(w);
        }
        steps += CALM_CHECK;
        crate::machines::interrupt::check(w)?;
    }
    Ok(steps)
}

/// Cycles until the unbalanced-force ratio is at most `limit`, `done` holds, or `max_steps`
/// pass (then the report warns). Returns the steps taken.
fn settle(
    w: &mut World,
    limit: f64,
    max_steps: u64,
    done: impl Fn(&World) -> bool,
) -> Result<u64, EngineError> {
    let mut steps = 0;
    while steps < max_steps {
        w.run(CHECK_EVERY)?;
        steps += CHECK_EVERY;
        crate::machines::interrupt::check(w)?;
        if measure::unbalanced_ratio(w) <= limit || done(w) {
            break;
        }
    }
    Ok(steps)
}

/// Mean wall pressure of the vessel, compression positive (Pa): the mean of the x and y
/// pressures, each the mean of the two opposite walls' normal forces over their length.
fn vessel_pressure(w: &World, rect: Rect) -> f64 {
    let size = rect.max - rect.min;
    let t = w.params.thickness;
    let f = |k: usize| w.walls[k].force;
    let px = (f(1).x - f(3).x) / (2.0 * size.y * t);
    let py = (f(2).y - f(0).y) / (2.0 * size.x * t);
    0.5 * (px + py)
}

/// Step 3: grain scaling. Each iteration multiplies all radii by 1 + α with
/// `α = dim·V·(P_m − P)/Σ_b Σ_{c∈b} r_bc k_n,c Φ_bc` (fistPkg `_mpScaleGrains`, compression
/// positive), cycles 10 steps, then to equilibrium; until |P − P_m|/P_m ≤ P_tol. Returns the
/// iterations, the product of the factors, the final mean pressure and the steps.
fn scale_to_pressure(w: &mut World, m: &Material, rect: Rect) -> Result<(usize, f64, f64, u64), EngineError> {
    let p = &m.packing;
    let size = rect.max - rect.min;
    let volume = size.x * size.y * m.thickness;
    let (mut steps, mut scale) = (0, 1.0);
    // The previous unclamped step's relative error, and the gain on the linear estimate.
    let (mut previous, mut gain): (Option<f64>, f64) = (None, 1.0);
    for k in 0..MAX_SCALINGS {
        let pressure = mean_pressure(w, rect)?;
        steps += PRESSURE_MEAN_STEPS;
        let error = (pressure - p.pressure) / p.pressure;
        if error.abs() <= p.pressure_tolerance {
            return Ok((k, scale, pressure, steps));
        }
        gain = next_gain(gain, previous, error);
        let parts = &w.particles;
        // Σ r k_n Φ over the touching grain pairs, and their mean overlap per Φ.
        let (mut stiffness, mut overlap, mut touching) = (0.0, 0.0, 0usize);
        for c in w.contacts().iter().filter(|c| !c.is_wall()) {
            let (i, j) = (c.i as usize, c.j as usize);
            let gap = contact::frame(c, parts, &w.walls).gap;
            if gap < 0.0 {
                let phi = parts.radius[i] + parts.radius[j];
                // Both ends: r_i + r_j is the branch length between the centres.
                stiffness += c.law.timestep_stiffness().0 * (parts.pos[j] - parts.pos[i]).length() * phi;
                overlap += -gap / phi;
                touching += 1;
            }
        }
        // An unloaded cloud has no contact stiffness yet: grow by a small step instead.
        let alpha =
            if stiffness > 0.0 { gain * 2.0 * volume * (p.pressure - pressure) / stiffness } else { 1e-3 };
        // Never shrink by more than half the mean overlap: a larger step opens most contacts
        // and unjams the packing, and the pressure then overshoots on the way back. At a
        // material pressure far below E* the overlaps are small (δ/R ≈ 2e-4 at 1 MPa and
        // E* = 6.45 GPa), so the linear estimate alone can step past them.
        let floor = if touching > 0 { -0.5 * overlap / touching as f64 } else { -0.05 };
        let clamped = alpha.clamp(floor.max(-0.05), 0.05);
        previous = (clamped == alpha).then_some(error);
        let alpha = clamped;
        scale *= 1.0 + alpha;
        for i in 0..w.particles.len() {
            let r = w.particles.radius[i];
            w.particles.set_radius(i, r * (1.0 + alpha));
        }
        w.invalidate();
        w.run(10)?;
        steps += 10 + settle(w, p.ratio_limit, p.max_steps, |_| false)?;
    }
    Err(EngineError::InvalidParameter {
        name: "pressure_tolerance",
        value: p.pressure_tolerance,
        expected: "a tolerance grain scaling reaches within 100 iterations",
    })
}

/// The gain on grain scaling's linear estimate after a step left the relative pressure error
/// `error` (`previous`: the error before that step, if the step was not clamped). Frictionless
/// grains creep apart while they settle, so near the material pressure the estimate from the
/// contact stiffness can fall short step after step: the pressure then hangs a few per cent
/// off while the grains grow by 1e-6 an iteration (measured: 0.97 MPa for 1 MPa over 80
/// iterations). A step that did not halve the error doubles the gain; one that overshot resets
/// it. A packing that converges as the estimate predicts keeps the gain at 1.
fn next_gain(gain: f64, previous: Option<f64>, error: f64) -> f64 {
    match previous {
        Some(e) if e.signum() == error.signum() && error.abs() > 0.5 * e.abs() => (2.0 * gain).min(MAX_GAIN),
        Some(e) if e.signum() == error.signum() => gain,
        _ => 1.0,
    }
}

/// The vessel pressure averaged over [`PRESSURE_MEAN_STEPS`] steps: right after an
/// equilibrium check a small packing's wall pressure still rattles by a few percent, more
/// than the tolerance, and grain scaling would chase that noise.
fn mean_pressure(w: &mut World, rect: Rect) -> Result<f64, EngineError> {
    let mut sum = 0.0;
    for _ in 0..PRESSURE_MEAN_STEPS {
        w.cycle()?;
        sum += vessel_pressure(w, rect);
    }
    Ok(sum / PRESSURE_MEAN_STEPS as f64)
}

/// Scales all positions, radii and walls about the origin by `f`.
fn rescale(w: &mut World, f: f64) {
    for i in 0..w.particles.len() {
        let r = w.particles.radius[i];
        w.particles.set_radius(i, r * f);
        w.particles.pos[i] *= f;
    }
    for wall in w.walls.iter_mut() {
        wall.a *= f;
        wall.b *= f;
    }
    w.invalidate();
}

/// Step 4: bonds on every grain pair within the installation gap (force-free), friction on
/// the other grain contacts, wall contacts re-referenced to their present gap, and all
/// motion zeroed.
fn install(w: &mut World, m: &Material, seed: u64) -> Result<(), EngineError> {
    // Its own stream, so the bond assignment does not depend on how many draws packing took.
    let bond_seed = seed ^ 0x9e37_79b9_7f4a_7c15;
    match &m.bonding {
        Bonding::FlatJoint(spec) => bonding::install_flat_joints(w, spec, bond_seed)?,
        Bonding::ParallelBond(spec) => bonding::install_parallel_bonds(w, spec, bond_seed)?,
    };
    w.ball_ball = m.linear;
    let (parts, walls) = (w.particles.clone(), w.walls.clone());
    for c in w.contacts_mut() {
        let gap = contact::frame(c, &parts, &walls).gap;
        let wall = c.is_wall();
        let friction = m.linear.friction;
        match &mut c.law {
            Law::Linear(l) if wall => {
                l.ref_gap = gap.min(0.0);
                l.fs = 0.0;
            }
            Law::Linear(l) => l.friction = friction,
            Law::ParallelBond(b) => b.linear.friction = friction,
            Law::FlatJoint(_) => {}
        }
    }
    zero_motion(w);
    let p = &mut w.particles;
    p.force.iter_mut().for_each(|f| *f = DVec2::ZERO);
    p.moment.iter_mut().for_each(|m| *m = 0.0);
    p.disp.iter_mut().for_each(|d| *d = DVec2::ZERO);
    w.invalidate();
    Ok(())
}

/// Bonded contacts per grain, counting both ends (a flat joint counts while any element is
/// bonded).
fn bond_coordination(w: &World) -> f64 {
    let bonded = w.contacts().iter().filter(|c| c.law.is_bonded()).count();
    if w.particles.is_empty() { 0.0 } else { 2.0 * bonded as f64 / w.particles.len() as f64 }
}

/// Ten equal bins over the material's radius range.
fn histogram(radii: &[f64], m: &Material) -> Vec<RadiusBin> {
    const BINS: usize = 10;
    let (lo, hi) = (m.grains.radius_min, m.grains.radius_max);
    let width = (hi - lo) / BINS as f64;
    let mut counts = [0usize; BINS];
    for &r in radii {
        let k = if width > 0.0 { ((r - lo) / width) as usize } else { 0 };
        counts[k.min(BINS - 1)] += 1;
    }
    (0..BINS)
        .map(|k| RadiusBin { lo: lo + k as f64 * width, hi: lo + (k + 1) as f64 * width, count: counts[k] })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{MAX_GAIN, next_gain};

    #[test]
    fn the_gain_doubles_while_the_error_lags_and_resets_on_overshoot() {
        // Halving or better: the estimate works, the gain stays.
        assert_eq!(next_gain(1.0, Some(-0.2), -0.06), 1.0);
        assert_eq!(next_gain(4.0, Some(-0.2), -0.06), 4.0);
        // Lagging: doubled, up to the cap.
        assert_eq!(next_gain(1.0, Some(-0.03), -0.029), 2.0);
        assert_eq!(next_gain(MAX_GAIN, Some(-0.03), -0.029), MAX_GAIN);
        // Overshoot, or a clamped step before: back to the plain estimate.
        assert_eq!(next_gain(8.0, Some(-0.03), 0.02), 1.0);
        assert_eq!(next_gain(8.0, None, -0.03), 1.0);
    }
}
