//! Analytic shapes as area lights: [`SampleShape`] for whole spheres, disks, quads and
//! cuboids.
//!
//! Spheres (pbrt-v4 §6.2.4): by area the
//! point is uniform on the sphere (density `1 / 4πr²`); from a reference point outside, the
//! direction is uniform in the cone the sphere subtends (`sin θ_max = r / d`, density
//! `1 / (2π(1 − cos θ_max))`) and the point is where that direction first meets the sphere,
//! found from the cone angle as pbrt does (no ray cast). Partial spheres are not sampled
//! (zero area, no samples): their clipped surface would need its own warp.
//!
//! Disks (pbrt-v4 §6.4.4, with the hole and the `phi_max` cut): uniform by area, the radius
//! drawn as `√(r_i² + u (r² − r_i²))` and the angle as `u · phi_max`; the density is
//! `1 / area` with `area = phi_max/2 · (r² − r_i²)`. Cuboids: a face picked with probability
//! proportional to its area, then a uniform point on it; the density is `1 / area` of the
//! whole surface. Quads: `c + u.x e_u + u.y e_v`, uniform by area, density `1 / |e_u × e_v|`.
//! Disks, cuboids and quads convert to solid angle by the default of [`SampleShape`].

use crate::{Analytic, Cuboid, Disk, Quad, Sphere};
use glam::{Vec2, Vec3A};
use raycast_core::{Frame, SampleShape, ShapeSample, area_to_solid_angle, uniform_sphere};
use std::f32::consts::{PI, TAU};
use std::sync::Arc;

impl Analytic {
    /// What light sampling aims at when the shape emits: the shape itself for whole
    /// spheres, disks, quads and cuboids (the kinds above); `None` for partial spheres and
    /// the other kinds, which glow where rays find them but are not sampled.
    #[must_use]
    pub fn light_sampler(&self) -> Option<Arc<dyn SampleShape + Send + Sync>> {
        match self {
            Self::Sphere(s) if !s.is_partial() => Some(Arc::new(*s)),
            Self::Disk(d) => Some(Arc::new(*d)),
            Self::Quad(q) => Some(Arc::new(*q)),
            Self::Cuboid(c) => Some(Arc::new(*c)),
            _ => None,
        }
    }
}

impl SampleShape for Sphere {
    fn area(&self) -> f32 {
        if self.is_partial() {
            0.0
        } else {
            4.0 * PI * self.radius() * self.radius()
        }
    }

    fn sample_area(&self, u: Vec2) -> Option<ShapeSample> {
        if self.is_partial() {
            return None;
        }
        let n = uniform_sphere(u);
        Some(ShapeSample {
            p: self.center() + self.radius() * n,
            n,
            pdf: 1.0 / self.area(),
        })
    }

    fn pdf_area(&self, _p: Vec3A, _n: Vec3A) -> f32 {
        if self.is_partial() {
            0.0
        } else {
            1.0 / self.area()
        }
    }

