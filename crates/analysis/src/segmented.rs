//! Continuous piecewise-linear ("broken-stick") least squares with optimised breakpoints.
//!
//! The objective way to read "the two straight lines whose slope changes" (brief §6.6): the
//! model `y = a + b·x + Σ c_j·(x − τ_j)_+` is linear in its coefficients for fixed breakpoints
//! τ, so the only search is over τ, and the segment count is chosen by BIC rather than by eye.
//! Continuity matters: a cumulative count or a strain has no jumps, and an unconstrained
//! two-line fit lets the lines cross wherever the noise puts them.
//!
//! # Algorithm
//! Data are rescaled (x to [0, 1], y to zero mean and unit variance) for conditioning.
//! 1. *Discrete search* with breakpoints at data abscissae. Suffix sums of 1, x, x², y, xy make
//!    every normal-equation entry of a hinge model an O(1) expression, so one candidate costs
//!    one (k+1)×(k+1) Cholesky solve independent of n. Two segments: every admissible index.
//!    Three or more: every combination of a coarse grid (about 20 000 combinations at most),
//!    the best three of which are improved by coordinate-wise *global* scans (each breakpoint
//!    re-searched over every admissible index between its neighbours until nothing moves).
//!    The best (k−1)-segment solution, with a breakpoint inserted in each long-enough segment,
//!    is a further start, which guarantees `sse(k+1) ≤ sse(k)` whenever the insertion is
//!    admissible.
//! 2. *Continuous refinement* on the full data: each breakpoint, the others fixed, is
//!    optimised exactly within every data interval ("cell") of a window around it. Within a
//!    cell the active set of the hinge is fixed, and the conditional optimum is either at an
//!    end of the cell or at the intersection implied by the relaxed linear model with the
//!    extra columns `x·1_A, 1_A` (Hudson 1966): a convex quadratic minimised over a double
//!    wedge in (c, c·τ). This replaces a golden-section search and is exact.
//! 3. *Joint polish*: separate straight lines are fitted to the points of each segment; when
//!    their intersections give a lower directly computed SSE, they are taken (iterated). This
//!    makes noise-free data come out exact to rounding rather than to the search resolution.
//!
//! Histories longer than [`SEARCH_POINTS`] are decimated by uniform index sampling for step 1
//! only; steps 2–3 and the reported SSE always use all points.

// Small dense linear algebra reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

/// Largest segment count accepted by [`fit`]: the normal equations are fixed-size arrays, and
/// more segments than this has no physical reading in a threshold analysis.
pub const MAX_SEGMENTS: usize = 6;

/// Histories longer than this are decimated (uniform index sampling) for the discrete
/// breakpoint search, which keeps 10⁴-point histories well under a second; the continuous
/// refinement and the reported fit always use every point.
pub const SEARCH_POINTS: usize = 2000;

const MAXP: usize = MAX_SEGMENTS + 2;
const GRID_BUDGET: usize = 20_000;
const STARTS: usize = 3;
const PIVOT_TOL: f64 = 1e-11;
const MAX_SWEEPS: usize = 100;

/// A fitted continuous piecewise-linear model, in the units of the data.
///
/// Kept in slope form (one slope per segment) because thresholds are read from slope
/// *changes*; `predict` rebuilds the hinge form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segmented {
    /// Abscissae where consecutive segments join, increasing (empty for one segment).
    pub breakpoints: Vec<f64>,
    /// Slope dy/dx of each segment, left to right (`breakpoints.len() + 1` values).
    pub slopes: Vec<f64>,
    /// Value of the first segment's line at x = 0 (the `a` of `a + b·x + Σ c_j (x − τ_j)_+`).
    /// For abscissae far from zero prefer `predict`, which is what this value is for.
    pub intercept: f64,
    /// Residual sum of squares over all points (computed from the residuals, not from the
    /// normal equations, so exact fits give rounding-level values).
    pub sse: f64,
    /// Total sum of squares of y about its mean: the scale against which `sse` is judged.
    pub tss: f64,
    /// Number of points fitted.
    pub n: usize,
    /// Minimum points per segment used for the fit; the bootstrap refits with the same value.
    pub min_len: usize,
}

impl Segmented {
    /// Number of segments (`slopes.len()`).
    pub fn segments(&self) -> usize {
        self.slopes.len()
    }

    /// Model value at `x`: `a + s_0·x + Σ_j (s_j − s_{j−1})·(x − τ_j)_+`.
    pub fn predict(&self, x: f64) -> f64 {
        let mut y = self.intercept + self.slopes[0] * x;
        for (j, &b) in self.breakpoints.iter().enumerate() {
            y += (self.slopes[j + 1] - self.slopes[j]) * (x - b).max(0.0);
        }
        y
    }

    /// Coefficient of determination 1 − SSE/TSS (1 for a constant series fitted exactly).
    pub fn r_squared(&self) -> f64 {
        if self.tss > 0.0 { 1.0 - self.sse / self.tss } else { 1.0 }
    }

    /// Bayesian information criterion `n·ln(SSE/n) + p·ln n`, `p = 2 + 2·(segments − 1)`
    /// (intercept, first slope, and a slope change plus a location per breakpoint), the
    /// model-size penalty of brief §6.6 step 3. SSE is floored at `1e-20·TSS` (relative
    /// residual 1e-10, the rounding level), so that exact fits with more breakpoints than
    /// needed tie on the SSE term and lose on the penalty instead of winning on rounding.
    pub fn bic(&self) -> f64 {
        let n = self.n as f64;
        let p = (2 * self.segments()) as f64;
        let floor = (1e-20 * self.tss).max(f64::MIN_POSITIVE);
        n * (self.sse.max(floor) / n).ln() + p * n.ln()
    }
}

