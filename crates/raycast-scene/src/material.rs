//! The light-transport keys of the scene format: material kinds beyond Phong (`lambert`,
//! `emissive`, `glass`, `mirror`), the `[environment]` table, spot lights, the path
//! tracer's `[render]` limits, and the area lights made from emissive objects.
//!
//! An object is an area light when its material (or, for a mesh without a `material` key,
//! a part's material from its file: MTL `Ke`, glTF `emissiveFactor`) is emissive and its
//! shape can be sampled: a whole sphere (placed by any transform), or a mesh (each emissive
//! placement's triangles, in world space; a quad is a two-triangle mesh). Other emissive
//! shapes still glow where rays find them, but light sampling cannot aim at them.

use crate::SceneError;
use crate::compile::Compiler;
use crate::desc::{LightDesc, MaterialDesc, MaterialKind, RenderDesc, SceneDesc, ShapeKind};
use glam::{Vec3, Vec3A};
use raycast_core::{SampleShape, Transform};
use raycast_mesh::TriangleLight;
use raycast_render::{AreaLight, Environment, Light, Material, ObjectId, PathSettings};
use raycast_shapes::{Cuboid, Disk, Quad, Sphere};
use serde::Deserialize;
use std::ops::Range;
use std::sync::Arc;
use toml::Spanned;

/// `[environment]`: `radiance = [r, g, b]`, or `map = "file.exr"` with `scale`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentDesc {
    pub radiance: Option<Spanned<crate::desc::V3>>,
    pub map: Option<Spanned<String>>,
    pub scale: Option<Spanned<f32>>,
}

/// Which material keys each kind takes (besides `name` and `kind`).
const fn keys_of(kind: MaterialKind) -> &'static [&'static str] {
    match kind {
        MaterialKind::Phong => &["ambient", "diffuse", "specular", "shininess"],
        MaterialKind::Lambert => &["diffuse", "texture"],
        MaterialKind::Emissive => &["radiance"],
        MaterialKind::Glass => &["ior", "absorption"],
        MaterialKind::Mirror => &["reflectance"],
    }
}

const fn kind_name(kind: MaterialKind) -> &'static str {
    match kind {
        MaterialKind::Phong => "phong",
        MaterialKind::Lambert => "lambert",
        MaterialKind::Emissive => "emissive",
        MaterialKind::Glass => "glass",
        MaterialKind::Mirror => "mirror",
    }
}

fn present(m: &MaterialDesc) -> Vec<(&'static str, Range<usize>)> {
    fn s<T>(v: &Option<Spanned<T>>) -> Option<Range<usize>> {
        v.as_ref().map(Spanned::span)
    }
    [
        ("ambient", s(&m.ambient)),
        ("diffuse", s(&m.diffuse)),
        ("specular", s(&m.specular)),
        ("shininess", s(&m.shininess)),
        ("texture", s(&m.texture)),
        ("radiance", s(&m.radiance)),
        ("ior", s(&m.ior)),
        ("absorption", s(&m.absorption)),
        ("reflectance", s(&m.reflectance)),
    ]
    .into_iter()
    .filter_map(|(k, v)| v.map(|v| (k, v)))
    .collect()
}

