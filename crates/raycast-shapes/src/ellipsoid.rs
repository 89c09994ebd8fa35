//! Ellipsoid `(x/a)² + (y/b)² + (z/c)² = 1`, a closed solid: the
//! diagonal [`QForm`](crate::quadric) with `M = diag(1/a², 1/b², 1/c²)`, `c = −1`, solved and
//! re-projected as every quadric is (see [`Quadric`](crate::Quadric) for the accuracy table;
//! the hit point's error is the f32 rounding of its coordinates plus `γ64(64)·max(a, b, c)`).

use crate::ShapeError;
use crate::common::{Roots, d3, first_hit, padded, phi_of, positive3};
use crate::quadric::QForm;
use glam::{DVec3, Vec2, Vec3A};
use raycast_core::{
    Aabb, Accuracy, Crossings, CrossingsError, Hit, Intersect, Interval, Ray, SurfaceHit,
};

/// An axis-aligned ellipsoid about the origin; outward normals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    radii: Vec3A,
    form: QForm,
    accuracy: Accuracy,
}

impl Ellipsoid {
    /// The ellipsoid with semi-axes `radii = (a, b, c)`, each finite and `> 0`.
    pub fn new(radii: Vec3A) -> Result<Self, ShapeError> {
        let radii = positive3("radii", radii)?;
        let k = DVec3::ONE / (d3(radii) * d3(radii));
        Ok(Self {
            radii,
            form: QForm::diagonal(k, DVec3::ZERO, -1.0),
            accuracy: Accuracy::default(),
        })
    }

    crate::common::with_accuracy!("ellipsoid");

    /// The semi-axes.
    #[must_use]
    pub const fn radii(&self) -> Vec3A {
        self.radii
    }

    #[inline]
    fn roots(&self, ray: &Ray) -> Roots {
        let mut out = Roots::default();
        self.form.roots(ray, self.accuracy, |_| true, 0, &mut out);
        out
    }
}

impl Intersect for Ellipsoid {
    fn bounds(&self) -> Aabb {
        padded(Aabb::new(-self.radii, self.radii))
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        first_hit(ray, range, || self.roots(ray))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let (p, mut s) = self
            .form
            .surface(ray, hit, f64::from(self.radii.max_element()));
        let q = p / d3(self.radii);
        s.uv = Vec2::new(
            (phi_of(q.x, q.y) / std::f64::consts::TAU) as f32,
            (q.z.clamp(-1.0, 1.0).acos() / std::f64::consts::PI) as f32,
        );
        s
    }

    fn is_closed(&self) -> bool {
        true
    }

    fn contains(&self, p: Vec3A) -> bool {
        self.form.value(d3(p)) <= 0.0
    }

    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        if ray.is_valid() && !range.is_empty() {
            self.form.crossings(ray, &self.roots(ray), range, out);
        }
        CrossingsError::check(out.len())
    }
}
