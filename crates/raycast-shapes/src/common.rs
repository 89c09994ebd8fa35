//! Shared numerics of the analytic shapes: parameter checks, the textbook quadratic solver
//! (the stable one, pbrt-v4 §6.8.5 / Haines et al., *Ray Tracing Gems* ch. 7, is in
//! `raycast_core::roots`), sorted root lists, the `phi` test of partial shapes and f64 → f32 point rounding
//! with an exact error bound.

use crate::ShapeError;
use glam::{DVec3, Vec3A};
/// The stable quadratic and the guarded Newton step live in `raycast_core::roots`, shared
/// with the fluid isosurfaces.
pub(crate) use raycast_core::roots::{newton_step, quadratic_stable};
use raycast_core::{
    Aabb, Crossing, Crossings, CrossingsError, Hit, Interval, Ray, gamma, gamma_f64,
};
use std::f64::consts::TAU;

/// Fails with [`ShapeError::NotFinite`] unless `v` is finite.
#[inline]
pub(crate) fn finite(name: &'static str, v: f32) -> Result<f32, ShapeError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ShapeError::NotFinite(name))
    }
}

/// Fails unless every component of `v` is finite.
#[inline]
pub(crate) fn finite3(name: &'static str, v: Vec3A) -> Result<Vec3A, ShapeError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ShapeError::NotFinite(name))
    }
}

/// Fails unless `v` is finite and `> 0`.
#[inline]
pub(crate) fn positive(name: &'static str, v: f32) -> Result<f32, ShapeError> {
    if finite(name, v)? > 0.0 {
        Ok(v)
    } else {
        Err(ShapeError::NotPositive(name, v))
    }
}

/// Fails unless every component of `v` is finite and `> 0`.
pub(crate) fn positive3(name: &'static str, v: Vec3A) -> Result<Vec3A, ShapeError> {
    for c in v.to_array() {
        if !c.is_finite() {
            return Err(ShapeError::NotFinite(name));
        }
        if c <= 0.0 {
            return Err(ShapeError::NotPositive(name, c));
        }
    }
    Ok(v)
}

/// `phi_max` in degrees, checked to lie in `(0, 360]`, returned in radians (f64).
pub(crate) fn phi_max(deg: f32) -> Result<f64, ShapeError> {
    finite("phi_max", deg)?;
    if !(deg > 0.0 && deg <= 360.0) {
        return Err(ShapeError::OutOfRange {
            name: "phi_max",
            value: deg,
            why: "must lie in (0, 360] degrees",
        });
    }
    Ok(if deg == 360.0 {
        TAU
    } else {
        f64::from(deg).to_radians()
    })
}

/// Checks `lo < hi` for a z range.
pub(crate) fn z_range(lo: f32, hi: f32) -> Result<(f32, f32), ShapeError> {
    finite("z_min", lo)?;
    finite("z_max", hi)?;
    if lo < hi {
        Ok((lo, hi))
    } else {
        Err(ShapeError::OutOfRange {
            name: "z_min",
            value: lo,
            why: "must be less than z_max",
        })
    }
}

/// The clip of a partial shape (pbrt-v4 §6.2–6.3): kept where `z_min ≤ z ≤ z_max` (tested
/// on the f32 rounding of `z`) and `phi ≤ phi_max`; also maps points to `(u, v)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Clip {
    pub(crate) z_min: f32,
    pub(crate) z_max: f32,
    /// In radians, in `(0, 2π]`.
    pub(crate) phi_max: f64,
}

impl Clip {
    /// The clip of the checked z range `(z_min, z_max)` and `phi_max` degrees, checked by
    /// [`phi_max`].
    #[inline]
    pub(crate) fn new((z_min, z_max): (f32, f32), phi_max_deg: f32) -> Result<Self, ShapeError> {
        Ok(Self {
            z_min,
            z_max,
            phi_max: phi_max(phi_max_deg)?,
        })
    }

