//! The threshold analyses every finished test gets (issue 6): crack initiation and crack
//! damage from the cumulative crack count, and for compression tests the strain-based
//! methods too. They run on the test's own history, with the same functions that analyse a
//! laboratory file (`rockdem thresholds`), so simulated and laboratory thresholds are read
//! the same way.

use super::outcome::Outcome;
use rockdem_analysis::count_thresholds::{self, CountOptions, CountThresholds};
use rockdem_analysis::strain_thresholds::{self as strain, Dim, MovingPointThresholds, Threshold};

/// What the analyses found, for `summary.json`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Analyses {
    /// Which columns were used: abscissa, count, stress.
    pub columns: [&'static str; 3],
    /// CI and CD as the test reports them, each with the method that gave it.
    pub chosen: Chosen,
    /// CI and CD from the segmented regression of the crack count.
    pub count: Option<CountThresholds>,
    /// Why the count analysis could not run, when it could not.
    pub count_error: Option<String>,
    /// The strain-based methods (compression tests only).
    pub strain: Option<StrainThresholds>,
    /// The shear-test analogues (direct shear only).
    pub shear: Option<ShearThresholds>,
}

/// CI and CD as a test reports them (issue 16): from the crack count where it gives them,
/// otherwise from the next method the literature uses for that test, with the count's
/// reason kept; or no threshold and every method's reason.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Chosen {
    /// Crack initiation.
    pub ci: Option<Pick>,
    /// Crack damage.
    pub cd: Option<Pick>,
    /// Why a threshold is missing: the reason of every method tried.
    pub why_not: Vec<String>,
}

/// One reported threshold and where it came from.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Pick {
    /// Where it lies on the test's abscissa (`columns[0]`).
    pub abscissa: f64,
    /// Stress at the threshold (the test's controlling stress, Pa).
    pub stress: f64,
    /// 100 × stress / peak stress.
    pub percent_of_peak: f64,
    /// The method that gave it.
    pub method: Method,
    /// Why the crack count gave none, when a fallback did.
    pub fallback_because: Option<String>,
}

/// The methods a reported threshold can come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The segmented regression of the cumulative crack count.
    CrackCount,
    /// CI of compression: the crack volumetric strain leaves its plateau (Martin & Chandler
    /// 1994).
    CrackVolumetricStrain,
    /// CD of compression: the volumetric strain reverses (Martin & Chandler 1994).
    VolumetricStrainReversal,
    /// CI of direct shear: the shear stress–displacement curve loses its linearity, read by
    /// moving point regression of du/dτ (Eberhardt et al. 1998, applied to τ–u): the end of
    /// the quasi-elastic stage that Shang et al. (2021, "Mechanical behavior and acoustic
    /// emission characteristics of intact granite undergoing direct shear", Eng. Fract. Mech.
    /// 247, 107581) read off the τ–u curve.
    ShearStressLinearity,
    /// CD of direct shear: the normal displacement reverses from compaction to dilation, the
    /// shear analogue of the volumetric strain reversal (the end of the compaction stage of
    /// Shang et al. 2021).
    NormalDisplacementReversal,
}

impl Method {
    /// The method as a figure or table names it.
    pub fn label(self) -> &'static str {
        match self {
            Method::CrackCount => "crack count",
            Method::CrackVolumetricStrain => "crack volumetric strain",
            Method::VolumetricStrainReversal => "volumetric strain reversal",
            Method::ShearStressLinearity => "loss of linearity of τ–u",
            Method::NormalDisplacementReversal => "normal displacement reversal",
        }
    }
}

/// The shear-test analogues of the strain methods, each a result or the reason there is none.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ShearThresholds {
    /// CI: the shear stress–displacement curve leaves its initial slope.
    pub linearity: strain::Outcome<Threshold>,
    /// CD: the normal displacement turns from compaction to dilation.
    pub normal_reversal: strain::Outcome<Threshold>,
}

/// The strain-based thresholds of a compression test (brief §6.1–6.4), each a result or the
/// reason there is none.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StrainThresholds {
    /// CD: the volumetric strain reversal.
    pub volumetric_reversal: strain::Outcome<Threshold>,
    /// CI: the crack volumetric strain with the test's secant E and ν (Martin & Chandler
    /// 1994); the curve itself is left out of the summary.
    pub crack_volumetric: strain::Outcome<Threshold>,
    /// CI: the lateral strain response (Nicksiar & Martin 2012).
    pub lateral_strain_response: strain::Outcome<Threshold>,
    /// CI and CD by moving point regression (Eberhardt et al. 1998), with its window.
    pub moving_point: MovingPointThresholds,
}

