//! Pinhole perspective and orthographic cameras, in the exact convention of the crate docs:
//! an orthonormal frame `w = normalize(eye − look_at)`, `u = normalize(up × w)`,
//! `v = w × u`, and screen coordinates `sx = 2(i + ½)/W − 1`, `sy = 1 − 2(j + ½)/H`.
//!
//! The frame and the screen mapping are evaluated in f64 and rounded once at the end, so a
//! primary ray is the correctly rounded image of the convention's exact ray (to within an
//! ulp of each component), whatever the image size.

use glam::{DVec3, Vec2, Vec3A};
use raycast_core::Ray;

/// Why a camera cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// A parameter is NaN or infinite.
    #[error("`{0}` must be finite")]
    NotFinite(&'static str),
    /// `eye` and `look_at` coincide: there is no view direction.
    #[error("`eye` and `look_at` coincide")]
    NoViewDirection,
    /// `up` is zero or parallel to the view direction: the frame is undefined.
    #[error("`up` is zero or parallel to the view direction")]
    UpParallel,
    /// A field of view outside `(0°, 180°)`.
    #[error("`fov_y` must lie in (0, 180) degrees (got {0})")]
    FieldOfView(f32),
    /// A non-positive orthographic image height.
    #[error("`height` must be > 0 (got {0})")]
    Height(f32),
}

/// How screen coordinates map to rays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Pinhole at `eye`; `tan_half` is `tan(fov_y / 2)`.
    Perspective {
        /// `tan(fov_y / 2)`.
        tan_half: f64,
    },
    /// Parallel rays along `−w`; `half_height` is half the image height in world units.
    Orthographic {
        /// `height / 2`.
        half_height: f64,
    },
}

/// A camera: an eye, the orthonormal frame `(u, v, w)` and a projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    eye: DVec3,
    u: DVec3,
    v: DVec3,
    w: DVec3,
    projection: Projection,
}

fn finite(v: Vec3A, name: &'static str) -> Result<DVec3, CameraError> {
    if v.is_finite() {
        Ok(DVec3::new(v.x.into(), v.y.into(), v.z.into()))
    } else {
        Err(CameraError::NotFinite(name))
    }
}

