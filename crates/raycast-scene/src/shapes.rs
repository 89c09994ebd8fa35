//! The analytic shape kinds: one struct of keys each (the canonical frames of
//! `raycast-shapes`; its constructors validate the values), each building its shape.

use crate::SceneError;
use crate::ctx::{BoundsDesc, Ctx, Parts, V3};
use crate::geometry::Object;
use crate::kinds::{ShapeSpec, Site};
use glam::Vec3A;
use raycast_core::{Accuracy, Transform};
use raycast_shapes::{
    Cone, Cuboid, Cylinder, Disk, Ellipsoid, Hyperboloid, Implicit, Paraboloid, Parametric, Plane,
    Quad, Quadric, Sphere, Torus,
};
use serde::Deserialize;
use toml::Spanned;

/// Reads a shape's keys: each a finite value, under its key path.
struct Keys<'c, 's> {
    cx: &'c Ctx<'c>,
    site: &'c Site<'s>,
}

impl Keys<'_, '_> {
    fn num(&self, v: &Spanned<f32>, name: &str) -> Result<f32, SceneError> {
        self.cx.finite(v, &self.site.key(name))
    }
    fn opt(&self, v: &Option<Spanned<f32>>, name: &str) -> Result<Option<f32>, SceneError> {
        v.as_ref().map(|v| self.num(v, name)).transpose()
    }
    fn vec(&self, v: &Spanned<V3>, name: &str) -> Result<Vec3A, SceneError> {
        self.cx.finite(v, &self.site.key(name))
    }
    fn range(&self, v: &Spanned<[f32; 2]>, name: &str) -> Result<[f32; 2], SceneError> {
        self.cx.finite(v, &self.site.key(name))
    }
    fn phi(&self, v: &Option<Spanned<f32>>) -> Result<f32, SceneError> {
        Ok(self.opt(v, "phi_max")?.unwrap_or(360.0))
    }
}

/// A constructor's result, its error located at the key it names.
fn built<T>(
    cx: &Ctx<'_>,
    site: &Site<'_>,
    r: Result<T, raycast_shapes::ShapeError>,
) -> Result<T, SceneError> {
    r.map_err(|e| site.shape_error(cx, &e))
}

/// `shape = "sphere"`: `center = [0, 0, 0]`, `radius`, `z_min`, `z_max`, `phi_max`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SphereKeys {
    center: Option<Spanned<V3>>,
    radius: Spanned<f32>,
    z_min: Option<Spanned<f32>>,
    z_max: Option<Spanned<f32>>,
    phi_max: Option<Spanned<f32>>,
}

impl SphereKeys {
    fn partial(&self) -> bool {
        self.z_min.is_some() || self.z_max.is_some() || self.phi_max.is_some()
    }
}

/// The [`ShapeSpec`] of a kind whose keys make one shape by the kind's method `$shape`.
macro_rules! one_shape {
    ($keys:ty, $shape:ident) => {
        impl ShapeSpec for $keys {
            fn build(
                &self,
                cx: &mut Ctx<'_>,
                site: &Site<'_>,
                _: Accuracy,
                xf: Option<Transform>,
            ) -> Result<(Object, Parts), SceneError> {
                Ok((Object::shape(self.$shape(cx, site)?, xf), Parts::new()))
            }
        }
    };
}

impl ShapeSpec for SphereKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let k = Keys { cx, site };
        let phi = k.phi(&self.phi_max)?;
        let center = cx.finite_or(&self.center, &site.key("center"), Vec3A::ZERO)?;
        let r = k.num(&self.radius, "radius")?;
        let s = if self.partial() {
            let lo = k.opt(&self.z_min, "z_min")?.unwrap_or(-r);
            let hi = k.opt(&self.z_max, "z_max")?.unwrap_or(r);
            Sphere::partial(center, r, lo, hi, phi)
        } else {
            Sphere::new(center, r)
        };
        let s = built(cx, site, s)?.with_accuracy(acc);
        Ok((Object::shape(s, xf), Parts::new()))
    }
}

/// `shape = "ellipsoid"`: `radii`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EllipsoidKeys {
    radii: Spanned<V3>,
}

impl ShapeSpec for EllipsoidKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let k = Keys { cx, site };
        let s = built(cx, site, Ellipsoid::new(k.vec(&self.radii, "radii")?))?;
        Ok((Object::shape(s.with_accuracy(acc), xf), Parts::new()))
    }
}

