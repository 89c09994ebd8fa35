//! The scene description as read from the value tree (`crate::tree`): plain serde structs
//! for the sections, every table with `deny_unknown_fields` and every value checked after
//! reading wrapped in [`Spanned`] so its error can point at it; and objects, read in two
//! steps: the object's table first, then, by its `shape`, `csg` or `instance` key, the
//! struct of that kind ([`SHAPES`] lists the shape kinds).

use crate::ctx::{TransformDesc, V3};
use crate::kinds::{COMMON, Kind, ShapeSpec};
use crate::tree::{At, DeError, Node, Problem, decode, did_you_mean, one_of};
use serde::Deserialize;
use serde::de::IgnoredAny;
use std::ops::Range;
use toml::Spanned;

/// Every `shape = "..."` kind, in the order messages list them. A new kind is its struct
/// (with [`ShapeSpec`]) and one line here.
pub(crate) const SHAPES: &[Kind] = &[
    Kind::of::<crate::shapes::SphereKeys>("sphere"),
    Kind::of::<crate::shapes::EllipsoidKeys>("ellipsoid"),
    Kind::of::<crate::shapes::CylinderKeys>("cylinder"),
    Kind::of::<crate::shapes::ConeKeys>("cone"),
    Kind::of::<crate::shapes::ParaboloidKeys>("paraboloid"),
    Kind::of::<crate::shapes::HyperboloidKeys>("hyperboloid"),
    Kind::of::<crate::shapes::DiskKeys>("disk"),
    Kind::of::<crate::shapes::QuadKeys>("quad"),
    Kind::of::<crate::shapes::QuadricKeys>("quadric"),
    Kind::of::<crate::shapes::CuboidKeys>("cuboid"),
    Kind::of::<crate::shapes::TorusKeys>("torus"),
    Kind::of::<crate::shapes::ImplicitKeys>("implicit"),
    Kind::of::<crate::shapes::ParametricKeys>("parametric"),
    Kind::of::<crate::shapes::PlaneKeys>("plane"),
    Kind::of::<crate::mesh::MeshKeys>("mesh"),
    Kind::of::<crate::triangles::TrianglesKeys>("triangles"),
    Kind::of::<crate::fluid::FluidKeys>("fluid"),
];

/// The keys of a CSG node.
const CSG_KEYS: &[&str] = &["csg", "left", "right", "children", "material", "transform"];

/// The whole file.
pub(crate) struct SceneDesc<'n> {
    pub camera: Spanned<CameraDesc>,
    pub film: FilmDesc,
    pub render: RenderDesc,
    pub light: Vec<Spanned<LightDesc>>,
    pub material: Vec<crate::materials::MaterialDesc>,
    pub environment: Option<Spanned<EnvironmentDesc>>,
    pub object: Vec<ObjectDesc<'n>>,
    pub group: Vec<GroupDesc<'n>>,
}

/// The sections serde reads as they are; `object` and `group` are read by kind.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Sections {
    camera: Spanned<CameraDesc>,
    #[serde(default)]
    film: FilmDesc,
    #[serde(default)]
    render: RenderDesc,
    #[serde(default)]
    light: Vec<Spanned<LightDesc>>,
    #[serde(rename = "material")]
    _material: Option<IgnoredAny>,
    environment: Option<Spanned<EnvironmentDesc>>,
    #[serde(rename = "object")]
    _object: Option<IgnoredAny>,
    #[serde(rename = "group")]
    _group: Option<IgnoredAny>,
    /// Substituted before the scene is read (`crate::vars`).
    #[serde(rename = "vars")]
    _vars: Option<IgnoredAny>,
}

