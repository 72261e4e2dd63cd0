//! The model and its step loop: detection when needed, contact forces in parallel, wall
//! resultants, motion.

use crate::cache;
use crate::contact::detect::{self, Adjacency};
use crate::contact::{self, Contact, ForceContext, Law, Linear, LinearProps, Load};
use crate::domain::{Domain, Escape};
use crate::error::EngineError;
use crate::events::BondBreakEvent;
use crate::integrate::{self, MotionContext};
use crate::params::{StepParams, Timestep};
use crate::particles::Particles;
use crate::split::{self, Split};
use crate::timestep;
use crate::walls::Wall;
use glam::DVec2;

/// Fewest contacts worth a parallel part of the force evaluation (see `integrate::BLOCK`).
const CONTACT_PART: usize = 2048;

/// A saved model: what [`World::state`] returns and [`World::from_state`] takes.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WorldState {
    /// The discs.
    pub particles: Particles,
    /// The walls.
    pub walls: Vec<Wall>,
    /// Integration settings.
    pub params: StepParams,
    /// Linear-law properties of new disc–disc contacts.
    pub ball_ball: LinearProps,
    /// Steps taken.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// The contacts, sorted by key, with their law state.
    pub contacts: Vec<Contact>,
    /// Frictional work of contacts that no longer exist (J).
    pub retired_slip_work: f64,
}

/// A 2D DEM model: discs, walls, contacts and the integration state.
#[derive(Clone, Debug)]
pub struct World {
    /// The discs.
    pub particles: Particles,
    /// The walls.
    pub walls: Vec<Wall>,
    /// Integration settings; change them between steps freely.
    pub params: StepParams,
    /// Linear-law properties given to every new disc–disc contact.
    pub ball_ball: LinearProps,
    /// Steps taken.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    contacts: Vec<Contact>,
    loads: Vec<Load>,
    adjacency: Adjacency,
    /// Index of the first disc–wall contact (they sort after all disc–disc ones).
    first_wall_contact: usize,
    /// Disc positions and wall displacements at the last rebuild.
    anchor: Vec<DVec2>,
    wall_anchor: Vec<DVec2>,
    dt: f64,
    /// The parameters the current contact list and time step were made with.
    applied: Option<StepParams>,
    stale: bool,
    rebuilds: u64,
    /// Frictional work of contacts that no longer exist (J).
    retired_slip_work: f64,
    /// Bond breaks since the last [`World::take_events`].
    events: Vec<BondBreakEvent>,
    /// Whether the force pass prefetches the boxed laws (set at each rebuild).
    prefetch: bool,
    /// The skin the contact list was built with: the drift that makes it stale is measured
    /// against it, and keeping it saves the step a pass over every radius.
    built_skin: f64,
    /// Where the force and motion passes cut the contacts and the discs between threads.
    contact_split: Split,
    disc_split: Split,
    /// Where free discs that touch nothing are taken out of the motion ([`World::set_domain`]).
    domain: Option<Domain>,
    escapes: Vec<Escape>,
}

impl World {
    /// An empty model with the given step parameters and disc–disc contact properties.
    pub fn new(params: StepParams, ball_ball: LinearProps) -> Self {
        World {
            particles: Particles::default(),
            walls: Vec::new(),
            params,
            ball_ball,
            step: 0,
            time: 0.0,
            contacts: Vec::new(),
            loads: Vec::new(),
            adjacency: Adjacency::default(),
            first_wall_contact: 0,
            anchor: Vec::new(),
            wall_anchor: Vec::new(),
            dt: 0.0,
            applied: None,
            stale: true,
            rebuilds: 0,
            retired_slip_work: 0.0,
            events: Vec::new(),
            prefetch: false,
            built_skin: 0.0,
            contact_split: Split::default(),
            disc_split: Split::default(),
            domain: None,
            escapes: Vec::new(),
        }
    }

    /// Adds a disc of the given radius and density at rest; returns its index.
    pub fn add_disc(&mut self, pos: DVec2, radius: f64, density: f64) -> usize {
        self.stale = true;
        self.particles.add(pos, radius, density, self.params.thickness)
    }

