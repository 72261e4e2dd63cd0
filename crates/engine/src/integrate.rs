//! Law of motion: gather contact forces per disc in a fixed order, apply local damping and
//! advance with the central-difference (velocity Verlet) scheme.

use crate::contact::Load;
use crate::contact::detect::Adjacency;
use crate::particles::{DampingFrame, Particles, axial_flow, disc_frame, group_frame};
use crate::split::{self, Split};
use glam::DVec2;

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

/// Discs per block of a thread's part, at most (the frame's flow is buffered a block at a
/// time), and the fewest worth a part of their own.
const BLOCK: usize = 1024;

/// Sums forces on every disc from its contacts (in adjacency order, so the sum is the same
/// for any thread count), then integrates velocity, position and rotation.
pub(crate) fn advance(
    split: &mut Split,
    p: &mut Particles,
    loads: &[Load],
    adj: &Adjacency,
    anchor: &[DVec2],
    ctx: &MotionContext,
) -> Motion {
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
    let fixed = Fixed { radius, mass, inertial_mass, inertial_inertia, fixity, applied, anchor };
    let damping_frame = &*damping_frame;
    let cuts = split.cuts(pos.len(), BLOCK, rayon::current_num_threads());
    let parts: Vec<(usize, Block)> = split::parts(pos, &cuts)
        .into_iter()
        .zip(split::parts(vel, &cuts))
        .zip(split::parts(rot, &cuts))
        .zip(split::parts(spin, &cuts))
        .zip(split::parts(force, &cuts))
        .zip(split::parts(moment, &cuts))
        .zip(split::parts(disp, &cuts))
        .zip(&cuts)
        .map(|(((((((x, v), th), w), f), m), d), &first)| (first, Block { x, v, th, w, f, m, d }))
        .collect();
    let done = split.run(&cuts, parts, |(first, part)| {
        part.blocks(first).fold(Motion::NONE, |acc, (first, block)| {
            acc.and(advance_block(block, first, &fixed, loads, adj, ctx, damping_frame))
        })
    });
    done.into_iter().fold(Motion::NONE, Motion::and)
}

/// Advances one block of at most [`BLOCK`] discs, the first of which is disc `first`, with
/// one loop per kind of frame, so that none tests the kind disc by disc.
fn advance_block(
    block: Block,
    first: usize,
    fixed: &Fixed,
    loads: &[Load],
    adj: &Adjacency,
    ctx: &MotionContext,
    damping_frame: &DampingFrame,
) -> Motion {
    match damping_frame {
        DampingFrame::Rest => block.advance(first, fixed, loads, adj, ctx, |_, _| DVec2::ZERO),
        DampingFrame::Discs(u) => block.advance(first, fixed, loads, adj, ctx, |i, _| disc_frame(u, i)),
        DampingFrame::Groups { group, velocity } => {
            block.advance(first, fixed, loads, adj, ctx, |i, _| group_frame(group, velocity, i))
        }
        DampingFrame::Axial { bottom, top } => {
            // The flow's division in a loop of its own: inside the integration it lengthened
            // each disc's chain of dependent operations, and the UCS's motion update took
            // 18 % longer than with the frames written beforehand.
            let mut flow = [DVec2::ZERO; BLOCK];
            for (u, &x) in flow.iter_mut().zip(&*block.x) {
                *u = axial_flow(*bottom, *top, x);
            }
            block.advance(first, fixed, loads, adj, ctx, |i, _| flow[i - first])
        }
    }
}

impl Motion {
    /// Nothing moved, nothing blew up.
    const NONE: Motion = Motion { max_drift2: 0.0, bad: None };

    /// Both outcomes in one: the larger drift, the lower bad disc.
    fn and(self, other: Motion) -> Motion {
        Motion {
            max_drift2: self.max_drift2.max(other.max_drift2),
            bad: match (self.bad, other.bad) {
                (Some(x), Some(y)) => Some(x.min(y)),
                (x, y) => x.or(y),
            },
        }
    }
}

/// The disc data a motion update reads only.
struct Fixed<'a> {
    radius: &'a [f64],
    mass: &'a [f64],
    inertial_mass: &'a [f64],
    inertial_inertia: &'a [f64],
    fixity: &'a [crate::Fixity],
    applied: &'a [DVec2],
    anchor: &'a [DVec2],
}

/// Consecutive discs' integrated state: a thread's part, or a block of it.
struct Block<'a> {
    x: &'a mut [DVec2],
    v: &'a mut [DVec2],
    th: &'a mut [f64],
    w: &'a mut [f64],
    f: &'a mut [DVec2],
    m: &'a mut [f64],
    d: &'a mut [DVec2],
}

