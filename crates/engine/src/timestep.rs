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
/// counts, loaded or not, because a listed pair may close before the next rebuild; with
/// `loaded_only` only the contacts that carry load now count (the actual stiffness matrix).
/// `floor` is the stiffness a disc without any contact would meet on its first one, so
/// isolated discs still get a finite step.
pub fn disc_stiffness(
    p: &Particles,
    walls: &[Wall],
    contacts: &[Contact],
    adj: &Adjacency,
    loaded_only: bool,
    floor: impl Fn(usize) -> (f64, f64) + Sync,
) -> Vec<(f64, f64)> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let r2 = p.radius[i] * p.radius[i];
            let (mut kx, mut ky, mut kr) = (0.0, 0.0, 0.0);
            for &e in adj.of(i) {
                let c = &contacts[(e >> 1) as usize];
                if loaded_only && !c.law.is_active() {
                    continue;
                }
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

/// The smallest `min(sqrt(m/k_tran), sqrt(I/k_rot))` over discs, with the disc that sets it.
/// With `skip_prescribed`, prescribed degrees of freedom set no limit, since they are not
/// integrated (both velocity components fixed: no translational limit; fixed spin: no
/// rotational one).
pub fn period_scale(p: &Particles, k: &[(f64, f64)], skip_prescribed: bool) -> (f64, usize) {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let (kt, kr) = k[i];
            let fix = if skip_prescribed { p.fixity[i] } else { crate::Fixity::FREE };
            let a = if fix.vx && fix.vy { f64::INFINITY } else { (p.mass[i] / kt).sqrt() };
            let b = if kr > 0.0 && !fix.spin { (p.inertia[i] / kr).sqrt() } else { f64::INFINITY };
            (a.min(b), i)
        })
        .reduce(|| (f64::INFINITY, usize::MAX), |x, y| if (y.0, y.1) < (x.0, x.1) { y } else { x })
}

/// Largest step that is not certainly unstable: `2 × period_scale`. For a stiffness matrix K
/// and masses m, the highest squared frequency is at least every diagonal ratio K_ii/m_i
/// (Rayleigh quotient of a unit vector), and central differences need `Δt < 2/ω_max`; so a
/// step above `2·sqrt(m_i/K_ii)` for any degree of freedom blows up.
pub fn certain_instability(p: &Particles, k: &[(f64, f64)]) -> (f64, usize) {
    let (scale, i) = period_scale(p, k, true);
    (2.0 * scale, i)
}

/// Sets the inertial masses so that each disc is stable at `dt`: `m' = k (dt/safety)²`.
pub fn scale_density(p: &mut Particles, k: &[(f64, f64)], dt: f64, safety: f64) {
    let s = (dt / safety) * (dt / safety);
    for (i, &(kt, kr)) in k.iter().enumerate() {
        p.inertial_mass[i] = kt * s;
        p.inertial_inertia[i] = if kr > 0.0 { kr * s } else { p.inertia[i] * kt * s / p.mass[i] };
    }
}
