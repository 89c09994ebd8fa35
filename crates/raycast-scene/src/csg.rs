//! Building `csg = "..."` nodes: each operand is an object of its own (a shape, a mesh, a
//! fluid or another node), built with the node transforms above it composed onto its own
//! once, here, so a ray is transformed once per leaf and not once per level; the operands
//! are then combined by [`raycast_csg::Csg`]. Without the `csg` feature a node is a
//! located error naming it.

use crate::SceneError;
use crate::ctx::{Ctx, Parts};
use crate::desc::{CsgDesc, ObjectDesc, span_of};
use raycast_core::Solid;
use raycast_core::Transform;

/// What closed operands are, for the open-operand error.
#[cfg(feature = "csg")]
const CLOSED: &str = "a sphere, ellipsoid, cuboid, torus, closed cylinder, cone or \
                      paraboloid (`closed = true`, no `phi_max` cut), a closed mesh, a fluid \
                      or a `csg` node";

/// The node `o` (its keys `c`), its subtree placed by `transform` (the node's own transform
/// after those of the nodes above it).
#[cfg(feature = "csg")]
pub(crate) fn build(
    cx: &mut Ctx<'_>,
    o: &ObjectDesc<'_>,
    c: &CsgDesc<'_>,
    transform: Option<Transform>,
) -> Result<(Solid, Parts), SceneError> {
    use raycast_csg::{Csg, CsgError};
    let mut shapes = Vec::with_capacity(c.operands.len());
    for child in &c.operands {
        if let Some(m) = child.material() {
            return Err(cx.err(
                m.span(),
                format!("{}.material", child.at),
                "an operand has no material of its own: the top-level object's `material` \
                 colours the whole CSG result",
            ));
        }
        let (shape, _) = crate::objects::build(cx, child, transform)?;
        shapes.push(Solid::new(shape));
    }
    match Csg::new(c.op, shapes) {
        Ok(node) => {
            cx.csg_counters
                .push((o.at.clone(), node.incomplete_counter()));
            Ok((Solid::new(node), Parts::new()))
        }
        Err(CsgError::OpenOperand { index, .. }) => {
            let child = &c.operands[index];
            let kind = child.kind_name();
            let why = if kind == "mesh" {
                " (it has boundary edges or is not consistently oriented)"
            } else {
                ""
            };
            Err(cx.err(
                child.node.span.clone(),
                child.at.clone(),
                format!(
                    "this `{kind}` is not a closed solid{why}: a CSG operand must enclose a \
                     volume ({CLOSED})"
                ),
            ))
        }
        Err(e) => Err(cx.err(
            span_of(o.node, "csg"),
            format!("{}.csg", o.at),
            e.to_string(),
        )),
    }
}

/// Without the `csg` feature: the node is an error at its `csg` key.
#[cfg(not(feature = "csg"))]
pub(crate) fn build(
    cx: &mut Ctx<'_>,
    o: &ObjectDesc<'_>,
    _: &CsgDesc<'_>,
    _: Option<Transform>,
) -> Result<(Solid, Parts), SceneError> {
    Err(cx.feature_off(span_of(o.node, "csg"), o.at.clone(), "`csg` nodes", "csg"))
}

#[cfg(all(test, feature = "csg"))]
mod tests {
    use crate::Scene;
    use glam::Vec3A;
    use raycast_core::{Interval, Ray};
    use raycast_render::SceneGeometry;
    use std::path::Path;

    const HEAD: &str = "[camera]\neye = [0.0, 1.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n\n\
                        [[material]]\nname = \"red\"\ndiffuse = [0.8, 0.1, 0.1]\n\n";

    fn scene(objects: &str) -> Result<Scene, String> {
        Scene::parse(&format!("{HEAD}{objects}"), "s.toml", Path::new("."))
            .map_err(|e| e.to_string())
    }

    /// The first hit along `o + t·d`: `(t, object_id, prim_id, normal)`.
    fn cast(s: &Scene, o: [f32; 3], d: [f32; 3]) -> Option<(f32, u32, u32, Vec3A)> {
        let ray = Ray::new(Vec3A::from(o), Vec3A::from(d));
        s.world
            .geometry
            .closest(&ray, Interval::POSITIVE)
            .map(|(h, id)| (h.t, id.0, h.prim, h.normal))
    }

