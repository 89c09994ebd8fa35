//! Ray/isosurface intersection in one cell (Marmitt, Kleer, Wald, Friedrich, Slusallek,
//! "Fast and accurate ray-voxel intersection techniques for iso-surface ray tracing",
//! VMV 2004).
//!
//! The segment of the ray inside a cell is parameterised locally, `p(u) = a + u·b` with `a`
//! the entry point in the cell's own coordinates (`[0, 1]³`) and `u ∈ [0, 1]` from entry to
//! exit, so the numbers stay of order one however far the cell is from the origin (all in
//! f64). Along it the trilinear interpolant minus the iso value is a cubic
//! `g(u) = c₀ + c₁u + c₂u² + c₃u³`, built as the sum over corners of products of three
//! linear factors. [`Method`] finds its first root in `[0, 1]`.

use glam::DVec3;
use raycast_core::roots::{illinois, quadratic_stable};

/// How the first root of a cell's cubic is found: the speed/accuracy choices Marmitt et al.
/// compare.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// One linear interpolation between the entry and exit values: misses a cell the ray
    /// enters and leaves on the same side, and is off by the cubic's curvature.
    Linear,
    /// Neubauer et al. 2002: `k` steps of repeated linear interpolation (regula falsi) on
    /// the entry/exit bracket; misses what [`Method::Linear`] misses.
    Neubauer(u8),
    /// The cubic solved in closed form (trigonometric/Cardano), smallest root in `[0, 1]`.
    Cubic,
    /// The default: the cubic's extrema from its derivative by the stable quadratic split
    /// `[0, 1]` into monotone pieces; the first piece with a sign change is refined by
    /// secant steps with a bisection safeguard (Illinois). Never misses a sign-changing root.
    #[default]
    Marmitt,
}

impl Method {
    /// The method of an [`raycast_core::Accuracy`] preset: `Fast` is three Neubauer steps
    /// (the scene format's `"neubauer"`; it misses a cell the ray enters and leaves on the
    /// same side), `Robust` and `Exact` are [`Method::Marmitt`], which never misses a
    /// sign-changing root.
    #[must_use]
    pub const fn from_accuracy(accuracy: raycast_core::Accuracy) -> Self {
        match accuracy {
            raycast_core::Accuracy::Fast => Self::Neubauer(3),
            raycast_core::Accuracy::Robust | raycast_core::Accuracy::Exact => Self::Marmitt,
        }
    }
}

/// A root in a cell: `u` and the width of a bracket known to hold the true root (1 when
/// the method gives none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellRoot {
    /// The root, in `[0, 1]`.
    pub u: f64,
    /// Width (in `u`) of an interval around `u` that holds a root.
    pub width: f64,
}

/// The cubic `g(u) = trilinear(a + u·b) − iso` of corners `k` (`[x + 2y + 4z]`), as
/// `[c₀, c₁, c₂, c₃]`.
#[must_use]
pub fn cell_cubic(k: &[f32; 8], iso: f64, a: DVec3, b: DVec3) -> [f64; 4] {
    // Each corner's weight is a product of one linear factor per axis: (1 − x) or x,
    // with x = a.x + u·b.x.
    let lin = |i: usize, ax: f64, bx: f64| {
        if i == 0 { (1.0 - ax, -bx) } else { (ax, bx) }
    };
    let mut c = [0.0; 4];
    for (n, &v) in k.iter().enumerate() {
        let (x0, x1) = lin(n & 1, a.x, b.x);
        let (y0, y1) = lin((n >> 1) & 1, a.y, b.y);
        let (z0, z1) = lin((n >> 2) & 1, a.z, b.z);
        // (x0 + x1 u)(y0 + y1 u): a quadratic, then times (z0 + z1 u).
        let q = [x0 * y0, x0 * y1 + x1 * y0, x1 * y1];
        let v = f64::from(v);
        c[0] += v * q[0] * z0;
        c[1] += v * (q[0] * z1 + q[1] * z0);
        c[2] += v * (q[1] * z1 + q[2] * z0);
        c[3] += v * q[2] * z1;
    }
    c[0] -= iso;
    c
}

/// `g(u)` by Horner's rule.
#[inline]
#[must_use]
pub fn eval(c: &[f64; 4], u: f64) -> f64 {
    ((c[3] * u + c[2]) * u + c[1]) * u + c[0]
}

/// True when `g` changes sign (or is zero) between values `ga`, `gb`.
#[inline]
fn brackets(ga: f64, gb: f64) -> bool {
    ga == 0.0 || gb == 0.0 || (ga < 0.0) != (gb < 0.0)
}

/// Tolerance (in `u`) of the refining methods.
pub const U_TOL: f64 = 1e-10;

/// The first root of `c` in `[0, 1]` by `method`, or `None`.
#[must_use]
pub fn first_root(c: &[f64; 4], method: Method) -> Option<CellRoot> {
    let g0 = c[0];
    let g1 = c[0] + c[1] + c[2] + c[3];
    match method {
        Method::Linear => {
            if !brackets(g0, g1) {
                return None;
            }
            let u = if g0 == g1 { 0.0 } else { g0 / (g0 - g1) };
            Some(CellRoot {
                u: u.clamp(0.0, 1.0),
                width: 1.0,
            })
        }
        Method::Neubauer(k) => {
            if !brackets(g0, g1) {
                return None;
            }
            let (mut a, mut b, mut ga, mut gb) = (0.0, 1.0, g0, g1);
            for _ in 0..k {
                if ga == 0.0 || gb == 0.0 || ga == gb {
                    break;
                }
                let m = a + (b - a) * ga / (ga - gb);
                let gm = eval(c, m);
                if brackets(ga, gm) {
                    (b, gb) = (m, gm);
                } else {
                    (a, ga) = (m, gm);
                }
            }
            let u = if ga == 0.0 {
                a
            } else if gb == 0.0 || ga == gb {
                b
            } else {
                a + (b - a) * ga / (ga - gb)
            };
            Some(CellRoot {
                u: u.clamp(a.min(b), a.max(b)),
                width: (b - a).abs(),
            })
        }
        Method::Cubic => cubic_closed_form(c),
        Method::Marmitt => marmitt(c, g0, g1),
    }
}