impl Camera {
    /// The projections' names as scene files give them: [`Camera::perspective`] and
    /// [`Camera::orthographic`].
    pub const PROJECTIONS: [&'static str; 2] = ["perspective", "orthographic"];

    fn frame(
        eye: Vec3A,
        look_at: Vec3A,
        up: Vec3A,
        projection: Projection,
    ) -> Result<Self, CameraError> {
        let (eye, look_at, up) = (
            finite(eye, "eye")?,
            finite(look_at, "look_at")?,
            finite(up, "up")?,
        );
        let w = (eye - look_at)
            .try_normalize()
            .ok_or(CameraError::NoViewDirection)?;
        // A cross product below 1e-6 of |up| means up is parallel to w within f32 noise.
        let c = up.cross(w);
        if c.length() <= 1e-6 * up.length() {
            return Err(CameraError::UpParallel);
        }
        let u = c.normalize();
        let v = w.cross(u);
        Ok(Self {
            eye,
            u,
            v,
            w,
            projection,
        })
    }

    /// A perspective camera with vertical field of view `fov_y` in degrees, `0 < fov_y < 180`.
    pub fn perspective(
        eye: Vec3A,
        look_at: Vec3A,
        up: Vec3A,
        fov_y: f32,
    ) -> Result<Self, CameraError> {
        if !(fov_y > 0.0 && fov_y < 180.0) {
            return Err(CameraError::FieldOfView(fov_y));
        }
        let tan_half = (f64::from(fov_y).to_radians() * 0.5).tan();
        Self::frame(eye, look_at, up, Projection::Perspective { tan_half })
    }

    /// An orthographic camera whose image spans `height > 0` world units vertically.
    pub fn orthographic(
        eye: Vec3A,
        look_at: Vec3A,
        up: Vec3A,
        height: f32,
    ) -> Result<Self, CameraError> {
        if !(height > 0.0 && height.is_finite()) {
            return Err(CameraError::Height(height));
        }
        Self::frame(
            eye,
            look_at,
            up,
            Projection::Orthographic {
                half_height: f64::from(height) * 0.5,
            },
        )
    }

    /// The same camera with its image mirrored left to right: `u` negated, so the image's
    /// x axis runs along `up × view` instead of `view × up` (pbrt's left-handed camera
    /// space, pbrt-v4 `LookAt`).
    #[must_use]
    pub fn mirrored(self) -> Self {
        Self { u: -self.u, ..self }
    }

    /// The projection.
    #[inline]
    #[must_use]
    pub const fn projection(&self) -> Projection {
        self.projection
    }

    /// The eye position.
    #[inline]
    #[must_use]
    pub fn eye(&self) -> Vec3A {
        self.eye.as_vec3().into()
    }

    /// The frame `(u, v, w)`: right, up and backwards (the camera looks along `−w`).
    #[inline]
    #[must_use]
    pub fn frame_uvw(&self) -> [Vec3A; 3] {
        [
            self.u.as_vec3().into(),
            self.v.as_vec3().into(),
            self.w.as_vec3().into(),
        ]
    }

    /// The ray through the point `(i + offset.x, j + offset.y)` of a `width × height` image
    /// (column `i`, row `j` from the top). `offset = (½, ½)` is the pixel centre, the ray of
    /// `spp = 1`. The direction has unit length.
    #[inline]
    #[must_use]
    pub fn ray(&self, i: u32, j: u32, offset: Vec2, width: u32, height: u32) -> Ray {
        let (w, h) = (f64::from(width), f64::from(height));
        let sx = 2.0 * (f64::from(i) + f64::from(offset.x)) / w - 1.0;
        let sy = 1.0 - 2.0 * (f64::from(j) + f64::from(offset.y)) / h;
        let aspect = w / h;
        let (origin, dir) = match self.projection {
            Projection::Perspective { tan_half } => {
                let d = sx * aspect * tan_half * self.u + sy * tan_half * self.v - self.w;
                (self.eye, d.normalize())
            }
            Projection::Orthographic { half_height } => (
                self.eye + sx * aspect * half_height * self.u + sy * half_height * self.v,
                -self.w,
            ),
        };
        Ray::new(origin.as_vec3().into(), dir.as_vec3().into())
    }

    /// The ray through the centre of pixel `(i, j)`.
    #[inline]
    #[must_use]
    pub fn center_ray(&self, i: u32, j: u32, width: u32, height: u32) -> Ray {
        self.ray(i, j, Vec2::splat(0.5), width, height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3A, b: Vec3A) -> bool {
        (a - b).length() < 1e-6
    }

    #[test]
    fn perspective_centre_and_corner_rays_follow_the_convention() {
        // Looking down −z from (0, 0, 5), fov 90°: tan(45°) = 1.
        let cam =
            Camera::perspective(Vec3A::new(0.0, 0.0, 5.0), Vec3A::ZERO, Vec3A::Y, 90.0).unwrap();
        let [u, v, w] = cam.frame_uvw();
        assert!(close(u, Vec3A::X) && close(v, Vec3A::Y) && close(w, Vec3A::Z));
        // 2×1 image: aspect 2. Pixel (0, 0) centre: sx = −½, sy = 0.
        let r = cam.center_ray(0, 0, 2, 1);
        assert_eq!(r.origin, Vec3A::new(0.0, 0.0, 5.0));
        assert!(close(r.dir, Vec3A::new(-1.0, 0.0, -1.0).normalize()));
        // 4×4 image, top-left pixel: sx = −¾, sy = ¾.
        let r = cam.center_ray(0, 0, 4, 4);
        assert!(close(r.dir, Vec3A::new(-0.75, 0.75, -1.0).normalize()));
        // Bottom-right: sx = ¾, sy = −¾.
        let r = cam.center_ray(3, 3, 4, 4);
        assert!(close(r.dir, Vec3A::new(0.75, -0.75, -1.0).normalize()));
        // Odd size: the centre pixel looks straight ahead.
        let r = cam.center_ray(2, 2, 5, 5);
        assert!(close(r.dir, -Vec3A::Z));
        // The image corner itself (offset 0 at pixel 0): sx = −1, sy = 1.
        let r = cam.ray(0, 0, Vec2::ZERO, 4, 4);
        assert!(close(r.dir, Vec3A::new(-1.0, 1.0, -1.0).normalize()));
    }

    #[test]
    fn a_mirrored_camera_swaps_left_and_right_only() {
        let cam =
            Camera::perspective(Vec3A::new(0.0, 0.0, 5.0), Vec3A::ZERO, Vec3A::Y, 90.0).unwrap();
        let m = cam.mirrored();
        assert_eq!(m.frame_uvw()[0], -cam.frame_uvw()[0]);
        // Top-left of the mirrored image is the top-right of the plain one.
        assert_eq!(m.center_ray(0, 0, 4, 4).dir, cam.center_ray(3, 0, 4, 4).dir);
        assert_eq!(m.center_ray(1, 3, 4, 4).dir, cam.center_ray(2, 3, 4, 4).dir);
    }

    #[test]
    fn perspective_frame_for_a_general_view() {
        let (eye, at, up) = (
            Vec3A::new(3.0, 2.0, 1.0),
            Vec3A::new(-1.0, 0.5, 2.0),
            Vec3A::new(0.0, 1.0, 0.2),
        );
        let cam = Camera::perspective(eye, at, up, 40.0).unwrap();
        let w = (eye - at).normalize();
        let u = up.cross(w).normalize();
        let v = w.cross(u);
        let [cu, cv, cw] = cam.frame_uvw();
        assert!(close(cu, u) && close(cv, v) && close(cw, w));
        let t = (20.0f32).to_radians().tan();
        let (wd, ht) = (640, 480);
        let (i, j) = (17, 401);
        let sx = 2.0 * (i as f32 + 0.5) / wd as f32 - 1.0;
        let sy = 1.0 - 2.0 * (j as f32 + 0.5) / ht as f32;
        let want = (sx * (wd as f32 / ht as f32) * t * u + sy * t * v - w).normalize();
        assert!(close(cam.center_ray(i, j, wd, ht).dir, want));
        assert!((cam.center_ray(i, j, wd, ht).dir.length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn orthographic_centre_and_corner_rays_follow_the_convention() {
        let cam =
            Camera::orthographic(Vec3A::new(0.0, 0.0, 5.0), Vec3A::ZERO, Vec3A::Y, 4.0).unwrap();
        // 4×2 image (aspect 2), top-left centre: sx = −¾, sy = ½ → x = −¾·2·2, y = ½·2.
        let r = cam.center_ray(0, 0, 4, 2);
        assert!(close(r.origin, Vec3A::new(-3.0, 1.0, 5.0)));
        assert_eq!(r.dir, -Vec3A::Z);
        let r = cam.center_ray(3, 1, 4, 2);
        assert!(close(r.origin, Vec3A::new(3.0, -1.0, 5.0)));
        let r = cam.center_ray(1, 1, 3, 3);
        assert!(close(r.origin, Vec3A::new(0.0, 0.0, 5.0)));
        // The corner of the image: x = −aspect·height/2, y = height/2.
        let r = cam.ray(0, 0, Vec2::ZERO, 4, 2);
        assert!(close(r.origin, Vec3A::new(-4.0, 2.0, 5.0)));
    }

    #[test]
    fn degenerate_cameras_are_errors() {
        let e = Vec3A::new(0.0, 0.0, 5.0);
        assert_eq!(
            Camera::perspective(e, e, Vec3A::Y, 40.0),
            Err(CameraError::NoViewDirection)
        );
        assert_eq!(
            Camera::perspective(e, Vec3A::ZERO, Vec3A::Z, 40.0),
            Err(CameraError::UpParallel)
        );
        assert_eq!(
            Camera::perspective(e, Vec3A::ZERO, Vec3A::ZERO, 40.0),
            Err(CameraError::UpParallel)
        );
        assert_eq!(
            Camera::perspective(e, Vec3A::ZERO, Vec3A::Y, 180.0),
            Err(CameraError::FieldOfView(180.0))
        );
        assert!(Camera::perspective(e, Vec3A::ZERO, Vec3A::Y, f32::NAN).is_err());
        assert_eq!(
            Camera::perspective(Vec3A::NAN, Vec3A::ZERO, Vec3A::Y, 40.0),
            Err(CameraError::NotFinite("eye"))
        );
        assert_eq!(
            Camera::orthographic(e, Vec3A::ZERO, Vec3A::Y, 0.0),
            Err(CameraError::Height(0.0))
        );
        assert!(Camera::orthographic(e, Vec3A::ZERO, Vec3A::Y, f32::INFINITY).is_err());
    }

    use proptest::prelude::*;

    fn vec3(scale: f32) -> impl Strategy<Value = Vec3A> {
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0, -3.0f32..3.0)
            .prop_map(move |(x, y, z, e)| Vec3A::new(x, y, z) * scale * 10f32.powf(e))
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(3), ..ProptestConfig::default() })]

        /// Any pixel's ray, expressed in the camera frame, has the screen coordinates of the
        /// convention: `d·u / (−d·w) = sx·aspect·tan(fov/2)`, `d·v / (−d·w) = sy·tan(fov/2)`.
        #[test]
        fn perspective_rays_follow_the_convention_everywhere(
            eye in vec3(1.0), to in vec3(1.0), up in vec3(1.0), fov in 1.0f32..170.0,
            (w, h) in (1u32..4000, 1u32..4000), (fi, fj) in (0.0f64..1.0, 0.0f64..1.0),
        ) {
            let Ok(cam) = Camera::perspective(eye, eye + to, up, fov) else { return Ok(()) };
            let (i, j) = ((fi * f64::from(w)) as u32, (fj * f64::from(h)) as u32);
            let r = cam.center_ray(i, j, w, h);
            prop_assert_eq!(r.origin, eye);
            prop_assert!((r.dir.length() - 1.0).abs() < 1e-6);
            let [u, v, wv] = cam.frame_uvw();
            prop_assert!(u.dot(v).abs() < 1e-6 && u.dot(wv).abs() < 1e-6 && v.dot(wv).abs() < 1e-6);
            let t = (f64::from(fov).to_radians() * 0.5).tan();
            let sx = 2.0 * (f64::from(i) + 0.5) / f64::from(w) - 1.0;
            let sy = 1.0 - 2.0 * (f64::from(j) + 0.5) / f64::from(h);
            let depth = -f64::from(r.dir.dot(wv));
            let (x, y) = (f64::from(r.dir.dot(u)) / depth, f64::from(r.dir.dot(v)) / depth);
            let want_x = sx * f64::from(w) / f64::from(h) * t;
            prop_assert!((x - want_x).abs() <= 1e-5 * (1.0 + want_x.abs()), "x {} vs {}", x, want_x);
            prop_assert!((y - sy * t).abs() <= 1e-5 * (1.0 + (sy * t).abs()), "y {} vs {}", y, sy * t);
        }

        /// Orthographic origins lie on the image plane at the convention's offsets.
        #[test]
        fn orthographic_rays_follow_the_convention_everywhere(
            eye in vec3(1.0), to in vec3(1.0), up in vec3(1.0), height in 0.01f32..100.0,
            (w, h) in (1u32..4000, 1u32..4000), (fi, fj) in (0.0f64..1.0, 0.0f64..1.0),
        ) {
            let Ok(cam) = Camera::orthographic(eye, eye + to, up, height) else { return Ok(()) };
            let (i, j) = ((fi * f64::from(w)) as u32, (fj * f64::from(h)) as u32);
            let r = cam.center_ray(i, j, w, h);
            let [u, v, wv] = cam.frame_uvw();
            prop_assert!((r.dir + wv).length() < 1e-6);
            let sx = 2.0 * (f64::from(i) + 0.5) / f64::from(w) - 1.0;
            let sy = 1.0 - 2.0 * (f64::from(j) + 0.5) / f64::from(h);
            let off = r.origin - eye;
            // f32 rounding of the origin and of the frame: a few ulps of the largest extent.
            let extent = f64::from(eye.length()) + (f64::from(w) / f64::from(h) + 1.0) * f64::from(height);
            let tol = 1e-6 * extent;
            let want_x = sx * f64::from(w) / f64::from(h) * f64::from(height) * 0.5;
            prop_assert!((f64::from(off.dot(u)) - want_x).abs() <= tol, "x");
            prop_assert!((f64::from(off.dot(v)) - sy * f64::from(height) * 0.5).abs() <= tol, "y");
            prop_assert!(f64::from(off.dot(wv)).abs() <= tol, "w");
        }
    }
}
