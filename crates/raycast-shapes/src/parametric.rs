//! Parametric surface `S(u, v) = (f, g, h)(u, v)` over a rectangle of `(u, v)`, `S` a Rust
//! closure (f32) or three expressions in `u, v`
//! (`exmex`, f64, differentiated analytically). Intersection solves the 3×3 non-linear
//! system `S(u, v) − (o + t·d) = 0` by Newton's method (Kajiya 1982 / Toth 1985 style),
//! Jacobian `[S_u, S_v, −d]` solved by Cramer's rule in f64, from starts seeded by a coarse
//! tessellation built once at construction: the ray is cast against the grid's triangles
//! (blocks of 4×4 cells culled by their boxes, barycentrics accepted with a 50 % slack so
//! silhouettes are not lost) and each triangle hit gives `(t, u, v)` to start from (for
//! grazing rays, also each corner's projection on the ray, to find both roots of a near
//! tangency; and for a cell whose widened box the ray crosses without touching its
//! triangles, the middle of that crossing). The closest converged root in the range and the
//! domain wins. Newton steps are damped to at most one tessellation cell, so starts near a
//! silhouette (nearly singular Jacobian) stay near it.
//!
//! The bounds are the grid's box widened by twice the largest gap between a cell's centre
//! on the surface and the mean of its corners (the surface's bulge between samples). The
//! normal is `S_u × S_v` (central differences for closures); the hit point is `S(u, v)`
//! itself, a surface point, whose error is its f32 rounding (plus `γ(8)|p|` for the f32
//! closure's own rounding).

use crate::ShapeError;
use crate::common::{d3, round_point};
use crate::expr::{Expr, Partials};
use glam::{DVec2, DVec3, Vec2, Vec3A};
use raycast_core::{Aabb, Accuracy, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit, gamma};
use std::sync::Arc;

/// Newton settings of [`Parametric`] surfaces, with presets per [`Accuracy`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParametricConfig {
    /// Newton stops when a step moves the point by less than this, relative to the size of
    /// the surface.
    pub tolerance: f64,
    /// Newton iterations at most per start.
    pub max_iterations: u32,
}

impl ParametricConfig {
    /// Tolerance 1e-5, 8 iterations.
    pub const FAST: Self = Self {
        tolerance: 1e-5,
        max_iterations: 8,
    };
    /// Tolerance 1e-10, 24 iterations (the default).
    pub const ROBUST: Self = Self {
        tolerance: 1e-10,
        max_iterations: 24,
    };
    /// Tolerance 1e-14, 64 iterations.
    pub const EXACT: Self = Self {
        tolerance: 1e-14,
        max_iterations: 64,
    };
}

crate::common::accuracy_presets!(ParametricConfig);

/// Cells of the coarse tessellation per parameter.
const GRID: usize = 16;
/// Cells per culling block side.
const BLOCK: usize = 4;
const BLOCKS: usize = GRID / BLOCK;

type Closure = dyn Fn(Vec2) -> Vec3A + Send + Sync;

type Func = crate::expr::Func<Closure, [Expr; 3], [Partials<2>; 3]>;

/// A parametric surface `S(u, v)`; normals along `S_u × S_v`.
#[derive(Clone)]
pub struct Parametric {
    func: Func,
    u: [f64; 2],
    v: [f64; 2],
    config: ParametricConfig,
    /// `(GRID + 1)²` grid points, row-major in `v`.
    grid: Arc<[DVec3]>,
    blocks: Arc<[Aabb]>,
    /// Each cell's box, widened by the bulge margin (holds the cell's patch of surface).
    cells: Arc<[Aabb]>,
    bounds: Aabb,
    scale: f64,
}

impl std::fmt::Debug for Parametric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Parametric")
            .field("s", &self.func.label())
            .field("u", &self.u)
            .field("v", &self.v)
            .field("config", &self.config)
            .finish()
    }
}

fn domain(name: &'static str, r: [f32; 2]) -> Result<[f64; 2], ShapeError> {
    if !(r[0].is_finite() && r[1].is_finite()) {
        return Err(ShapeError::NotFinite(name));
    }
    if r[0] >= r[1] {
        return Err(ShapeError::OutOfRange {
            name,
            value: r[0],
            why: "the range must be [a, b] with a < b",
        });
    }
    Ok([f64::from(r[0]), f64::from(r[1])])
}

