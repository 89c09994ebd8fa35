//! Affine transforms with their inverse, for points, vectors, normals, rays and boxes.

use crate::{Aabb, Ray, gamma};
use glam::{Affine3A, EulerRot, Mat3A, Mat4, Quat, Vec3, Vec3A};

/// Why a matrix cannot be a [`Transform`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TransformError {
    /// An entry is NaN or infinite.
    #[error("transform has a NaN or infinite entry")]
    NotFinite,
    /// The linear part has no inverse (zero scale, or collapsed axes).
    #[error("transform is singular (zero scale or collapsed axes)")]
    Singular,
    /// The bottom row of a 4×4 matrix is not `0 0 0 1`.
    #[error("transform is projective: the bottom row must be 0 0 0 1")]
    NotAffine,
    /// A rotation's axis is not a unit vector (glam's `is_normalized`: `|‖a‖² − 1| ≤ 2e-4`).
    #[error("rotation axis is not a unit vector")]
    AxisNotUnit,
}

/// An invertible affine map from a shape's local space to world space, stored with its
/// inverse so that rays go to local space and normals come back without a matrix inverse
/// per query. Normals transform by the inverse transpose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    m: Affine3A,
    inv: Affine3A,
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Self = Self {
        m: Affine3A::IDENTITY,
        inv: Affine3A::IDENTITY,
    };

    /// The transform `m`, checked to be finite and invertible with a finite inverse.
    pub fn try_from_affine(m: Affine3A) -> Result<Self, TransformError> {
        if !m.is_finite() {
            return Err(TransformError::NotFinite);
        }
        let det = m.matrix3.determinant();
        if det == 0.0 || !det.is_finite() {
            return Err(TransformError::Singular);
        }
        let inv = m.inverse();
        if !inv.is_finite() {
            return Err(TransformError::Singular);
        }
        Ok(Self { m, inv })
    }

    /// A 4×4 matrix given as 16 numbers in row-major order (the scene format's `matrix`).
    pub fn try_from_rows(rows: [f32; 16]) -> Result<Self, TransformError> {
        if rows.iter().any(|v| !v.is_finite()) {
            return Err(TransformError::NotFinite);
        }
        if rows[12..] != [0.0, 0.0, 0.0, 1.0] {
            return Err(TransformError::NotAffine);
        }
        let m4 = Mat4::from_cols_array(&rows).transpose();
        Self::try_from_affine(Affine3A::from_mat4(m4))
    }

    /// Scale, then rotate about X, then Y, then Z (degrees), then translate: the scene
    /// format's `{ translate, rotate_deg, scale }`.
    pub fn try_from_srt(
        scale: Vec3,
        rotate_deg: Vec3,
        translate: Vec3,
    ) -> Result<Self, TransformError> {
        let r = rotate_deg * (std::f32::consts::PI / 180.0);
        // Extrinsic X then Y then Z is the matrix Rz·Ry·Rx.
        let rot = Quat::from_euler(EulerRot::ZYX, r.z, r.y, r.x);
        Self::try_from_affine(Affine3A::from_scale_rotation_translation(
            scale, rot, translate,
        ))
    }

    // `translate`, `scale` and `rotate` all return `Result`: each has inputs that give no
    // invertible finite transform (a NaN offset, a zero factor, a zero axis), and a
    // library constructor reports those rather than panicking or storing a NaN inverse.

    /// A translation by `v` (a `Vec3` or, as a [`Ray`]'s fields, a `Vec3A`). Fails on a
    /// non-finite offset.
    pub fn translate(v: impl Into<Vec3>) -> Result<Self, TransformError> {
        let v = v.into();
        if !v.is_finite() {
            return Err(TransformError::NotFinite);
        }
        Ok(Self {
            m: Affine3A::from_translation(v),
            inv: Affine3A::from_translation(-v),
        })
    }

    /// A non-uniform scale. Fails on a zero or non-finite factor.
    pub fn scale(s: impl Into<Vec3>) -> Result<Self, TransformError> {
        Self::try_from_affine(Affine3A::from_scale(s.into()))
    }

    /// A rotation by `deg` degrees about a unit `axis` (`Vec3` or `Vec3A`). Fails on a
    /// non-finite axis or angle, or an axis that is not unit length (it is not
    /// renormalised, so a unit axis gives exactly glam's `Affine3A::from_axis_angle`).
    pub fn rotate(axis: impl Into<Vec3>, deg: f32) -> Result<Self, TransformError> {
        let axis = axis.into();
        if !axis.is_finite() || !deg.is_finite() {
            return Err(TransformError::NotFinite);
        }
        if !axis.is_normalized() {
            return Err(TransformError::AxisNotUnit);
        }
        Self::try_from_affine(Affine3A::from_axis_angle(axis, deg.to_radians()))
    }

    /// The forward (local → world) matrix.
    #[inline]
    #[must_use]
    pub const fn matrix(&self) -> &Affine3A {
        &self.m
    }

    /// The inverse (world → local) transform.
    #[inline]
    #[must_use]
    pub const fn inverse(&self) -> Self {
        Self {
            m: self.inv,
            inv: self.m,
        }
    }

    /// `self ∘ other`: apply `other` first, then `self`.
    #[inline]
    #[must_use]
    pub fn then_after(&self, other: &Self) -> Self {
        Self {
            m: self.m * other.m,
            inv: other.inv * self.inv,
        }
    }

    /// A point, local → world.
    #[inline]
    #[must_use]
    pub fn point(&self, p: Vec3A) -> Vec3A {
        self.m.transform_point3a(p)
    }

    /// A direction, local → world (not renormalised).
    #[inline]
    #[must_use]
    pub fn vector(&self, v: Vec3A) -> Vec3A {
        self.m.transform_vector3a(v)
    }

    /// A normal, local → world, by the inverse transpose (not renormalised).
    #[inline]
    #[must_use]
    pub fn normal(&self, n: Vec3A) -> Vec3A {
        self.inv.matrix3.transpose() * n
    }

    /// A ray, local → world. The direction is not renormalised, so `t` is unchanged.
    #[inline]
    #[must_use]
    pub fn ray(&self, r: &Ray) -> Ray {
        Ray::new(self.point(r.origin), self.vector(r.dir))
    }

    /// A ray, world → local, keeping `t`.
    #[inline]
    #[must_use]
    pub fn inverse_ray(&self, r: &Ray) -> Ray {
        Ray::new(
            self.inv.transform_point3a(r.origin),
            self.inv.transform_vector3a(r.dir),
        )
    }

    /// A point with absolute error `p_error`, local → world, and the error bound of the
    /// result: `(1 + γ(3))·|M|·e + γ(3)·(|M|·|p| + |t|)` (pbrt-v4 §6.8.4).
    #[inline]
    #[must_use]
    pub fn point_with_error(&self, p: Vec3A, p_error: Vec3A) -> (Vec3A, Vec3A) {
        let abs = abs_mat(&self.m.matrix3);
        let err = (1.0 + gamma(3)) * (abs * p_error)
            + gamma(3) * (abs * p.abs() + self.m.translation.abs());
        (self.point(p), err)
    }

    /// A world-space bound on the error that [`Transform::inverse_ray`] adds to an origin
    /// near world point `p`, mapped back to world space: `|M|·γ(3)·(|M⁻¹|·|p| + |t⁻¹|)`.
    ///
    /// A ray spawned at `p` is re-cast in local space after a rounding world → local step;
    /// widening the spawn offset by this much keeps the rounded local origin on the side
    /// of the surface the offset chose (pbrt-v4 instead moves the local origin along `d`,
    /// which changes `t`; this keeps `t` the same in both spaces).
    #[inline]
    #[must_use]
    pub fn inverse_point_error(&self, p: Vec3A) -> Vec3A {
        let local = gamma(3) * (abs_mat(&self.inv.matrix3) * p.abs() + self.inv.translation.abs());
        (1.0 + gamma(3)) * (abs_mat(&self.m.matrix3) * local)
    }

    /// A box holding the transformed box (infinite in, infinite out).
    #[must_use]
    pub fn aabb(&self, b: &Aabb) -> Aabb {
        if b.is_empty() {
            return Aabb::EMPTY;
        }
        if !b.is_finite() {
            return Aabb::INFINITE;
        }
        // Arvo 1990: per axis, the extremes of the rotated extents; padded by the rounding.
        let c = self.point(b.center());
        let half = abs_mat(&self.m.matrix3) * (0.5 * b.extent());
        let pad = gamma(3) * (c.abs() + half);
        Aabb::new(c - half - pad, c + half + pad)
    }
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