    /// True when `p` lies in the z range and the phi range.
    #[inline]
    pub(crate) fn keep(&self, p: DVec3) -> bool {
        let z = p.z as f32;
        z >= self.z_min && z <= self.z_max && in_phi(p.x, p.y, self.phi_max)
    }

    /// `u = phi / phi_max` of `p`.
    #[inline]
    pub(crate) fn u(&self, p: DVec3) -> f32 {
        (phi_of(p.x, p.y) / self.phi_max) as f32
    }

    /// `v = (z − z_min) / (z_max − z_min)`.
    #[inline]
    pub(crate) fn v(&self, z: f64) -> f32 {
        ((z - f64::from(self.z_min)) / f64::from(self.z_max - self.z_min)) as f32
    }
}

/// The box `[−x, x] × [−y, y] × [z_min, z_max]` of a shape about the z axis, [`padded`].
#[inline]
pub(crate) fn axis_box(x: f32, y: f32, z_min: f32, z_max: f32) -> Aabb {
    padded(Aabb::new(
        Vec3A::new(-x, -y, z_min),
        Vec3A::new(x, y, z_max),
    ))
}

/// The `with_accuracy` builder of a shape with an `accuracy: Accuracy` field, documented as
/// "The same `$what` solved with `accuracy`."
macro_rules! with_accuracy {
    ($what:literal) => {
        #[doc = concat!("The same ", $what, " solved with `accuracy`.")]
        #[must_use]
        pub const fn with_accuracy(mut self, accuracy: Accuracy) -> Self {
            self.accuracy = accuracy;
            self
        }
    };
}
pub(crate) use with_accuracy;

/// `from_accuracy` and `Default` (= `ROBUST`) of a config type with the presets `FAST`,
/// `ROBUST` and `EXACT`.
macro_rules! accuracy_presets {
    ($config:ty) => {
        impl $config {
            /// The preset for `accuracy`.
            #[must_use]
            pub const fn from_accuracy(accuracy: Accuracy) -> Self {
                match accuracy {
                    Accuracy::Fast => Self::FAST,
                    Accuracy::Robust => Self::ROBUST,
                    Accuracy::Exact => Self::EXACT,
                }
            }
        }

        impl Default for $config {
            fn default() -> Self {
                Self::ROBUST
            }
        }
    };
}
pub(crate) use accuracy_presets;

/// `atan2(y, x)` taken in `[0, 2π)`.
#[inline]
pub(crate) fn phi_of(x: f64, y: f64) -> f64 {
    let phi = y.atan2(x);
    if phi < 0.0 { phi + TAU } else { phi }
}

/// The phi test of partial shapes: true when `phi(x, y) ≤ phi_max` (always for a full turn).
#[inline]
pub(crate) fn in_phi(x: f64, y: f64, phi_max: f64) -> bool {
    phi_max >= TAU || phi_of(x, y) <= phi_max
}

/// The f32 ulp of 1 (`2⁻²³`).
pub(crate) const ULP: f32 = f32::EPSILON;

/// `DVec3` of a `Vec3A` (exact).
#[inline]
pub(crate) fn d3(v: Vec3A) -> DVec3 {
    v.as_dvec3()
}

/// The ray parameter stored in a [`Hit`] as the pair `t + data.t_lo` (double-f32, see
/// [`Hit::at_f64`]), on piece `part` of the shape (`data.tag`), so the surface record
/// rebuilds the f64 root.
#[inline]
pub(crate) fn hit_at(t: f64, part: u32) -> Hit {
    Hit::at_f64(t, part)
}

/// The f64 root a [`hit_at`] hit stands for.
#[inline]
pub(crate) fn hit_t(hit: &Hit) -> f64 {
    hit.t_f64()
}

/// Piece tags (`Hit::data.tag`) of the capped solids of revolution: cylinder, cone and
/// paraboloid.
pub(crate) const SIDE: u32 = 0;
pub(crate) const BOTTOM: u32 = 1;
pub(crate) const TOP: u32 = 2;

