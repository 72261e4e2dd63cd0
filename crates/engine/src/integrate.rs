//! Law of motion: gather contact forces per disc in a fixed order, apply local damping and
//! advance with the central-difference (velocity Verlet) scheme.

use crate::contact::Load;
use crate::contact::detect::Adjacency;
use crate::particles::Particles;
use glam::DVec2;
use rayon::prelude::*;

/// Outcome of one motion update over all discs.
pub(crate) struct Motion {
    /// Largest squared displacement since the last contact-list rebuild.
    pub max_drift2: f64,
    /// Lowest index of a disc that blew up.
    pub bad: Option<usize>,
}

/// Settings of one motion update.
pub(crate) struct MotionContext {
    pub dt: f64,
    pub damping: f64,
    pub gravity: DVec2,
}

/// `−α |f| sign(v)`: local non-viscous damping of one degree of freedom (Cundall 1987).
#[inline]
fn damp(f: f64, v: f64, alpha: f64) -> f64 {
    if v == 0.0 { 0.0 } else { -alpha * f.abs() * v.signum() }
}

/// Sums forces on every disc from its contacts (in adjacency order, so the sum is the same
/// for any thread count), then integrates velocity, position and rotation.
pub(crate) fn advance(
    p: &mut Particles,
    loads: &[Load],
    adj: &Adjacency,
    anchor: &[DVec2],
    ctx: &MotionContext,
) -> Motion {
    let dt = ctx.dt;
    let Particles {
        pos,
        vel,
        rot,
        spin,
        radius,
        mass,
        inertial_mass,
        inertial_inertia,
        force,
        moment,
        disp,
        fixity,
        applied,
        damping_frame,
        ..
    } = p;
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .zip(rot.par_iter_mut())
        .zip(spin.par_iter_mut())
        .zip(force.par_iter_mut())
        .zip(moment.par_iter_mut())
        .zip(disp.par_iter_mut())
        .with_min_len(crate::MIN_PAR_LEN)
        .enumerate()
        .map(|(i, ((((((x, v), th), w), f_out), m_out), d))| {
            let mut f = mass[i] * ctx.gravity + applied.get(i).copied().unwrap_or(DVec2::ZERO);
            let mut m = 0.0;
            for &e in adj.of(i) {
                let c = &loads[(e >> 1) as usize];
                if e & 1 == 0 {
                    f -= c.force;
                    m += c.moment1;
                } else {
                    f += c.force;
                    m += c.moment2;
                }
            }
            *f_out = f;
            *m_out = m;
            let fix = fixity[i];
            let (im, ii) = (inertial_mass[i], inertial_inertia[i]);
            // v − 0 is v exactly: without a frame the damping is unchanged bit for bit.
            let u = damping_frame.get(i).copied().unwrap_or(DVec2::ZERO);
            if !fix.vx {
                v.x += (f.x + damp(f.x, v.x - u.x, ctx.damping)) / im * dt;
            }
            if !fix.vy {
                v.y += (f.y + damp(f.y, v.y - u.y, ctx.damping)) / im * dt;
            }
            if !fix.spin {
                *w += (m + damp(m, *w, ctx.damping)) / ii * dt;
            }
            let step = *v * dt;
            *x += step;
            *d += step;
            *th += *w * dt;
            let finite = x.is_finite() && v.is_finite() && w.is_finite();
            let bad = (!finite || step.length_squared() > 0.25 * radius[i] * radius[i]).then_some(i);
            Motion { max_drift2: (*x - anchor[i]).length_squared(), bad }
        })
        .reduce(
            || Motion { max_drift2: 0.0, bad: None },
            |a, b| Motion {
                max_drift2: a.max_drift2.max(b.max_drift2),
                bad: match (a.bad, b.bad) {
                    (Some(x), Some(y)) => Some(x.min(y)),
                    (x, y) => x.or(y),
                },
            },
        )
}