    /// Adds a wall; returns its index.
    pub fn add_wall(&mut self, wall: Wall) -> usize {
        self.stale = true;
        self.walls.push(wall);
        self.walls.len() - 1
    }

    /// Forces a contact-list rebuild and a new time step before the next step; call it after
    /// editing discs, walls or properties directly.
    pub fn invalidate(&mut self) {
        self.stale = true;
    }

    /// The contacts, sorted by key.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Replaces the law of contact `k` (for example to install a bond) and schedules a new
    /// time step.
    pub fn set_law(&mut self, k: usize, law: Law) {
        self.contacts[k].law = law;
        self.stale = true;
    }

    /// Removes the discs for which `keep(i)` is false, with their contacts (carving a
    /// specimen); the others keep their order and contact history. Pending bond-break events
    /// are discarded, as their indices no longer hold. Returns the map from old to new disc
    /// index.
    pub fn remove_discs(&mut self, keep: impl Fn(usize) -> bool) -> Vec<Option<u32>> {
        let map = self.particles.retain(keep);
        self.retain_contacts(|c| {
            let i = map[c.i as usize]?;
            if c.is_wall() { Some((i, c.j)) } else { Some((i, map[c.j as usize]?)) }
        });
        map
    }

    /// Removes the walls for which `keep(k)` is false, with their contacts (releasing a
    /// specimen from its vessel); the others keep their order. Pending bond-break events are
    /// discarded.
    pub fn remove_walls(&mut self, keep: impl Fn(usize) -> bool) {
        let mut map = Vec::with_capacity(self.walls.len());
        let mut next = 0u32;
        for k in 0..self.walls.len() {
            map.push(keep(k).then(|| {
                next += 1;
                next - 1
            }));
        }
        let mut k = 0;
        self.walls.retain(|_| {
            k += 1;
            map[k - 1].is_some()
        });
        self.retain_contacts(
            |c| if c.is_wall() { Some((c.i, map[c.j as usize]?)) } else { Some((c.i, c.j)) },
        );
    }

    /// Keeps the contacts for which `renumber` gives new piece indices, re-keyed. Renumbering
    /// is monotonic, so the key order is kept.
    fn retain_contacts(&mut self, renumber: impl Fn(&Contact) -> Option<(u32, u32)>) {
        let old = std::mem::take(&mut self.contacts);
        let loads = std::mem::take(&mut self.loads);
        for (c, l) in old.into_iter().zip(loads.into_iter().chain(std::iter::repeat(Load::default()))) {
            match renumber(&c) {
                Some((i, j)) => {
                    let key =
                        if c.is_wall() { contact::ball_wall_key(i, j) } else { contact::ball_ball_key(i, j) };
                    self.contacts.push(Contact { key, i, j, ..c });
                    self.loads.push(l);
                }
                None => self.retired_slip_work += c.law.slip_work(),
            }
        }
        self.events.clear();
        self.stale = true;
    }

    /// Everything needed to carry on from this state: discs, walls, contacts with their full
    /// law state, settings and the clock. Caches (contact grid, adjacency, time step) are
    /// rebuilt by [`World::from_state`].
    pub fn state(&self) -> WorldState {
        WorldState {
            particles: self.particles.clone(),
            walls: self.walls.clone(),
            params: self.params,
            ball_ball: self.ball_ball,
            step: self.step,
            time: self.time,
            contacts: self.contacts.clone(),
            retired_slip_work: self.retired_slip_work,
        }
    }

    /// Rebuilds a model from a saved state. The contact list is re-detected at the first step
    /// and merged with the saved contacts, so their history is kept.
    pub fn from_state(s: WorldState) -> Self {
        let mut w = World::new(s.params, s.ball_ball);
        w.loads = vec![Load::default(); s.contacts.len()];
        w.particles = s.particles;
        w.walls = s.walls;
        w.step = s.step;
        w.time = s.time;
        w.contacts = s.contacts;
        w.retired_slip_work = s.retired_slip_work;
        w
    }

    /// Bond breaks recorded since the last call, in step order and, within a step, in
    /// contact-key then element order.
    pub fn take_events(&mut self) -> Vec<BondBreakEvent> {
        std::mem::take(&mut self.events)
    }