// ---------------------------------------------------------------------------------------
// Internal representation: rescaled data with suffix sums.

/// Rescaled series `u ∈ [0, 1]`, `v` standardised, and suffix sums `s[a] = Σ_{i ≥ a}`.
struct Data {
    u: Vec<f64>,
    v: Vec<f64>,
    s1: Vec<f64>,
    s2: Vec<f64>,
    sy: Vec<f64>,
    sxy: Vec<f64>,
    syy: f64,
}

impl Data {
    fn new(u: Vec<f64>, v: Vec<f64>) -> Data {
        let n = u.len();
        let mut d = Data {
            s1: vec![0.0; n + 1],
            s2: vec![0.0; n + 1],
            sy: vec![0.0; n + 1],
            sxy: vec![0.0; n + 1],
            syy: 0.0,
            u,
            v: Vec::new(),
        };
        d.set_v(v);
        d
    }

    fn set_v(&mut self, v: Vec<f64>) {
        let n = self.u.len();
        for i in (0..n).rev() {
            let (u, y) = (self.u[i], v[i]);
            self.s1[i] = self.s1[i + 1] + u;
            self.s2[i] = self.s2[i + 1] + u * u;
            self.sy[i] = self.sy[i + 1] + y;
            self.sxy[i] = self.sxy[i + 1] + u * y;
        }
        self.syy = v.iter().map(|y| y * y).sum();
        self.v = v;
    }

    fn n(&self) -> usize {
        self.u.len()
    }

    fn subsample(&self, idx: &[usize]) -> Data {
        Data::new(idx.iter().map(|&i| self.u[i]).collect(), idx.iter().map(|&i| self.v[i]).collect())
    }
}

/// A design column `(c0 + c1·u)` on the points `i ≥ a`, zero before.
#[derive(Clone, Copy)]
struct Col {
    a: usize,
    c0: f64,
    c1: f64,
}

const ONE: Col = Col { a: 0, c0: 1.0, c1: 0.0 };
const LIN: Col = Col { a: 0, c0: 0.0, c1: 1.0 };

fn hinge(m: usize, t: f64) -> Col {
    Col { a: m + 1, c0: -t, c1: 1.0 }
}

/// Cholesky factorisation that drops (zeroes) columns dependent on earlier ones, so that
/// tied abscissae or empty hinges give the least-squares fit of the remaining span instead
/// of a failure. Returns `Σ z²` of the forward solve and, if asked, the coefficients.
fn chol_solve(g: &mut [[f64; MAXP]; MAXP], b: &[f64; MAXP], p: usize, beta: bool) -> (f64, [f64; MAXP]) {
    let mut active = [true; MAXP];
    for k in 0..p {
        let d0 = g[k][k];
        let mut s = d0;
        for l in 0..k {
            s -= g[k][l] * g[k][l];
        }
        if !(d0 > 0.0 && s > PIVOT_TOL * d0) {
            active[k] = false;
            for row in g.iter_mut().take(p).skip(k) {
                row[k] = 0.0;
            }
            continue;
        }
        let lkk = s.sqrt();
        g[k][k] = lkk;
        for i in k + 1..p {
            let mut s = g[i][k];
            for l in 0..k {
                s -= g[i][l] * g[k][l];
            }
            g[i][k] = s / lkk;
        }
    }
    let mut z = [0.0; MAXP];
    let mut zz = 0.0;
    for k in 0..p {
        if active[k] {
            let mut s = b[k];
            for l in 0..k {
                s -= g[k][l] * z[l];
            }
            z[k] = s / g[k][k];
            zz += z[k] * z[k];
        }
    }
    let mut x = [0.0; MAXP];
    if beta {
        for k in (0..p).rev() {
            if active[k] {
                let mut s = z[k];
                for i in k + 1..p {
                    s -= g[i][k] * x[i];
                }
                x[k] = s / g[k][k];
            }
        }
    }
    (zz, x)
}

/// The lower triangle of the Gram matrix of the columns and their products with y, from the
/// suffix sums.
fn normal_equations(d: &Data, cols: &[Col]) -> ([[f64; MAXP]; MAXP], [f64; MAXP]) {
    let n = d.n();
    let mut g = [[0.0; MAXP]; MAXP];
    let mut b = [0.0; MAXP];
    for (i, &ci) in cols.iter().enumerate() {
        let a = ci.a.min(n);
        b[i] = ci.c0 * d.sy[a] + ci.c1 * d.sxy[a];
        for (j, &cj) in cols.iter().enumerate().take(i + 1) {
            g[i][j] = gram(d, ci, cj);
        }
    }
    (g, b)
}

/// SSE (and optionally coefficients) of the least-squares fit on the given columns, in O(p³)
/// from the suffix sums.
fn solve_cols(d: &Data, cols: &[Col], beta: bool) -> (f64, [f64; MAXP]) {
    let (mut g, b) = normal_equations(d, cols);
    let (zz, x) = chol_solve(&mut g, &b, cols.len(), beta);
    ((d.syy - zz).max(0.0), x)
}

