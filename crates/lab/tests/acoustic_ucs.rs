//! The acoustic-emission mode on the small UCS of `compression.rs` (20 × 40 mm of the
//! synthetic rock): its catalogue is consistent with the crack catalogue and the history,
//! it is the same for one and two threads, and its low damping leaves the quasi-static
//! response (peak and modulus) within the tolerance docs/acoustic-emission.md states.

mod common;

use common::synthetic_rock;
use rayon::prelude::*;
use rockdem_lab::acoustic::AcousticSettings;
use rockdem_lab::acoustic::catalogue::COUNT_COLUMN;
use rockdem_lab::genesis::genesis;
use rockdem_lab::machines::compression::{self, CompressionSettings};
use rockdem_lab::machines::outcome::Outcome;
use rockdem_lab::shape::Shape;
use rockdem_lab::specimen::Specimen;
use std::sync::OnceLock;

/// Specimens of the damping measurement.
const DAMPING_SEEDS: [u64; 5] = [7, 1, 2, 3, 4];
/// The stated tolerance on the mean peak change from the AE mode's damping.
const DAMPING_PEAK_CHANGE: f64 = 0.10;

fn specimen() -> Specimen {
    static S: OnceLock<Specimen> = OnceLock::new();
    S.get_or_init(|| genesis(&synthetic_rock(), Shape::Rectangle { width: 0.02, height: 0.04 }, 7).unwrap())
        .clone()
}

fn settings(acoustic: Option<AcousticSettings>) -> CompressionSettings {
    CompressionSettings { seating_ratio: 1e-4, acoustic, ..CompressionSettings::default() }
}

fn ae_ucs() -> &'static Outcome {
    static O: OnceLock<Outcome> = OnceLock::new();
    O.get_or_init(|| {
        compression::run(specimen(), &settings(Some(AcousticSettings::default())), &mut |_| {}).unwrap()
    })
}

#[test]
fn the_catalogue_accounts_for_every_crack_and_counts_along_the_history() {
    let o = ae_ucs();
    let cat = o.acoustic.as_ref().expect("the AE mode gives a catalogue");
    let s = &cat.summary;
    eprintln!("{:#?}", s);
    assert!(s.events > 10, "{} events", s.events);
    // Every break is in exactly one event, and an event is at least one break.
    assert_eq!(s.cracks_in_events, o.cracks.len());
    assert!(cat.events.iter().all(|e| e.cracks >= 1 && e.tension + e.shear == e.cracks));
    assert!(s.events <= o.cracks.len());
    assert_eq!(s.source_types.values().sum::<usize>(), s.events);
    for (k, e) in cat.events.iter().enumerate() {
        assert_eq!(e.id, k);
        assert!(e.start_step <= e.peak_step && e.peak_step <= e.end_step);
        assert!(e.moment >= 0.0);
    }
    // The history's count rises to the events begun by the last row: all of them.
    let count = o.history.column(COUNT_COLUMN).unwrap();
    assert!(count.windows(2).all(|w| w[1] >= w[0]));
    assert_eq!(*count.last().unwrap() as usize, s.events);
    assert!(o.history.column("ae_event_rate_per_strain").is_some());
    assert_eq!(s.columns, [COUNT_COLUMN, "ae_event_rate_per_strain"]);
    // The damping of the AE mode was used.
    assert_eq!(o.specimen.world.params.local_damping, AcousticSettings::default().local_damping);
}

#[test]
fn the_catalogue_is_the_same_for_one_and_two_threads() {
    let s = CompressionSettings {
        seating_max_steps: 600,
        max_strain: 1.5e-3,
        record_every: 10,
        ..settings(Some(AcousticSettings::default()))
    };
    let events = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| compression::run(specimen(), &s, &mut |_| {}).unwrap().acoustic.unwrap().events)
    };
    let (one, two) = (events(1), events(2));
    assert!(!one.is_empty(), "the run should break some bonds");
    let bits = |ev: &[rockdem_lab::acoustic::monitor::AeEvent]| {
        ev.iter()
            .flat_map(|e| {
                [e.moment, e.r_ratio, e.tensor.xx, e.tensor.xy, e.tensor.yx, e.tensor.yy, e.centroid.x]
            })
            .map(f64::to_bits)
            .collect::<Vec<_>>()
    };
    assert_eq!(one.len(), two.len());
    assert!(bits(&one) == bits(&two), "events differ between 1 and 2 threads");
}

/// The measurement of docs/acoustic-emission.md: peak and secant modulus of the small UCS at
/// the material's damping (0.7) and at the AE mode's (0.2), over five specimens, since one
/// specimen's change ranges from −5 % to −16 %. Stated tolerances: the mean peak change
/// within DAMPING_PEAK_CHANGE, every modulus within 1 %.
#[test]
fn ae_damping_changes_the_ucs_response_by_little() {
    let changes: Vec<(f64, f64)> = DAMPING_SEEDS
        .par_iter()
        .map(|&seed| {
            let s = genesis(&synthetic_rock(), Shape::Rectangle { width: 0.02, height: 0.04 }, seed).unwrap();
            let plain = compression::run(s.clone(), &settings(None), &mut |_| {}).unwrap();
            let ae = compression::run(s, &settings(Some(AcousticSettings::default())), &mut |_| {}).unwrap();
            let e = |o: &Outcome| o.summary.moduli["youngs_modulus_secant_pa"];
            let (p0, p1) = (plain.summary.peak_strength_pa, ae.summary.peak_strength_pa);
            eprintln!(
                "seed {seed}: peak {p0:.4e} → {p1:.4e} Pa ({:+.2} %), E {:.4e} → {:.4e} Pa, {} → {} cracks",
                100.0 * (p1 - p0) / p0,
                e(&plain),
                e(&ae),
                plain.cracks.len(),
                ae.cracks.len()
            );
            ((p1 - p0) / p0, (e(&ae) - e(&plain)) / e(&plain))
        })
        .collect();
    let n = changes.len() as f64;
    let mean = changes.iter().map(|c| c.0).sum::<f64>() / n;
    let sd = (changes.iter().map(|c| (c.0 - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    eprintln!(
        "peak change {:+.2} ± {:.2} % (mean ± sd of {} seeds)",
        100.0 * mean,
        100.0 * sd,
        changes.len()
    );
    assert!(mean.abs() <= DAMPING_PEAK_CHANGE, "mean peak change {mean}");
    assert!(changes.iter().all(|c| c.1.abs() <= 0.01), "{changes:?}");
}
