//! Axis-aligned box `[min, max]` as a closed solid (the slab method of Kay & Kajiya 1986): per axis
//! `t = (bound − o)/d` in f64 (exact f32 inputs,
//! one rounding), entry = the largest near bound, exit = the smallest far bound. A zero
//! direction component makes its slab the whole line when the origin lies within it
//! (boundary included) and empty otherwise, so no `0·∞` appears. The face a hit lies on is
//! kept in `Hit::data.tag` (`0..6`: −x, +x, −y, +y, −z, +z), its coordinate is set exactly
//! and the other two are clamped into the face and a few ulps off its edges (so a ray
//! spawned into the box from an edge never starts on the adjacent face's plane); the error
//! bound counts the f32 rounding and that move.

use crate::ShapeError;
use crate::common::{Roots, d3, finite3, first_hit, hit_at, hit_point, inset, round_point};
use glam::{Vec2, Vec3A};
use raycast_core::{
    Aabb, Crossing, Crossings, CrossingsError, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit,
};

/// A closed box with outward face normals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    pub(crate) min: Vec3A,
    pub(crate) max: Vec3A,
}

/// `data.tag` of a slab bound that no face set (the line is inside the slab on every axis).
const NO_FACE: u32 = u32::MAX;

impl Cuboid {
    /// The box from `min` to `max` (`min < max` on every axis).
    pub fn new(min: Vec3A, max: Vec3A) -> Result<Self, ShapeError> {
        let min = finite3("min", min)?;
        let max = finite3("max", max)?;
        for i in 0..3 {
            if min[i] >= max[i] {
                return Err(ShapeError::OutOfRange {
                    name: "min",
                    value: min[i],
                    why: "must be less than max on every axis",
                });
            }
        }
        Ok(Self { min, max })
    }

    /// Entry and exit `(t, face)` of the line, or `None` when it misses the box.
    #[inline]
    fn slabs(&self, ray: &Ray) -> Option<((f64, u32), (f64, u32))> {
        let (o, d) = (d3(ray.origin), d3(ray.dir));
        let (lo, hi) = (d3(self.min), d3(self.max));
        let (mut t0, mut f0) = (f64::NEG_INFINITY, NO_FACE);
        let (mut t1, mut f1) = (f64::INFINITY, NO_FACE);
        for axis in 0..3 {
            if d[axis] == 0.0 {
                if o[axis] < lo[axis] || o[axis] > hi[axis] {
                    return None;
                }
                continue;
            }
            let (a, b) = (
                (lo[axis] - o[axis]) / d[axis],
                (hi[axis] - o[axis]) / d[axis],
            );
            // Face 2·axis is the min face, 2·axis + 1 the max face.
            let (near, fnear, far, ffar) = if d[axis] > 0.0 {
                (a, 0, b, 1)
            } else {
                (b, 1, a, 0)
            };
            if near > t0 {
                (t0, f0) = (near, (2 * axis + fnear) as u32);
            }
            if far < t1 {
                (t1, f1) = (far, (2 * axis + ffar) as u32);
            }
        }
        (t0 <= t1).then_some(((t0, f0), (t1, f1)))
    }

    #[inline]
    fn roots(&self, ray: &Ray) -> Roots {
        let mut out = Roots::default();
        if let Some(((t0, f0), (t1, f1))) = self.slabs(ray) {
            out.push(t0, f0);
            out.push(t1, f1);
        }
        out
    }
}

impl Intersect for Cuboid {
    fn bounds(&self) -> Aabb {
        Aabb::new(self.min, self.max)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        first_hit(ray, range, || self.roots(ray))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let face = (hit.data.tag as usize).min(5);
        let (axis, is_max) = (face / 2, face % 2 == 1);
        let (lo, hi) = (d3(self.min), d3(self.max));
        // Snap to the face plane and clamp into the face.
        let mut p64 = hit_point(ray, hit).clamp(lo, hi);
        p64[axis] = if is_max { hi[axis] } else { lo[axis] };
        let (mut p, mut p_error) = round_point(p64, lo.abs().max(hi.abs()).max_element());
        // Off the edges: the neighbouring faces' coordinates moved inside by a few ulps.
        for other in [(axis + 1) % 3, (axis + 2) % 3] {
            let (v, moved) = inset(p[other], self.min[other], self.max[other]);
            p[other] = v;
            p_error[other] += moved;
        }
        let mut normal = Vec3A::ZERO;
        normal[axis] = if is_max { 1.0 } else { -1.0 };
        let rel = (p64 - lo) / (hi - lo);
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal,
            shading_normal: normal,
            uv: Vec2::new(rel[u] as f32, rel[v] as f32),
            prim: NO_PRIM,
            part: 0,
        }
    }

    fn is_closed(&self) -> bool {
        true
    }

    fn contains(&self, p: Vec3A) -> bool {
        self.bounds().contains(p)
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
        for (i, (t, face)) in self.roots(ray).iter().enumerate() {
            if range.contains(t as f32) && face != NO_FACE {
                out.push(Crossing {
                    hit: hit_at(t, face),
                    entering: i == 0,
                });
            }
        }
        CrossingsError::check(out.len())
    }
}