/// The solid of a capped quadric of revolution (cylinder, cone, paraboloid): the side
/// `f = 0` of `form` between the caps of `clip`, whose outward normal is `outward · ∇f`
/// (`outward` is ±1). One definition of what such a shape's `is_closed`, `contains` and
/// `crossings` answer.
pub(crate) struct CappedSolid<'a> {
    pub(crate) clip: &'a Clip,
    pub(crate) form: &'a crate::quadric::QForm,
    pub(crate) closed: bool,
    pub(crate) outward: f64,
}

impl CappedSolid<'_> {
    /// Capped and uncut.
    pub(crate) fn is_closed(&self) -> bool {
        self.closed && self.clip.phi_max >= TAU
    }

    /// Inside: between the caps and on the inner side of the surface (`outward · f ≤ 0`).
    pub(crate) fn contains(&self, p: Vec3A) -> bool {
        self.is_closed()
            && p.z >= self.clip.z_min
            && p.z <= self.clip.z_max
            && self.outward * self.form.value(d3(p)) <= 0.0
    }

    /// The crossings in `range` from the shape's sorted `roots` (see [`capped_crossings`]):
    /// a side root enters against the outward normal.
    pub(crate) fn crossings(
        &self,
        roots: &Roots,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        let out_is_grad = self.outward > 0.0;
        capped_crossings(
            roots,
            ray,
            range,
            |p, d| self.outward * self.form.grad(p).dot(d) < 0.0,
            // Inside is where `outward · f < 0`.
            self.form
                .negative_between(d3(ray.dir))
                .map(|neg| neg == out_is_grad),
            out,
        )
    }
}

/// The crossings in `range` of a capped solid of revolution from its sorted `roots`: the
/// bottom cap (at `z_min`) is entered going up and the top cap going down. When the side has
/// two roots and `first_side_enters` is known (the sign of the ray's quadratic, see
/// `QForm::negative_between`), the first enters as it says and the second does the
/// opposite: two roots of one quadratic always alternate, and at a tangent touch (a double
/// root) `∇f·d` is zero up to rounding. Otherwise a side root enters where
/// `side_enters(p, d)` says.
fn capped_crossings(
    roots: &Roots,
    ray: &Ray,
    range: Interval,
    side_enters: impl Fn(DVec3, DVec3) -> bool,
    first_side_enters: Option<bool>,
    out: &mut Crossings,
) -> Result<(), CrossingsError> {
    if !ray.is_valid() || range.is_empty() {
        return Ok(());
    }
    let (o, d) = (d3(ray.origin), d3(ray.dir));
    let pair = first_side_enters.filter(|_| roots.iter().filter(|r| r.1 == SIDE).count() == 2);
    let mut sides = 0;
    for (t, part) in roots.iter() {
        if part == SIDE {
            sides += 1;
        }
        if range.contains(t as f32) {
            let entering = match part {
                SIDE => match pair {
                    Some(first) => first == (sides == 1),
                    None => side_enters(o + t * d, d),
                },
                BOTTOM => d.z > 0.0,
                _ => d.z < 0.0,
            };
            out.push(Crossing {
                hit: hit_at(t, part),
                entering,
            });
        }
    }
    CrossingsError::check(out.len())
}

/// `o + t·d` in f64 with the f64 root of `hit`.
#[inline]
pub(crate) fn hit_point(ray: &Ray, hit: &Hit) -> DVec3 {
    d3(ray.origin) + hit_t(hit) * d3(ray.dir)
}

/// Rounds an f64 surface point to f32 and bounds its error: the rounding itself (computed
/// exactly, the f64 difference of two nearby numbers is exact), plus `γ64(64)·scale` for the
/// f64 arithmetic that produced `p` (a few dozen roundings of numbers below `scale`), plus
/// `2⁻³⁰|p|` (a margin of 1/64 ulp, so that checkers evaluating the surface in f64 with their
/// own rounding still find the true point inside), plus the smallest normal f32 so that even
/// an exact point on a coordinate plane gets a non-zero offset from
/// [`raycast_core::offset_ray_origin`].
pub(crate) fn round_point(p: DVec3, scale: f64) -> (Vec3A, Vec3A) {
    let pf = p.as_vec3a();
    let f64_err = gamma_f64(64) * scale.abs();
    let err = (pf.as_dvec3() - p).abs() + DVec3::splat(f64_err) + p.abs() * 2f64.powi(-30);
    // Round the bound up: one f32 rounding of a positive number, undone by (1 + γ(1)).
    let err = err.as_vec3a() * (1.0 + gamma(1)) + Vec3A::splat(f32::MIN_POSITIVE);
    (pf, err)
}

