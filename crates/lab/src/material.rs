//! A material description: what genesis needs to build a bonded specimen. All values are SI;
//! the command line reads them from TOML with units.

use crate::bonding::{FlatJointSpec, ParallelBondSpec};
use crate::check::check;
use rockdem_engine::{EngineError, LinearProps};

/// How grain radii are distributed within `[radius_min, radius_max]`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum SizeDistribution {
    /// Uniform in radius.
    Uniform,
    /// Normal with mean at mid-range and this standard deviation (m), truncated to the range
    /// (redrawn while outside).
    Normal {
        /// Standard deviation (m).
        sd: f64,
    },
}

/// Whether the stated density is that of the grains or of the packed material.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum DensityKind {
    /// Density of the grain material itself.
    Grain,
    /// Bulk density of the material; the grain density becomes ρ_bulk·V_vessel/ΣV_grain at
    /// the end of packing (fistPkg `_mpSetGrainDensity`).
    Bulk,
}

/// The grains.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Grains {
    /// Smallest radius (m).
    pub radius_min: f64,
    /// Largest radius (m).
    pub radius_max: f64,
    /// Distribution within the range.
    pub distribution: SizeDistribution,
    /// Density (kg/m³).
    pub density: f64,
    /// What `density` means.
    pub density_kind: DensityKind,
}

impl Grains {
    /// Mean grain diameter of the distribution, D_avg (m): the mid-range for both
    /// distributions, which are symmetric about it.
    pub fn mean_diameter(&self) -> f64 {
        self.radius_min + self.radius_max
    }
}

/// The grain-scaling packing procedure (brief §3.1–3.2).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Packing {
    /// Cloud porosity n_c = 1 − ΣV_grain/V_vessel of the initial cloud, overlaps ignored
    /// (fistPkg `mp_nc`; 0.08 for 2D grain scaling). The packed porosity is set by the
    /// material pressure and reported, not chosen.
    pub cloud_porosity: f64,
    /// Material pressure P_m the grains are scaled to (Pa).
    pub pressure: f64,
    /// Relative tolerance on P_m (fistPkg 1e-2).
    pub pressure_tolerance: f64,
    /// Mean unbalanced-force ratio that counts as equilibrium (fistPkg 8e-3).
    pub ratio_limit: f64,
    /// Step cap of each equilibrium phase (fistPkg 2e6).
    pub max_steps: u64,
    /// Calming ends when the largest overlap/(2R) is at most this (fistPkg 0.25).
    pub calm_overlap: f64,
    /// Effective modulus of the frictionless vessel walls (Pa).
    pub wall_emod: f64,
    /// Friction coefficient of grain contacts while the grains are scaled (fistPkg: 0). The
    /// lever on the packed porosity: frictionless grains settle into the densest random
    /// packing whatever the cloud porosity and the pressure (2D: n ≈ 0.16), frictional ones
    /// jam looser (measured on the synthetic rock: n = 0.163, 0.177, 0.197 at 0, 0.1, 0.3),
    /// as in the porosity control of frictional compaction (Schöpfer et al. 2009).
    pub friction: f64,
}

/// The bonded law installed on close grain pairs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Bonding {
    /// Flat joints (Potyondy 2012), bonded, gapped or slit.
    FlatJoint(FlatJointSpec),
    /// Parallel bonds beside the linear contact (Potyondy & Cundall 2004).
    ParallelBond(ParallelBondSpec),
}

/// A complete material.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// A name for reports.
    pub name: String,
    /// The grains.
    pub grains: Grains,
    /// How they are packed.
    pub packing: Packing,
    /// The bonded law.
    pub bonding: Bonding,
    /// Linear law of grain pairs without a bond (Pa, −, −), also used while packing with
    /// zero friction.
    pub linear: LinearProps,
    /// Linear law of grain–platen (wall) contacts in the tests.
    pub wall: LinearProps,
    /// Local damping coefficient α (fistPkg 0.7).
    pub local_damping: f64,
    /// Out-of-plane thickness t (m; 1 m as PFC2D).
    pub thickness: f64,
}

impl Material {
    /// Checks every value, naming the first bad one.
    pub fn validate(&self) -> Result<(), EngineError> {
        let g = &self.grains;
        check("radius_min", g.radius_min, g.radius_min > 0.0 && g.radius_min.is_finite(), "a radius > 0")?;
        check(
            "radius_max",
            g.radius_max,
            g.radius_max >= g.radius_min && g.radius_max.is_finite(),
            "a radius >= radius_min",
        )?;
        if let SizeDistribution::Normal { sd } = g.distribution {
            check("radius_sd", sd, sd >= 0.0 && sd.is_finite(), "a standard deviation >= 0")?;
        }
        check("density", g.density, g.density > 0.0 && g.density.is_finite(), "a density > 0")?;
        let p = &self.packing;
        check(
            "cloud_porosity",
            p.cloud_porosity,
            (0.0..0.9).contains(&p.cloud_porosity),
            "a porosity in [0, 0.9)",
        )?;
        check("pressure", p.pressure, p.pressure > 0.0 && p.pressure.is_finite(), "a pressure > 0")?;
        let tol = p.pressure_tolerance;
        check("pressure_tolerance", tol, tol > 0.0 && tol < 1.0, "a relative tolerance in (0, 1)")?;
        check("ratio_limit", p.ratio_limit, p.ratio_limit > 0.0 && p.ratio_limit < 1.0, "a ratio in (0, 1)")?;
        check("max_steps", p.max_steps as f64, p.max_steps > 0, "a step count > 0")?;
        check(
            "calm_overlap",
            p.calm_overlap,
            p.calm_overlap > 0.0 && p.calm_overlap < 1.0,
            "an overlap ratio in (0, 1)",
        )?;
        check(
            "packing_friction",
            p.friction,
            p.friction >= 0.0 && p.friction.is_finite(),
            "a friction coefficient >= 0",
        )?;
        check("wall_emod", p.wall_emod, p.wall_emod > 0.0 && p.wall_emod.is_finite(), "a modulus > 0")?;
        for (name, l) in [("linear", &self.linear), ("wall", &self.wall)] {
            check(name, l.emod, l.emod > 0.0 && l.emod.is_finite(), "an effective modulus > 0")?;
            check(name, l.kratio, l.kratio > 0.0 && l.kratio.is_finite(), "a stiffness ratio > 0")?;
            check(
                name,
                l.friction,
                l.friction >= 0.0 && l.friction.is_finite(),
                "a friction coefficient >= 0",
            )?;
        }
        let a = self.local_damping;
        check("local_damping", a, (0.0..1.0).contains(&a), "a damping coefficient in [0, 1)")?;
        check(
            "thickness",
            self.thickness,
            self.thickness > 0.0 && self.thickness.is_finite(),
            "a thickness > 0",
        )?;
        match &self.bonding {
            Bonding::FlatJoint(fj) => fj.validate(),
            Bonding::ParallelBond(pb) => pb.validate(),
        }
    }
}
