//! The kinematics and loads of a batch of contacts, lane by lane.
//!
//! A contact's kinematics (a square root, a division, then the relative velocity of the
//! contact point) and its load (the force in the global frame and the moments about the two
//! centres) are straight chains of arithmetic; laid out a lane per contact, the vector units
//! run four contacts at once. Every lane performs exactly the operations of the written form
//! ([`Frame::between`], glam's vector operations), so the results are the same bits; the tests
//! below hold the two side by side.

use super::{Contact, Frame, Load};
use crate::particles::Particles;
use crate::walls::Wall;
use glam::DVec2;

/// What a law applies at a contact: the force on piece 2 is `a·n̂ + b·t̂`, and `couple` acts
/// on piece 2 (its opposite on piece 1).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Resultant {
    pub a: f64,
    pub b: f64,
    pub couple: f64,
}

/// Contacts whose kinematics are computed together before their laws run, lane by lane: the
/// kinematics of one contact are a chain of dependent operations (a square root, a division,
/// then the velocities) that the vector units run for four contacts at once, while a law
/// update is too branchy for them. 64 keep the lanes in L1.
pub(super) const BATCH: usize = 64;

/// One coordinate of a batch's contacts, a lane per contact.
type Lane = [f64; BATCH];

const ZERO: Lane = [0.0; BATCH];

/// The two pieces of a batch's contacts, gathered lane by lane. A wall is piece 2 as its
/// closest point with radius 0 and its velocity, and the `wall` lane selects its velocity
/// as is, so every lane sees exactly the operations of [`Frame::between`] and the written
/// relative velocity.
pub(super) struct Pieces {
    x1: Lane,
    y1: Lane,
    r1: Lane,
    vx1: Lane,
    vy1: Lane,
    w1: Lane,
    x2: Lane,
    y2: Lane,
    r2: Lane,
    vx2: Lane,
    vy2: Lane,
    w2: Lane,
    wall: [bool; BATCH],
}

/// A batch's kinematics, a lane per contact: the frame, then the relative velocity of piece
/// 2's contact point along n̂ and t̂ (m/s) and its spin minus piece 1's (rad/s).
pub(super) struct Motions {
    nx: Lane,
    ny: Lane,
    pub(super) gap: Lane,
    px: Lane,
    py: Lane,
    pub(super) vn: Lane,
    pub(super) vs: Lane,
    pub(super) dspin: Lane,
}

impl Pieces {
    pub(super) fn new() -> Self {
        let z = ZERO;
        Pieces {
            x1: z,
            y1: z,
            r1: z,
            vx1: z,
            vy1: z,
            w1: z,
            x2: z,
            y2: z,
            r2: z,
            vx2: z,
            vy2: z,
            w2: z,
            wall: [false; BATCH],
        }
    }

    /// Gathers the pieces of `cs` (at most [`BATCH`]) into the first lanes, and with
    /// `prefetch` asks for their boxed laws' state.
    #[inline(always)]
    pub(super) fn gather(&mut self, cs: &[Contact], p: &Particles, walls: &[Wall], prefetch: bool) {
        // The disc arrays cut to one length and the batch to at most BATCH contacts, so that
        // one bounds check per piece covers its four arrays and the lanes need none.
        let n = p.pos.len();
        let (pos, radius, vel, spin) = (&p.pos[..n], &p.radius[..n], &p.vel[..n], &p.spin[..n]);
        for (k, c) in cs[..cs.len().min(BATCH)].iter().enumerate() {
            let i = c.i as usize;
            let x1 = pos[i];
            (self.x1[k], self.y1[k], self.r1[k]) = (x1.x, x1.y, radius[i]);
            (self.vx1[k], self.vy1[k], self.w1[k]) = (vel[i].x, vel[i].y, spin[i]);
            let (x2, r2, v2, w2) = if c.is_wall() {
                let w = &walls[c.j as usize];
                (w.closest_point(x1), 0.0, w.velocity, 0.0)
            } else {
                let j = c.j as usize;
                (pos[j], radius[j], vel[j], spin[j])
            };
            (self.x2[k], self.y2[k], self.r2[k]) = (x2.x, x2.y, r2);
            (self.vx2[k], self.vy2[k], self.w2[k]) = (v2.x, v2.y, w2);
            self.wall[k] = c.is_wall();
            if prefetch {
                super::prefetch::prefetch(&c.law);
            }
        }
    }

