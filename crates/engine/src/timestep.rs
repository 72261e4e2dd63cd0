//! Critical time step from masses and contact stiffnesses (PFC's rule), and density scaling.

use crate::contact::Contact;
use crate::contact::detect::Adjacency;
use crate::particles::Particles;
use rayon::prelude::*;

/// Sums of the timestep stiffnesses acting on each disc: translational and rotational.
///
/// Every listed contact counts, loaded or not, because a pair in the list may close within
/// the next steps. Rotation gets `k_s·R²` per contact (lever arm bounded by the radius) plus
/// the law's own rotational stiffness. `floor` is the stiffness a disc without any contact
/// would meet on its first one, so isolated discs still get a finite step.
pub fn disc_stiffness(
    p: &Particles,
    contacts: &[Contact],
    adj: &Adjacency,
    floor: impl Fn(usize) -> (f64, f64) + Sync,
) -> Vec<(f64, f64)> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let r2 = p.radius[i] * p.radius[i];
            let (mut kt, mut kr) = (0.0, 0.0);
            for &e in adj.of(i) {
                let (kn, ks, rot) = contacts[(e >> 1) as usize].law.timestep_stiffness();
                kt += kn + ks;
                kr += rot + ks * r2;
            }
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
