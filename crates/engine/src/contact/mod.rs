//! Contacts: their identity, geometry, persistent state and force evaluation.
//!
//! Contacts live in one flat vector sorted by [`Contact::key`]. The key orders disc–disc
//! contacts by (lower index, higher index) and puts disc–wall contacts after them, so the
//! order never depends on threads or hashing.

mod batch;
pub mod detect;
pub mod flat_joint;
pub mod linear;
pub mod parallel_bond;
mod prefetch;

pub use flat_joint::{FlatJoint, FlatJointProps};
pub use linear::{Linear, LinearProps};
pub use parallel_bond::{ParallelBond, ParallelBondProps};

use crate::error::{EngineError, check};
use crate::events::{BondBreakEvent, BondKind};
use crate::particles::Particles;
use crate::walls::Wall;
use batch::{BATCH, Motions, Pieces, Resultant, Resultants};
use glam::DVec2;
pub(crate) use prefetch::streams_beyond_cache;

/// Bit that marks a disc–wall key.
const WALL_BIT: u64 = 1 << 63;

/// Key of a disc–disc contact (order of the indices does not matter).
pub fn ball_ball_key(i: u32, j: u32) -> u64 {
    let (a, b) = if i < j { (i, j) } else { (j, i) };
    ((a as u64) << 32) | b as u64
}

/// Key of a disc–wall contact.
pub fn ball_wall_key(ball: u32, wall: u32) -> u64 {
    WALL_BIT | ((wall as u64) << 32) | ball as u64
}

/// Checks the deformability fields shared by the bonded laws.
pub(crate) fn check_deformability(radius_multiplier: f64, emod: f64, kratio: f64) -> Result<(), EngineError> {
    let (l, k) = (radius_multiplier, kratio);
    check("radius_multiplier", l, l > 0.0 && l.is_finite(), "a multiplier > 0")?;
    check("emod", emod, emod > 0.0 && emod.is_finite(), "a modulus > 0")?;
    check("kratio", k, k > 0.0 && k.is_finite(), "a stiffness ratio > 0")
}

/// Checks the Mohr-Coulomb strength fields shared by the bonded laws.
pub(crate) fn check_strength(
    tensile_strength: f64,
    cohesion: f64,
    friction_angle: f64,
) -> Result<(), EngineError> {
    let s = tensile_strength;
    check("tensile_strength", s, s >= 0.0, "a stress >= 0 (may be infinite)")?;
    check("cohesion", cohesion, cohesion >= 0.0, "a stress >= 0 (may be infinite)")?;
    let (phi, half_pi) = (friction_angle, std::f64::consts::FRAC_PI_2);
    check("friction_angle", phi, (0.0..half_pi).contains(&phi), "an angle in [0, pi/2) rad")
}

/// A linear contact with a parallel bond acting beside it (Potyondy & Cundall 2004).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bonded {
    /// The frictional, no-tension part.
    pub linear: Linear,
    /// The cement, carrying force and moment until it breaks.
    pub bond: ParallelBond,
}

/// The contact law acting at a contact, with its state. Dispatched by `match`. The bonded
/// laws are boxed so that the common linear contact stays small in the contact array.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Law {
    /// Linear springs, no tension, Coulomb slip.
    Linear(Linear),
    /// A flat joint (Potyondy 2012).
    FlatJoint(Box<FlatJoint>),
    /// A linear contact plus a parallel bond.
    ParallelBond(Box<Bonded>),
}

impl Law {
    /// Effective normal, shear (N/m) and rotational (N·m/rad) stiffness for the critical
    /// time step: bonded laws count their fully bonded values whatever the damage.
    pub fn timestep_stiffness(&self) -> (f64, f64, f64) {
        match self {
            Law::Linear(l) => (l.kn, l.ks, 0.0),
            Law::FlatJoint(f) => f.timestep_stiffness(),
            Law::ParallelBond(b) => {
                let (kn, ks, kr) = b.bond.timestep_stiffness();
                (b.linear.kn + kn, b.linear.ks + ks, kr)
            }
        }
    }

    /// Whether the contact must be kept when the two pieces drift out of the search range:
    /// a flat joint until its faces have slid past each other with nothing bonded (brief
    /// §1.4.8), a parallel bond while it is intact.
    pub fn is_persistent(&self) -> bool {
        match self {
            Law::Linear(_) => false,
            Law::FlatJoint(f) => !f.slid_past(),
            Law::ParallelBond(b) => b.bond.is_bonded(),
        }
    }

    /// Elastic energy stored in the contact (J).
    pub fn strain_energy(&self) -> f64 {
        match self {
            Law::Linear(l) => l.strain_energy(),
            Law::FlatJoint(f) => f.strain_energy(),
            Law::ParallelBond(b) => b.linear.strain_energy() + b.bond.strain_energy(),
        }
    }

    /// Frictional work dissipated at the contact since it was created (J).
    pub fn slip_work(&self) -> f64 {
        match self {
            Law::Linear(l) => l.slip_work,
            Law::FlatJoint(f) => f.slip_work(),
            Law::ParallelBond(b) => b.linear.slip_work,
        }
    }

