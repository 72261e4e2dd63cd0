//! The flat-joint contact law (Potyondy 2012, 2015; PFC `flatjoint`) in 2D.
//!
//! A straight interface of half-length `R`, centred on the contact point and lying along
//! t̂, split into `N` equal elements. Each element is bonded (linear elastic in tension and
//! compression until its strength is exceeded) or unbonded (elastic in compression only,
//! Coulomb friction). Stresses vary linearly along each element and are integrated exactly,
//! so every element carries a force *and* a moment: a fully bonded joint is exactly as stiff
//! in bending as a parallel bond of radius `R`, and a fully unbonded one still resists
//! rotation through the compressed end of the interface.
//!
//! Signs (see the project brief, `flat-joint-method.md` §1.4): normal force and stress are
//! tension positive; the shear force is the force on piece 2 along t̂ = ẑ × n̂; the moment
//! is the moment on piece 2 about the contact point (+ẑ). The engine applies
//! `F2 = −fn_tension·n̂ + fs·t̂` and the couple `moment` to piece 2, the opposite to piece 1.
//!
//! This module is a pure kernel: it knows nothing of discs or walls, only of the increments
//! of relative displacement the engine hands it each step.

use crate::error::EngineError;

/// Largest number of elements per interface. Elements live in a fixed inline array so that
/// the per-step update never allocates; PFC2D materials use 1–4 elements.
pub const MAX_ELEMENTS: usize = 8;

/// What happens to an element's shear force when it breaks in shear.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ShearBreak {
    /// The shear force drops to zero and then rebuilds frictionally (PFC 7 `fj_resmode = 0`,
    /// and PFC 6's only behaviour). The default.
    #[default]
    DropToZero,
    /// The element keeps a residual Mohr–Coulomb strength (PFC 7 `fj_resmode = 1`): from the
    /// break on, while the element is in compression its shear force is capped at
    /// `(c_r − σ tanφ)·A_e` (σ = F^(e)/A_e ≤ 0, tension positive, φ the bond's friction
    /// angle) *instead of* `μ|F^(e)|`; once it opens it carries no shear. PFC's exact form is
    /// not published; this one is the brief's (§1.4.6).
    Residual {
        /// Residual cohesion c_r (Pa), ≥ 0.
        cohesion: f64,
    },
}

/// Material properties of a flat joint. Geometry and stiffness are derived from them at
/// installation and then frozen; strengths can be changed later with
/// [`FlatJoint::set_strengths`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlatJointProps {
    /// Number of elements N along the interface, in `1..=MAX_ELEMENTS` (PFC `fj_nr`).
    pub elements: usize,
    /// Radius multiplier λ > 0: `R = λ·min(R1, R2)` (PFC `fj_rmul`).
    pub radius_multiplier: f64,
    /// Effective modulus E* (Pa), > 0: `k_n = E*/L` (PFC `fj_emod`).
    pub emod: f64,
    /// Stiffness ratio κ* = k_n/k_s, > 0 (PFC `fj_kratio`).
    pub kratio: f64,
    /// Tensile strength σ_c (Pa), ≥ 0, may be +∞ (PFC `fj_ten`).
    pub tensile_strength: f64,
    /// Cohesion c (Pa), ≥ 0, may be +∞ (PFC `fj_coh`).
    pub cohesion: f64,
    /// Local friction angle φ (rad) of the bonded shear strength, in [0, π/2) (PFC `fj_fa`,
    /// which PFC gives in degrees).
    pub friction_angle: f64,
    /// Friction coefficient μ ≥ 0 of unbonded elements (PFC `fj_fric`).
    pub friction: f64,
    /// Shear-force rule after a shear break.
    pub shear_break: ShearBreak,
    /// Compressive stress σ_k (Pa, > 0, +∞ = off) above which a bonded element's shear
    /// strength rises no more: `τ_s = c + tanφ·min(−σ, σ_k)`. Not in PFC: an opt-in
    /// extension (see [`FlatJointProps::shear_strength`]).
    pub strength_cap: f64,
}

use crate::error::check;

/// Shortest length and bar length `(r, L)` of the deformability method: `(min(R1,R2), R1+R2)`
/// for two discs, `(R1, R1)` for a disc on a wall (`r2 = None`).
pub(crate) fn bar_geometry(r1: f64, r2: Option<f64>) -> (f64, f64) {
    match r2 {
        Some(r2) => (r1.min(r2), r1 + r2),
        None => (r1, r1),
    }
}

impl FlatJointProps {
    /// Checks every field's range; the error names the field, its value and the valid range.
    pub fn validate(&self) -> Result<(), EngineError> {
        let n = self.elements;
        check("elements", n as f64, (1..=MAX_ELEMENTS).contains(&n), "an element count in 1..=8")?;
        super::check_deformability(self.radius_multiplier, self.emod, self.kratio)?;
        self.validate_strengths()
    }

    /// Checks the strength and friction fields only (the ones that may change after
    /// installation).
    fn validate_strengths(&self) -> Result<(), EngineError> {
        super::check_strength(self.tensile_strength, self.cohesion, self.friction_angle)?;
        let mu = self.friction;
        check("friction", mu, mu >= 0.0 && mu.is_finite(), "a friction coefficient >= 0")?;
        let cap = self.strength_cap;
        check("strength_cap", cap, cap > 0.0, "a compressive stress > 0 (infinite: no cap)")?;
        if let ShearBreak::Residual { cohesion } = self.shear_break {
            check("shear_break.cohesion", cohesion, cohesion >= 0.0, "a stress >= 0 (may be infinite)")?;
        }
        Ok(())
    }

    /// Shear strength of a bonded element at centroid normal stress `sigma` (tension
    /// positive): Mohr–Coulomb `c − σ·tanφ` (Potyondy 2012), flat above the compressive stress
    /// σ_k. The cap is the simplest envelope that bends: a porous cemented rock stops gaining
    /// shear strength with pressure once its cement and pores collapse, as the cap models of
    /// porous geomaterials express (DiMaggio & Sandler 1971, J. Eng. Mech. Div. 97:935), which
    /// rigid discs cannot do by themselves. With σ_k = +∞ it is the faithful law, bit for bit.
    pub fn shear_strength(&self, sigma: f64) -> f64 {
        capped_strength(self.cohesion, self.friction_angle.tan(), self.strength_cap, sigma)
    }

    /// Interface half-length `R = λ·min(R1, R2)` (disc–wall, `r2 = None`: `λ·R1`) (m).
    pub fn radius(&self, r1: f64, r2: Option<f64>) -> f64 {
        self.radius_multiplier * bar_geometry(r1, r2).0
    }

    /// Stiffnesses `(k_n, k_s)` as stress per displacement (Pa/m): `k_n = E*/L` with
    /// `L = R1 + R2` (disc–wall: `R1`), `k_s = k_n/κ*` (deformability method, brief §1.4.2).
    pub fn stiffness(&self, r1: f64, r2: Option<f64>) -> (f64, f64) {
        let kn = self.emod / bar_geometry(r1, r2).1;
        (kn, kn / self.kratio)
    }
}

/// `c + tanφ·min(−σ, σ_k)`: equals `c − σ·tanφ` exactly when σ_k = +∞ (negation and a
/// product's sign commute in IEEE arithmetic), so the uncapped law is unchanged.
#[inline(always)]
fn capped_strength(cohesion: f64, tan_phi: f64, cap: f64, sigma: f64) -> f64 {
    cohesion + (-sigma).min(cap) * tan_phi
}

/// The bonded elements' strength check of one update: `σ > σ_c or |S|/A_e > τ_s(σ)` with
/// `σ = F/A_e`, decided exactly as written but without its two divisions in nearly every case.
///
/// In force units the check reads `F > σ_c·A_e` or `|S| > c·A_e + tanφ·min(−F, σ_k·A_e)`.
/// Those products round differently from the divisions, by a few units in the last place of
/// the terms' magnitude `c·A_e + tanφ·|F|`, so an element is passed as intact without
/// dividing only when it clears both limits by far more than that (2⁻⁴⁸ of the magnitude,
/// 32 units); otherwise the written check decides. Which elements break, and so every result,
/// is bit for bit the same as with the divisions alone.
#[derive(Clone, Copy)]
struct StrengthCheck {
    ae: f64,
    sigma_c: f64,
    cohesion: f64,
    tan_phi: f64,
    cap: f64,
    /// σ_c·A_e·(1 − 2⁻⁵⁰): below it `F/A_e ≤ σ_c` however the quotient rounds.
    tension: f64,
    cohesion_ae: f64,
    cap_ae: f64,
}

