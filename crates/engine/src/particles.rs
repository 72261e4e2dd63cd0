//! Disc storage as structure-of-arrays, so the hot loops stream through memory.

use glam::DVec2;

/// Which degrees of freedom of a disc are prescribed rather than integrated.
///
/// A fixed component keeps whatever velocity (or spin) was last set on it, which is how
/// grips and prescribed motions are made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Fixity {
    /// x velocity is prescribed.
    pub vx: bool,
    /// y velocity is prescribed.
    pub vy: bool,
    /// Spin is prescribed.
    pub spin: bool,
}

impl Fixity {
    /// Nothing fixed: the disc moves freely.
    pub const FREE: Fixity = Fixity { vx: false, vy: false, spin: false };
    /// Velocity and spin both prescribed.
    pub const ALL: Fixity = Fixity { vx: true, vy: true, spin: true };
    /// Only the spin is prescribed (rotation fixed when the spin is zero).
    pub const SPIN: Fixity = Fixity { vx: false, vy: false, spin: true };
}

/// All discs of a model. Index `i` in every vector refers to the same disc.
///
/// Velocities and spins are the mid-step values of the central-difference scheme
/// (half a step behind the positions after a force evaluation).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    /// Centre position (m).
    pub pos: Vec<DVec2>,
    /// Translational velocity (m/s).
    pub vel: Vec<DVec2>,
    /// Accumulated rotation (rad, counter-clockwise positive).
    pub rot: Vec<f64>,
    /// Angular velocity (rad/s).
    pub spin: Vec<f64>,
    /// Radius (m).
    pub radius: Vec<f64>,
    /// Gravitational mass ρ·π·r²·t (kg).
    pub mass: Vec<f64>,
    /// Moment of inertia ½·m·r² (kg·m²).
    pub inertia: Vec<f64>,
    /// Mass used for the acceleration: the true mass, or the scaled mass under density scaling.
    pub inertial_mass: Vec<f64>,
    /// Inertia used for the angular acceleration (see `inertial_mass`).
    pub inertial_inertia: Vec<f64>,
    /// Net force of the last evaluation, contacts plus body forces, before damping (N).
    pub force: Vec<DVec2>,
    /// Net moment of the last evaluation (N·m).
    pub moment: Vec<f64>,
    /// Displacement accumulated since it was last zeroed (m), for outputs and tests.
    pub disp: Vec<DVec2>,
    /// Prescribed degrees of freedom.
    pub fixity: Vec<Fixity>,
    /// External force on each disc (N), added to its contact forces every step: a machine's
    /// distributed load, such as the membrane of a biaxial test. Empty until
    /// [`Particles::apply`] sets one, so that models without it pay nothing.
    #[serde(default)]
    pub applied: Vec<DVec2>,
    /// Velocity of the frame each disc's local damping is measured in (m/s): the damping
    /// force is `−α|F|sign(v − u)`. A machine that drives part of a specimen in steady
    /// translation (the lower half of a shear box) sets `u` to that motion; in the rest frame
    /// its discs would never change the sign of v, and the damping would act as a drag of
    /// α|F| on them instead of damping their vibration. Empty (all at rest) until
    /// [`Particles::set_damping_frame`] sets one or [`Particles::set_damping_frames`] all.
    #[serde(default)]
    pub damping_frame: Vec<DVec2>,
}

impl Particles {
    /// Number of discs.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there are no discs.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Adds a disc at rest of the given density (kg/m³) and out-of-plane thickness (m);
    /// returns its index.
    pub fn add(&mut self, pos: DVec2, radius: f64, density: f64, thickness: f64) -> usize {
        let mass = density * std::f64::consts::PI * radius * radius * thickness;
        let inertia = 0.5 * mass * radius * radius;
        self.pos.push(pos);
        self.vel.push(DVec2::ZERO);
        self.rot.push(0.0);
        self.spin.push(0.0);
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(inertia);
        self.inertial_mass.push(mass);
        self.inertial_inertia.push(inertia);
        self.force.push(DVec2::ZERO);
        self.moment.push(0.0);
        self.disp.push(DVec2::ZERO);
        self.fixity.push(Fixity::FREE);
        if !self.applied.is_empty() {
            self.applied.push(DVec2::ZERO);
        }
        if !self.damping_frame.is_empty() {
            self.damping_frame.push(DVec2::ZERO);
        }
        self.len() - 1
    }