/// Cholesky factor of a fixed set of columns, to which one varying column is appended: a
/// scan over the cells of one breakpoint then costs O(p²) per cell instead of O(p³).
struct Partial {
    l: [[f64; MAXP]; MAXP],
    z: [f64; MAXP],
    zz: f64,
    cols: [Col; MAXP],
    p: usize,
}

impl Partial {
    fn new(d: &Data, cols: &[Col]) -> Partial {
        let p = cols.len();
        let (mut g, b) = normal_equations(d, cols);
        let (zz, _) = chol_solve(&mut g, &b, p, false);
        // chol_solve leaves L in g; recompute z (cheap) for the appended-column updates.
        let mut z = [0.0; MAXP];
        for k in 0..p {
            if g[k][k] > 0.0 {
                let mut s = b[k];
                for l in 0..k {
                    s -= g[k][l] * z[l];
                }
                z[k] = s / g[k][k];
            }
        }
        let mut c = [ONE; MAXP];
        c[..p].copy_from_slice(cols);
        Partial { l: g, z, zz, cols: c, p }
    }

    fn sse_with(&self, d: &Data, col: Col) -> f64 {
        let n = d.n();
        let a = col.a.min(n);
        let bc = col.c0 * d.sy[a] + col.c1 * d.sxy[a];
        let gcc = gram(d, col, col);
        let mut w = [0.0; MAXP];
        let mut ww = 0.0;
        let mut wz = 0.0;
        for k in 0..self.p {
            if self.l[k][k] > 0.0 {
                let mut s = gram(d, col, self.cols[k]);
                for l in 0..k {
                    s -= self.l[k][l] * w[l];
                }
                w[k] = s / self.l[k][k];
                ww += w[k] * w[k];
                wz += w[k] * self.z[k];
            }
        }
        let piv = gcc - ww;
        let zc = if gcc > 0.0 && piv > PIVOT_TOL * gcc { (bc - wz) / piv.sqrt() } else { 0.0 };
        (d.syy - self.zz - zc * zc).max(0.0)
    }
}

fn gram(d: &Data, ci: Col, cj: Col) -> f64 {
    let n = d.n();
    let a = ci.a.max(cj.a).min(n);
    let (r0, r1, r2) = ((n - a) as f64, d.s1[a], d.s2[a]);
    ci.c0 * cj.c0 * r0 + (ci.c0 * cj.c1 + ci.c1 * cj.c0) * r1 + ci.c1 * cj.c1 * r2
}

fn model_cols(m: &[usize], t: &[f64], out: &mut [Col; MAXP]) -> usize {
    out[0] = ONE;
    out[1] = LIN;
    for j in 0..m.len() {
        out[2 + j] = hinge(m[j], t[j]);
    }
    2 + m.len()
}

fn sse_of(d: &Data, m: &[usize], t: &[f64]) -> f64 {
    let mut cols = [ONE; MAXP];
    let p = model_cols(m, t, &mut cols);
    solve_cols(d, &cols[..p], false).0
}

/// Direct least squares with the hinges evaluated point by point (no suffix sums), with one
/// step of iterative refinement; SSE from the residuals. Used for every reported number.
fn direct(u: &[f64], v: &[f64], t: &[f64]) -> (f64, [f64; MAXP]) {
    let p = 2 + t.len();
    let row = |x: f64, r: &mut [f64; MAXP]| {
        r[0] = 1.0;
        r[1] = x;
        for (j, &tj) in t.iter().enumerate() {
            r[2 + j] = (x - tj).max(0.0);
        }
    };
    let mut g0 = [[0.0; MAXP]; MAXP];
    let mut r = [0.0; MAXP];
    for &x in u {
        row(x, &mut r);
        for i in 0..p {
            for j in 0..=i {
                g0[i][j] += r[i] * r[j];
            }
        }
    }
    let residuals = |beta: &[f64; MAXP], rhs: &mut [f64; MAXP]| -> f64 {
        let mut r = [0.0; MAXP];
        *rhs = [0.0; MAXP];
        let mut sse = 0.0;
        for (&x, &y) in u.iter().zip(v) {
            row(x, &mut r);
            let e = y - (0..p).map(|i| r[i] * beta[i]).sum::<f64>();
            sse += e * e;
            for i in 0..p {
                rhs[i] += r[i] * e;
            }
        }
        sse
    };
    let mut beta = [0.0; MAXP];
    let mut rhs = [0.0; MAXP];
    residuals(&beta, &mut rhs);
    for _ in 0..2 {
        let mut g = g0;
        let (_, delta) = chol_solve(&mut g, &rhs, p, true);
        for i in 0..p {
            beta[i] += delta[i];
        }
        residuals(&beta, &mut rhs);
    }
    let sse = residuals(&beta, &mut rhs);
    (sse, beta)
}

// ---------------------------------------------------------------------------------------
// Breakpoint search.

/// Breakpoint j sits in cell `m[j]` (between points m and m+1) at rescaled abscissa `t[j]`.
/// Segment j then holds the points `m[j−1]+1 ..= m[j]`.
#[derive(Clone, Debug)]
struct Sol {
    m: Vec<usize>,
    t: Vec<f64>,
    sse: f64,
}

/// Admissible cells for breakpoint j given its neighbours, as an inclusive range (empty if
/// lo > hi).
fn bounds(j: usize, m: &[usize], n: usize, ml: usize) -> (usize, usize) {
    let lo = if j == 0 { ml - 1 } else { m[j - 1] + ml };
    let hi = if j + 1 == m.len() { (n - 1).saturating_sub(ml) } else { m[j + 1].saturating_sub(ml) };
    (lo, hi)
}