/// `[0, 1]` cut at the cubic's extrema: `cuts[..=n]`, `n` monotone pieces. The extrema
/// solve `g'(u) = c₁ + 2c₂u + 3c₃u² = 0`, i.e. `a u² + 2h u + c` with `a = 3c₃`, `h = c₂`,
/// by the stable quadratic (a linear `g'` falls out of it).
#[inline]
fn monotone_pieces(c: &[f64; 4]) -> ([f64; 4], usize) {
    let mut cuts = [0.0, 1.0, 1.0, 1.0];
    let mut n = 1;
    if let Some((e0, e1)) =
        quadratic_stable(3.0 * c[3], c[2], c[1], c[2] * c[2] - 3.0 * c[3] * c[1])
    {
        let (e0, e1) = if e0 <= e1 { (e0, e1) } else { (e1, e0) };
        for e in [e0, e1] {
            if e > cuts[n - 1] && e < 1.0 {
                cuts[n] = e;
                n += 1;
            }
        }
    }
    cuts[n] = 1.0;
    (cuts, n)
}

/// The default method: isolate at the extrema, refine the first bracketing piece.
fn marmitt(c: &[f64; 4], g0: f64, g1: f64) -> Option<CellRoot> {
    let (cuts, n) = monotone_pieces(c);
    let mut ga = g0;
    for i in 0..n {
        let (a, b) = (cuts[i], cuts[i + 1]);
        let gb = if b == 1.0 { g1 } else { eval(c, b) };
        if ga == 0.0 {
            return Some(CellRoot { u: a, width: 0.0 });
        }
        if gb == 0.0 {
            return Some(CellRoot { u: b, width: 0.0 });
        }
        if (ga < 0.0) != (gb < 0.0) {
            let (u, lo, hi) = illinois(|u| eval(c, u), a, b, ga, gb, U_TOL, 100);
            return Some(CellRoot { u, width: hi - lo });
        }
        ga = gb;
    }
    None
}

/// Every root of `c` in `[0, 1]` with a sign change (or an exact zero), ascending, each
/// with `true` when `g` rises through it: the isolation of [`Method::Marmitt`] applied to
/// every piece.
#[must_use]
pub fn all_roots(c: &[f64; 4]) -> ([(f64, bool); 3], usize) {
    let (cuts, n) = monotone_pieces(c);
    let mut out = [(0.0, false); 3];
    let mut m = 0;
    let mut ga = eval(c, 0.0);
    for i in 0..n {
        let (a, b) = (cuts[i], cuts[i + 1]);
        let gb = eval(c, b);
        if ga != 0.0 && gb != 0.0 && (ga < 0.0) != (gb < 0.0) && m < 3 {
            let (u, _, _) = illinois(|u| eval(c, u), a, b, ga, gb, U_TOL, 100);
            out[m] = (u, gb > ga);
            m += 1;
        } else if gb == 0.0 && m < 3 {
            // An exact zero: a crossing when the sign differs on either side.
            let after = eval(c, (b + 1e-9).min(1.0));
            if b < 1.0 && (after > 0.0) != (ga > 0.0) && after != 0.0 && ga != 0.0 {
                out[m] = (b, after > 0.0);
                m += 1;
            }
        }
        ga = gb;
    }
    (out, m)
}

/// Closed-form cubic roots (Numerical Recipes §5.6 trigonometric/Cardano form; quadratic
/// and linear when the leading coefficients vanish), the smallest in `[0, 1]`.
fn cubic_closed_form(c: &[f64; 4]) -> Option<CellRoot> {
    let mut best = f64::INFINITY;
    let mut keep = |u: f64| {
        if (0.0..=1.0).contains(&u) && u < best {
            best = u;
        }
    };
    let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if scale == 0.0 {
        return None;
    }
    if c[3].abs() <= 1e-12 * scale {
        if let Some((u0, u1)) =
            quadratic_stable(c[2], 0.5 * c[1], c[0], 0.25 * c[1] * c[1] - c[2] * c[0])
        {
            keep(u0);
            keep(u1);
        }
    } else {
        let (a, b, cc) = (c[2] / c[3], c[1] / c[3], c[0] / c[3]);
        let q = (a * a - 3.0 * b) / 9.0;
        let r = (2.0 * a * a * a - 9.0 * a * b + 27.0 * cc) / 54.0;
        if r * r < q * q * q {
            let th = (r / (q * q * q).sqrt()).clamp(-1.0, 1.0).acos();
            let m = -2.0 * q.sqrt();
            for k in 0..3 {
                keep(m * ((th + std::f64::consts::TAU * f64::from(k)) / 3.0).cos() - a / 3.0);
            }
        } else {
            let aa = -r.signum() * (r.abs() + (r * r - q * q * q).sqrt()).cbrt();
            let bb = if aa == 0.0 { 0.0 } else { q / aa };
            keep(aa + bb - a / 3.0);
        }
    }
    best.is_finite().then(|| {
        // A bracket of ±1e-6 when g changes sign across it, else the whole cell.
        let d = 1e-6;
        let (l, h) = ((best - d).max(0.0), (best + d).min(1.0));
        let width = if brackets(eval(c, l), eval(c, h)) {
            h - l
        } else {
            1.0
        };
        CellRoot { u: best, width }
    })
}