    /// Bond breaks recorded since the last [`World::take_events`], without taking them, in
    /// the same order. A monitor that must react within the step a bond broke (the
    /// acoustic-emission sources of the lab crate) reads the tail of this after each step,
    /// while the crack catalogue still takes them at its own pace.
    pub fn pending_events(&self) -> &[BondBreakEvent] {
        &self.events
    }

    /// The loads of the last step, aligned with [`World::contacts`].
    pub fn loads(&self) -> &[Load] {
        &self.loads
    }

    /// For each disc, its contacts (CSR table), valid until the next rebuild.
    pub fn adjacency(&self) -> &Adjacency {
        &self.adjacency
    }

    /// Mutable access to the contacts' laws and state (not to their identity).
    pub fn contacts_mut(&mut self) -> &mut [Contact] {
        &mut self.contacts
    }

    /// Time step of the last (or, when stale, the next) step (s).
    pub fn dt(&mut self) -> Result<f64, EngineError> {
        self.refresh()?;
        Ok(self.dt)
    }

    /// Sets the box outside which a free disc with no listed contact is fixed at rest where
    /// it is (`None`: no domain, the default). The check runs only when the contact list is
    /// due for a rebuild, which is what a flying disc costs, so it adds nothing to a step.
    /// The domain is a machine's setting: it is not part of [`World::state`].
    pub fn set_domain(&mut self, domain: Option<Domain>) -> Result<(), EngineError> {
        if let Some(d) = &domain {
            d.validate()?;
        }
        self.domain = domain;
        Ok(())
    }

    /// The domain set by [`World::set_domain`].
    pub fn domain(&self) -> Option<Domain> {
        self.domain
    }

    /// The discs taken out of the motion by the domain, in the order they left it (their
    /// indices as they were then: [`World::remove_discs`] does not renumber them).
    pub fn escapes(&self) -> &[Escape] {
        &self.escapes
    }

    /// How many times the contact list was rebuilt.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Frictional work dissipated since the start (J).
    pub fn friction_work(&self) -> f64 {
        self.retired_slip_work + crate::measure::ordered_sum(&self.contacts, |c| c.law.slip_work())
    }

    fn skin(&self) -> f64 {
        self.params.skin.unwrap_or(0.2 * self.particles.mean_radius())
    }

    /// Rebuilds the contact list and time step if anything made them stale, including a
    /// change of [`World::params`].
    pub fn refresh(&mut self) -> Result<(), EngineError> {
        if self.stale || self.applied != Some(self.params) {
            self.params.validate()?;
            self.rebuild();
            self.update_timestep()?;
            self.applied = Some(self.params);
            self.stale = false;
        }
        Ok(())
    }

    fn rebuild(&mut self) {
        let t = self.params.thickness;
        self.built_skin = self.skin();
        let reach = self.built_skin + self.params.activation_distance;
        let mut keys = detect::ball_pairs(&self.particles, reach);
        keys.extend(detect::wall_pairs(&self.particles, &self.walls, self.built_skin));
        let (p, walls, bb) = (&self.particles, &self.walls, self.ball_ball);
        let merged = detect::merge(&mut self.contacts, &keys, |key| {
            let c = Contact::new(key, Law::Linear(Linear::new(0.0, 0.0, 0.0)));
            let (props, r2) = if c.is_wall() {
                (walls[c.j as usize].props, None)
            } else {
                (bb, Some(p.radius[c.j as usize]))
            };
            let (kn, ks) = props.stiffness(p.radius[c.i as usize], r2, t);
            Contact { law: Law::Linear(Linear::new(kn, ks, props.friction)), ..c }
        });
        self.retired_slip_work += merged.dropped.iter().map(|c| c.law.slip_work()).sum::<f64>();
        detect::rearrange(&mut self.loads, &merged.origin, Load::default(), Load::default);
        self.adjacency.rebuild(self.particles.len(), &self.contacts);
        self.first_wall_contact = self.contacts.partition_point(|c| !c.is_wall());
        let (contacts, discs) = (&self.contacts, self.particles.len());
        self.prefetch = contact::streams_beyond_cache(contacts, discs, cache::last_level_bytes());
        self.anchor.clone_from(&self.particles.pos);
        self.wall_anchor = self.walls.iter().map(|w| w.disp).collect();
        self.rebuilds += 1;
    }