    /// Two CSG objects as a user writes them: a rotated difference of a cuboid and a
    /// sphere, and an n-ary union holding a nested intersection.
    const EXAMPLE: &str = r#"
[[object]]
csg = "difference"            # "union" | "intersection" | "difference"
material = "red"
transform = { rotate_deg = [0.0, 30.0, 0.0] }   # applies to the whole subtree
left = { shape = "cuboid", min = [-1.0, -1.0, -1.0], max = [1.0, 1.0, 1.0] }
right = { shape = "sphere", center = [0.0, 0.0, 0.0], radius = 1.3, transform = { translate = [0.2, 0.0, 0.0] } }

[[object]]
csg = "union"                 # n-ary: children = [...] instead of left/right
transform = { translate = [0.0, 5.0, 0.0] }
children = [ { shape = "sphere", radius = 0.5 }, { csg = "intersection", left = { shape = "sphere", radius = 0.6, transform = { translate = [2.0, 0.0, 0.0] } }, right = { shape = "cuboid", min = [1.5, -0.5, -0.5], max = [2.5, 0.5, 0.5] } } ]
"#;

    #[test]
    fn the_documented_keys_build_the_trees() {
        let s = scene(EXAMPLE).unwrap();
        assert_eq!(s.objects.len(), 2);
        assert_eq!(s.objects[0].kind, "csg");
        // Down the y axis onto the rotated cube: its top face at y = 1 lies inside the
        // sphere (centre (0.2, 0, 0) rotated, radius 1.3), so the ray goes on through the
        // sphere's hollow and meets nothing of the result on the axis.
        assert!(cast(&s, [0.0, 3.0, 0.0], [0.0, -1.0, 0.0]).is_none());
        // Near a corner of the top face the cube remains: hit at y = 1, the cube's normal.
        let xf = raycast_core::Transform::rotate(glam::Vec3::Y, 30.0).expect("a unit axis");
        let corner = xf.point(Vec3A::new(0.95, 3.0, 0.95));
        let (t, id, prim, n) = cast(&s, corner.into(), [0.0, -1.0, 0.0]).unwrap();
        // Tolerance: f32 rounding of the rotation, a few ulps of the unit scene.
        assert!(
            (t - 2.0).abs() < 1e-5 && (n - Vec3A::Y).length() < 1e-5,
            "{t} {n}"
        );
        assert_eq!((id, prim), (0, 0), "object 0, leaf 0 (the cube)");
        // In through the hole in the face x = 1 (the sphere's centre is 0.2 towards it) at
        // height 0.9: the ray crosses the hollow and meets its wall, the sphere (leaf 1),
        // where it leaves the sphere at x = 0.2 − √(1.3² − 0.9²) inside the cube; the normal
        // is the sphere's, flipped to face the ray.
        let (o, d) = (xf.point(Vec3A::new(5.0, 0.9, 0.0)), xf.vector(Vec3A::NEG_X));
        let (t, id, prim, n) = cast(&s, o.into(), d.into()).unwrap();
        let want = 5.0 - (0.2 - (1.69f32 - 0.81).sqrt());
        assert_eq!((id, prim), (0, 1));
        // Tolerance: f32 rounding of the rotation, a few ulps of the unit scene.
        assert!(
            (t - want).abs() < 1e-5 && n.dot(d) < 0.0,
            "{t} vs {want}, {n}"
        );
        // The union above: the lone ball (leaf 0), and the intersection's lens, whose leaves
        // count on depth-first (1: its sphere, 2: its box); the node's translation moved both.
        let (t, id, prim, _) = cast(&s, [0.0, 9.0, 0.0], [0.0, -1.0, 0.0]).unwrap();
        assert!(
            (t - 3.5).abs() < 1e-5 && (id, prim) == (1, 0),
            "{t} {id} {prim}"
        );
        let (t, id, prim, _) = cast(&s, [2.0, 9.0, 0.0], [0.0, -1.0, 0.0]).unwrap();
        assert!(
            (t - 3.5).abs() < 1e-5 && (id, prim) == (1, 2),
            "the box's top: {t} {prim}"
        );
        let (t, _, prim, _) = cast(&s, [2.0, 5.0, -9.0], [0.0, 0.0, 1.0]).unwrap();
        assert!(
            (t - 8.5).abs() < 1e-5 && prim == 2,
            "the box's side: {t} {prim}"
        );
        let (t, _, prim, _) = cast(&s, [2.0, 5.0 + 0.45, -9.0], [0.0, 0.0, 1.0]).unwrap();
        let z = (0.36f32 - 0.45 * 0.45).sqrt();
        assert!(
            (t - (9.0 - z)).abs() < 1e-5 && prim == 1,
            "the sphere's cap: {t} {prim}"
        );
    }