impl Parametric {
    /// The surface `s(u, v)` for `u ∈ [u0, u1]`, `v ∈ [v0, v1]`.
    pub fn new(
        s: impl Fn(Vec2) -> Vec3A + Send + Sync + 'static,
        u: [f32; 2],
        v: [f32; 2],
    ) -> Result<Self, ShapeError> {
        Self::build(Func::Closure(Arc::new(s)), domain("u", u)?, domain("v", v)?)
    }

    /// The surface `(x, y, z)(u, v)` given as three expressions in `u` and `v`.
    pub fn from_exprs(
        x: &str,
        y: &str,
        z: &str,
        u: [f32; 2],
        v: [f32; 2],
    ) -> Result<Self, ShapeError> {
        let vars = ["u", "v"];
        let e = [
            Expr::parse(x, &vars)?,
            Expr::parse(y, &vars)?,
            Expr::parse(z, &vars)?,
        ];
        let d = (|| {
            Some([
                Partials::of(&e[0])?,
                Partials::of(&e[1])?,
                Partials::of(&e[2])?,
            ])
        })();
        Self::build(
            Func::Expr(Arc::new((e, d))),
            domain("u", u)?,
            domain("v", v)?,
        )
    }

    fn build(func: Func, u: [f64; 2], v: [f64; 2]) -> Result<Self, ShapeError> {
        let mut s = Self {
            func,
            u,
            v,
            config: ParametricConfig::default(),
            grid: Arc::from(Vec::new()),
            blocks: Arc::from(Vec::new()),
            cells: Arc::from(Vec::new()),
            bounds: Aabb::EMPTY,
            scale: 1.0,
        };
        // Tessellate once: grid points, and the bulge of the surface between them.
        let n = GRID + 1;
        let grid: Vec<DVec3> = (0..n * n)
            .map(|k| s.eval(s.param(k % n, k / n, 0.0)))
            .collect();
        if grid.iter().any(|p| !p.is_finite()) {
            return Err(ShapeError::NotFinite("surface point S(u, v) on the domain"));
        }
        let mut bulge = 0.0f64;
        for j in 0..GRID {
            for i in 0..GRID {
                let mean = 0.25
                    * (grid[j * n + i]
                        + grid[j * n + i + 1]
                        + grid[(j + 1) * n + i]
                        + grid[(j + 1) * n + i + 1]);
                let mid = s.eval(s.param(i, j, 0.5));
                bulge = bulge.max((mid - mean).length());
            }
        }
        let raw = grid.iter().fold(Aabb::EMPTY, |b, p| b.grow(p.as_vec3a()));
        s.scale = d3(raw.min)
            .abs()
            .max(d3(raw.max).abs())
            .max_element()
            .max(f64::MIN_POSITIVE);
        let margin = Vec3A::splat((2.0 * bulge + 1e-6 * s.scale) as f32);
        let mut blocks = vec![Aabb::EMPTY; BLOCKS * BLOCKS];
        for bj in 0..BLOCKS {
            for bi in 0..BLOCKS {
                let mut b = Aabb::EMPTY;
                for j in bj * BLOCK..=(bj + 1) * BLOCK {
                    for i in bi * BLOCK..=(bi + 1) * BLOCK {
                        b = b.grow(grid[j * n + i].as_vec3a());
                    }
                }
                blocks[bj * BLOCKS + bi] = b.expand(margin);
            }
        }
        let cells: Vec<Aabb> = (0..GRID * GRID)
            .map(|k| {
                let (i, j) = (k % GRID, k / GRID);
                Aabb::from_points(
                    [
                        grid[j * n + i],
                        grid[j * n + i + 1],
                        grid[(j + 1) * n + i],
                        grid[(j + 1) * n + i + 1],
                    ]
                    .map(DVec3::as_vec3a),
                )
                .expand(margin)
            })
            .collect();
        s.bounds = raw.expand(margin);
        s.grid = Arc::from(grid);
        s.cells = Arc::from(cells);
        s.blocks = Arc::from(blocks);
        Ok(s)
    }

    /// The same surface solved with the preset of `accuracy`.
    #[must_use]
    pub fn with_accuracy(self, accuracy: Accuracy) -> Self {
        self.with_config(ParametricConfig::from_accuracy(accuracy))
    }

    /// The same surface solved with `config`.
    #[must_use]
    pub fn with_config(mut self, config: ParametricConfig) -> Self {
        self.config = config;
        self
    }