    fn sample_solid_angle(&self, reference: Vec3A, u: Vec2) -> Option<ShapeSample> {
        let to = self.center() - reference;
        let d2 = to.length_squared();
        let r2 = self.radius() * self.radius();
        if self.is_partial() {
            return None;
        }
        if d2 <= r2 * 1.000_1 {
            // Inside (or on) the sphere: every direction sees it; sample by area.
            let s = self.sample_area(u)?;
            let pdf = area_to_solid_angle(s.pdf, reference, s.p, s.n);
            return (pdf > 0.0 && pdf.is_finite()).then_some(ShapeSample { pdf, ..s });
        }
        // Sample the cone of directions the sphere subtends.
        let d = d2.sqrt();
        let sin2_max = r2 / d2;
        let sin_max = sin2_max.sqrt();
        let cos_max = (1.0 - sin2_max).max(0.0).sqrt();
        let one_minus_cos_max = if sin2_max < 0.000_685_23 {
            // 1 − √(1 − x) ≈ x/2 + x²/8 keeps precision for small, far spheres.
            sin2_max / 2.0 + sin2_max * sin2_max / 8.0
        } else {
            1.0 - cos_max
        };
        let cos_theta = 1.0 - u.x * one_minus_cos_max;
        let sin2_theta = (1.0 - cos_theta * cos_theta).max(0.0);
        // The angle α at the centre between −w and the surface point, by the law of sines.
        let cos_alpha =
            sin2_theta / sin_max + cos_theta * (1.0 - sin2_theta / sin2_max).max(0.0).sqrt();
        let sin_alpha = (1.0 - cos_alpha * cos_alpha).max(0.0).sqrt();
        let (sp, cp) = raycast_core::sin_cos_turn(u.y);
        let frame = Frame::from_z(to / d);
        let n = frame.to_world(-Vec3A::new(sin_alpha * cp, sin_alpha * sp, cos_alpha));
        Some(ShapeSample {
            p: self.center() + self.radius() * n,
            n,
            pdf: 1.0 / (TAU * one_minus_cos_max),
        })
    }

    fn pdf_solid_angle(&self, reference: Vec3A, p: Vec3A, n: Vec3A) -> f32 {
        let d2 = (self.center() - reference).length_squared();
        let r2 = self.radius() * self.radius();
        if self.is_partial() {
            return 0.0;
        }
        if d2 <= r2 * 1.000_1 {
            return area_to_solid_angle(self.pdf_area(p, n), reference, p, n);
        }
        let sin2_max = r2 / d2;
        let one_minus_cos_max = if sin2_max < 0.000_685_23 {
            sin2_max / 2.0 + sin2_max * sin2_max / 8.0
        } else {
            1.0 - (1.0 - sin2_max).max(0.0).sqrt()
        };
        1.0 / (TAU * one_minus_cos_max)
    }
}

impl SampleShape for Quad {
    fn area(&self) -> f32 {
        Quad::area(self)
    }

    fn sample_area(&self, u: Vec2) -> Option<ShapeSample> {
        // A quad whose area underflows f32 has no density to give.
        let pdf = self.inv_area();
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        let (eu, ev) = self.edges();
        Some(ShapeSample {
            p: self.corner() + u.x * eu + u.y * ev,
            n: self.normal(),
            pdf,
        })
    }

    fn pdf_area(&self, _p: Vec3A, _n: Vec3A) -> f32 {
        let pdf = self.inv_area();
        if pdf.is_finite() { pdf } else { 0.0 }
    }
}

impl SampleShape for Disk {
    fn area(&self) -> f32 {
        let (r, ri) = (self.radius, self.inner_radius);
        (0.5 * self.phi_max * f64::from(r * r - ri * ri)) as f32
    }

    fn sample_area(&self, u: Vec2) -> Option<ShapeSample> {
        let area = self.area();
        if !(area > 0.0) {
            return None;
        }
        let (r, ri) = (self.radius, self.inner_radius);
        let rho = (ri * ri + u.x * (r * r - ri * ri)).sqrt();
        let (sp, cp) = ((f64::from(u.y) * self.phi_max) as f32).sin_cos();
        Some(ShapeSample {
            p: Vec3A::new(rho * cp, rho * sp, self.height),
            n: Vec3A::Z,
            pdf: 1.0 / area,
        })
    }

    fn pdf_area(&self, _p: Vec3A, _n: Vec3A) -> f32 {
        let area = self.area();
        if area > 0.0 { 1.0 / area } else { 0.0 }
    }
}