/// Coordinate `v` of a surface point moved inside `[lo, hi]` by at least 4 ulps of the
/// bounds' magnitude (to the middle when the range is narrower than that), and the distance
/// moved (rounded up), to add to the point's error bound.
///
/// Shapes with creases keep their points off the neighbouring face this way: the offset of
/// a spawned ray follows the normal of the face that was hit only, so a point left exactly
/// on an edge would start a ray that is meant to go into the solid on the plane of the
/// adjacent face, where it may enter again at `t = 0` (see the `raycast-testkit`
/// conformance docs, "Self-hits at creases").
#[inline]
pub(crate) fn inset(v: f32, lo: f32, hi: f32) -> (f32, f32) {
    let m = 4.0 * ULP * lo.abs().max(hi.abs()) + f32::MIN_POSITIVE;
    let (a, b) = (lo + m, hi - m);
    let w = if a <= b {
        v.clamp(a, b)
    } else {
        lo + 0.5 * (hi - lo)
    };
    (w, (w - v).abs() * (1.0 + gamma(1)))
}

/// [`inset`] for the side of a capped solid of revolution: the side's coordinate `z` is
/// kept off the ends `lo` (`caps.0`) and `hi` (`caps.1`) that carry a cap only (a cone's apex
/// and a paraboloid's vertex have no crease to keep off). Returns the new `z` and the
/// distance moved, rounded up.
#[inline]
pub(crate) fn inset_capped(z: f32, lo: f32, hi: f32, caps: (bool, bool)) -> (f32, f32) {
    let (w, moved) = inset(z, lo, hi);
    if (w > z && !caps.0) || (w < z && !caps.1) {
        (z, 0.0)
    } else {
        (w, moved)
    }
}

/// A cap point `p` (on the plane of a cap of rim radius `r` about the z axis) pulled inside
/// the rim by 4 ulps of `r`, its error bound `p_error` widened by the move: as a cuboid keeps
/// its points off its edges, a cap point on or outside the side, spawned inward along the
/// cap's −normal, would start outside the solid and enter the side again at `t ≈ 0`.
pub(crate) fn inside_rim(p: &mut Vec3A, p_error: &mut Vec3A, r: f64) {
    let inner = r - 4.0 * f64::from(ULP) * r;
    let rho = f64::from(p.x).hypot(f64::from(p.y));
    if rho > inner {
        let before = *p;
        let k = inner / rho;
        p.x = (f64::from(p.x) * k) as f32;
        p.y = (f64::from(p.y) * k) as f32;
        *p_error += (*p - before).abs() * (1.0 + gamma(1));
    }
    // The f32 rounding of the scaled point may still lie outside: step towards the axis.
    let r2 = inner * inner;
    for _ in 0..4 {
        if f64::from(p.x).powi(2) + f64::from(p.y).powi(2) <= r2 {
            break;
        }
        let before = *p;
        p.x = toward_zero(p.x);
        p.y = toward_zero(p.y);
        *p_error += (*p - before).abs();
    }
}

/// The f32 one ulp closer to zero than `v` (zero stays).
#[inline]
fn toward_zero(v: f32) -> f32 {
    if v > 0.0 {
        v.next_down()
    } else if v < 0.0 {
        v.next_up()
    } else {
        v
    }
}

/// `b` widened by `γ(4)` of its corners' magnitudes, so the f32 rounding of a surface point
/// never leaves it.
#[inline]
pub(crate) fn padded(b: Aabb) -> Aabb {
    b.expand(gamma(4) * b.min.abs().max(b.max.abs()) + Vec3A::splat(f32::MIN_POSITIVE))
}