impl StrengthCheck {
    const MARGIN: f64 = 1.0 / (1u64 << 48) as f64;

    #[inline(always)]
    fn new(ae: f64, sigma_c: f64, cohesion: f64, tan_phi: f64, cap: f64) -> Self {
        let tension = sigma_c * ae * (1.0 - 1.0 / (1u64 << 50) as f64);
        StrengthCheck {
            ae,
            sigma_c,
            cohesion,
            tan_phi,
            cap,
            tension,
            cohesion_ae: cohesion * ae,
            cap_ae: cap * ae,
        }
    }

    /// The stresses `(σ, τ)` of an element with normal force `f` and shear force `shear`.
    #[inline(always)]
    fn stresses(&self, f: f64, shear: f64) -> (f64, f64) {
        (f / self.ae, shear.abs() / self.ae)
    }

    /// Whether a bonded element with normal force `f` and shear force `shear` breaks.
    #[inline(always)]
    fn breaks(&self, f: f64, shear: f64) -> bool {
        let limit = self.cohesion_ae + (-f).min(self.cap_ae) * self.tan_phi;
        let slack = Self::MARGIN * (self.cohesion_ae + f.abs() * self.tan_phi);
        // NaN and infinite limits fail this screen and go to the written check.
        if f <= self.tension && shear.abs() <= limit - slack {
            return false;
        }
        let (sigma, tau) = self.stresses(f, shear);
        sigma > self.sigma_c || tau > capped_strength(self.cohesion, self.tan_phi, self.cap, sigma)
    }
}

/// Bond state of one element.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum ElementState {
    /// Bonded, intact (PFC `fj_state` 3).
    Bonded,
    /// Never bonded: installed slit or gapped (PFC `fj_state` 0).
    Unbonded,
    /// Bond broken in tension (PFC `fj_state` 1).
    BrokenTension,
    /// Bond broken in shear (PFC `fj_state` 2).
    BrokenShear,
}

impl ElementState {
    /// PFC's `fj_state` code: 3 bonded, 0 never bonded, 1 broken in tension, 2 in shear.
    pub fn pfc_code(self) -> u8 {
        match self {
            ElementState::Bonded => 3,
            ElementState::Unbonded => 0,
            ElementState::BrokenTension => 1,
            ElementState::BrokenShear => 2,
        }
    }

    /// True for an intact bond.
    pub fn is_bonded(self) -> bool {
        self == ElementState::Bonded
    }
}

/// How a bond broke. Shared by the flat joint and the parallel bond.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum BreakMode {
    /// Normal stress above the tensile strength.
    Tension,
    /// Shear stress above the Mohr–Coulomb shear strength.
    Shear,
}

impl BreakMode {
    /// PFC's `bond_break` callback code: 1 tension, 2 shear.
    pub fn pfc_code(self) -> u8 {
        match self {
            BreakMode::Tension => 1,
            BreakMode::Shear => 2,
        }
    }
}

/// One element that broke during an update: one crack.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementBreak {
    /// Element index, 0-based from the `ξ = −R` end (PFC numbers from 1).
    pub element: usize,
    /// Failure mode.
    pub mode: BreakMode,
    /// Centroid offset ξ_e along t̂ from the contact point (m): the crack sits at
    /// `x_c + ξ_e·t̂`.
    pub offset: f64,
    /// Element length L_e (m): the crack size.
    pub length: f64,
    /// Centroid normal stress at failure, tension positive (Pa).
    pub sigma: f64,
    /// Centroid shear stress magnitude at failure (Pa).
    pub tau: f64,
    /// Strain energy of the element just before the break minus just after (J).
    pub energy: f64,
}

/// One element as the accessors report it. Only the bond state, the shear force and the slip
/// flag are stored history; the normal force and the own moment are pure functions of the
/// joint's gap and rotation and of the state, so [`FlatJoint::elements`] evaluates them on
/// demand (exactly as the update does) instead of keeping them in the joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Element {
    /// Bond state.
    pub state: ElementState,
    /// Normal force F^(e) = t∫σ dξ, tension positive (N).
    pub force: f64,
    /// Own moment M^(e) = t∫σ(ξ − ξ_e) dξ about the element centroid, on piece 2 (N·m).
    pub moment: f64,
    /// Shear force S^(e) on piece 2 along t̂ (N).
    pub shear: f64,
    /// Whether the element slid (frictional cap reached) in the last update.
    pub slip: bool,
}

impl Element {
    const EMPTY: Element =
        Element { state: ElementState::Unbonded, force: 0.0, moment: 0.0, shear: 0.0, slip: false };
}

/// The N elements of a joint, from the `ξ = −R` end, as returned by [`FlatJoint::elements`]:
/// a small inline buffer that derefs to `[Element]` and iterates like one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elements {
    items: [Element; MAX_ELEMENTS],
    n: usize,
}

impl std::ops::Deref for Elements {
    type Target = [Element];

    fn deref(&self) -> &[Element] {
        &self.items[..self.n]
    }
}

impl IntoIterator for Elements {
    type Item = Element;
    type IntoIter = std::iter::Take<std::array::IntoIter<Element, MAX_ELEMENTS>>;

    fn into_iter(self) -> Self::IntoIter {
        self.items.into_iter().take(self.n)
    }
}

impl<'a> IntoIterator for &'a Elements {
    type Item = &'a Element;
    type IntoIter = std::slice::Iter<'a, Element>;

    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// Totals of a flat joint after an update, as [`FlatJoint::update`] returns them (the same
/// values as [`FlatJoint::fn_tension`], [`FlatJoint::fs`] and [`FlatJoint::moment`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointForce {
    /// Normal force ΣF^(e), tension positive (N).
    pub fn_tension: f64,
    /// Shear force ΣS^(e) on piece 2 along t̂ (N).
    pub fs: f64,
    /// Moment on piece 2 about the contact point, Σ(F^(e)ξ_e + M^(e)) (N·m, +ẑ).
    pub moment: f64,
}

/// Integrals of a linear stress `σ = k_n (g_m − θ v)` over `v ∈ [−w, w]` around the point
/// `c` (offset from the element centroid), `g_m` the gap at `c`: returns `(F, M, U)`, the
/// force `t∫σ`, the moment about the centroid `t∫σ(c + v)` and the strain energy
/// `t∫½k_n g²`. `knt = k_n·t`. Centred form, so a tiny closed part gives a tiny result
/// without cancellation.
#[inline(always)]
fn integrate(knt: f64, gm: f64, theta: f64, c: f64, w: f64) -> (f64, f64, f64) {
    let len = 2.0 * w;
    let th_w2_3 = theta * w * w / 3.0;
    let f = knt * len * gm;
    let m = knt * len * (gm * c - th_w2_3);
    let u = 0.5 * knt * len * (gm * gm + theta * th_w2_3);
    (f, m, u)
}

/// Normal force, own moment and strain energy of an unbonded element with centroid gap `ge`
/// and half-length `h`: the stress `k_n·min(0, g)` acts on the closed part only, where
/// `g(u) = ge − θu < 0` (`u` from the centroid). For θ > 0 that is `u > ge/θ`, for θ < 0
/// `u < ge/θ`, clipped to the element (brief §1.4.5).
#[inline(always)]
fn unbonded(knt: f64, ge: f64, theta: f64, h: f64) -> (f64, f64, f64) {
    let (p, q) = if theta > 0.0 {
        ((ge / theta).clamp(-h, h), h)
    } else if theta < 0.0 {
        (-h, (ge / theta).clamp(-h, h))
    } else if ge < 0.0 {
        (-h, h)
    } else {
        return (0.0, 0.0, 0.0);
    };
    if q <= p {
        return (0.0, 0.0, 0.0);
    }
    let c = 0.5 * (p + q);
    let gm = ge - theta * c;
    if gm >= 0.0 {
        // Only reachable through rounding at a sliver of closure.
        return (0.0, 0.0, 0.0);
    }
    integrate(knt, gm, theta, c, 0.5 * (q - p))
}