impl<'n> SceneDesc<'n> {
    /// Reads the description from the file's tree.
    pub fn decode(root: &'n Node<'n>) -> Result<Self, DeError> {
        let s: Sections = decode(root, &At::Root)?;
        let object = match root.get("object") {
            None => Vec::new(),
            Some(list) => items(list, &At::Key(&At::Root, "object"), "object")?,
        };
        let mut material = Vec::new();
        if let Some(list) = root.get("material") {
            let at = At::Key(&At::Root, "material");
            let Some(tables) = as_array(list) else {
                return Err(located(list, &at, list.not_a("a sequence")));
            };
            for (k, node) in tables.iter().enumerate() {
                let path = format!("material[{k}]");
                let m = crate::materials::MaterialDesc::decode(node, &At::Index(&at, k), &path)?;
                material.push(m);
            }
        }
        let mut group = Vec::new();
        if let Some(list) = root.get("group") {
            let at = At::Key(&At::Root, "group");
            let Some(tables) = as_array(list) else {
                return Err(located(list, &at, list.not_a("a sequence")));
            };
            for (g, node) in tables.iter().enumerate() {
                let at = At::Index(&at, g);
                let head: GroupHead = decode(node, &at)?;
                let objects = match node.get("objects") {
                    None => Vec::new(),
                    Some(list) => {
                        let path = format!("group[{g}].objects");
                        items(list, &At::Key(&at, "objects"), &path)?
                    }
                };
                group.push(GroupDesc {
                    name: head.name,
                    objects,
                });
            }
        }
        Ok(Self {
            camera: s.camera,
            film: s.film,
            render: s.render,
            light: s.light,
            material,
            environment: s.environment,
            object,
            group,
        })
    }
}

fn as_array<'a, 'n>(n: &'a Node<'n>) -> Option<&'a [Node<'n>]> {
    match &n.value {
        crate::tree::Value::Array(items) => Some(items),
        _ => None,
    }
}

/// `e` about `node` at `at`, unless it is located already.
fn located(node: &Node<'_>, at: &At<'_>, mut e: DeError) -> DeError {
    e.span.get_or_insert_with(|| node.span.clone());
    e.key.get_or_insert_with(|| at.to_string());
    e
}

/// The objects of an array of object tables at `at` (key path `path`).
fn items<'n>(list: &'n Node<'n>, at: &At<'_>, path: &str) -> Result<Vec<ObjectDesc<'n>>, DeError> {
    let Some(nodes) = as_array(list) else {
        return Err(located(list, at, list.not_a("a sequence")));
    };
    nodes
        .iter()
        .enumerate()
        .map(|(k, node)| ObjectDesc::decode(node, &At::Index(at, k), format!("{path}[{k}]")))
        .collect()
}

/// `[[group]]`: named objects placed together by `instance = "name"`.
pub(crate) struct GroupDesc<'n> {
    pub name: Spanned<String>,
    pub objects: Vec<ObjectDesc<'n>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GroupHead {
    name: Spanned<String>,
    #[serde(rename = "objects")]
    _objects: Option<IgnoredAny>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    /// One of `Camera::PROJECTIONS`; absent: perspective.
    pub kind: Option<Spanned<String>>,
    pub eye: Spanned<V3>,
    pub look_at: Spanned<V3>,
    pub up: Option<Spanned<V3>>,
    pub fov_y: Option<Spanned<f32>>,
    pub height: Option<Spanned<f32>>,
    /// `true`: the image mirrored left to right (`Camera::mirrored`).
    pub mirror_x: Option<bool>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmDesc {
    pub width: Option<Spanned<u32>>,
    pub height: Option<Spanned<u32>>,
    pub spp: Option<Spanned<u32>>,
    pub exposure: Option<Spanned<f32>>,
    /// A `Curve` name; absent: the default curve.
    pub tonemap: Option<Spanned<String>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderDesc {
    /// A `Filter` name; absent: the box filter.
    pub filter: Option<Spanned<String>>,
    /// An `Integrator` name; absent: `phong` when every material is Phong and nothing
    /// emits, else `path`.
    pub integrator: Option<Spanned<String>>,
    pub max_depth: Option<Spanned<i64>>,
    pub rr_depth: Option<Spanned<i64>>,
    pub background: Option<Spanned<V3>>,
    pub ambient: Option<Spanned<V3>>,
    /// The default preset of every object, the fluid root method and the path estimator.
    pub accuracy: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightDesc {
    /// One of `Light::KINDS`.
    pub kind: Spanned<String>,
    pub position: Option<Spanned<V3>>,
    pub direction: Option<Spanned<V3>>,
    pub intensity: Spanned<V3>,
    pub cone_deg: Option<Spanned<f32>>,
    pub falloff_deg: Option<Spanned<f32>>,
    /// A spot's fade: `"smoothstep"` (default) or `"linear"`.
    pub falloff: Option<Spanned<String>>,
}

/// `[environment]`: `radiance = [r, g, b]`, or `map = "file.exr"` with `scale`,
/// `transform` and `layout`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentDesc {
    pub radiance: Option<Spanned<V3>>,
    pub map: Option<Spanned<String>>,
    pub scale: Option<Spanned<f32>>,
    /// Turns the map (a rotation; its translation is irrelevant to directions).
    pub transform: Option<Spanned<TransformDesc>>,
    /// The map's texel layout, one of `raycast_render::EnvLayout::NAMES`.
    pub layout: Option<Spanned<String>>,
}

/// One `[[object]]`, a group's member or a CSG operand.
pub(crate) struct ObjectDesc<'n> {
    /// Its key path: `object[2]`, `group[0].objects[1]`, `object[0].left`.
    pub at: String,
    /// Its table.
    pub node: &'n Node<'n>,
    pub transform: Option<Spanned<TransformDesc>>,
    pub kind: ObjectKind<'n>,
}

