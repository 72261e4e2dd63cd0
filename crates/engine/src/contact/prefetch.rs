//! Software prefetch of the boxed bond states, for models larger than the last-level cache.
//!
//! The joints sit in the heap in contact order, but the step reads only part of each (136
//! of a flat joint's 232 bytes), and beyond the cache the hardware prefetchers do not run
//! far enough ahead of them: the update waited on its joint's first line. Asked for while
//! the batch is gathered, the lines arrive while the batch's kinematics run. Inside the
//! cache the hints cost about 6 % of the flat-joint step, so they are switched on only for
//! a model that does not fit (docs/engine.md, *Beyond the caches*; BENCHMARKS.md, ninth
//! sitting).

use super::{Bonded, Contact, FlatJoint, Law, Load, flat_joint};

/// The heap state a boxed law's step update reads and writes: its start and length.
#[inline(always)]
fn boxed_state(law: &Law) -> Option<(*const u8, usize)> {
    match law {
        Law::Linear(_) => None,
        Law::FlatJoint(f) => Some((&**f as *const FlatJoint as *const u8, flat_joint::HOT_BYTES)),
        Law::ParallelBond(b) => Some((&**b as *const Bonded as *const u8, size_of::<Bonded>())),
    }
}

/// Asks for the cache lines of a boxed law's state. A hint only: no result changes.
#[inline(always)]
pub(super) fn prefetch(law: &Law) {
    #[cfg(target_arch = "x86_64")]
    if let Some((start, bytes)) = boxed_state(law) {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let mut at = start.wrapping_sub(start as usize % 64);
        while (at as usize) < start as usize + bytes {
            // SAFETY: a prefetch only hints; it never faults, whatever the address.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(at as *const i8) };
            at = at.wrapping_add(64);
        }
    }
}

/// About what a disc costs beside its contacts: the 13 disc arrays of
/// [`crate::Particles`], the rebuild's anchor and the adjacency's start (bytes).
const DISC_BYTES: usize = 152;

/// Whether a model of `discs` discs and these contacts streams more bytes a step than
/// three quarters of a cache of `cache_bytes`, so that [`prefetch`] pays. A boxed state
/// counts the whole cache lines its update reads. The quarter left is for what else the
/// cache holds (code, lanes, the rebuild's buffers): on a 32 MiB L3 the hints began to pay
/// between 25,000 and 30,000 grains of the flat-joint bench, 20–25 MB by this count.
pub(crate) fn streams_beyond_cache(contacts: &[Contact], discs: usize, cache_bytes: usize) -> bool {
    // A contact's record, its load, and its two adjacency entries.
    let per_contact = size_of::<Contact>() + size_of::<Load>() + 2 * size_of::<u32>();
    let lines = |bytes: usize| bytes.next_multiple_of(64);
    let boxed: usize = contacts.iter().filter_map(|c| boxed_state(&c.law)).map(|(_, b)| lines(b)).sum();
    contacts.len() * per_contact + boxed + discs * DISC_BYTES > cache_bytes / 4 * 3
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Linear, ball_ball_key};
    use crate::{FlatJointProps, contact::flat_joint::ShearBreak};

    fn joint() -> Law {
        let props = FlatJointProps {
            elements: 2,
            radius_multiplier: 1.0,
            emod: 1e9,
            kratio: 1.5,
            tensile_strength: 5e6,
            cohesion: 20e6,
            friction_angle: 0.5,
            friction: 0.5,
            shear_break: ShearBreak::DropToZero,
            strength_cap: f64::INFINITY,
        };
        Law::FlatJoint(Box::new(FlatJoint::install(&props, 1e-3, Some(1e-3), 1.0, 0.0, true)))
    }

    #[test]
    fn the_hints_change_no_bit_of_the_forces_or_the_joints() {
        let mut p = crate::Particles::default();
        for k in 0..4 {
            let i = p.add(glam::DVec2::new(2e-3 * k as f64, 1e-7 * (k * k) as f64), 1e-3, 2650.0, 1.0);
            (p.vel[i], p.spin[i]) = (glam::DVec2::new(0.1 * k as f64, -0.05), 3.0 - k as f64);
        }
        let mut contacts: Vec<Contact> =
            (0..3).map(|k| Contact::new(ball_ball_key(k, k + 1), joint())).collect();
        contacts[1].law = Law::Linear(Linear::new(1e6, 4e5, 0.5));
        let ctx = crate::contact::ForceContext { dt: 1e-7, viscous: 0.0, step: 1, time: 1e-7 };
        let run = |prefetch| {
            let (mut cs, mut loads, mut events) = (contacts.clone(), vec![Load::default(); 3], Vec::new());
            for _ in 0..50 {
                crate::contact::evaluate(&mut cs, &mut loads, &p, &[], ctx, &mut events, prefetch);
            }
            let bits: Vec<[u64; 4]> = loads
                .iter()
                .map(|l| [l.force.x, l.force.y, l.moment1, l.moment2].map(f64::to_bits))
                .collect();
            (cs, bits)
        };
        let (with, without) = (run(true), run(false));
        assert!(with.1.iter().any(|l| l != &[0; 4]), "the joints carry load");
        assert_eq!(with, without);
    }

    #[test]
    fn the_gate_opens_just_past_the_bytes_the_step_streams() {
        let linear = Law::Linear(Linear::new(1.0, 1.0, 0.5));
        let contacts: Vec<Contact> = (0..10)
            .map(|k| Contact::new(ball_ball_key(k, k + 1), if k % 2 == 0 { joint() } else { linear.clone() }))
            .collect();
        let per_contact = size_of::<Contact>() + size_of::<Load>() + 8;
        let total = 10 * per_contact + 5 * flat_joint::HOT_BYTES.next_multiple_of(64) + 11 * DISC_BYTES;
        // Three quarters of the cache: 4·total/3 bytes hold it, 4 fewer do not.
        let cache = total / 3 * 4;
        assert!(!streams_beyond_cache(&contacts, 11, cache + 4));
        assert!(streams_beyond_cache(&contacts, 11, cache - 4));
        // The bonded update's fields, a few lines: less than the whole joint, more than a line.
        assert!(flat_joint::HOT_BYTES > 64 && flat_joint::HOT_BYTES < size_of::<FlatJoint>());
    }
}