    /// The kinematics of every lane: [`Frame::between`], then the contact point's relative
    /// velocity, operation for operation as the vector types write them.
    #[inline(always)]
    pub(super) fn motions(&self, out: &mut Motions) {
        for k in 0..BATCH {
            let (dx, dy) = (self.x2[k] - self.x1[k], self.y2[k] - self.y1[k]);
            let dist = (dx * dx + dy * dy).sqrt();
            let (nx, ny) = if dist > 0.0 { (dx / dist, dy / dist) } else { (1.0, 0.0) };
            let gap = dist - self.r1[k] - self.r2[k];
            let s = self.r1[k] + 0.5 * gap;
            let (px, py) = (self.x1[k] + s * nx, self.y1[k] + s * ny);
            let vx1 = self.vx1[k] + self.w1[k] * -(py - self.y1[k]);
            let vy1 = self.vy1[k] + self.w1[k] * (px - self.x1[k]);
            let (vx2, vy2) = if self.wall[k] {
                (self.vx2[k], self.vy2[k])
            } else {
                (self.vx2[k] + self.w2[k] * -(py - self.y2[k]), self.vy2[k] + self.w2[k] * (px - self.x2[k]))
            };
            let (ux, uy) = (vx2 - vx1, vy2 - vy1);
            out.nx[k] = nx;
            out.ny[k] = ny;
            out.gap[k] = gap;
            out.px[k] = px;
            out.py[k] = py;
            out.vn[k] = ux * nx + uy * ny;
            out.vs[k] = ux * -ny + uy * nx;
            out.dspin[k] = self.w2[k] - self.w1[k];
        }
    }

    /// Writes the loads of the first `loads.len()` lanes from their laws' resultants: the
    /// force `a·n̂ + b·t̂` on piece 2 and the moments about each piece's centre (a wall's
    /// about the contact point), as the vector types write them. Branch-free: a lane that
    /// carries nothing computes a load from zeros and masks it to the default load.
    #[inline(always)]
    pub(super) fn loads(&self, kin: &Motions, res: &Resultants, loads: &mut [Load]) {
        for (k, load) in loads.iter_mut().enumerate() {
            let (a, b, couple) = (res.a[k], res.b[k], res.couple[k]);
            let (nx, ny, px, py) = (kin.nx[k], kin.ny[k], kin.px[k], kin.py[k]);
            let force = DVec2::new(a * nx + b * -ny, a * ny + b * nx);
            let (x1, y1) = (self.x1[k], self.y1[k]);
            let (x2, y2) = if self.wall[k] { (px, py) } else { (self.x2[k], self.y2[k]) };
            let moment1 = (px - x1) * -force.y - (py - y1) * -force.x - couple;
            let moment2 = (px - x2) * force.y - (py - y2) * force.x + couple;
            let keep = |v: f64| f64::from_bits(v.to_bits() & res.mask[k]);
            let force = DVec2::new(keep(force.x), keep(force.y));
            *load = Load { force, moment1: keep(moment1), moment2: keep(moment2) };
        }
    }
}

/// A batch's resultants, a lane per contact; `mask` is all ones where the law carries a
/// load and zero where it carries nothing.
pub(super) struct Resultants {
    a: Lane,
    b: Lane,
    couple: Lane,
    mask: [u64; BATCH],
}

impl Resultants {
    pub(super) fn new() -> Self {
        Resultants { a: ZERO, b: ZERO, couple: ZERO, mask: [0; BATCH] }
    }

    /// Stores lane `k`'s resultant, `None` when the law carries nothing.
    #[inline(always)]
    pub(super) fn set(&mut self, k: usize, r: Option<Resultant>) {
        let (r, mask) = match r {
            Some(r) => (r, u64::MAX),
            None => (Resultant::default(), 0),
        };
        (self.a[k], self.b[k], self.couple[k], self.mask[k]) = (r.a, r.b, r.couple, mask);
    }
}

impl Motions {
    pub(super) fn new() -> Self {
        let z = ZERO;
        Motions { nx: z, ny: z, gap: z, px: z, py: z, vn: z, vs: z, dspin: z }
    }