    /// `(u, v)` of grid node `(i, j)` moved by `half` of a cell on both axes.
    #[inline]
    fn param(&self, i: usize, j: usize, half: f64) -> DVec2 {
        let (fi, fj) = (
            (i as f64 + half) / GRID as f64,
            (j as f64 + half) / GRID as f64,
        );
        DVec2::new(
            self.u[0] + fi * (self.u[1] - self.u[0]),
            self.v[0] + fj * (self.v[1] - self.v[0]),
        )
    }

    /// `S(u, v)`.
    #[inline]
    #[must_use]
    pub fn eval(&self, uv: DVec2) -> DVec3 {
        match &self.func {
            Func::Closure(f) => d3(f(uv.as_vec2())),
            Func::Expr(e) => {
                let a = [uv.x, uv.y, 0.0];
                DVec3::new(e.0[0].eval(&a), e.0[1].eval(&a), e.0[2].eval(&a))
            }
        }
    }

    /// `(S_u, S_v)`: analytic for expressions, else central differences.
    #[must_use]
    pub fn derivatives(&self, uv: DVec2) -> (DVec3, DVec3) {
        if let Func::Expr(e) = &self.func
            && let Some(d) = &e.1
        {
            let a = [uv.x, uv.y, 0.0];
            let (x, y, z) = (d[0].eval(&a), d[1].eval(&a), d[2].eval(&a));
            return (DVec3::new(x[0], y[0], z[0]), DVec3::new(x[1], y[1], z[1]));
        }
        let (hu, hv) = (
            1e-4 * (self.u[1] - self.u[0]),
            1e-4 * (self.v[1] - self.v[0]),
        );
        let su = (self.eval(uv + DVec2::new(hu, 0.0)) - self.eval(uv - DVec2::new(hu, 0.0)))
            / (2.0 * hu);
        let sv = (self.eval(uv + DVec2::new(0.0, hv)) - self.eval(uv - DVec2::new(0.0, hv)))
            / (2.0 * hv);
        (su, sv)
    }

    /// Newton on `S(u, v) − o − t·d = 0` from `(t, u, v)`; the converged root, if in the domain.
    fn newton(&self, o: DVec3, d: DVec3, mut t: f64, mut uv: DVec2) -> Option<(f64, DVec2)> {
        let tol = self.config.tolerance * self.scale;
        let cell = DVec2::new(self.u[1] - self.u[0], self.v[1] - self.v[0]) / GRID as f64;
        for _ in 0..self.config.max_iterations {
            let f = self.eval(uv) - (o + t * d);
            let (su, sv) = self.derivatives(uv);
            // Solve [su sv −d]·(Δu, Δv, Δt) = −f by Cramer's rule.
            let det = su.dot(sv.cross(-d));
            if !(det.abs() > 0.0) {
                return None;
            }
            let (mut du, mut dv, mut dt) = (
                -f.dot(sv.cross(-d)) / det,
                -su.dot(f.cross(-d)) / det,
                -su.dot(sv.cross(f)) / det,
            );
            // Damp: move at most one tessellation cell per step (a trust region), so a start
            // near a silhouette, where the Jacobian is nearly singular, does not jump away.
            let damp = (du.abs() / cell.x).max(dv.abs() / cell.y).max(1.0);
            (du, dv, dt) = (du / damp, dv / damp, dt / damp);
            uv += DVec2::new(du, dv);
            t += dt;
            if !(t.is_finite() && uv.is_finite()) {
                return None;
            }
            // Keep the iterate near the domain (clamp; leave if it insists on going out).
            let slack = 0.5 * DVec2::new(self.u[1] - self.u[0], self.v[1] - self.v[0]);
            let (lo, hi) = (
                DVec2::new(self.u[0], self.v[0]),
                DVec2::new(self.u[1], self.v[1]),
            );
            if uv.cmplt(lo - slack).any() || uv.cmpgt(hi + slack).any() {
                return None;
            }
            // The step cannot shrink below the f64 resolution of the point `o + t·d` it
            // moves (a few ulps of its magnitude): a tolerance under that (Exact's 1e-14 of
            // the size, for a ray from hundreds of sizes away) would never be met.
            let floor = 4.0 * f64::EPSILON * (o.abs() + (t * d).abs()).max_element();
            if (du * su + dv * sv).length().max(dt.abs() * d.length()) <= tol.max(floor) {
                let residual = (self.eval(uv) - (o + t * d)).length();
                let inside = uv.cmpge(lo).all() && uv.cmple(hi).all();
                // Converged: accept unless it is a false fixed point far from the ray.
                return (inside && residual <= 1e-4 * self.scale).then_some((t, uv));
            }
        }
        None
    }