/// Per-contact state of a flat joint.
///
/// Laid out for the per-step update, which runs through tens of thousands of boxed joints
/// every step: the fields it reads and writes come first (`repr(C)` keeps the order), as the
/// per-joint constants it uses (k_n·t, k_s·A_e, A_e, L_e) rather than the raw properties,
/// and the element history is stored compactly (state bytes, a slip bit mask, the shear
/// forces) with nothing the update recomputes: the element forces and moments and the totals
/// are evaluated on demand by the accessors. With N ≤ 2 an update that breaks nothing and
/// slides nothing touches only the first 136 bytes (of 232).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[repr(C)]
pub struct FlatJoint {
    /// Surface gap g_s (m).
    gap: f64,
    /// Relative bend rotation θ_b (rad).
    rotation: f64,
    /// Accumulated shear displacement δ_s (m).
    shear_disp: f64,
    /// k_n·t (Pa): normal stiffness times thickness.
    knt: f64,
    /// k_s·A_e (N/m): shear stiffness of one element.
    ks_ae: f64,
    /// Element area A_e = L_e·t (m²).
    ae: f64,
    /// Element length L_e = 2R/N (m).
    le: f64,
    /// Interface half-length R (m).
    radius: f64,
    tensile_strength: f64,
    cohesion: f64,
    /// tan φ, cached: φ only enters through it.
    tan_phi: f64,
    /// Compressive stress σ_k above which the bonded shear strength stops rising (Pa).
    cap: f64,
    friction: f64,
    /// Number of elements N.
    n: u8,
    /// Number of bonded elements.
    bonded: u8,
    /// Whether a shear break keeps a residual strength ([`ShearBreak::Residual`]).
    residual: bool,
    /// Bit `e` set when element `e` slid in the last update.
    slip: u8,
    /// Element bond states (the first `n` are used).
    state: [ElementState; MAX_ELEMENTS],
    /// Element shear forces S^(e) on piece 2 along t̂ (N) (the first `n` are used).
    shear: [f64; MAX_ELEMENTS],
    // Cold: read on breaks, by residual-strength elements or by the accessors only.
    /// Residual cohesion times element area, c_r·A_e (N); 0 unless `residual`.
    residual_ca: f64,
    slip_work: f64,
    /// Initial surface gap g₀ (m).
    gap0: f64,
    /// Normal stiffness k_n (Pa/m).
    kn: f64,
    /// Shear stiffness k_s (Pa/m).
    ks: f64,
    /// Out-of-plane thickness t (m).
    thickness: f64,
}

/// The prefix of a [`FlatJoint`] that the fully bonded update of up to four elements
/// touches.
pub(crate) const HOT_BYTES: usize = std::mem::offset_of!(FlatJoint, shear) + 4 * size_of::<f64>();

impl FlatJoint {
    /// Installs a flat joint between a disc of radius `r1` and a disc of radius `r2` (or a
    /// wall, `r2 = None`) for thickness `thickness`, with the notional surfaces `gap0` apart
    /// whatever the actual overlap, so the new joint is force-free (brief §1.4.4). All
    /// elements are bonded if `bonded` (then `gap0` must be 0: bonded elements have zero
    /// reference gap), otherwise unbonded: slit (`gap0 = 0`) or gapped (`gap0 > 0`).
    ///
    /// # Panics
    ///
    /// If `props` is invalid (see [`FlatJointProps::validate`]), a radius or the thickness
    /// is not positive, `gap0` is negative, or `bonded` with `gap0 ≠ 0`. Installation is
    /// rare, so it checks; validate the properties once beforehand for a clean error.
    pub fn install(
        props: &FlatJointProps,
        r1: f64,
        r2: Option<f64>,
        thickness: f64,
        gap0: f64,
        bonded: bool,
    ) -> FlatJoint {
        if let Err(e) = props.validate() {
            panic!("FlatJoint::install: {e}");
        }
        assert!(r1 > 0.0 && r2.is_none_or(|r| r > 0.0), "FlatJoint::install: radii must be > 0");
        assert!(thickness > 0.0, "FlatJoint::install: thickness must be > 0, got {thickness}");
        assert!(gap0 >= 0.0 && gap0.is_finite(), "FlatJoint::install: gap0 must be >= 0, got {gap0}");
        assert!(!bonded || gap0 == 0.0, "FlatJoint::install: a bonded joint needs gap0 = 0, got {gap0}");
        let (kn, ks) = props.stiffness(r1, r2);
        let radius = props.radius(r1, r2);
        let n = props.elements;
        let mut state = [ElementState::Unbonded; MAX_ELEMENTS];
        if bonded {
            state[..n].fill(ElementState::Bonded);
        }
        let le = 2.0 * radius / n as f64;
        let ae = le * thickness;
        let mut fj = FlatJoint {
            gap: gap0,
            rotation: 0.0,
            shear_disp: 0.0,
            knt: kn * thickness,
            ks_ae: ks * ae,
            ae,
            le,
            radius,
            tensile_strength: 0.0,
            cohesion: 0.0,
            tan_phi: 0.0,
            cap: f64::INFINITY,
            friction: 0.0,
            n: n as u8,
            bonded: if bonded { n as u8 } else { 0 },
            residual: false,
            slip: 0,
            state,
            shear: [0.0; MAX_ELEMENTS],
            residual_ca: 0.0,
            slip_work: 0.0,
            gap0,
            kn,
            ks,
            thickness,
        };
        fj.store_strengths(props);
        fj
    }

    /// Replaces the strength and friction properties (σ_c, c, φ, μ, shear-break rule) with
    /// those of `props`; geometry and stiffness stay frozen. Takes effect at the next update.
    pub fn set_strengths(&mut self, props: &FlatJointProps) -> Result<(), EngineError> {
        props.validate_strengths()?;
        self.store_strengths(props);
        Ok(())
    }

    fn store_strengths(&mut self, props: &FlatJointProps) {
        self.tensile_strength = props.tensile_strength;
        self.cohesion = props.cohesion;
        self.tan_phi = props.friction_angle.tan();
        self.cap = props.strength_cap;
        self.friction = props.friction;
        (self.residual, self.residual_ca) = match props.shear_break {
            ShearBreak::DropToZero => (false, 0.0),
            ShearBreak::Residual { cohesion } => (true, cohesion * self.ae),
        };
    }

    /// Advances the joint by one step of relative motion: `d_gap` = Δδ_n (opening positive),
    /// `d_shear` = Δδ_s (piece 2 relative to piece 1 along t̂), `d_rot` = Δθ_b = (ω2 − ω1)Δt.
    /// Updates every element (elastic step, then strength, then friction), pushes one
    /// [`ElementBreak`] per element that broke, in element order, and returns the new totals
    /// (the force and moment the engine applies).
    #[inline]
    pub fn update(
        &mut self,
        d_gap: f64,
        d_shear: f64,
        d_rot: f64,
        breaks: &mut Vec<ElementBreak>,
    ) -> JointForce {
        match self.advance(d_gap, d_shear, d_rot) {
            Ok(total) => total,
            Err(done) => self.update_elements(d_shear, done, breaks),
        }
    }

    /// Moves the joint by one step and, while it is fully bonded and no element breaks,
    /// gives its totals; otherwise how many elements [`Self::update_elements`] finds done.
    /// Apart from `update` so that the step loop keeps the common case in registers
    /// instead of sharing a stack slot with the general update's returned totals.
    #[inline(always)]
    pub(crate) fn advance(&mut self, d_gap: f64, d_shear: f64, d_rot: f64) -> Result<JointForce, usize> {
        self.gap += d_gap;
        self.rotation += d_rot;
        self.shear_disp += d_shear;
        if self.bonded != self.n {
            return Err(0);
        }
        // PFC2D materials use 1 to 4 elements: a fixed count lets the compiler unroll.
        match self.n {
            1 => self.update_bonded::<1>(d_shear),
            2 => self.update_bonded::<2>(d_shear),
            3 => self.update_bonded::<3>(d_shear),
            4 => self.update_bonded::<4>(d_shear),
            _ => self.update_bonded::<0>(d_shear),
        }
    }

