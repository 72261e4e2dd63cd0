//! The farm's scheduling, driven by [`drive`] itself over a simulated transport: stand-in
//! tasks of known durations on a virtual clock, for slot counts far past this machine's.

use super::{Finished, Transport, drive, longest_first};
use proptest::prelude::*;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Slots that each take a task's duration of virtual time.
struct Simulated {
    slots: usize,
    clock: f64,
    /// (finish time as ordered bits, slot, task): finish times are ≥ 0, whose f64 bits order
    /// as the values do.
    running: BinaryHeap<Reverse<(u64, usize, usize)>>,
    started: Vec<usize>,
}

impl Simulated {
    fn new(slots: usize) -> Simulated {
        Simulated { slots, clock: 0.0, running: BinaryHeap::new(), started: Vec::new() }
    }
}

impl Transport for Simulated {
    type Task = f64;
    type Reply = f64;

    fn slots(&self) -> usize {
        self.slots
    }

    fn start(&mut self, slot: usize, index: usize, duration: &f64) -> anyhow::Result<()> {
        assert!(self.running.iter().all(|Reverse((_, s, _))| *s != slot), "slot {slot} given two tasks");
        self.running.push(Reverse(((self.clock + duration).to_bits(), slot, index)));
        self.started.push(index);
        Ok(())
    }

    fn wait(&mut self) -> anyhow::Result<(usize, Finished<f64>)> {
        let Reverse((t, slot, task)) = self.running.pop().expect("wait only while tasks run");
        self.clock = f64::from_bits(t);
        Ok((
            slot,
            Finished { task, reply: Ok(self.clock), rank: slot, host: "simulated".into(), wall_clock_s: 0.0 },
        ))
    }
}

/// The makespan of `durations` on `slots`, started in the order of the `estimates`.
fn makespan(durations: &[f64], estimates: &[f64], slots: usize) -> f64 {
    let mut sim = Simulated::new(slots);
    let mut done = 0;
    drive(&mut sim, durations, &longest_first(estimates), &mut |_| {
        done += 1;
        Ok(())
    })
    .unwrap();
    assert_eq!(done, durations.len(), "every task is committed once");
    sim.clock
}

fn lower_bound(durations: &[f64], slots: usize) -> f64 {
    let sum: f64 = durations.iter().sum();
    (sum / slots as f64).max(durations.iter().cloned().fold(0.0, f64::max))
}

/// splitmix64 in [0, 1): stand-in durations that are the same on every run.
fn uniforms(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

/// A sweep-like mix: direct shears of 2–8 minutes, compression tests of 1–4, discs of
/// seconds, as the example study's timings (BENCHMARKS.md).
fn sweep_mix(n: usize, seed: u64) -> Vec<f64> {
    uniforms(n, seed)
        .iter()
        .zip(uniforms(n, seed + 1))
        .map(|(&kind, u)| match (kind * 3.0) as usize {
            0 => 120.0 + 360.0 * u,
            1 => 60.0 + 180.0 * u,
            _ => 2.0 + 10.0 * u,
        })
        .collect()
}

#[test]
fn the_makespan_on_64_and_1024_ranks_is_within_10_percent_of_the_lower_bound() {
    for slots in [64, 1024] {
        for (what, n) in [("4 tasks per rank", 4 * slots), ("16 tasks per rank", 16 * slots)] {
            let durations = sweep_mix(n, slots as u64);
            // Exactly known durations, then estimates 30 % off either way.
            let noisy: Vec<f64> =
                durations.iter().zip(uniforms(n, 7)).map(|(d, u)| d * (0.7 + 0.6 * u)).collect();
            for (estimates, how) in [(&durations, "exact"), (&noisy, "±30 % estimates")] {
                let m = makespan(&durations, estimates, slots);
                let lb = lower_bound(&durations, slots);
                assert!(m >= lb * (1.0 - 1e-12), "{slots} ranks: makespan {m} below the lower bound {lb}");
                assert!(
                    m <= 1.1 * lb,
                    "{slots} ranks, {what}, {how}: makespan {m:.1} s > 1.1 × lower bound {lb:.1} s"
                );
            }
        }
        // Fewer tasks than ranks: the longest task is the makespan.
        let few = sweep_mix(slots / 2, 3);
        assert_eq!(makespan(&few, &few, slots), lower_bound(&few, slots));
    }
}

#[test]
fn the_shortest_first_order_misses_the_bound_that_longest_first_meets() {
    // One long task among many short ones: started last, it finishes alone.
    let slots = 64;
    let mut durations = vec![1.0; 64 * 20];
    durations.push(20.0);
    let lb = lower_bound(&durations, slots);
    let shortest_first: Vec<f64> = durations.iter().map(|d| -d).collect();
    assert!(makespan(&durations, &shortest_first, slots) > 1.5 * lb);
    assert!(makespan(&durations, &durations, slots) <= 1.1 * lb);
}

#[test]
fn a_failed_commit_starts_no_more_tasks_but_commits_the_running_ones() {
    let durations = [5.0, 4.0, 3.0, 2.0, 1.0, 1.0];
    let mut sim = Simulated::new(2);
    let mut committed = Vec::new();
    let err = drive(&mut sim, &durations, &longest_first(&durations), &mut |f| {
        committed.push(f.task);
        if f.task == 1 { anyhow::bail!("task 1 failed") } else { Ok(()) }
    })
    .unwrap_err();
    assert_eq!(err.to_string(), "task 1 failed");
    // Task 1 (4 s) ends first, while task 0 runs: 0 is committed, no third task started.
    assert_eq!(committed, vec![1, 0]);
    assert_eq!(sim.started, vec![0, 1]);
}

proptest! {
    /// Graham's bound for any list: no slot idles while a task waits, so the makespan is at
    /// most Σt/N + (1 − 1/N)·max t, and every task runs exactly once.
    #[test]
    fn no_slot_idles_while_a_task_waits(
        durations in prop::collection::vec(0.01f64..100.0, 1..300),
        estimates_seed in 0u64..1000,
        slots in 1usize..40,
    ) {
        let estimates = uniforms(durations.len(), estimates_seed);
        let mut sim = Simulated::new(slots);
        let mut seen = vec![0; durations.len()];
        drive(&mut sim, &durations, &longest_first(&estimates), &mut |f| { seen[f.task] += 1; Ok(()) }).unwrap();
        prop_assert!(seen.iter().all(|&n| n == 1));
        let sum: f64 = durations.iter().sum();
        let max = durations.iter().cloned().fold(0.0, f64::max);
        let graham = sum / slots as f64 + (1.0 - 1.0 / slots as f64) * max;
        prop_assert!(sim.clock <= graham * (1.0 + 1e-9), "makespan {} > Graham's bound {}", sim.clock, graham);
    }
}
