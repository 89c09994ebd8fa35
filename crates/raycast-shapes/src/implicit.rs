//! Implicit surface `f(p) = 0` inside a box, `f` a Rust
//! closure (f32) or an expression in `x, y, z` (parsed and differentiated by `exmex`,
//! evaluated in f64). Root finding along the ray (Hart 1996, "Sphere tracing"; Press et al.,
//! *Numerical Recipes* §9.2 for regula falsi):
//!
//! 1. Clip the ray to the box; sample `f` at `steps` equal intervals — or, when a Lipschitz
//!    bound `L ≥ |∇f|` is given, step by `|f(p)|/(L|d|)` (no root can lie closer than
//!    that, so none is skipped), never less than the tolerance.
//! 2. The first sign change brackets a root; refine it by Illinois regula falsi to a bracket
//!    narrower than `tolerance · (largest box side)`.
//!
//! The hit point's error bound is the bracket's width along `d` (the root lies in it) plus
//! the rounding of `o + t·d`. The normal is `∇f` normalised: analytic for expressions,
//! central differences (step `1e-4` of the box's largest side) for closures. A root where
//! `f` touches zero without changing sign (a tangent ray) can be missed, and a feature
//! thinner than one step can be missed without a Lipschitz bound.
//!
//! The surface is taken as closed (a solid, `is_closed`) when `f > 0` at every point of a
//! 9×9 grid on each face of the box: then `f < 0` is the inside and `∇f` points out.

use crate::ShapeError;
use crate::common::{d3, round_point};
use crate::expr::{Expr, Partials};
use glam::{DVec3, Vec2, Vec3A};
use raycast_core::roots::illinois;
use raycast_core::{
    Aabb, Accuracy, Crossing, Crossings, CrossingsError, Hit, Intersect, Interval, NO_PRIM, Ray,
    SurfaceHit, gamma,
};
use std::sync::Arc;

/// Root-finding settings of [`Implicit`] surfaces, with presets per [`Accuracy`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImplicitConfig {
    /// Samples along the ray's span in the box (uniform marching).
    pub steps: u32,
    /// Bracket width at which refinement stops, relative to the box's largest side.
    pub tolerance: f32,
    /// Refinement iterations at most.
    pub max_iterations: u32,
    /// A bound on `|∇f|` in the box; when given, marching steps adapt to it and skip nothing.
    pub lipschitz: Option<f32>,
}

impl ImplicitConfig {
    /// 32 steps, tolerance 1e-4.
    pub const FAST: Self = Self {
        steps: 32,
        tolerance: 1e-4,
        max_iterations: 32,
        lipschitz: None,
    };
    /// 128 steps, tolerance 1e-10 (the default): the refined root is within an f32 ulp of `t`
    /// for `t` down to about 1e-3 of the box size, so cutting a range at a reported `t` keeps it.
    pub const ROBUST: Self = Self {
        steps: 128,
        tolerance: 1e-10,
        max_iterations: 100,
        lipschitz: None,
    };
    /// 512 steps, tolerance 1e-12 (refined beyond f32).
    pub const EXACT: Self = Self {
        steps: 512,
        tolerance: 1e-12,
        max_iterations: 200,
        lipschitz: None,
    };
}

crate::common::accuracy_presets!(ImplicitConfig);

type Closure = dyn Fn(Vec3A) -> f32 + Send + Sync;

type Func = crate::expr::Func<Closure, Expr, Partials<3>>;

/// An implicit surface `f(p) = 0` within a box; normals along `∇f`.
#[derive(Clone)]
pub struct Implicit {
    func: Func,
    bounds: Aabb,
    config: ImplicitConfig,
    closed: bool,
}

impl std::fmt::Debug for Implicit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Implicit")
            .field("f", &self.func.label())
            .field("bounds", &self.bounds)
            .field("config", &self.config)
            .finish()
    }
}

impl Implicit {
    /// The zero set of `f` inside the finite, non-empty box `bounds`.
    pub fn new(
        f: impl Fn(Vec3A) -> f32 + Send + Sync + 'static,
        bounds: Aabb,
    ) -> Result<Self, ShapeError> {
        Self::build(Func::Closure(Arc::new(f)), bounds)
    }

    /// The zero set of the expression `expr` in `x, y, z` (e.g. `"x^2 + y^2 + z^2 - 1"`)
    /// inside `bounds`, with an analytic gradient.
    pub fn from_expr(expr: &str, bounds: Aabb) -> Result<Self, ShapeError> {
        let e = Expr::parse(expr, &["x", "y", "z"])?;
        let g = Partials::of(&e);
        Self::build(Func::Expr(Arc::new((e, g))), bounds)
    }

