//! How the parallel passes cut their arrays: one contiguous part per thread, with the cuts
//! moved each step towards where the parts' measured times would have been equal.
//!
//! Equal counts are not equal work. On the main direct shear (two threads) the thread with
//! the damaged joints of the shear plane, or on the slower of a VM's two cores, spent 10 %
//! more time in the contact pass than the other, and rayon's stealing of whole blocks did
//! not even it out: each block stayed with its thread in 99 % of the steps (BENCHMARKS.md,
//! fourteenth sitting). Each item is evaluated alone and the results are gathered in item
//! order, so where the cuts fall changes no result, whatever the thread count.

use rayon::prelude::*;
use std::time::{Duration, Instant};

/// The largest change of a part's share per step: one part stalled by the machine (a VM's
/// hiccup) moves the cuts by a percent of the array, not by half of it.
const MAX_STEP: f64 = 0.01;

/// The fraction of the way to the balanced shares that one step's times move the shares.
const GAIN: f64 = 0.25;

/// No part gets less than this fraction of an equal share, whatever its times say.
const MIN_SHARE: f64 = 0.25;

/// The cuts of one pass: each part's share of the items, learned from its times.
#[derive(Clone, Debug, Default)]
pub(crate) struct Split {
    share: Vec<f64>,
}

impl Split {
    /// Part boundaries `0 = c₀ < c₁ < … < c_P = len`: one part per thread, fewer when a part
    /// would hold fewer than `min_part` items (a task's overhead would outweigh the split;
    /// a 400-disc model stepped 4 × slower on two threads when split finer).
    pub fn cuts(&mut self, len: usize, min_part: usize, threads: usize) -> Vec<usize> {
        let parts = (len / min_part.max(1)).clamp(1, threads.max(1));
        if self.share.len() != parts {
            self.share = vec![1.0 / parts as f64; parts];
        }
        let mut cuts = vec![0];
        let mut acc = 0.0;
        for (k, s) in self.share[..parts - 1].iter().enumerate() {
            acc += s;
            let prev = cuts[k];
            cuts.push(((acc * len as f64).round() as usize).clamp(prev + 1, len - (parts - 1 - k)));
        }
        cuts.push(len);
        cuts
    }

    /// Runs `work` on the parts between `cuts`, a parallel task each, and learns from their
    /// times; the results come back in part order.
    pub fn run<P: Send, R: Send>(
        &mut self,
        cuts: &[usize],
        parts: Vec<P>,
        work: impl Fn(P) -> R + Sync,
    ) -> Vec<R> {
        let done: Vec<(R, Duration)> = parts
            .into_par_iter()
            .map(|part| {
                let start = Instant::now();
                let result = work(part);
                (result, start.elapsed())
            })
            .collect();
        self.learn(cuts, &done.iter().map(|d| d.1).collect::<Vec<_>>());
        done.into_iter().map(|d| d.0).collect()
    }

    /// Cuts at fixed shares, for tests (the next [`Split::learn`] moves them).
    #[cfg(test)]
    pub fn with_shares(share: Vec<f64>) -> Split {
        Split { share }
    }

    /// Moves the shares towards those that would have given the parts between `cuts` equal
    /// times, had each part kept its rate (items a second); `times` are the parts' times.
    pub fn learn(&mut self, cuts: &[usize], times: &[Duration]) {
        let parts = self.share.len();
        if parts < 2 || cuts.len() != parts + 1 || times.len() != parts {
            return;
        }
        let rates: Vec<f64> =
            cuts.windows(2).zip(times).map(|(c, t)| (c[1] - c[0]) as f64 / t.as_secs_f64()).collect();
        let total: f64 = rates.iter().sum();
        if !(total.is_finite() && total > 0.0) || rates.iter().any(|&r| !r.is_finite()) {
            return;
        }
        let floor = MIN_SHARE / parts as f64;
        for (s, r) in self.share.iter_mut().zip(&rates) {
            *s = (*s + (GAIN * (r / total - *s)).clamp(-MAX_STEP, MAX_STEP)).max(floor);
        }
        let sum: f64 = self.share.iter().sum();
        self.share.iter_mut().for_each(|s| *s /= sum);
    }
}

/// The slices of `items` between consecutive `cuts`.
pub(crate) fn parts<'a, T>(mut items: &'a mut [T], cuts: &[usize]) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(cuts.len().saturating_sub(1));
    for c in cuts.windows(2) {
        let (part, rest) = std::mem::take(&mut items).split_at_mut(c[1] - c[0]);
        out.push(part);
        items = rest;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The times a part of each length would take on parts of the given speeds.
    fn times(cuts: &[usize], speeds: &[f64]) -> Vec<Duration> {
        cuts.windows(2).zip(speeds).map(|(c, v)| Duration::from_secs_f64((c[1] - c[0]) as f64 / v)).collect()
    }

    proptest! {
        #[test]
        fn cuts_cover_the_items_in_order_with_no_empty_part(
            len in 0usize..200_000, min_part in 1usize..5_000, threads in 1usize..9,
            speeds in proptest::collection::vec(0.1f64..10.0, 8), steps in 0usize..50,
        ) {
            let mut split = Split::default();
            for _ in 0..steps {
                let cuts = split.cuts(len, min_part, threads);
                split.learn(&cuts, &times(&cuts, &speeds));
            }
            let cuts = split.cuts(len, min_part, threads);
            prop_assert_eq!(cuts[0], 0);
            prop_assert_eq!(*cuts.last().unwrap(), len);
            prop_assert!(cuts.len() - 1 <= threads.max(1));
            prop_assert!(len < min_part * 2 || cuts.len() > 2.min(threads));
            if len > 0 {
                prop_assert!(cuts.windows(2).all(|c| c[0] < c[1]), "{:?}", cuts);
            }
        }

        #[test]
        fn parts_of_unequal_speed_come_to_equal_times(
            speeds in proptest::collection::vec(0.5f64..2.0, 2..5),
        ) {
            let mut split = Split::default();
            let threads = speeds.len();
            let mut cuts = split.cuts(100_000, 1_000, threads);
            for _ in 0..200 {
                split.learn(&cuts, &times(&cuts, &speeds));
                cuts = split.cuts(100_000, 1_000, threads);
            }
            let t = times(&cuts, &speeds);
            let (lo, hi) = t.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), d| (lo.min(d.as_secs_f64()), hi.max(d.as_secs_f64())));
            prop_assert!(hi / lo < 1.01, "times {:?} on cuts {:?}", t, cuts);
        }
    }

    #[test]
    fn one_stalled_part_moves_the_cut_by_at_most_a_percent() {
        let mut split = Split::default();
        let before = split.cuts(100_000, 1_000, 2);
        split.learn(&before, &[Duration::from_millis(100), Duration::from_micros(10)]);
        let after = split.cuts(100_000, 1_000, 2);
        assert_eq!(before[1], 50_000);
        assert_eq!(after[1], 49_000);
    }

    #[test]
    fn small_arrays_stay_one_part() {
        assert_eq!(Split::default().cuts(400, 1024, 2), vec![0, 400]);
        assert_eq!(Split::default().cuts(0, 1024, 2), vec![0, 0]);
        assert_eq!(Split::default().cuts(5_280, 1024, 2), vec![0, 2_640, 5_280]);
    }
}
