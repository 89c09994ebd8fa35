//! Bounding volumes other than boxes, as the notes list them ("Alternatives: object-oriented
//! boxes, k-DOPs, spheres"): [`BoundingSphere`] (Ritter 1990, "An Efficient Bounding
//! Sphere", Graphics Gems I) and [`Kdop`], the intersection of `K` slabs `lo ≤ a·p ≤ hi`
//! along fixed axes (Kay and Kajiya 1986, "Ray Tracing Complex Scenes"; 14- and 26-DOPs
//! after Klosowski et al. 1998). [`Guarded`] puts one around an expensive object, so a ray
//! that misses the cheap volume never tests the costly shape.
//!
//! With [`Accuracy::Robust`] (the default) both ray tests are conservative: they never
//! reject a ray that touches the exact volume. They evaluate in f64 (f32 inputs make every
//! product exact) and widen the result by its error bound before rounding outward to f32.
//! [`Accuracy::Fast`] runs the textbook f32 formulas instead (the sphere's `b² − ac`, slabs
//! with only the Ize far-bound widening), which may reject rays that graze the volume;
//! [`tradeoff_table`] counts what that costs. `Exact` is `Robust`.
//!
//! - Sphere: with `f = o − c`, `t = (−f·d ± √(a·Δ)) / a`, `a = d·d`, and the discriminant in
//!   the cancellation-free form of Ray Tracing Gems ch. 7, `Δ = r² − |f − (f·d / a) d|²`.
//! - Slab `k`: `t = (lo_k − a_k·o) / (a_k·d)` and `(hi_k − a_k·o) / (a_k·d)`; the ray is
//!   inside the k-DOP on the intersection of the per-slab intervals.

use glam::Vec3A;
use raycast_core::{
    Aabb, Accuracy, Crossings, CrossingsError, Hit, Intersect, Interval, Ray, SurfaceHit,
    clip_slab, next_down, next_up,
};
use std::fmt::Write as _;

/// Unit roundoff of f64.
const EPS64: f64 = f64::EPSILON * 0.5;

/// A volume with a cheap, conservative ray test.
pub trait Volume {
    /// A box holding the volume.
    fn bounds(&self) -> Aabb;
    /// The part of `range` where `ray` may be inside the volume, or `None` when it misses.
    /// Never `None` for a ray that touches the exact volume.
    fn clip(&self, ray: &Ray, range: Interval) -> Option<Interval>;
    /// True when `p` lies in the closed volume.
    fn contains(&self, p: Vec3A) -> bool;
}

impl Volume for Aabb {
    #[inline]
    fn bounds(&self) -> Aabb {
        *self
    }
    #[inline]
    fn clip(&self, ray: &Ray, range: Interval) -> Option<Interval> {
        self.intersect_ray(ray, range)
    }
    #[inline]
    fn contains(&self, p: Vec3A) -> bool {
        Aabb::contains(self, p)
    }
}

/// `x` as f64 components.
#[inline]
fn f64s(v: Vec3A) -> [f64; 3] {
    [f64::from(v.x), f64::from(v.y), f64::from(v.z)]
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The interval `[lo, hi]` (f64, already widened) rounded outward to f32 and clipped to `range`.
#[inline]
fn outward(lo: f64, hi: f64, range: Interval) -> Option<Interval> {
    let (l, h) = (lo as f32, hi as f32);
    let l = if f64::from(l) > lo { next_down(l) } else { l };
    let h = if f64::from(h) < hi { next_up(h) } else { h };
    let r = range.intersect(Interval::new(l, h));
    (!r.is_empty()).then_some(r)
}

/// A sphere that holds a set of points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundingSphere {
    /// Centre.
    pub center: Vec3A,
    /// Radius (≥ 0).
    pub radius: f32,
    /// Which ray test [`Volume::clip`] runs.
    pub accuracy: Accuracy,
}

impl BoundingSphere {
    /// The sphere of `center` and `radius`, or `None` when either is not finite or the
    /// radius is negative.
    #[must_use]
    pub fn new(center: Vec3A, radius: f32) -> Option<Self> {
        (center.is_finite() && radius.is_finite() && radius >= 0.0).then_some(Self {
            center,
            radius,
            accuracy: Accuracy::Robust,
        })
    }