impl SampleShape for Cuboid {
    fn area(&self) -> f32 {
        let e = self.max - self.min;
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    fn sample_area(&self, u: Vec2) -> Option<ShapeSample> {
        let area = self.area();
        if !(area > 0.0) {
            return None;
        }
        let e = self.max - self.min;
        // The six faces by axis (the normal's) and side, each pair of area A_k.
        let pair = [e.y * e.z, e.z * e.x, e.x * e.y];
        // Pick a face by u.x scaled to the total, then reuse what is left of u.x.
        let mut x = u.x * area;
        let mut face = 5;
        for k in 0..6 {
            let a = pair[k / 2];
            if x < a {
                face = k;
                break;
            }
            x -= a;
        }
        let (axis, is_max) = (face / 2, face % 2 == 1);
        let a = pair[axis];
        let (v, w) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut p = self.min;
        p[axis] = if is_max {
            self.max[axis]
        } else {
            self.min[axis]
        };
        p[v] = self.min[v] + (x / a).clamp(0.0, 1.0) * e[v];
        p[w] = self.min[w] + u.y * e[w];
        let mut n = Vec3A::ZERO;
        n[axis] = if is_max { 1.0 } else { -1.0 };
        Some(ShapeSample {
            p,
            n,
            pdf: 1.0 / area,
        })
    }

    fn pdf_area(&self, _p: Vec3A, _n: Vec3A) -> f32 {
        let area = self.area();
        if area > 0.0 { 1.0 / area } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use raycast_core::{Intersect, Interval, Ray};

    #[test]
    fn cone_samples_lie_on_the_visible_cap() {
        let s = Sphere::new(Vec3A::new(0.0, 0.0, 5.0), 1.5).unwrap();
        let r = Vec3A::new(0.3, -0.2, 0.0);
        for i in 0..32 {
            for j in 0..32 {
                let u = Vec2::new((i as f32 + 0.5) / 32.0, (j as f32 + 0.5) / 32.0);
                let x = s.sample_solid_angle(r, u).unwrap();
                assert!(((x.p - s.center()).length() - 1.5).abs() < 1e-4);
                // The point faces the reference and a ray toward it hits it first.
                assert!(x.n.dot(r - x.p) >= -1e-4, "{:?}", x);
                let hit = s
                    .intersect(&Ray::new(r, x.p - r), Interval::POSITIVE)
                    .unwrap();
                assert!((hit.t - 1.0).abs() < 2e-3, "{}", hit.t);
                assert_eq!(x.pdf, s.pdf_solid_angle(r, x.p, x.n));
            }
        }
    }

    #[test]
    fn solid_angle_density_integrates_to_one() {
        // ∫ p_ω dω over the cone: p_ω times the cone's solid angle 2π(1 − cos θ_max).
        let s = Sphere::new(Vec3A::ZERO, 1.0).unwrap();
        let r = Vec3A::new(0.0, 0.0, 3.0);
        let cos_max = (1.0f32 - 1.0 / 9.0).sqrt();
        let pdf = s.pdf_solid_angle(r, Vec3A::Z, Vec3A::Z);
        assert!((pdf * TAU * (1.0 - cos_max) - 1.0).abs() < 1e-4);
        // By area: 1 / 4πr².
        assert!((s.pdf_area(Vec3A::Z, Vec3A::Z) * 4.0 * PI - 1.0).abs() < 1e-6);
        let partial = Sphere::partial(Vec3A::ZERO, 1.0, 0.0, 1.0, 360.0).unwrap();
        assert!(partial.sample_area(Vec2::splat(0.5)).is_none());
    }

    /// Disk and cuboid samples lie on the surface, and the cuboid's faces are picked in
    /// proportion to their areas (tolerance: 5 standard errors of 60 000 draws).
    /// Quad samples lie on the quad (a ray down its normal through each finds it there) and
    /// are uniform: their mean is the centre, to 5 standard errors of 40 000 draws.
    #[test]
    fn quad_samples_lie_on_it_uniformly() {
        use raycast_core::{Intersect, Interval, Ray};
        let q = crate::Quad::new(
            Vec3A::new(1.0, -2.0, 0.5),
            Vec3A::new(2.0, 0.0, 1.0),
            Vec3A::new(0.0, 1.5, 0.0),
        )
        .unwrap();
        let (eu, ev) = q.edges();
        let centre = q.corner() + 0.5 * (eu + ev);
        let n = 40_000;
        let mut sum = Vec3A::ZERO;
        for i in 0..n {
            let u = Vec2::new(
                (i as f32 + 0.5) / n as f32,
                ((i * 7919) % n) as f32 / n as f32,
            );
            let s = q.sample_area(u).unwrap();
            assert_eq!(s.n, q.normal());
            assert!((s.pdf * q.area() - 1.0).abs() < 1e-6);
            let ray = Ray::new(s.p + s.n, -s.n);
            let h = q.intersect_surface(&ray, Interval::POSITIVE).unwrap();
            assert!((h.p - s.p).abs().max_element() < 1e-5, "{s:?} {h:?}");
            sum += s.p;
        }
        // A quad too small for an f32 area is not sampled (no infinite density).
        let speck = crate::Quad::new(Vec3A::ZERO, 1e-30 * Vec3A::X, 1e-30 * Vec3A::Y).unwrap();
        assert!(speck.sample_area(Vec2::splat(0.5)).is_none());
        assert_eq!(speck.pdf_area(Vec3A::ZERO, Vec3A::Z), 0.0);
        // Per axis the uniform point's standard deviation is below half the quad's extent.
        let sigma = 0.5 * (eu.abs() + ev.abs()) / (n as f32).sqrt();
        assert!(
            ((sum / n as f32) - centre)
                .abs()
                .cmple(5.0 * sigma + 1e-6)
                .all()
        );
    }

    #[test]
    fn disk_and_cuboid_samples_lie_on_them() {
        let disk = Disk::new(2.0, 0.5, 0.25, 270.0).unwrap();
        let slab = Cuboid::new(Vec3A::new(-1.0, 0.0, 0.0), Vec3A::new(1.0, 0.5, 3.0)).unwrap();
        let n = 60_000;
        let mut per_axis = [0usize; 3];
        for i in 0..n {
            let u = Vec2::new(
                (i as f32 + 0.5) / n as f32,
                ((i * 7919) % n) as f32 / n as f32,
            );
            let s = disk.sample_area(u).unwrap();
            let rho = s.p.truncate().length();
            let phi = s.p.y.atan2(s.p.x).rem_euclid(TAU);
            assert!(
                s.p.z == 0.25 && (0.5 - 1e-5..=2.0 + 1e-5).contains(&rho),
                "{s:?}"
            );
            assert!(phi <= 270f32.to_radians() + 1e-4 && s.n == Vec3A::Z);
            assert!((s.pdf * disk.area() - 1.0).abs() < 1e-6);
            let c = slab.sample_area(u).unwrap();
            let axis = (0..3).find(|&a| c.n[a] != 0.0).unwrap();
            let face = if c.n[axis] > 0.0 {
                slab.bounds().max[axis]
            } else {
                slab.bounds().min[axis]
            };
            assert!(c.p[axis] == face && slab.contains(c.p), "{c:?}");
            per_axis[axis] += 1;
        }
        let e = Vec3A::new(2.0, 0.5, 3.0);
        let pair = [e.y * e.z, e.z * e.x, e.x * e.y];
        let total: f32 = pair.iter().sum();
        for a in 0..3 {
            let p = pair[a] / total;
            let want = p * n as f32;
            let sd = (n as f32 * p * (1.0 - p)).sqrt();
            assert!(
                (per_axis[a] as f32 - want).abs() < 5.0 * sd,
                "axis {a}: {} vs {want}",
                per_axis[a]
            );
        }
        assert!((disk.area() - 0.75 * std::f32::consts::PI * (4.0 - 0.25)).abs() < 1e-4);
        assert!((slab.area() - 2.0 * total).abs() < 1e-5);
    }
}
