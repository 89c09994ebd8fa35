//! Exact printing of failing cases: every f32 as its shortest round-trip decimal and its
//! bit pattern, so a reported case can be pasted back into a test unchanged.

use glam::Vec3A;
use raycast_core::{Interval, Ray, Transform};
use std::fmt;

/// `1.5 (0x3fc00000)`.
#[must_use]
pub fn bits(v: f32) -> String {
    format!("{v:?} ({:#010x})", v.to_bits())
}

/// `[x (0x…), y (0x…), z (0x…)]`.
#[must_use]
pub fn bits3(v: Vec3A) -> String {
    format!("[{}, {}, {}]", bits(v.x), bits(v.y), bits(v.z))
}

/// A ray and an interval, printed with [`bits`]; what failure reports show.
#[derive(Clone, Copy, PartialEq)]
pub struct RayCase {
    /// The ray.
    pub ray: Ray,
    /// The queried interval.
    pub range: Interval,
}

impl fmt::Debug for RayCase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Ray {{ origin: {}, dir: {} }}, Interval {{ min: {}, max: {} }}",
            bits3(self.ray.origin),
            bits3(self.ray.dir),
            bits(self.range.min),
            bits(self.range.max)
        )
    }
}

/// Rust source that rebuilds the case: `Ray::new(Vec3A::new(f32::from_bits(0x…), …), …)`.
#[must_use]
pub fn ray_source(ray: &Ray) -> String {
    let v = |v: Vec3A| {
        format!(
            "Vec3A::new(f32::from_bits({:#010x}), f32::from_bits({:#010x}), f32::from_bits({:#010x}))",
            v.x.to_bits(),
            v.y.to_bits(),
            v.z.to_bits()
        )
    };
    format!("Ray::new({}, {})", v(ray.origin), v(ray.dir))
}

/// Rust source that rebuilds the interval: `Interval::new(f32::from_bits(0x…), …)`.
#[must_use]
pub fn interval_source(range: &Interval) -> String {
    format!(
        "Interval::new(f32::from_bits({:#010x}), f32::from_bits({:#010x}))",
        range.min.to_bits(),
        range.max.to_bits()
    )
}

/// Rust source that rebuilds the transform from its matrix:
/// `Transform::try_from_affine(Affine3A::from_cols_array(&[f32::from_bits(0x…), …]))`
/// (it fails only for a singular matrix, which no run uses).
#[must_use]
pub fn transform_source(xf: &Transform) -> String {
    let cols: Vec<String> = xf
        .matrix()
        .to_cols_array()
        .iter()
        .map(|v| format!("f32::from_bits({:#010x})", v.to_bits()))
        .collect();
    format!(
        "Transform::try_from_affine(Affine3A::from_cols_array(&[{}])).unwrap()",
        cols.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prints_exact_bits() {
        assert_eq!(bits(1.0), "1.0 (0x3f800000)");
        assert_eq!(bits(-0.0), "-0.0 (0x80000000)");
        let c = RayCase {
            ray: Ray::new(Vec3A::ZERO, Vec3A::X),
            range: Interval::POSITIVE,
        };
        assert!(format!("{c:?}").contains("inf (0x7f800000)"));
        assert!(ray_source(&c.ray).contains("f32::from_bits(0x3f800000)"));
        assert_eq!(
            interval_source(&c.range),
            "Interval::new(f32::from_bits(0x00000000), f32::from_bits(0x7f800000))"
        );
        let xf = Transform::translate(glam::Vec3::new(2.0, 0.0, 0.0)).unwrap();
        let src = transform_source(&xf);
        // Twelve entries, the translation's x last but two.
        assert_eq!(src.matches("f32::from_bits").count(), 12, "{src}");
        assert!(src.contains("f32::from_bits(0x40000000), f32::from_bits(0x00000000), f32::from_bits(0x00000000)]"), "{src}");
    }
}
