//! `shape = "mesh"`: a mesh file (OBJ, glTF or PLY) loaded once per file, accuracy and
//! normal options and shared, its materials mapped to the render crate's, and its placements' triangles as
//! area lights when they emit.

use crate::SceneError;
use crate::ctx::{Ctx, MeshFile, NormalOptions, Parts, SharedMesh};
use crate::geometry::{Component, Object};
use crate::kinds::{ShapeSpec, Site};
use glam::Vec3;
use raycast_core::{Accuracy, Transform};
use raycast_mesh::{BuildConfig, InstanceSet, Mesh, MeshOptions, SurfaceMaterial, UvOrigin};
use raycast_render::{Material, Phong};
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

/// `shape = "mesh"`: `path` (relative to the scene file), `flip_normals = false`,
/// `face_normals = false`, `smooth_normals = false`, `bvh` (a preset of
/// [`BuildConfig::NAMES`], e.g. `"high_quality"` for hair, wires and slivers; by default the
/// object's accuracy's, [`BuildConfig::from_accuracy`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MeshKeys {
    path: Spanned<String>,
    flip_normals: Option<bool>,
    face_normals: Option<bool>,
    smooth_normals: Option<Spanned<bool>>,
    bvh: Option<Spanned<String>>,
}

impl ShapeSpec for MeshKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let p = &self.path;
        let normals = NormalOptions {
            flip: self.flip_normals.unwrap_or(false),
            faces: self.face_normals.unwrap_or(false),
            smooth: self.smooth_normals.as_ref().is_some_and(|s| *s.get_ref()),
        };
        if let (true, Some(s)) = (normals.faces && normals.smooth, &self.smooth_normals) {
            return Err(cx.err(
                s.span(),
                site.key("smooth_normals"),
                "use either `face_normals` or `smooth_normals`",
            ));
        }
        let preset = match &self.bvh {
            None => None,
            Some(name) => {
                let known = BuildConfig::NAMES.iter().find(|&&n| n == name.get_ref());
                let Some(&known) = known else {
                    let hint = crate::tree::nearest(name.get_ref(), &BuildConfig::NAMES)
                        .map_or_else(String::new, |n| format!(" (did you mean `{n}`?)"));
                    return Err(cx.err(
                        name.span(),
                        site.key("bvh"),
                        format!(
                            "unknown BVH preset `{}`{hint}; the presets: {}",
                            name.get_ref(),
                            BuildConfig::NAMES.join(", ")
                        ),
                    ));
                };
                Some(known)
            }
        };
        let build = preset
            .and_then(BuildConfig::from_name)
            .unwrap_or(BuildConfig::from_accuracy(acc));
        let file = load_mesh(cx, site.at, p, (acc, preset), normals)?;
        let (meshes, instances) = (&file.meshes, &file.instances);
        let material_of = |mesh: &Mesh| {
            let m = mesh.data().material?;
            file.materials.get(m).copied()
        };
        let mut parts = Parts::new();
        let object = match (meshes.as_slice(), instances.as_slice()) {
            // One mesh placed once as it is (an OBJ file): `prim` is its triangle index.
            ([mesh], [inst]) if inst.transform == Transform::IDENTITY => {
                parts.push((0, material_of(mesh)));
                Object::mesh(Arc::clone(mesh), xf)
            }
            // Several meshes or placements (OBJ groups, glTF nodes): a two-level BVH.
            _ => {
                let set =
                    InstanceSet::new(meshes.clone(), instances.clone(), &build).map_err(|e| {
                        cx.err_from(p.span(), site.key("path"), &format!("{}: ", p.get_ref()), e)
                    })?;
                for (i, inst) in instances.iter().enumerate() {
                    parts.push((set.first_prim(i), material_of(&meshes[inst.mesh])));
                }
                Object::instances(Arc::new(set), xf)
            }
        };
        Ok((object, parts))
    }

    fn feature(&self) -> &'static str {
        "mesh"
    }

    fn accuracy_alias(&self, name: &str) -> Option<Accuracy> {
        (name == "watertight").then_some(Accuracy::Robust)
    }
}

/// The render material closest to a file's surface description: Phong with the base
/// colour as ambient and diffuse reflectance. MTL: `Kd` (default 0.8 grey), `Ks` (default
/// black) and `Ns` (default 1) as read. glTF: `baseColorFactor`, the specular colour of the
/// metallic workflow `mix(0.04, base, metallic)` (glTF 2.0 specification, appendix B: `F0`)
/// and the Phong exponent matching the roughness ([`shininess_from_roughness`]). A
/// base-colour texture (MTL `map_Kd`, glTF `baseColorTexture`) multiplies the ambient and
/// diffuse colours, as the MTL and glTF specifications multiply the map by `Kd` /
/// `baseColorFactor`. A material that emits (MTL `Ke`, glTF `emissiveFactor`) becomes an
/// emitter of that radiance instead. A colour with a non-finite component takes the
/// default (files with `nan` in them exist); metallic and roughness are clamped to [0, 1]
/// (non-finite: 0 and 1). Errors are messages naming mesh file `file` (or, for a texture,
/// the file that names it) and the material.
fn render_material(c: &mut Ctx<'_>, m: &SurfaceMaterial, file: &Path) -> Result<Material, String> {
    let name = m.name();
    let bad =
        |e: raycast_render::MaterialError| format!("{}: material \"{name}\": {e}", file.display());
    let PhongTerms {
        kd,
        ks,
        shininess,
        ke,
    } = phong_terms(m);
    let ke = Vec3::from(ke);
    if ke != Vec3::ZERO {
        return Material::emissive(ke).map_err(bad);
    }
    let kd = Vec3::from(kd);
    let mut p = Phong::new(kd, kd, Vec3::from(ks), shininess).map_err(bad)?;
    if let Some(t) = m.base_color_texture() {
        p.texture = Some(c.texture_ref(t, name)?);
    }
    Ok(Material::Phong(p))
}