    fn update_timestep(&mut self) -> Result<(), EngineError> {
        let t = self.params.thickness;
        let bb = self.ball_ball;
        let p = &self.particles;
        let stiffness = |loaded_only| {
            timestep::disc_stiffness(p, &self.walls, &self.contacts, &self.adjacency, loaded_only, |i| {
                let (kn, ks) = bb.stiffness(p.radius[i], Some(p.radius[i]), t);
                (kn, ks * p.radius[i] * p.radius[i])
            })
        };
        self.dt = match self.params.timestep {
            Timestep::Auto { safety } => {
                let k = stiffness(false);
                let (scale, _) = timestep::period_scale(p, &k, true);
                // A model of prescribed discs only has no limit: keep the free-disc estimate.
                safety * if scale.is_finite() { scale } else { timestep::period_scale(p, &k, false).0 }
            }
            Timestep::Fixed(dt) => {
                let (limit, particle) = timestep::certain_instability(p, &stiffness(true));
                if dt > limit {
                    return Err(EngineError::TimestepTooLarge { dt, limit, particle });
                }
                dt
            }
            Timestep::DensityScaled { dt, safety } => {
                let k = stiffness(false);
                timestep::scale_density(&mut self.particles, &k, dt, safety);
                dt
            }
        };
        Ok(())
    }

    /// Advances the model by one step.
    pub fn cycle(&mut self) -> Result<(), EngineError> {
        self.refresh()?;
        let dt = self.dt;
        let ctx = ForceContext {
            dt,
            viscous: self.params.viscous_damping,
            step: self.step + 1,
            time: self.time + dt,
        };
        let (p, walls, prefetch) = (&self.particles, &self.walls, self.prefetch);
        let cuts = self.contact_split.cuts(self.contacts.len(), CONTACT_PART, rayon::current_num_threads());
        let parts: Vec<_> = split::parts(&mut self.contacts, &cuts)
            .into_iter()
            .zip(split::parts(&mut self.loads, &cuts))
            .collect();
        // A part of consecutive contacts per thread, their events and wall moments
        // concatenated in part order: both come out in contact order whatever the cuts. The
        // moments are computed here so that the serial part of the step is only their sum,
        // which keeps the other threads awake for the next parallel pass.
        let done: Vec<(Vec<BondBreakEvent>, Vec<f64>)> = self.contact_split.run(&cuts, parts, |(cs, ls)| {
            let mut ev = Vec::new();
            contact::evaluate(cs, ls, p, walls, ctx, &mut ev, prefetch);
            (ev, contact::wall_moments(cs, ls, p, walls))
        });
        for w in self.walls.iter_mut() {
            w.force = DVec2::ZERO;
            w.moment = 0.0;
        }
        let first = self.first_wall_contact;
        let moments = done.iter().flat_map(|(_, m)| m);
        for ((c, l), m) in self.contacts[first..].iter().zip(&self.loads[first..]).zip(moments) {
            let w = &mut self.walls[c.j as usize];
            w.force += l.force;
            w.moment += m;
        }
        self.events.extend(done.into_iter().flat_map(|(ev, _)| ev));
        let motion = integrate::advance(
            &mut self.disc_split,
            &mut self.particles,
            &self.loads,
            &self.adjacency,
            &self.anchor,
            &MotionContext { dt, damping: self.params.local_damping, gravity: self.params.gravity },
        );
        let mut wall_drift2: f64 = 0.0;
        for (w, a) in self.walls.iter_mut().zip(&self.wall_anchor) {
            w.advance(dt);
            wall_drift2 = wall_drift2.max((w.disp - *a).length_squared());
        }
        self.step += 1;
        self.time += dt;
        if let Some(i) = motion.bad {
            let p = &self.particles;
            let travel = (p.vel[i] * dt).length();
            return Err(if travel.is_finite() && p.pos[i].is_finite() && p.vel[i].is_finite() {
                EngineError::Unstable { step: self.step, particle: i, travel, radius: p.radius[i], dt }
            } else {
                EngineError::NonFinite { step: self.step, particle: i, pos: p.pos[i], vel: p.vel[i] }
            });
        }
        let half = 0.5 * self.built_skin;
        if motion.max_drift2.max(wall_drift2) > half * half {
            self.stale = true;
            if let Some(d) = self.domain {
                self.escapes.extend(d.retire(&mut self.particles, &self.adjacency, self.step));
            }
        }
        Ok(())
    }