/// Moves cells into the admissible region (forward then backward pass).
fn repair(m: &mut [usize], t: &mut [f64], u: &[f64], ml: usize) {
    let n = u.len();
    let k = m.len();
    for j in 0..k {
        let lo = if j == 0 { ml - 1 } else { m[j - 1] + ml };
        if m[j] < lo {
            m[j] = lo;
            t[j] = u[lo.min(n - 1)];
        }
    }
    for j in (0..k).rev() {
        let hi = if j + 1 == k { (n - 1).saturating_sub(ml) } else { m[j + 1].saturating_sub(ml) };
        if m[j] > hi {
            m[j] = hi;
            t[j] = u[hi];
        }
    }
}

/// Coordinate-wise global scans with breakpoints at data abscissae, until nothing moves.
fn coord_discrete(d: &Data, ml: usize, s: &mut Sol) {
    let n = d.n();
    let mut cols = [ONE; MAXP];
    for _ in 0..MAX_SWEEPS {
        let mut moved = false;
        for j in 0..s.m.len() {
            let (lo, hi) = bounds(j, &s.m, n, ml);
            let p = model_cols(&s.m, &s.t, &mut cols);
            // Fixed columns: all but hinge j (moved to the end by swapping with the last).
            cols.swap(2 + j, p - 1);
            let part = Partial::new(d, &cols[..p - 1]);
            let mut best = (s.sse, s.m[j]);
            for c in lo..=hi {
                let e = part.sse_with(d, hinge(c, d.u[c]));
                if e < best.0 - 1e-13 * d.syy {
                    best = (e, c);
                }
            }
            if best.1 != s.m[j] || best.0 < s.sse {
                if best.1 != s.m[j] {
                    moved = true;
                    s.m[j] = best.1;
                    s.t[j] = d.u[best.1];
                }
                s.sse = best.0;
            }
        }
        if !moved {
            break;
        }
    }
}

/// Exact conditional optimisation of each breakpoint over the cells of a window of ±`w`
/// cells (ends of cells and the Hudson interior point), coordinate-wise until no move.
fn refine_cont(d: &Data, ml: usize, s: &mut Sol, w: usize) {
    let n = d.n();
    let k = s.m.len();
    if k == 0 {
        return;
    }
    s.sse = sse_of(d, &s.m, &s.t);
    let mut cols = [ONE; MAXP];
    for _ in 0..MAX_SWEEPS {
        let mut moved = false;
        for j in 0..k {
            let (lo, hi) = bounds(j, &s.m, n, ml);
            if lo > hi {
                continue;
            }
            let (lo, hi) = (lo.max(s.m[j].saturating_sub(w)), hi.min(s.m[j] + w));
            let p = model_cols(&s.m, &s.t, &mut cols);
            let mut best = (s.sse, s.m[j], s.t[j]);
            let consider = |e: f64, c: usize, t: f64, best: &mut (f64, usize, f64)| {
                if e < best.0 - 1e-14 * d.syy {
                    *best = (e, c, t);
                }
            };
            for c in lo..=hi {
                let (ul, ur) = (d.u[c], d.u[c + 1]);
                cols[2 + j] = hinge(c, ul);
                consider(solve_cols(d, &cols[..p], false).0, c, ul, &mut best);
                if c == hi {
                    cols[2 + j] = hinge(c, ur);
                    consider(solve_cols(d, &cols[..p], false).0, c, ur, &mut best);
                }
                if ur > ul {
                    // Relaxed model: the hinge replaced by u·1_A and 1_A (A = points > c).
                    cols[2 + j] = Col { a: c + 1, c0: 0.0, c1: 1.0 };
                    cols[p] = Col { a: c + 1, c0: 1.0, c1: 0.0 };
                    let (e, beta) = solve_cols(d, &cols[..p + 1], true);
                    let (cc, dd) = (beta[2 + j], beta[p]);
                    if cc != 0.0 {
                        let t = -dd / cc;
                        if t > ul && t < ur {
                            consider(e, c, t, &mut best);
                        }
                    }
                }
            }
            if best.1 != s.m[j] || best.2 != s.t[j] {
                moved = true;
                s.m[j] = best.1;
                s.t[j] = best.2;
                s.sse = best.0;
            }
        }
        if !moved {
            break;
        }
    }
}