    /// A small sphere holding every point: Ritter's two passes (an initial sphere on a far
    /// pair, grown by each point outside), or the sphere about the box centre when that is
    /// smaller. The radius is then the f64 distance to the farthest point, rounded up, so
    /// every point lies inside. `None` for no points or a non-finite one.
    #[must_use]
    pub fn from_points(points: &[Vec3A]) -> Option<Self> {
        let first = *points.first()?;
        if !points.iter().all(|p| p.is_finite()) {
            return None;
        }
        // Ritter pass 1: a far pair x → y → z, the sphere on y–z as diameter.
        let farthest = |from: Vec3A| {
            points.iter().copied().max_by(|a, b| {
                a.distance_squared(from)
                    .total_cmp(&b.distance_squared(from))
            })
        };
        let y = farthest(first)?;
        let z = farthest(y)?;
        let (mut c, mut r) = (0.5 * (y + z), 0.5 * y.distance(z));
        // Ritter pass 2: move towards each point outside just far enough to hold it.
        for &p in points {
            let d = p.distance(c);
            if d > r {
                let grown = 0.5 * (r + d);
                c += (p - c) * ((grown - r) / d);
                r = grown;
            }
        }
        let ritter = Self::enclosing(c, points);
        let boxed = Self::enclosing(Aabb::from_points(points.iter().copied()).center(), points);
        Some(if boxed.radius < ritter.radius {
            boxed
        } else {
            ritter
        })
    }

    /// The sphere about `c` through the farthest point, radius rounded up.
    fn enclosing(c: Vec3A, points: &[Vec3A]) -> Self {
        let cd = f64s(c);
        let r2 = points.iter().map(|&p| {
            let p = f64s(p);
            let f = [p[0] - cd[0], p[1] - cd[1], p[2] - cd[2]];
            dot(f, f)
        });
        // Rounded f64 square root: relative error below 2ε₆₄; widen by 4ε₆₄ then round up.
        let r = r2.fold(0.0f64, f64::max).sqrt() * (1.0 + 4.0 * EPS64);
        let r32 = r as f32;
        Self {
            accuracy: Accuracy::Robust,
            center: c,
            radius: if f64::from(r32) < r {
                next_up(r32)
            } else {
                r32
            },
        }
    }

    /// The same sphere with another ray test.
    #[inline]
    #[must_use]
    pub const fn with_accuracy(self, accuracy: Accuracy) -> Self {
        Self { accuracy, ..self }
    }

    /// Textbook f32 test: `t = (−b ± √(b² − ac)) / a` with `b = f·d`, `c = f·f − r²`.
    #[inline]
    fn clip_fast(&self, ray: &Ray, range: Interval) -> Option<Interval> {
        let f = ray.origin - self.center;
        let (a, b, c) = (
            ray.dir.length_squared(),
            f.dot(ray.dir),
            f.length_squared() - self.radius * self.radius,
        );
        let disc = b * b - a * c;
        if !(disc >= 0.0 && a > 0.0) {
            return None;
        }
        let s = disc.sqrt();
        let r = range.intersect(Interval::new((-b - s) / a, (-b + s) / a));
        (!r.is_empty()).then_some(r)
    }

    /// The sphere's box.
    #[inline]
    #[must_use]
    pub fn aabb(&self) -> Aabb {
        let r = Vec3A::splat(self.radius);
        // Centre ± radius rounds; step each corner one ulp out.
        let lo = self.center - r;
        let hi = self.center + r;
        Aabb::new(
            lo.to_array().map(next_down).into(),
            hi.to_array().map(next_up).into(),
        )
    }
}

impl Volume for BoundingSphere {
    #[inline]
    fn bounds(&self) -> Aabb {
        self.aabb()
    }

    fn clip(&self, ray: &Ray, range: Interval) -> Option<Interval> {
        if !ray.is_valid() || range.is_empty() {
            return None;
        }
        if self.accuracy == Accuracy::Fast {
            return self.clip_fast(ray, range);
        }
        let (o, d, c) = (f64s(ray.origin), f64s(ray.dir), f64s(self.center));
        let f = [o[0] - c[0], o[1] - c[1], o[2] - c[2]];
        let a = dot(d, d);
        let tm = -dot(f, d) / a;
        // Ray Tracing Gems ch. 7: Δ = r² − |f + tm·d|², free of the cancellation in b² − 4ac.
        let l = [f[0] + tm * d[0], f[1] + tm * d[1], f[2] + tm * d[2]];
        let r = f64::from(self.radius);
        let (l2, r2) = (dot(l, l), r * r);
        // Each f64 step rounds by ε₆₄; a generous 64ε₆₄ of the magnitudes bounds them all.
        let slack = 64.0 * EPS64 * (r2 + dot(f, f));
        if l2 - r2 > slack {
            return None;
        }
        let half = ((r2 - l2).max(0.0) / a).sqrt();
        let widen = 64.0 * EPS64 * (tm.abs() + half) + (slack / a).sqrt();
        outward(tm - half - widen, tm + half + widen, range)
    }

