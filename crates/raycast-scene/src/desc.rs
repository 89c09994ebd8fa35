//! The scene description as written in TOML: plain serde structs, every table with
//! `deny_unknown_fields`, every value that is checked after parsing wrapped in
//! [`Spanned`] so that its error can point at it.

use serde::Deserialize;
use toml::Spanned;

/// Three numbers.
pub type V3 = [f32; 3];

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneDesc {
    pub camera: Spanned<CameraDesc>,
    #[serde(default)]
    pub film: FilmDesc,
    #[serde(default)]
    pub render: RenderDesc,
    #[serde(default)]
    pub light: Vec<Spanned<LightDesc>>,
    #[serde(default)]
    pub material: Vec<Spanned<MaterialDesc>>,
    pub environment: Option<Spanned<crate::material::EnvironmentDesc>>,
    #[serde(default)]
    pub object: Vec<Spanned<ObjectDesc>>,
    #[serde(default)]
    pub group: Vec<Spanned<GroupDesc>>,
    /// Substituted before the scene is read (`crate::vars`).
    #[serde(default, rename = "vars")]
    pub _vars: Option<serde::de::IgnoredAny>,
}

/// `[[group]]`: named objects placed together by `instance = "name"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupDesc {
    pub name: Spanned<String>,
    #[serde(default)]
    pub objects: Vec<Spanned<ObjectDesc>>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CameraKind {
    #[default]
    Perspective,
    Orthographic,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    #[serde(default)]
    pub kind: CameraKind,
    pub eye: Spanned<V3>,
    pub look_at: Spanned<V3>,
    pub up: Option<Spanned<V3>>,
    pub fov_y: Option<Spanned<f32>>,
    pub height: Option<Spanned<f32>>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CurveName {
    #[default]
    Aces,
    Reinhard,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmDesc {
    pub width: Option<Spanned<u32>>,
    pub height: Option<Spanned<u32>>,
    pub spp: Option<Spanned<u32>>,
    pub exposure: Option<Spanned<f32>>,
    #[serde(default)]
    pub tonemap: CurveName,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorName {
    #[default]
    Phong,
    Normals,
    Cast,
    Whitted,
    Path,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderDesc {
    #[serde(default)]
    pub filter: crate::film_keys::FilterName,
    /// Absent: `phong` when every material is Phong and nothing emits, else `path`.
    pub integrator: Option<IntegratorName>,
    pub max_depth: Option<Spanned<i64>>,
    pub rr_depth: Option<Spanned<i64>>,
    pub background: Option<Spanned<V3>>,
    pub ambient: Option<Spanned<V3>>,
    /// The default preset of every object, the fluid root method and the path estimator.
    pub accuracy: Option<Spanned<String>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LightKind {
    Point,
    Directional,
    Spot,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightDesc {
    pub kind: LightKind,
    pub position: Option<Spanned<V3>>,
    pub direction: Option<Spanned<V3>>,
    pub intensity: Spanned<V3>,
    pub cone_deg: Option<Spanned<f32>>,
    pub falloff_deg: Option<Spanned<f32>>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MaterialKind {
    #[default]
    Phong,
    Lambert,
    Emissive,
    Glass,
    Mirror,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDesc {
    pub name: Spanned<String>,
    #[serde(default)]
    pub kind: MaterialKind,
    pub ambient: Option<Spanned<V3>>,
    pub diffuse: Option<Spanned<V3>>,
    pub specular: Option<Spanned<V3>>,
    pub shininess: Option<Spanned<f32>>,
    pub texture: Option<Spanned<String>>,
    pub radiance: Option<Spanned<V3>>,
    pub ior: Option<Spanned<f32>>,
    pub absorption: Option<Spanned<V3>>,
    pub reflectance: Option<Spanned<V3>>,
}

/// `transform = { translate, rotate_deg, scale }` or `{ matrix = [16] }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransformDesc {
    pub translate: Option<Spanned<V3>>,
    pub rotate_deg: Option<Spanned<V3>>,
    pub scale: Option<Spanned<V3>>,
    pub matrix: Option<Spanned<Vec<f32>>>,
}

/// `bounds = { min, max }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsDesc {
    pub min: Spanned<V3>,
    pub max: Spanned<V3>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeKind {
    Sphere,
    Ellipsoid,
    Cylinder,
    Cone,
    Paraboloid,
    Hyperboloid,
    Disk,
    Quad,
    Quadric,
    Cuboid,
    Torus,
    Implicit,
    Parametric,
    Plane,
    Mesh,
    Fluid,
}

impl ShapeKind {
    pub const fn name(self) -> &'static str {
        match self {
            Self::Sphere => "sphere",
            Self::Ellipsoid => "ellipsoid",
            Self::Cylinder => "cylinder",
            Self::Cone => "cone",
            Self::Paraboloid => "paraboloid",
            Self::Hyperboloid => "hyperboloid",
            Self::Disk => "disk",
            Self::Quad => "quad",
            Self::Quadric => "quadric",
            Self::Cuboid => "cuboid",
            Self::Torus => "torus",
            Self::Implicit => "implicit",
            Self::Parametric => "parametric",
            Self::Plane => "plane",
            Self::Mesh => "mesh",
            Self::Fluid => "fluid",
        }
    }

    /// The shape's own keys (besides `shape`, `material`, `transform`, `accuracy`).
    pub const fn keys(self) -> &'static [&'static str] {
        match self {
            Self::Sphere => &["center", "radius", "z_min", "z_max", "phi_max"],
            Self::Ellipsoid => &["radii"],
            Self::Cylinder => &["radius", "z_min", "z_max", "phi_max", "closed"],
            Self::Cone => &["radius", "height", "z_min", "z_max", "phi_max", "closed"],
            Self::Paraboloid => &["radius", "z_min", "z_max", "phi_max", "closed"],
            Self::Hyperboloid => &["radii", "sheets", "z_min", "z_max", "phi_max"],
            Self::Disk => &["radius", "inner_radius", "height", "phi_max"],
            Self::Quad => &["corner", "edge_u", "edge_v"],
            Self::Quadric => &["matrix", "bounds"],
            Self::Cuboid => &["min", "max"],
            Self::Torus => &["major_radius", "minor_radius"],
            Self::Implicit => &["expr", "bounds"],
            Self::Parametric => &["x", "y", "z", "u", "v"],
            Self::Plane => &["point", "normal"],
            Self::Mesh => &["path"],
            Self::Fluid => &[
                "particles",
                "radius",
                "cell_size",
                "kernel_radius",
                "iso",
                "volume",
                "method",
                "smooth_normals",
            ],
        }
    }
}

/// A CSG node's operator, as `csg = "..."` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CsgOpName {
    Union,
    Intersection,
    Difference,
}

/// One `[[object]]`, or an operand of a CSG node: either a shape (`shape = "..."` and the
/// union of every shape's keys; [`ShapeKind::keys`] says which belong to which shape) or a
/// CSG node (`csg = "..."` with `left`/`right` or `children`, each an object of its own).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectDesc {
    pub shape: Option<Spanned<ShapeKind>>,
    pub instance: Option<Spanned<String>>,
    pub csg: Option<Spanned<CsgOpName>>,
    pub left: Option<Box<Spanned<ObjectDesc>>>,
    pub right: Option<Box<Spanned<ObjectDesc>>>,
    pub children: Option<Spanned<Vec<Spanned<ObjectDesc>>>>,
    pub material: Option<Spanned<String>>,
    pub transform: Option<Spanned<TransformDesc>>,
    pub accuracy: Option<Spanned<String>>,
    pub center: Option<Spanned<V3>>,
    pub radius: Option<Spanned<f32>>,
    pub z_min: Option<Spanned<f32>>,
    pub z_max: Option<Spanned<f32>>,
    pub phi_max: Option<Spanned<f32>>,
    pub radii: Option<Spanned<V3>>,
    pub closed: Option<Spanned<bool>>,
    pub height: Option<Spanned<f32>>,
    pub sheets: Option<Spanned<u8>>,
    pub inner_radius: Option<Spanned<f32>>,
    pub matrix: Option<Spanned<Vec<f32>>>,
    pub bounds: Option<Spanned<BoundsDesc>>,
    pub min: Option<Spanned<V3>>,
    pub max: Option<Spanned<V3>>,
    pub major_radius: Option<Spanned<f32>>,
    pub minor_radius: Option<Spanned<f32>>,
    pub expr: Option<Spanned<String>>,
    pub x: Option<Spanned<String>>,
    pub y: Option<Spanned<String>>,
    pub z: Option<Spanned<String>>,
    pub u: Option<Spanned<[f32; 2]>>,
    pub v: Option<Spanned<[f32; 2]>>,
    pub point: Option<Spanned<V3>>,
    pub corner: Option<Spanned<V3>>,
    pub edge_u: Option<Spanned<V3>>,
    pub edge_v: Option<Spanned<V3>>,
    pub normal: Option<Spanned<V3>>,
    pub path: Option<Spanned<String>>,
    // Fluid keys (see `crate::fluid`).
    pub particles: Option<Spanned<String>>,
    pub cell_size: Option<Spanned<f32>>,
    pub kernel_radius: Option<Spanned<f32>>,
    pub iso: Option<Spanned<f32>>,
    pub volume: Option<Spanned<String>>,
    pub method: Option<Spanned<String>>,
    pub smooth_normals: Option<Spanned<bool>>,
}

impl ObjectDesc {
    /// `sphere`, `mesh`, … or `csg`, for messages and `raycast info`.
    pub fn kind_name(&self) -> &'static str {
        match (&self.shape, &self.csg, &self.instance) {
            (Some(k), _, _) => k.get_ref().name(),
            (None, Some(_), _) => "csg",
            (None, None, Some(_)) => "instance",
            (None, None, None) => "object",
        }
    }

    /// The CSG node keys present in this object, with the span of each value.
    pub fn csg_keys(&self) -> Vec<(&'static str, std::ops::Range<usize>)> {
        [
            ("left", self.left.as_ref().map(|v| v.span())),
            ("right", self.right.as_ref().map(|v| v.span())),
            ("children", self.children.as_ref().map(Spanned::span)),
        ]
        .into_iter()
        .filter_map(|(k, sp)| sp.map(|sp| (k, sp)))
        .collect()
    }

    /// The shape keys present in this object, with the span of each value.
    pub fn present_keys(&self) -> Vec<(&'static str, std::ops::Range<usize>)> {
        fn s<T>(v: &Option<Spanned<T>>) -> Option<std::ops::Range<usize>> {
            v.as_ref().map(Spanned::span)
        }
        [
            ("center", s(&self.center)),
            ("radius", s(&self.radius)),
            ("z_min", s(&self.z_min)),
            ("z_max", s(&self.z_max)),
            ("phi_max", s(&self.phi_max)),
            ("radii", s(&self.radii)),
            ("closed", s(&self.closed)),
            ("height", s(&self.height)),
            ("sheets", s(&self.sheets)),
            ("inner_radius", s(&self.inner_radius)),
            ("matrix", s(&self.matrix)),
            ("bounds", s(&self.bounds)),
            ("min", s(&self.min)),
            ("max", s(&self.max)),
            ("major_radius", s(&self.major_radius)),
            ("minor_radius", s(&self.minor_radius)),
            ("expr", s(&self.expr)),
            ("x", s(&self.x)),
            ("y", s(&self.y)),
            ("z", s(&self.z)),
            ("u", s(&self.u)),
            ("v", s(&self.v)),
            ("point", s(&self.point)),
            ("corner", s(&self.corner)),
            ("edge_u", s(&self.edge_u)),
            ("edge_v", s(&self.edge_v)),
            ("normal", s(&self.normal)),
            ("path", s(&self.path)),
            ("particles", s(&self.particles)),
            ("cell_size", s(&self.cell_size)),
            ("kernel_radius", s(&self.kernel_radius)),
            ("iso", s(&self.iso)),
            ("volume", s(&self.volume)),
            ("method", s(&self.method)),
            ("smooth_normals", s(&self.smooth_normals)),
        ]
        .into_iter()
        .filter_map(|(k, sp)| sp.map(|sp| (k, sp)))
        .collect()
    }
}