/// Columns of each test: abscissa, cumulative count, controlling stress.
pub(crate) fn columns(test: &str) -> Option<[&'static str; 3]> {
    Some(match test {
        "ucs" | "biaxial" => ["axial_strain", "cracks_total", "deviator_stress_pa"],
        "brazilian" => ["platen_displacement_m", "cracks_total", "tensile_stress_pa"],
        "direct_tension" => ["axial_strain", "cracks_total", "axial_stress_pa"],
        "direct_shear" => ["shear_displacement_m", "cracks_total", "shear_stress_pa"],
        _ => return None,
    })
}

/// Runs the analyses on a finished test, seeded with the specimen's seed so they are
/// reproducible.
pub fn analyse(outcome: &Outcome) -> Option<Analyses> {
    let s = &outcome.summary;
    let cols = columns(&s.test)?;
    let h = &outcome.history;
    let [x, count, stress] = cols.map(|c| h.column(c));
    let (x, count, stress) = (x?, count?, stress?);
    let options = CountOptions { seed: s.seed, ..CountOptions::default() };
    let (count, count_error) = match count_thresholds::count_thresholds(&x, &count, &stress, &options) {
        Ok(t) => (Some(t), None),
        Err(e) => (None, Some(e.to_string())),
    };
    // Eberhardt et al. (1998) used windows of tens of points; 2 % of the records (at least 5)
    // keeps the window short against the loading history.
    let window = (stress.len() / 50).max(5) | 1;
    let strain = matches!(s.test.as_str(), "ucs" | "biaxial").then(|| {
        let col = |c: &str| h.column(c).unwrap_or_default();
        let (ea, er, ev) = (col("axial_strain"), col("lateral_strain"), col("volumetric_strain"));
        let modulus = |k: &str| s.moduli.get(k).copied().unwrap_or(f64::NAN);
        let (e, nu) = (modulus("youngs_modulus_secant_pa"), modulus("poissons_ratio"));
        StrainThresholds {
            volumetric_reversal: strain::volumetric_reversal(&stress, &ev),
            crack_volumetric: match strain::crack_volumetric_strain(&stress, &ea, &er, Dim::Two, e, nu) {
                strain::Outcome::Found(c) => strain::Outcome::Found(c.ci),
                strain::Outcome::NotFound { why } => strain::Outcome::NotFound { why },
            },
            lateral_strain_response: strain::lateral_strain_response(&stress, &er),
            moving_point: strain::moving_point_thresholds(&stress, &er, &ev, window),
        }
    });
    let shear = (s.test == "direct_shear").then(|| {
        // Compaction positive, as the volumetric strain of a compression test.
        let compaction: Vec<f64> =
            h.column("normal_displacement_m").unwrap_or_default().iter().map(|d| -d).collect();
        ShearThresholds {
            linearity: match strain::moving_point_regression(&stress, &x, window) {
                strain::Outcome::Found(m) => m.departure,
                strain::Outcome::NotFound { why } => strain::Outcome::NotFound { why },
            },
            normal_reversal: strain::volumetric_reversal(&stress, &compaction),
        }
    });
    let chosen = choose(&x, count.as_ref(), count_error.as_deref(), strain.as_ref(), shear.as_ref());
    Some(Analyses { columns: cols, chosen, count, count_error, strain, shear })
}

