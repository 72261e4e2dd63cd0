//! Where the split of a Brazilian disc starts, for the validity check of the ISRM suggested
//! method (ISRM 1978, "Suggested methods for determining tensile strength of rock
//! materials", Int. J. Rock Mech. Min. Sci. 15, 99–103): the indirect tensile strength
//! 2F/(πDt) is the tensile stress at the disc's centre, so it measures the rock only when the
//! fracture starts there, not at a loading point (Li & Wong 2013, "The Brazilian disc test for
//! rock mechanics applications: review and new insights", Rock Mech. Rock Eng. 46, 269–287).
//!
//! A DEM disc cracks under its jaws long before it splits (a crushed zone a few grains deep
//! on every seed of the synthetic rock), so the pre-peak cracks as a whole say little about
//! the split. The split is the crack run-up just before the peak: the last fifth of the cracks
//! formed up to the peak. Its origin is their median distance from the centre along the loaded
//! diameter; the split is central (valid) when that lies within the central half, |y| ≤ R/2.
//! On the 50 mm disc of the synthetic rock (seeds 1–5) the run-up's median |y| is 0.19–0.39 R
//! while half or more of all the pre-peak cracks lie beyond 0.5 R.

use glam::DVec2;
use rockdem_analysis::elastic::median;
use rockdem_engine::BondBreakEvent;

/// The fewest cracks that locate a split.
pub const ORIGIN_CRACKS: usize = 5;
/// The share of the cracks up to the peak that forms the run-up to the split.
pub const RUN_UP_SHARE: f64 = 0.2;
/// Largest |y|/R of a central split's origin: the central half of the loaded diameter.
pub const CENTRAL_ZONE: f64 = 0.5;

/// Where the split started, in disc radii from the centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplitOrigin {
    /// Median distance of the run-up cracks from the centre along the loaded diameter, /R.
    pub along: f64,
    /// Median distance of the run-up cracks from the loaded diameter, /R.
    pub across: f64,
    /// Cracks in the run-up.
    pub cracks: usize,
    /// Whether the split started in the central zone (`along` ≤ [`CENTRAL_ZONE`]).
    pub central: bool,
}

/// The origin of the split of a disc of `radius` centred at `centre` and loaded along y, from
/// its cracks in order of formation, `before_peak` of them up to the peak. The run-up is the
/// last [`RUN_UP_SHARE`] of those, at least [`ORIGIN_CRACKS`] (taking the first cracks after
/// the peak when fewer formed before it). `None` with fewer than [`ORIGIN_CRACKS`] cracks.
pub fn split_origin(
    cracks: &[BondBreakEvent],
    before_peak: usize,
    centre: DVec2,
    radius: f64,
) -> Option<SplitOrigin> {
    if cracks.len() < ORIGIN_CRACKS {
        return None;
    }
    let before_peak = before_peak.min(cracks.len());
    let n = ((RUN_UP_SHARE * before_peak as f64).ceil() as usize).max(ORIGIN_CRACKS);
    let end = before_peak.max(n);
    let run_up = &cracks[end - n..end];
    let median_of = |f: &dyn Fn(DVec2) -> f64| {
        let mut v: Vec<f64> = run_up.iter().map(|c| f(c.position - centre).abs() / radius).collect();
        median(&mut v)
    };
    let along = median_of(&|d| d.y);
    Some(SplitOrigin { along, across: median_of(&|d| d.x), cracks: n, central: along <= CENTRAL_ZONE })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rockdem_engine::BondKind;
    use rockdem_engine::contact::flat_joint::BreakMode;

    fn crack(x: f64, y: f64) -> BondBreakEvent {
        BondBreakEvent {
            step: 0,
            time: 0.0,
            contact: 0,
            particle1: 0,
            particle2: 1,
            wall: false,
            kind: BondKind::FlatJoint,
            element: 0,
            mode: BreakMode::Tension,
            position: DVec2::new(x, y),
            normal: DVec2::X,
            length: 1e-3,
            sigma: 0.0,
            tau: 0.0,
            energy: 0.0,
        }
    }

    #[test]
    fn a_split_from_the_centre_is_central_after_cracks_under_the_jaws() {
        // 20 cracks under the jaws first, then 5 at the centre just before the peak.
        let mut cracks: Vec<_> = (0..20).map(|k| crack(0.0, if k % 2 == 0 { 0.9 } else { -0.9 })).collect();
        cracks.extend((0..5).map(|k| crack(0.01, 0.05 * k as f64 - 0.1)));
        let o = split_origin(&cracks, cracks.len(), DVec2::ZERO, 1.0).unwrap();
        assert_eq!(o.cracks, 5);
        assert!(o.central && o.along <= 0.1 && (o.across - 0.01).abs() < 1e-12, "{o:?}");
    }

    #[test]
    fn a_split_from_a_jaw_is_not_central() {
        let mut cracks: Vec<_> = (0..10).map(|k| crack(0.0, 0.02 * k as f64)).collect();
        cracks.extend((0..10).map(|k| crack(0.0, 0.7 + 0.02 * k as f64)));
        // The same cracks on a disc of radius 2 centred at (1, 2): the last five sit 0.8 R
        // to 0.88 R above the centre.
        let shifted: Vec<_> =
            cracks.iter().map(|c| crack(1.0 + 2.0 * c.position.x, 2.0 + 2.0 * c.position.y)).collect();
        let o = split_origin(&shifted, 20, DVec2::new(1.0, 2.0), 2.0).unwrap();
        assert!(!o.central && o.along >= 0.7, "{o:?}");
    }

    #[test]
    fn too_few_cracks_locate_nothing_and_a_late_split_is_read_after_the_peak() {
        let cracks: Vec<_> = (0..4).map(|_| crack(0.0, 0.0)).collect();
        assert_eq!(split_origin(&cracks, 4, DVec2::ZERO, 1.0), None);
        // Two cracks before the peak, at a jaw; the three after it make up the run-up.
        let cracks =
            vec![crack(0.0, 0.9), crack(0.0, -0.9), crack(0.0, 0.0), crack(0.0, 0.1), crack(0.0, -0.1)];
        let o = split_origin(&cracks, 2, DVec2::ZERO, 1.0).unwrap();
        assert_eq!(o.cracks, 5);
        assert!((o.along - 0.1).abs() < 1e-12, "{o:?}");
    }

    proptest! {
        /// The origin does not depend on where the disc is or on its size.
        #[test]
        fn the_origin_is_invariant_to_translation_and_scale(
            pts in prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64), 5..60),
            shift in (-5.0..5.0f64, -5.0..5.0f64),
            scale in 0.01..100.0f64,
        ) {
            let base: Vec<_> = pts.iter().map(|&(x, y)| crack(x, y)).collect();
            let moved: Vec<_> =
                pts.iter().map(|&(x, y)| crack(shift.0 + scale * x, shift.1 + scale * y)).collect();
            let a = split_origin(&base, pts.len(), DVec2::ZERO, 1.0).unwrap();
            let b = split_origin(&moved, pts.len(), DVec2::new(shift.0, shift.1), scale).unwrap();
            prop_assert!((a.along - b.along).abs() < 1e-9 && (a.across - b.across).abs() < 1e-9);
            prop_assert_eq!(a.central, b.central);
        }
    }
}