    /// The update of a fully bonded joint when no element breaks, the common case: no
    /// friction, no state changes. Gives up at the first element that would break and
    /// returns how many elements it has already advanced (their shear force is stored).
    /// `N` is the element count, or 0 for the joint's own.
    #[inline(always)]
    fn update_bonded<const N: usize>(&mut self, d_shear: f64) -> Result<JointForce, usize> {
        let (gs, theta) = (self.gap, self.rotation);
        let (knt, ks_ae, le, radius) = (self.knt, self.ks_ae, self.le, self.radius);
        let h = 0.5 * le;
        let d_s = ks_ae * d_shear;
        let strength = self.strength_check();
        let (mut fn_sum, mut fs_sum, mut m_sum) = (0.0, 0.0, 0.0);
        let n = if N == 0 { (self.n as usize).min(MAX_ELEMENTS) } else { N };
        for i in 0..n {
            let xi = -radius + (i as f64 + 0.5) * le;
            let ge = gs - theta * xi;
            let shear = self.shear[i] - d_s;
            let (f, m, _) = integrate(knt, ge, theta, 0.0, h);
            if strength.breaks(f, shear) {
                return Err(i);
            }
            self.shear[i] = shear;
            fn_sum += f;
            fs_sum += shear;
            m_sum += f * xi + m;
        }
        self.slip = 0;
        Ok(JointForce { fn_tension: fn_sum, fs: fs_sum, moment: m_sum })
    }

    fn strength_check(&self) -> StrengthCheck {
        StrengthCheck::new(self.ae, self.tensile_strength, self.cohesion, self.tan_phi, self.cap)
    }

    /// The general update: elements `..done` already carry this step's elastic shear force.
    #[inline(never)]
    pub(crate) fn update_elements(
        &mut self,
        d_shear: f64,
        done: usize,
        breaks: &mut Vec<ElementBreak>,
    ) -> JointForce {
        let (gs, theta) = (self.gap, self.rotation);
        let (knt, ks_ae, le, radius) = (self.knt, self.ks_ae, self.le, self.radius);
        let h = 0.5 * le;
        let d_s = ks_ae * d_shear;
        let (tan_phi, mu) = (self.tan_phi, self.friction);
        let strength = self.strength_check();
        let (mut fn_sum, mut fs_sum, mut m_sum) = (0.0, 0.0, 0.0);
        let mut slip_work = 0.0;
        let mut slip_mask = 0u8;
        let n = (self.n as usize).min(MAX_ELEMENTS);
        for i in 0..n {
            let xi = -radius + (i as f64 + 0.5) * le;
            let ge = gs - theta * xi;
            let mut shear = if i < done { self.shear[i] } else { self.shear[i] - d_s };
            let state = self.state[i];
            let (f, m) = if state == ElementState::Bonded {
                let (f, m, _) = integrate(knt, ge, theta, 0.0, h);
                if strength.breaks(f, shear) {
                    let (sigma, tau) = strength.stresses(f, shear);
                    let (f, m, s) = self.break_element(i, xi, ge, shear, sigma, tau, breaks);
                    shear = s;
                    (f, m)
                } else {
                    (f, m)
                }
            } else {
                let (f, m, _) = unbonded(knt, ge, theta, h);
                if f < 0.0 {
                    let limit = if self.residual && state == ElementState::BrokenShear {
                        (self.residual_ca - f * tan_phi).max(0.0)
                    } else {
                        -mu * f
                    };
                    if shear.abs() > limit {
                        // The spring gives back (|S| − limit)/(k_s A_e) of travel as sliding.
                        slip_work += limit * (shear.abs() - limit) / ks_ae;
                        shear = limit.copysign(shear);
                        slip_mask |= 1 << i;
                    }
                } else {
                    shear = 0.0;
                }
                (f, m)
            };
            self.shear[i] = shear;
            fn_sum += f;
            fs_sum += shear;
            m_sum += f * xi + m;
        }
        self.slip = slip_mask;
        if slip_work != 0.0 {
            self.slip_work += slip_work;
        }
        JointForce { fn_tension: fn_sum, fs: fs_sum, moment: m_sum }
    }

    /// Breaks bonded element `i` (centroid `xi`, centroid gap `ge`, trial shear `shear`,
    /// centroid stresses `sigma`, `tau` that exceed a strength): sets its state, records the
    /// break and returns its unbonded `(F, M)` and its shear force after the break.
    #[cold]
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn break_element(
        &mut self,
        i: usize,
        xi: f64,
        ge: f64,
        shear: f64,
        sigma: f64,
        tau: f64,
        breaks: &mut Vec<ElementBreak>,
    ) -> (f64, f64, f64) {
        let (knt, ks_ae, theta, h) = (self.knt, self.ks_ae, self.rotation, 0.5 * self.le);
        let mode = if sigma > self.tensile_strength { BreakMode::Tension } else { BreakMode::Shear };
        let (_, _, u) = integrate(knt, ge, theta, 0.0, h);
        let before = u + 0.5 * shear * shear / ks_ae;
        let (f, m, u) = unbonded(knt, ge, theta, h);
        let shear = match mode {
            BreakMode::Shear if self.residual => {
                self.bonded -= 1;
                self.state[i] = ElementState::BrokenShear;
                let limit = if f < 0.0 { (self.residual_ca - f * self.tan_phi).max(0.0) } else { 0.0 };
                shear.clamp(-limit, limit)
            }
            BreakMode::Shear => {
                self.bonded -= 1;
                self.state[i] = ElementState::BrokenShear;
                0.0
            }
            BreakMode::Tension => {
                self.bonded -= 1;
                self.state[i] = ElementState::BrokenTension;
                0.0
            }
        };
        let after = u + 0.5 * shear * shear / ks_ae;
        breaks.push(ElementBreak {
            element: i,
            mode,
            offset: xi,
            length: self.le,
            sigma,
            tau,
            energy: before - after,
        });
        (f, m, shear)
    }

    /// Normal force, own moment and strain energy `(F^(e), M^(e), U_n^(e))` of element `e`
    /// at the current gap and rotation, by the update's own formulas.
    fn element_normal(&self, e: usize) -> (f64, f64, f64) {
        let h = 0.5 * self.le;
        let ge = self.gap - self.rotation * self.element_offset(e);
        if self.state[e].is_bonded() {
            integrate(self.knt, ge, self.rotation, 0.0, h)
        } else {
            unbonded(self.knt, ge, self.rotation, h)
        }
    }

    /// The totals of the last update, evaluated from the stored state.
    pub fn force(&self) -> JointForce {
        let (mut fn_sum, mut fs_sum, mut m_sum) = (0.0, 0.0, 0.0);
        for e in 0..self.n as usize {
            let (f, m, _) = self.element_normal(e);
            fn_sum += f;
            fs_sum += self.shear[e];
            m_sum += f * self.element_offset(e) + m;
        }
        JointForce { fn_tension: fn_sum, fs: fs_sum, moment: m_sum }
    }

    /// Normal force ΣF^(e), tension positive (N).
    pub fn fn_tension(&self) -> f64 {
        self.force().fn_tension
    }

    /// Shear force ΣS^(e) on piece 2 along t̂ (N).
    pub fn fs(&self) -> f64 {
        // Summed from +0 as the update does (`Iterator::sum` starts from −0).
        let mut fs = 0.0;
        for s in &self.shear[..self.n as usize] {
            fs += s;
        }
        fs
    }

    /// Moment on piece 2 about the contact point, Σ(F^(e)ξ_e + M^(e)) (N·m, +ẑ). For a bonded
    /// joint bent by θ_b it is the restoring −k_n·I·θ_b (brief §1.4.7).
    pub fn moment(&self) -> f64 {
        self.force().moment
    }

    /// Stiffnesses for the critical time step `(k_n A, k_s A, k_n I)` (N/m, N/m, N·m/rad)
    /// with `A = 2Rt`, `I = 2R³t/3`: the fully bonded values whatever the damage, which is
    /// conservative and keeps the time step from jumping as bonds break (brief §1.4.9).
    pub fn timestep_stiffness(&self) -> (f64, f64, f64) {
        let a = 2.0 * self.radius * self.thickness;
        let i = a * self.radius * self.radius / 3.0;
        (self.kn * a, self.ks * a, self.kn * i)
    }

    /// True while at least one element is bonded.
    pub fn is_bonded(&self) -> bool {
        self.bonded > 0
    }

    /// Number of bonded elements.
    pub fn bonded_elements(&self) -> usize {
        self.bonded as usize
    }