impl Compiler<'_> {
    /// Keys of other material kinds are errors, not silently ignored.
    pub(crate) fn only_keys(&self, k: usize, m: &MaterialDesc) -> Result<(), SceneError> {
        for (name, span) in present(m) {
            if !keys_of(m.kind).contains(&name) {
                return Err(self.err(
                    span,
                    format!("material[{k}].{name}"),
                    format!(
                        "not a key of material kind `{}` (its keys: {})",
                        kind_name(m.kind),
                        keys_of(m.kind).join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A `lambert`, `emissive`, `glass` or `mirror` material.
    pub(crate) fn light_material(
        &mut self,
        k: usize,
        m: &MaterialDesc,
        span: Range<usize>,
    ) -> Result<Material, SceneError> {
        self.only_keys(k, m)?;
        let key = |name: &str| format!("material[{k}].{name}");
        let missing = |name: &str| {
            self.err(
                span.clone(),
                key(name),
                format!("missing: {} materials need it", kind_name(m.kind)),
            )
        };
        let built = match m.kind {
            MaterialKind::Lambert => match (&m.diffuse, &m.texture) {
                (Some(_), Some(t)) => {
                    return Err(self.err(
                        t.span(),
                        key("texture"),
                        "use either `diffuse` or `texture`",
                    ));
                }
                (Some(c), None) => {
                    let c = self.colour(c, &key("diffuse"))?;
                    Material::lambert(c).map_err(|e| {
                        self.err(
                            m.diffuse.as_ref().map_or(span.clone(), Spanned::span),
                            key("diffuse"),
                            e.to_string().replace("`diffuse` ", ""),
                        )
                    })?
                }
                (None, Some(t)) => {
                    let path = self.resolve(t.get_ref());
                    let index = self.texture_file(&path, t.span(), &key("texture"))?;
                    Material::Lambert {
                        albedo: Vec3::ONE,
                        texture: Some(index),
                    }
                }
                (None, None) => return Err(missing("diffuse")),
            },
            MaterialKind::Emissive => {
                let r = m.radiance.as_ref().ok_or_else(|| missing("radiance"))?;
                Material::emissive(self.colour(r, &key("radiance"))?)
                    .map_err(|e| self.err(r.span(), key("radiance"), e.to_string()))?
            }
            MaterialKind::Glass => {
                let ior = m.ior.as_ref().ok_or_else(|| missing("ior"))?;
                let v = self.finite(ior, &key("ior"))?;
                if !(v > 0.0) {
                    return Err(self.err(ior.span(), key("ior"), format!("must be > 0 (got {v})")));
                }
                let absorption = m
                    .absorption
                    .as_ref()
                    .map_or(Ok(Vec3::ZERO), |a| self.colour(a, &key("absorption")))?;
                Material::glass(v, absorption)
                    .map_err(|e| self.err(ior.span(), key("ior"), e.to_string()))?
            }
            MaterialKind::Mirror => {
                let r = m
                    .reflectance
                    .as_ref()
                    .ok_or_else(|| missing("reflectance"))?;
                Material::mirror(self.colour(r, &key("reflectance"))?).map_err(|e| {
                    self.err(
                        r.span(),
                        key("reflectance"),
                        e.to_string().replace("`reflectance` ", ""),
                    )
                })?
            }
            // `materials` builds Phong materials itself and never calls this for them.
            MaterialKind::Phong => Material::DEFAULT,
        };
        Ok(built)
    }

    /// A spot light: `position`, `direction`, `intensity`, `cone_deg = 30`, `falloff_deg = 5`.
    pub(crate) fn spot_light(&self, k: usize, l: &Spanned<LightDesc>) -> Result<Light, SceneError> {
        let key = |name: &str| format!("light[{k}].{name}");
        let d = l.get_ref();
        let need = |v: &Option<Spanned<crate::desc::V3>>, name: &str| {
            v.as_ref()
                .ok_or_else(|| self.err(l.span(), key(name), "missing: spot lights need it"))
                .and_then(|v| self.finite(v, &key(name)))
        };
        let position = need(&d.position, "position")?;
        let direction = need(&d.direction, "direction")?;
        let intensity = self.colour(&d.intensity, &key("intensity"))?;
        let angle = |v: &Option<Spanned<f32>>, name: &str, default: f32| {
            v.as_ref()
                .map_or(Ok(default), |v| self.finite(v, &key(name)))
        };
        let cone = angle(&d.cone_deg, "cone_deg", 30.0)?;
        let falloff = angle(&d.falloff_deg, "falloff_deg", 5.0_f32.min(cone))?;
        Light::spot(position, direction, intensity, cone, falloff)
            .map_err(|e| self.err(l.span(), format!("light[{k}]"), e.to_string()))
    }

    /// `[render] max_depth` (≥ 1, or −1 for no limit) and `rr_depth` (≥ 0).
    pub(crate) fn path_settings(&self, r: &RenderDesc) -> Result<PathSettings, SceneError> {
        let mut p = PathSettings::from_accuracy(self.accuracy);
        if let Some(v) = &r.max_depth {
            p.max_depth = match *v.get_ref() {
                -1 => u32::MAX,
                n if n >= 1 => u32::try_from(n).unwrap_or(u32::MAX),
                n => {
                    return Err(self.err(
                        v.span(),
                        "render.max_depth",
                        format!("must be ≥ 1, or -1 for no limit (got {n})"),
                    ));
                }
            };
        }
        if r.rr_depth.is_none() && self.accuracy == raycast_core::Accuracy::Exact {
            // Exact: no roulette, however long the paths may be.
            p.rr_depth = p.max_depth;
        }
        if let Some(v) = &r.rr_depth {
            p.rr_depth = u32::try_from(*v.get_ref()).map_err(|_| {
                self.err(
                    v.span(),
                    "render.rr_depth",
                    format!("must be ≥ 0 (got {})", v.get_ref()),
                )
            })?;
        }
        Ok(p)
    }

    /// `[environment]`, if given.
    pub(crate) fn environment(&self, d: &SceneDesc) -> Result<Option<Environment>, SceneError> {
        let Some(e) = &d.environment else {
            return Ok(None);
        };
        let env = e.get_ref();
        let scale = env
            .scale
            .as_ref()
            .map_or(Ok(1.0), |s| self.finite(s, "environment.scale"))?;
        if scale < 0.0 {
            let span = env.scale.as_ref().map_or(e.span(), Spanned::span);
            return Err(self.err(span, "environment.scale", "must not be negative"));
        }
        match (&env.radiance, &env.map) {
            (Some(_), Some(m)) => Err(self.err(
                m.span(),
                "environment.map",
                "use either `radiance` or `map`",
            )),
            (Some(r), None) => Ok(Some(Environment::Constant(
                self.colour(r, "environment.radiance")? * scale,
            ))),
            (None, Some(m)) => self.env_map(m, scale).map(Some),
            (None, None) => Err(self.err(
                e.span(),
                "environment.radiance",
                "missing: give `radiance` or `map`",
            )),
        }
    }

    #[cfg(feature = "exr")]
    fn env_map(&self, m: &Spanned<String>, scale: f32) -> Result<Environment, SceneError> {
        let path = self.resolve(m.get_ref());
        let tex = raycast_render::Texture::load_exr(&path)
            .map_err(|e| self.err(m.span(), "environment.map", e.to_string()))?;
        Ok(Environment::Map(Box::new(raycast_render::EnvMap::new(
            tex, scale,
        ))))
    }

    #[cfg(not(feature = "exr"))]
    fn env_map(&self, m: &Spanned<String>, _scale: f32) -> Result<Environment, SceneError> {
        Err(self.feature_off(m.span(), "environment.map", "EXR environment maps", "exr"))
    }

    /// The area lights of the emissive objects (see the module docs).
    pub(crate) fn area_lights(
        &mut self,
        d: &SceneDesc,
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
            let desc = o.get_ref();
            let object = ObjectId(k as u32);
            let whole = emission(object_materials[k]);
            let parts = &prim_materials[k];
            let emissive_part = parts.iter().any(|&(_, m)| emission(m) != Vec3::ZERO);
            if whole == Vec3::ZERO && !emissive_part {
                continue;
            }
            let at = format!("object[{k}]");
            let xf = self.transform(&at, desc)?.unwrap_or(Transform::IDENTITY);
            let Some(kind) = &desc.shape else {
                // A CSG result glows but is not sampled: its surface has no area measure
                // short of sampling every leaf and rejecting what the tree cuts away.
                continue;
            };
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
            let v3 = |v: &Option<Spanned<crate::desc::V3>>, name: &str, default: Vec3A| {
                v.as_ref()
                    .map_or(Ok(default), |v| self.finite(v, &format!("{at}.{name}")))
            };
            let num = |v: &Option<Spanned<f32>>, name: &str, default: f32| {
                v.as_ref()
                    .map_or(Ok(default), |v| self.finite(v, &format!("{at}.{name}")))
            };
            // Flat and boxy emitters: the shape as built (its keys were checked then).
            let flat: Option<Arc<dyn SampleShape + Send + Sync>> = match *kind.get_ref() {
                ShapeKind::Disk if whole != Vec3::ZERO => Disk::new(
                    num(&desc.radius, "radius", 1.0)?,
                    num(&desc.inner_radius, "inner_radius", 0.0)?,
                    num(&desc.height, "height", 0.0)?,
                    num(&desc.phi_max, "phi_max", 360.0)?,
                )
                .ok()
                .map(|d| placed(Arc::new(d))),
                ShapeKind::Cuboid if whole != Vec3::ZERO => Cuboid::new(
                    v3(&desc.min, "min", Vec3A::ZERO)?,
                    v3(&desc.max, "max", Vec3A::ONE)?,
                )
                .ok()
                .map(|c| placed(Arc::new(c))),
                ShapeKind::Quad if whole != Vec3::ZERO => Quad::new(
                    v3(&desc.corner, "corner", Vec3A::ZERO)?,
                    v3(&desc.edge_u, "edge_u", Vec3A::X)?,
                    v3(&desc.edge_v, "edge_v", Vec3A::Y)?,
                )
                .ok()
                .map(|q| placed(Arc::new(q))),
                _ => None,
            };
            if let Some(shape) = flat {
                if shape.area() > 0.0 {
                    out.push(AreaLight {
                        object,
                        prims: 0..=u32::MAX,
                        shape,
                        radiance: whole,
                    });
                }
                continue;
            }
            match *kind.get_ref() {
                ShapeKind::Sphere if whole != Vec3::ZERO => {
                    let center = desc.center.as_ref().map_or(Ok(Vec3A::ZERO), |v| {
                        self.finite(v, &format!("object[{k}].center"))
                    })?;
                    let r = desc
                        .radius
                        .as_ref()
                        .map_or(Ok(1.0), |v| self.finite(v, &format!("object[{k}].radius")))?;
                    let partial =
                        desc.z_min.is_some() || desc.z_max.is_some() || desc.phi_max.is_some();
                    let Ok(s) = Sphere::new(center, r) else {
                        continue;
                    };
                    if partial {
                        // A clipped sphere glows but is not sampled.
                        continue;
                    }
                    let shape: Arc<dyn SampleShape + Send + Sync> = if xf == Transform::IDENTITY {
                        Arc::new(s)
                    } else {
                        Arc::new(raycast_core::Transformed {
                            shape: s,
                            transform: xf,
                        })
                    };
                    out.push(AreaLight {
                        object,
                        prims: 0..=u32::MAX,
                        shape,
                        radiance: whole,
                    });
                }
                ShapeKind::Mesh => {
                    let Some(path) = &desc.path else { continue };
                    let file = crate::shapes::load_mesh(
                        self,
                        &at,
                        path,
                        raycast_core::Accuracy::default(),
                    )?;
                    // Part i is placement i (see `shapes::build`); a `material` key makes
                    // every placement one light.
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
                _ => {}
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use crate::Scene;
    use raycast_render::{Integrator, Material, RenderSettings, render};
    use std::path::Path;

    const CAMERA: &str = "[camera]\neye = [0.0, 1.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n";

    fn parse(toml: &str) -> Result<Scene, String> {
        Scene::parse(&format!("{CAMERA}{toml}"), "s.toml", Path::new("."))
            .map_err(|e| e.to_string())
    }

    #[test]
    fn the_issue_keys_work_as_written() {
        let s = parse(
            r#"
[render]
integrator = "path"
max_depth = 8
rr_depth = 5

[environment]
radiance = [1.0, 1.0, 1.0]

[[material]]
name = "white"
kind = "lambert"
diffuse = [0.5, 0.5, 0.5]

[[material]]
name = "lamp"
kind = "emissive"
radiance = [15.0, 15.0, 15.0]

[[material]]
name = "water"
kind = "glass"
ior = 1.33
absorption = [0.2, 0.05, 0.01]

[[material]]
name = "chrome"
kind = "mirror"
reflectance = [0.9, 0.9, 0.9]

[[object]]
shape = "sphere"
radius = 0.5
material = "lamp"
transform = { translate = [0.0, 2.0, 0.0] }

[[object]]
shape = "sphere"
radius = 1.0
material = "water"
"#,
        )
        .unwrap();
        let w = &s.world;
        assert_eq!(w.integrator, Integrator::Path);
        assert_eq!((w.path.max_depth, w.path.rr_depth), (8, 5));
        assert!(matches!(w.materials[0], Material::Lambert { .. }));
        assert_eq!(w.materials[1].emission().x, 15.0);
        assert!(matches!(w.materials[2], Material::Glass { ior, .. } if ior == 1.33));
        assert!(matches!(w.materials[3], Material::Mirror { .. }));
        assert_eq!(w.area_lights.len(), 1);
        assert_eq!(w.area_lights[0].object.0, 0);
        // The placed sphere's area is its own.
        let area = w.area_lights[0].shape.area();
        assert!((area - std::f32::consts::PI).abs() < 1e-4, "{area}");
        assert!(w.environment.is_some());
    }

    #[test]
    fn the_default_integrator_follows_the_materials() {
        let phong = "[[material]]\nname = \"a\"\ndiffuse = [0.5, 0.5, 0.5]\n";
        assert_eq!(parse(phong).unwrap().world.integrator, Integrator::Phong);
        let lambert = "[[material]]\nname = \"a\"\nkind = \"lambert\"\ndiffuse = [0.5, 0.5, 0.5]\n";
        assert_eq!(parse(lambert).unwrap().world.integrator, Integrator::Path);
        let explicit = format!("[render]\nintegrator = \"whitted\"\n{lambert}");
        assert_eq!(
            parse(&explicit).unwrap().world.integrator,
            Integrator::Whitted
        );
        assert_eq!(parse("").unwrap().world.integrator, Integrator::Phong);
    }

    #[test]
    fn bad_light_transport_keys_are_located() {
        for (toml, want) in [
            (
                "[[material]]\nname = \"g\"\nkind = \"glass\"\n",
                "s.toml:4:1: key `material[0].ior`: missing: glass materials need it",
            ),
            (
                "[[material]]\nname = \"g\"\nkind = \"mirror\"\nreflectance = [1, 1, 1]\nior = 1.5\n",
                "s.toml:8:7: key `material[0].ior`: not a key of material kind `mirror` (its keys: reflectance)",
            ),
            (
                "[[material]]\nname = \"g\"\nkind = \"lambert\"\ndiffuse = [1.5, 1, 1]\n",
                "s.toml:7:11: key `material[0].diffuse`: must not exceed 1",
            ),
            (
                "[render]\nmax_depth = 0\n",
                "s.toml:5:13: key `render.max_depth`: must be ≥ 1, or -1 for no limit (got 0)",
            ),
            (
                "[environment]\nradiance = [1, 1, 1]\nmap = \"sky.exr\"\n",
                "s.toml:6:7: key `environment.map`: use either `radiance` or `map`",
            ),
        ] {
            assert_eq!(parse(toml).err().as_deref(), Some(want), "{toml}");
        }
        let deep = parse("[render]\nmax_depth = -1\n").unwrap();
        assert_eq!(deep.world.path.max_depth, u32::MAX);
    }

    /// A floor `y = 0` of material `floor` (its keys) under an emitter `lamp` (its object
    /// keys) of radiance 8, no ambient light, direct light only, and `extra` objects.
    fn lit_floor(floor: &str, lamp: &str, extra: &str) -> Scene {
        parse(&format!(
            r#"
[render]
ambient = [0.0, 0.0, 0.0]
max_depth = 2

[[material]]
name = "floor"
{floor}

[[material]]
name = "lamp"
kind = "emissive"
radiance = [8.0, 8.0, 8.0]

[[object]]
shape = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "floor"

[[object]]
{lamp}
material = "lamp"
{extra}"#
        ))
        .unwrap()
    }

    /// The mean red radiance of `n` samples of the camera ray that meets the floor at the
    /// origin from the side, under `integrator`.
    fn floor_radiance(s: &mut Scene, integrator: Integrator, n: u32) -> f32 {
        use glam::Vec3A;
        use raycast_core::{Interval, Ray};
        use raycast_render::{RayStats, Sampler, SceneGeometry};
        let ray = Ray::new(Vec3A::new(3.0, 1.0, 0.0), Vec3A::new(-3.0, -1.0, 0.0));
        let hit = s.world.geometry.closest(&ray, Interval::POSITIVE);
        assert!(hit.is_some_and(|(h, _)| h.p.length() < 1e-5), "{hit:?}");
        s.world.integrator = integrator;
        let mut stats = RayStats::default();
        let sum: f32 = (0..n)
            .map(|k| {
                s.world
                    .trace(&ray, &mut Sampler::new(0, k, 3), &mut stats)
                    .0
                    .x
            })
            .sum();
        sum / n as f32
    }

    /// Within `rel` of `want`.
    fn close(got: f32, want: f32, rel: f32, what: &str) {
        assert!((got - want).abs() < rel * want, "{what}: {got} vs {want}");
    }

    const PHONG_FLOOR: &str = "diffuse = [0.5, 0.5, 0.5]";

    /// An emissive sphere of radius R = 0.5 at height h = 2 above a Phong floor (kd = 0.5)
    /// lights the point below it under `phong` and `whitted` by the Phong model's own
    /// measure, kd·∫Le cos dω = kd·Le·π(R/h)² (the sphere's projected solid angle); an
    /// occluder in between puts the point in shadow.
    #[test]
    fn area_lights_light_phong_and_whitted_surfaces() {
        let ball = "shape = \"sphere\"\ncenter = [0.0, 2.0, 0.0]\nradius = 0.5";
        let want = 0.5 * 8.0 * std::f32::consts::PI * (0.5f32 / 2.0).powi(2);
        let mut lit = lit_floor(PHONG_FLOOR, ball, "");
        for integrator in [Integrator::Phong, Integrator::Whitted] {
            // Tolerance: 1 %; the sphere's cone is narrow, so cos varies little across it and
            // 4000 samples pin the mean far closer than that.
            close(
                floor_radiance(&mut lit, integrator, 4000),
                want,
                0.01,
                integrator.name(),
            );
        }
        let occluder = "[[object]]\nshape = \"cuboid\"\nmin = [-0.5, 0.8, -0.5]\nmax = [0.5, 1.0, 0.5]\nmaterial = \"floor\"";
        let mut shadowed = lit_floor(PHONG_FLOOR, ball, occluder);
        assert_eq!(floor_radiance(&mut shadowed, Integrator::Phong, 4000), 0.0);
    }

    /// A disk light of radius R = 0.5 facing down from h = 2, and a flat cuboid light the
    /// same size and place: the irradiance below the disk is π·Le·R²/(R² + h²); Phong takes
    /// kd times it, the path tracer (direct light only, a lambert floor) albedo/π times it.
    /// The cuboid (a 1 × 0.01 × 1 slab, lit side down) matches its bottom square's
    /// irradiance to within its thin rim's share.
    #[test]
    fn disks_cuboids_and_quads_are_area_lights() {
        use std::f32::consts::PI;
        let disk = "shape = \"disk\"\nradius = 0.5\ntransform = { rotate_deg = [90.0, 0.0, 0.0], translate = [0.0, 2.0, 0.0] }";
        let e = PI * 8.0 * 0.25 / (0.25 + 4.0);
        // Tolerance: 2 %, several standard errors of 20 000 area samples of a disk this
        // size seen from this distance.
        let n = 20_000;
        // One light over a floor of albedo 0.5, Phong (radiance 0.5·E) and Lambert under the
        // path tracer (0.5·E/π), both from irradiance `e`.
        let phong_and_path = |light: &str, e: f32, name: &str| {
            let mut phong = lit_floor(PHONG_FLOOR, light, "");
            assert_eq!(phong.world.area_lights.len(), 1, "{name}");
            let got = floor_radiance(&mut phong, Integrator::Phong, n);
            close(got, 0.5 * e, 0.02, &format!("phong, {name}"));
            let mut path = lit_floor("kind = \"lambert\"\ndiffuse = [0.5, 0.5, 0.5]", light, "");
            let got = floor_radiance(&mut path, Integrator::Path, n);
            close(got, 0.5 / PI * e, 0.02, &format!("path, {name}"));
        };
        phong_and_path(disk, e, "disk");
        // The slab's lit face, the square [-0.5, 0.5]² at height 1.99 facing down: the
        // configuration factor of a rectangle from below its corner (parallel planes),
        // E = Le/2·[X/√(1+X²)·atan(Y/√(1+X²)) + Y/√(1+Y²)·atan(X/√(1+Y²))], four quarters.
        let square_e = {
            let (x, y) = (0.5f32 / 1.99, 0.5f32 / 1.99);
            let (px, py) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
            let corner = (x / px * (y / px).atan() + y / py * (x / py).atan()) / 2.0;
            4.0 * 8.0 * corner
        };
        let slab = "shape = \"cuboid\"\nmin = [-0.5, 1.99, -0.5]\nmax = [0.5, 2.0, 0.5]";
        let mut boxed = lit_floor(PHONG_FLOOR, slab, "");
        assert_eq!(boxed.world.area_lights.len(), 1);
        close(
            floor_radiance(&mut boxed, Integrator::Phong, n),
            0.5 * square_e,
            0.02,
            "phong, cuboid",
        );
        // The same square as a quad facing down (x × z = −y): the same irradiance.
        let quad = "shape = \"quad\"\ncorner = [-0.5, 1.99, -0.5]\nedge_u = [1.0, 0.0, 0.0]\nedge_v = [0.0, 0.0, 1.0]";
        phong_and_path(quad, square_e, "quad");
    }

    #[test]
    fn every_integrator_renders_every_shipped_scene() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        names.sort();
        assert!(names.iter().any(|p| p.ends_with("cornell.toml")));
        for path in names {
            let Some(mut scene) = crate::features::load_if_built(&path) else {
                continue;
            };
            for integrator in Integrator::ALL {
                scene.world.integrator = integrator;
                let settings = RenderSettings {
                    width: 8,
                    height: 6,
                    spp: 2,
                    ..RenderSettings::default()
                };
                let film = render(&scene.world, &settings, &|_, _| {}).unwrap();
                let finite = (0..6).all(|j| (0..8).all(|i| film.rgb(i, j).is_finite()));
                assert!(finite, "{} with {}", path.display(), integrator.name());
            }
        }
    }

    #[cfg(feature = "obj")]
    #[test]
    fn the_cornell_box_has_its_light() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell.toml");
        let s = Scene::load(&path).unwrap();
        assert_eq!(s.world.area_lights.len(), 1);
        // Mitsuba's light: a 0.46 × 0.38 rectangle.
        let area = s.world.area_lights[0].shape.area();
        assert!((area - 0.46 * 0.38).abs() < 1e-4, "{area}");
        assert_eq!(s.world.integrator, Integrator::Path);
    }
}