    #[inline]
    fn contains(&self, p: Vec3A) -> bool {
        let (p, c) = (f64s(p), f64s(self.center));
        let f = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        dot(f, f) <= f64::from(self.radius).powi(2)
    }
}

/// The 13 slab axes k-DOPs are made of, in the order [`Kdop`] takes them: the coordinate
/// axes, the 4 cube diagonals (→ 14-DOP), the 6 face diagonals (→ 26-DOP). Integer
/// components keep every projection `a·p` of f32 points exact in f64.
pub const KDOP_AXES: [[f32; 3]; 13] = [
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 1.0, 1.0],
    [1.0, 1.0, -1.0],
    [1.0, -1.0, 1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, 0.0],
    [1.0, -1.0, 0.0],
    [1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0],
    [0.0, 1.0, 1.0],
    [0.0, 1.0, -1.0],
];

/// A discrete oriented polytope: the intersection of `K` slabs `lo[k] ≤ a_k·p ≤ hi[k]`
/// along the first `K` of [`KDOP_AXES`] (`K` from 3, an AABB, to 13). A `2K`-DOP in the
/// usual naming: see [`Dop14`] and [`Dop26`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kdop<const K: usize> {
    /// Lower slab bounds.
    pub lo: [f32; K],
    /// Upper slab bounds.
    pub hi: [f32; K],
    /// Which ray test [`Volume::clip`] runs.
    pub accuracy: Accuracy,
}

/// 14-DOP: box and cube-diagonal slabs.
pub type Dop14 = Kdop<7>;
/// 26-DOP: box, cube-diagonal and face-diagonal slabs.
pub type Dop26 = Kdop<13>;

impl<const K: usize> Kdop<K> {
    const AXES_IN_RANGE: () = assert!(K >= 3 && K <= 13, "a k-DOP has 3 to 13 slab axes");

    /// The tightest k-DOP holding every point, each bound rounded outward. `None` for no
    /// points or a non-finite one.
    #[must_use]
    pub fn from_points(points: &[Vec3A]) -> Option<Self> {
        let () = Self::AXES_IN_RANGE;
        if points.is_empty() || !points.iter().all(|p| p.is_finite()) {
            return None;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; K], [f64::NEG_INFINITY; K]);
        for &p in points {
            let p = f64s(p);
            let pa = p.map(f64::abs);
            for (k, axis) in KDOP_AXES[..K].iter().enumerate() {
                // A sum of three exact products rounds twice, each time by at most ε₆₄ of
                // the sum of magnitudes.
                let a = f64s(Vec3A::from_array(*axis));
                let (s, e) = (dot(a, p), 2.0 * EPS64 * dot(a.map(f64::abs), pa));
                lo[k] = lo[k].min(s - e);
                hi[k] = hi[k].max(s + e);
            }
        }
        Some(Self {
            accuracy: Accuracy::Robust,
            lo: std::array::from_fn(|k| {
                let l = lo[k];
                let f = l as f32;
                if f64::from(f) > l { next_down(f) } else { f }
            }),
            hi: std::array::from_fn(|k| {
                let h = hi[k];
                let f = h as f32;
                if f64::from(f) < h { next_up(f) } else { f }
            }),
        })
    }
}

impl<const K: usize> Kdop<K> {
    /// The same k-DOP with another ray test.
    #[inline]
    #[must_use]
    pub const fn with_accuracy(self, accuracy: Accuracy) -> Self {
        Self { accuracy, ..self }
    }

    /// f32 slabs as in [`Aabb::intersect_inv`]: projections rounded once per product, the
    /// far bound widened by `1 + 2γ(3)`.
    #[inline]
    fn clip_fast(&self, ray: &Ray, range: Interval) -> Option<Interval> {
        let (mut t0, mut t1) = (range.min, range.max);
        for (k, axis) in KDOP_AXES[..K].iter().enumerate() {
            let a = Vec3A::from_array(*axis);
            let inv = 1.0 / a.dot(ray.dir);
            let po = a.dot(ray.origin);
            (t0, t1) = clip_slab((t0, t1), self.lo[k], self.hi[k], po, inv);
            if t0 > t1 {
                return None;
            }
        }
        Some(Interval::new(t0, t1))
    }
}

