//! Bounding volumes other than boxes (the usual alternatives are oriented boxes, k-DOPs and
//! spheres; this module has the last two): [`BoundingSphere`] (Ritter 1990, "An Efficient Bounding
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
//! `cargo xtask tradeoff bvolume` counts what that costs. `Exact` is `Robust`.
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
/// use raycast_mesh::Triangle;
/// use raycast_mesh::bvolume::{Dop26, Guarded, Volume};
///
/// // A thin triangle along the diagonal (a cheap stand-in for an expensive shape).
/// let (a, b, c) = (Vec3A::ZERO, Vec3A::splat(4.0), Vec3A::new(0.1, 0.0, 0.0));
/// let guarded = Guarded::new(Dop26::from_points(&[a, b, c]).unwrap(), Triangle::new(a, b, c));
/// // Through the triangle: a hit. Beside it: the 26-DOP rejects the ray on its own.
/// let along = Ray::new(Vec3A::new(1.02, 1.0, -1.0), Vec3A::Z);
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