/// What [`render_material`] reads from a file material: diffuse (and ambient) colour,
/// specular colour, Phong exponent, emitted radiance.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PhongTerms {
    kd: [f32; 3],
    ks: [f32; 3],
    shininess: f32,
    ke: [f32; 3],
}

/// The Phong terms of a file material, by the rules of [`render_material`].
fn phong_terms(m: &SurfaceMaterial) -> PhongTerms {
    let unit = |x: f32, fallback: f32| {
        if x.is_finite() {
            x.clamp(0.0, 1.0)
        } else {
            fallback
        }
    };
    match m {
        SurfaceMaterial::Mtl(m) => PhongTerms {
            kd: finite_or(m.kd, [0.8; 3]),
            ks: finite_or(m.ks, [0.0; 3]),
            shininess: m.ns.filter(|s| s.is_finite()).map_or(1.0, |s| s.max(0.0)),
            ke: finite_or(m.ke, [0.0; 3]),
        },
        SurfaceMaterial::Gltf(m) => {
            let [r, g, b, _] = m.base_color_factor;
            let base = finite_or(Some([r, g, b]), [1.0; 3]);
            let metallic = unit(m.metallic_factor, 0.0);
            PhongTerms {
                kd: base,
                ks: base.map(|c| 0.04 + (c - 0.04) * metallic),
                shininess: shininess_from_roughness(unit(m.roughness_factor, 1.0)),
                ke: finite_or(Some(m.emissive_factor), [0.0; 3]),
            }
        }
        _ => PhongTerms {
            kd: [0.8; 3],
            ks: [0.0; 3],
            shininess: 1.0,
            ke: [0.0; 3],
        },
    }
}

/// `c` when given and finite, else `fallback`.
fn finite_or(c: Option<[f32; 3]>, fallback: [f32; 3]) -> [f32; 3] {
    c.filter(|c| c.iter().all(|x| x.is_finite()))
        .unwrap_or(fallback)
}

/// The Phong exponent that matches GGX roughness `r`, through the correspondence of
/// Walter et al. 2007 (§5.2, "Microfacet Models for Refraction through Rough Surfaces"):
/// `α = r²` (the glTF specification's `α`), `Ns = 2/α² − 2`, capped at 10⁴ for a mirror.
fn shininess_from_roughness(r: f32) -> f32 {
    let a2 = (r * r).powi(2).max(2.0 / (1e4 + 2.0));
    2.0 / a2 - 2.0
}

