//! The reading of CI and CD on a set of synthetic records whose thresholds are known: one and
//! two accelerations, early and late bursts, a spike just before the peak, Poisson-noisy and
//! coarsely sampled counts, short and long records, against stress and against a
//! displacement on which the stress is not linear. Every threshold must be read within
//! ±2 points of the peak stress of the truth (the acceptance of issue 16).
//!
//! A record is a count rate that is constant between breakpoints (per unit of the
//! abscissa), so the truth is exact: CI is where the rate first rises for good, CD where it
//! rises a second time for good. The counts are Poisson draws of the rate's increments, so
//! their error is a random walk as in a real record.

use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use rand_distr::{Distribution, Poisson};
use rockdem_analysis::count_thresholds::{CountOptions, count_thresholds};

/// How the stress follows the abscissa, which runs over [0, 1] up to the peak at 1.
#[derive(Clone, Copy, Debug)]
enum Abscissa {
    /// The abscissa is the stress (a compression test read against σ1).
    Stress,
    /// A shear displacement: τ = 1 − (1 − u)², concave, flat at the peak.
    Displacement,
}

impl Abscissa {
    fn stress(self, u: f64) -> f64 {
        match self {
            Abscissa::Stress => u,
            Abscissa::Displacement => 1.0 - (1.0 - u).powi(2),
        }
    }
}

/// One synthetic record.
struct Record {
    name: &'static str,
    abscissa: Abscissa,
    /// Points up to the peak (the record goes on for 10 % past it).
    points: usize,
    /// Count rates per unit abscissa, one per segment.
    rates: &'static [f64],
    /// Segment starts on the abscissa (one fewer than rates).
    breaks: &'static [f64],
    /// Indices into `breaks` of CI and CD (`None`: the record has no CD).
    ci: usize,
    cd: Option<usize>,
    seed: u64,
}

impl Record {
    /// Abscissa, cumulative count and stress, with the peak at u = 1 and a stress drop after.
    fn sample(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(self.seed);
        let n = self.points + self.points / 10;
        let h = 1.0 / (self.points - 1) as f64;
        let expected = |u: f64| {
            let mut c = 0.0;
            let mut start = 0.0;
            for (j, &r) in self.rates.iter().enumerate() {
                let end = self.breaks.get(j).copied().unwrap_or(f64::INFINITY);
                c += r * (u.min(end) - start).max(0.0);
                start = end;
            }
            c
        };
        let (mut x, mut count, mut stress) = (Vec::new(), Vec::new(), Vec::new());
        let mut total = 0.0;
        for i in 0..n {
            let u = i as f64 * h;
            if i > 0 {
                let mean = expected(u) - expected(u - h);
                if mean > 0.0 {
                    total += Poisson::new(mean).unwrap().sample(&mut rng);
                }
            }
            x.push(u);
            count.push(total);
            let s = if u <= 1.0 { self.abscissa.stress(u) } else { 1.0 - 2.0 * (u - 1.0) };
            stress.push(100.0 * s);
        }
        (x, count, stress)
    }

    fn truth(&self, k: usize) -> f64 {
        100.0 * self.abscissa.stress(self.breaks[k])
    }
}

use Abscissa::{Displacement, Stress};