impl<const K: usize> Volume for Kdop<K> {
    #[inline]
    fn bounds(&self) -> Aabb {
        Aabb::new(
            Vec3A::new(self.lo[0], self.lo[1], self.lo[2]),
            Vec3A::new(self.hi[0], self.hi[1], self.hi[2]),
        )
    }

    fn clip(&self, ray: &Ray, range: Interval) -> Option<Interval> {
        if !ray.is_valid() || range.is_empty() {
            return None;
        }
        if self.accuracy == Accuracy::Fast {
            return self.clip_fast(ray, range);
        }
        let (o, d) = (f64s(ray.origin), f64s(ray.dir));
        let (ao, ad) = (o.map(f64::abs), d.map(f64::abs));
        let (mut t0, mut t1) = (f64::from(range.min), f64::from(range.max));
        for (k, axis) in KDOP_AXES[..K].iter().enumerate() {
            let a = f64s(Vec3A::from_array(*axis));
            let aa = a.map(f64::abs);
            let (po, pd) = (dot(a, o), dot(a, d));
            // Two roundings in each 3-term sum.
            let (eo, ed) = (2.0 * EPS64 * dot(aa, ao), 2.0 * EPS64 * dot(aa, ad));
            let (lo, hi) = (f64::from(self.lo[k]), f64::from(self.hi[k]));
            if pd.abs() <= ed {
                // Parallel to the slab (to within rounding): inside it or a miss. A ray whose
                // exact a·d is below 2ε₆₄·|a|·|d| would reach the slab only beyond
                // t = 2⁵²·distance/|d|; it is treated as parallel.
                if po + eo < lo || po - eo > hi {
                    return None;
                }
                continue;
            }
            let (mut near, mut far) = ((lo - po) / pd, (hi - po) / pd);
            if pd < 0.0 {
                std::mem::swap(&mut near, &mut far);
            }
            // Error of t = (s − a·o)/(a·d): the numerator's eo, the denominator's relative
            // ed/|a·d|, the division's rounding.
            let err = |t: f64| (eo + t.abs() * ed) / pd.abs() * 1.01 + 4.0 * EPS64 * t.abs();
            t0 = t0.max(near - err(near));
            t1 = t1.min(far + err(far));
            if t0 > t1 {
                return None;
            }
        }
        outward(t0, t1, range)
    }

    #[inline]
    fn contains(&self, p: Vec3A) -> bool {
        let p = f64s(p);
        KDOP_AXES[..K].iter().enumerate().all(|(k, axis)| {
            let s = dot(f64s(Vec3A::from_array(*axis)), p);
            f64::from(self.lo[k]) <= s && s <= f64::from(self.hi[k])
        })
    }
}

/// An expensive shape behind a cheap volume: every query tests the volume first and
/// reaches the shape only for rays that pass it. The shape sees the caller's range
/// unchanged (the volume only rejects), so results equal the bare shape's whenever the
/// volume holds it.
///
/// ```
/// use glam::Vec3A;
/// use raycast_core::{Interval, Intersect, Ray};
/// use raycast_mesh::bvolume::{Dop26, Guarded, SphereChain, Volume};
///
/// let chain = SphereChain::new(Vec3A::ZERO, Vec3A::splat(4.0), 32, 0.1);
/// let guarded = Guarded::new(Dop26::from_points(&chain.hull_points()).unwrap(), chain);
/// // Along the diagonal: a hit. Beside it: the 26-DOP rejects the ray on its own.
/// let along = Ray::new(Vec3A::splat(-1.0), Vec3A::ONE);
/// assert!(guarded.intersect(&along, Interval::POSITIVE).is_some());
/// let beside = Ray::new(Vec3A::new(4.0, 0.0, -1.0), Vec3A::Z);
/// assert!(guarded.volume.clip(&beside, Interval::POSITIVE).is_none());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guarded<V, S> {
    /// The cheap volume; must hold the whole shape.
    pub volume: V,
    /// The expensive shape.
    pub shape: S,
}