    fn build(func: Func, bounds: Aabb) -> Result<Self, ShapeError> {
        if !bounds.is_finite() {
            return Err(ShapeError::NotFinite("bounds"));
        }
        if !(bounds.extent().min_element() > 0.0) {
            return Err(ShapeError::OutOfRange {
                name: "bounds",
                value: bounds.extent().min_element(),
                why: "must have max > min on every axis",
            });
        }
        let mut s = Self {
            func,
            bounds,
            config: ImplicitConfig::default(),
            closed: false,
        };
        s.closed = s.boundary_is_outside();
        Ok(s)
    }

    /// The same surface solved with the preset of `accuracy`.
    #[must_use]
    pub fn with_accuracy(self, accuracy: Accuracy) -> Self {
        self.with_config(ImplicitConfig::from_accuracy(accuracy))
    }

    /// The same surface solved with `config` (steps ≥ 1 and a positive tolerance are enforced).
    #[must_use]
    pub fn with_config(mut self, config: ImplicitConfig) -> Self {
        self.config = ImplicitConfig {
            steps: config.steps.max(1),
            tolerance: if config.tolerance > 0.0 {
                config.tolerance
            } else {
                ImplicitConfig::ROBUST.tolerance
            },
            lipschitz: config.lipschitz.filter(|l| *l > 0.0 && l.is_finite()),
            ..config
        };
        self
    }

    /// `f(p)`.
    #[inline]
    #[must_use]
    pub fn value(&self, p: DVec3) -> f64 {
        match &self.func {
            Func::Closure(f) => f64::from(f(p.as_vec3a())),
            Func::Expr(e) => e.0.eval(&p.to_array()),
        }
    }

    /// `∇f(p)`: analytic for expressions, else central differences.
    #[must_use]
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        if let Func::Expr(e) = &self.func
            && let Some(g) = &e.1
        {
            let g = DVec3::from_array(g.eval(&p.to_array()));
            if g.is_finite() && g != DVec3::ZERO {
                return g;
            }
        }
        let h = 1e-4 * f64::from(self.bounds.extent().max_element());
        let diff = |e: DVec3| (self.value(p + h * e) - self.value(p - h * e)) / (2.0 * h);
        DVec3::new(diff(DVec3::X), diff(DVec3::Y), diff(DVec3::Z))
    }

    fn boundary_is_outside(&self) -> bool {
        let (lo, ext) = (d3(self.bounds.min), d3(self.bounds.extent()));
        (0..3).all(|axis| {
            (0..2).all(|side| {
                (0..81).all(|k| {
                    let (a, b) = (f64::from(k % 9) / 8.0, f64::from(k / 9) / 8.0);
                    let mut q = DVec3::ZERO;
                    q[axis] = f64::from(side);
                    q[(axis + 1) % 3] = a;
                    q[(axis + 2) % 3] = b;
                    self.value(lo + q * ext) > 0.0
                })
            })
        })
    }

    /// Marches along `ray` in `range` and calls `found(t, bracket, tol, entering)` at each
    /// sign change, in order, until it returns false (`tol`: the width the brackets are
    /// refined to).
    fn march(
        &self,
        ray: &Ray,
        range: Interval,
        mut found: impl FnMut(f64, (f64, f64), f64, bool) -> bool,
    ) {
        let Some(span) = self.bounds.intersect_ray(ray, range) else {
            return;
        };
        let (o, d) = (d3(ray.origin), d3(ray.dir));
        let f = |t: f64| self.value(o + t * d);
        let len = d.length();
        let side = f64::from(self.bounds.extent().max_element());
        let tol = f64::from(self.config.tolerance) * side / len;
        // March a little past the range's end: a root whose f64 value lies just beyond an f32
        // `max` may still round into the range (the caller checks the rounded t).
        let t_lo = f64::from(span.min.max(range.min));
        let t_hi = f64::from(span.max.min(range.max));
        // An f32 closure is noisy: its sign may flip anywhere within γ(16)·|p| of the true
        // surface, so its roots are known only to that band, which widens every bracket
        // (and so `p_error`) and the march's end.
        let slack = match self.func {
            Func::Closure(_) => {
                f64::from(gamma(16))
                    * d3(self.bounds.min)
                        .abs()
                        .max(d3(self.bounds.max).abs())
                        .max_element()
                    / len
            }
            _ => 0.0,
        };
        let t_hi = t_hi + tol + slack + f64::from(crate::common::ULP) * t_hi.abs();
        let uniform = (t_hi - t_lo) / f64::from(self.config.steps);
        let (mut a, mut fa) = (t_lo, f(t_lo));
        if fa == 0.0 {
            // Starting on the surface: report it, continue from just past it.
            a += tol;
            fa = f(a);
            if !found(t_lo, (t_lo, t_lo), tol, fa < 0.0) {
                return;
            }
        }
        let mut guard = 8 * self.config.steps + 8;
        while a < t_hi && guard > 0 {
            guard -= 1;
            let step = match self.config.lipschitz {
                Some(l) if fa.is_finite() => {
                    (fa.abs() / (f64::from(l) * len)).max(tol).min(t_hi - t_lo)
                }
                _ => uniform,
            };
            let b = (a + step).min(t_hi);
            let fb = f(b);
            // A sign change (an exact zero counts as the sign it leaves to).
            if fa.is_finite()
                && fb.is_finite()
                && fa != 0.0
                && (fb == 0.0 || (fa < 0.0) != (fb < 0.0))
            {
                let (t, lo, hi) = if fb == 0.0 {
                    (b, b, b)
                } else {
                    illinois(f, a, b, fa, fb, tol, self.config.max_iterations)
                };
                if !found(t, (lo - slack, hi + slack), tol, fa > 0.0) {
                    return;
                }
            }
            (a, fa) = (b, if fb == 0.0 { -fa } else { fb });
        }
    }
}