/// `shape = "cylinder"`: `radius`, `z_min`, `z_max`, `phi_max = 360`, `closed = false`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CylinderKeys {
    radius: Spanned<f32>,
    z_min: Spanned<f32>,
    z_max: Spanned<f32>,
    phi_max: Option<Spanned<f32>>,
    closed: Option<bool>,
}

impl ShapeSpec for CylinderKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let k = Keys { cx, site };
        let phi = k.phi(&self.phi_max)?;
        let s = Cylinder::new(
            k.num(&self.radius, "radius")?,
            k.num(&self.z_min, "z_min")?,
            k.num(&self.z_max, "z_max")?,
            phi,
            self.closed.unwrap_or(false),
        );
        let s = built(cx, site, s)?.with_accuracy(acc);
        Ok((Object::shape(s, xf), Parts::new()))
    }
}

/// `shape = "cone"`: `radius`, `height`, `z_min = 0`, `z_max = height`, `phi_max = 360`,
/// `closed = false`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ConeKeys {
    radius: Spanned<f32>,
    height: Spanned<f32>,
    z_min: Option<Spanned<f32>>,
    z_max: Option<Spanned<f32>>,
    phi_max: Option<Spanned<f32>>,
    closed: Option<bool>,
}

impl ShapeSpec for ConeKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let k = Keys { cx, site };
        let phi = k.phi(&self.phi_max)?;
        let h = k.num(&self.height, "height")?;
        let mut s = built(cx, site, Cone::new(k.num(&self.radius, "radius")?, h, phi))?;
        if self.z_min.is_some() || self.z_max.is_some() {
            let lo = k.opt(&self.z_min, "z_min")?.unwrap_or(0.0);
            let hi = k.opt(&self.z_max, "z_max")?.unwrap_or(h);
            s = built(cx, site, s.z_range(lo, hi))?;
        }
        let s = s.caps(self.closed.unwrap_or(false)).with_accuracy(acc);
        Ok((Object::shape(s, xf), Parts::new()))
    }
}

/// `shape = "paraboloid"`: `radius`, `z_min = 0`, `z_max`, `phi_max = 360`,
/// `closed = false`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ParaboloidKeys {
    radius: Spanned<f32>,
    z_min: Option<Spanned<f32>>,
    z_max: Spanned<f32>,
    phi_max: Option<Spanned<f32>>,
    closed: Option<bool>,
}

impl ShapeSpec for ParaboloidKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let k = Keys { cx, site };
        let phi = k.phi(&self.phi_max)?;
        let lo = k.opt(&self.z_min, "z_min")?.unwrap_or(0.0);
        let s = Paraboloid::new(
            k.num(&self.radius, "radius")?,
            lo,
            k.num(&self.z_max, "z_max")?,
            phi,
        );
        let s = built(cx, site, s)?;
        let s = s.caps(self.closed.unwrap_or(false)).with_accuracy(acc);
        Ok((Object::shape(s, xf), Parts::new()))
    }
}

/// `shape = "hyperboloid"`: `radii`, `sheets = 1`, `z_min`, `z_max`, `phi_max = 360`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct HyperboloidKeys {
    radii: Spanned<V3>,
    sheets: Option<Spanned<u8>>,
    z_min: Spanned<f32>,
    z_max: Spanned<f32>,
    phi_max: Option<Spanned<f32>>,
}

impl ShapeSpec for HyperboloidKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let k = Keys { cx, site };
        let phi = k.phi(&self.phi_max)?;
        let s = Hyperboloid::new(
            k.vec(&self.radii, "radii")?,
            self.sheets.as_ref().map_or(1, |s| *s.get_ref()),
            k.num(&self.z_min, "z_min")?,
            k.num(&self.z_max, "z_max")?,
            phi,
        );
        let s = built(cx, site, s)?.with_accuracy(acc);
        Ok((Object::shape(s, xf), Parts::new()))
    }
}

/// `shape = "disk"`: `radius`, `inner_radius = 0`, `height = 0`, `phi_max = 360`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DiskKeys {
    radius: Spanned<f32>,
    inner_radius: Option<Spanned<f32>>,
    height: Option<Spanned<f32>>,
    phi_max: Option<Spanned<f32>>,
}

impl DiskKeys {
    fn disk(&self, cx: &Ctx<'_>, site: &Site<'_>) -> Result<Disk, SceneError> {
        let k = Keys { cx, site };
        let phi = k.phi(&self.phi_max)?;
        let inner = k.opt(&self.inner_radius, "inner_radius")?.unwrap_or(0.0);
        let h = k.opt(&self.height, "height")?.unwrap_or(0.0);
        let r = k.num(&self.radius, "radius")?;
        built(cx, site, Disk::new(r, inner, h, phi))
    }
}

