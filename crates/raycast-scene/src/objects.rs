//! `[[object]]` and `[[group]]`: each object built by its kind (a shape through its
//! [`ShapeSpec`](crate::kinds::ShapeSpec), a CSG node in `crate::csg`), and each placed
//! group expanded into its members, their transforms composed with the placement's once.

use crate::SceneError;
use crate::ctx::{Ctx, Parts, compose};
use crate::desc::{GroupDesc, ObjectDesc, ObjectKind, SceneDesc, ShapeDesc, span_of};
use crate::geometry::Object;
use crate::kinds::Site;
use raycast_core::{Aabb, Accuracy, Intersect, Transform};
use raycast_render::Material;
use std::collections::HashMap;
use toml::Spanned;

/// What one `[[object]]` became, for `raycast info`.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectInfo {
    /// The `shape` key.
    pub kind: &'static str,
    /// World-space bounds ([`Aabb::INFINITE`] for planes).
    pub bounds: Aabb,
}

/// One object of a scene, compiled: what [`crate::WorldBuilder`] takes.
pub(crate) struct Compiled {
    /// Its members with their first primitive ids (a placed group has several; an object
    /// of its own one, with `None`).
    pub members: Vec<(Object, Option<u32>)>,
    /// Its `material` (an index into the materials), `u32::MAX` for none.
    pub material: u32,
    /// Its materials by primitive, `(first_prim, material)`, when it has no `material` key.
    pub parts: Vec<(u32, u32)>,
}

/// The objects of a scene, compiled.
pub(crate) struct Objects {
    /// In object order.
    pub objects: Vec<Compiled>,
    pub info: Vec<ObjectInfo>,
}

/// Where object `o`'s keys were read.
pub(crate) fn site<'s>(o: &'s ObjectDesc<'s>) -> Site<'s> {
    Site {
        at: &o.at,
        node: o.node,
    }
}

/// The preset of shape `s` of object `o`: its `accuracy` key, else the scene's.
fn accuracy(cx: &Ctx<'_>, o: &ObjectDesc<'_>, s: &ShapeDesc) -> Result<Accuracy, SceneError> {
    let Some(a) = &s.accuracy else {
        return Ok(cx.accuracy);
    };
    let name = a.get_ref().as_str();
    (s.spec.accuracy_alias(name))
        .or_else(|| Accuracy::from_name(name))
        .ok_or_else(|| {
            let extra = if s.spec.accuracy_alias("watertight").is_some() {
                ", \"watertight\""
            } else {
                ""
            };
            cx.err(
                a.span(),
                format!("{}.accuracy", o.at),
                format!("unknown accuracy \"{name}\" (use \"fast\", \"robust\", \"exact\"{extra})"),
            )
        })
}

/// Builds object `o` (a shape or a CSG node), placed by its own transform after `outer`
/// (the transforms of the CSG nodes or placements above it, composed), with the materials
/// its file gives its parts. An instance builds nothing here (see [`place_group`]).
pub(crate) fn build(
    cx: &mut Ctx<'_>,
    o: &ObjectDesc<'_>,
    outer: Option<Transform>,
) -> Result<(Object, Parts), SceneError> {
    let own = cx.transform(&o.at, o.transform.as_ref())?;
    let transform = compose(outer, own);
    match &o.kind {
        ObjectKind::Shape(s) => {
            let acc = accuracy(cx, o, s)?;
            cx.features.insert(s.spec.feature());
            s.spec.build(cx, &site(o), acc, transform)
        }
        ObjectKind::Csg(c) => {
            cx.features.insert("csg");
            let (tree, parts) = crate::csg::build(cx, o, c, transform)?;
            Ok((Object::from(tree), parts))
        }
        ObjectKind::Instance(_) => Err(cx.err(
            span_of(o.node, "instance"),
            format!("{}.instance", o.at),
            "an instance places a group's objects and cannot be a CSG operand",
        )),
    }
}

/// What placing groups reads: the groups, their names, and the scene's named materials.
struct GroupScope<'d> {
    descs: &'d [GroupDesc<'d>],
    by_name: HashMap<&'d str, usize>,
    names: &'d HashMap<&'d str, u32>,
    materials: &'d [Material],
}

/// A group placement being built: its members with their first primitive ids, the
/// materials by primitive, the groups being expanded (to find cycles) and those seen.
struct Placement {
    members: Vec<(Object, u32)>,
    parts: Parts,
    next_prim: u32,
    stack: Vec<usize>,
    seen: Vec<bool>,
}

impl Placement {
    fn new(groups: usize) -> Self {
        Self {
            members: Vec::new(),
            parts: Vec::new(),
            next_prim: 0,
            stack: Vec::new(),
            seen: vec![false; groups],
        }
    }
}