    #[test]
    fn an_operands_transform_applies_before_its_nodes() {
        // Node: move by +4 in x; operand: scale by 2 first. The ball of radius 0.5 becomes
        // radius 1 about (4, 0, 0), not (2, 0, 0) moved by 4 and scaled.
        let s = scene(
            r#"
[[object]]
csg = "union"
transform = { translate = [4.0, 0.0, 0.0] }
children = [ { shape = "sphere", radius = 0.5, transform = { scale = [2.0, 2.0, 2.0] } } ]
"#,
        )
        .unwrap();
        let (t, ..) = cast(&s, [4.0, 0.0, 5.0], [0.0, 0.0, -1.0]).unwrap();
        assert!((t - 4.0).abs() < 1e-5, "{t}");
        assert!(cast(&s, [2.0, 0.0, 5.0], [0.0, 0.0, -1.0]).is_none());
    }

    #[test]
    fn closed_cones_and_paraboloids_are_operands() {
        let s = scene(
            r#"
[[object]]
csg = "intersection"
left = { shape = "cone", radius = 1.0, height = 2.0, z_min = 0.0, z_max = 1.0, closed = true }
right = { shape = "paraboloid", radius = 2.0, z_max = 2.0, closed = true }
"#,
        )
        .unwrap();
        // Down the axis: the frustum's top cap at z = 1 (inside the bowl, which reaches z=2).
        let (t, _, prim, n) = cast(&s, [0.0, 0.0, 5.0], [0.0, 0.0, -1.0]).unwrap();
        assert!(
            (t - 4.0).abs() < 1e-5 && prim == 0 && n.z > 0.99,
            "{t} {prim} {n}"
        );
        // Upward from below: the bowl's vertex at z = 0 touches the frustum's base there;
        // a ray up at x = 0.5 enters the bowl at z = ρ²·z_max/r² = 0.125.
        let (t, _, prim, _) = cast(&s, [0.5, 0.0, -1.0], [0.0, 0.0, 1.0]).unwrap();
        assert!((t - 1.125).abs() < 1e-5 && prim == 1, "{t} {prim}");
    }

    #[test]
    fn bad_trees_are_located_errors() {
        let cases = [
            (
                "csg = \"union\"\nleft = { shape = \"sphere\", radius = 1.0 }\nright = { shape = \"disk\", radius = 1.0 }",
                "s.toml:12:9: key `object[0].right`: this `disk` is not a closed solid",
            ),
            (
                "csg = \"difference\"\nleft = { shape = \"cuboid\", min = [0.0, 0.0, 0.0], max = [1.0, 1.0, 1.0] }\nright = { shape = \"cylinder\", radius = 1.0, z_min = 0.0, z_max = 1.0 }",
                "s.toml:12:9: key `object[0].right`: this `cylinder` is not a closed solid",
            ),
            (
                "csg = \"union\"\nchildren = [ { shape = \"sphere\", radius = 1.0 }, { csg = \"intersection\", left = { shape = \"sphere\", radius = -1.0 }, right = { shape = \"sphere\", radius = 1.0 } } ]",
                "key `object[0].children[1].left.radius`: must be > 0",
            ),
            (
                "csg = \"union\"\nchildren = [ { shape = \"cone\", radius = 1.0, height = 1.0, closed = true, phi_max = 90.0 } ]",
                "key `object[0].children[0]`: this `cone` is not a closed solid",
            ),
            (
                "csg = \"union\"\nleft = { shape = \"sphere\", radius = 1.0, material = \"red\" }\nright = { shape = \"sphere\", radius = 1.0 }",
                "key `object[0].left.material`: an operand has no material of its own",
            ),
            (
                "csg = \"union\"\nleft = { shape = \"sphere\", radius = 1.0 }",
                "key `object[0].right`: missing: a `csg` node needs `left` and `right`, or `children`",
            ),
            (
                "csg = \"union\"\nshape = \"sphere\"\nleft = { shape = \"sphere\", radius = 1.0 }",
                "key `object[0].csg`: an object has either `shape` or `csg`, not both",
            ),
            (
                "csg = \"union\"\nradius = 1.0\nchildren = [ { shape = \"sphere\", radius = 1.0 } ]",
                "key `object[0].radius`: not a key of a `csg` node",
            ),
            (
                "csg = \"union\"\nchildren = []",
                "key `object[0].children`: is empty",
            ),
            (
                "csg = \"xor\"\nchildren = []",
                "key `object[0].csg`: unknown variant `xor`",
            ),
            (
                "shape = \"sphere\"\nradius = 1.0\nleft = { shape = \"sphere\", radius = 1.0 }",
                "key `object[0].left`: not a key of shape `sphere` (a key of `csg` nodes)",
            ),
            (
                "material = \"red\"",
                "key `object[0].shape`: missing: an object needs `shape` (or `csg` for a CSG tree)",
            ),
        ];
        for (object, want) in cases {
            let e = scene(&format!("[[object]]\n{object}\n"))
                .map(|_| ())
                .unwrap_err();
            assert!(e.contains(want), "{object}\n  got: {e}\n want: {want}");
            assert!(e.starts_with("s.toml:"), "{e}");
        }
    }

