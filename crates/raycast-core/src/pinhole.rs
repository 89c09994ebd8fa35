//! A pinhole ray generator for tracing a grid of rays without a renderer: the camera of
//! pbrt-v4 §5.1 reduced to its geometry (no film, no lens). Pixel `(x, y)` counts from the
//! top-left corner; its ray passes through the pixel's centre `(x + 0.5, y + 0.5)`.

use crate::Ray;
use glam::Vec3A;

/// Why a [`Pinhole`] cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PinholeError {
    /// `eye`, `target` or `up` is not finite, `eye == target`, or `up` is parallel to the
    /// view direction.
    #[error("pinhole: eye, target and up must be finite, eye ≠ target, up not along the view")]
    BadFrame,
    /// The field of view is not in `(0°, 180°)`, or the image has a zero side.
    #[error("pinhole: the field of view must lie in (0, 180) degrees and both sides be > 0")]
    BadImage,
}

/// Rays from one point through the pixels of a `width × height` image.
///
/// ```
/// use raycast_core::{Pinhole, glam::Vec3A};
/// let cam = Pinhole::look_at(Vec3A::new(0.0, 0.0, -5.0), Vec3A::ZERO, Vec3A::Y, 40.0, 64, 48)?;
/// // The middle of the image looks at the target.
/// let r = cam.ray_through(32.0, 24.0);
/// assert!((r.dir.normalize() - Vec3A::Z).length() < 1e-6);
/// assert_eq!(cam.rays().count(), 64 * 48);
/// # Ok::<(), raycast_core::PinholeError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pinhole {
    eye: Vec3A,
    /// Direction of the top-left corner of the image plane at distance 1.
    corner: Vec3A,
    /// One pixel to the right, and one pixel down, on that plane.
    dx: Vec3A,
    dy: Vec3A,
    width: u32,
    height: u32,
}

impl Pinhole {
    /// A camera at `eye` looking at `target`, `up` pointing up in the image, with a
    /// vertical field of view of `fov_y_deg` degrees over a `width × height` image (square
    /// pixels).
    pub fn look_at(
        eye: Vec3A,
        target: Vec3A,
        up: Vec3A,
        fov_y_deg: f32,
        width: u32,
        height: u32,
    ) -> Result<Self, PinholeError> {
        if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) || width == 0 || height == 0 {
            return Err(PinholeError::BadImage);
        }
        if !(eye.is_finite() && target.is_finite() && up.is_finite()) {
            return Err(PinholeError::BadFrame);
        }
        let forward = (target - eye)
            .try_normalize()
            .ok_or(PinholeError::BadFrame)?;
        let right = forward
            .cross(up)
            .try_normalize()
            .ok_or(PinholeError::BadFrame)?;
        let down = forward.cross(right);
        // Half the image height at distance 1 is tan(fov/2); a pixel is that over height/2.
        let pixel = 2.0 * (0.5 * fov_y_deg.to_radians()).tan() / height as f32;
        let (dx, dy) = (right * pixel, down * pixel);
        let corner = forward - dx * (0.5 * width as f32) - dy * (0.5 * height as f32);
        Ok(Self {
            eye,
            corner,
            dx,
            dy,
            width,
            height,
        })
    }

    /// The image size `(width, height)`.
    #[inline]
    #[must_use]
    pub const fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The ray through the image point `(x, y)` in pixel units from the top-left corner
    /// (`(x + 0.5, y + 0.5)` is the centre of pixel `(x, y)`); its direction is not unit.
    #[inline]
    #[must_use]
    pub fn ray_through(&self, x: f32, y: f32) -> Ray {
        Ray::new(self.eye, self.corner + self.dx * x + self.dy * y)
    }

    /// The ray through the centre of pixel `(x, y)`.
    #[inline]
    #[must_use]
    pub fn ray(&self, x: u32, y: u32) -> Ray {
        self.ray_through(x as f32 + 0.5, y as f32 + 0.5)
    }

    /// Every pixel's ray in row-major order (row 0 first), `width · height` of them.
    pub fn rays(&self) -> impl ExactSizeIterator<Item = Ray> + '_ {
        let w = self.width;
        (0..w as usize * self.height as usize).map(move |i| self.ray(i as u32 % w, i as u32 / w))
    }
}