    /// Advances the model by `n` steps, stopping at the first error.
    pub fn run(&mut self, n: u64) -> Result<(), EngineError> {
        for _ in 0..n {
            self.cycle()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const R: f64 = 1e-3;

    /// 3,000 discs on a square grid a tenth of a radius apart, thrown at each other and
    /// pulled down onto the bottom of a box of four walls that the outer discs overlap:
    /// enough contacts and discs for two parts in both passes, and walls that carry loads.
    fn jostling() -> World {
        let props = LinearProps { emod: 1.0e8, kratio: 1.5, friction: 0.5 };
        let params = StepParams { gravity: DVec2::new(0.0, -1.0e3), ..StepParams::default() };
        let mut w = World::new(params, props);
        let (nx, ny, pitch) = (60, 50, 2.1 * R);
        let mut seed = 7u64;
        let mut random = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for k in 0..nx * ny {
            let i = w.add_disc(DVec2::new((k % nx) as f64 * pitch, (k / nx) as f64 * pitch), R, 2600.0);
            w.particles.vel[i] = DVec2::new(random(), random());
            w.particles.spin[i] = 100.0 * random();
        }
        let lo = DVec2::splat(-0.9 * R);
        let hi = DVec2::new((nx - 1) as f64 * pitch + 0.9 * R, (ny - 1) as f64 * pitch + 0.9 * R);
        let corners = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
        for k in 0..4 {
            w.add_wall(Wall::new(corners[k], corners[(k + 1) % 4], props));
        }
        w
    }

    /// Positions, velocities and spins, and the walls' forces and moments, after 150 steps on
    /// two threads; with `shares`, the cuts are held at those shares of the first part.
    fn bits_after(shares: Option<(f64, f64)>) -> Vec<u64> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        pool.install(|| {
            let mut w = jostling();
            for _ in 0..150 {
                if let Some((c, d)) = shares {
                    w.contact_split = Split::with_shares(vec![c, 1.0 - c]);
                    w.disc_split = Split::with_shares(vec![d, 1.0 - d]);
                }
                w.cycle().unwrap();
            }
            assert!(w.contacts.len() > 2 * CONTACT_PART, "{} contacts: one part only", w.contacts.len());
            let loads: Vec<(DVec2, f64)> = w.walls.iter().map(|wall| (wall.force, wall.moment)).collect();
            let loaded = loads.iter().filter(|&&(f, m)| f != DVec2::ZERO && m != 0.0).count();
            assert!(loaded >= 2, "idle walls: {loads:?}");
            let p = &w.particles;
            let vectors = p.pos.iter().chain(&p.vel).chain(w.walls.iter().map(|wall| &wall.force));
            let scalars = p.spin.iter().chain(w.walls.iter().map(|wall| &wall.moment));
            vectors.flat_map(|v| [v.x.to_bits(), v.y.to_bits()]).chain(scalars.map(|s| s.to_bits())).collect()
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(8))]
        /// The cuts follow measured times, so they differ from run to run: no bit may follow them.
        #[test]
        fn where_the_passes_cut_changes_no_bit(c in 0.05f64..0.95, d in 0.05f64..0.95) {
            prop_assert!(bits_after(None) == bits_after(Some((c, d))));
        }
    }

    /// The wall contacts sort last; a cut among them splits their moments between parts.
    #[test]
    fn a_cut_among_the_wall_contacts_changes_no_bit() {
        let mut w = jostling();
        w.cycle().unwrap();
        let (walls, all) = (w.contacts.len() - w.first_wall_contact, w.contacts.len());
        assert!(walls > 100, "{walls} wall contacts");
        let c = (w.first_wall_contact + walls / 2) as f64 / all as f64;
        assert!(bits_after(None) == bits_after(Some((c, 0.5))));
    }
}