/// The reported CI and CD: the count's, else the test's fallback ([`Method`]).
fn choose(
    x: &[f64],
    count: Option<&CountThresholds>,
    count_error: Option<&str>,
    strain: Option<&StrainThresholds>,
    shear: Option<&ShearThresholds>,
) -> Chosen {
    let mut why_not = Vec::new();
    let count_why = |prefix: &str| match (count, count_error) {
        (_, Some(e)) => format!("crack count: {e}"),
        (Some(c), None) => c
            .why_not
            .iter()
            .find(|w| w.starts_with(prefix))
            .map_or_else(|| format!("crack count: no {prefix}"), |w| format!("crack count: {w}")),
        (None, None) => "crack count: not run".into(),
    };
    let mut pick = |prefix: &str,
                    from_count: Option<&count_thresholds::Threshold>,
                    fallback: Option<(Method, &strain::Outcome<Threshold>)>| {
        if let Some(t) = from_count {
            return Some(Pick {
                abscissa: t.abscissa,
                stress: t.stress,
                percent_of_peak: t.percent_of_peak,
                method: Method::CrackCount,
                fallback_because: None,
            });
        }
        let because = count_why(prefix);
        match fallback {
            Some((method, strain::Outcome::Found(t))) => Some(Pick {
                abscissa: x.get(t.index).copied().unwrap_or(f64::NAN),
                stress: t.stress,
                percent_of_peak: t.percent_of_peak,
                method,
                fallback_because: Some(because),
            }),
            Some((method, strain::Outcome::NotFound { why })) => {
                why_not.push(format!("{prefix}: {because}; {}: {why}", method.label()));
                None
            }
            None => {
                why_not.push(format!("{prefix}: {because}; no other method for this test"));
                None
            }
        }
    };
    let (ci_fallback, cd_fallback) = match (strain, shear) {
        (Some(s), _) => (
            Some((Method::CrackVolumetricStrain, &s.crack_volumetric)),
            Some((Method::VolumetricStrainReversal, &s.volumetric_reversal)),
        ),
        (None, Some(s)) => (
            Some((Method::ShearStressLinearity, &s.linearity)),
            Some((Method::NormalDisplacementReversal, &s.normal_reversal)),
        ),
        (None, None) => (None, None),
    };
    let ci = pick("CI", count.and_then(|c| c.ci.as_ref()), ci_fallback);
    let mut cd = pick("CD", count.and_then(|c| c.cd.as_ref()), cd_fallback);
    if let (Some(i), Some(d)) = (&ci, &cd)
        && d.stress <= i.stress
    {
        why_not.push(format!(
            "CD: the {} gives {:.1} % of the peak, not above CI ({:.1} %, {})",
            d.method.label(),
            d.percent_of_peak,
            i.percent_of_peak,
            i.method.label()
        ));
        cd = None;
    }
    Chosen { ci, cd, why_not }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn found(stress: f64) -> strain::Outcome<Threshold> {
        strain::Outcome::Found(Threshold { stress, percent_of_peak: stress, index: 0, strain: 0.0 })
    }

    fn not_found(why: &str) -> strain::Outcome<Threshold> {
        strain::Outcome::NotFound { why: why.into() }
    }

    /// A count flat to 40 % of a peak of 100, then growing steadily: a CI and no CD.
    fn one_rise() -> CountThresholds {
        let x: Vec<f64> = (0..=200).map(|i| f64::from(i) / 2.0).collect();
        let count: Vec<f64> = x.iter().map(|&v| 0.1 * v.min(40.0) + 20.0 * (v - 40.0).max(0.0)).collect();
        let o = CountOptions { resamples: 0, ..CountOptions::default() };
        count_thresholds::count_thresholds(&x, &count, &x, &o).unwrap()
    }

    fn shear(
        linearity: strain::Outcome<Threshold>,
        normal_reversal: strain::Outcome<Threshold>,
    ) -> ShearThresholds {
        ShearThresholds { linearity, normal_reversal }
    }

    #[test]
    fn the_count_first_then_the_fallback_with_the_reason() {
        let count = one_rise();
        assert!(count.ci.is_some() && count.cd.is_none());
        let s = shear(found(30.0), found(85.0));
        let c = choose(&[], Some(&count), None, None, Some(&s));
        let (ci, cd) = (c.ci.unwrap(), c.cd.unwrap());
        assert_eq!(ci.method, Method::CrackCount);
        assert!((ci.percent_of_peak - 40.0).abs() < 1.0 && ci.fallback_because.is_none(), "{ci:?}");
        assert_eq!(cd.method, Method::NormalDisplacementReversal);
        assert_eq!(cd.stress, 85.0);
        assert!(cd.fallback_because.as_deref().is_some_and(|w| w.starts_with("crack count: CD:")), "{cd:?}");
        assert!(c.why_not.is_empty());
    }

    #[test]
    fn no_threshold_names_every_method_tried() {
        let s = shear(not_found("stays linear"), not_found("dilates from the start"));
        let c = choose(&[], None, Some("too few points"), None, Some(&s));
        assert!(c.ci.is_none() && c.cd.is_none());
        assert_eq!(c.why_not.len(), 2);
        assert!(
            c.why_not[0].contains("too few points") && c.why_not[0].contains("stays linear"),
            "{:?}",
            c.why_not
        );
        assert!(c.why_not[1].contains("dilates from the start"), "{:?}", c.why_not);
        // A test without a fallback says so.
        let c = choose(&[], None, Some("too few points"), None, None);
        assert!(c.why_not.iter().all(|w| w.ends_with("no other method for this test")), "{:?}", c.why_not);
    }

    #[test]
    fn a_fallback_cd_below_ci_is_refused() {
        let count = one_rise();
        let s = shear(found(30.0), found(35.0));
        let c = choose(&[], Some(&count), None, None, Some(&s));
        assert!(c.ci.is_some() && c.cd.is_none());
        assert!(
            c.why_not[0].starts_with("CD: the normal displacement reversal gives 35.0 %"),
            "{:?}",
            c.why_not
        );
    }
}
