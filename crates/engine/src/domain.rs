//! The model's domain: discs that fly out of it touching nothing are taken out of the
//! motion, as PFC's domain conditions take out bodies that leave the model's extent.
//!
//! A grain squeezed out of a shear box, or a fragment spalled off a compression specimen,
//! flies free for the rest of a test. It carries no load, but every half skin it travels
//! rebuilds the whole contact list, and its kinetic energy stays in the model's total. In
//! the main direct shear one such grain cost 940 rebuilds and 2.7 % of the run on two
//! threads (BENCHMARKS.md, fourteenth sitting). Here such a disc is fixed at rest where it
//! is, and the escape is recorded.

use crate::contact::detect::Adjacency;
use crate::error::{EngineError, check};
use crate::particles::{Fixity, Particles};
use glam::DVec2;

/// An axis-aligned box (m). A free disc whose centre lies outside it, with no listed
/// contact (no piece within the Verlet skin) and no applied force, has escaped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain {
    /// Lower-left corner.
    pub lo: DVec2,
    /// Upper-right corner.
    pub hi: DVec2,
}

/// A disc taken out of the motion because it left the domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Escape {
    /// The disc's index.
    pub disc: usize,
    /// The step after which it was found outside.
    pub step: u64,
    /// Where it was then (m); it stays there.
    pub pos: DVec2,
    /// The velocity it had (m/s); it now has none.
    pub vel: DVec2,
}

impl Domain {
    /// Checks that the corners are finite and span a box.
    pub fn validate(&self) -> Result<(), EngineError> {
        for (name, v) in [("domain.lo.x", self.lo.x), ("domain.lo.y", self.lo.y)] {
            check(name, v, v.is_finite(), "a finite coordinate")?;
        }
        let (hx, hy) = (self.hi.x, self.hi.y);
        check("domain.hi.x", hx, hx.is_finite() && hx > self.lo.x, "a finite coordinate > domain.lo.x")?;
        check("domain.hi.y", hy, hy.is_finite() && hy > self.lo.y, "a finite coordinate > domain.lo.y")
    }

    /// Whether `x` lies inside the box or on its edge.
    pub fn contains(&self, x: DVec2) -> bool {
        x.cmpge(self.lo).all() && x.cmple(self.hi).all()
    }

    /// The smallest box holding every disc with its radius and every wall, widened on each
    /// side by `margin` (m): a machine's extent. `None` for a model with neither.
    pub fn around(p: &Particles, walls: &[crate::Wall], margin: f64) -> Option<Domain> {
        let (mut lo, mut hi) = p.bounds();
        for x in walls.iter().flat_map(|w| [w.a, w.b]) {
            (lo, hi) = (lo.min(x), hi.max(x));
        }
        let m = DVec2::splat(margin);
        lo.cmple(hi).all().then(|| Domain { lo: lo - m, hi: hi + m })
    }

    /// Fixes at rest every free disc outside the box with no listed contact, in disc order,
    /// and returns their escapes. A disc whose every degree of freedom is already prescribed
    /// is the machine's, and one with an applied force (a membrane's) is held by it: both
    /// stay as they are.
    pub(crate) fn retire(&self, p: &mut Particles, adj: &Adjacency, step: u64) -> Vec<Escape> {
        let mut out = Vec::new();
        for i in 0..p.len() {
            let pushed = p.applied.get(i).is_some_and(|&f| f != DVec2::ZERO);
            if self.contains(p.pos[i]) || !adj.of(i).is_empty() || p.fixity[i] == Fixity::ALL || pushed {
                continue;
            }
            out.push(Escape { disc: i, step, pos: p.pos[i], vel: p.vel[i] });
            p.fixity[i] = Fixity::ALL;
            p.vel[i] = DVec2::ZERO;
            p.spin[i] = 0.0;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LinearProps, Wall};

    #[test]
    fn a_box_must_be_finite_and_span_some_area() {
        let d = |lo: (f64, f64), hi: (f64, f64)| Domain {
            lo: DVec2::new(lo.0, lo.1),
            hi: DVec2::new(hi.0, hi.1),
        };
        assert!(d((0.0, 0.0), (1.0, 2.0)).validate().is_ok());
        let err = d((0.0, 0.0), (0.0, 2.0)).validate().unwrap_err().to_string();
        assert!(err.contains("domain.hi.x") && err.contains("> domain.lo.x"), "{err}");
        assert!(d((f64::NAN, 0.0), (1.0, 1.0)).validate().unwrap_err().to_string().contains("domain.lo.x"));
        assert!(
            d((0.0, 0.0), (1.0, f64::INFINITY)).validate().unwrap_err().to_string().contains("domain.hi.y")
        );
    }

    #[test]
    fn the_extent_holds_every_disc_and_wall_with_the_margin() {
        let mut p = Particles::default();
        p.add(DVec2::new(1.0, 2.0), 0.5, 2600.0, 1.0);
        p.add(DVec2::new(-3.0, 0.0), 0.25, 2600.0, 1.0);
        let props = LinearProps { emod: 1e9, kratio: 1.0, friction: 0.5 };
        let walls = [Wall::new(DVec2::new(0.0, -4.0), DVec2::new(5.0, -4.0), props)];
        let d = Domain::around(&p, &walls, 0.25).unwrap();
        assert_eq!((d.lo, d.hi), (DVec2::new(-3.5, -4.25), DVec2::new(5.25, 2.75)));
        assert!(d.contains(d.lo) && d.contains(d.hi) && !d.contains(d.hi + DVec2::new(1e-9, 0.0)));
        assert_eq!(Domain::around(&Particles::default(), &[], 0.25), None);
    }
}