    /// The OBJ text of the box `[c − 1, c + 1]³` (outward-facing triangles), its vertex
    /// indices starting at `first`; without its top face when `open`.
    #[cfg(feature = "obj")]
    fn obj_box(c: f32, first: usize, open: bool) -> String {
        let mut s = String::new();
        for i in 0..8 {
            let v = |bit: usize| if i & bit == 0 { c - 1.0 } else { c + 1.0 };
            s += &format!("v {} {} {}\n", v(1), v(2), v(4));
        }
        // Quads by corner bits (x = 1, y = 2, z = 4), counter-clockwise seen from outside.
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        for (k, q) in quads.iter().enumerate() {
            if open && k == 1 {
                continue;
            }
            let f = |j: usize| q[j] + first;
            s += &format!(
                "f {} {} {}\nf {} {} {}\n",
                f(0),
                f(1),
                f(2),
                f(0),
                f(2),
                f(3)
            );
        }
        s
    }

    #[cfg(feature = "obj")]
    #[test]
    fn closed_meshes_are_operands_and_open_ones_are_refused() {
        let dir = std::env::temp_dir().join(format!("raycast-scene-csg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("box.obj"), obj_box(0.0, 1, false)).unwrap();
        std::fs::write(dir.join("open.obj"), obj_box(0.0, 1, true)).unwrap();
        // Two closed boxes as two objects of one file: a multi-part operand.
        let two = format!(
            "o a\n{}o b\n{}",
            obj_box(0.0, 1, false),
            obj_box(3.0, 9, false)
        );
        std::fs::write(dir.join("two.obj"), two).unwrap();
        let parse = |objects: &str| {
            Scene::parse(&format!("{HEAD}{objects}"), "s.toml", &dir).map_err(|e| e.to_string())
        };
        let s = parse(
            "[[object]]\ncsg = \"difference\"\nleft = { shape = \"mesh\", path = \"box.obj\" }\n\
             right = { shape = \"sphere\", center = [0.0, 0.0, 1.0], radius = 0.5 }\n",
        )
        .unwrap();
        // Down the axis the sphere bites the top face: the bite's floor at z = 0.5.
        let (t, _, prim, n) = cast(&s, [0.0, 0.0, 5.0], [0.0, 0.0, -1.0]).unwrap();
        assert!(
            (t - 4.5).abs() < 1e-5 && prim == 1 && n.z > 0.99,
            "{t} {prim} {n}"
        );
        // Off the bite, the mesh's top face.
        let (t, _, prim, _) = cast(&s, [0.8, 0.8, 5.0], [0.0, 0.0, -1.0]).unwrap();
        assert!((t - 4.0).abs() < 1e-5 && prim == 0, "{t} {prim}");
        let s = parse(
            "[[object]]\ncsg = \"intersection\"\nleft = { shape = \"mesh\", path = \"two.obj\" }\n\
             right = { shape = \"cuboid\", min = [-5.0, -5.0, -5.0], max = [5.0, 5.0, 3.5] }\n",
        )
        .unwrap();
        // Both parts of the file take part: the box at the origin whole (its top z = 1),
        // the one about (3, 3, 3) cut by the cuboid at z = 3.5.
        for (x, want) in [(0.0, 4.0), (3.0, 1.5)] {
            let (t, ..) = cast(&s, [x, x, 5.0], [0.0, 0.0, -1.0]).unwrap();
            assert!((t - want).abs() < 1e-5, "{x}: {t}");
        }
        let e = parse(
            "[[object]]\ncsg = \"union\"\nleft = { shape = \"sphere\", radius = 1.0 }\n\
             right = { shape = \"mesh\", path = \"open.obj\" }\n",
        )
        .map(|_| ())
        .unwrap_err();
        assert!(
            e.contains(
                "key `object[0].right`: this `mesh` is not a closed solid (it has boundary edges"
            ),
            "{e}"
        );
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn the_gallery_scene_compiles_with_a_five_level_tree() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/csg.toml");
        let s = Scene::load(&path).unwrap();
        assert_eq!(s.objects.iter().filter(|o| o.kind == "csg").count(), 5);
        // The five-level tree's leaves: cube, sphere, three cylinders, the ball (0..=5).
        use raycast_core::Intersect;
        let tree = s.world.geometry.get(raycast_render::ObjectId(5)).unwrap();
        assert_eq!(tree.parts(), 6);
    }
}