one_shape!(DiskKeys, disk);

/// `shape = "quad"`: `corner`, `edge_u`, `edge_v`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct QuadKeys {
    corner: Spanned<V3>,
    edge_u: Spanned<V3>,
    edge_v: Spanned<V3>,
}

impl QuadKeys {
    fn quad(&self, cx: &Ctx<'_>, site: &Site<'_>) -> Result<Quad, SceneError> {
        let k = Keys { cx, site };
        let q = Quad::new(
            k.vec(&self.corner, "corner")?,
            k.vec(&self.edge_u, "edge_u")?,
            k.vec(&self.edge_v, "edge_v")?,
        );
        built(cx, site, q)
    }
}

one_shape!(QuadKeys, quad);

/// `shape = "quadric"`: `matrix` (16 numbers, symmetric, row-major), `bounds`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct QuadricKeys {
    matrix: Spanned<Vec<f32>>,
    bounds: Spanned<BoundsDesc>,
}

impl ShapeSpec for QuadricKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let m = &self.matrix;
        let rows: [f32; 16] = m.get_ref().as_slice().try_into().map_err(|_| {
            cx.err(
                m.span(),
                site.key("matrix"),
                format!(
                    "needs 16 numbers (symmetric 4×4, row-major), got {}",
                    m.get_ref().len()
                ),
            )
        })?;
        let bounds = cx.bounds(site.at, &self.bounds)?;
        let s = built(cx, site, Quadric::new(rows, bounds))?.with_accuracy(acc);
        Ok((Object::shape(s, xf), Parts::new()))
    }
}

/// `shape = "cuboid"`: `min`, `max`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CuboidKeys {
    min: Spanned<V3>,
    max: Spanned<V3>,
}

impl CuboidKeys {
    fn cuboid(&self, cx: &Ctx<'_>, site: &Site<'_>) -> Result<Cuboid, SceneError> {
        let k = Keys { cx, site };
        let c = Cuboid::new(k.vec(&self.min, "min")?, k.vec(&self.max, "max")?);
        built(cx, site, c)
    }
}

one_shape!(CuboidKeys, cuboid);

/// `shape = "torus"`: `major_radius`, `minor_radius` (about the z axis).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TorusKeys {
    major_radius: Spanned<f32>,
    minor_radius: Spanned<f32>,
}

impl ShapeSpec for TorusKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let k = Keys { cx, site };
        let s = Torus::new(
            k.num(&self.major_radius, "major_radius")?,
            k.num(&self.minor_radius, "minor_radius")?,
        );
        let s = built(cx, site, s)?.with_accuracy(acc);
        Ok((Object::shape(s, xf), Parts::new()))
    }
}

/// `shape = "implicit"`: `expr` (in `x`, `y`, `z`), `bounds`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ImplicitKeys {
    expr: Spanned<String>,
    bounds: Spanned<BoundsDesc>,
}

impl ShapeSpec for ImplicitKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let bounds = cx.bounds(site.at, &self.bounds)?;
        let s = Implicit::from_expr(self.expr.get_ref(), bounds);
        let s = built(cx, site, s)?.with_accuracy(acc);
        Ok((Object::shape(s, xf), Parts::new()))
    }
}

/// `shape = "parametric"`: `x`, `y`, `z` (expressions in `u`, `v`), `u = [a, b]`,
/// `v = [a, b]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ParametricKeys {
    x: Spanned<String>,
    y: Spanned<String>,
    z: Spanned<String>,
    u: Spanned<[f32; 2]>,
    v: Spanned<[f32; 2]>,
}

impl ShapeSpec for ParametricKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let k = Keys { cx, site };
        let s = Parametric::from_exprs(
            self.x.get_ref(),
            self.y.get_ref(),
            self.z.get_ref(),
            k.range(&self.u, "u")?,
            k.range(&self.v, "v")?,
        );
        let s = built(cx, site, s)?.with_accuracy(acc);
        Ok((Object::shape(s, xf), Parts::new()))
    }
}

/// `shape = "plane"`: `point`, `normal`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlaneKeys {
    point: Spanned<V3>,
    normal: Spanned<V3>,
}

impl ShapeSpec for PlaneKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        _: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let k = Keys { cx, site };
        let s = Plane::new(k.vec(&self.point, "point")?, k.vec(&self.normal, "normal")?);
        Ok((Object::shape(built(cx, site, s)?, xf), Parts::new()))
    }
}