/// Joint polish: intersect separate per-segment lines; keep them if the direct SSE drops.
/// Returns the direct SSE of the final state.
fn polish(u: &[f64], v: &[f64], ml: usize, s: &mut Sol) -> f64 {
    let n = u.len();
    let mut cur = direct(u, v, &s.t).0;
    let k = s.m.len();
    for _ in 0..5 {
        let mut lines = Vec::with_capacity(k + 1);
        let mut start = 0;
        for j in 0..=k {
            let end = if j < k { s.m[j] + 1 } else { n };
            let (uu, vv) = (&u[start..end], &v[start..end]);
            let c = uu.len() as f64;
            let mu = uu.iter().sum::<f64>() / c;
            let mv = vv.iter().sum::<f64>() / c;
            let suu: f64 = uu.iter().map(|x| (x - mu) * (x - mu)).sum();
            let suv: f64 = uu.iter().zip(vv).map(|(x, y)| (x - mu) * (y - mv)).sum();
            if suu <= 0.0 || suu.is_nan() {
                return cur;
            }
            let b = suv / suu;
            lines.push((mv - b * mu, b));
            start = end;
        }
        let mut t = Vec::with_capacity(k);
        for j in 0..k {
            let ((a0, b0), (a1, b1)) = (lines[j], lines[j + 1]);
            if b0 == b1 {
                return cur;
            }
            t.push((a1 - a0) / (b0 - b1));
        }
        let mut m = Vec::with_capacity(k);
        for j in 0..k {
            let ok_order = j == 0 || t[j] > t[j - 1];
            if !(t[j].is_finite() && ok_order && t[j] >= u[0] && t[j] <= u[n - 1]) {
                return cur;
            }
            let c = u.partition_point(|&x| x <= t[j]).saturating_sub(1);
            m.push(c);
        }
        if (0..k).any(|j| {
            let (lo, hi) = bounds(j, &m, n, ml);
            m[j] < lo || m[j] > hi
        }) {
            return cur;
        }
        let e = direct(u, v, &t).0;
        if e < cur {
            let same = m == s.m;
            cur = e;
            s.m = m;
            s.t = t;
            if same {
                break;
            }
        } else {
            break;
        }
    }
    cur
}

/// Every admissible increasing combination of `grid` cells; the best `STARTS` kept.
fn grid_starts(d: &Data, ml: usize, nb: usize) -> Vec<Sol> {
    let n = d.n();
    let (lo, hi) = (ml - 1, (n - 1).saturating_sub(ml));
    if hi < lo {
        return Vec::new();
    }
    let avail = hi - lo + 1;
    let mut g = 2;
    while g < avail && binom(g + 1, nb) <= GRID_BUDGET as f64 {
        g += 1;
    }
    let g = g.min(avail);
    let grid: Vec<usize> = (0..g)
        .map(|i| lo + ((i as f64) * (avail - 1) as f64 / (g - 1).max(1) as f64).round() as usize)
        .collect();
    let mut best: Vec<Sol> = Vec::new();
    let mut m = vec![0usize; nb];
    let mut t = vec![0.0; nb];
    #[allow(clippy::too_many_arguments)]
    fn rec(
        d: &Data,
        ml: usize,
        grid: &[usize],
        from: usize,
        j: usize,
        m: &mut Vec<usize>,
        t: &mut Vec<f64>,
        best: &mut Vec<Sol>,
    ) {
        let n = d.n();
        let nb = m.len();
        if j == nb {
            if n - 1 - m[nb - 1] < ml {
                return;
            }
            let e = sse_of(d, m, t);
            if best.len() < STARTS || e < best[best.len() - 1].sse {
                best.push(Sol { m: m.clone(), t: t.clone(), sse: e });
                best.sort_by(|a, b| a.sse.total_cmp(&b.sse));
                best.truncate(STARTS);
            }
            return;
        }
        for (gi, &c) in grid.iter().enumerate().skip(from) {
            if j > 0 && c < m[j - 1] + ml {
                continue;
            }
            // Room for the remaining breakpoints and the last segment.
            if c + (nb - j - 1) * ml + ml > n - 1 {
                break;
            }
            m[j] = c;
            t[j] = d.u[c];
            rec(d, ml, grid, gi + 1, j + 1, m, t, best);
        }
    }
    rec(d, ml, &grid, 0, 0, &mut m, &mut t, &mut best);
    best
}

