//! Building each `shape = "..."` from its keys (issue 3's canonical definitions; the
//! constructors in `raycast-shapes` and `raycast-mesh` validate the values).

use crate::SceneError;
use crate::compile::Compiler;
use crate::desc::{ObjectDesc, ShapeKind, V3};
use glam::Vec3;
use glam::Vec3A;
use raycast_core::{Accuracy, Intersect, Transform};
use raycast_mesh::{BuildConfig, InstanceSet, Mesh, MeshInstance, MeshOptions, SurfaceMaterial};
use raycast_render::{DynShape, Material, Phong};
use raycast_shapes::{
    Cone, Cuboid, Cylinder, Disk, Ellipsoid, Hyperboloid, Implicit, Paraboloid, Parametric, Plane,
    Quadric, ShapeError, Sphere, Torus,
};
use std::sync::Arc;
use toml::Spanned;

/// A mesh file loaded once and shared by every object that names it: its meshes (each with
/// its BVH), their placements in the file and the file's materials, mapped to the render
/// crate's.
pub(crate) struct MeshFile {
    pub(crate) meshes: Vec<Arc<Mesh>>,
    pub(crate) instances: Vec<MeshInstance>,
    materials: Vec<Material>,
}

impl MeshFile {
    /// Triangles over the file's meshes (each counted once, however often it is placed).
    pub(crate) fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangle_count()).sum()
    }
}

/// A [`MeshFile`] shared by the objects that name it.
pub(crate) type SharedMesh = Arc<MeshFile>;

/// Materials by primitive id for one object: `(first_prim, material)`, each running to
/// the next; `None` where the file assigns none.
pub(crate) type Parts = Vec<(u32, Option<Material>)>;

/// The render material closest to a file's surface description: Phong with the base colour
/// as ambient and diffuse reflectance and the specular colour and exponent as read (MTL
/// `Kd`, `Ks`, `Ns`; for glTF the loader derives them from base colour, metallic and
/// roughness). A material that emits (MTL `Ke`, glTF `emissiveFactor`) becomes an emitter of
/// that radiance instead.
fn render_material(m: &SurfaceMaterial) -> Result<Material, raycast_render::MaterialError> {
    let ke = Vec3::from(m.emission);
    if ke != Vec3::ZERO {
        return Material::emissive(ke);
    }
    let kd = Vec3::from(m.base_color);
    Phong::new(kd, kd, Vec3::from(m.specular), m.shininess).map(Material::Phong)
}

/// `shape` placed by `transform` (none: the shape as it is).
fn place<S: Intersect + Send + Sync + 'static>(shape: S, transform: Option<Transform>) -> DynShape {
    match transform {
        Some(t) => Box::new(shape.transformed(t)),
        None => Box::new(shape),
    }
}

