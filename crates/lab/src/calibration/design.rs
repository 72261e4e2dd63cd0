//! Space-filling designs in the unit cube: the first evaluations of a global search, spread
//! over the whole parameter space before any model of it exists.
//!
//! A Latin hypercube (McKay, Beckman & Conover 1979) puts one point in each of n equal slices
//! of every axis, so each parameter is sampled over its whole range however many parameters
//! there are. Of several seeded hypercubes the one whose closest pair is farthest apart is kept
//! (the maximin criterion of Johnson, Moore & Ylvisaker 1990), which avoids the clustered
//! designs a single random hypercube can give. Seeded, so a design is the same on every run.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

/// Random hypercubes drawn to pick the maximin one from.
const CANDIDATES: usize = 64;

/// A maximin Latin hypercube of `n` points in `[0, 1]^d`, each point at a random place inside
/// its cell, from the seed `seed`.
pub fn latin_hypercube(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut best: Option<(f64, Vec<Vec<f64>>)> = None;
    for _ in 0..CANDIDATES {
        let design = random_hypercube(n, d, &mut rng);
        let spread = min_distance(&design);
        if best.as_ref().is_none_or(|(s, _)| spread > *s) {
            best = Some((spread, design));
        }
    }
    best.map(|(_, design)| design).unwrap_or_default()
}

fn random_hypercube(n: usize, d: usize, rng: &mut Xoshiro256PlusPlus) -> Vec<Vec<f64>> {
    let mut points = vec![vec![0.0; d]; n];
    for axis in 0..d {
        let mut cells: Vec<usize> = (0..n).collect();
        // Fisher-Yates: a uniformly random assignment of the n slices to the n points.
        for i in (1..n).rev() {
            cells.swap(i, rng.random_range(0..=i));
        }
        for (point, &cell) in points.iter_mut().zip(&cells) {
            point[axis] = (cell as f64 + rng.random::<f64>()) / n as f64;
        }
    }
    points
}

/// The smallest distance between two points of `design` (∞ for fewer than two).
pub fn min_distance(design: &[Vec<f64>]) -> f64 {
    let mut m = f64::INFINITY;
    for (i, a) in design.iter().enumerate() {
        for b in &design[i + 1..] {
            m = m.min(distance(a, b));
        }
    }
    m
}

/// Euclidean distance.
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}
