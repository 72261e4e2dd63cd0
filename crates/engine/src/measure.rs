//! Measurements of a model state: equilibrium, energies, averaged stress, porosity,
//! coordination. Sums use a fixed chunking so results do not depend on the thread count.

use crate::contact::{self, Contact};
use crate::world::World;
use glam::{DMat2, DVec2};
use rayon::prelude::*;

/// Chunk length of the ordered parallel sums.
const CHUNK: usize = 4096;

/// Sum of `f` over `items` in fixed chunks combined in order: bit-identical for any number
/// of threads (rayon's own `sum` leaves the order unspecified).
pub fn ordered_sum<T: Sync>(items: &[T], f: impl Fn(&T) -> f64 + Sync) -> f64 {
    let parts: Vec<f64> = items.par_chunks(CHUNK).map(|c| c.iter().map(&f).sum()).collect();
    parts.iter().sum()
}

/// PFC's `ratio-average`: mean unbalanced force over mean applied force (the sum of the
/// magnitudes of the contact and body forces on a disc), over the discs that are not fully
/// fixed, for the last step. 0 when nothing is loaded.
pub fn unbalanced_ratio(w: &World) -> f64 {
    let p = &w.particles;
    let (loads, adj) = (w.loads(), w.adjacency());
    let free: Vec<usize> = (0..p.len()).filter(|&i| p.fixity[i] != crate::Fixity::ALL).collect();
    let unbalanced = ordered_sum(&free, |&i| p.force[i].length());
    let applied = ordered_sum(&free, |&i| {
        let contacts: f64 = adj.of(i).iter().map(|&e| loads[(e >> 1) as usize].force.length()).sum();
        contacts + (p.mass[i] * w.params.gravity).length()
    });
    if applied > 0.0 { unbalanced / applied } else { 0.0 }
}

/// Kinetic energy of translation and rotation with the true masses (J).
pub fn kinetic_energy(w: &World) -> f64 {
    let p = &w.particles;
    let idx: Vec<usize> = (0..p.len()).collect();
    ordered_sum(&idx, |&i| {
        0.5 * p.mass[i] * p.vel[i].length_squared() + 0.5 * p.inertia[i] * p.spin[i] * p.spin[i]
    })
}

/// Elastic energy stored in all contacts (J).
pub fn strain_energy(w: &World) -> f64 {
    ordered_sum(w.contacts(), |c| c.law.strain_energy())
}

/// A measurement region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Region {
    /// A circle of the given centre and radius.
    Circle {
        /// Centre (m).
        centre: DVec2,
        /// Radius (m).
        radius: f64,
    },
    /// An axis-aligned rectangle between two corners.
    Rect {
        /// Lower-left corner (m).
        min: DVec2,
        /// Upper-right corner (m).
        max: DVec2,
    },
}

impl Region {
    /// Whether the point lies inside.
    pub fn contains(&self, x: DVec2) -> bool {
        match *self {
            Region::Circle { centre, radius } => (x - centre).length_squared() < radius * radius,
            Region::Rect { min, max } => x.x > min.x && x.x < max.x && x.y > min.y && x.y < max.y,
        }
    }

    /// Area (m²).
    pub fn area(&self) -> f64 {
        match *self {
            Region::Circle { radius, .. } => std::f64::consts::PI * radius * radius,
            Region::Rect { min, max } => (max.x - min.x) * (max.y - min.y),
        }
    }

    /// Area of the region covered by the disc at `c` of radius `r`, computed exactly (m²).
    pub fn disc_overlap(&self, c: DVec2, r: f64) -> f64 {
        match *self {
            Region::Circle { centre, radius } => lens_area(r, radius, (c - centre).length()),
            Region::Rect { min, max } => {
                let (a, b) = (min - c, max - c);
                quadrant(b.x, b.y, r) - quadrant(a.x, b.y, r) - quadrant(b.x, a.y, r) + quadrant(a.x, a.y, r)
            }
        }
    }
}

/// Area of the intersection of two circles of radii `r1`, `r2` with centres `d` apart.
pub fn lens_area(r1: f64, r2: f64, d: f64) -> f64 {
    use std::f64::consts::PI;
    if d >= r1 + r2 {
        return 0.0;
    }
    if d <= (r1 - r2).abs() {
        let r = r1.min(r2);
        return PI * r * r;
    }
    let a1 = ((d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1)).clamp(-1.0, 1.0).acos();
    let a2 = ((d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2)).clamp(-1.0, 1.0).acos();
    r1 * r1 * (a1 - a1.sin() * a1.cos()) + r2 * r2 * (a2 - a2.sin() * a2.cos())
}

/// Signed area of the disc of radius `r` at the origin inside `[0, x] × [0, y]` (odd in x and
/// in y, so four of them give any rectangle by inclusion–exclusion).
fn quadrant(x: f64, y: f64, r: f64) -> f64 {
    let s = x.signum() * y.signum();
    let (x, y) = (x.abs().min(r), y.abs().min(r));
    // ∫ sqrt(r² − u²) du = ½ (u·sqrt(r² − u²) + r² asin(u/r)).
    let prim = |u: f64| 0.5 * (u * (r * r - u * u).max(0.0).sqrt() + r * r * (u / r).clamp(-1.0, 1.0).asin());
    let xa = (r * r - y * y).max(0.0).sqrt().min(x);
    s * (y * xa + prim(x) - prim(xa))
}

