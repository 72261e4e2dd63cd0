//! Broad phase: a uniform cell grid finds every pair within the search distance in linear
//! time; the result is merged into the persistent contact list by key.

use super::{Contact, Law, Linear, ball_ball_key, ball_wall_key};
use crate::particles::Particles;
use crate::walls::Wall;
use rayon::prelude::*;

/// Keys of all disc–disc pairs whose surface gap is below `reach`, sorted.
///
/// Cell size 2·r_max + reach guarantees that any such pair lies in the same or an adjacent
/// cell. Discs are counting-sorted into cells (a CSR layout), then each disc scans the nine
/// cells around it for higher-indexed partners; each disc's few keys are sorted and the
/// discs come in order, so the whole list is sorted without a global sort.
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
    let keys: Vec<u64> = (0..n)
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
            found.sort_unstable();
            found
        })
        .collect();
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
///
/// The plan is made from the keys, then [`rearrange`] carries it out in place: the contact
/// list is the model's largest array after the joints, and a second copy of it a rebuild
/// would allocate, fault in and free again (at a million grains, 200 MB every few steps).
pub fn merge(
    contacts: &mut Vec<Contact>,
    candidates: &[u64],
    mut make: impl FnMut(u64) -> Contact,
) -> Merged {
    let mut origin = Vec::with_capacity(candidates.len().max(contacts.len()));
    let mut fresh = Vec::new();
    let mut old = contacts.iter().enumerate().peekable();
    let keep_if_persistent = |(k, c): (usize, &Contact), origin: &mut Vec<Option<u32>>| {
        if c.law.is_persistent() {
            origin.push(Some(k as u32));
        }
    };
    for &key in candidates {
        while let Some(entry) = old.next_if(|(_, c)| c.key < key) {
            keep_if_persistent(entry, &mut origin);
        }
        match old.next_if(|(_, c)| c.key == key) {
            Some((k, _)) => origin.push(Some(k as u32)),
            None => {
                origin.push(None);
                fresh.push(key);
            }
        }
    }
    for entry in old {
        keep_if_persistent(entry, &mut origin);
    }
    let vacant = Contact::new(0, Law::Linear(Linear::new(0.0, 0.0, 0.0)));
    let mut fresh = fresh.into_iter().rev();
    let dropped = rearrange(contacts, &origin, vacant, || make(fresh.next().expect("one key per new place")));
    Merged { origin, dropped }
}