/// Rates are cracks per unit abscissa; a record of 1 000 points with a rate of 2 000 has
/// two cracks per point.
const RECORDS: &[Record] = &[
    // One acceleration (no CD before the peak).
    Record {
        name: "CI only",
        abscissa: Stress,
        points: 800,
        rates: &[20.0, 1500.0],
        breaks: &[0.45],
        ci: 0,
        cd: None,
        seed: 1,
    },
    Record {
        name: "CI only, shear",
        abscissa: Displacement,
        points: 800,
        rates: &[10.0, 1200.0],
        breaks: &[0.30],
        ci: 0,
        cd: None,
        seed: 2,
    },
    // Two accelerations.
    Record {
        name: "Martin-Chandler",
        abscissa: Stress,
        points: 1000,
        rates: &[20.0, 800.0, 6000.0],
        breaks: &[0.40, 0.78],
        ci: 0,
        cd: Some(1),
        seed: 3,
    },
    Record {
        name: "late CD",
        abscissa: Stress,
        points: 1000,
        rates: &[10.0, 600.0, 5000.0],
        breaks: &[0.50, 0.92],
        ci: 0,
        cd: Some(1),
        seed: 4,
    },
    Record {
        name: "early CI",
        abscissa: Stress,
        points: 1000,
        rates: &[5.0, 400.0, 3000.0],
        breaks: &[0.25, 0.70],
        ci: 0,
        cd: Some(1),
        seed: 5,
    },
    Record {
        name: "shear, two",
        abscissa: Displacement,
        points: 1200,
        rates: &[10.0, 700.0, 4000.0],
        breaks: &[0.25, 0.60],
        ci: 0,
        cd: Some(1),
        seed: 6,
    },
    Record {
        name: "shear, late",
        abscissa: Displacement,
        points: 1200,
        rates: &[5.0, 900.0, 5000.0],
        breaks: &[0.35, 0.80],
        ci: 0,
        cd: Some(1),
        seed: 7,
    },
    // Early bursts: a jump that returns to the rate before it, far from the peak.
    Record {
        name: "early burst",
        abscissa: Stress,
        points: 1000,
        rates: &[20.0, 4000.0, 20.0, 800.0, 6000.0],
        breaks: &[0.12, 0.16, 0.45, 0.80],
        ci: 2,
        cd: Some(3),
        seed: 8,
    },
    Record {
        name: "early burst, shear",
        abscissa: Displacement,
        points: 1200,
        rates: &[10.0, 3000.0, 10.0, 700.0, 4000.0],
        breaks: &[0.05, 0.09, 0.30, 0.65],
        ci: 2,
        cd: Some(3),
        seed: 9,
    },
    // A late burst inside the stable stage, well before the peak.
    Record {
        name: "burst in stable growth",
        abscissa: Stress,
        points: 1200,
        rates: &[20.0, 800.0, 8000.0, 800.0, 6000.0],
        breaks: &[0.35, 0.55, 0.59, 0.85],
        ci: 0,
        cd: Some(3),
        seed: 10,
    },
    Record {
        name: "burst in stable growth, shear",
        abscissa: Displacement,
        points: 1200,
        rates: &[10.0, 800.0, 7000.0, 800.0, 5000.0],
        breaks: &[0.20, 0.40, 0.44, 0.70],
        ci: 0,
        cd: Some(3),
        seed: 11,
    },
    // A spike just before the peak, after CD: it must not move CD.
    Record {
        name: "spike before the peak",
        abscissa: Stress,
        points: 1000,
        rates: &[20.0, 800.0, 4000.0, 30000.0],
        breaks: &[0.40, 0.75, 0.96],
        ci: 0,
        cd: Some(1),
        seed: 12,
    },
    Record {
        name: "spike and drop before the peak",
        abscissa: Stress,
        points: 1200,
        rates: &[20.0, 800.0, 4000.0, 30000.0, 4000.0],
        breaks: &[0.40, 0.75, 0.93, 0.96],
        ci: 0,
        cd: Some(1),
        seed: 13,
    },
    // The acceleration that runs into the peak is CD, not a burst (issue 16, seed 3).
    Record {
        name: "steep run-up into the peak",
        abscissa: Displacement,
        points: 1000,
        rates: &[10.0, 1100.0, 2000.0, 1100.0],
        breaks: &[0.30, 0.88, 0.94],
        ci: 0,
        cd: Some(1),
        seed: 14,
    },
    // Noisy: few cracks, so the Poisson noise is large.
    Record {
        name: "noisy",
        abscissa: Stress,
        points: 600,
        rates: &[2.0, 120.0, 900.0],
        breaks: &[0.40, 0.78],
        ci: 0,
        cd: Some(1),
        seed: 15,
    },
    Record {
        name: "noisy, shear",
        abscissa: Displacement,
        points: 600,
        rates: &[2.0, 150.0, 900.0],
        breaks: &[0.30, 0.65],
        ci: 0,
        cd: Some(1),
        seed: 16,
    },
    // Coarsely sampled: a few dozen points.
    Record {
        name: "coarse",
        abscissa: Stress,
        points: 40,
        rates: &[20.0, 800.0, 6000.0],
        breaks: &[0.40, 0.78],
        ci: 0,
        cd: Some(1),
        seed: 17,
    },
    Record {
        name: "coarse, shear",
        abscissa: Displacement,
        points: 60,
        rates: &[10.0, 700.0, 4000.0],
        breaks: &[0.25, 0.60],
        ci: 0,
        cd: Some(1),
        seed: 18,
    },
    // Long records.
    Record {
        name: "long",
        abscissa: Stress,
        points: 20_000,
        rates: &[20.0, 800.0, 6000.0],
        breaks: &[0.42, 0.81],
        ci: 0,
        cd: Some(1),
        seed: 19,
    },
    Record {
        name: "long, shear, burst",
        abscissa: Displacement,
        points: 15_000,
        rates: &[10.0, 2500.0, 10.0, 700.0, 4000.0],
        breaks: &[0.06, 0.10, 0.28, 0.62],
        ci: 2,
        cd: Some(3),
        seed: 20,
    },
    // A marginal last rise after a strong CD does not move it.
    Record {
        name: "marginal last rise",
        abscissa: Stress,
        points: 1000,
        rates: &[20.0, 800.0, 5000.0, 5600.0],
        breaks: &[0.40, 0.72, 0.90],
        ci: 0,
        cd: Some(1),
        seed: 21,
    },
    // A flat record: the count barely rises before the peak.
    Record {
        name: "late CI, shear",
        abscissa: Displacement,
        points: 800,
        rates: &[5.0, 600.0, 4000.0],
        breaks: &[0.50, 0.85],
        ci: 0,
        cd: Some(1),
        seed: 22,
    },
];

