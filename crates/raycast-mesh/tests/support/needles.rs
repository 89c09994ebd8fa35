//! A closed test mesh of long thin triangles among small ones, which pre-splitting cuts
//! (the pre-split and conformance tests).

use glam::Vec3A;
use raycast_mesh::{MeshData, subdivide};

/// A closed mesh of long thin triangles among small ones: a tetrahedron subdivided
/// `tet_levels` times (small triangles) and, apart from it, a tube 0.1 wide along the
/// diagonal from `(-2, -2, -2)` to `(2, 2, 2)` (`sides` pairs of long triangles from end to
/// end, then the two fan caps' `2 sides`), whose long triangles' boxes are large against
/// the average: the ones pre-splitting cuts.
pub fn needles(sides: u32, tet_levels: u32) -> MeshData {
    let tet = MeshData {
        positions: vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y, Vec3A::Z],
        indices: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        ..MeshData::default()
    };
    let mut data = subdivide(&tet, tet_levels);
    for p in &mut data.positions {
        *p = *p * 0.8 + Vec3A::new(1.5, -1.5, 0.0);
    }
    let (a, b) = (Vec3A::splat(-2.0), Vec3A::splat(2.0));
    let axis = (b - a).normalize();
    let u = axis.cross(Vec3A::X).normalize();
    let v = axis.cross(u);
    let base = data.positions.len() as u32;
    for k in 0..sides {
        let phi = std::f32::consts::TAU * k as f32 / sides as f32;
        let off = 0.05 * (u * phi.cos() + v * phi.sin());
        data.positions.extend([a + off, b + off]);
    }
    let (ca, cb) = (base + 2 * sides, base + 2 * sides + 1);
    data.positions.extend([a, b]);
    for k in 0..sides {
        let (i, j) = (base + 2 * k, base + 2 * ((k + 1) % sides));
        data.indices.extend([[i, j, i + 1], [j, j + 1, i + 1]]);
        data.indices.extend([[ca, j, i], [cb, i + 1, j + 1]]);
    }
    data.name = "needles".into();
    data
}