/// Reads the keys of the object at key path `at` and builds its shape, with the materials its mesh file
/// assigns to its parts (empty for other shapes).
pub(crate) fn build(
    c: &mut Compiler<'_>,
    at: &str,
    o: &Spanned<ObjectDesc>,
    kind: ShapeKind,
    acc: Accuracy,
    xf: Option<Transform>,
) -> Result<(DynShape, Parts), SceneError> {
    let d = o.get_ref();
    let key = |name: &str| format!("{at}.{name}");
    let opt = |v: &Option<Spanned<f32>>, name: &str| {
        v.as_ref().map(|v| c.finite(v, &key(name))).transpose()
    };
    let num =
        |v: &Option<Spanned<f32>>, name: &str| c.finite(c.required(at, o, v, name)?, &key(name));
    let vec =
        |v: &Option<Spanned<V3>>, name: &str| c.finite(c.required(at, o, v, name)?, &key(name));
    let range2 = |v: &Option<Spanned<[f32; 2]>>, name: &str| {
        c.finite(c.required(at, o, v, name)?, &key(name))
    };
    let bounds = || c.bounds(at, c.required(at, o, &d.bounds, "bounds")?);
    let fail = |e: ShapeError| shape_error(c, at, o, &e);
    let phi = opt(&d.phi_max, "phi_max")?.unwrap_or(360.0);
    let closed = d.closed.as_ref().is_some_and(|b| *b.get_ref());
    let mut parts = Parts::new();
    let shape = match kind {
        ShapeKind::Sphere => {
            let center = d
                .center
                .as_ref()
                .map_or(Ok(Vec3A::ZERO), |v| c.finite(v, &key("center")))?;
            let r = num(&d.radius, "radius")?;
            let s = if d.z_min.is_some() || d.z_max.is_some() || d.phi_max.is_some() {
                let (lo, hi) = (
                    opt(&d.z_min, "z_min")?.unwrap_or(-r),
                    opt(&d.z_max, "z_max")?.unwrap_or(r),
                );
                Sphere::partial(center, r, lo, hi, phi)
            } else {
                Sphere::new(center, r)
            };
            place(s.map_err(fail)?.with_accuracy(acc), xf)
        }
        ShapeKind::Ellipsoid => place(
            Ellipsoid::new(vec(&d.radii, "radii")?)
                .map_err(fail)?
                .with_accuracy(acc),
            xf,
        ),
        ShapeKind::Cylinder => {
            let s = Cylinder::new(
                num(&d.radius, "radius")?,
                num(&d.z_min, "z_min")?,
                num(&d.z_max, "z_max")?,
                phi,
                closed,
            );
            place(s.map_err(fail)?.with_accuracy(acc), xf)
        }
        ShapeKind::Cone => {
            let h = num(&d.height, "height")?;
            let mut s = Cone::new(num(&d.radius, "radius")?, h, phi).map_err(fail)?;
            if d.z_min.is_some() || d.z_max.is_some() {
                let lo = opt(&d.z_min, "z_min")?.unwrap_or(0.0);
                s = s
                    .z_range(lo, opt(&d.z_max, "z_max")?.unwrap_or(h))
                    .map_err(fail)?;
            }
            place(s.caps(closed).with_accuracy(acc), xf)
        }
        ShapeKind::Paraboloid => {
            let lo = opt(&d.z_min, "z_min")?.unwrap_or(0.0);
            let s = Paraboloid::new(num(&d.radius, "radius")?, lo, num(&d.z_max, "z_max")?, phi);
            place(s.map_err(fail)?.caps(closed).with_accuracy(acc), xf)
        }
        ShapeKind::Hyperboloid => {
            let sheets = d.sheets.as_ref().map_or(1, |s| *s.get_ref());
            let s = Hyperboloid::new(
                vec(&d.radii, "radii")?,
                sheets,
                num(&d.z_min, "z_min")?,
                num(&d.z_max, "z_max")?,
                phi,
            );
            place(s.map_err(fail)?.with_accuracy(acc), xf)
        }
        ShapeKind::Disk => {
            let inner = opt(&d.inner_radius, "inner_radius")?.unwrap_or(0.0);
            let h = opt(&d.height, "height")?.unwrap_or(0.0);
            place(
                Disk::new(num(&d.radius, "radius")?, inner, h, phi).map_err(fail)?,
                xf,
            )
        }
        ShapeKind::Quadric => {
            let m = c.required(at, o, &d.matrix, "matrix")?;
            let rows: [f32; 16] = m.get_ref().as_slice().try_into().map_err(|_| {
                c.err(
                    m.span(),
                    key("matrix"),
                    format!(
                        "needs 16 numbers (symmetric 4×4, row-major), got {}",
                        m.get_ref().len()
                    ),
                )
            })?;
            place(
                Quadric::new(rows, bounds()?)
                    .map_err(fail)?
                    .with_accuracy(acc),
                xf,
            )
        }
        ShapeKind::Cuboid => place(
            Cuboid::new(vec(&d.min, "min")?, vec(&d.max, "max")?).map_err(fail)?,
            xf,
        ),
        ShapeKind::Torus => {
            let s = Torus::new(
                num(&d.major_radius, "major_radius")?,
                num(&d.minor_radius, "minor_radius")?,
            );
            place(s.map_err(fail)?.with_accuracy(acc), xf)
        }
        ShapeKind::Implicit => {
            let expr = c.required(at, o, &d.expr, "expr")?.get_ref();
            let s = Implicit::from_expr(expr, bounds()?);
            place(s.map_err(fail)?.with_accuracy(acc), xf)
        }
        ShapeKind::Parametric => {
            let text = |v: &'_ Option<Spanned<String>>, name: &str| {
                c.required(at, o, v, name).map(|s| s.get_ref().clone())
            };
            let (x, y, z) = (text(&d.x, "x")?, text(&d.y, "y")?, text(&d.z, "z")?);
            let s = Parametric::from_exprs(&x, &y, &z, range2(&d.u, "u")?, range2(&d.v, "v")?);
            place(s.map_err(fail)?.with_accuracy(acc), xf)
        }
        ShapeKind::Plane => place(
            Plane::new(vec(&d.point, "point")?, vec(&d.normal, "normal")?).map_err(fail)?,
            xf,
        ),
        ShapeKind::Fluid => crate::fluid::build(c, at, o, acc, xf)?,
        ShapeKind::Mesh => {
            let p = c.required(at, o, &d.path, "path")?;
            let file = load_mesh(c, at, p, acc)?;
            let (meshes, instances) = (&file.meshes, &file.instances);
            let material_of = |mesh: &Mesh| {
                let m = mesh.data().material?;
                file.materials.get(m).copied()
            };
            match (meshes.as_slice(), instances.as_slice()) {
                // One mesh placed once as it is (an OBJ file): `prim` is its triangle index.
                ([mesh], [inst]) if inst.transform == Transform::IDENTITY => {
                    parts.push((0, material_of(mesh)));
                    place(Arc::clone(mesh), xf)
                }
                // Several meshes or placements (OBJ groups, glTF nodes): a two-level BVH.
                _ => {
                    let set = InstanceSet::new(
                        meshes.clone(),
                        instances.clone(),
                        &BuildConfig::from_accuracy(acc),
                    )
                    .map_err(|e| c.err(p.span(), key("path"), format!("{}: {e}", p.get_ref())))?;
                    for (i, inst) in instances.iter().enumerate() {
                        parts.push((set.first_prim(i), material_of(&meshes[inst.mesh])));
                    }
                    place(set, xf)
                }
            }
        }
    };
    Ok((shape, parts))
}

