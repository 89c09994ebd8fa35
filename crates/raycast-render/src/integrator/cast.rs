//! The ray-casting debug views: `normals` shows the geometric normal as `½(n + 1)`; `cast`
//! shows the diffuse colour scaled by `|n·d|` (a head-light, no shadows).

use crate::Material;
use glam::{Vec3, Vec3A};
use raycast_core::{Ray, SurfaceHit};

/// `½(n + 1)` of the geometric normal.
#[inline]
pub(super) fn normals(hit: &SurfaceHit) -> Vec3 {
    (0.5 * (hit.normal + Vec3A::ONE)).into()
}

/// The base colour times `|n·d̂|`.
#[inline]
pub(super) fn cast(ray: &Ray, hit: &SurfaceHit, m: &Material) -> Vec3 {
    let cos = hit.normal.dot(ray.dir.normalize_or_zero()).abs();
    m.base_color() * cos
}