    /// Whether the contact carries load now (or is bonded).
    pub fn is_active(&self) -> bool {
        match self {
            Law::Linear(l) => l.is_active(),
            Law::FlatJoint(f) => f.is_active(),
            Law::ParallelBond(b) => b.bond.is_bonded() || b.linear.is_active(),
        }
    }

    /// Whether any bond or bonded element is intact.
    pub fn is_bonded(&self) -> bool {
        match self {
            Law::Linear(_) => false,
            Law::FlatJoint(f) => f.is_bonded(),
            Law::ParallelBond(b) => b.bond.is_bonded(),
        }
    }
}

/// One contact between two discs or between a disc and a wall.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Contact {
    /// Sort and identity key (see [`ball_ball_key`], [`ball_wall_key`]).
    pub key: u64,
    /// Piece 1: always a disc.
    pub i: u32,
    /// Piece 2: a disc index, or a wall index for a disc–wall contact.
    pub j: u32,
    /// The law and its persistent state.
    pub law: Law,
}

/// What a contact applies to its two pieces in the last step. Kept apart from [`Contact`]
/// in an array of its own, so that summing loads per disc streams through 32 bytes a
/// contact instead of the whole contact state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Load {
    /// Force on piece 2 in the global frame (piece 1 gets the opposite) (N).
    pub force: DVec2,
    /// Moment on piece 1 about its centre, couples included (N·m).
    pub moment1: f64,
    /// Moment on piece 2 about its centre (a wall: about the contact point) (N·m).
    pub moment2: f64,
}

impl Contact {
    /// A new contact with the given law and no force yet.
    pub fn new(key: u64, law: Law) -> Self {
        let (i, j) = if key & WALL_BIT != 0 {
            ((key & 0xffff_ffff) as u32, ((key >> 32) & 0x7fff_ffff) as u32)
        } else {
            ((key >> 32) as u32, (key & 0xffff_ffff) as u32)
        };
        Contact { key, i, j, law }
    }

    /// True for a disc–wall contact (then `j` is a wall index).
    pub fn is_wall(&self) -> bool {
        self.key & WALL_BIT != 0
    }
}

/// Geometry of a contact at the current positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Unit normal from piece 1 towards piece 2.
    pub normal: DVec2,
    /// Gap between the surfaces (negative: overlap) (m).
    pub gap: f64,
    /// Contact point, the middle of the gap or overlap.
    pub point: DVec2,
}

impl Frame {
    /// Tangent t̂ = ẑ × n̂.
    pub fn tangent(&self) -> DVec2 {
        self.normal.perp()
    }

    /// Frame between piece 1 at `c1` of radius `r1` and a surface point `c2` carrying radius
    /// `r2` (0 for a wall's closest point).
    #[inline(always)]
    fn between(c1: DVec2, r1: f64, c2: DVec2, r2: f64) -> Frame {
        let d = c2 - c1;
        let dist = d.length();
        // Coincident centres have no direction: any normal is as good, take x.
        let normal = if dist > 0.0 { d / dist } else { DVec2::X };
        let gap = dist - r1 - r2;
        Frame { normal, gap, point: c1 + (r1 + 0.5 * gap) * normal }
    }
}

#[inline]
/// Frame of a disc at `centre` of radius `radius` against `wall`.
pub fn wall_frame(centre: DVec2, radius: f64, wall: &Wall) -> Frame {
    Frame::between(centre, radius, wall.closest_point(centre), 0.0)
}

/// The moment about its wall's centre of each disc–wall contact among `contacts` (they sort
/// after the disc–disc ones), from `loads` (aligned with `contacts`) at the current positions.
pub(crate) fn wall_moments(contacts: &[Contact], loads: &[Load], p: &Particles, walls: &[Wall]) -> Vec<f64> {
    let first = contacts.partition_point(|c| !c.is_wall());
    let wall_contacts = contacts[first..].iter().zip(&loads[first..]);
    wall_contacts
        .map(|(c, l)| {
            let (i, w) = (c.i as usize, &walls[c.j as usize]);
            let point = wall_frame(p.pos[i], p.radius[i], w).point;
            (point - w.centre()).perp_dot(l.force) + l.moment2
        })
        .collect()
}

/// Frame of contact `c` for the given discs and walls.
#[inline(always)]
pub fn frame(c: &Contact, p: &Particles, walls: &[Wall]) -> Frame {
    let i = c.i as usize;
    if c.is_wall() {
        wall_frame(p.pos[i], p.radius[i], &walls[c.j as usize])
    } else {
        let j = c.j as usize;
        Frame::between(p.pos[i], p.radius[i], p.pos[j], p.radius[j])
    }
}

/// Per-step settings the force evaluation needs.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ForceContext {
    pub dt: f64,
    /// Critical damping ratio of the optional contact dashpots (0: none).
    pub viscous: f64,
    /// Step number and end time stamped on bond-break events.
    pub step: u64,
    pub time: f64,
}