/// What an object is.
pub(crate) enum ObjectKind<'n> {
    /// `shape = "..."`.
    Shape(ShapeDesc),
    /// `csg = "..."`.
    Csg(CsgDesc<'n>),
    /// `instance = "group"`.
    Instance(Spanned<String>),
}

/// A shape: its kind, its own keys, and the keys every shape object takes.
pub(crate) struct ShapeDesc {
    pub kind: &'static Kind,
    pub spec: Box<dyn ShapeSpec>,
    pub material: Option<Spanned<String>>,
    pub accuracy: Option<Spanned<String>>,
}

/// A CSG node: its operator (`raycast_csg::Op::from_name` of its `csg` key) and its
/// operands (`left` and `right`, or `children`).
#[cfg_attr(not(feature = "csg"), allow(dead_code))]
pub(crate) struct CsgDesc<'n> {
    #[cfg(feature = "csg")]
    pub op: raycast_csg::Op,
    pub material: Option<Spanned<String>>,
    pub operands: Vec<ObjectDesc<'n>>,
}

impl ObjectDesc<'_> {
    /// `sphere`, `mesh`, … `csg` or `instance`, for messages and `raycast info`.
    pub fn kind_name(&self) -> &'static str {
        match &self.kind {
            ObjectKind::Shape(s) => s.kind.name,
            ObjectKind::Csg(_) => "csg",
            ObjectKind::Instance(_) => "instance",
        }
    }

    /// The `material` key.
    pub fn material(&self) -> Option<&Spanned<String>> {
        match &self.kind {
            ObjectKind::Shape(s) => s.material.as_ref(),
            ObjectKind::Csg(c) => c.material.as_ref(),
            ObjectKind::Instance(_) => None,
        }
    }
}

/// A located error at the value of key `key` of `node` (at key path `path`).
fn at_value(node: &Node<'_>, path: &str, key: &str, problem: impl Into<String>) -> DeError {
    let span = node.get(key).map_or(node.span.clone(), |v| v.span.clone());
    DeError {
        key: Some(format!("{path}.{key}")),
        ..DeError::at(span, problem)
    }
}

/// The value of key `key` of the table `node` (at `at`), read as a `T`.
fn field<T: serde::de::DeserializeOwned>(
    node: &Node<'_>,
    at: &At<'_>,
    key: &str,
) -> Result<Option<T>, DeError> {
    node.get(key)
        .map(|v| decode(v, &At::Key(at, key)))
        .transpose()
}

