//! Pre-splitting ([`super::BuildConfig::pre_split`]): large triangles get several tight
//! boxes before the build, cut by obvhs's `splits::split_aabbs_preset`, and the tree's
//! leaf references map back to the triangles.
//!
//! obvhs clips the triangle at each cut plane and takes the box of the clipped polygon; a
//! clipped vertex is `v0 + s (v1 − v0)` with `s = (pos − v0[a]) / (v1[a] − v0[a])`, rounded
//! in about six operations (`obvhs::splits::split_triangle`), so it is off by at most
//! `γ(6) (|v0| + |v1 − v0|) ≤ 3 γ(6) max |v|` on an axis. Each piece's box is padded outward
//! by `γ(20)` of the triangle's largest coordinate magnitude on each axis (more than that
//! bound), then clipped to the triangle's own exact box: the union of a triangle's pieces
//! contains every point of it, so no hit is lost, and no piece is larger than the unsplit
//! box.

use glam::Vec3A;
use obvhs::splits::split_aabbs_preset;
use obvhs::triangle::Triangle;
use raycast_core::{Aabb, gamma};

use super::{BuildConfig, Bvh};

impl Bvh {
    /// The tree over the triangles `tri_of(0..n)` (`n ≥ 1`), their large ones pre-split:
    /// the leaves hold references to triangle indices, a triangle possibly in several.
    pub(crate) fn build_pre_split(
        n: usize,
        tri_of: impl Fn(usize) -> [Vec3A; 3] + Sync + Send,
        config: &BuildConfig,
    ) -> Self {
        let (pieces, ids) = split_boxes(n, tri_of);
        let mut bvh = Self::build(&pieces, config);
        for s in &mut bvh.slots {
            *s = ids[*s as usize];
        }
        bvh.prims = n;
        bvh
    }
}

/// The boxes the tree is built over, and the triangle of each: the triangles `tri_of(0..n)`
/// first (large ones' boxes cut down to their first piece), then the further pieces.
fn split_boxes(
    n: usize,
    tri_of: impl Fn(usize) -> [Vec3A; 3] + Sync + Send,
) -> (Vec<Aabb>, Vec<u32>) {
    let tris: Vec<Triangle> = crate::map_indices(n, |i| {
        let [v0, v1, v2] = tri_of(i);
        Triangle { v0, v1, v2 }
    });
    let whole = |i: usize| {
        let t = &tris[i];
        Aabb::from_points([t.v0, t.v1, t.v2])
    };
    let mut boxes: Vec<obvhs::aabb::Aabb> = crate::map_indices(n, |i| {
        let b = whole(i);
        obvhs::aabb::Aabb::new(b.min, b.max)
    });
    let (sum, largest) = boxes.iter().fold((0f64, 0f32), |(s, l), b| {
        let a = b.half_area();
        (s + f64::from(a), l.max(a))
    });
    let average = (sum / n.max(1) as f64) as f32;
    let mut ids: Vec<u32> = (0..n as u32).collect();
    split_aabbs_preset(&mut boxes, &mut ids, &tris, average, largest);
    let pieces = crate::map_indices(boxes.len(), |r| piece(&boxes[r], whole(ids[r] as usize)));
    (pieces, ids)
}

/// The box a piece of a triangle (whose exact box is `whole`) goes into the tree with:
/// obvhs's box `b` padded by its rounding bound and clipped to `whole`; `whole` itself when
/// `b` is the whole box or is not a box.
fn piece(b: &obvhs::aabb::Aabb, whole: Aabb) -> Aabb {
    if b.min == whole.min && b.max == whole.max {
        return whole;
    }
    // The clipped vertices' error: at most γ(6) (|v0| + |v1 − v0|) ≤ 3 γ(6) max |v| on an
    // axis, under γ(20) max |v|.
    let pad = whole.min.abs().max(whole.max.abs()) * gamma(20);
    let (min, max) = ((b.min - pad).max(whole.min), (b.max + pad).min(whole.max));
    if min.cmple(max).all() {
        Aabb::new(min, max)
    } else {
        whole
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use raycast_testkit::Rng;

    /// The pieces of a split triangle cover it: each point where one of its edges crosses
    /// a plane on which a piece's box ends (the cuts among them, where obvhs's clip rounds)
    /// lies, in f64, in some piece of that triangle. Long thin triangles at a few
    /// magnitudes among many small ones, so that the long ones are cut.
    #[test]
    fn pieces_cover_their_triangles() {
        let mut rng = Rng::new(4);
        let (mut cut, mut points) = (0, 0);
        for scale in [1e-3f32, 1.0, 1e4] {
            let tris: Vec<[Vec3A; 3]> = (0..600)
                .map(|k| {
                    let c = Vec3A::new(
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                    ) + 3.0;
                    let size = if k % 25 == 0 { 2.0 } else { 0.02 };
                    let (d, e) = (rng.dir_f32() * size, rng.dir_f32() * size * 0.05);
                    [c, c + d, c + e].map(|p| p * scale)
                })
                .collect();
            let (pieces, ids) = split_boxes(tris.len(), |i| tris[i]);
            for (i, t) in tris.iter().enumerate() {
                let mine: Vec<&Aabb> = (0..pieces.len())
                    .filter(|&r| ids[r] as usize == i)
                    .map(|r| &pieces[r])
                    .collect();
                if mine.len() < 2 {
                    continue;
                }
                cut += 1;
                let inside = |x: DVec3| {
                    let tol = 1e-12 * x.abs().max_element();
                    mine.iter().any(|b| {
                        x.cmpge(b.min.as_dvec3() - tol).all()
                            && x.cmple(b.max.as_dvec3() + tol).all()
                    })
                };
                let v = t.map(Vec3A::as_dvec3);
                for b in &mine {
                    for a in 0..3 {
                        for c in [f64::from(b.min[a]), f64::from(b.max[a])] {
                            for (p, q) in [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])] {
                                if (p[a] - c) * (q[a] - c) < 0.0 {
                                    let x = p + (q - p) * ((c - p[a]) / (q[a] - p[a]));
                                    points += 1;
                                    assert!(
                                        inside(x),
                                        "triangle {i} at scale {scale}: {x} in no piece of {mine:?}"
                                    );
                                }
                            }
                        }
                    }
                }
            }
        }
        assert!(
            cut >= 30 && points > 500,
            "{cut} triangles cut, {points} points checked"
        );
    }
}