/// Linear force with the optional dashpots: `(F_n, F_s)` on piece 2, compression positive.
#[inline]
fn linear_force(l: &Linear, vn: f64, vs: f64, m_eff: impl Fn() -> f64, viscous: f64) -> (f64, f64) {
    let (mut fn_, mut fs) = (l.fn_, l.fs);
    if viscous > 0.0 && l.fn_ > 0.0 {
        let m = m_eff();
        fn_ -= 2.0 * viscous * (m * l.kn).sqrt() * vn;
        if !l.slipping {
            fs -= 2.0 * viscous * (m * l.ks).sqrt() * vs;
        }
    }
    (fn_, fs)
}

/// Evaluates the forces and moments of consecutive contacts for the current state, updating
/// their laws; bonds that break are appended to `events` in contact order. `prefetch` asks
/// for the boxed laws' state ahead (see [`streams_beyond_cache`]).
pub(crate) fn evaluate(
    contacts: &mut [Contact],
    loads: &mut [Load],
    p: &Particles,
    walls: &[Wall],
    ctx: ForceContext,
    events: &mut Vec<BondBreakEvent>,
    prefetch: bool,
) {
    let (mut pieces, mut kin) = (Pieces::new(), Motions::new());
    let mut resultants = Resultants::new();
    for (cs, ls) in contacts.chunks_mut(BATCH).zip(loads.chunks_mut(BATCH)) {
        pieces.gather(cs, p, walls, prefetch);
        pieces.motions(&mut kin);
        for (k, c) in cs.iter_mut().enumerate() {
            resultants.set(k, respond(c, &kin, k, p, ctx, events));
        }
        pieces.loads(&kin, &resultants, ls);
    }
}

/// A flat joint's totals as the resultant on piece 2 (its normal force is tension positive).
#[inline(always)]
fn joint_resultant(jf: flat_joint::JointForce) -> Resultant {
    Resultant { a: -jf.fn_tension, b: jf.fs, couple: jf.moment }
}

/// Updates one contact's law for the kinematics in lane `k`; `None` when it carries nothing.
#[inline(always)]
fn respond(
    c: &mut Contact,
    kin: &Motions,
    k: usize,
    p: &Particles,
    ctx: ForceContext,
    events: &mut Vec<BondBreakEvent>,
) -> Option<Resultant> {
    // The frame is read from its lanes only where a law needs it: on a break, and by the
    // parallel bond.
    let frame = || kin.frame(k);
    let gap = kin.gap[k];
    let i = c.i as usize;
    let is_wall = c.is_wall();
    let (vn, vs, dspin) = (kin.vn[k], kin.vs[k], kin.dspin[k]);
    let m_eff = || {
        if is_wall {
            p.mass[i]
        } else {
            let j = c.j as usize;
            p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j])
        }
    };
    let (key, j) = (c.key, c.j);
    let event = |kind, element, mode, position, length, sigma, tau, energy| BondBreakEvent {
        step: ctx.step,
        time: ctx.time,
        contact: key,
        particle1: i as u32,
        particle2: j,
        wall: is_wall,
        kind,
        element,
        mode,
        position,
        normal: frame().normal,
        length,
        sigma,
        tau,
        energy,
    };
    Some(match &mut c.law {
        // An open linear contact carries nothing: most listed pairs that are not touching
        // take this exit.
        Law::Linear(l) if gap >= l.ref_gap => {
            l.update(gap, 0.0);
            return None;
        }
        Law::Linear(l) => {
            l.update(gap, vs * ctx.dt);
            let (a, b) = linear_force(l, vn, vs, m_eff, ctx.viscous);
            Resultant { a, b, couple: 0.0 }
        }
        Law::FlatJoint(fj) => {
            let d_shear = vs * ctx.dt;
            let done = match fj.advance(vn * ctx.dt, d_shear, dspin * ctx.dt) {
                Ok(jf) => return Some(joint_resultant(jf)),
                Err(done) => done,
            };
            let mut breaks = Vec::new();
            let jf = fj.update_elements(d_shear, done, &mut breaks);
            for b in breaks {
                let f = frame();
                let at = f.point + b.offset * f.tangent();
                events.push(event(
                    BondKind::FlatJoint,
                    b.element,
                    b.mode,
                    at,
                    b.length,
                    b.sigma,
                    b.tau,
                    b.energy,
                ));
            }
            joint_resultant(jf)
        }
        Law::ParallelBond(b) => {
            b.linear.update(gap, vs * ctx.dt);
            if let Some(br) = b.bond.update(vn * ctx.dt, vs * ctx.dt, dspin * ctx.dt) {
                events.push(event(
                    BondKind::ParallelBond,
                    0,
                    br.mode,
                    frame().point,
                    br.size,
                    br.sigma,
                    br.tau,
                    br.energy,
                ));
            }
            let (fn_, fs) = linear_force(&b.linear, vn, vs, m_eff, ctx.viscous);
            let (bn, bs) = (b.bond.fn_tension(), b.bond.fs());
            Resultant { a: fn_ - bn, b: fs + bs, couple: b.bond.moment() }
        }
    })
}
