//! Broad phase: a uniform cell grid finds every pair within the search distance in linear
//! time; the result is merged into the persistent contact list by key.

use super::{Contact, ball_ball_key, ball_wall_key};
use crate::particles::Particles;
use crate::walls::Wall;
use rayon::prelude::*;

/// Keys of all disc–disc pairs whose surface gap is below `reach`, sorted.
///
/// Cell size 2·r_max + reach guarantees that any such pair lies in the same or an adjacent
/// cell. Discs are counting-sorted into cells (a CSR layout), then each disc scans the nine
/// cells around it for higher-indexed partners.
pub fn ball_pairs(p: &Particles, reach: f64) -> Vec<u64> {
    let n = p.len();
    if n < 2 {
        return Vec::new();
    }
    let (mut lo, mut hi) = (p.pos[0], p.pos[0]);
    for &x in &p.pos {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    let cell = 2.0 * p.max_radius() + reach;
    // Cap the grid so a few far-flung discs cannot make it huge.
    let cap = ((4 * n) as f64).sqrt().max(1.0);
    let nx = (((hi.x - lo.x) / cell).floor() + 1.0).min(cap) as usize;
    let ny = (((hi.y - lo.y) / cell).floor() + 1.0).min(cap) as usize;
    let inv_x = nx as f64 / ((hi.x - lo.x) + cell);
    let inv_y = ny as f64 / ((hi.y - lo.y) + cell);
    let cell_of = |k: usize| -> (usize, usize) {
        let d = p.pos[k] - lo;
        (((d.x * inv_x) as usize).min(nx - 1), ((d.y * inv_y) as usize).min(ny - 1))
    };
    let mut start = vec![0u32; nx * ny + 1];
    let cells: Vec<u32> = (0..n)
        .map(|k| {
            let (cx, cy) = cell_of(k);
            (cy * nx + cx) as u32
        })
        .collect();
    for &c in &cells {
        start[c as usize + 1] += 1;
    }
    for c in 0..nx * ny {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut members = vec![0u32; n];
    for (k, &c) in cells.iter().enumerate() {
        members[fill[c as usize] as usize] = k as u32;
        fill[c as usize] += 1;
    }
    let mut keys: Vec<u64> = (0..n)
        .into_par_iter()
        .flat_map_iter(|a| {
            let (cx, cy) = cell_of(a);
            let (pa, ra) = (p.pos[a], p.radius[a]);
            let mut found = Vec::new();
            for y in cy.saturating_sub(1)..(cy + 2).min(ny) {
                for x in cx.saturating_sub(1)..(cx + 2).min(nx) {
                    let c = y * nx + x;
                    for &b in &members[start[c] as usize..start[c + 1] as usize] {
                        let bu = b as usize;
                        if bu <= a {
                            continue;
                        }
                        let limit = ra + p.radius[bu] + reach;
                        if (p.pos[bu] - pa).length_squared() < limit * limit {
                            found.push(ball_ball_key(a as u32, b));
                        }
                    }
                }
            }
            found
        })
        .collect();
    keys.par_sort_unstable();
    keys
}

/// Keys of all disc–wall pairs with a gap below `reach`, sorted (walls are few: each wall
/// tests every disc).
pub fn wall_pairs(p: &Particles, walls: &[Wall], reach: f64) -> Vec<u64> {
    let mut keys = Vec::new();
    for (w, wall) in walls.iter().enumerate() {
        let hits: Vec<u64> = (0..p.len())
            .into_par_iter()
            .filter(|&k| (wall.closest_point(p.pos[k]) - p.pos[k]).length() - p.radius[k] < reach)
            .map(|k| ball_wall_key(k as u32, w as u32))
            .collect();
        keys.extend(hits);
    }
    keys
}

/// Result of a merge.
pub struct Merged {
    /// For each contact of the new list, its index in the old list (`None`: new pair).
    pub origin: Vec<Option<u32>>,
    /// Contacts no longer in range and not persistent.
    pub dropped: Vec<Contact>,
}

/// Merges the sorted candidate keys into the sorted contact list: known pairs keep their
/// state, new pairs get `make(key)`, and pairs no longer in range are dropped unless their
/// law is persistent.
pub fn merge(
    contacts: &mut Vec<Contact>,
    candidates: &[u64],
    mut make: impl FnMut(u64) -> Contact,
) -> Merged {
    let old = std::mem::take(contacts);
    let mut merged = Vec::with_capacity(candidates.len().max(old.len()));
    let mut origin = Vec::with_capacity(merged.capacity());
    let mut dropped = Vec::new();
    let mut old = old.into_iter().enumerate().peekable();
    let mut keep_or_drop =
        |(k, c): (usize, Contact), merged: &mut Vec<Contact>, origin: &mut Vec<Option<u32>>| {
            if c.law.is_persistent() {
                merged.push(c);
                origin.push(Some(k as u32));
            } else {
                dropped.push(c);
            }
        };
    for &key in candidates {
        while let Some(entry) = old.next_if(|(_, c)| c.key < key) {
            keep_or_drop(entry, &mut merged, &mut origin);
        }
        match old.next_if(|(_, c)| c.key == key) {
            Some((k, c)) => {
                merged.push(c);
                origin.push(Some(k as u32));
            }
            None => {
                merged.push(make(key));
                origin.push(None);
            }
        }
    }
    for entry in old {
        keep_or_drop(entry, &mut merged, &mut origin);
    }
    *contacts = merged;
    Merged { origin, dropped }
}

/// For each disc, the contacts it takes part in, in contact order: a CSR table whose
/// entries are `contact index << 1 | side` (side 1 = piece 2).
#[derive(Clone, Debug, Default)]
pub struct Adjacency {
    /// `start[i]..start[i+1]` indexes `entries` for disc `i`.
    pub start: Vec<u32>,
    /// Encoded (contact, side) entries.
    pub entries: Vec<u32>,
}

impl Adjacency {
    /// Builds the table for `n` discs.
    pub fn build(n: usize, contacts: &[Contact]) -> Self {
        let mut start = vec![0u32; n + 1];
        for c in contacts {
            start[c.i as usize + 1] += 1;
            if !c.is_wall() {
                start[c.j as usize + 1] += 1;
            }
        }
        for k in 0..n {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut entries = vec![0u32; start[n] as usize];
        for (idx, c) in contacts.iter().enumerate() {
            let e = (idx as u32) << 1;
            entries[fill[c.i as usize] as usize] = e;
            fill[c.i as usize] += 1;
            if !c.is_wall() {
                entries[fill[c.j as usize] as usize] = e | 1;
                fill[c.j as usize] += 1;
            }
        }
        Adjacency { start, entries }
    }

    /// Entries of disc `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.entries[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Law, Linear};
    use glam::DVec2;
    use proptest::prelude::*;

    fn brute(p: &Particles, reach: f64) -> Vec<u64> {
        let mut keys = Vec::new();
        for a in 0..p.len() {
            for b in a + 1..p.len() {
                let limit = p.radius[a] + p.radius[b] + reach;
                if (p.pos[b] - p.pos[a]).length_squared() < limit * limit {
                    keys.push(ball_ball_key(a as u32, b as u32));
                }
            }
        }
        keys
    }

    proptest! {
        #[test]
        fn grid_finds_exactly_the_brute_force_pairs(
            discs in prop::collection::vec((0.0..20.0f64, 0.0..8.0f64, 0.2..1.0f64), 2..120),
            reach in 0.0..0.5f64,
        ) {
            let mut p = Particles::default();
            for (x, y, r) in discs {
                p.add(DVec2::new(x, y), r, 1.0, 1.0);
            }
            prop_assert_eq!(ball_pairs(&p, reach), brute(&p, reach));
        }
    }

    #[test]
    fn merge_keeps_state_of_known_pairs() {
        let mut lin = Linear::new(1.0, 1.0, 0.5);
        lin.fs = 7.0;
        let mut contacts = vec![Contact::new(ball_ball_key(0, 1), Law::Linear(lin))];
        let fresh = |k| Contact::new(k, Law::Linear(Linear::new(1.0, 1.0, 0.5)));
        let m = merge(&mut contacts, &[ball_ball_key(0, 1), ball_ball_key(1, 2)], fresh);
        assert!(m.dropped.is_empty());
        assert_eq!(m.origin, vec![Some(0), None]);
        assert_eq!(contacts.len(), 2);
        assert_eq!(contacts[0].law, Law::Linear(lin));
        let m = merge(&mut contacts, &[ball_ball_key(1, 2)], fresh);
        assert_eq!(m.dropped.len(), 1);
        assert_eq!(m.origin, vec![Some(1)]);
        assert_eq!((contacts[0].i, contacts[0].j), (1, 2));
    }
}