    /// `(u, v)` of the surface point nearest `q`, from `uv`: a few Gauss–Newton steps on
    /// `|S(u, v) − q|²`, each moving at most one tessellation cell. A start `(t, foot)` for
    /// the ray point `q = o + t·d` then lies on the surface next to the ray, so Newton on
    /// the full system goes to the root nearest that `t` rather than across a near-tangent
    /// pair.
    fn foot(&self, q: DVec3, mut uv: DVec2) -> DVec2 {
        let cell = DVec2::new(self.u[1] - self.u[0], self.v[1] - self.v[0]) / GRID as f64;
        for _ in 0..4 {
            let r = q - self.eval(uv);
            let (su, sv) = self.derivatives(uv);
            // The normal equations [su·su su·sv; su·sv sv·sv]·Δ = [su·r; sv·r].
            let (a, b, c) = (su.dot(su), su.dot(sv), sv.dot(sv));
            let det = a * c - b * b;
            if !(det.abs() > 0.0) {
                break;
            }
            let (ru, rv) = (su.dot(r), sv.dot(r));
            let step = DVec2::new(c * ru - b * rv, a * rv - b * ru) / det;
            let damp = (step.x.abs() / cell.x).max(step.y.abs() / cell.y).max(1.0);
            let next = uv + step / damp;
            if !next.is_finite() {
                break;
            }
            uv = next;
        }
        uv
    }

    /// The closest root in `range`.
    fn root(&self, ray: &Ray, range: Interval) -> Option<(f64, DVec2)> {
        self.bounds.intersect_ray(ray, range)?;
        let (o, d) = (d3(ray.origin), d3(ray.dir));
        let n = GRID + 1;
        let mut best: Option<(f64, DVec2)> = None;
        let inv = ray.inv_dir();
        // Cull by the range's start only: the seeds then do not depend on `range.max`, so
        // cutting a range at a reported hit keeps that hit.
        let ahead = range.with_max(f32::INFINITY);
        for (k, b) in self.blocks.iter().enumerate() {
            if b.intersect_inv(ray.origin, inv, ahead).is_none() {
                continue;
            }
            let (bi, bj) = (k % BLOCKS, k / BLOCKS);
            for j in bj * BLOCK..(bj + 1) * BLOCK {
                for i in bi * BLOCK..(bi + 1) * BLOCK {
                    // Cull by where the range starts, seed from the whole line's span (so that cutting the
                    // range never changes the starts).
                    let cell = &self.cells[j * GRID + i];
                    let Some(span) = cell.intersect_inv(ray.origin, inv, Interval::ALL) else {
                        continue;
                    };
                    if span.intersect(ahead).is_empty() {
                        continue;
                    }
                    let (p00, p10, p01, p11) = (
                        self.grid[j * n + i],
                        self.grid[j * n + i + 1],
                        self.grid[(j + 1) * n + i],
                        self.grid[(j + 1) * n + i + 1],
                    );
                    let uv0 = self.param(i, j, 0.0);
                    let step = DVec2::new(
                        (self.u[1] - self.u[0]) / GRID as f64,
                        (self.v[1] - self.v[0]) / GRID as f64,
                    );
                    let mut seeded = false;
                    // Two triangles per cell, with their (u, v) corners in cell units.
                    for (a, b, c, ua, ub, uc) in [
                        (p00, p10, p11, DVec2::ZERO, DVec2::X, DVec2::ONE),
                        (p00, p11, p01, DVec2::ZERO, DVec2::ONE, DVec2::Y),
                    ] {
                        let Some((t, b1, b2)) = seed_triangle(o, d, a, b, c) else {
                            continue;
                        };
                        seeded = true;
                        let mut try_start = |t: f64, cell: DVec2| {
                            if let Some((t, uv)) = self.newton(o, d, t, uv0 + cell * step)
                                && range.contains(t as f32)
                                && best.is_none_or(|(bt, _)| t < bt)
                            {
                                best = Some((t, uv));
                            }
                        };
                        try_start(t, ua * (1.0 - b1 - b2) + ub * b1 + uc * b2);
                        // A grazing ray may have two roots near this triangle, and Newton
                        // finds one: start again from each corner's projection on the ray.
                        let normal = (b - a).cross(c - a);
                        if normal.dot(d).abs() < 0.5 * normal.length() * d.length() {
                            for (corner, cuv) in [(a, ua), (b, ub), (c, uc)] {
                                try_start((corner - o).dot(d) / d.length_squared(), cuv);
                            }
                        }
                    }
                    // Starts at the ray parameters `ts`, each from the foot on the surface of
                    // the ray's point there (from the nearest cell corner or middle), so that
                    // Newton goes to the root nearest that point: both roots of a
                    // near-tangent pair get a start near them.
                    let nodes = [
                        (p00, DVec2::ZERO),
                        (p10, DVec2::X),
                        (p01, DVec2::Y),
                        (p11, DVec2::ONE),
                        (0.25 * (p00 + p10 + p01 + p11), DVec2::splat(0.5)),
                    ];
                    let mut along = |ts: &[f64]| {
                        for &t in ts {
                            let q = o + t * d;
                            let near = |n: &(DVec3, DVec2)| (n.0 - q).length_squared();
                            let cuv = nodes
                                .iter()
                                .min_by(|a, b| near(a).total_cmp(&near(b)))
                                .map_or(DVec2::splat(0.5), |n| n.1);
                            let uv = self.foot(q, uv0 + cuv * step);
                            if let Some((t, uv)) = self.newton(o, d, t, uv)
                                && range.contains(t as f32)
                                && best.is_none_or(|(bt, _)| t < bt)
                            {
                                best = Some((t, uv));
                            }
                        }
                    };
                    // The range starts inside this cell's box (an origin near the surface):
                    // the coarse triangles may lie on the wrong side of it, and a ray leaving
                    // near the surface may cross it twice within the cell (a short chord), so
                    // also start along the rest of the cell from where the range enters it.
                    if span.min <= range.min && range.min <= span.max {
                        let (t0, t1) = (f64::from(range.min), f64::from(span.max));
                        along(&[t0, 0.5 * (t0 + t1), t1]);
                    } else if !seeded {
                        // The ray crosses the cell's box but neither triangle (it passes
                        // between the coarse mesh and a bulging surface, so any roots here are
                        // a near-tangent pair): start from both ends of its span, one near
                        // each root of the pair.
                        along(&[f64::from(span.min), f64::from(span.max)]);
                    }
                }
            }
        }
        best
    }
}

