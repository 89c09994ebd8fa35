//! The area lights made from emissive objects. An object is an area light when its
//! material (or, for a mesh without a `material` key, a part's material from its file: MTL
//! `Ke`, glTF `emissiveFactor`) is emissive and its kind gives light sampling something to
//! aim at ([`Sampler`]): a whole sphere, a disk, a quad or a cuboid (placed by any
//! transform), or a mesh (each emissive placement's triangles, in world space). Other
//! emissive shapes (and CSG trees) still glow where rays find them, but light sampling
//! cannot aim at them.

use crate::SceneError;
use crate::ctx::Ctx;
use crate::desc::{ObjectKind, SceneDesc};
use crate::kinds::Sampler;
use glam::Vec3;
use raycast_core::{SampleShape, Transform};
use raycast_mesh::TriangleLight;
use raycast_render::{AreaLight, Material, ObjectId};
use std::ops::Range;
use std::sync::Arc;

/// The area lights of the emissive objects of `d` (see the module docs).
pub(crate) fn area_lights(
    cx: &mut Ctx<'_>,
    d: &SceneDesc<'_>,
    materials: &[Material],
    object_materials: &[u32],
    prim_materials: &[Vec<(u32, u32)>],
) -> Result<Vec<AreaLight>, SceneError> {
    let emission = |m: u32| {
        materials
            .get(m as usize)
            .map_or(Vec3::ZERO, Material::emission)
    };
    let mut out = Vec::new();
    for (k, o) in d.object.iter().enumerate() {
        let object = ObjectId(k as u32);
        let whole = emission(object_materials[k]);
        let parts = &prim_materials[k];
        let emissive_part = parts.iter().any(|&(_, m)| emission(m) != Vec3::ZERO);
        if whole == Vec3::ZERO && !emissive_part {
            continue;
        }
        let ObjectKind::Shape(s) = &o.kind else {
            // A CSG result glows but is not sampled: its surface has no area measure
            // short of sampling every leaf and rejecting what the tree cuts away.
            continue;
        };
        let xf = (cx.transform(&o.at, o.transform.as_ref())?).unwrap_or(Transform::IDENTITY);
        let placed =
            |shape: Arc<dyn SampleShape + Send + Sync>| -> Arc<dyn SampleShape + Send + Sync> {
                if xf == Transform::IDENTITY {
                    shape
                } else {
                    Arc::new(raycast_core::Transformed {
                        shape,
                        transform: xf,
                    })
                }
            };
        match s.spec.sampler(cx, &crate::objects::site(o))? {
            None => {}
            Some(Sampler::Whole(shape)) => {
                let shape = placed(shape);
                if whole != Vec3::ZERO && shape.area() > 0.0 {
                    out.push(AreaLight {
                        object,
                        prims: 0..=u32::MAX,
                        shape,
                        radiance: whole,
                    });
                }
            }
            Some(Sampler::Placements(file)) => {
                // Part i is placement i (see `crate::mesh`); a `material` key makes every
                // placement one light.
                let ranges: Vec<(usize, Range<u32>, Vec3)> = if whole != Vec3::ZERO {
                    vec![(usize::MAX, 0..u32::MAX, whole)]
                } else {
                    parts
                        .iter()
                        .enumerate()
                        .map(|(i, &(first, m))| {
                            let end = parts.get(i + 1).map_or(u32::MAX, |p| p.0);
                            (i, first..end, emission(m))
                        })
                        .filter(|p| p.2 != Vec3::ZERO)
                        .collect()
                };
                for (part, prims, radiance) in ranges {
                    let placements: Vec<usize> = if part == usize::MAX {
                        (0..file.instances.len()).collect()
                    } else {
                        vec![part]
                    };
                    let tris = placements.iter().flat_map(|&i| {
                        let inst = &file.instances[i];
                        let t = xf.then_after(&inst.transform);
                        let mesh = &file.meshes[inst.mesh];
                        TriangleLight::from_mesh(mesh, &t, None)
                            .triangles()
                            .to_vec()
                    });
                    let light = TriangleLight::new(tris);
                    if light.area() > 0.0 {
                        out.push(AreaLight {
                            object,
                            prims: prims.start..=prims.end.saturating_sub(1).max(prims.start),
                            shape: Arc::new(light),
                            radiance,
                        });
                    }
                }
            }
        }
    }
    Ok(out)
}