/// Compiles the objects of `d`; `names` are the materials' by name, `materials` the
/// materials (file materials of meshes are added to them).
pub(crate) fn objects(
    cx: &mut Ctx<'_>,
    d: &SceneDesc<'_>,
    names: &HashMap<&str, u32>,
    materials: &mut Vec<Material>,
) -> Result<Objects, SceneError> {
    let named = materials.clone();
    let scope = GroupScope {
        descs: &d.group,
        by_name: groups(cx, d)?,
        names,
        materials: &named,
    };
    let mut out = Objects {
        objects: Vec::with_capacity(d.object.len()),
        info: Vec::with_capacity(d.object.len()),
    };
    let mut expanded = vec![false; d.group.len()];
    for o in &d.object {
        let (members, parts, bounds) = if let ObjectKind::Instance(name) = &o.kind {
            let mut placement = Placement::new(d.group.len());
            place_group(cx, o, name, None, &scope, &mut placement)?;
            for (e, seen) in expanded.iter_mut().zip(&placement.seen) {
                *e |= *seen;
            }
            let bounds =
                (placement.members.iter()).fold(Aabb::EMPTY, |b, (m, _)| b.union(m.bounds()));
            let members = (placement.members.into_iter())
                .map(|(object, first)| (object, Some(first)))
                .collect();
            (members, placement.parts, bounds)
        } else {
            let (object, parts) = build(cx, o, None)?;
            let bounds = object.bounds();
            (vec![(object, None)], parts, bounds)
        };
        let material = match o.material() {
            None => u32::MAX,
            Some(m) => material_index(cx, names, m, &format!("{}.material", o.at))?,
        };
        // A mesh object without a `material` key takes its file's materials, part by
        // part; parts the file leaves bare get the default. A placed group's members
        // bring theirs the same way.
        let parts = if o.material().is_none() {
            parts
                .into_iter()
                .map(|(first, m)| {
                    // Equal materials share one entry (a group placed many times brings
                    // its members' materials each time).
                    let index = m.map_or(u32::MAX, |m| {
                        materials.iter().position(|x| *x == m).unwrap_or_else(|| {
                            materials.push(m);
                            materials.len() - 1
                        }) as u32
                    });
                    (first, index)
                })
                .collect()
        } else {
            Vec::new()
        };
        out.info.push(ObjectInfo {
            kind: o.kind_name(),
            bounds,
        });
        out.objects.push(Compiled {
            members,
            material,
            parts,
        });
    }
    // Groups no object places are still checked, so their mistakes do not wait.
    for g in (0..d.group.len()).filter(|&g| !expanded[g]) {
        expand_group(cx, g, None, &scope, &mut Placement::new(d.group.len()))?;
    }
    Ok(out)
}

/// The index of the material named by `m` (at key `key`), or an error listing the known
/// names.
fn material_index(
    cx: &Ctx<'_>,
    names: &HashMap<&str, u32>,
    m: &Spanned<String>,
    key: &str,
) -> Result<u32, SceneError> {
    names.get(m.get_ref().as_str()).copied().ok_or_else(|| {
        let mut known: Vec<&str> = names.keys().copied().collect();
        known.sort_unstable();
        let known = if known.is_empty() {
            "none are defined".to_owned()
        } else {
            known.join(", ")
        };
        cx.err(
            m.span(),
            key,
            format!("no material named \"{}\" (known: {known})", m.get_ref()),
        )
    })
}

/// The groups by name; a name given twice is an error at its second place.
fn groups<'d>(cx: &Ctx<'_>, d: &'d SceneDesc<'_>) -> Result<HashMap<&'d str, usize>, SceneError> {
    let mut by_name = HashMap::new();
    for (g, group) in d.group.iter().enumerate() {
        let name = &group.name;
        if by_name.insert(name.get_ref().as_str(), g).is_some() {
            return Err(cx.err(
                name.span(),
                format!("group[{g}].name"),
                format!("a group named \"{}\" is defined twice", name.get_ref()),
            ));
        }
    }
    Ok(by_name)
}

/// Places the group that object `o` (with `instance = name`) names, after `outer`, into
/// `out`.
fn place_group(
    cx: &mut Ctx<'_>,
    o: &ObjectDesc<'_>,
    name: &Spanned<String>,
    outer: Option<Transform>,
    scope: &GroupScope<'_>,
    out: &mut Placement,
) -> Result<(), SceneError> {
    let Some(&g) = scope.by_name.get(name.get_ref().as_str()) else {
        let mut known: Vec<&str> = scope.by_name.keys().copied().collect();
        known.sort_unstable();
        let known = if known.is_empty() {
            "none are defined".to_owned()
        } else {
            known.join(", ")
        };
        return Err(cx.err(
            name.span(),
            format!("{}.instance", o.at),
            format!("no group named \"{}\" (known: {known})", name.get_ref()),
        ));
    };
    if out.stack.contains(&g) {
        let mut cycle: Vec<&str> = (out.stack.iter())
            .skip_while(|&&s| s != g)
            .map(|&s| scope.descs[s].name.get_ref().as_str())
            .collect();
        cycle.push(name.get_ref());
        return Err(cx.err(
            name.span(),
            format!("{}.instance", o.at),
            format!("groups place each other in a cycle: {}", cycle.join(" → ")),
        ));
    }
    let own = cx.transform(&o.at, o.transform.as_ref())?;
    expand_group(cx, g, compose(outer, own), scope, out)
}

/// Builds group `g`'s objects placed by `transform` into `out` (their transforms
/// composed with it once, here), numbering their primitives on from `out`'s.
fn expand_group(
    cx: &mut Ctx<'_>,
    g: usize,
    transform: Option<Transform>,
    scope: &GroupScope<'_>,
    out: &mut Placement,
) -> Result<(), SceneError> {
    out.stack.push(g);
    out.seen[g] = true;
    for member in &scope.descs[g].objects {
        if let ObjectKind::Instance(name) = &member.kind {
            place_group(cx, member, name, transform, scope, out)?;
            continue;
        }
        let (object, file_parts) = build(cx, member, transform)?;
        let first = out.next_prim;
        match member.material() {
            Some(name) => {
                let key = format!("{}.material", member.at);
                let i = material_index(cx, scope.names, name, &key)?;
                out.parts
                    .push((first, scope.materials.get(i as usize).copied()));
            }
            None if file_parts.is_empty() => out.parts.push((first, None)),
            None => (out.parts).extend(file_parts.into_iter().map(|(p, m)| (first + p, m))),
        }
        out.next_prim = first.saturating_add(object.prim_count());
        out.members.push((object, first));
    }
    out.stack.pop();
    Ok(())
}
