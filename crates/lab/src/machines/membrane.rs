//! A flexible membrane that confines the side faces of a biaxial specimen at σ3, as the
//! rubber jacket of a triaxial cell does, instead of rigid lateral walls.
//!
//! Rigid walls keep both side faces straight and parallel, which forbids the sideways
//! offset of a shear band: a confined specimen must then fail more uniformly, and its peak
//! is overestimated, increasingly so with σ3. The membrane follows Cheung & O'Sullivan
//! (2008, "Effective simulation of flexible lateral boundaries in two- and
//! three-dimensional DEM simulations", Particuology 6, 483–500): the outermost grains of
//! each face are joined into a chain, and the pressure on each chain segment is shared
//! between its two end grains as forces normal to the segment. Unlike them, the chain is
//! chosen once, at the start, and stays glued to its grains as a jacket does: re-choosing it
//! switches whole grain loads on and off, and those shocks alone (the same for every
//! strength) stopped a 4 MPa test at a fifth of its peak or less.

use glam::DVec2;
use rockdem_engine::World;

/// The membrane of both side faces.
#[derive(Clone, Debug, PartialEq)]
pub struct Membrane {
    /// Height of the bins in which the outermost grain is chosen (m): one mean grain
    /// diameter, so the chain has a grain in (nearly) every bin and none inside the face.
    pub bin: f64,
    /// Chain grains of the left and right faces, bottom to top.
    chains: [Vec<usize>; 2],
    /// Grains given a force by the last [`Membrane::apply`], cleared by the next.
    loaded: Vec<usize>,
}

/// −1 for the left face, +1 for the right.
const SIDES: [f64; 2] = [-1.0, 1.0];

impl Membrane {
    /// A membrane with bins of height `bin`; no grains until [`Membrane::relocate`].
    pub fn new(bin: f64) -> Self {
        Membrane { bin, chains: [Vec::new(), Vec::new()], loaded: Vec::new() }
    }

    /// The chain grains of the left (`0`) and right (`1`) faces, bottom to top.
    pub fn chain(&self, side: usize) -> &[usize] {
        &self.chains[side]
    }

    /// Chooses, in each bin of height between `bottom` and `top` (the platens), the grain
    /// that reaches furthest out on each side, if it reaches to within one bin of the face
    /// (the outermost reach of all). A bin without such a grain is spanned by the chain: the
    /// last bin under the top platen is a sliver that holds a few grains touching the platen,
    /// anywhere along it, and a chain through one of those crossed the specimen's top. That
    /// segment pushed its grain down through the specimen with σ3 times its length (measured:
    /// 10 kN at 1 MPa on a 26.5 mm wide specimen) until it fell out at the bottom and the
    /// run became unstable.
    pub fn relocate(&mut self, w: &World, bottom: f64, top: f64) {
        let bins = (((top - bottom) / self.bin).ceil() as usize).max(1);
        let p = &w.particles;
        for (chain, side) in self.chains.iter_mut().zip(SIDES) {
            let mut best: Vec<Option<(f64, usize)>> = vec![None; bins];
            for i in 0..p.len() {
                let k = ((p.pos[i].y - bottom) / self.bin).floor();
                if !(0.0..bins as f64).contains(&k) {
                    continue;
                }
                let reach = side * p.pos[i].x + p.radius[i];
                let slot = &mut best[k as usize];
                if slot.is_none_or(|(r, _)| reach > r) {
                    *slot = Some((reach, i));
                }
            }
            let face = best.iter().flatten().map(|&(r, _)| r).fold(f64::MIN, f64::max);
            chain.clear();
            chain.extend(best.into_iter().flatten().filter(|&(r, _)| r >= face - self.bin).map(|(_, i)| i));
        }
    }

    /// Forces of `pressure` (Pa) on the chain grains for the present positions: for each face,
    /// the pressure on every segment between the outer points of consecutive grains, and on
    /// the vertical segments from the end grains to the platens at `bottom` and `top`, is
    /// shared half to each of its grains, normal to the segment. The horizontal forces on a
    /// face sum to exactly `pressure·(top − bottom)·t`.
    pub fn forces(&self, w: &World, pressure: f64, bottom: f64, top: f64) -> Vec<(usize, DVec2)> {
        let p = &w.particles;
        let t = w.params.thickness;
        let mut out = Vec::with_capacity(self.chains[0].len() + self.chains[1].len());
        for (chain, side) in self.chains.iter().zip(SIDES) {
            let outer = |i: usize| p.pos[i] + DVec2::new(side * p.radius[i], 0.0);
            let (Some(&first), Some(&last)) = (chain.first(), chain.last()) else { continue };
            // The load of a segment from a to b (bottom to top), pushing into the specimen:
            // its length times the pressure, along the segment's inward normal.
            let load = |a: DVec2, b: DVec2| {
                let s = b - a;
                -side * pressure * t * DVec2::new(s.y, -s.x)
            };
            let start = out.len();
            out.extend(chain.iter().map(|&i| (i, DVec2::ZERO)));
            let forces = &mut out[start..];
            let low = outer(first);
            forces[0].1 += load(DVec2::new(low.x, bottom), low);
            let high = outer(last);
            let n = forces.len();
            forces[n - 1].1 += load(high, DVec2::new(high.x, top));
            for k in 0..n - 1 {
                let f = 0.5 * load(outer(chain[k]), outer(chain[k + 1]));
                forces[k].1 += f;
                forces[k + 1].1 += f;
            }
        }
        out
    }