impl<'n> ObjectDesc<'n> {
    /// Reads the object table `node` at `at` (key path `path`).
    pub fn decode(node: &'n Node<'n>, at: &At<'_>, path: String) -> Result<Self, DeError> {
        let Some(entries) = node.table() else {
            return Err(located(node, at, node.not_a("a table")));
        };
        let transform = field(node, at, "transform")?;
        let has = |k: &str| node.get(k).is_some();
        let kind = match (node.get("shape"), has("csg"), node.get("instance")) {
            (_, _, Some(_)) => {
                let extra = entries
                    .iter()
                    .find(|e| !matches!(e.key.as_ref(), "instance" | "transform"));
                if let Some(e) = extra {
                    return Err(at_value(
                        node,
                        &path,
                        &e.key,
                        "not a key of an instance (it takes `instance` and `transform`; the \
                         group's objects carry their own shapes and materials)",
                    ));
                }
                ObjectKind::Instance(
                    field(node, at, "instance")?
                        .unwrap_or_else(|| Spanned::new(node.span.clone(), String::new())),
                )
            }
            (Some(_), true, None) => {
                return Err(at_value(
                    node,
                    &path,
                    "csg",
                    "an object has either `shape` or `csg`, not both",
                ));
            }
            (Some(shape), false, None) => ObjectKind::Shape(Self::shape(node, shape, at, &path)?),
            (None, true, None) => ObjectKind::Csg(Self::csg(node, at, &path)?),
            (None, false, None) => {
                return Err(DeError {
                    key: Some(format!("{path}.shape")),
                    ..DeError::at(
                        node.span.clone(),
                        "missing: an object needs `shape` (or `csg` for a CSG tree)",
                    )
                });
            }
        };
        Ok(Self {
            at: path,
            node,
            transform,
            kind,
        })
    }

    /// A `shape = "..."` object: the kind's own struct from the table without [`COMMON`].
    fn shape(
        node: &'n Node<'n>,
        shape: &Node<'_>,
        at: &At<'_>,
        path: &str,
    ) -> Result<ShapeDesc, DeError> {
        let shape_at = At::Key(at, "shape");
        let name = shape
            .as_str()
            .ok_or_else(|| located(shape, &shape_at, shape.not_a("a string")))?;
        let Some(kind) = SHAPES.iter().find(|k| k.name == name) else {
            let names: Vec<&str> = SHAPES.iter().map(|k| k.name).collect();
            let e = DeError::at(
                shape.span.clone(),
                format!(
                    "unknown variant `{name}`, {}{}",
                    one_of(&names),
                    did_you_mean(name, &names)
                ),
            );
            return Err(located(shape, &shape_at, e));
        };
        if let Some(k) = ["left", "right", "children"]
            .into_iter()
            .find(|k| node.get(k).is_some())
        {
            return Err(at_value(
                node,
                path,
                k,
                format!("not a key of shape `{name}` (a key of `csg` nodes)"),
            ));
        }
        let material = field(node, at, "material")?;
        let accuracy = field(node, at, "accuracy")?;
        // The kind's own keys; a nested table's (`bounds`) keep serde's words.
        let own_key = |e: &DeError, k: &str| e.key.as_deref() == Some(&format!("{path}.{k}"));
        let spec = (kind.decode)(node, at).map_err(|e| match &e.problem {
            Problem::MissingKey(k) if own_key(&e, k) => DeError {
                key: Some(format!("{path}.{k}")),
                ..DeError::at(
                    node.span.clone(),
                    format!("missing: shape `{name}` needs it"),
                )
            },
            Problem::UnknownKey(k, own) if own_key(&e, k) => {
                let elsewhere = SHAPES
                    .iter()
                    .any(|other| (other.keys)().contains(&k.as_str()));
                if elsewhere {
                    at_value(
                        node,
                        path,
                        k,
                        format!("not a key of shape `{name}` (its keys: {})", own.join(", ")),
                    )
                } else {
                    let mut all: Vec<&str> = own.to_vec();
                    all.extend(&COMMON[1..]);
                    DeError {
                        message: format!(
                            "unknown field `{k}`{} (the keys of shape `{name}`: {}; of every \
                             object: {})",
                            crate::tree::nearest(k, &all)
                                .map_or_else(String::new, |n| format!(", did you mean `{n}`?")),
                            own.join(", "),
                            COMMON[1..].join(", ")
                        ),
                        ..e
                    }
                }
            }
            _ => e,
        })?;
        Ok(ShapeDesc {
            kind,
            spec,
            material,
            accuracy,
        })
    }