    /// True while the joint carries load: some element bonded or in compression.
    pub fn is_active(&self) -> bool {
        self.is_bonded() || (0..self.n as usize).any(|e| self.element_normal(e).0 < 0.0)
    }

    /// Elastic energy stored in element `e` (J): `t∫½k_n g² dξ` over its loaded part plus
    /// `S²/(2 k_s A_e)`.
    ///
    /// # Panics
    ///
    /// If `e` is not below [`FlatJoint::element_count`].
    pub fn element_strain_energy(&self, e: usize) -> f64 {
        assert!(e < self.element_count(), "element {e} out of range for {} elements", self.n);
        let shear = self.shear[e];
        self.element_normal(e).2 + 0.5 * shear * shear / (self.ks * self.le * self.thickness)
    }

    /// Elastic energy stored in the joint (J).
    pub fn strain_energy(&self) -> f64 {
        (0..self.element_count()).map(|e| self.element_strain_energy(e)).sum()
    }

    /// Work dissipated by friction on unbonded elements since installation (J).
    pub fn slip_work(&self) -> f64 {
        self.slip_work
    }

    /// True when no element is bonded and the accumulated relative displacement exceeds the
    /// joint diameter 2R: the faces have slid past each other and the contact may be
    /// deleted (brief §1.4.8). The full displacement (normal and shear) is used, as the
    /// brief decides, since PFC's choice is unknown.
    pub fn slid_past(&self) -> bool {
        !self.is_bonded() && self.relative_displacement().length() > 2.0 * self.radius
    }

    /// Accumulated relative displacement since installation in the contact frame:
    /// `(normal, shear) = (g_s − g₀, δ_s)` (m).
    pub fn relative_displacement(&self) -> glam::DVec2 {
        glam::DVec2::new(self.gap - self.gap0, self.shear_disp)
    }

    /// Current surface gap g_s (m), opening positive.
    pub fn gap(&self) -> f64 {
        self.gap
    }

    /// Initial surface gap g₀ (m).
    pub fn gap0(&self) -> f64 {
        self.gap0
    }

    /// Relative bend rotation θ_b (rad).
    pub fn rotation(&self) -> f64 {
        self.rotation
    }

    /// Accumulated shear displacement δ_s (m).
    pub fn shear_displacement(&self) -> f64 {
        self.shear_disp
    }

    /// Interface half-length R (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Out-of-plane thickness t (m).
    pub fn thickness(&self) -> f64 {
        self.thickness
    }

    /// Normal and shear stiffness `(k_n, k_s)` (Pa/m).
    pub fn stiffness(&self) -> (f64, f64) {
        (self.kn, self.ks)
    }

    /// Number of elements N.
    pub fn element_count(&self) -> usize {
        self.n as usize
    }

    /// Element length L_e = 2R/N (m).
    pub fn element_length(&self) -> f64 {
        self.le
    }

    /// Centroid offset ξ_e = −R + (e + ½)L_e of element `e` (0-based) along t̂ (m).
    pub fn element_offset(&self, e: usize) -> f64 {
        -self.radius + (e as f64 + 0.5) * self.le
    }

    /// Element `e` (0-based from the `ξ = −R` end), its force and moment evaluated at the
    /// current gap and rotation.
    ///
    /// # Panics
    ///
    /// If `e` is not below [`FlatJoint::element_count`].
    pub fn element(&self, e: usize) -> Element {
        assert!(e < self.element_count(), "element {e} out of range for {} elements", self.n);
        let (force, moment, _) = self.element_normal(e);
        Element { state: self.state[e], force, moment, shear: self.shear[e], slip: self.slip & (1 << e) != 0 }
    }

