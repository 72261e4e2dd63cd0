//! Critical time step from masses and contact stiffnesses (PFC's rule), and density scaling.

use crate::contact::detect::Adjacency;
use crate::contact::{self, Contact};
use crate::particles::Particles;
use crate::walls::Wall;
use rayon::prelude::*;

/// Timestep stiffness of each disc: (translational, rotational).
///
/// Translational: the larger diagonal entry of the disc's stiffness matrix,
/// `k_x = Σ (k_n n_x² + k_s t_x²)` and likewise `k_y`, so that `sqrt(m/k)` is the
/// single-degree-of-freedom period scale of each axis (PFC's per-DOF rule). Rotational:
/// `Σ (k_s R² + k_rot)` with the lever arm bounded by the radius. Every listed contact
/// counts, loaded or not, because a listed pair may close before the next rebuild. `floor` is
/// the stiffness a disc without any contact would meet on its first one, so isolated discs
/// still get a finite step.
pub fn disc_stiffness(
    p: &Particles,
    walls: &[Wall],
    contacts: &[Contact],
    adj: &Adjacency,
    floor: impl Fn(usize) -> (f64, f64) + Sync,
) -> Vec<(f64, f64)> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let r2 = p.radius[i] * p.radius[i];
            let (mut kx, mut ky, mut kr) = (0.0, 0.0, 0.0);
            for &e in adj.of(i) {
                let c = &contacts[(e >> 1) as usize];
                let (kn, ks, rot) = c.law.timestep_stiffness();
                let n = contact::frame(c, p, walls).normal;
                let (nx2, ny2) = (n.x * n.x, n.y * n.y);
                kx += kn * nx2 + ks * ny2;
                ky += kn * ny2 + ks * nx2;
                kr += rot + ks * r2;
            }
            let kt = kx.max(ky);
            if kt == 0.0 { floor(i) } else { (kt, kr) }
        })
        .collect()
}

/// `safety × min over discs of min(sqrt(m/k_tran), sqrt(I/k_rot))`.
pub fn critical(p: &Particles, k: &[(f64, f64)], safety: f64) -> f64 {
    let dt = (0..p.len())
        .into_par_iter()
        .map(|i| {
            let (kt, kr) = k[i];
            let a = (p.mass[i] / kt).sqrt();
            let b = if kr > 0.0 { (p.inertia[i] / kr).sqrt() } else { f64::INFINITY };
            a.min(b)
        })
        .reduce(|| f64::INFINITY, f64::min);
    safety * dt
}

/// Sets the inertial masses so that each disc is stable at `dt`: `m' = k (dt/safety)²`.
pub fn scale_density(p: &mut Particles, k: &[(f64, f64)], dt: f64, safety: f64) {
    let s = (dt / safety) * (dt / safety);
    for (i, &(kt, kr)) in k.iter().enumerate() {
        p.inertial_mass[i] = kt * s;
        p.inertial_inertia[i] = if kr > 0.0 { kr * s } else { p.inertia[i] * kt * s / p.mass[i] };
    }
}
