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
    /// The frame each disc's local damping is measured in ([`DampingFrame`]); the rest
    /// frame until a machine sets one.
    #[serde(default)]
    pub damping_frame: DampingFrame,
}

/// Velocity of the frame each disc's local damping is measured in (m/s): the damping force
/// is `−α|F|sign(v − u)`. A machine that drives part of a specimen in steady translation (the
/// lower half of a shear box) sets `u` to that motion; in the rest frame its discs would never
/// change the sign of v, and the damping would act as a drag of α|F| on them instead of
/// damping their vibration.
///
/// A machine whose frames move every step gives them as a few group velocities or as a
/// flow, which the motion update evaluates disc by disc, rather than writing a velocity per
/// disc: that write was a serial pass over every disc each step, 3.5 % of the direct shear on
/// two threads, while the other thread waited (BENCHMARKS.md, thirteenth sitting).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum DampingFrame {
    /// Every disc at rest (`u = 0`): Cundall's local damping as written.
    #[default]
    Rest,
    /// A velocity per disc; a disc beyond the vector is at rest.
    Discs(Vec<DVec2>),
    /// Disc `i` moves with `velocity[group[i]]`: the parts of a specimen that a machine
    /// carries in rigid translation, such as the halves of a shear box. A disc without a
    /// group, or whose group has no velocity, is at rest.
    Groups {
        /// Group of each disc.
        group: Vec<u8>,
        /// Velocity of each group (m/s).
        velocity: Vec<DVec2>,
    },
    /// The flow between two ends along y: `u = (0, v_b + s·(v_t − v_b))` with
    /// `s = clamp((y − y_b)/(y_t − y_b), 0, 1)` at the disc's height at the start of the step,
    /// so constant beyond the ends (the platens of a compression test).
    Axial {
        /// The bottom end.
        bottom: FlowEnd,
        /// The top end.
        top: FlowEnd,
    },
}

/// An end of an axial flow: its height and its velocity along y.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlowEnd {
    /// Position along y (m).
    pub y: f64,
    /// Velocity along y (m/s).
    pub v: f64,
}

impl DampingFrame {
    /// The frame velocity of disc `i` whose centre is at `x` (m/s).
    #[inline(always)]
    pub fn velocity(&self, i: usize, x: DVec2) -> DVec2 {
        match self {
            DampingFrame::Rest => DVec2::ZERO,
            DampingFrame::Discs(u) => disc_frame(u, i),
            DampingFrame::Groups { group, velocity } => group_frame(group, velocity, i),
            DampingFrame::Axial { bottom, top } => axial_flow(*bottom, *top, x),
        }
    }
}

#[inline(always)]
pub(crate) fn disc_frame(u: &[DVec2], i: usize) -> DVec2 {
    u.get(i).copied().unwrap_or(DVec2::ZERO)
}

#[inline(always)]
pub(crate) fn group_frame(group: &[u8], velocity: &[DVec2], i: usize) -> DVec2 {
    group.get(i).and_then(|&g| velocity.get(g as usize)).copied().unwrap_or(DVec2::ZERO)
}

#[inline(always)]
pub(crate) fn axial_flow(bottom: FlowEnd, top: FlowEnd, x: DVec2) -> DVec2 {
    let s = ((x.y - bottom.y) / (top.y - bottom.y)).clamp(0.0, 1.0);
    DVec2::new(0.0, bottom.v + s * (top.v - bottom.v))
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
        match &mut self.damping_frame {
            DampingFrame::Discs(u) if !u.is_empty() => u.push(DVec2::ZERO),
            DampingFrame::Groups { group, .. } if !group.is_empty() => group.push(u8::MAX),
            _ => {}
        }
        self.len() - 1
    }

    /// Sets the velocity of the frame disc `i`'s local damping is measured in (m/s); the
    /// other discs keep theirs.
    pub fn set_damping_frame(&mut self, i: usize, velocity: DVec2) {
        if !matches!(&self.damping_frame, DampingFrame::Discs(u) if u.len() == self.len()) {
            let u = self.pos.iter().enumerate().map(|(k, &x)| self.damping_frame.velocity(k, x)).collect();
            self.damping_frame = DampingFrame::Discs(u);
        }
        if let DampingFrame::Discs(u) = &mut self.damping_frame {
            u[i] = velocity;
        }
    }

    /// Sets every disc's damping frame to `frame(i, centre of i)` (m/s) in one pass.
    pub fn set_damping_frames(&mut self, frame: impl Fn(usize, DVec2) -> DVec2) {
        let u = self.pos.iter().enumerate().map(|(i, &x)| frame(i, x)).collect();
        self.damping_frame = DampingFrame::Discs(u);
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
        match &mut self.damping_frame {
            DampingFrame::Discs(u) if !u.is_empty() => compact(u, &map),
            DampingFrame::Groups { group, .. } if !group.is_empty() => compact(group, &map),
            _ => {}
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

    /// Lower-left and upper-right corners of the smallest box holding every disc with its
    /// radius (m); the empty box (+∞, −∞) for an empty set.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        let mut lo = DVec2::INFINITY;
        let mut hi = DVec2::NEG_INFINITY;
        for (&x, &r) in self.pos.iter().zip(&self.radius) {
            lo = lo.min(x - DVec2::splat(r));
            hi = hi.max(x + DVec2::splat(r));
        }
        (lo, hi)
    }
}