/// Reorders `v` in place after a merge plan: afterwards `v[w]` is the old `v[k]` where
/// `origin[w]` is `Some(k)` (increasing in `k`), or a `fresh()` value where it is `None`
/// (called from the last such place down). Returns the old elements left out, in order.
///
/// The kept elements are first compacted to the front, then moved back to their places
/// from the end, with `vacant` filling the room between: no second buffer.
pub fn rearrange<T: Clone>(
    v: &mut Vec<T>,
    origin: &[Option<u32>],
    vacant: T,
    mut fresh: impl FnMut() -> T,
) -> Vec<T> {
    let mut kept = origin.iter().flatten().copied().peekable();
    let mut k = 0u32;
    let dropped = v
        .extract_if(.., |_| {
            let keep = kept.next_if_eq(&k).is_some();
            k += 1;
            !keep
        })
        .collect();
    // v[..unplaced] are the kept elements not yet in place; v[unplaced..=w] are vacant.
    let mut unplaced = v.len();
    v.resize(origin.len(), vacant);
    for w in (0..origin.len()).rev() {
        if unplaced == w + 1 {
            break;
        }
        match origin[w] {
            Some(_) => {
                unplaced -= 1;
                v.swap(w, unplaced);
            }
            None => v[w] = fresh(),
        }
    }
    dropped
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
    /// Builds the table for `n` discs in place, reusing the buffers of the last one, so a
    /// rebuild allocates only the per-disc fill cursors.
    pub fn rebuild(&mut self, n: usize, contacts: &[Contact]) {
        let start = &mut self.start;
        start.clear();
        start.resize(n + 1, 0);
        for c in contacts {
            start[c.i as usize + 1] += 1;
            if !c.is_wall() {
                start[c.j as usize + 1] += 1;
            }
        }
        for k in 0..n {
            start[k + 1] += start[k];
        }
        let mut fill = start[..n].to_vec();
        self.entries.clear();
        self.entries.resize(start[n] as usize, 0);
        for (idx, c) in contacts.iter().enumerate() {
            let e = (idx as u32) << 1;
            self.entries[fill[c.i as usize] as usize] = e;
            fill[c.i as usize] += 1;
            if !c.is_wall() {
                self.entries[fill[c.j as usize] as usize] = e | 1;
                fill[c.j as usize] += 1;
            }
        }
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

    proptest! {
        /// The in-place reordering against building the new list afresh: `plan` gives, for
        /// each old element, whether it is kept and how many new ones come before it.
        #[test]
        fn rearrange_matches_a_fresh_build(
            plan in prop::collection::vec((any::<bool>(), 0..3usize), 0..60),
            tail in 0..4usize,
        ) {
            let old: Vec<u32> = (0..plan.len() as u32).map(|k| 10 * k).collect();
            let (mut origin, mut expected, mut left_out) = (Vec::new(), Vec::new(), Vec::new());
            let mut next_fresh = 1_000_000;
            for (k, &(keep, inserted)) in plan.iter().enumerate() {
                for _ in 0..inserted {
                    origin.push(None);
                    expected.push(next_fresh);
                    next_fresh += 1;
                }
                if keep {
                    origin.push(Some(k as u32));
                    expected.push(old[k]);
                } else {
                    left_out.push(old[k]);
                }
            }
            for _ in 0..tail {
                origin.push(None);
                expected.push(next_fresh);
                next_fresh += 1;
            }
            // Fresh values are asked for from the last new place down.
            let mut fresh = (1_000_000..next_fresh).rev();
            let mut v = old.clone();
            let dropped = rearrange(&mut v, &origin, u32::MAX, || fresh.next().unwrap());
            prop_assert_eq!(v, expected);
            prop_assert_eq!(dropped, left_out);
        }

        /// Merging linear contacts (never persistent): the list becomes the candidates, known
        /// pairs keep their state, and the origins point at it.
        #[test]
        fn merge_keeps_known_pairs_and_drops_the_rest(
            old_keys in prop::collection::btree_set(0..200u64, 0..50),
            new_keys in prop::collection::btree_set(0..200u64, 0..50),
        ) {
            let key = |k: u64| ball_ball_key(k as u32, 1000);
            let state = |k: u64| {
                let mut l = Linear::new(1.0, 1.0, 0.5);
                l.fs = k as f64;
                Contact::new(key(k), Law::Linear(l))
            };
            let mut contacts: Vec<Contact> = old_keys.iter().map(|&k| state(k)).collect();
            let candidates: Vec<u64> = new_keys.iter().map(|&k| key(k)).collect();
            let m = merge(&mut contacts, &candidates, |k| Contact::new(k, Law::Linear(Linear::new(1.0, 1.0, 0.5))));
            prop_assert_eq!(contacts.iter().map(|c| c.key).collect::<Vec<_>>(), candidates);
            let old: Vec<u64> = old_keys.iter().copied().collect();
            for ((c, o), k) in contacts.iter().zip(&m.origin).zip(&new_keys) {
                let Law::Linear(l) = &c.law else { unreachable!() };
                match old.iter().position(|x| x == k) {
                    Some(at) => {
                        prop_assert_eq!(*o, Some(at as u32));
                        prop_assert_eq!(l.fs, *k as f64);
                    }
                    None => {
                        prop_assert_eq!(*o, None);
                        prop_assert_eq!(l.fs, 0.0);
                    }
                }
            }
            let gone: Vec<u64> = old_keys.difference(&new_keys).map(|&k| key(k)).collect();
            prop_assert_eq!(m.dropped.iter().map(|c| c.key).collect::<Vec<_>>(), gone);
        }
    }

    /// Thousands of discs in a scrambled order, so that the search runs in many parallel parts.
    #[test]
    fn grid_finds_the_brute_force_pairs_of_a_scrambled_cloud() {
        let mut p = Particles::default();
        let n = 8315;
        let side = (n as f64).sqrt();
        // A scrambled order (a multiplicative hash of the index), so that partners are far apart in the list.
        for k in 0..n {
            let h = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
            let (x, y) = ((h % 1_000_003) as f64 / 1e6 * side, (h / 1_000_003 % 999_983) as f64 / 1e6 * side);
            p.add(DVec2::new(x, y), 0.3 + 0.2 * ((h % 7) as f64 / 7.0), 1.0, 1.0);
        }
        let keys = ball_pairs(&p, 0.1);
        assert!(keys.len() > n / 2, "a dense enough cloud: {} pairs", keys.len());
        assert_eq!(keys, brute(&p, 0.1));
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