impl<'a> Block<'a> {
    /// The part's blocks of at most [`BLOCK`] discs, each with the index of its first disc
    /// (the part's first is `first`).
    fn blocks(self, first: usize) -> impl Iterator<Item = (usize, Block<'a>)> {
        let Block { x, v, th, w, f, m, d } = self;
        x.chunks_mut(BLOCK)
            .zip(v.chunks_mut(BLOCK))
            .zip(th.chunks_mut(BLOCK))
            .zip(w.chunks_mut(BLOCK))
            .zip(f.chunks_mut(BLOCK))
            .zip(m.chunks_mut(BLOCK))
            .zip(d.chunks_mut(BLOCK))
            .enumerate()
            .map(move |(k, ((((((x, v), th), w), f), m), d))| {
                (first + k * BLOCK, Block { x, v, th, w, f, m, d })
            })
    }

    /// Advances the block's discs, the first of which is disc `first`; `frame(i, x)` is the
    /// damping frame's velocity for disc `i` at its start-of-step centre `x`.
    #[inline(always)]
    fn advance(
        self,
        first: usize,
        s: &Fixed,
        loads: &[Load],
        adj: &Adjacency,
        ctx: &MotionContext,
        frame: impl Fn(usize, DVec2) -> DVec2,
    ) -> Motion {
        let (dt, alpha) = (ctx.dt, ctx.damping);
        // Every array cut to the block's length once, so that the loops below index them
        // without a bounds check each.
        let len = self.x.len();
        let Block { x: xs, v: vs, th: ths, w: ws, f: fs, m: ms, d: ds } = self;
        let (vs, ths, ws) = (&mut vs[..len], &mut ths[..len], &mut ws[..len]);
        let (fs, ms, ds) = (&mut fs[..len], &mut ms[..len], &mut ds[..len]);
        let block = first..first + len;
        let (fixity, inertial_mass) = (&s.fixity[block.clone()], &s.inertial_mass[block.clone()]);
        let (inertial_inertia, radius) = (&s.inertial_inertia[block.clone()], &s.radius[block.clone()]);
        let anchor = &s.anchor[block];
        // m·0 + 0 is +0 for any mass and either zero's sign, which the sum starts from too.
        let body = ctx.gravity != DVec2::ZERO || !s.applied.is_empty();
        // Two loops: the gather's chain of additions and the integration's divisions overlap
        // across discs when each loop is short.
        for k in 0..len {
            let i = first + k;
            let mut f = if body {
                s.mass[i] * ctx.gravity + s.applied.get(i).copied().unwrap_or(DVec2::ZERO)
            } else {
                DVec2::ZERO
            };
            let mut m = 0.0;
            for &e in adj.of(i) {
                // Branch-free: a disc's sides alternate unpredictably. `f + (−1)·F` is
                // `f − F` exactly, so the sum is the same bit for bit.
                let c = &loads[(e >> 1) as usize];
                let side = (e & 1) as usize;
                f += [-1.0, 1.0][side] * c.force;
                m += [c.moment1, c.moment2][side];
            }
            fs[k] = f;
            ms[k] = m;
        }
        let mut out = Motion { max_drift2: 0.0, bad: None };
        for k in 0..len {
            let i = first + k;
            let (f, m) = (fs[k], ms[k]);
            let fix = fixity[k];
            let (im, ii) = (inertial_mass[k], inertial_inertia[k]);
            // v − 0 is v exactly: without a frame the damping is unchanged bit for bit.
            let u = frame(i, xs[k]);
            // Locals, stored once: storing v.x and v.y apart and loading v whole stalls the
            // store forwarding.
            let mut v = vs[k];
            if !fix.vx {
                v.x += (f.x + damp(f.x, v.x - u.x, alpha)) / im * dt;
            }
            if !fix.vy {
                v.y += (f.y + damp(f.y, v.y - u.y, alpha)) / im * dt;
            }
            let mut w = ws[k];
            if !fix.spin {
                w += (m + damp(m, w, alpha)) / ii * dt;
            }
            let step = v * dt;
            let x = xs[k] + step;
            xs[k] = x;
            vs[k] = v;
            ws[k] = w;
            ds[k] += step;
            ths[k] += w * dt;
            let finite = x.is_finite() && v.is_finite() && w.is_finite();
            if out.bad.is_none() && (!finite || step.length_squared() > 0.25 * radius[k] * radius[k]) {
                out.bad = Some(i);
            }
            out.max_drift2 = out.max_drift2.max((x - anchor[k]).length_squared());
        }
        out
    }
}