/// The meshes of file `path` (relative to the scene), loaded and built once per accuracy
/// and normal options.
pub(crate) fn load_mesh(
    c: &mut Ctx<'_>,
    at: &str,
    path: &Spanned<String>,
    (acc, preset): (Accuracy, Option<&'static str>),
    normals: NormalOptions,
) -> Result<SharedMesh, SceneError> {
    let file = c.resolve(path.get_ref());
    let cache_key = (
        std::fs::canonicalize(&file).unwrap_or_else(|_| file.clone()),
        acc,
        preset,
        normals,
    );
    if let Some(m) = c.meshes.get(&cache_key) {
        return Ok(Arc::clone(m));
    }
    let started = std::time::Instant::now();
    let err = |e: raycast_mesh::MeshError| c.err_from(path.span(), format!("{at}.path"), "", e);
    let mut loaded = raycast_mesh::load_file(&file).map_err(|e| match e {
        raycast_mesh::MeshError::FeatureDisabled { file, feature } => c.feature_off(
            path.span(),
            format!("{at}.path"),
            &format!(
                "{file}: {} mesh files",
                match feature {
                    "gltf" => "glTF",
                    "ply" => "PLY",
                    _ => "OBJ",
                }
            ),
            feature,
        ),
        e => err(e),
    })?;
    // One uv convention on the render side: `v = 0` is the bottom row of an image.
    if loaded.uv_origin == UvOrigin::TopLeft {
        for uv in loaded
            .meshes
            .iter_mut()
            .filter_map(|m| m.uvs.as_mut())
            .flatten()
        {
            uv.y = 1.0 - uv.y;
        }
    }
    for data in &mut loaded.meshes {
        normals.apply(data);
    }
    let options = MeshOptions {
        build: preset
            .and_then(BuildConfig::from_name)
            .unwrap_or(BuildConfig::from_accuracy(acc)),
        ..MeshOptions::from_accuracy(acc)
    };
    let meshes = loaded
        .meshes
        .into_iter()
        .map(|data| Mesh::new(data, options).map(Arc::new))
        .collect::<Result<Vec<_>, _>>()
        .map_err(err)?;
    if meshes.is_empty() || loaded.instances.is_empty() {
        return Err(c.err(
            path.span(),
            format!("{at}.path"),
            format!("{}: the file places no mesh", file.display()),
        ));
    }
    let materials = loaded
        .materials
        .iter()
        .map(|m| {
            render_material(c, m, &file).map_err(|e| c.err(path.span(), format!("{at}.path"), e))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let format = match file.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("obj") => "obj",
        Some(e) if e.eq_ignore_ascii_case("ply") => "ply",
        _ => "gltf",
    };
    c.features.insert(format);
    let triangles: usize = meshes.iter().map(|m| m.triangle_count()).sum();
    let data_bytes = |d: &raycast_mesh::MeshData| {
        16 * d.positions.len()
            + 12 * d.indices.len()
            + d.normals.as_ref().map_or(0, |n| 16 * n.len())
            + d.uvs.as_ref().map_or(0, |uv| 8 * uv.len())
    };
    c.components.push(Component {
        name: format!("mesh file {}", path.get_ref()),
        detail: format!(
            "{} meshes, {} placements, {triangles} triangles, {} BVH nodes, SAH cost {:.3}",
            meshes.len(),
            loaded.instances.len(),
            meshes.iter().map(|m| m.bvh().node_count()).sum::<usize>(),
            meshes
                .iter()
                .map(|m| m.bvh().sah_cost(1.0, 0.25))
                .fold(0.0, f32::max),
        ),
        bytes: meshes
            .iter()
            .map(|m| m.accel_memory_bytes() + data_bytes(m.data()))
            .sum(),
        build: started.elapsed(),
    });
    let shared: SharedMesh = Arc::new(MeshFile {
        meshes,
        instances: loaded.instances,
        materials,
    });
    c.meshes.insert(cache_key, Arc::clone(&shared));
    Ok(shared)
}

#[cfg(test)]
mod tests {
    use super::*;
    use raycast_mesh::{GltfMaterial, MtlMaterial};

    #[test]
    fn gltf_metallic_roughness_becomes_phong() {
        let m = SurfaceMaterial::Gltf(GltfMaterial {
            base_color_factor: [1.0, 0.0, 0.5, 1.0],
            metallic_factor: 0.5,
            roughness_factor: 0.5,
            emissive_factor: [0.0, 0.0, 0.25],
            ..GltfMaterial::default()
        });
        let t = phong_terms(&m);
        assert_eq!(t.kd, [1.0, 0.0, 0.5]);
        // Specular is mix(0.04, base, metallic).
        let want = [0.52, 0.02, 0.27];
        assert!(
            t.ks.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6),
            "{:?}",
            t.ks
        );
        // Roughness 0.5: α = 0.25, Ns = 2/α² − 2 = 30.
        assert!((t.shininess - 30.0).abs() < 1e-3, "{}", t.shininess);
        assert_eq!(t.ke, [0.0, 0.0, 0.25]);
        // Out-of-range and non-finite factors: clamped, or the defaults.
        let odd = SurfaceMaterial::Gltf(GltfMaterial {
            base_color_factor: [f32::NAN, 0.0, 0.0, 1.0],
            metallic_factor: 3.0,
            roughness_factor: f32::INFINITY,
            ..GltfMaterial::default()
        });
        let t = phong_terms(&odd);
        assert_eq!((t.kd, t.ks, t.shininess), ([1.0; 3], [1.0; 3], 0.0));
    }

    #[test]
    fn mtl_statements_are_used_as_read_with_defaults() {
        let t = phong_terms(&SurfaceMaterial::Mtl(MtlMaterial {
            kd: Some([0.2, 0.4, 0.6]),
            ks: Some([0.5; 3]),
            ns: Some(200.0),
            ..MtlMaterial::default()
        }));
        assert_eq!(
            (t.kd, t.ks, t.shininess, t.ke),
            ([0.2, 0.4, 0.6], [0.5; 3], 200.0, [0.0; 3])
        );
        let t = phong_terms(&SurfaceMaterial::Mtl(MtlMaterial {
            ns: Some(-4.0),
            ke: Some([f32::NAN, 1.0, 1.0]),
            ..MtlMaterial::default()
        }));
        assert_eq!(
            (t.kd, t.ks, t.shininess, t.ke),
            ([0.8; 3], [0.0; 3], 0.0, [0.0; 3])
        );
    }

    #[test]
    fn shininess_matches_roughness() {
        assert_eq!(shininess_from_roughness(1.0), 0.0);
        // A mirror is capped at 10⁴.
        assert!((shininess_from_roughness(0.0) - 1e4).abs() < 1.0);
        // Rougher is never shinier.
        let ns: Vec<f32> = (0..=10)
            .map(|k| shininess_from_roughness(k as f32 / 10.0))
            .collect();
        assert!(ns.windows(2).all(|w| w[0] >= w[1]), "{ns:?}");
    }
}