    /// Sets the forces of `pressure` as the chain grains' applied forces, first clearing
    /// those of the last call (the chain may have been relocated since).
    pub fn apply(&mut self, w: &mut World, pressure: f64, bottom: f64, top: f64) {
        let forces = self.forces(w, pressure, bottom, top);
        for i in self.loaded.drain(..).chain(forces.iter().map(|&(i, _)| i)) {
            w.particles.apply(i, DVec2::ZERO);
        }
        // A grain at the foot of one face and the top of the other (a one-grain-wide
        // specimen) gets both loads.
        for (i, f) in forces {
            let total = w.particles.applied[i] + f;
            w.particles.apply(i, total);
            self.loaded.push(i);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rockdem_engine::{LinearProps, StepParams};

    fn world(discs: &[(f64, f64, f64)]) -> World {
        let props = LinearProps { emod: 1e9, kratio: 1.0, friction: 0.5 };
        let mut w = World::new(StepParams::default(), props);
        for &(x, y, r) in discs {
            w.add_disc(DVec2::new(x, y), r, 1000.0);
        }
        w
    }

    #[test]
    fn each_bin_takes_its_outermost_grain() {
        // Two bins of 1 mm: in the lower, the disc at x = −1.2 mm reaches furthest left and
        // the one at +1 mm (r 0.6) furthest right, both to 1.6 mm; the upper bin has one
        // disc, reaching 0.7 mm: within a bin of both faces.
        let w = world(&[
            (-1.2e-3, 0.2e-3, 0.4e-3),
            (0.0, 0.5e-3, 0.5e-3),
            (1.0e-3, 0.8e-3, 0.6e-3),
            (0.0, 1.5e-3, 0.7e-3),
        ]);
        let mut m = Membrane::new(1e-3);
        m.relocate(&w, 0.0, 2e-3);
        assert_eq!(m.chain(0), [0, 3]);
        assert_eq!(m.chain(1), [2, 3]);
    }

    #[test]
    fn a_bin_without_a_grain_on_the_face_is_spanned() {
        // A 4 mm wide row and, in the top bin, one grain in the middle only: it reaches
        // 1.8 mm short of either face, so neither chain takes it.
        let w = world(&[(-1.5e-3, 0.5e-3, 0.5e-3), (1.5e-3, 0.5e-3, 0.5e-3), (0.0, 1.2e-3, 0.2e-3)]);
        let mut m = Membrane::new(1e-3);
        m.relocate(&w, 0.0, 1.4e-3);
        assert_eq!(m.chain(0), [0]);
        assert_eq!(m.chain(1), [1]);
    }

    proptest! {
        /// Whatever the chain, each face's forces push inward and sum horizontally to
        /// pressure·H·t and vertically to pressure·t·(x_top − x_bottom) of its end points.
        #[test]
        fn forces_sum_to_the_pressure_on_the_height(
            discs in prop::collection::vec((-5e-3..5e-3f64, 0.0..10e-3f64, 0.3e-3..0.6e-3f64), 1..40),
            pressure in 1e3..1e7f64,
        ) {
            let w = world(&discs);
            let (bottom, top) = (-0.5e-3, 10.5e-3);
            let mut m = Membrane::new(1e-3);
            m.relocate(&w, bottom, top);
            let forces = m.forces(&w, pressure, bottom, top);
            let t = w.params.thickness;
            let (mut start, p) = (0, &w.particles);
            for (side, sign) in [(0, -1.0), (1, 1.0)] {
                let chain = m.chain(side);
                let f: DVec2 = forces[start..start + chain.len()].iter().map(|(_, f)| *f).sum();
                start += chain.len();
                let outer = |i: usize| p.pos[i].x + sign * p.radius[i];
                let (first, last) = (outer(chain[0]), outer(chain[chain.len() - 1]));
                let scale = pressure * (top - bottom) * t;
                prop_assert!((f.x + sign * scale).abs() <= 1e-12 * scale, "{} vs {}", f.x, -sign * scale);
                let vertical = sign * pressure * t * (last - first);
                prop_assert!((f.y - vertical).abs() <= 1e-12 * scale, "{} vs {vertical}", f.y);
            }
        }
    }
}