    /// Sets the velocity of the frame disc `i`'s local damping is measured in (m/s).
    pub fn set_damping_frame(&mut self, i: usize, velocity: DVec2) {
        if self.damping_frame.len() != self.len() {
            self.damping_frame.resize(self.len(), DVec2::ZERO);
        }
        self.damping_frame[i] = velocity;
    }

    /// Sets every disc's damping frame to `frame(i, centre of i)` (m/s) in one pass: a machine
    /// that moves its frames every step (the direct shear's servoed upper box) spent 2.6 % of
    /// its samples setting them disc by disc, on one thread, while the others waited.
    pub fn set_damping_frames(&mut self, frame: impl Fn(usize, DVec2) -> DVec2) {
        self.damping_frame.resize(self.len(), DVec2::ZERO);
        for (i, (u, &x)) in self.damping_frame.iter_mut().zip(&self.pos).enumerate() {
            *u = frame(i, x);
        }
    }

    /// Sets the external force on disc `i` (N), replacing the one before.
    pub fn apply(&mut self, i: usize, force: DVec2) {
        if self.applied.len() != self.len() {
            self.applied.resize(self.len(), DVec2::ZERO);
        }
        self.applied[i] = force;
    }

    /// Changes a disc's radius, keeping its density (mass and inertia follow).
    pub fn set_radius(&mut self, i: usize, radius: f64) {
        let scale = (radius / self.radius[i]).powi(2);
        self.radius[i] = radius;
        self.mass[i] *= scale;
        self.inertia[i] *= scale * scale;
        self.inertial_mass[i] = self.mass[i];
        self.inertial_inertia[i] = self.inertia[i];
    }

    /// Gives a disc a new density (kg/m³) for out-of-plane thickness `thickness` (m): mass and
    /// inertia follow, and the inertial values are reset to them.
    pub fn set_density(&mut self, i: usize, density: f64, thickness: f64) {
        let r = self.radius[i];
        self.mass[i] = density * std::f64::consts::PI * r * r * thickness;
        self.inertia[i] = 0.5 * self.mass[i] * r * r;
        self.inertial_mass[i] = self.mass[i];
        self.inertial_inertia[i] = self.inertia[i];
    }

    /// Keeps only the discs for which `keep(i)` is true, preserving their order; returns the
    /// map from old to new index (`None` for removed discs).
    pub fn retain(&mut self, keep: impl Fn(usize) -> bool) -> Vec<Option<u32>> {
        let mut map = Vec::with_capacity(self.len());
        let mut next = 0u32;
        for i in 0..self.len() {
            if keep(i) {
                map.push(Some(next));
                next += 1;
            } else {
                map.push(None);
            }
        }
        fn compact<T: Copy>(v: &mut Vec<T>, map: &[Option<u32>]) {
            let mut w = 0;
            for r in 0..v.len() {
                if map[r].is_some() {
                    v[w] = v[r];
                    w += 1;
                }
            }
            v.truncate(w);
        }
        compact(&mut self.pos, &map);
        compact(&mut self.vel, &map);
        compact(&mut self.rot, &map);
        compact(&mut self.spin, &map);
        compact(&mut self.radius, &map);
        compact(&mut self.mass, &map);
        compact(&mut self.inertia, &map);
        compact(&mut self.inertial_mass, &map);
        compact(&mut self.inertial_inertia, &map);
        compact(&mut self.force, &map);
        compact(&mut self.moment, &map);
        compact(&mut self.disp, &map);
        compact(&mut self.fixity, &map);
        if !self.applied.is_empty() {
            compact(&mut self.applied, &map);
        }
        if !self.damping_frame.is_empty() {
            compact(&mut self.damping_frame, &map);
        }
        map
    }

    /// Largest radius, or 0 for an empty set.
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Mean radius, or 0 for an empty set.
    pub fn mean_radius(&self) -> f64 {
        if self.is_empty() { 0.0 } else { self.radius.iter().sum::<f64>() / self.len() as f64 }
    }
}