/// A constructor's error, pointed at the key it names (`` `radius` must be > 0 ``).
fn shape_error(c: &Compiler<'_>, at: &str, o: &Spanned<ObjectDesc>, e: &ShapeError) -> SceneError {
    let msg = e.to_string();
    let named = msg
        .split_once('`')
        .and_then(|(_, r)| r.split_once('`'))
        .map(|(n, rest)| (n, rest.trim_start()));
    let present = o.get_ref().present_keys();
    let string_keys = [
        ("expr", &o.get_ref().expr),
        ("x", &o.get_ref().x),
        ("y", &o.get_ref().y),
        ("z", &o.get_ref().z),
    ];
    if let Some((name, rest)) = named {
        // A key the constructor names...
        if let Some((key, span)) = present.iter().find(|(key, _)| *key == name) {
            return c.err(
                span.clone(),
                format!("{at}.{key}"),
                rest.trim_start_matches("= ").to_owned(),
            );
        }
        // ...or an expression it could not parse, found by its text.
        if let Some((key, Some(v))) = string_keys
            .iter()
            .find(|(_, v)| v.as_ref().is_some_and(|v| v.get_ref() == name))
        {
            return c.err(v.span(), format!("{at}.{key}"), msg);
        }
    }
    let span = o.get_ref().shape.as_ref().map_or(o.span(), Spanned::span);
    c.err(span, format!("{at}.shape"), msg)
}

/// The meshes of file `path` (relative to the scene), loaded and built once per accuracy.
pub(crate) fn load_mesh(
    c: &mut Compiler<'_>,
    at: &str,
    path: &Spanned<String>,
    acc: Accuracy,
) -> Result<SharedMesh, SceneError> {
    let file = c.resolve(path.get_ref());
    let cache_key = (
        std::fs::canonicalize(&file).unwrap_or_else(|_| file.clone()),
        acc,
    );
    if let Some(m) = c.meshes.get(&cache_key) {
        return Ok(Arc::clone(m));
    }
    let err = |e: raycast_mesh::MeshError| c.err(path.span(), format!("{at}.path"), e.to_string());
    let loaded = raycast_mesh::load_file(&file).map_err(err)?;
    let options = MeshOptions::from_accuracy(acc);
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
            render_material(m).map_err(|e| {
                let what = format!("{}: material \"{}\": {e}", file.display(), m.name);
                c.err(path.span(), format!("{at}.path"), what)
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let shared: SharedMesh = Arc::new(MeshFile {
        meshes,
        instances: loaded.instances,
        materials,
    });
    c.meshes.insert(cache_key, Arc::clone(&shared));
    Ok(shared)
}