    /// Lane `k`'s frame: read where a law needs it, not for every contact.
    #[inline(always)]
    pub(super) fn frame(&self, k: usize) -> Frame {
        Frame {
            normal: DVec2::new(self.nx[k], self.ny[k]),
            gap: self.gap[k],
            point: DVec2::new(self.px[k], self.py[k]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Law, Linear, LinearProps, ball_ball_key, ball_wall_key, frame};
    use proptest::prelude::*;

    /// The relative motion of a contact's two pieces: the frame, the relative velocity of
    /// piece 2's contact point along n̂ and t̂ (m/s), and the spin of piece 2 minus piece 1's.
    #[derive(Clone, Copy, Debug)]
    struct Kinematics {
        frame: Frame,
        vn: f64,
        vs: f64,
        dspin: f64,
    }

    impl Motions {
        fn get(&self, k: usize) -> Kinematics {
            Kinematics { frame: self.frame(k), vn: self.vn[k], vs: self.vs[k], dspin: self.dspin[k] }
        }
    }

    /// A coordinate from a coarse set, so that coincident centres, zero and negative-zero
    /// velocities come up often.
    fn coord() -> impl Strategy<Value = f64> {
        prop_oneof![Just(0.0), Just(-0.0), Just(1.0), -2.0..2.0f64]
    }

    fn vector() -> impl Strategy<Value = DVec2> {
        (coord(), coord()).prop_map(|(x, y)| DVec2::new(x, y))
    }

    /// Discs (centre, radius, velocity, spin), two walls' velocities, and contacts as
    /// (piece 1, piece 2, whether piece 2 is a wall).
    type Scene = (Vec<(DVec2, f64, DVec2, f64)>, [DVec2; 2], Vec<(usize, usize, bool)>);

    fn scene() -> impl Strategy<Value = Scene> {
        let disc = (vector(), 0.1..1.0f64, vector(), coord());
        (prop::collection::vec(disc, 2..8), [vector(), vector()]).prop_flat_map(|(discs, wv)| {
            let n = discs.len();
            let pair = (0..n, 0..n, any::<bool>());
            (Just(discs), Just(wv), prop::collection::vec(pair, 1..150))
        })
    }

    fn build(s: &Scene) -> (Particles, Vec<Wall>, Vec<Contact>) {
        let (discs, wv, pairs) = s;
        let mut p = Particles::default();
        for &(x, r, v, w) in discs {
            let i = p.add(x, r, 2650.0, 1.0);
            (p.vel[i], p.spin[i]) = (v, w);
        }
        let props = LinearProps { emod: 1.0e9, kratio: 1.5, friction: 0.5 };
        let mut walls = vec![
            Wall::new(DVec2::new(-3.0, -1.0), DVec2::new(3.0, -1.5), props),
            Wall::new(DVec2::new(0.5, 0.5), DVec2::new(0.5, 0.5), props),
        ];
        walls[0].velocity = wv[0];
        walls[1].velocity = wv[1];
        let contacts = pairs
            .iter()
            .filter(|&&(i, j, wall)| wall || i != j)
            .map(|&(i, j, wall)| {
                let key = if wall {
                    ball_wall_key(i as u32, (j % 2) as u32)
                } else {
                    ball_ball_key(i as u32, j as u32)
                };
                Contact::new(key, Law::Linear(Linear::new(1.0, 1.0, 0.5)))
            })
            .collect();
        (p, walls, contacts)
    }

    /// The kinematics as written with the vector types, contact by contact.
    fn written(c: &Contact, p: &Particles, walls: &[Wall]) -> Kinematics {
        let i = c.i as usize;
        let f = frame(c, p, walls);
        let v1 = p.vel[i] + p.spin[i] * (f.point - p.pos[i]).perp();
        let (v2, w2) = if c.is_wall() {
            (walls[c.j as usize].velocity, 0.0)
        } else {
            let j = c.j as usize;
            (p.vel[j] + p.spin[j] * (f.point - p.pos[j]).perp(), p.spin[j])
        };
        let u = v2 - v1;
        Kinematics { frame: f, vn: u.dot(f.normal), vs: u.dot(f.tangent()), dspin: w2 - p.spin[i] }
    }

    /// The load as written with the vector types.
    fn written_load(c: &Contact, p: &Particles, k: &Kinematics, r: Option<Resultant>) -> Load {
        let Some(r) = r else { return Load::default() };
        let f = k.frame;
        let force = r.a * f.normal + r.b * f.tangent();
        let x2 = if c.is_wall() { f.point } else { p.pos[c.j as usize] };
        Load {
            force,
            moment1: (f.point - p.pos[c.i as usize]).perp_dot(-force) - r.couple,
            moment2: (f.point - x2).perp_dot(force) + r.couple,
        }
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn kinematics_bits(k: &Kinematics) -> Vec<u64> {
        let f = k.frame;
        bits(&[f.normal.x, f.normal.y, f.gap, f.point.x, f.point.y, k.vn, k.vs, k.dspin])
    }

    fn load_bits(l: &Load) -> Vec<u64> {
        bits(&[l.force.x, l.force.y, l.moment1, l.moment2])
    }

    proptest! {
        #[test]
        fn lanes_give_the_written_kinematics_and_loads_bit_for_bit(
            s in scene(),
            forces in prop::collection::vec(prop::option::of((coord(), coord(), coord())), BATCH),
        ) {
            let (p, walls, contacts) = build(&s);
            let (mut pieces, mut kin) = (Pieces::new(), Motions::new());
            let resultants: Vec<_> = forces.iter().map(|f| f.map(|(a, b, couple)| Resultant { a, b, couple })).collect();
            let mut res = Resultants::new();
            for (k, &r) in resultants.iter().enumerate() {
                res.set(k, r);
            }
            for cs in contacts.chunks(BATCH) {
                pieces.gather(cs, &p, &walls, false);
                pieces.motions(&mut kin);
                let mut loads = vec![Load::default(); cs.len()];
                pieces.loads(&kin, &res, &mut loads);
                for (k, c) in cs.iter().enumerate() {
                    let w = written(c, &p, &walls);
                    prop_assert_eq!(kinematics_bits(&kin.get(k)), kinematics_bits(&w), "contact {}", k);
                    let l = written_load(c, &p, &w, resultants[k]);
                    prop_assert_eq!(load_bits(&loads[k]), load_bits(&l), "load {}", k);
                }
            }
        }
    }
}