    /// A `csg = "..."` node and its operands.
    fn csg(node: &'n Node<'n>, at: &At<'_>, path: &str) -> Result<CsgDesc<'n>, DeError> {
        for e in node.table().unwrap_or(&[]) {
            let key = e.key.as_ref();
            if key == "accuracy" {
                return Err(at_value(
                    node,
                    path,
                    key,
                    "not a key of a `csg` node: give each operand its own `accuracy`",
                ));
            }
            if !CSG_KEYS.contains(&key) {
                return Err(at_value(
                    node,
                    path,
                    key,
                    format!(
                        "not a key of a `csg` node{} (its keys: `csg`, `left` and `right` or \
                         `children`, `transform`, and `material` on a top-level object)",
                        did_you_mean(key, CSG_KEYS)
                    ),
                ));
            }
        }
        // Without the `csg` feature the node is an error at build, naming the feature.
        #[cfg(feature = "csg")]
        let op = {
            let op: Spanned<String> = field(node, at, "csg")?
                .unwrap_or_else(|| Spanned::new(node.span.clone(), String::new()));
            let names = raycast_csg::Op::ALL.map(raycast_csg::Op::name);
            raycast_csg::Op::from_name(op.get_ref()).ok_or_else(|| {
                at_value(
                    node,
                    path,
                    "csg",
                    format!(
                        "unknown variant `{}`, {}{}",
                        op.get_ref(),
                        one_of(&names),
                        did_you_mean(op.get_ref(), &names)
                    ),
                )
            })?
        };
        let material = field(node, at, "material")?;
        let operand = |key: &'static str, n: &'n Node<'n>| {
            ObjectDesc::decode(n, &At::Key(at, key), format!("{path}.{key}"))
        };
        let operands = match (node.get("left"), node.get("right"), node.get("children")) {
            (Some(l), Some(r), None) => vec![operand("left", l)?, operand("right", r)?],
            (None, None, Some(list)) => {
                let Some(children) = as_array(list) else {
                    let at = At::Key(at, "children");
                    return Err(located(list, &at, list.not_a("a sequence")));
                };
                if children.is_empty() {
                    return Err(at_value(
                        node,
                        path,
                        "children",
                        "is empty: a `csg` node needs at least one operand",
                    ));
                }
                let at = At::Key(at, "children");
                (children.iter().enumerate())
                    .map(|(i, c)| {
                        ObjectDesc::decode(c, &At::Index(&at, i), format!("{path}.children[{i}]"))
                    })
                    .collect::<Result<_, _>>()?
            }
            (_, _, Some(_)) => {
                return Err(at_value(
                    node,
                    path,
                    "children",
                    "use either `left` and `right` or `children`, not both",
                ));
            }
            (l, _, None) => {
                let missing = if l.is_none() { "left" } else { "right" };
                return Err(DeError {
                    key: Some(format!("{path}.{missing}")),
                    ..DeError::at(
                        node.span.clone(),
                        "missing: a `csg` node needs `left` and `right`, or `children`",
                    )
                });
            }
        };
        Ok(CsgDesc {
            #[cfg(feature = "csg")]
            op,
            material,
            operands,
        })
    }
}

/// The bytes of a node's value of `key`, or the node's own.
pub(crate) fn span_of(node: &Node<'_>, key: &str) -> Range<usize> {
    node.get(key).map_or(node.span.clone(), |v| v.span.clone())
}
