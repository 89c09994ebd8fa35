//! Deterministic midpoint subdivision (Loop's 1:4 split without smoothing): each triangle
//! `abc` becomes `(a, ab, ca)`, `(ab, b, bc)`, `(ca, bc, c)`, `(ab, bc, ca)` with one new
//! vertex `(p + q)·0.5` per edge, shared by both triangles on it. The surface is unchanged
//! (the benchmarks use it to grow the 75k bunny to 1.2M triangles without committing files),
//! closed meshes stay closed, and any program doing the same f32 arithmetic gets the same
//! vertices.
use std::collections::HashMap;

use crate::MeshData;

/// `data` split `levels` times (4^levels as many triangles). Normals and uvs, when present,
/// are averaged the same way (normals renormalised).
#[must_use]
pub fn subdivide(data: &MeshData, levels: u32) -> MeshData {
    let mut out = data.clone();
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(out.indices.len() * 3 / 2);
        let mut indices = Vec::with_capacity(out.indices.len() * 4);
        for &[a, b, c] in &out.indices {
            let mut m = |p: u32, q: u32| {
                *mid.entry((p.min(q), p.max(q))).or_insert_with(|| {
                    let (i, j) = (p as usize, q as usize);
                    out.positions
                        .push((out.positions[i] + out.positions[j]) * 0.5);
                    if let Some(n) = &mut out.normals {
                        n.push((n[i] + n[j]).normalize_or(n[i]));
                    }
                    if let Some(uv) = &mut out.uvs {
                        uv.push((uv[i] + uv[j]) * 0.5);
                    }
                    out.positions.len() as u32 - 1
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            indices.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        out.indices = indices;
    }
    out
}