fn binom(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Rescaled data plus the maps back to data units.
struct Prep {
    full: Data,
    x0: f64,
    range: f64,
    ybar: f64,
    ysd: f64,
    tss: f64,
}

fn prepare(x: &[f64], y: &[f64]) -> Option<Prep> {
    let n = x.len();
    if n < 2 || y.len() != n || x.iter().chain(y).any(|v| !v.is_finite()) {
        return None;
    }
    if x.windows(2).any(|w| w[1] < w[0]) {
        return None;
    }
    let (x0, range) = (x[0], x[n - 1] - x[0]);
    if !(range > 0.0 && range.is_finite()) {
        return None;
    }
    let ybar = y.iter().sum::<f64>() / n as f64;
    let tss: f64 = y.iter().map(|v| (v - ybar) * (v - ybar)).sum();
    let ysd = if tss > 0.0 { (tss / n as f64).sqrt() } else { 1.0 };
    let u = x.iter().map(|v| ((v - x0) / range).clamp(0.0, 1.0)).collect();
    let v = y.iter().map(|w| (w - ybar) / ysd).collect();
    Some(Prep { full: Data::new(u, v), x0, range, ybar, ysd, tss })
}

/// Decimation for the discrete search: (indices into the full data, decimated data).
fn decimate(full: &Data) -> Option<(Vec<usize>, Data)> {
    let n = full.n();
    if n <= SEARCH_POINTS {
        return None;
    }
    let nd = SEARCH_POINTS;
    let idx: Vec<usize> =
        (0..nd).map(|i| ((i as f64) * (n - 1) as f64 / (nd - 1) as f64).round() as usize).collect();
    let d = full.subsample(&idx);
    Some((idx, d))
}

struct Search {
    dec: Option<(Vec<usize>, Data)>,
    ml_s: usize,
    window: usize,
}

fn search_setup(full: &Data, k: usize, ml: usize) -> Search {
    let n = full.n();
    let dec = decimate(full);
    match dec {
        None => Search { dec: None, ml_s: ml, window: 4 },
        Some((idx, d)) => {
            let nd = d.n();
            let ml_s = ((ml * (nd - 1)).div_ceil(n - 1)).min(nd / k).max(2);
            let stride = (n - 1).div_ceil(nd - 1);
            Search { dec: Some((idx, d)), ml_s, window: (2 * stride).max(4) }
        }
    }
}

/// Runs a start found on the search data (or on the full data) through the full-data
/// refinement; returns it with its direct SSE (`polish`) or its suffix-sum SSE (no polish,
/// the cheaper bootstrap path).
fn finish(full: &Data, ml: usize, mut s: Sol, w: usize, polished: bool) -> Sol {
    repair(&mut s.m, &mut s.t, &full.u, ml);
    refine_cont(full, ml, &mut s, w);
    if polished {
        s.sse = polish(&full.u, &full.v, ml, &mut s);
    }
    s
}

fn to_full(s: &Sol, srch: &Search, full: &Data) -> Sol {
    match &srch.dec {
        None => s.clone(),
        Some((idx, _)) => {
            let m: Vec<usize> = s.m.iter().map(|&c| idx[c]).collect();
            let t = m.iter().map(|&c| full.u[c]).collect();
            Sol { m, t, sse: f64::INFINITY }
        }
    }
}

fn fit_k(full: &Data, k: usize, ml: usize, prev: Option<&Sol>) -> Option<Sol> {
    let n = full.n();
    if k == 0 || k > MAX_SEGMENTS || n < k * ml {
        return None;
    }
    if k == 1 {
        return Some(Sol { m: Vec::new(), t: Vec::new(), sse: direct(&full.u, &full.v, &[]).0 });
    }
    let nb = k - 1;
    let srch = search_setup(full, k, ml);
    let sd = srch.dec.as_ref().map_or(full, |(_, d)| d);
    let mut starts: Vec<Sol> = if nb == 1 {
        let m = vec![srch.ml_s - 1];
        let t = vec![sd.u[m[0]]];
        let sse = sse_of(sd, &m, &t);
        vec![Sol { m, t, sse }]
    } else {
        grid_starts(sd, srch.ml_s, nb)
    };
    for s in &mut starts {
        coord_discrete(sd, srch.ml_s, s);
    }
    let mut cands: Vec<Sol> =
        starts.iter().map(|s| finish(full, ml, to_full(s, &srch, full), srch.window, true)).collect();
    if let Some(p) = prev.filter(|p| p.m.len() + 1 == nb) {
        // Embed the (k−1)-segment optimum: insert a breakpoint mid-way in each long segment.
        let mut emb: Vec<Sol> = Vec::new();
        let mut start = 0;
        for j in 0..=p.m.len() {
            let end = if j < p.m.len() { p.m[j] + 1 } else { n };
            let len = end - start;
            if len >= 2 * ml {
                let c = start + len / 2 - 1;
                let mut m = p.m.clone();
                let mut t = p.t.clone();
                m.insert(j, c);
                t.insert(j, full.u[c]);
                let sse = sse_of(full, &m, &t);
                emb.push(Sol { m, t, sse });
            }
            start = end;
        }
        emb.sort_by(|a, b| a.sse.total_cmp(&b.sse));
        for mut s in emb.into_iter().take(2) {
            let mut raw = s.clone();
            raw.sse = direct(&full.u, &full.v, &raw.t).0;
            cands.push(raw);
            coord_discrete(full, ml, &mut s);
            cands.push(finish(full, ml, s, srch.window, true));
        }
    }
    cands.into_iter().filter(|s| s.sse.is_finite()).min_by(|a, b| a.sse.total_cmp(&b.sse))
}

fn to_segmented(p: &Prep, s: &Sol, ml: usize) -> Segmented {
    let (sse, beta) = direct(&p.full.u, &p.full.v, &s.t);
    let k = s.t.len();
    let scale = p.ysd / p.range;
    let mut slopes = vec![beta[1] * scale];
    for j in 0..k {
        slopes.push(slopes[j] + beta[2 + j] * scale);
    }
    Segmented {
        breakpoints: s.t.iter().map(|t| p.x0 + p.range * t).collect(),
        slopes,
        intercept: p.ybar + p.ysd * (beta[0] - beta[1] * p.x0 / p.range),
        sse: sse * p.ysd * p.ysd,
        tss: p.tss,
        n: p.full.n(),
        min_len: ml,
    }
}

fn fit_chain(p: &Prep, kmax: usize, ml: usize) -> Vec<Option<Sol>> {
    let mut out: Vec<Option<Sol>> = Vec::new();
    for k in 1..=kmax.min(MAX_SEGMENTS) {
        let prev = out.last().and_then(|s| s.as_ref());
        let s = fit_k(&p.full, k, ml, prev);
        out.push(s);
    }
    out
}

/// Continuous `segments`-piece linear least-squares fit of `y` on `x` with optimised
/// breakpoints (algorithm in the module docs; brief §6.6 steps 1–2).
///
/// `x` must be non-decreasing and finite, `y` finite and of the same length. `min_len` is the
/// minimum number of points per segment (values below 2 are raised to 2: a segment needs two
/// points to have a slope of its own); it is the one tuning knob of the method and guards
/// against breakpoints chasing a single outlier. Returns `None` for invalid input, no spread
/// in x, `segments` outside `1..=MAX_SEGMENTS`, or fewer than `segments·min_len` points.
pub fn fit(x: &[f64], y: &[f64], segments: usize, min_len: usize) -> Option<Segmented> {
    if segments == 0 || segments > MAX_SEGMENTS {
        return None;
    }
    let p = prepare(x, y)?;
    let ml = min_len.max(2);
    let chain = fit_chain(&p, segments, ml);
    chain.last()?.as_ref().map(|s| to_segmented(&p, s, ml))
}

/// Fits 1..=`max_segments` segments and returns the one of minimum BIC (ties to fewer
/// segments), brief §6.6 step 3: the number of slope changes is read from the data, not
/// chosen by the analyst.
pub fn select(x: &[f64], y: &[f64], max_segments: usize, min_len: usize) -> Option<Segmented> {
    all_fits(x, y, max_segments, min_len).into_iter().flatten().fold(None, |best: Option<Segmented>, f| {
        match best {
            Some(b) if b.bic() <= f.bic() => Some(b),
            _ => Some(f),
        }
    })
}

/// Fits for 1..=`max_segments` segments (index k−1 holds the k-segment fit, `None` where it is
/// not possible), computed in one chain so each fit can start from the previous one.
pub fn all_fits(x: &[f64], y: &[f64], max_segments: usize, min_len: usize) -> Vec<Option<Segmented>> {
    let Some(p) = prepare(x, y) else { return Vec::new() };
    let ml = min_len.max(2);
    fit_chain(&p, max_segments, ml).iter().map(|s| s.as_ref().map(|s| to_segmented(&p, s, ml))).collect()
}

/// Residual-bootstrap percentile intervals for each breakpoint of `fit` (brief §6.6 step 4).
///
/// Residuals of `fit` on (`x`, `y`), inflated by `sqrt(n/(n − p))` (p = 2·segments, to undo
/// the shrinkage of least-squares residuals), are resampled with replacement and added to the
/// fitted values; each resample is refitted with the same segment count and `min_len`. The
/// refit starts from the original breakpoints and re-searches each breakpoint globally over
/// its admissible range (coordinate-wise, on the decimated data for long histories), then
/// refines continuously — cheaper than a fresh grid search, and the same optimum unless the
/// resample has a far-away competing optimum. The interval is the (1 ± level)/2 percentile
/// pair (linear interpolation between order statistics). Deterministic for a given `seed`.
///
/// Caveat: the residual bootstrap assumes exchangeable errors. The residuals of a cumulative
/// count are serially correlated (a counting process: the error accumulates like a random
/// walk), so these intervals are far too narrow for count curves; use
/// [`bootstrap_cumulative`] there.
///
/// Returns one `(lo, hi)` per breakpoint; empty if the inputs do not match the fit or are
/// invalid; `(τ, τ)` for every breakpoint if `resamples == 0`.
pub fn bootstrap(
    x: &[f64],
    y: &[f64],
    fit: &Segmented,
    resamples: usize,
    seed: u64,
    level: f64,
) -> Vec<(f64, f64)> {
    bootstrap_with(x, y, fit, resamples, seed, level, false)
}

/// Moving-block bootstrap of the *increments* for a cumulative series (crack or AE count),
/// percentile intervals for each breakpoint of `fit`.
///
/// A cumulative count is the running sum of (roughly independent) per-step counts, so its
/// deviation from a fitted curve is a random walk and resampling level residuals as if
/// independent ([`bootstrap`]) understates the breakpoint uncertainty many times over. Here the
/// replicates are built where the independence lives, in the increments:
/// 1. fitted increments `Δf_i = f(x_i) − f(x_{i−1})` and observed increments `Δy_i`;
/// 2. increment residuals `e_i = Δy_i − Δf_i`, centred to mean zero (so a replicate has the
///    fitted total growth on average);
/// 3. a moving-block bootstrap of `e`: blocks of `L = round(sqrt(n − 1))` consecutive
///    residuals, starting at uniformly drawn positions, are concatenated and truncated to
///    `n − 1` values. Blocks keep short-range dependence of the increments (bursty AE
///    activity, counts binned from an irregularly sampled log); `L ~ n^{1/2}` is the
///    usual compromise between keeping that dependence (long blocks) and having many distinct
///    blocks to draw from (short ones); for truly independent increments it costs nothing;
/// 4. `y*_0 = y_0`, `y*_i = y*_{i−1} + Δf_i + e*_i`, refitted with the same segment count and
///    `min_len` exactly as in [`bootstrap`]; the interval is the (1 ± level)/2 percentile pair.
///
/// The replicate is **not** clamped to stay non-decreasing: the refit does not need
/// monotonicity, and clamping negative increments to zero would add a positive bias exactly
/// where the rate is near zero (before CI), pulling the first breakpoint early.
///
/// Deterministic for a given `seed`. Returns what [`bootstrap`] returns for invalid input or
/// `resamples == 0`.
pub fn bootstrap_cumulative(
    x: &[f64],
    y: &[f64],
    fit: &Segmented,
    resamples: usize,
    seed: u64,
    level: f64,
) -> Vec<(f64, f64)> {
    bootstrap_with(x, y, fit, resamples, seed, level, true)
}

/// Shared body of [`bootstrap`] (`cumulative == false`: independent level residuals) and
/// [`bootstrap_cumulative`] (moving-block bootstrap of increment residuals).
fn bootstrap_with(
    x: &[f64],
    y: &[f64],
    fit: &Segmented,
    resamples: usize,
    seed: u64,
    level: f64,
    cumulative: bool,
) -> Vec<(f64, f64)> {
    let Some(mut p) = prepare(x, y) else { return Vec::new() };
    let n = p.full.n();
    let nb = fit.breakpoints.len();
    if fit.n != n || nb == 0 || fit.segments() > MAX_SEGMENTS {
        return Vec::new();
    }
    if resamples == 0 {
        return fit.breakpoints.iter().map(|&b| (b, b)).collect();
    }
    let ml = fit.min_len.max(2);
    let k = nb + 1;
    // Original solution in rescaled units.
    let mut t: Vec<f64> = fit.breakpoints.iter().map(|b| ((b - p.x0) / p.range).clamp(0.0, 1.0)).collect();
    let mut m: Vec<usize> =
        t.iter().map(|&tj| p.full.u.partition_point(|&x| x <= tj).saturating_sub(1)).collect();
    repair(&mut m, &mut t, &p.full.u, ml);
    let (_, beta) = direct(&p.full.u, &p.full.v, &t);
    let fitted: Vec<f64> = p
        .full
        .u
        .iter()
        .map(|&u| {
            beta[0]
                + beta[1] * u
                + t.iter().enumerate().map(|(j, tj)| beta[2 + j] * (u - tj).max(0.0)).sum::<f64>()
        })
        .collect();
    let infl = (n as f64 / (n as f64 - 2.0 * k as f64).max(1.0)).sqrt();
    let resid: Vec<f64> = p.full.v.iter().zip(&fitted).map(|(v, f)| (v - f) * infl).collect();
    // Increment scheme (rescaled units; the rescaling is affine, so increments scale by 1/sd).
    let v0 = p.full.v[0];
    let dfit: Vec<f64> = fitted.windows(2).map(|w| w[1] - w[0]).collect();
    let mut dres: Vec<f64> = p.full.v.windows(2).zip(&dfit).map(|(w, df)| (w[1] - w[0]) - df).collect();
    let nd = dres.len();
    if nd > 0 {
        let mean = dres.iter().sum::<f64>() / nd as f64;
        dres.iter_mut().for_each(|e| *e -= mean);
    }
    let block = ((nd as f64).sqrt().round() as usize).clamp(1, nd.max(1));
    let mut estar: Vec<f64> = Vec::with_capacity(nd + block);
    let mut srch = search_setup(&p.full, k, ml);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut samples: Vec<Vec<f64>> = vec![Vec::with_capacity(resamples); nb];
    for _ in 0..resamples {
        let vstar: Vec<f64> = if cumulative {
            estar.clear();
            while estar.len() < nd {
                let start = rng.random_range(0..=nd - block);
                estar.extend_from_slice(&dres[start..start + block]);
            }
            let mut acc = v0;
            std::iter::once(v0)
                .chain(dfit.iter().zip(&estar).map(|(df, e)| {
                    acc += df + e;
                    acc
                }))
                .collect()
        } else {
            fitted.iter().map(|f| f + resid[rng.random_range(0..n)]).collect()
        };
        p.full.set_v(vstar);
        let mut cands = Vec::new();
        let searched = if let Some((idx, d)) = srch.dec.as_mut() {
            d.set_v(idx.iter().map(|&i| p.full.v[i]).collect());
            let mut ms: Vec<usize> =
                m.iter().map(|&c| idx.partition_point(|&i| i <= c).saturating_sub(1)).collect();
            let mut ts: Vec<f64> = ms.iter().map(|&c| d.u[c]).collect();
            repair(&mut ms, &mut ts, &d.u, srch.ml_s);
            let sse = sse_of(d, &ms, &ts);
            let mut s = Sol { m: ms, t: ts, sse };
            coord_discrete(d, srch.ml_s, &mut s);
            s
        } else {
            let sse = sse_of(&p.full, &m, &t);
            let mut s = Sol { m: m.clone(), t: t.clone(), sse };
            coord_discrete(&p.full, ml, &mut s);
            s
        };
        cands.push(finish(&p.full, ml, to_full(&searched, &srch, &p.full), srch.window, false));
        let s0 = Sol { m: m.clone(), t: t.clone(), sse: f64::INFINITY };
        cands.push(finish(&p.full, ml, s0, srch.window, false));
        if let Some(best) =
            cands.into_iter().filter(|s| s.sse.is_finite()).min_by(|a, b| a.sse.total_cmp(&b.sse))
        {
            for (j, tj) in best.t.iter().enumerate() {
                samples[j].push(p.x0 + p.range * tj);
            }
        }
    }
    let lvl = if level.is_finite() { level.clamp(0.0, 1.0) } else { 0.95 };
    samples
        .iter_mut()
        .zip(&fit.breakpoints)
        .map(|(s, &b)| {
            if s.is_empty() {
                return (b, b);
            }
            s.sort_by(f64::total_cmp);
            (quantile(s, (1.0 - lvl) / 2.0), quantile(s, (1.0 + lvl) / 2.0))
        })
        .collect()
}

/// Linear-interpolation quantile of sorted values (type 7).
pub(crate) fn quantile(s: &[f64], q: f64) -> f64 {
    let h = q * (s.len() - 1) as f64;
    let i = h.floor() as usize;
    let j = (i + 1).min(s.len() - 1);
    s[i] + (h - i as f64) * (s[j] - s[i])
}