#[test]
fn every_record_is_read_within_two_points() {
    let mut failures = Vec::new();
    for r in RECORDS {
        let (x, count, stress) = r.sample();
        let o = CountOptions { resamples: 0, ..CountOptions::default() };
        let t = count_thresholds(&x, &count, &stress, &o).unwrap();
        let got = |th: &Option<_>| {
            th.as_ref().map(|t: &rockdem_analysis::count_thresholds::Threshold| t.percent_of_peak)
        };
        let (ci, cd) = (got(&t.ci), got(&t.cd));
        let want_ci = r.truth(r.ci);
        let want_cd = r.cd.map(|k| r.truth(k));
        let ok = |g: Option<f64>, w: Option<f64>| match (g, w) {
            (Some(g), Some(w)) => (g - w).abs() <= 2.0,
            (None, None) => true,
            _ => false,
        };
        let line = format!(
            "{:<32} CI {:>6} (truth {:5.1})  CD {:>6} (truth {:>5})  {} segments, slopes {:?}",
            r.name,
            ci.map_or("-".into(), |v| format!("{v:.1}")),
            want_ci,
            cd.map_or("-".into(), |v| format!("{v:.1}")),
            want_cd.map_or("-".into(), |v| format!("{v:.1}")),
            t.fit.segments(),
            t.fit.slopes.iter().map(|s| s.round()).collect::<Vec<_>>(),
        );
        eprintln!("{line}");
        if !(ok(ci, Some(want_ci)) && ok(cd, want_cd)) {
            failures.push(format!("{line}\n    why not: {:?}", t.why_not));
        }
    }
    assert!(RECORDS.len() >= 20);
    assert!(
        failures.is_empty(),
        "{} of {} records misread:\n{}",
        failures.len(),
        RECORDS.len(),
        failures.join("\n")
    );
}