impl<V: Volume, S: Intersect> Guarded<V, S> {
    /// `shape` behind `volume` (which must hold it).
    #[inline]
    #[must_use]
    pub const fn new(volume: V, shape: S) -> Self {
        Self { volume, shape }
    }
}

impl<V: Volume, S: Intersect> Intersect for Guarded<V, S> {
    #[inline]
    fn bounds(&self) -> Aabb {
        self.shape.bounds().intersection(self.volume.bounds())
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.volume.clip(ray, range)?;
        self.shape.intersect(ray, range)
    }

    #[inline]
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        self.shape.surface(ray, hit)
    }

    #[inline]
    fn intersect_any(&self, ray: &Ray, range: Interval) -> bool {
        self.volume.clip(ray, range).is_some() && self.shape.intersect_any(ray, range)
    }

    #[inline]
    fn is_closed(&self) -> bool {
        self.shape.is_closed()
    }

    #[inline]
    fn contains(&self, p: Vec3A) -> bool {
        self.volume.contains(p) && self.shape.contains(p)
    }

    #[inline]
    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        if self.volume.clip(ray, range).is_some() {
            self.shape.crossings(ray, range, out)
        } else {
            Ok(())
        }
    }
}

/// The expensive object of [`tradeoff_table`]: a compound of `n` small spheres strung
/// along a diagonal (a rotated, elongated object that axis-aligned volumes fit badly),
/// tested one by one. A test object for volumes: its hits come from the conservative
/// sphere clip, so `t` may lie a few ulps before the exact entry.
#[derive(Clone, Debug)]
pub struct SphereChain {
    centers: Vec<Vec3A>,
    radius: f32,
}

impl SphereChain {
    /// `n` spheres of `radius` evenly spaced from `from` to `to`.
    #[must_use]
    pub fn new(from: Vec3A, to: Vec3A, n: usize, radius: f32) -> Self {
        let step = if n > 1 {
            (to - from) / (n - 1) as f32
        } else {
            Vec3A::ZERO
        };
        Self {
            centers: (0..n).map(|i| from + step * i as f32).collect(),
            radius: radius.abs(),
        }
    }

    /// The corners of every sphere's box: each sphere lies in its box, so any convex
    /// volume holding these points holds the chain.
    #[must_use]
    pub fn hull_points(&self) -> Vec<Vec3A> {
        self.centers
            .iter()
            .flat_map(|&c| Aabb::new(c - self.radius, c + self.radius).corners())
            .collect()
    }
}

impl Intersect for SphereChain {
    fn bounds(&self) -> Aabb {
        Aabb::from_points(self.hull_points())
    }

    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut range = range;
        for (i, &c) in self.centers.iter().enumerate() {
            let s = BoundingSphere {
                center: c,
                radius: self.radius,
                accuracy: Accuracy::Robust,
            };
            // The clip's entry is within rounding of the exact entry point.
            if let Some(span) = s.clip(ray, range) {
                let t = if span.min > range.min {
                    span.min
                } else {
                    span.max
                };
                if range.contains(t) {
                    best = Some(Hit {
                        prim: i as u32,
                        ..Hit::at(t)
                    });
                    range = range.with_max(t);
                }
            }
        }
        best
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let p = ray.at(hit.t);
        let c = self.centers.get(hit.prim as usize).copied().unwrap_or(p);
        let n = (p - c).normalize_or(Vec3A::Z);
        SurfaceHit {
            t: hit.t,
            p,
            p_error: raycast_core::gamma(5) * (p.abs() + self.radius),
            normal: n,
            shading_normal: n,
            uv: hit.uv,
            prim: hit.prim,
            part: 0,
        }
    }
}

/// Deterministic rays (SplitMix64) from a sphere `distance` box diagonals around `b`,
/// aimed at points in `b` grown by half its size: rays near, through and past the object.
fn tradeoff_rays(b: Aabb, n: usize, distance: f32) -> Vec<Ray> {
    let mut s = 0x5EED_u64;
    let mut unit = move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    };
    let (c, e) = (b.center(), b.extent());
    let radius = distance * e.length();
    (0..n)
        .map(|_| {
            let dir = loop {
                let v = Vec3A::new(unit(), unit(), unit()) * 2.0 - 1.0;
                if let Some(v) = v.try_normalize().filter(|_| v.length_squared() <= 1.0) {
                    break v;
                }
            };
            let origin = c + dir * radius;
            let target = c + (Vec3A::new(unit(), unit(), unit()) - 0.5) * e * 2.0;
            Ray::new(origin, target - origin)
        })
        .collect()
}