/// Ray/triangle in f64 with 50 % barycentric slack: `(t, b1, b2)` of the plane hit.
#[inline]
fn seed_triangle(o: DVec3, d: DVec3, p0: DVec3, p1: DVec3, p2: DVec3) -> Option<(f64, f64, f64)> {
    let (e1, e2) = (p1 - p0, p2 - p0);
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if !(det.abs() > 0.0) {
        return None;
    }
    let s = o - p0;
    let b1 = s.dot(pv) / det;
    let q = s.cross(e1);
    let b2 = d.dot(q) / det;
    const SLACK: f64 = 0.5;
    (b1 >= -SLACK && b2 >= -SLACK && b1 + b2 <= 1.0 + SLACK).then(|| (e2.dot(q) / det, b1, b2))
}

impl Intersect for Parametric {
    fn bounds(&self) -> Aabb {
        self.bounds
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if !ray.is_valid() || range.is_empty() {
            return None;
        }
        let (t, uv) = self.root(ray, range)?;
        Some(Hit::with_uv(t as f32, uv.as_vec2()))
    }

    fn surface(&self, _ray: &Ray, hit: &Hit) -> SurfaceHit {
        let uv = hit.uv.as_dvec2();
        let p64 = self.eval(uv);
        let (p, mut p_error) = round_point(p64, self.scale.max(p64.abs().max_element()));
        if matches!(self.func, Func::Closure(_)) {
            p_error += gamma(8) * p.abs();
        }
        let (su, sv) = self.derivatives(uv);
        let normal = su.cross(sv).normalize_or_zero().as_vec3a();
        let normal = if normal == Vec3A::ZERO {
            Vec3A::Z
        } else {
            normal
        };
        let rel = Vec2::new(
            ((uv.x - self.u[0]) / (self.u[1] - self.u[0])) as f32,
            ((uv.y - self.v[0]) / (self.v[1] - self.v[0])) as f32,
        );
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal,
            shading_normal: normal,
            uv: rel,
            prim: NO_PRIM,
            part: 0,
        }
    }
}