/// Up to four candidate roots, ascending, NaN-free.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Roots {
    t: [f64; 4],
    part: [u32; 4],
    n: usize,
}

impl Roots {
    /// Adds root `t` on surface part `part` (kept only when finite), keeping the list sorted.
    #[inline]
    pub(crate) fn push(&mut self, t: f64, part: u32) {
        if !t.is_finite() || self.n == 4 {
            return;
        }
        let mut i = self.n;
        while i > 0 && self.t[i - 1] > t {
            self.t[i] = self.t[i - 1];
            self.part[i] = self.part[i - 1];
            i -= 1;
        }
        self.t[i] = t;
        self.part[i] = part;
        self.n += 1;
    }

    /// How many roots.
    #[inline]
    pub(crate) const fn len(&self) -> usize {
        self.n
    }

    /// The roots, ascending, with their parts.
    #[inline]
    pub(crate) fn iter(&self) -> impl Iterator<Item = (f64, u32)> + '_ {
        self.t[..self.n]
            .iter()
            .copied()
            .zip(self.part[..self.n].iter().copied())
    }

    /// The first root whose f32 value lies in `range`, as a hit.
    #[inline]
    pub(crate) fn first_in(&self, range: Interval) -> Option<Hit> {
        self.iter()
            .find(|(t, _)| range.contains(*t as f32))
            .map(|(t, part)| hit_at(t, part))
    }
}

/// The `intersect` of a root-listing shape: a miss for an invalid ray or an empty range,
/// else the first of `roots()` in `range`.
#[inline]
pub(crate) fn first_hit(ray: &Ray, range: Interval, roots: impl FnOnce() -> Roots) -> Option<Hit> {
    if !ray.is_valid() || range.is_empty() {
        return None;
    }
    roots().first_in(range)
}

/// Roots of `a t² + 2 h t + c = 0` by the textbook formula in f32, `(-h ± √(h² − ac)) / a`
/// (pushed to `out`; a linear equation when `a = 0`).
#[inline]
pub(crate) fn quadratic_naive(
    a: f32,
    h: f32,
    c: f32,
    mut keep: impl FnMut(f64) -> Option<u32>,
    out: &mut Roots,
) {
    if a == 0.0 {
        let t = f64::from(-c / (2.0 * h));
        if let Some(p) = keep(t) {
            out.push(t, p);
        }
        return;
    }
    let disc = h * h - a * c;
    if !(disc >= 0.0) {
        return;
    }
    let s = disc.sqrt();
    for t in [(-h - s) / a, (-h + s) / a] {
        let t = f64::from(t);
        if let Some(p) = keep(t) {
            out.push(t, p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_stay_sorted_and_drop_nan() {
        let mut r = Roots::default();
        for t in [3.0, f64::NAN, 1.0, 2.0, f64::INFINITY, 0.5] {
            r.push(t, 0);
        }
        let ts: Vec<f64> = r.iter().map(|(t, _)| t).collect();
        assert_eq!(ts, vec![0.5, 1.0, 2.0, 3.0]);
    }

    #[test]
    fn phi_range_checks() {
        assert!(phi_max(0.0).is_err() && phi_max(361.0).is_err() && phi_max(f32::NAN).is_err());
        assert_eq!(phi_max(360.0).unwrap(), TAU);
        assert!((phi_of(0.0, -1.0) - 1.5 * std::f64::consts::PI).abs() < 1e-15);
        assert!(in_phi(1.0, 0.0, 0.1) && !in_phi(0.0, 1.0, 0.1));
    }

    #[test]
    fn rounded_point_bounds_its_error() {
        let p = DVec3::new(1e7 + 0.3, -1e-20, 0.1);
        let (pf, e) = round_point(p, 1e7);
        for i in 0..3 {
            assert!((f64::from(pf[i]) - p[i]).abs() <= f64::from(e[i]));
        }
    }
}