/// Averaged stress tensor of a region (Pa, tension positive):
/// `σ = −(1/V) Σ_c F_c ⊗ L_c` over the contacts whose contact point lies inside, with `F_c`
/// the force on piece 2 and `L_c` the branch vector from disc 1 to disc 2 (to the contact
/// point for walls); V = area × thickness. (Christoffersen et al. 1981; PFC measurement.)
pub fn average_stress(w: &World, region: Region) -> DMat2 {
    let p = &w.particles;
    let parts: Vec<DMat2> = w
        .contacts()
        .par_chunks(CHUNK)
        .zip(w.loads().par_chunks(CHUNK))
        .map(|(chunk, loads)| {
            let mut s = DMat2::ZERO;
            for (c, l) in chunk.iter().zip(loads) {
                let f = contact::frame(c, p, &w.walls);
                if !region.contains(f.point) {
                    continue;
                }
                let x1 = p.pos[c.i as usize];
                let branch = if c.is_wall() { f.point - x1 } else { p.pos[c.j as usize] - x1 };
                s += outer(l.force, branch);
            }
            s
        })
        .collect();
    let total = parts.iter().fold(DMat2::ZERO, |a, b| a + *b);
    total * (-1.0 / (region.area() * w.params.thickness))
}

/// `a ⊗ b` as a matrix with entry (row k, column l) = a_k b_l.
fn outer(a: DVec2, b: DVec2) -> DMat2 {
    DMat2::from_cols(a * b.x, a * b.y)
}

/// Porosity of a region: `1 − V_solid/V_region`, with the exact disc–region intersection
/// areas minus the lens overlaps of the disc–disc contacts whose point lies inside.
pub fn porosity(w: &World, region: Region) -> f64 {
    let p = &w.particles;
    let idx: Vec<usize> = (0..p.len()).collect();
    let solid = ordered_sum(&idx, |&i| region.disc_overlap(p.pos[i], p.radius[i]));
    let overlaps = ordered_sum(w.contacts(), |c: &Contact| {
        if c.is_wall() {
            return 0.0;
        }
        let f = contact::frame(c, p, &w.walls);
        if f.gap >= 0.0 || !region.contains(f.point) {
            return 0.0;
        }
        let (i, j) = (c.i as usize, c.j as usize);
        lens_area(p.radius[i], p.radius[j], (p.pos[j] - p.pos[i]).length())
    });
    1.0 - (solid - overlaps) / region.area()
}

/// Mean number of load-carrying contacts per disc (disc–wall contacts included).
pub fn coordination_number(w: &World) -> f64 {
    let n = w.particles.len();
    if n == 0 {
        return 0.0;
    }
    let ends: usize =
        w.contacts().iter().filter(|c| c.law.is_active()).map(|c| if c.is_wall() { 1 } else { 2 }).sum();
    ends as f64 / n as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn disc_inside_rectangle_counts_whole() {
        let r = Region::Rect { min: DVec2::new(-2.0, -2.0), max: DVec2::new(2.0, 2.0) };
        assert!((r.disc_overlap(DVec2::ZERO, 1.0) - PI).abs() < 1e-12);
        // Half-plane cut through the centre: half the disc.
        let half = Region::Rect { min: DVec2::new(0.0, -5.0), max: DVec2::new(5.0, 5.0) };
        assert!((half.disc_overlap(DVec2::ZERO, 1.0) - PI / 2.0).abs() < 1e-12);
        // Quarter.
        let q = Region::Rect { min: DVec2::new(0.0, 0.0), max: DVec2::new(5.0, 5.0) };
        assert!((q.disc_overlap(DVec2::ZERO, 1.0) - PI / 4.0).abs() < 1e-12);
        // Circular segment of height h = 0.5: r² acos(1 − h/r) − (r − h) sqrt(2rh − h²).
        let seg = Region::Rect { min: DVec2::new(0.5, -5.0), max: DVec2::new(5.0, 5.0) };
        let exact = (0.5f64).acos() - 0.5 * (1.0f64 - 0.25).sqrt();
        assert!((seg.disc_overlap(DVec2::ZERO, 1.0) - exact).abs() < 1e-12);
    }

    #[test]
    fn lens_of_half_offset_unit_circles() {
        // Two unit circles one radius apart: 2π/3 − √3/2.
        let exact = 2.0 * PI / 3.0 - 3f64.sqrt() / 2.0;
        assert!((lens_area(1.0, 1.0, 1.0) - exact).abs() < 1e-12);
        assert_eq!(lens_area(1.0, 1.0, 2.5), 0.0);
        assert!((lens_area(1.0, 3.0, 0.5) - PI).abs() < 1e-12);
    }
}