    /// The N elements, from the `ξ = −R` end, their forces and moments evaluated at the
    /// current gap and rotation.
    pub fn elements(&self) -> Elements {
        let mut items = [Element::EMPTY; MAX_ELEMENTS];
        for (e, item) in items[..self.element_count()].iter_mut().enumerate() {
            *item = self.element(e);
        }
        Elements { items, n: self.element_count() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// §1.4.12 set-up: R1 = R2 = 6.25 mm, λ = 0.8, N = 4, k_n = 2.32e12, k_s = 1.0087e12 Pa/m.
    const R_BALL: f64 = 6.25e-3;
    const KN: f64 = 2.32e12;
    const KS: f64 = 1.0087e12;

    /// Properties giving stiffnesses `kn`, `ks` for bar length `l`, with huge strengths.
    fn props(n: usize, lambda: f64, kn: f64, ks: f64, l: f64) -> FlatJointProps {
        FlatJointProps {
            elements: n,
            radius_multiplier: lambda,
            emod: kn * l,
            kratio: kn / ks,
            tensile_strength: 1e20,
            cohesion: 1e20,
            friction_angle: 0.0,
            friction: 0.0,
            shear_break: ShearBreak::DropToZero,
            strength_cap: f64::INFINITY,
        }
    }

    fn two_grains(bonded: bool) -> (FlatJointProps, FlatJoint) {
        let p = props(4, 0.8, KN, KS, 2.0 * R_BALL);
        (p, FlatJoint::install(&p, R_BALL, Some(R_BALL), 1.0, 0.0, bonded))
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    fn weaken(fj: &mut FlatJoint, p: &FlatJointProps) {
        let mut w = *p;
        w.tensile_strength = 1e-20;
        w.cohesion = 1e-20;
        fj.set_strengths(&w).unwrap();
    }

    #[test]
    fn geometry_and_stiffness_of_the_two_grain_case() {
        let (_, fj) = two_grains(true);
        assert!(rel(fj.radius(), 5e-3) < 1e-12);
        assert!(rel(fj.element_length(), 2.5e-3) < 1e-12);
        assert!(rel(fj.stiffness().0, KN) < 1e-12);
        assert!(rel(fj.stiffness().1, KS) < 1e-12);
        let offsets: Vec<f64> = (0..4).map(|e| fj.element_offset(e)).collect();
        for (o, want) in offsets.iter().zip([-3.75e-3, -1.25e-3, 1.25e-3, 3.75e-3]) {
            assert!((o - want).abs() < 1e-15);
        }
        let (ka, ksa, ki) = fj.timestep_stiffness();
        assert!(rel(ka, KN * 0.01) < 1e-12);
        assert!(rel(ksa, KS * 0.01) < 1e-12);
        assert!(rel(ki, KN * 2.0 * 1.25e-7 / 3.0) < 1e-12);
        assert_eq!((fj.fn_tension(), fj.fs(), fj.moment()), (0.0, 0.0, 0.0));
        assert_eq!(fj.bonded_elements(), 4);
        // Disc on a wall: L = R1, R = λR1.
        let p = props(2, 0.5, KN, KS, 4e-3);
        let w = FlatJoint::install(&p, 4e-3, None, 1.0, 0.0, true);
        assert!(rel(w.radius(), 2e-3) < 1e-12);
        assert!(rel(w.stiffness().0, KN) < 1e-12);
    }

    #[test]
    fn two_grain_tension_then_all_elements_break() {
        let (p, mut fj) = two_grains(true);
        let mut breaks = Vec::new();
        for _ in 0..20_000 {
            fj.update(0.05e-6, 0.0, 0.0, &mut breaks);
        }
        assert!(breaks.is_empty());
        assert!(rel(fj.fn_tension(), 2.32e7) < 1e-9, "{}", fj.fn_tension());
        assert!(fj.moment().abs() < 1e-9 * 2.32e7 * 5e-3);
        for e in fj.elements() {
            assert!(rel(e.force, 5.8e6) < 1e-9);
        }
        // Stored energy ½ F δ with δ = 1 mm.
        let stored = fj.strain_energy();
        assert!(rel(stored, 0.5 * 2.32e7 * 1e-3) < 1e-9);

        weaken(&mut fj, &p);
        fj.update(0.0, 0.0, 0.0, &mut breaks);
        assert_eq!(breaks.len(), 4);
        for (i, b) in breaks.iter().enumerate() {
            assert_eq!((b.element, b.mode), (i, BreakMode::Tension));
            assert!(rel(b.sigma, KN * 1e-3) < 1e-9);
            assert!((b.offset - fj.element_offset(i)).abs() < 1e-15);
            assert_eq!(b.length, fj.element_length());
        }
        assert!(rel(breaks.iter().map(|b| b.energy).sum(), stored) < 1e-12);
        assert!(fj.elements().iter().all(|e| e.state == ElementState::BrokenTension));
        assert_eq!((fj.fn_tension(), fj.moment(), fj.strain_energy()), (0.0, 0.0, 0.0));
        assert!(!fj.is_bonded());
        assert!(!fj.is_active());
    }

    #[test]
    fn two_grain_bending_is_restoring_then_tension_side_breaks() {
        let (p, mut fj) = two_grains(true);
        let mut breaks = Vec::new();
        for _ in 0..20_000 {
            fj.update(0.0, 0.0, 20e-6, &mut breaks);
        }
        assert!(breaks.is_empty());
        let theta = fj.rotation();
        assert!(rel(theta, 0.4) < 1e-9);
        let i = 2.0 * 5e-3_f64.powi(3) / 3.0;
        // §1.4.7: M = −k_n I θ_b, restoring for θ_b > 0.
        assert!(rel(fj.moment(), -KN * i * theta) < 1e-9, "{}", fj.moment());
        assert!(rel(fj.moment(), -7.7333e4) < 1e-4);
        assert!(fj.fn_tension().abs() < 1e-6);

        weaken(&mut fj, &p);
        fj.update(0.0, 0.0, 0.0, &mut breaks);
        // θ_b > 0 opens the ξ < 0 side: elements 0 and 1 break, 2 and 3 stay bonded.
        let broken: Vec<(usize, BreakMode)> = breaks.iter().map(|b| (b.element, b.mode)).collect();
        assert_eq!(broken, [(0, BreakMode::Tension), (1, BreakMode::Tension)]);
        let states: Vec<ElementState> = fj.elements().iter().map(|e| e.state).collect();
        use ElementState::*;
        assert_eq!(states, [BrokenTension, BrokenTension, Bonded, Bonded]);
        // What is left is the compressed half: M = −k_n θ R³/3, F = −k_n θ R²/2.
        let r: f64 = 5e-3;
        assert!(rel(fj.moment(), -KN * theta * r.powi(3) / 3.0) < 1e-9);
        assert!(rel(fj.fn_tension(), -KN * theta * r * r / 2.0) < 1e-9);
    }

    #[test]
    fn unbonded_slit_joint_resists_rotation_with_integrated_element_moments() {
        let p = FlatJointProps { tensile_strength: 0.0, cohesion: 0.0, ..props(4, 0.8, KN, KS, 12.5e-3) };
        let mut fj = FlatJoint::install(&p, R_BALL, Some(R_BALL), 1.0, 0.0, false);
        let mut breaks = Vec::new();
        fj.update(0.0, 0.0, 0.2, &mut breaks);
        assert!(breaks.is_empty());
        let r: f64 = 5e-3;
        assert!(rel(fj.moment(), -KN * 0.2 * r.powi(3) / 3.0) < 1e-12);
        assert!(rel(fj.moment(), -1.9333e4) < 1e-4);
        assert!(rel(fj.fn_tension(), -KN * 0.2 * r * r / 2.0) < 1e-12);
        assert!(rel(fj.fn_tension(), -5.8e6) < 1e-12);
        // A centroid-lumped variant (no own element moments) would give only 1.8125e4 N·m.
        let lumped: f64 =
            fj.elements().iter().enumerate().map(|(e, el)| el.force * fj.element_offset(e)).sum();
        assert!(rel(lumped, -1.8125e4) < 1e-12);
        assert!((fj.moment() - lumped).abs() > 1e3);
        // Same check on the bonded joint: lumping gives k_n I θ (1 − 1/N²).
        let (_, mut b) = two_grains(true);
        b.update(0.0, 0.0, 0.2, &mut breaks);
        let lumped: f64 = b.elements().iter().enumerate().map(|(e, el)| el.force * b.element_offset(e)).sum();
        let ki = b.timestep_stiffness().2;
        assert!(rel(lumped, -ki * 0.2 * (1.0 - 1.0 / 16.0)) < 1e-12);
        assert!(rel(b.moment(), -ki * 0.2) < 1e-12);
    }

    #[test]
    fn partly_closed_element_integrates_its_closed_part_only() {
        // N = 1, gap g_s > 0 and rotation θ: closed for ξ > ξ* = g_s/θ.
        let p = FlatJointProps { tensile_strength: 0.0, cohesion: 0.0, ..props(1, 1.0, 1e9, 1e9, 2.0) };
        let mut fj = FlatJoint::install(&p, 1.0, Some(1.0), 1.0, 0.0, false);
        fj.update(0.25, 0.0, 1.0, &mut Vec::new());
        // g(ξ) = 0.25 − ξ on [0.25, 1]: F = −k_n·0.75²/2, moment about ξ=0: ∫(0.25−ξ)ξ.
        let f = -1e9 * 0.75 * 0.75 / 2.0;
        let m = 1e9 * (0.25 * (1.0 - 0.0625) / 2.0 - (1.0 - 0.015625) / 3.0);
        assert!(rel(fj.fn_tension(), f) < 1e-12);
        assert!(rel(fj.moment(), m) < 1e-12);
        let u = 0.5 * 1e9 * 0.75f64.powi(3) / 3.0;
        assert!(rel(fj.strain_energy(), u) < 1e-12);
        // Negative rotation mirrors it.
        let mut fj = FlatJoint::install(&p, 1.0, Some(1.0), 1.0, 0.0, false);
        fj.update(0.25, 0.0, -1.0, &mut Vec::new());
        assert!(rel(fj.fn_tension(), f) < 1e-12);
        assert!(rel(fj.moment(), -m) < 1e-12);
    }

    #[test]
    fn gapped_joint_is_force_free_until_it_closes() {
        let p = props(2, 1.0, 1e9, 5e8, 2.0);
        let mut fj = FlatJoint::install(&p, 1.0, Some(1.0), 1.0, 1e-3, false);
        let mut breaks = Vec::new();
        fj.update(-0.5e-3, 1e-4, 0.0, &mut breaks);
        assert_eq!((fj.fn_tension(), fj.fs(), fj.moment()), (0.0, 0.0, 0.0));
        fj.update(-1e-3, 0.0, 0.0, &mut breaks);
        assert!(rel(fj.fn_tension(), -1e9 * 2.0 * 0.5e-3) < 1e-12);
        assert!(fj.is_active() && !fj.is_bonded());
    }

    #[test]
    fn unbonded_friction_cap_and_slip_work() {
        let mut p = props(2, 1.0, 1e9, 5e8, 2.0);
        p.friction = 0.5;
        let mut fj = FlatJoint::install(&p, 1.0, Some(1.0), 1.0, 0.0, false);
        let mut breaks = Vec::new();
        fj.update(-1e-3, 0.0, 0.0, &mut breaks);
        let fnc = fj.fn_tension(); // −2e6 N
        fj.update(0.0, 0.5e-3, 0.0, &mut breaks);
        // Elastic: S = −k_s A δ = −5e5 N, below μ|F| = 1e6 N.
        assert!(rel(fj.fs(), -5e8 * 2.0 * 0.5e-3) < 1e-12);
        assert_eq!(fj.slip_work(), 0.0);
        fj.update(0.0, 2e-3, 0.0, &mut breaks);
        assert!(rel(fj.fs(), 0.5 * fnc) < 1e-12);
        assert!(fj.elements().iter().all(|e| e.slip));
        // Trial −2.5e6 N over a cap of 1e6 N (totals): slip travel 1.5e6/(k_s A) = 1.5 mm.
        assert!(rel(fj.slip_work(), 1e6 * 1.5e-3) < 1e-12);
        // Opening drops the shear.
        fj.update(2e-3, 0.0, 0.0, &mut breaks);
        assert_eq!((fj.fn_tension(), fj.fs()), (0.0, 0.0));
    }

    #[test]
    fn residual_shear_break_keeps_residual_strength() {
        let mut p = props(1, 1.0, 1e9, 1e9, 2.0);
        p.cohesion = 1e6;
        p.tensile_strength = 1e6;
        p.friction_angle = 0.5;
        p.friction = 0.1;
        p.shear_break = ShearBreak::Residual { cohesion: 2e5 };
        let mut fj = FlatJoint::install(&p, 1.0, Some(1.0), 1.0, 0.0, true);
        let mut breaks = Vec::new();
        // σ = −1e6 Pa (A_e = 2 m²), S = 8e6 N, τ = 4e6 > 1e6 + 1e6·tan 0.5 ≈ 1.546e6 Pa.
        fj.update(-1e-3, -4e-3, 0.0, &mut breaks);
        assert_eq!(breaks.len(), 1);
        assert_eq!(breaks[0].mode, BreakMode::Shear);
        let cap = (2e5 + 1e6 * 0.5f64.tan()) * 2.0;
        assert!(rel(fj.fs(), cap) < 1e-12);
        assert_eq!(fj.elements()[0].state, ElementState::BrokenShear);
        let before = 0.5 * 1e9 * 2.0 * 1e-6 + 0.5 * (8e6f64).powi(2) / 2e9;
        let after = 0.5 * 1e9 * 2.0 * 1e-6 + 0.5 * cap * cap / 2e9;
        assert!(rel(breaks[0].energy, before - after) < 1e-12);
        // Further sliding stays at the residual cap, not at μ|F|.
        fj.update(0.0, -1e-3, 0.0, &mut breaks);
        assert!(rel(fj.fs(), cap) < 1e-12);
        assert!(fj.slip_work() > 0.0);
        // DropToZero resets it and then friction takes over.
        p.shear_break = ShearBreak::DropToZero;
        let mut fj = FlatJoint::install(&p, 1.0, Some(1.0), 1.0, 0.0, true);
        fj.update(-1e-3, -4e-3, 0.0, &mut breaks);
        assert_eq!(fj.fs(), 0.0);
        fj.update(0.0, -1e-3, 0.0, &mut breaks);
        assert!(rel(fj.fs(), 0.1 * 2e6) < 1e-12);
    }

    #[test]
    fn slid_past_needs_no_bond_and_more_than_the_diameter() {
        let p = props(2, 0.5, 1e9, 1e9, 2.0);
        let mut fj = FlatJoint::install(&p, 1.0, Some(1.0), 1.0, 0.0, true);
        let mut breaks = Vec::new();
        fj.update(0.0, 1.5, 0.0, &mut breaks);
        assert!(fj.is_bonded() && !fj.slid_past()); // still bonded: never deletable
        let mut fj = FlatJoint::install(&p, 1.0, Some(1.0), 1.0, 0.0, false);
        fj.update(0.6, 0.7, 0.0, &mut breaks);
        assert!(!fj.slid_past()); // |δ| ≈ 0.922 < 2R = 1
        fj.update(0.0, 0.2, 0.0, &mut breaks);
        assert!(fj.slid_past()); // |(0.6, 0.9)| ≈ 1.08 > 1
    }

    #[test]
    fn validate_names_the_bad_field() {
        let good = props(4, 0.8, KN, KS, 12.5e-3);
        assert!(good.validate().is_ok());
        let name = |p: FlatJointProps| match p.validate() {
            Err(EngineError::InvalidParameter { name, .. }) => name,
            other => panic!("expected an error, got {other:?}"),
        };
        assert_eq!(name(FlatJointProps { elements: 0, ..good }), "elements");
        assert_eq!(name(FlatJointProps { elements: 9, ..good }), "elements");
        assert_eq!(name(FlatJointProps { radius_multiplier: 0.0, ..good }), "radius_multiplier");
        assert_eq!(name(FlatJointProps { emod: -1.0, ..good }), "emod");
        assert_eq!(name(FlatJointProps { kratio: 0.0, ..good }), "kratio");
        assert_eq!(name(FlatJointProps { tensile_strength: -1.0, ..good }), "tensile_strength");
        assert_eq!(name(FlatJointProps { cohesion: f64::NAN, ..good }), "cohesion");
        assert_eq!(name(FlatJointProps { friction_angle: 1.6, ..good }), "friction_angle");
        assert_eq!(name(FlatJointProps { friction_angle: -0.1, ..good }), "friction_angle");
        assert_eq!(name(FlatJointProps { friction: -0.1, ..good }), "friction");
        assert_eq!(name(FlatJointProps { strength_cap: 0.0, ..good }), "strength_cap");
        assert_eq!(name(FlatJointProps { strength_cap: f64::NAN, ..good }), "strength_cap");
        let bad = FlatJointProps { shear_break: ShearBreak::Residual { cohesion: -1.0 }, ..good };
        assert_eq!(name(bad), "shear_break.cohesion");
        let inf = FlatJointProps { tensile_strength: f64::INFINITY, cohesion: f64::INFINITY, ..good };
        assert!(inf.validate().is_ok());
        let msg = FlatJointProps { elements: 0, ..good }.validate().unwrap_err().to_string();
        assert!(msg.contains("elements") && msg.contains("1..=8"), "{msg}");
    }

    #[test]
    #[should_panic(expected = "gap0 = 0")]
    fn bonded_install_across_a_gap_panics() {
        FlatJoint::install(&props(2, 1.0, 1e9, 1e9, 2.0), 1.0, Some(1.0), 1.0, 1e-4, true);
    }

    proptest! {
        #[test]
        fn bonded_joint_stiffness_is_exact(
            n in 1usize..=8,
            lambda in 0.1f64..2.0,
            r1 in 1e-4f64..1e-2,
            r2 in 1e-4f64..1e-2,
            t in 0.1f64..2.0,
            theta in -1e-3f64..1e-3,
            d in -1e-6f64..1e-6,
        ) {
            prop_assume!(theta.abs() > 1e-9 && d.abs() > 1e-12);
            let p = props(n, lambda, KN, KS, r1 + r2);
            let (kn, ks) = p.stiffness(r1, Some(r2));
            let r = lambda * r1.min(r2);
            let a = 2.0 * r * t;
            let i = 2.0 * r.powi(3) * t / 3.0;
            let mut breaks = Vec::new();
            let mut fj = FlatJoint::install(&p, r1, Some(r2), t, 0.0, true);
            fj.update(0.0, 0.0, theta, &mut breaks);
            prop_assert!(rel(fj.moment() / theta, -kn * i) < 1e-9);
            prop_assert!(fj.fn_tension().abs() < 1e-9 * kn * a * theta.abs() * r);
            let mut fj = FlatJoint::install(&p, r1, Some(r2), t, 0.0, true);
            fj.update(d, 0.0, 0.0, &mut breaks);
            prop_assert!(rel(fj.fn_tension() / d, kn * a) < 1e-9);
            prop_assert!(fj.moment().abs() < 1e-9 * kn * a * d.abs() * r);
            fj.update(-d, d, 0.0, &mut breaks);
            prop_assert!(rel(fj.fs() / d, -ks * a) < 1e-9);
            prop_assert!(breaks.is_empty());
        }

        /// The division-free screen decides exactly as the written check, also within a few
        /// units in the last place of either strength, where the screen must defer.
        #[test]
        fn strength_screen_equals_the_written_check(
            ae in 1e-6f64..1e-1,
            sigma_c in prop_oneof![Just(0.0), 1e3f64..1e8, Just(f64::INFINITY)],
            cohesion in prop_oneof![Just(0.0), 1e3f64..1e8, Just(f64::INFINITY)],
            phi in 0.0f64..1.5,
            cap in prop_oneof![Just(f64::INFINITY), 1e3f64..1e8],
            sigma in -3e8f64..3e8,
            tau_factor in 0.0f64..2.0,
            ulps in -40i64..40,
            near in 0usize..3,
        ) {
            let tan_phi = phi.tan();
            let check = StrengthCheck::new(ae, sigma_c, cohesion, tan_phi, cap);
            let nudge = |x: f64| f64::from_bits((x.to_bits() as i64 + ulps) as u64);
            // Forces at random, or a few ulps from the tensile or the shear limit.
            let mut f = sigma * ae;
            if near == 1 && sigma_c.is_finite() {
                f = nudge(sigma_c * ae);
            }
            let strength = capped_strength(cohesion, tan_phi, cap, f / ae);
            let mut shear = tau_factor * strength * ae;
            if near == 2 && strength.is_finite() && strength > 0.0 {
                shear = nudge(strength * ae);
            }
            for shear in [shear, -shear] {
                let written = f / ae > sigma_c || shear.abs() / ae > capped_strength(cohesion, tan_phi, cap, f / ae);
                prop_assert_eq!(check.breaks(f, shear), written, "f {} shear {}", f, shear);
            }
        }

        #[test]
        fn tension_break_exactly_above_tensile_strength(
            n in 1usize..=8,
            sigma_c in 1e3f64..1e8,
            eps in 1e-8f64..1e-3,
        ) {
            let mut p = props(n, 0.8, KN, KS, 12.5e-3);
            p.tensile_strength = sigma_c;
            p.cohesion = 0.0; // τ = 0 is not above c = 0: no shear break
            for (factor, breaks_expected) in [(1.0 - eps, false), (1.0 + eps, true)] {
                let mut fj = FlatJoint::install(&p, R_BALL, Some(R_BALL), 1.0, 0.0, true);
                let mut breaks = Vec::new();
                fj.update(sigma_c * factor / KN, 0.0, 0.0, &mut breaks);
                prop_assert_eq!(!breaks.is_empty(), breaks_expected);
                if breaks_expected {
                    prop_assert_eq!(breaks.len(), n);
                    prop_assert!(breaks.iter().all(|b| b.mode == BreakMode::Tension && b.sigma > sigma_c));
                    prop_assert_eq!(fj.fn_tension(), 0.0);
                } else {
                    prop_assert_eq!(fj.bonded_elements(), n);
                    let ae = fj.element_length() * fj.thickness();
                    prop_assert!(fj.elements().iter().all(|e| e.force / ae < sigma_c));
                }
            }
        }

        #[test]
        fn single_element_breaks_in_bending_at_its_centroid_stress(
            n in 2usize..=8,
            sigma_c in 1e3f64..1e8,
            eps in 1e-8f64..1e-3,
        ) {
            // Outermost tension-side element (e = 0) reaches σ_c first.
            let mut p = props(n, 0.8, KN, KS, 12.5e-3);
            p.tensile_strength = sigma_c;
            let probe = FlatJoint::install(&p, R_BALL, Some(R_BALL), 1.0, 0.0, true);
            let xi0 = probe.element_offset(0);
            for (factor, broken) in [(1.0 - eps, 0), (1.0 + eps, 1)] {
                let mut fj = probe.clone();
                let mut breaks = Vec::new();
                // σ_0 = k_n(−θ ξ_0) with ξ_0 < 0.
                fj.update(0.0, 0.0, sigma_c * factor / (KN * -xi0), &mut breaks);
                prop_assert_eq!(breaks.len(), broken);
                prop_assert_eq!(fj.bonded_elements(), n - broken);
                if broken == 1 {
                    prop_assert_eq!(breaks[0].element, 0);
                    prop_assert_eq!(fj.elements()[0].state, ElementState::BrokenTension);
                }
            }
        }

        #[test]
        fn no_cap_is_mohr_coulomb_bit_for_bit(
            coh in 0.0f64..1e8,
            phi in 0.0f64..1.5,
            sigma in -1e9f64..1e9,
        ) {
            // The faithful law of every verification test, unchanged by the extension.
            let t = phi.tan();
            prop_assert_eq!(capped_strength(coh, t, f64::INFINITY, sigma).to_bits(), (coh - sigma * t).to_bits());
        }

        #[test]
        fn shear_break_exactly_at_mohr_coulomb_strength(
            n in 1usize..=8,
            coh in 1e3f64..1e7,
            phi in 0.0f64..1.4,
            compression in 0.0f64..1e7,
            eps in 1e-8f64..1e-3,
            sign in prop::bool::ANY,
            cap in prop::option::of(1e3f64..2e7),
        ) {
            let mut p = props(n, 0.8, KN, KS, 12.5e-3);
            p.cohesion = coh;
            p.friction_angle = phi;
            p.friction = 0.3;
            p.strength_cap = cap.unwrap_or(f64::INFINITY);
            // Mohr–Coulomb, flat above the cap.
            let tau_c = coh + compression.min(p.strength_cap) * phi.tan();
            let ds = if sign { 1.0 } else { -1.0 } * tau_c / KS;
            for (factor, breaks_expected) in [(1.0 - eps, false), (1.0 + eps, true)] {
                let mut fj = FlatJoint::install(&p, R_BALL, Some(R_BALL), 1.0, 0.0, true);
                let mut breaks = Vec::new();
                fj.update(-compression / KN, ds * factor, 0.0, &mut breaks);
                prop_assert_eq!(!breaks.is_empty(), breaks_expected);
                if breaks_expected {
                    prop_assert_eq!(breaks.len(), n);
                    for b in &breaks {
                        prop_assert_eq!(b.mode, BreakMode::Shear);
                        prop_assert!(b.tau > p.shear_strength(b.sigma));
                    }
                    prop_assert!(fj.elements().iter().all(|e| e.state == ElementState::BrokenShear));
                    prop_assert_eq!(fj.fs(), 0.0);
                    // The compressive normal force survives the break.
                    let a = 2.0 * 0.8 * R_BALL;
                    prop_assert!(compression == 0.0 || rel(fj.fn_tension(), -compression * a) < 1e-9);
                } else {
                    prop_assert_eq!(fj.bonded_elements(), n);
                }
            }
        }

        #[test]
        fn unbonded_elements_never_carry_tension(
            n in 1usize..=8,
            gap0 in 0.0f64..1e-6,
            mu in 0.0f64..1.0,
            steps in prop::collection::vec((-1e-6f64..1e-6, -1e-6f64..1e-6, -1e-3f64..1e-3), 1..40),
        ) {
            let mut p = props(n, 0.8, KN, KS, 12.5e-3);
            p.friction = mu;
            let mut fj = FlatJoint::install(&p, R_BALL, Some(R_BALL), 1.0, gap0, false);
            let mut breaks = Vec::new();
            for (dg, ds, dr) in steps {
                fj.update(dg, ds, dr, &mut breaks);
                prop_assert!(fj.fn_tension() <= 0.0);
                for e in fj.elements() {
                    prop_assert!(e.force <= 0.0);
                    prop_assert!(e.shear.abs() <= -mu * e.force * (1.0 + 1e-12));
                }
                prop_assert!(fj.strain_energy() >= 0.0);
            }
            prop_assert!(breaks.is_empty());
        }

        #[test]
        fn tension_break_releases_the_stored_energy(
            n in 1usize..=8,
            gs in 1e-7f64..1e-6,
            tilt in -0.99f64..0.99,
            ds in -1e-6f64..1e-6,
        ) {
            // Open everywhere: |θ|R < g_s.
            let p = props(n, 0.8, KN, KS, 12.5e-3);
            let mut fj = FlatJoint::install(&p, R_BALL, Some(R_BALL), 1.0, 0.0, true);
            let mut breaks = Vec::new();
            fj.update(gs, ds, tilt * gs / fj.radius(), &mut breaks);
            let stored: Vec<f64> = (0..n).map(|e| fj.element_strain_energy(e)).collect();
            let total = fj.strain_energy();
            let mut weak = p;
            weak.tensile_strength = 0.0;
            weak.cohesion = 0.0;
            fj.set_strengths(&weak).unwrap();
            fj.update(0.0, 0.0, 0.0, &mut breaks);
            prop_assert_eq!(breaks.len(), n);
            for (b, u) in breaks.iter().zip(&stored) {
                prop_assert_eq!(b.mode, BreakMode::Tension);
                prop_assert!(rel(b.energy, *u) < 1e-12);
            }
            prop_assert_eq!(fj.strain_energy(), 0.0);
            prop_assert!(rel(breaks.iter().map(|b| b.energy).sum(), total) < 1e-12);
        }

        #[test]
        fn bonded_strain_energy_is_the_work_done(
            n in 1usize..=8,
            gs in -1e-6f64..1e-6,
            theta in -1e-3f64..1e-3,
            ds in -1e-6f64..1e-6,
        ) {
            // Linear springs: U = ½(F_n g_s − M θ_b − S δ_s) with the kernel's signs
            // (F_n tension positive, M = −k_n I θ_b, S = −k_s A δ_s).
            let p = props(n, 0.8, KN, KS, 12.5e-3);
            let mut fj = FlatJoint::install(&p, R_BALL, Some(R_BALL), 1.0, 0.0, true);
            fj.update(gs, ds, theta, &mut Vec::new());
            let work = 0.5 * (fj.fn_tension() * gs - fj.moment() * theta - fj.fs() * ds);
            prop_assert!((fj.strain_energy() - work).abs() <= 1e-9 * work.abs().max(1e-30));
        }
    }
}