/// The hit of a root `t` known to lie in `bracket` (refined to width `tol`), if the bracket
/// comes within `tol` and an f32 ulp of `range`: `t` itself when it rounds into the range,
/// else the range's nearest end, with its distance from `t` added to the width (so the
/// stated error still covers the root). The reach makes a hit found again in a range cut
/// at its rounded `t`: another march refines the same root to another point of its
/// bracket, up to `tol` away, which may round across the f32 end of the range.
#[inline]
fn in_range(t: f64, (lo, hi): (f64, f64), tol: f64, range: Interval) -> Option<Hit> {
    let width = hi - lo;
    if range.contains(t as f32) {
        return Some(implicit_hit(t, width));
    }
    let (min, max) = (f64::from(range.min), f64::from(range.max));
    let ulp = |v: f64| f64::from(crate::common::ULP) * v.abs();
    (lo - tol <= max + ulp(max) && hi + tol >= min - ulp(min)).then(|| {
        let clamped = t.clamp(min, max);
        implicit_hit(clamped, width + (clamped - t).abs())
    })
}

/// The hit at the f64 root `t` with its bracket width in `data.value`.
#[inline]
fn implicit_hit(t: f64, width: f64) -> Hit {
    let mut hit = Hit::at_f64(t, 0);
    hit.data.value = width as f32;
    hit
}

impl Intersect for Implicit {
    fn bounds(&self) -> Aabb {
        self.bounds
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if !ray.is_valid() || range.is_empty() {
            return None;
        }
        let mut hit = None;
        self.march(ray, range, |t, bracket, tol, _| {
            hit = in_range(t, bracket, tol, range);
            hit.is_none()
        });
        hit
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let p64 = crate::common::hit_point(ray, hit);
        let scale = d3(self.bounds.min)
            .abs()
            .max(d3(self.bounds.max).abs())
            .max_element()
            .max(p64.abs().max_element());
        let (p, mut p_error) = round_point(p64, scale);
        // The root lies in the bracket: add its extent along d (rounded up).
        p_error += ray.dir.abs() * (hit.data.value * (1.0 + gamma(2)));
        if matches!(self.func, Func::Closure(_)) {
            // An f32 closure rounds too: count 16 roundings of the point's magnitude.
            p_error += Vec3A::splat(gamma(16) * p.abs().max_element());
        }
        let g = self.gradient(p64).normalize_or_zero().as_vec3a();
        let normal = if g == Vec3A::ZERO {
            -ray.dir.normalize_or(Vec3A::Z)
        } else {
            g
        };
        let uv = ((p64 - d3(self.bounds.min)) / d3(self.bounds.extent())).as_vec3();
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal,
            shading_normal: normal,
            uv: Vec2::new(uv.x, uv.y),
            prim: NO_PRIM,
            part: 0,
        }
    }

    fn is_closed(&self) -> bool {
        self.closed
    }

    fn contains(&self, p: Vec3A) -> bool {
        self.closed && self.bounds.contains(p) && self.value(d3(p)) <= 0.0
    }

    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        if !ray.is_valid() || range.is_empty() {
            return Ok(());
        }
        let mut result = Ok(());
        self.march(ray, range, |t, bracket, tol, entering| {
            if let Some(hit) = in_range(t, bracket, tol, range) {
                result = CrossingsError::check(out.len() + 1);
                if result.is_err() {
                    return false;
                }
                out.push(Crossing { hit, entering });
            }
            true
        });
        result
    }
}