/// Nanoseconds per call of `f` over `rays`, best of 3 repeats, and how often it was true.
fn time_per_ray(rays: &[Ray], mut f: impl FnMut(&Ray) -> bool) -> (f64, usize) {
    let mut best = f64::INFINITY;
    let mut count = 0;
    for _ in 0..3 {
        let start = std::time::Instant::now();
        count = rays.iter().filter(|r| std::hint::black_box(f(r))).count();
        best = best.min(start.elapsed().as_secs_f64() * 1e9 / rays.len() as f64);
    }
    (best, count)
}

/// Sphere, AABB and k-DOPs (each volume test in both accuracies) around an expensive
/// object, a [`SphereChain`] of 64 spheres along a diagonal, as a Markdown table: the cost
/// of the volume's own test, the share of rays it prunes, the hits it loses (rays the bare
/// object hits but the volume rejects: zero for `robust`), and the time per closest-hit
/// query with the guard, against the bare object's. Two ray sets: origins 2 and 10⁴
/// object sizes away (far origins are where the textbook f32 tests lose precision).
///
/// Timings are wall-clock, best of 3, in whatever profile the caller was built in; the
/// counts are exact over 20,000 fixed rays per set.
#[must_use]
pub fn tradeoff_table() -> String {
    let chain = SphereChain::new(
        Vec3A::new(-4.0, -3.0, -2.0),
        Vec3A::new(4.0, 3.0, 2.0),
        64,
        0.15,
    );
    let pts = chain.hull_points();
    let fallback = BoundingSphere {
        center: Vec3A::ZERO,
        radius: 0.0,
        accuracy: Accuracy::Robust,
    };
    let sphere = BoundingSphere::from_points(&pts).unwrap_or(fallback);
    let aabb = Aabb::from_points(pts.iter().copied());
    let (d14, d26) = (Dop14::from_points(&pts), Dop26::from_points(&pts));
    let mut volumes: Vec<(&str, &str, Box<dyn Volume>)> = vec![("AABB", "robust", Box::new(aabb))];
    for acc in [Accuracy::Fast, Accuracy::Robust] {
        volumes.push((
            "sphere (Ritter)",
            acc.name(),
            Box::new(sphere.with_accuracy(acc)),
        ));
        if let Some(d) = d14 {
            volumes.push(("14-DOP", acc.name(), Box::new(d.with_accuracy(acc))));
        }
        if let Some(d) = d26 {
            volumes.push(("26-DOP", acc.name(), Box::new(d.with_accuracy(acc))));
        }
    }
    volumes.sort_by_key(|v| (v.0, v.1));

    let range = Interval::POSITIVE;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Bounding volumes around a chain of 64 spheres along a diagonal (20,000 rays per set):\n"
    );
    let _ = writeln!(
        out,
        "| rays | volume | accuracy | test ns/ray | pruned % | lost hits | guarded ns/ray | speed-up |"
    );
    let _ = writeln!(out, "|---|---|---|---:|---:|---:|---:|---:|");
    for (set, distance) in [("near", 2.0), ("far", 1e4)] {
        let rays = tradeoff_rays(chain.bounds(), 20_000, distance);
        let n = rays.len() as f64;
        let (bare_ns, hits) = time_per_ray(&rays, |r| chain.intersect(r, range).is_some());
        let _ = writeln!(
            out,
            "| {set} | none ({hits} hits) | - | 0.0 | 0.0 | 0 | {bare_ns:.1} | 1.00 |"
        );
        for (name, acc, v) in &volumes {
            let (test_ns, passed) = time_per_ray(&rays, |r| v.clip(r, range).is_some());
            let guarded =
                |r: &Ray| v.clip(r, range).is_some() && chain.intersect(r, range).is_some();
            let (total_ns, guarded_hits) = time_per_ray(&rays, guarded);
            let pruned = 100.0 * (rays.len() - passed) as f64 / n;
            let lost = hits - guarded_hits;
            let speed_up = bare_ns / total_ns;
            let _ = writeln!(
                out,
                "| {set} | {name} | {acc} | {test_ns:.1} | {pruned:.1} | {lost} | {total_ns:.1} | {speed_up:.2} |"
            );
        }
    }
    out
}