fn abs_mat(m: &Mat3A) -> Mat3A {
    Mat3A::from_cols(m.x_axis.abs(), m.y_axis.abs(), m.z_axis.abs())
}

/// `a * b` is [`a.then_after(&b)`](Transform::then_after): apply `b` first, then `a`, as
/// glam's matrix products read (`(a * b).point(p) == a.point(b.point(p))`).
impl std::ops::Mul for Transform {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        self.then_after(&rhs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Transform {
        Transform::try_from_srt(
            Vec3::new(2.0, 0.5, 3.0),
            Vec3::new(30.0, -45.0, 60.0),
            Vec3::new(1.0, -2.0, 3.0),
        )
        .unwrap()
    }

    #[test]
    fn round_trips_points_vectors_and_rays() {
        let t = sample();
        let p = Vec3A::new(0.3, -1.7, 2.2);
        assert!((t.inverse().point(t.point(p)) - p).length() < 1e-5);
        assert!((t.inverse().vector(t.vector(p)) - p).length() < 1e-5);
        let r = Ray::new(p, Vec3A::new(1.0, 2.0, -0.5));
        let back = t.inverse_ray(&t.ray(&r));
        assert!((back.origin - r.origin).length() < 1e-5 && (back.dir - r.dir).length() < 1e-5);
        // t is preserved: the world point at t is the image of the local point at t.
        assert!((t.ray(&r).at(1.7) - t.point(r.at(1.7))).length() < 1e-5);
        let both = t.then_after(&t.inverse());
        assert!((both.point(p) - p).length() < 1e-5);
    }

    #[test]
    fn srt_order_is_scale_then_x_y_z_then_translate() {
        let t = Transform::try_from_srt(
            Vec3::new(2.0, 1.0, 1.0),
            Vec3::new(0.0, 0.0, 90.0),
            Vec3::new(0.0, 0.0, 5.0),
        )
        .unwrap();
        // x scaled to 2, then rotated 90° about z to +y, then lifted by 5.
        assert!((t.point(Vec3A::X) - Vec3A::new(0.0, 2.0, 5.0)).length() < 1e-6);
        // X before Y: rotating +y by 90° about x gives +z, then 90° about y gives +x.
        let t = Transform::try_from_srt(Vec3::ONE, Vec3::new(90.0, 90.0, 0.0), Vec3::ZERO).unwrap();
        assert!((t.point(Vec3A::Y) - Vec3A::X).length() < 1e-6);
    }

    #[test]
    fn rows_are_row_major() {
        let t = Transform::try_from_rows([
            1.0, 0.0, 0.0, 4.0, //
            0.0, 2.0, 0.0, 5.0, //
            0.0, 0.0, 1.0, 6.0, //
            0.0, 0.0, 0.0, 1.0,
        ])
        .unwrap();
        assert_eq!(t.point(Vec3A::ONE), Vec3A::new(5.0, 7.0, 7.0));
        let mut proj = [0.0; 16];
        proj[0] = 1.0;
        proj[5] = 1.0;
        proj[10] = 1.0;
        proj[14] = 1.0;
        assert_eq!(
            Transform::try_from_rows(proj),
            Err(TransformError::NotAffine)
        );
    }

    #[test]
    fn normals_stay_perpendicular_under_non_uniform_scale() {
        let t = sample();
        let (a, b) = (Vec3A::new(1.0, 0.2, -0.4), Vec3A::new(-0.3, 1.0, 0.5));
        let n = a.cross(b);
        let nw = t.normal(n);
        assert!(nw.dot(t.vector(a)).abs() < 1e-5 * nw.length() * t.vector(a).length());
        assert!(nw.dot(t.vector(b)).abs() < 1e-5 * nw.length() * t.vector(b).length());
    }

    #[test]
    fn bad_matrices_are_errors() {
        assert_eq!(
            Transform::scale(Vec3::new(1.0, 0.0, 1.0)),
            Err(TransformError::Singular)
        );
        assert_eq!(
            Transform::scale(Vec3::new(1.0, f32::INFINITY, 1.0)),
            Err(TransformError::NotFinite)
        );
        assert_eq!(
            Transform::translate(Vec3::new(0.0, f32::NAN, 0.0)),
            Err(TransformError::NotFinite)
        );
        assert_eq!(
            Transform::rotate(Vec3::Z, f32::INFINITY),
            Err(TransformError::NotFinite)
        );
        assert_eq!(
            Transform::rotate(Vec3::ZERO, 30.0),
            Err(TransformError::AxisNotUnit)
        );
        assert_eq!(
            Transform::rotate(Vec3::new(1.0, 1.0, 0.0), 30.0),
            Err(TransformError::AxisNotUnit)
        );
        // Valid inputs of all three succeed, and a unit axis is used as given.
        assert!(Transform::translate(Vec3::new(1e30, -2.0, 0.0)).is_ok());
        assert!(Transform::scale(Vec3::new(1e-3, 2.0, -1.0)).is_ok());
        let r = Transform::rotate(Vec3::Y, 30.0).unwrap();
        assert_eq!(
            *r.matrix(),
            Affine3A::from_axis_angle(Vec3::Y, 30f32.to_radians())
        );
        assert_eq!(
            Transform::try_from_srt(Vec3::ONE, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::ZERO),
            Err(TransformError::NotFinite)
        );
    }

    #[test]
    fn aabb_holds_transformed_corners() {
        let t = sample();
        let b = Aabb::new(Vec3A::new(-1.0, 0.0, 2.0), Vec3A::new(3.0, 1.0, 2.5));
        let tb = t.aabb(&b);
        for c in b.corners() {
            assert!(tb.contains(t.point(c)));
        }
        assert_eq!(t.aabb(&Aabb::INFINITE), Aabb::INFINITE);
        assert!(t.aabb(&Aabb::EMPTY).is_empty());
    }

    #[test]
    fn point_error_bounds_the_f64_result() {
        let t = Transform::try_from_srt(
            Vec3::splat(1.3),
            Vec3::new(10.0, 20.0, 30.0),
            Vec3::splat(1e5),
        )
        .unwrap();
        let p = Vec3A::new(123.456, -7.89, 1e3);
        let (pw, err) = t.point_with_error(p, Vec3A::ZERO);
        let m = glam::DAffine3::from_mat4(Mat4::from(*t.matrix()).as_dmat4());
        let exact = m.transform_point3(glam::DVec3::new(p.x.into(), p.y.into(), p.z.into()));
        for i in 0..3 {
            assert!((f64::from(pw[i]) - exact[i]).abs() <= f64::from(err[i]));
        }
    }
}
