//! Data-driven checks: each fixture is a scene; the expectation is its error, or a summary
//! of what it compiled to. Refresh with `UPDATE_EXPECT=1 cargo test -p raycast-scene`.

use crate::Scene;
use expect_test::{Expect, expect};
use std::fmt::Write;
use std::path::Path;

const CAMERA: &str = "[camera]\neye = [0.0, 1.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n";

/// Compiles `CAMERA + toml` and prints the error or a summary.
fn check(toml: &str, expect: Expect) {
    let text = format!("{CAMERA}{toml}");
    let out = match Scene::parse(&text, "s.toml", Path::new(".")) {
        Err(e) => e.to_string(),
        Ok(s) => {
            let mut o = format!("{}x{} spp {}", s.film.width, s.film.height, s.film.spp);
            for (k, info) in s.objects.iter().enumerate() {
                let id = raycast_render::ObjectId(k as u32);
                let m = match s.world.material_id(id, raycast_core::NO_PRIM).index() {
                    None => "default".to_owned(),
                    Some(m) => m.to_string(),
                };
                let (lo, hi) = (info.bounds.min, info.bounds.max);
                write!(
                    o,
                    "\n{k} {} material {m} bounds {lo:.3}..{hi:.3}",
                    info.kind
                )
                .unwrap();
            }
            for l in &s.world.lights {
                write!(o, "\nlight {l:?}").unwrap();
            }
            o
        }
    };
    expect.assert_eq(&out);
}

#[test]
fn issue_example_compiles() {
    check(
        r#"
[film]
width = 64
height = 48
spp = 4

[[light]]
kind = "point"
position = [4.0, 6.0, 4.0]
intensity = [60.0, 60.0, 60.0]

[[material]]
name = "red"
kind = "phong"
diffuse = [0.8, 0.1, 0.1]
specular = [0.3, 0.3, 0.3]
shininess = 40.0

[[object]]
shape = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "red"

[[object]]
shape = "plane"
point = [0.0, -1.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "red"
transform = { translate = [0, 1, 0], rotate_deg = [0, 0, 0], scale = [1, 1, 1] }

[[object]]
shape = "sphere"
radius = 2
transform = { matrix = [1, 0, 0, 10,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1] }
"#,
        expect![[r#"
            64x48 spp 4
            0 sphere material 0 bounds [-1.000, -1.000, -1.000]..[1.000, 1.000, 1.000]
            1 plane material 0 bounds [-inf, -inf, -inf]..[inf, inf, inf]
            2 sphere material default bounds [8.000, -2.000, -2.000]..[12.000, 2.000, 2.000]
            light Point { position: Vec3A(4.0, 6.0, 4.0), intensity: Vec3(60.0, 60.0, 60.0) }"#]],
    );
}

#[test]
fn the_issue_camera_block_with_both_kinds_keys_works() {
    let text = "[camera]\nkind = \"perspective\"\neye = [0.0, 1.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfov_y = 40.0\nheight = 4.0\n";
    assert!(Scene::parse(text, "s.toml", Path::new(".")).is_ok());
}

#[test]
fn unknown_keys_are_located() {
    check(
        "[film]\nwidht = 3\n",
        expect![
            "s.toml:5:1: key `film.widht`: unknown field `widht`, expected one of `width`, `height`, `spp`, `exposure`, `tonemap` (did you mean `width`?)"
        ],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\n[[object]]\nshape = \"sphere\"\nradius = 1\ncentre = [0, 0, 0]\n",
        expect![
            "s.toml:10:1: key `object[1].centre`: unknown field `centre`, did you mean `center`? (the keys of shape `sphere`: center, radius, z_min, z_max, phi_max; of every object: material, transform, accuracy)"
        ],
    );
    check(
        "[[object]]\nshape = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\nradius = 2\n",
        expect![[
            r#"s.toml:8:10: key `object[0].radius`: not a key of shape `plane` (its keys: point, normal)"#
        ]],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\ntransform = { scale = [1, 1, 1], shear = 2 }\n",
        expect![[
            r#"s.toml:7:34: key `object[0].transform.shear`: unknown field `shear`, expected one of `translate`, `rotate_deg`, `scale`, `matrix`"#
        ]],
    );
    check(
        "[scene]\n",
        expect![
            "s.toml:4:2: key `scene`: unknown field `scene`, expected one of `camera`, `film`, `render`, `light`, `material`, `environment`, `object`, `group`, `vars`"
        ],
    );
    check(
        "[[material]]\nname = \"water\"\nkind = \"glass\"\nior = 1.33\nabsorbtion = [0, 0, 0]\n",
        expect![
            "s.toml:8:1: key `material[0].absorbtion`: unknown field `absorbtion`, did you mean `absorption`? (the keys of material kind `glass`: ior, absorption; of every material: name, kind)"
        ],
    );
    check(
        "[[material]]\nname = \"m\"\nkind = \"lambrt\"\n",
        expect![
            "s.toml:6:8: key `material[0].kind`: unknown variant `lambrt`, expected one of `phong`, `lambert`, `emissive`, `glass`, `mirror`, `conductor`, `rough_conductor`, `rough_glass`, `thin_glass`, `plastic`, `rough_plastic` (did you mean `lambert`?)"
        ],
    );
    check(
        "[[object]]\nshape = \"sphre\"\n",
        expect![
            "s.toml:5:9: key `object[0].shape`: unknown variant `sphre`, expected one of `sphere`, `ellipsoid`, `cylinder`, `cone`, `paraboloid`, `hyperboloid`, `disk`, `quad`, `quadric`, `cuboid`, `torus`, `implicit`, `parametric`, `plane`, `mesh`, `triangles`, `fluid` (did you mean `sphere`?)"
        ],
    );
}

/// A misspelled key lists the kind's own keys (not every kind's) and the nearest one;
/// a misspelled name, the nearest name; a value of the wrong type says what was expected
/// in words, not Rust types.
#[test]
fn misspellings_name_the_nearest_key_of_the_kind() {
    check(
        "[[object]]\nshape = \"sphere\"\nraduis = 1\n",
        expect![
            "s.toml:6:1: key `object[0].raduis`: unknown field `raduis`, did you mean `radius`? (the keys of shape `sphere`: center, radius, z_min, z_max, phi_max; of every object: material, transform, accuracy)"
        ],
    );
    check(
        "[[object]]\nshape = \"mesh\"\npath = \"a.obj\"\nmaterail = \"m\"\n",
        expect![
            "s.toml:7:1: key `object[0].materail`: unknown field `materail`, did you mean `material`? (the keys of shape `mesh`: path, flip_normals, face_normals, smooth_normals, bvh; of every object: material, transform, accuracy)"
        ],
    );
    check(
        "[[object]]\nshape = \"torus\"\nmajor_radius = 2\nminor_radius = 1\ncolour = [1, 0, 0]\n",
        expect![
            "s.toml:8:1: key `object[0].colour`: unknown field `colour` (the keys of shape `torus`: major_radius, minor_radius; of every object: material, transform, accuracy)"
        ],
    );
    check(
        "[[object]]\nshape = \"sphre\"\n",
        expect![
            "s.toml:5:9: key `object[0].shape`: unknown variant `sphre`, expected one of `sphere`, `ellipsoid`, `cylinder`, `cone`, `paraboloid`, `hyperboloid`, `disk`, `quad`, `quadric`, `cuboid`, `torus`, `implicit`, `parametric`, `plane`, `mesh`, `triangles`, `fluid` (did you mean `sphere`?)"
        ],
    );
    check(
        "[render]\nintegrator = \"pth\"\n",
        expect![
            "s.toml:5:14: key `render.integrator`: unknown variant `pth`, expected one of `phong`, `normals`, `cast`, `whitted`, `path`, `wavefront`, `path_scalar` (did you mean `path`?)"
        ],
    );
    check(
        "[[object]]\nshape = \"cuboid\"\nmin = [0, 0, \"1\"]\nmax = [1, 1, 1]\n",
        expect![
            "s.toml:6:14: key `object[0].min[2]`: invalid type: string \"1\", expected a number"
        ],
    );
}

#[test]
fn missing_fields_are_located() {
    check(
        "[[object]]\nshape = \"sphere\"\n",
        expect![[r#"s.toml:4:1: key `object[0].radius`: missing: shape `sphere` needs it"#]],
    );
    check(
        "[[object]]\nradius = 1\n",
        expect![
            "s.toml:4:1: key `object[0].shape`: missing: an object needs `shape` (or `csg` for a CSG tree)"
        ],
    );
    check(
        "[[light]]\nkind = \"point\"\nintensity = [1, 1, 1]\n",
        expect![[r#"s.toml:4:1: key `light[0].position`: missing: point lights need it"#]],
    );
    check(
        "[[material]]\nname = \"a\"\n",
        expect!["s.toml:4:1: key `material[0].diffuse`: missing: phong materials need it"],
    );
    let e = Scene::parse("[film]\nwidth = 4\n", "s.toml", Path::new("."))
        .unwrap_err()
        .to_string();
    expect![[r#"s.toml:1:1: key `camera`: missing field `camera`"#]].assert_eq(&e);
    let e = Scene::parse(
        "[camera]\nkind = \"orthographic\"\neye = [0, 0, 1]\nlook_at = [0, 0, 0]\n",
        "s.toml",
        Path::new("."),
    )
    .unwrap_err()
    .to_string();
    expect![[r#"s.toml:1:1: key `camera.height`: missing: orthographic cameras need it"#]]
        .assert_eq(&e);
}

#[test]
fn wrong_types_are_located() {
    check(
        "[[object]]\nshape = \"sphere\"\nradius = \"big\"\n",
        expect![[
            r#"s.toml:6:10: key `object[0].radius`: invalid type: string "big", expected a number"#
        ]],
    );
    check(
        "[film]\nwidth = -3\n",
        expect![
            "s.toml:5:9: key `film.width`: invalid value: integer `-3`, expected a whole number ≥ 0"
        ],
    );
    check(
        "[film]\nspp = 2.5\n",
        expect![
            "s.toml:5:7: key `film.spp`: invalid type: floating point `2.5`, expected a whole number ≥ 0"
        ],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\ncenter = [0, 1]\n",
        expect![[
            r#"s.toml:7:10: key `object[0].center`: invalid length 2, expected an array of length 3"#
        ]],
    );
    check(
        "[[object]]\nshape = 3\n",
        expect!["s.toml:5:9: key `object[0].shape`: invalid type: integer `3`, expected a string"],
    );
}

#[test]
fn dangling_and_duplicate_materials_are_located() {
    check(
        "[[material]]\nname = \"red\"\ndiffuse = [1, 0, 0]\n[[object]]\nshape = \"sphere\"\nradius = 1\nmaterial = \"blue\"\n",
        expect![[
            r#"s.toml:10:12: key `object[0].material`: no material named "blue" (known: red)"#
        ]],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\nmaterial = \"x\"\n",
        expect![[
            r#"s.toml:7:12: key `object[0].material`: no material named "x" (known: none are defined)"#
        ]],
    );
    check(
        "[[material]]\nname = \"red\"\ndiffuse = [1, 0, 0]\n[[material]]\nname = \"red\"\ndiffuse = [1, 0, 0]\n",
        expect![[r#"s.toml:8:8: key `material[1].name`: material "red" is defined twice"#]],
    );
}

#[test]
fn degenerate_values_are_located() {
    check(
        "[[object]]\nshape = \"sphere\"\nradius = -1\n",
        expect![[r#"s.toml:6:10: key `object[0].radius`: must be > 0 (got -1)"#]],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 0.0\n",
        expect![[r#"s.toml:6:10: key `object[0].radius`: must be > 0 (got 0)"#]],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = nan\n",
        expect![[r#"s.toml:6:10: key `object[0].radius`: must be finite (no nan or inf)"#]],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\ncenter = [0, inf, 0]\n",
        expect![[r#"s.toml:7:10: key `object[0].center`: must be finite (no nan or inf)"#]],
    );
    check(
        "[[object]]\nshape = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 0, 0]\n",
        expect![[r#"s.toml:7:10: key `object[0].normal`: must not be the zero vector"#]],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\ntransform = { scale = [1, 0, 1] }\n",
        expect![[
            r#"s.toml:7:23: key `object[0].transform.scale`: transform is singular (zero scale or collapsed axes)"#
        ]],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\ntransform = { matrix = [1, 0, 0, 0] }\n",
        expect![[
            r#"s.toml:7:24: key `object[0].transform.matrix`: needs 16 numbers (row-major 4×4), got 4"#
        ]],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\ntransform = { matrix = [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 1, 1] }\n",
        expect![[
            r#"s.toml:7:24: key `object[0].transform.matrix`: transform is projective: the bottom row must be 0 0 0 1"#
        ]],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\ntransform = { matrix = [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 0, 0,  0, 0, 0, 1] }\n",
        expect![[
            r#"s.toml:7:24: key `object[0].transform.matrix`: transform is singular (zero scale or collapsed axes)"#
        ]],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\ntransform = { matrix = [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1], scale = [2, 2, 2] }\n",
        expect![
            "s.toml:7:85: key `object[0].transform`: use either `matrix` or `translate`/`rotate_deg`/`scale`"
        ],
    );
    check(
        "[[light]]\nkind = \"point\"\nposition = [0, 1, 0]\nintensity = [1, -1, 1]\n",
        expect![[r#"s.toml:7:13: key `light[0].intensity`: must not be negative"#]],
    );
    check(
        "[[light]]\nkind = \"directional\"\ndirection = [0, 0, 0]\nintensity = [1, 1, 1]\n",
        expect![[r#"s.toml:6:13: key `light[0].direction`: must not be the zero vector"#]],
    );
    check(
        "[[light]]\nkind = \"directional\"\nposition = [0, 0, 0]\ndirection = [0, -1, 0]\nintensity = [1, 1, 1]\n",
        expect![[r#"s.toml:6:12: key `light[0].position`: not a key of directional lights"#]],
    );
    check(
        "[film]\nwidth = 0\n",
        expect![[r#"s.toml:5:9: key `film.width`: must lie in 1..=16384 (got 0)"#]],
    );
    check(
        "[[material]]\nname = \"m\"\ndiffuse = [1, 1, 1]\nshininess = -2\n",
        expect![[r#"s.toml:7:13: key `material[0].shininess`: must be ≥ 0 (got -2)"#]],
    );
    check(
        "[render]\nambient = [nan, 0, 0]\n",
        expect![[r#"s.toml:5:11: key `render.ambient`: must be finite (no nan or inf)"#]],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\naccuracy = \"best\"\n",
        expect![[
            r#"s.toml:7:12: key `object[0].accuracy`: unknown accuracy "best" (use "fast", "robust", "exact")"#
        ]],
    );
}

#[test]
fn degenerate_cameras_are_located() {
    let bad = |text: &str| {
        Scene::parse(text, "c.toml", Path::new("."))
            .unwrap_err()
            .to_string()
    };
    expect![[r#"c.toml:3:11: key `camera.look_at`: equals `eye`: no view direction"#]]
        .assert_eq(&bad("[camera]\neye = [1, 1, 1]\nlook_at = [1, 1, 1]\n"));
    expect![[r#"c.toml:4:6: key `camera.up`: is zero or parallel to the view direction"#]]
        .assert_eq(&bad(
            "[camera]\neye = [0, 5, 0]\nlook_at = [0, 0, 0]\nup = [0, 2, 0]\n",
        ));
    expect![[r#"c.toml:4:9: key `camera.fov_y`: must lie in (0, 180) degrees (got 0)"#]].assert_eq(
        &bad("[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov_y = 0\n"),
    );
    expect![[r#"c.toml:2:8: key `camera.kind`: unknown variant `fisheye`, expected `perspective` or `orthographic`"#]]
        .assert_eq(&bad("[camera]\nkind = \"fisheye\"\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n"));
}

#[test]
fn syntax_errors_are_located() {
    check(
        "[[object]\n",
        expect!["s.toml:4:10: unclosed array table, expected `]`"],
    );
    check(
        "[film]\nwidth = = 3\n",
        expect!["s.toml:5:9: extra `=`, expected nothing"],
    );
}

#[test]
fn unreadable_files_name_the_file() {
    let e = Scene::load(Path::new("/nonexistent/dir/scene.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("/nonexistent/dir/scene.toml: "), "{e}");
}

/// What object `k` of a compiled scene does, as text: whether it is a closed solid, and the
/// first `t` (or `-` for a miss) of fixed probe rays aimed at its bounds: eight rays across
/// it in a horizontal plane (which see a `phi_max` cut), one straight down near its axis
/// (which sees an inner radius, a cap, a z range) and one from 10⁴ sizes away, printed to
/// the last bit with the f64 remainder a hit carries (`HitData::t_lo`), where the accuracy
/// presets differ (`fast` loses the far sphere; `exact` refines an implicit root further
/// than `robust`). The compiled shapes are trait objects
/// without a parameter `Debug`, so their parameters are shown by what they do: a compiler
/// that dropped `phi_max`, `closed`, `inner_radius`, a z range or `accuracy` changes these
/// lines.
fn probes(s: &Scene, k: usize) -> String {
    use raycast_core::{Intersect, Interval, Ray};
    use raycast_render::ObjectId;
    let shape = s.world.geometry.get(ObjectId(k as u32)).expect("object");
    let b = s.objects[k].bounds;
    let (c, e) = (b.center(), b.extent());
    let diag = e.length();
    let t_of = |r: Ray| {
        shape
            .intersect(&r, Interval::POSITIVE)
            .map_or("-".to_owned(), |h| format!("{:.4}", h.t))
    };
    let ring: Vec<String> = (0..8)
        .map(|i| {
            let a = (22.5 + 45.0 * i as f32).to_radians();
            let w = glam::Vec3A::new(a.cos(), a.sin(), 0.0);
            let lift = glam::Vec3A::new(0.0, 0.0, 0.1 * e.z);
            t_of(Ray::new(c + lift + 2.0 * diag * w, -w))
        })
        .collect();
    let down = t_of(Ray::new(
        c + glam::Vec3A::new(0.1 * e.x, 0.05 * e.y, 2.0 * diag),
        -glam::Vec3A::Z,
    ));
    let w = glam::Vec3A::new(1.0, 0.7, 0.4).normalize();
    let far = shape
        .intersect(&Ray::new(c + 1e4 * diag * w, -w), Interval::POSITIVE)
        .map_or("-".to_owned(), |h| format!("{:?}{:+e}", h.t, h.data.t_lo));
    format!(
        "closed {} ring {} down {down} far {far}",
        shape.is_closed(),
        ring.join(" ")
    )
}

/// [`check`], with [`probes`] after each object's line.
fn check_probed(toml: &str, expect: Expect) {
    let text = format!("{CAMERA}{toml}");
    let out = match Scene::parse(&text, "s.toml", Path::new(".")) {
        Err(e) => e.to_string(),
        Ok(s) => {
            let mut o = String::new();
            for (k, info) in s.objects.iter().enumerate() {
                let (lo, hi) = (info.bounds.min, info.bounds.max);
                writeln!(o, "{k} {} bounds {lo:.3}..{hi:.3}", info.kind).unwrap();
                writeln!(o, "  {}", probes(&s, k)).unwrap();
            }
            o
        }
    };
    expect.assert_eq(&out);
}

#[test]
fn every_analytic_shape_compiles_with_its_keys() {
    check_probed(
        r#"
[[object]]
shape = "sphere"
radius = 1
z_min = -0.5
z_max = 0.5
phi_max = 270
accuracy = "fast"
[[object]]
shape = "ellipsoid"
radii = [1, 2, 3]
[[object]]
shape = "cylinder"
radius = 0.5
z_min = 0
z_max = 2
closed = true
[[object]]
shape = "cone"
radius = 1
height = 2
phi_max = 180
[[object]]
shape = "paraboloid"
radius = 1
z_max = 1
[[object]]
shape = "hyperboloid"
radii = [1, 1, 1]
sheets = 2
z_min = -2
z_max = 2
[[object]]
shape = "disk"
radius = 1
inner_radius = 0.5
height = 0.25
[[object]]
shape = "quadric"
matrix = [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, -1]
bounds = { min = [-1, -1, -1], max = [1, 1, 1] }
[[object]]
shape = "cuboid"
min = [-1, -2, -3]
max = [1, 2, 3]
[[object]]
shape = "torus"
major_radius = 1
minor_radius = 0.25
transform = { translate = [5, 0, 0] }
[[object]]
shape = "implicit"
expr = "x^2 + y^2 + z^2 - 1"
bounds = { min = [-1.5, -1.5, -1.5], max = [1.5, 1.5, 1.5] }
accuracy = "exact"
[[object]]
shape = "parametric"
x = "cos(u) * sin(v)"
y = "sin(u) * sin(v)"
z = "cos(v)"
u = [0, 6.2831853]
v = [0, 3.1415926]
"#,
        expect![[r#"
            0 sphere bounds [-1.000, -1.000, -0.500]..[1.000, 1.000, 0.500]
              closed false ring 5.0050 5.0050 5.0050 5.0050 5.0050 5.0050 6.9950 6.9950 down - far -
            1 ellipsoid bounds [-1.000, -2.000, -3.000]..[1.000, 2.000, 3.000]
              closed true ring 13.9281 13.3333 13.3333 13.9281 13.9281 13.3333 13.3333 13.9281 down 12.0426 far 74831.97+1.9781024e-3
            2 cylinder bounds [-0.500, -0.500, -0.000]..[0.500, 0.500, 2.000]
              closed true ring 4.3990 4.3990 4.3990 4.3990 4.3990 4.3990 4.3990 4.3990 down 3.8990 far 24494.38+7.546889e-4
            3 cone bounds [-1.000, -1.000, -0.000]..[1.000, 1.000, 2.000]
              closed false ring 6.5282 6.5282 6.5282 6.5282 7.3282 7.3282 7.3282 7.3282 down 6.3754 far 34640.574+1.5260275e-3
            4 paraboloid bounds [-1.000, -1.000, -0.000]..[1.000, 1.000, 1.000]
              closed false ring 5.2254 5.2254 5.2254 5.2254 5.2254 5.2254 5.2254 5.2254 down 6.4500 far 29999.072-7.643268e-4
            5 hyperboloid bounds [-1.732, -1.732, -2.000]..[1.732, 1.732, 2.000]
              closed false ring - - - - - - - - down 11.5767 far -
            6 disk bounds [-1.000, -1.000, 0.250]..[1.000, 1.000, 0.250]
              closed false ring - - - - - - - - down - far -
            7 quadric bounds [-1.000, -1.000, -1.000]..[1.000, 1.000, 1.000]
              closed false ring 5.9484 5.9484 5.9484 5.9484 5.9484 5.9484 5.9484 5.9484 down 5.9535 far 34640.016+2.4760992e-4
            8 cuboid bounds [-1.000, -2.000, -3.000]..[1.000, 2.000, 3.000]
              closed true ring 13.8842 12.8018 12.8018 13.8842 13.8842 12.8018 12.8018 13.8842 down 11.9666 far 74831.87-3.2243945e-3
            9 torus bounds [3.750, -1.250, -0.250]..[6.250, 1.250, 0.250]
              closed true ring 5.8965 5.8965 5.8965 5.8965 5.8965 5.8965 5.8965 5.8965 down - far -
            10 implicit bounds [-1.500, -1.500, -1.500]..[1.500, 1.500, 1.500]
              closed true ring 9.4384 9.4384 9.4384 9.4384 9.4384 9.4384 9.4384 9.4384 down 9.4502 far 51960.523+9.030993e-4
            11 parametric bounds [-1.048, -1.048, -1.048]..[1.048, 1.048, 1.048]
              closed false ring 6.2806 6.2806 6.2806 6.2806 6.2806 6.2806 6.2806 6.2806 down 6.2862 far 36290.824+0e0
        "#]],
    );
}

#[test]
fn shape_errors_point_at_the_key() {
    check(
        "[[object]]\nshape = \"cylinder\"\nradius = 1\nz_max = 1\n",
        expect!["s.toml:4:1: key `object[0].z_min`: missing: shape `cylinder` needs it"],
    );
    check(
        "[[object]]\nshape = \"hyperboloid\"\nradii = [1, 1, 1]\nsheets = 3\nz_min = 0\nz_max = 1\n",
        expect!["s.toml:7:10: key `object[0].sheets`: 3 is out of range: must be 1 or 2"],
    );
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\nphi_max = 400\n",
        expect![
            "s.toml:7:11: key `object[0].phi_max`: 400 is out of range: must lie in (0, 360] degrees"
        ],
    );
    check(
        "[[object]]\nshape = \"disk\"\nradius = 1\ninner_radius = 2\n",
        expect![
            "s.toml:7:16: key `object[0].inner_radius`: 2 is out of range: must lie in [0, radius)"
        ],
    );
    check(
        "[[object]]\nshape = \"cuboid\"\nmin = [0, 0, 0]\nmax = [1, 0, 1]\n",
        expect![
            "s.toml:6:7: key `object[0].min`: 0 is out of range: must be less than max on every axis"
        ],
    );
    check(
        "[[object]]\nshape = \"implicit\"\nexpr = \"x + q\"\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }\n",
        expect![
            "s.toml:6:8: key `object[0].expr`: expression `x + q`: unknown variable `q` (allowed: x, y, z)"
        ],
    );
    check(
        "[[object]]\nshape = \"implicit\"\nexpr = \"x\"\nbounds = { min = [1, -1, -1], max = [-1, 1, 1] }\n",
        expect!["s.toml:7:10: key `object[0].bounds`: `min` must be below `max` on every axis"],
    );
    check(
        "[[object]]\nshape = \"parametric\"\nx = \"u\"\ny = \"v\"\nz = \"w\"\nu = [0, 1]\nv = [0, 1]\n",
        expect![
            "s.toml:8:5: key `object[0].z`: expression `w`: unknown variable `w` (allowed: u, v)"
        ],
    );
    check(
        "[[object]]\nshape = \"parametric\"\nx = \"u\"\ny = \"v\"\nz = \"0\"\nu = [1, 0]\nv = [0, 1]\n",
        expect![
            "s.toml:9:5: key `object[0].u`: 1 is out of range: the range must be [a, b] with a < b"
        ],
    );
    check(
        "[[object]]\nshape = \"quadric\"\nmatrix = [1, 2]\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }\n",
        expect![
            "s.toml:6:10: key `object[0].matrix`: needs 16 numbers (symmetric 4×4, row-major), got 2"
        ],
    );
    check(
        "[[object]]\nshape = \"torus\"\nmajor_radius = 1\nminor_radius = 2\n",
        expect![
            "s.toml:7:16: key `object[0].minor_radius`: 2 is out of range: must not exceed major_radius (spindle tori are not supported)"
        ],
    );
    check(
        "[[object]]\nshape = \"cone\"\nradius = 1\nheight = 1\ninner_radius = 0.5\n",
        expect![
            "s.toml:8:16: key `object[0].inner_radius`: not a key of shape `cone` (its keys: radius, height, z_min, z_max, phi_max, closed)"
        ],
    );
}

/// A closed tetrahedron in OBJ form.
#[cfg(feature = "obj")]
const TETRA: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

#[cfg(feature = "obj")]
#[test]
fn meshes_load_once_and_report_triangle_indices() {
    let dir = std::env::temp_dir().join(format!("raycast-scene-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("tetra.obj"), TETRA).unwrap();
    std::fs::write(dir.join("broken.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap();
    // Two groups: two meshes, so the object becomes a two-level BVH.
    std::fs::write(
        dir.join("two.obj"),
        format!("o a\n{TETRA}o b\nv 5 0 0\nv 6 0 0\nv 5 1 0\nf 5 6 7\n"),
    )
    .unwrap();
    let text = format!(
        "{CAMERA}[[object]]\nshape = \"mesh\"\npath = \"tetra.obj\"\n\
         [[object]]\nshape = \"mesh\"\npath = \"tetra.obj\"\ntransform = {{ translate = [3, 0, 0] }}\n\
         [[object]]\nshape = \"mesh\"\npath = \"tetra.obj\"\naccuracy = \"fast\"\n"
    );
    let scene = Scene::parse(&text, "m.toml", &dir).unwrap();
    // One file, loaded once per accuracy preset (robust for two objects, fast for one).
    assert_eq!(scene.mesh_files.len(), 2);
    assert!(
        scene
            .mesh_files
            .iter()
            .all(|(p, n)| p.ends_with("tetra.obj") && *n == 4)
    );
    assert_eq!(scene.objects[1].kind, "mesh");
    assert!((scene.objects[1].bounds.min.x - 3.0).abs() < 1e-5);
    // A ray into the face x + y + z = 1 of the second instance hits triangle 3.
    use raycast_core::{Interval, Ray, glam::Vec3A};
    use raycast_render::SceneGeometry;
    let ray = Ray::new(
        Vec3A::new(3.0 + 2.0, 2.0, 2.0),
        Vec3A::new(-1.0, -1.0, -1.0),
    );
    let (hit, id) = scene
        .world
        .geometry
        .closest(&ray, Interval::POSITIVE)
        .unwrap();
    assert_eq!((id.0, hit.prim), (1, 3));

    // In the two-group file, the second group's triangle comes after the tetrahedron's four.
    let two = format!("{CAMERA}[[object]]\nshape = \"mesh\"\npath = \"two.obj\"\n");
    let scene = Scene::parse(&two, "m.toml", &dir).unwrap();
    assert_eq!(scene.mesh_files[0].1, 5);
    let down = Ray::new(Vec3A::new(5.2, 0.2, 3.0), -Vec3A::Z);
    let (hit, _) = scene
        .world
        .geometry
        .closest(&down, Interval::POSITIVE)
        .unwrap();
    assert!((hit.t - 3.0).abs() < 1e-5);
    assert_eq!(hit.prim, 4);
    let (hit, _) = scene
        .world
        .geometry
        .closest(
            &Ray::new(Vec3A::splat(2.0), -Vec3A::ONE),
            Interval::POSITIVE,
        )
        .unwrap();
    assert_eq!(hit.prim, 3);

    let bad = |body: &str| {
        Scene::parse(&format!("{CAMERA}{body}"), "m.toml", &dir)
            .unwrap_err()
            .to_string()
            .replace(&dir.display().to_string(), "DIR")
    };
    expect!["m.toml:6:8: key `object[0].path`: DIR/missing.obj: cannot read: No such file or directory (os error 2)"].assert_eq(&bad("[[object]]\nshape = \"mesh\"\npath = \"missing.obj\"\n"));
    expect!["m.toml:6:8: key `object[0].path`: DIR/broken.obj: line 3: vertex index 7 is out of range (2 defined)"].assert_eq(&bad("[[object]]\nshape = \"mesh\"\npath = \"broken.obj\"\n"));
    expect![[r#"m.toml:7:12: key `object[0].accuracy`: unknown accuracy "best" (use "fast", "robust", "exact", "watertight")"#]].assert_eq(&bad("[[object]]\nshape = \"mesh\"\npath = \"tetra.obj\"\naccuracy = \"best\"\n"));
    expect!["m.toml:4:1: key `object[0].path`: missing: shape `mesh` needs it"]
        .assert_eq(&bad("[[object]]\nshape = \"mesh\"\n"));
    std::fs::remove_dir_all(dir).ok();
}

/// A mesh object without a `material` key takes its file's materials part by part (MTL
/// `Kd`/`Ks`/`Ns` to Phong); a `material` key overrides them; bad values name the file.
#[cfg(feature = "obj")]
#[test]
fn mesh_files_bring_their_materials() {
    use raycast_core::{Interval, Ray, glam::Vec3A};
    use raycast_render::{Material, SceneGeometry};
    let dir = std::env::temp_dir().join(format!("raycast-scene-mtl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("parts.mtl"),
        "newmtl red\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 40\nnewmtl blue\nKd 0.1 0.1 0.9\n",
    )
    .unwrap();
    // Group a: a triangle at z = 0 (red); group b: one at z = 1 over x in 5..6 (blue);
    // group c: one at z = 2 over x in 10..11 with no material.
    std::fs::write(
        dir.join("parts.obj"),
        "mtllib parts.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 0 1\nv 6 0 1\nv 5 1 1\n\
         v 10 0 2\nv 11 0 2\nv 10 1 2\ng a\nusemtl red\nf 1 2 3\ng b\nusemtl blue\nf 4 5 6\n\
         g c\nusemtl none_left\nf 7 8 9\n",
    )
    .unwrap();
    let text = format!(
        "{CAMERA}[[material]]\nname = \"green\"\ndiffuse = [0, 1, 0]\n\
         [[object]]\nshape = \"mesh\"\npath = \"parts.obj\"\n\
         [[object]]\nshape = \"mesh\"\npath = \"parts.obj\"\nmaterial = \"green\"\n\
         transform = {{ translate = [0, 0, -10] }}\n"
    );
    let scene = match Scene::parse(&text, "m.toml", &dir) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    let w = &scene.world;
    let at = |x: f32, y: f32| {
        let ray = Ray::new(Vec3A::new(x, y, 5.0), -Vec3A::Z);
        let (hit, id) = w.geometry.closest(&ray, Interval::POSITIVE).unwrap();
        assert_eq!(id.0, 0);
        *w.material_at(id, hit.prim)
    };
    let red = at(0.2, 0.2);
    let Material::Phong(p) = red else {
        panic!("{red:?}")
    };
    assert_eq!(p.diffuse.to_array(), [0.8, 0.1, 0.1]);
    assert_eq!((p.specular.to_array(), p.shininess), ([0.5; 3], 40.0));
    assert_eq!(at(5.2, 0.2).base_color().to_array(), [0.1, 0.1, 0.9]);
    assert_eq!(at(10.2, 0.2), Material::DEFAULT);
    // The second object names a material: it wins over the file's.
    let below = Ray::new(Vec3A::new(0.2, 0.2, -5.0), -Vec3A::Z);
    let (hit, id) = w.geometry.closest(&below, Interval::POSITIVE).unwrap();
    assert_eq!(id.0, 1);
    assert_eq!(
        w.material_at(id, hit.prim).base_color().to_array(),
        [0.0, 1.0, 0.0]
    );

    std::fs::write(dir.join("neg.mtl"), "newmtl bad\nKd -1 0 0\n").unwrap();
    std::fs::write(
        dir.join("neg.obj"),
        "mtllib neg.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl bad\nf 1 2 3\n",
    )
    .unwrap();
    let err = Scene::parse(
        &format!("{CAMERA}[[object]]\nshape = \"mesh\"\npath = \"neg.obj\"\n"),
        "m.toml",
        &dir,
    )
    .unwrap_err()
    .to_string()
    .replace(&dir.display().to_string(), "DIR");
    assert!(
        err.starts_with("m.toml:6:8: key `object[0].path`: DIR/neg.obj"),
        "{err}"
    );
    assert!(err.contains("bad"), "{err}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn transforms_scale_then_rotate_then_translate() {
    check(
        "[[object]]\nshape = \"sphere\"\nradius = 1\ntransform = { scale = [2, 1, 1], rotate_deg = [0, 0, 90], translate = [0, 0, 5] }\n",
        expect![[r#"
            640x480 spp 1
            0 sphere material default bounds [-1.000, -2.000, 4.000]..[1.000, 2.000, 6.000]"#]],
    );
}

#[test]
fn render_and_film_sections_reach_the_world() {
    let text = format!(
        "{CAMERA}[film]\nwidth = 8\nheight = 6\nspp = 3\nexposure = 1.5\ntonemap = \"reinhard\"\n\
         [render]\nintegrator = \"normals\"\nbackground = [0.1, 0.2, 0.3]\nambient = [0, 0, 0]\n"
    );
    let s = Scene::parse(&text, "s.toml", Path::new(".")).unwrap();
    assert_eq!((s.film.width, s.film.height, s.film.spp), (8, 6, 3));
    assert_eq!(
        s.film.tone,
        raycast_render::ToneMap {
            exposure: 1.5,
            curve: raycast_render::Curve::Reinhard
        }
    );
    assert_eq!(s.world.integrator, raycast_render::Integrator::Normals);
    assert_eq!(
        s.world.background,
        raycast_core::glam::Vec3::new(0.1, 0.2, 0.3)
    );
    assert_eq!(s.world.ambient, raycast_core::glam::Vec3::ZERO);
    let r = s.render_settings();
    assert_eq!((r.width, r.height, r.spp), (8, 6, 3));
    check(
        "[render]\nintegrator = \"bidir\"\n",
        expect![
            "s.toml:5:14: key `render.integrator`: unknown variant `bidir`, expected one of `phong`, `normals`, `cast`, `whitted`, `path`, `wavefront`, `path_scalar`"
        ],
    );
    check(
        "[film]\ntonemap = \"clamp\"\n",
        expect![
            "s.toml:5:11: key `film.tonemap`: unknown variant `clamp`, expected `aces` or `reinhard`"
        ],
    );
}

#[test]
fn shipped_scenes_compile() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    for name in ["default.toml", "one_sphere.toml", "showcase.toml"] {
        let Some(s) = crate::features::load_if_built(&dir.join(name)) else {
            continue;
        };
        assert!(
            !s.objects.is_empty() && !s.world.lights.is_empty(),
            "{name}"
        );
    }
}

/// `accuracy` reaches the implicit surface: the probes above cannot tell `robust` from
/// `exact` for it (both refine the far root to the same bits), so this casts a ray grazing
/// the unit sphere 1e-3 inside its silhouette, where the root is ill-conditioned and the
/// presets' refinements (tolerance 1e-10 against 1e-12 of the box) end an f32 ulp apart:
/// the compiled object must answer as the shape built directly with that preset, and the
/// presets must answer differently (so the test can tell them apart).
#[test]
fn the_accuracy_key_reaches_the_implicit_surface() {
    use raycast_core::glam::Vec3A;
    use raycast_core::{Aabb, Accuracy, Intersect, Interval, Ray};
    use raycast_render::ObjectId;
    let bounds = Aabb::new(Vec3A::splat(-1.5), Vec3A::splat(1.5));
    let ray = Ray::new(Vec3A::new(-3.0, 0.999_034_4, 0.0), Vec3A::X);
    let direct = |a: Accuracy| {
        raycast_shapes::Implicit::from_expr("x^2 + y^2 + z^2 - 1", bounds)
            .unwrap()
            .with_accuracy(a)
            .intersect(&ray, Interval::POSITIVE)
            .map(|h| h.t)
    };
    assert_ne!(direct(Accuracy::Robust), direct(Accuracy::Exact));
    for a in Accuracy::ALL {
        let text = format!(
            "{CAMERA}[[object]]\nshape = \"implicit\"\nexpr = \"x^2 + y^2 + z^2 - 1\"\nbounds = {{ min = [-1.5, -1.5, -1.5], max = [1.5, 1.5, 1.5] }}\naccuracy = \"{}\"\n",
            a.name()
        );
        let s = Scene::parse(&text, "s.toml", Path::new(".")).unwrap();
        let shape = s.world.geometry.get(ObjectId(0)).unwrap();
        let compiled = shape.intersect(&ray, Interval::POSITIVE).map(|h| h.t);
        assert_eq!(compiled, direct(a), "accuracy = {}", a.name());
    }
}

/// The compiled structure as `raycast info` lists it, without the build times.
#[cfg(all(feature = "obj", feature = "csg"))]
fn structure(s: &Scene) -> String {
    let mut out = String::new();
    for c in &s.components {
        writeln!(out, "{}: {}, {} bytes", c.name, c.detail, c.bytes).unwrap();
    }
    let features: Vec<&str> = s.features.iter().copied().collect();
    writeln!(out, "features: {}", features.join(", ")).unwrap();
    out
}

#[cfg(all(feature = "obj", feature = "csg"))]
#[test]
fn compiled_structure_of_small_scenes() {
    let dir = std::env::temp_dir().join(format!("raycast-scene-info-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("tetra.obj"), TETRA).unwrap();
    let compile = |objects: &str| {
        structure(&Scene::parse(&format!("{CAMERA}{objects}"), "s.toml", &dir).unwrap())
    };
    expect![[r#"
        top level: 0 objects in 0 entries (0 unbounded), 0 BVH nodes, SAH cost 0.000, 8 bytes
        features: 
    "#]]
    .assert_eq(&compile(""));
    expect![[r#"
        top level: 6 objects in 6 entries (analytic 1, analytic+transform 1, boxed 1, mesh 1, mesh+transform 1, sphere 1, 1 unbounded), 1 BVH nodes, SAH cost 1.563, 1572 bytes
        mesh file tetra.obj: 1 meshes, 1 placements, 4 triangles, 1 BVH nodes, SAH cost 2.000, 556 bytes
        features: csg, mesh, obj, shapes
    "#]]
    .assert_eq(&compile(
        "[[object]]\nshape = \"sphere\"\nradius = 1.0\n\
         [[object]]\nshape = \"plane\"\npoint = [0, -1, 0]\nnormal = [0, 1, 0]\n\
         [[object]]\nshape = \"cuboid\"\nmin = [2, 0, 0]\nmax = [3, 1, 1]\ntransform = { rotate_deg = [0, 30, 0] }\n\
         [[object]]\nshape = \"mesh\"\npath = \"tetra.obj\"\n\
         [[object]]\nshape = \"mesh\"\npath = \"tetra.obj\"\ntransform = { translate = [3, 0, 0] }\n\
         [[object]]\ncsg = \"difference\"\nleft = { shape = \"cuboid\", min = [-5, 0, 0], max = [-4, 1, 1] }\n\
         right = { shape = \"sphere\", center = [-5, 0, 0], radius = 0.5 }\n",
    ));
    std::fs::remove_dir_all(&dir).ok();
}

const PAIR: &str = r#"
[[material]]
name = "red"
kind = "lambert"
diffuse = [0.8, 0.1, 0.1]

[[material]]
name = "blue"
kind = "lambert"
diffuse = [0.1, 0.1, 0.8]

[[group]]
name = "pair"
objects = [
  { shape = "sphere", center = [-1.0, 0.0, 0.0], radius = 0.5, material = "red" },
  { shape = "sphere", center = [1.0, 0.0, 0.0], radius = 0.5, material = "blue" },
]
"#;

/// The closest hit of the ray from `o` along `d`: its point, object id and material index.
fn probe(s: &Scene, o: [f32; 3], d: [f32; 3]) -> Option<([f32; 3], u32, u32)> {
    use raycast_core::{Interval, Ray, glam::Vec3A};
    use raycast_render::SceneGeometry;
    let ray = Ray::new(Vec3A::from(o), Vec3A::from(d));
    let (h, id) = s.world.geometry.closest(&ray, Interval::POSITIVE)?;
    let m = s
        .world
        .material_id(id, h.prim)
        .index()
        .map_or(u32::MAX, |m| m as u32);
    let r = |x: f32| (x * 1e4).round() / 1e4;
    Some(([r(h.p.x), r(h.p.y), r(h.p.z)], id.0, m))
}

#[test]
fn groups_place_their_objects_as_one_object_each() {
    // A group of two objects placed 2 up, then a second placement of it.
    let text = format!(
        "{CAMERA}{PAIR}\
         [[object]]\nshape = \"plane\"\npoint = [0, -5, 0]\nnormal = [0, 1, 0]\n\
         [[object]]\ninstance = \"pair\"\ntransform = {{ translate = [0.0, 2.0, 0.0] }}\n\
         [[object]]\ninstance = \"pair\"\ntransform = {{ translate = [0.0, 0.0, -4.0] }}\n"
    );
    let s = Scene::parse(&text, "g.toml", Path::new(".")).unwrap();
    assert_eq!(s.objects.len(), 3);
    assert_eq!(s.objects[1].kind, "instance");
    assert_eq!(
        s.world
            .geometry
            .entries_of(raycast_render::ObjectId(1))
            .len(),
        2
    );
    let (red, blue) = (0, 1);
    // Straight down onto each sphere of the first placement: object 1, its member's material.
    assert_eq!(
        probe(&s, [-1.0, 9.0, 0.0], [0.0, -1.0, 0.0]),
        Some(([-1.0, 2.5, 0.0], 1, red))
    );
    assert_eq!(
        probe(&s, [1.0, 9.0, 0.0], [0.0, -1.0, 0.0]),
        Some(([1.0, 2.5, 0.0], 1, blue))
    );
    // The second placement is another object.
    assert_eq!(
        probe(&s, [1.0, 0.0, 9.0], [0.0, 0.0, -1.0]).map(|h| h.1),
        Some(2)
    );
    assert_eq!(
        probe(&s, [1.0, 0.0, -9.0], [0.0, 0.0, 1.0]),
        Some(([1.0, 0.0, -4.5], 2, blue))
    );
    // Between the spheres: the plane below.
    assert_eq!(
        probe(&s, [0.0, 9.0, 0.0], [0.0, -1.0, 0.0]).map(|h| h.1),
        Some(0)
    );
}

#[test]
fn nested_groups_compose_their_transforms_once() {
    // quad = pair twice (up 1 and down 1), turned 90° about y and moved by 10 in x.
    let text = format!(
        "{CAMERA}{PAIR}\
         [[group]]\nname = \"quad\"\nobjects = [\n\
           {{ instance = \"pair\", transform = {{ translate = [0.0, 1.0, 0.0] }} }},\n\
           {{ instance = \"pair\", transform = {{ translate = [0.0, -1.0, 0.0] }} }},\n\
           {{ shape = \"sphere\", center = [0.0, 0.0, 0.0], radius = 0.25 }},\n\
         ]\n\
         [[object]]\ninstance = \"quad\"\ntransform = {{ rotate_deg = [0.0, 90.0, 0.0], translate = [10.0, 0.0, 0.0] }}\n"
    );
    let s = Scene::parse(&text, "g.toml", Path::new(".")).unwrap();
    assert_eq!(
        s.world
            .geometry
            .entries_of(raycast_render::ObjectId(0))
            .len(),
        5
    );
    // The pair's x axis became -z: the red sphere (x = -1) sits at z = +1.
    let down = [0.0, -1.0, 0.0];
    let hit = probe(&s, [10.0, 9.0, 1.0], down).unwrap();
    assert_eq!((hit.0[1], hit.2), (1.5, 0));
    let hit = probe(&s, [10.0, 9.0, -1.0], down).unwrap();
    assert_eq!((hit.0[1], hit.2), (1.5, 1));
    // From below, the lower pair; the bare sphere in the middle has the default material.
    let hit = probe(&s, [10.0, -9.0, -1.0], [0.0, 1.0, 0.0]).unwrap();
    assert_eq!((hit.0[1], hit.2), (-1.5, 1));
    let hit = probe(&s, [10.0, 0.0, 9.0], [0.0, 0.0, -1.0]).unwrap();
    assert_eq!((hit.0[2], hit.1, hit.2), (0.25, 0, u32::MAX));
    // Primitive ids run on through the members: 4 pair spheres, then the bare one.
    let ids: Vec<Option<usize>> = (0..5)
        .map(|p| s.world.material_id(raycast_render::ObjectId(0), p).index())
        .collect();
    assert_eq!(ids, [Some(0), Some(1), Some(0), Some(1), None]);
}

#[test]
fn group_mistakes_are_located() {
    check(
        &format!("{PAIR}[[object]]\ninstance = \"trio\"\n"),
        expect![[r#"s.toml:22:12: key `object[0].instance`: no group named "trio" (known: pair)"#]],
    );
    check(
        &format!("{PAIR}[[object]]\ninstance = \"pair\"\nradius = 1.0\n"),
        expect![
            "s.toml:23:10: key `object[0].radius`: not a key of an instance (it takes `instance` and `transform`; the group's objects carry their own shapes and materials)"
        ],
    );
    check(
        &format!("{PAIR}[[object]]\ninstance = \"pair\"\nmaterial = \"red\"\n"),
        expect![
            "s.toml:23:12: key `object[0].material`: not a key of an instance (it takes `instance` and `transform`; the group's objects carry their own shapes and materials)"
        ],
    );
    check(
        &format!("{PAIR}[[group]]\nname = \"pair\"\nobjects = []\n"),
        expect![[r#"s.toml:22:8: key `group[1].name`: a group named "pair" is defined twice"#]],
    );
    // A cycle through two groups.
    check(
        "[[group]]\nname = \"a\"\nobjects = [{ instance = \"b\" }]\n\
         [[group]]\nname = \"b\"\nobjects = [{ instance = \"a\" }]\n\
         [[object]]\ninstance = \"a\"\n",
        expect![
            "s.toml:9:25: key `group[1].objects[0].instance`: groups place each other in a cycle: a → b → a"
        ],
    );
    // A mistake in a group no object places.
    check(
        "[[group]]\nname = \"unused\"\nobjects = [{ shape = \"sphere\", radius = -1.0 }]\n",
        expect!["s.toml:6:41: key `group[0].objects[0].radius`: must be > 0 (got -1)"],
    );
    check(
        "[[group]]\nname = \"g\"\nobjects = [{ shape = \"sphere\", radius = 1.0, material = \"none\" }]\n",
        expect![[
            r#"s.toml:6:57: key `group[0].objects[0].material`: no material named "none" (known: none are defined)"#
        ]],
    );
}

#[cfg(feature = "obj")]
#[test]
fn a_thousand_placements_of_the_bunny_share_its_mesh() {
    use raycast_core::Intersect;
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
    let one = Scene::parse(
        &format!("{CAMERA}[[object]]\nshape = \"mesh\"\npath = \"bunny75k.obj\"\n"),
        "b.toml",
        &assets,
    )
    .unwrap();
    let b = one.world.geometry.entries()[0].object.bounds();
    // Placements on a 40-wide grid, apart by more than a bunny's width.
    let step = 1.5 * b.extent().max_element();
    let at = |k: usize| ((k % 40) as f32 * step, (k / 40) as f32 * step);
    let mut text = format!(
        "{CAMERA}[[group]]\nname = \"bunny\"\nobjects = [{{ shape = \"mesh\", path = \"bunny75k.obj\" }}]\n"
    );
    for k in 0..1000 {
        let (x, z) = at(k);
        text += &format!(
            "[[object]]\ninstance = \"bunny\"\ntransform = {{ translate = [{x}, 0, {z}] }}\n"
        );
    }
    let many = Scene::parse(&text, "b.toml", &assets).unwrap();
    assert_eq!(many.mesh_files.len(), 1);
    let bytes = |s: &Scene| s.components.iter().map(|c| c.bytes).sum::<usize>();
    let bunny = one.components[1].bytes;
    let table = 1000 * std::mem::size_of::<crate::geometry::Placed>();
    assert!(
        (bytes(&many) as f64) < 1.1 * (bunny + table) as f64,
        "1000 placements: {} bytes; one bunny {bunny} + table {table}",
        bytes(&many)
    );
    // Every placement answers: a ray down onto each of a few bunnies hits object k.
    for k in [0usize, 39, 999] {
        let ((x, z), c) = (at(k), b.center());
        let hit = probe(&many, [c.x + x, 5.0, c.z + z], [0.0, -1.0, 0.0]).expect("a bunny");
        assert_eq!(hit.1, k as u32);
    }
}

#[test]
fn variables_fill_values_and_the_command_line_wins() {
    let text = format!(
        "[vars]\nr = 1.0\nred = [0.8, 0.1, 0.1]\n\n{CAMERA}\
         [[material]]\nname = \"m\"\nkind = \"lambert\"\ndiffuse = \"$red\"\n\
         [[object]]\nshape = \"sphere\"\nradius = \"$r\"\nmaterial = \"m\"\n"
    );
    let top = |vars: &[(&str, &str)]| {
        let vars = crate::Overrides {
            vars: (vars.iter())
                .map(|(k, v)| ((*k).into(), (*v).into()))
                .collect(),
            accuracy: None,
            frame: None,
        };
        let s = Scene::parse_with(&text, "v.toml", Path::new("."), &vars).unwrap();
        probe(&s, [0.0, 9.0, 0.0], [0.0, -1.0, 0.0]).unwrap().0[1]
    };
    assert_eq!(top(&[]), 1.0);
    assert_eq!(top(&[("r", "0.5")]), 0.5);
    // Errors point at the reference and name it.
    let bad = |vars: &[(&str, &str)]| {
        let vars = crate::Overrides {
            vars: (vars.iter())
                .map(|(k, v)| ((*k).into(), (*v).into()))
                .collect(),
            accuracy: None,
            frame: None,
        };
        Scene::parse_with(&text, "v.toml", Path::new("."), &vars)
            .unwrap_err()
            .to_string()
    };
    expect![[r#"v.toml:14:10: key `object[0].radius`: invalid type: string "big", expected a number (from the variable "$r")"#]].assert_eq(&bad(&[("r", "big")]));
    expect![[
        r#"v.toml:14:10: key `object[0].radius`: must be > 0 (got -2) (from the variable "$r")"#
    ]]
    .assert_eq(&bad(&[("r", "-2")]));
    expect![[r#"v.toml:11:11: key `material[0].diffuse`: invalid length 2, expected an array of length 3 (from the variable "$red")"#]].assert_eq(&bad(&[("red", "[1, 2]")]));
    expect!["v.toml:14:10: key `$radius`: undefined variable (known: r, red)"].assert_eq(
        &Scene::parse(
            &text.replace("\"$r\"", "\"$radius\""),
            "v.toml",
            Path::new("."),
        )
        .unwrap_err()
        .to_string(),
    );
}

#[cfg(feature = "obj")]
#[test]
fn library_errors_stay_the_source_of_scene_errors() {
    use std::error::Error;
    let dir = std::env::temp_dir().join(format!("raycast-scene-source-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("broken.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap();
    let err = Scene::parse(
        &format!("{CAMERA}[[object]]\nshape = \"mesh\"\npath = \"broken.obj\"\n"),
        "s.toml",
        &dir,
    )
    .unwrap_err();
    let source = err.source().expect("a source");
    assert!(
        source.downcast_ref::<raycast_mesh::MeshError>().is_some(),
        "{source:?}"
    );
    // The message still reads as before: the location, the key, then the mesh's words.
    assert!(
        err.to_string()
            .starts_with("s.toml:6:8: key `object[0].path`: "),
        "{err}"
    );
    assert!(err.to_string().ends_with(&source.to_string()), "{err}");
    // A bad transform keeps the transform's error.
    let err = Scene::parse(
        &format!("{CAMERA}[[object]]\nshape = \"sphere\"\nradius = 1\ntransform = {{ scale = [0, 1, 1] }}\n"),
        "s.toml",
        &dir,
    )
    .unwrap_err();
    assert!(
        err.source()
            .unwrap()
            .downcast_ref::<raycast_core::TransformError>()
            .is_some()
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `[render] accuracy` is every object's default and picks the path estimator; an
/// override (the command line's `--accuracy`) replaces it, and an object's own key wins
/// over both. Observed through the far probe of [`probes`], which `fast` loses on a sphere
/// (the textbook f32 quadratic) and `robust` keeps, and through `World::path`.
#[test]
fn render_accuracy_is_the_default_and_an_override_replaces_it() {
    use raycast_core::Accuracy;
    let text = |global: &str| {
        format!(
            "{CAMERA}[render]\nintegrator = \"path\"\n{global}\n[[object]]\nshape = \"sphere\"\nradius = 1\n[[object]]\nshape = \"sphere\"\nradius = 1\naccuracy = \"robust\"\n"
        )
    };
    let far_of = |s: &Scene, k: usize| probes(s, k).split(" far ").nth(1).map(str::to_owned);
    let fast = Scene::parse(&text("accuracy = \"fast\""), "s.toml", Path::new(".")).unwrap();
    assert_eq!(
        far_of(&fast, 0).as_deref(),
        Some("-"),
        "fast loses the far hit"
    );
    assert_ne!(
        far_of(&fast, 1).as_deref(),
        Some("-"),
        "the object's own key wins"
    );
    assert_eq!(fast.world.path.rr_depth, 1);
    let overridden = Scene::parse_with(
        &text("accuracy = \"fast\""),
        "s.toml",
        Path::new("."),
        &crate::Overrides {
            accuracy: Some(Accuracy::Robust),
            ..Default::default()
        },
    )
    .unwrap();
    assert_ne!(far_of(&overridden, 0).as_deref(), Some("-"));
    assert_eq!(overridden.world.path.rr_depth, 5);
    let exact = Scene::parse(&text("accuracy = \"exact\""), "s.toml", Path::new(".")).unwrap();
    assert_eq!(exact.world.path.rr_depth, exact.world.path.max_depth);
    let default = Scene::parse(&text(""), "s.toml", Path::new(".")).unwrap();
    assert_eq!(default.world.path, raycast_render::PathSettings::default());
    let err = Scene::parse(&text("accuracy = \"best\""), "s.toml", Path::new(".")).unwrap_err();
    assert_eq!(
        err.to_string(),
        r#"s.toml:6:12: key `render.accuracy`: unknown accuracy "best" (use "fast", "robust", "exact")"#
    );
}

/// A ray that hits `object`: from outside its box toward points of a grid over the box
/// (a plane, unbounded, is crossed by a vertical or horizontal ray near the origin).
#[cfg(all(feature = "obj", feature = "csg", feature = "fluid"))]
fn hitting_ray(object: &crate::geometry::Object) -> raycast_core::Ray {
    use raycast_core::{Intersect, Interval, Ray, glam::Vec3A};
    let b = object.bounds();
    let candidates: Vec<Ray> = if b.is_finite() {
        let from = b.center() + 3.0 * b.extent().max_element().max(1.0) * Vec3A::new(0.3, 0.5, 1.0);
        (0..125)
            .map(|k| {
                let f = Vec3A::new((k % 5) as f32, (k / 5 % 5) as f32, (k / 25) as f32);
                let to = b.min + (b.max - b.min) * (0.1 + 0.2 * f);
                Ray::new(from, to - from)
            })
            .collect()
    } else {
        let o = Vec3A::new(0.3, 0.2, 0.1);
        [Vec3A::X, Vec3A::Y, Vec3A::Z]
            .into_iter()
            .flat_map(|d| [Ray::new(o + 50.0 * d, -d), Ray::new(o - 50.0 * d, d)])
            .collect()
    };
    candidates
        .into_iter()
        .find(|r| object.intersect(r, Interval::POSITIVE).is_some())
        .unwrap_or_else(|| panic!("no ray hits {object:?}"))
}

/// `r` made invalid each way `Ray::is_valid` rejects: a NaN or infinite origin or
/// direction, a zero direction.
#[cfg(all(feature = "obj", feature = "csg", feature = "fluid"))]
fn invalid_rays(r: &raycast_core::Ray) -> Vec<raycast_core::Ray> {
    use raycast_core::{Ray, glam::Vec3A};
    let (o, d) = (r.origin, r.dir);
    vec![
        Ray::new(Vec3A::new(f32::NAN, o.y, o.z), d),
        Ray::new(Vec3A::new(o.x, f32::INFINITY, o.z), d),
        Ray::new(o, Vec3A::ZERO),
        Ray::new(o, Vec3A::new(d.x, d.y, f32::NAN)),
        Ray::new(o, Vec3A::new(f32::NEG_INFINITY, d.y, d.z)),
    ]
}

/// The scene's queries do not test the ray's validity: every object kind reports a miss for
/// an invalid ray on its own (closest and any hit), checked here kind by kind and through
/// the geometry of each layout of the top level (one object, bounded objects, objects and a
/// plane, a plane alone).
#[cfg(all(feature = "obj", feature = "csg", feature = "fluid"))]
#[test]
fn invalid_rays_miss_every_object_kind() {
    use raycast_core::{Intersect, Interval};
    use raycast_render::SceneGeometry;
    let dir = std::env::temp_dir().join(format!("raycast-scene-invalid-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("tetra.obj"), TETRA).unwrap();
    // Two objects in one file: an instance set.
    let two = format!("o a\n{TETRA}o b\nv 2 0 0\nv 3 0 0\nv 2 1 0\nf 5 6 7\n");
    std::fs::write(dir.join("two.obj"), two).unwrap();
    let particles =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/fluid/cube_2366_particles.vtk");
    let objects = [
        "shape = \"sphere\"\nradius = 1.0",
        "shape = \"ellipsoid\"\nradii = [1, 2, 3]",
        "shape = \"cylinder\"\nradius = 0.5\nz_min = 0\nz_max = 2",
        "shape = \"cone\"\nradius = 1\nheight = 2",
        "shape = \"paraboloid\"\nradius = 1\nz_max = 1",
        "shape = \"hyperboloid\"\nradii = [1, 1, 1]\nz_min = -2\nz_max = 2",
        "shape = \"disk\"\nradius = 1\ninner_radius = 0.5",
        "shape = \"quad\"\ncorner = [0, 0, 0]\nedge_u = [1, 0, 0]\nedge_v = [0, 1, 0]",
        "shape = \"quadric\"\nmatrix = [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, -1]\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }",
        "shape = \"cuboid\"\nmin = [2, 0, 0]\nmax = [3, 1, 1]\ntransform = { rotate_deg = [0, 30, 0] }",
        "shape = \"torus\"\nmajor_radius = 1\nminor_radius = 0.25",
        "shape = \"implicit\"\nexpr = \"x^2 + y^2 + z^2 - 1\"\nbounds = { min = [-1.5, -1.5, -1.5], max = [1.5, 1.5, 1.5] }",
        "shape = \"parametric\"\nx = \"cos(u) * sin(v)\"\ny = \"sin(u) * sin(v)\"\nz = \"cos(v)\"\nu = [0, 6.2831853]\nv = [0, 3.1415926]",
        "shape = \"mesh\"\npath = \"tetra.obj\"",
        "shape = \"mesh\"\npath = \"tetra.obj\"\ntransform = { translate = [3, 0, 0] }",
        "shape = \"mesh\"\npath = \"two.obj\"",
        "shape = \"mesh\"\npath = \"two.obj\"\ntransform = { translate = [0, 3, 0] }",
        "csg = \"difference\"\nleft = { shape = \"cuboid\", min = [-5, 0, 0], max = [-4, 1, 1] }\nright = { shape = \"sphere\", center = [-5, 0, 0], radius = 0.5 }",
        &format!(
            "shape = \"fluid\"\nparticles = {:?}\nradius = 0.025",
            particles.display().to_string()
        ),
    ];
    let plane = "shape = \"plane\"\npoint = [0, -1, 0]\nnormal = [0, 1, 0]";
    let compile = |objects: &[&str]| {
        let text: String = objects
            .iter()
            .map(|o| format!("[[object]]\n{o}\n"))
            .collect();
        Scene::parse(&format!("{CAMERA}{text}"), "s.toml", &dir).unwrap()
    };
    let check = |s: &Scene, unbounded: usize| {
        let g = &s.world.geometry;
        assert_eq!(g.bounds().1, unbounded, "{g:?}");
        for p in g.entries() {
            let good = hitting_ray(&p.object);
            assert!(
                g.closest(&good, Interval::POSITIVE).is_some(),
                "{:?}",
                p.object
            );
            assert!(g.occluded(&good, Interval::POSITIVE), "{:?}", p.object);
            for bad in invalid_rays(&good) {
                assert!(
                    p.object.intersect(&bad, Interval::POSITIVE).is_none(),
                    "{:?} {bad:?}",
                    p.object
                );
                assert!(
                    !p.object.intersect_any(&bad, Interval::POSITIVE),
                    "{:?} {bad:?}",
                    p.object
                );
                assert!(
                    g.closest(&bad, Interval::POSITIVE).is_none(),
                    "{g:?} {bad:?}"
                );
                assert!(!g.occluded(&bad, Interval::POSITIVE), "{g:?} {bad:?}");
            }
        }
    };
    let mut kinds = std::collections::BTreeSet::new();
    let mut all = objects.to_vec();
    all.push(plane);
    let everything = compile(&all);
    for p in everything.world.geometry.entries() {
        kinds.insert(p.object.storage());
    }
    assert_eq!(kinds.len(), 8, "{kinds:?}");
    check(&everything, 1);
    check(&compile(&objects), 0);
    for o in objects {
        check(&compile(&[o]), 0);
    }
    check(&compile(&[plane]), 1);
    std::fs::remove_dir_all(&dir).ok();
}

/// The modules of this crate import each other without a circle of more than two files
/// (a pair that names each other, as `objects` and `csg` do for CSG operands, is allowed;
/// three or more in a ring is what makes a change ripple through files). An edge is a
/// `crate::name` outside comments and test code, `name` a module or what `lib.rs`
/// re-exports from one.
#[test]
fn no_import_circle_of_more_than_two_files() {
    use std::collections::{BTreeMap, BTreeSet};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let read = |name: &str| std::fs::read_to_string(dir.join(format!("{name}.rs"))).unwrap();
    let mut modules: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            let stem = p.file_stem()?.to_str()?.to_owned();
            (p.extension()? == "rs" && stem != "lib" && stem != "tests").then_some(stem)
        })
        .collect();
    modules.sort();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    // What `lib.rs` re-exports, by the module it comes from.
    let mut owner: BTreeMap<String, String> =
        modules.iter().map(|m| (m.clone(), m.clone())).collect();
    for line in read("lib").lines() {
        let Some(rest) = line.trim().strip_prefix("pub use ") else {
            continue;
        };
        let module = ident(rest);
        let names = rest.split_once("::").map_or("", |(_, n)| n);
        for name in names.split(|c: char| !(c.is_alphanumeric() || c == '_')) {
            if !name.is_empty() {
                owner.insert(name.to_owned(), module.clone());
            }
        }
    }
    let mut edges: BTreeMap<&str, BTreeSet<String>> = BTreeMap::new();
    for m in &modules {
        let text = read(m);
        let end = ["#[cfg(test)]", "#[cfg(all(test"]
            .iter()
            .filter_map(|t| text.find(t))
            .min()
            .unwrap_or(text.len());
        let code: String = text[..end]
            .lines()
            .map(|l| l.split("//").next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join("\n");
        let mut names = Vec::new();
        for (k, _) in code.match_indices("crate::") {
            let rest = &code[k + "crate::".len()..];
            match rest.strip_prefix('{') {
                Some(group) => {
                    let group = &group[..group.find('}').unwrap_or(group.len())];
                    names.extend(group.split(',').map(|item| ident(item.trim())));
                }
                None => names.push(ident(rest)),
            }
        }
        let targets = names
            .iter()
            .filter_map(|n| owner.get(n))
            .filter(|t| *t != m)
            .cloned()
            .collect();
        edges.insert(m, targets);
    }
    // Every simple cycle through three or more modules, each found from its least module.
    fn walk(
        edges: &BTreeMap<&str, BTreeSet<String>>,
        path: &mut Vec<String>,
        found: &mut Vec<String>,
    ) {
        let (start, last) = (path[0].clone(), path[path.len() - 1].clone());
        for next in &edges[last.as_str()] {
            if *next == start && path.len() > 2 {
                found.push(path.join(" → "));
            } else if *next > start && !path.contains(next) {
                path.push(next.clone());
                walk(edges, path, found);
                path.pop();
            }
        }
    }
    let mut found = Vec::new();
    for m in &modules {
        walk(&edges, &mut vec![m.clone()], &mut found);
    }
    assert!(found.is_empty(), "import circles: {found:#?}");
    // The check sees edges: the compiler's entry reaches every section.
    assert!(edges["scene"].contains("objects") && edges["objects"].contains("csg"));
}

/// The conductor, rough, thin-glass and plastic kinds' mistakes, each at its key.
#[test]
fn rough_material_mistakes_are_located() {
    let m =
        |kind: &str, keys: &str| format!("[[material]]\nname = \"m\"\nkind = \"{kind}\"\n{keys}\n");
    check(
        &m("rough_conductor", "metal = \"Au\"\nalpha = 0.0"),
        expect![[r#"s.toml:8:9: key `material[0].alpha`: must be > 0 (got 0)"#]],
    );
    check(
        &m("rough_glass", "ior = 1.5\nalpha_u = -0.1\nalpha_v = 0.2"),
        expect![[r#"s.toml:8:11: key `material[0].alpha_u`: must be > 0 (got -0.1)"#]],
    );
    check(
        &m("rough_conductor", "alpha_u = 0.1"),
        expect![[r#"s.toml:4:1: key `material[0].alpha_v`: missing: `alpha_u` needs it"#]],
    );
    check(
        &m("rough_conductor", "alpha = 0.1\nalpha_v = 0.2"),
        expect![
            "s.toml:8:11: key `material[0].alpha_v`: give either `alpha` or `alpha_u` and `alpha_v`"
        ],
    );
    check(
        &m("conductor", "eta = [0.2, 0.9, 1.1]"),
        expect![[r#"s.toml:7:7: key `material[0].eta`: `eta` needs `k` (both, per channel)"#]],
    );
    check(
        &m("conductor", "k = [3, 2, 2]"),
        expect![[r#"s.toml:7:5: key `material[0].k`: `k` needs `eta` (both, per channel)"#]],
    );
    check(
        &m(
            "conductor",
            "metal = \"Cu\"\neta = [1, 1, 1]\nk = [1, 1, 1]",
        ),
        expect![[
            r#"s.toml:8:7: key `material[0].eta`: give either `metal` (here "Cu") or `eta` and `k`"#
        ]],
    );
    check(
        &m("conductor", "eta = [0, 1, 1]\nk = [0, 1, 1]"),
        expect![[
            r#"s.toml:7:7: key `material[0].eta`: `eta` and `k` must not both be 0 in a channel"#
        ]],
    );
    check(
        &m("rough_conductor", "metal = \"Auu\""),
        expect![[
            r#"s.toml:7:9: key `material[0].metal`: unknown metal "Auu" (Mitsuba 3's names: a-C, Ag, Al, AlAs, AlAs_palik, AlSb, AlSb_palik, Au, Be, Be_palik, Cr, CsI, CsI_palik, Cu, Cu2O, Cu2O_palik, Cu_palik, CuO, CuO_palik, d-C, d-C_palik, Hg, Hg_palik, HgTe, HgTe_palik, Ir, Ir_palik, K, K_palik, Li, Li_palik, MgO, MgO_palik, Mo, Mo_palik, Na_palik, Nb, Nb_palik, Ni_palik, Rh, Rh_palik, Se, Se_palik, SiC, SiC_palik, SnTe, SnTe_palik, Ta, Ta_palik, Te, Te_palik, ThF4, ThF4_palik, TiC, TiC_palik, TiN, TiN_palik, TiO2, TiO2_palik, V_palik, VC, VC_palik, VN, VN_palik, W, none) (did you mean `Au`?)"#
        ]],
    );
    check(
        &m("rough_glass", "ior = 1.5\ndistribution = \"gxx\""),
        expect![[
            r#"s.toml:8:16: key `material[0].distribution`: unknown distribution `gxx`, expected `ggx` or `beckmann` (did you mean `ggx`?)"#
        ]],
    );
    check(
        &m("thin_glass", "ior = 0"),
        expect![[r#"s.toml:7:7: key `material[0].ior`: must be > 0 (got 0)"#]],
    );
    check(
        &m("rough_glass", "alpha = 0.2"),
        expect![[r#"s.toml:4:1: key `material[0].ior`: missing: rough_glass materials need it"#]],
    );
    check(
        &m("plastic", "diffuse = [1.2, 0.5, 0.5]"),
        expect![[r#"s.toml:7:11: key `material[0].diffuse`: must not exceed 1"#]],
    );
    check(
        &m("rough_plastic", "alpha_u = 0.1"),
        expect![
            "s.toml:7:11: key `material[0].alpha_u`: not a key of material kind `rough_plastic` (its keys: diffuse, texture, checkerboard, ior, specular, nonlinear, two_sided, alpha, distribution)"
        ],
    );
    check(
        &m("conductor", "two_sided = \"no\""),
        expect![[
            r#"s.toml:7:13: key `material[0].two_sided`: invalid type: string "no", expected `true` or `false`"#
        ]],
    );
}

/// Each new kind compiles to its render material with the keys' values and defaults.
#[test]
fn rough_material_kinds_compile_to_their_bsdfs() {
    use raycast_render::Material;
    let text = format!(
        "{CAMERA}{}",
        r#"
[[material]]
name = "gold"
kind = "rough_conductor"
metal = "Au"
alpha_u = 0.05
alpha_v = 0.2
distribution = "beckmann"
[[material]]
name = "mirror"
kind = "conductor"
specular = [0.9, 0.9, 0.9]
two_sided = false
[[material]]
name = "frosted"
kind = "rough_glass"
ior = 1.5
[[material]]
name = "pane"
kind = "thin_glass"
ior = 1.33
[[material]]
name = "red"
kind = "plastic"
diffuse = [0.6, 0.1, 0.1]
nonlinear = true
[[material]]
name = "satin"
kind = "rough_plastic"
alpha = 0.3
ior = 1.6
distribution = "beckmann"
[[material]]
name = "matte"
kind = "lambert"
diffuse = [0.5, 0.5, 0.5]
two_sided = false
"#
    );
    let s = Scene::parse(&text, "s.toml", Path::new(".")).unwrap();
    let m = s.world.materials();
    let (eta, k) = raycast_render::metal("Au").unwrap();
    assert!(matches!(m[0], Material::RoughConductor(r)
        if r.conductor.eta == eta && r.conductor.k == k && r.microfacet.alpha_x == 0.05
            && r.microfacet.alpha_y == 0.2 && r.conductor.two_sided
            && r.microfacet.distribution == raycast_render::Distribution::Beckmann));
    assert!(matches!(m[1], Material::Conductor(c)
        if c.eta == glam::Vec3::ZERO && c.k == glam::Vec3::ONE
            && c.specular == glam::Vec3::splat(0.9) && !c.two_sided));
    assert!(
        matches!(m[2], Material::RoughGlass(g) if g.ior == 1.5 && g.microfacet.alpha_x == 0.1
        && g.microfacet.distribution == raycast_render::Distribution::Ggx)
    );
    assert!(matches!(m[3], Material::ThinGlass(t) if t.ior == 1.33));
    assert!(matches!(m[4], Material::Plastic(p)
        if p.coating.ior == 1.49 && p.coating.nonlinear && p.coating.specular == glam::Vec3::ONE
            && p.coating.diffuse == glam::Vec3::new(0.6, 0.1, 0.1)));
    assert!(matches!(m[5], Material::RoughPlastic(p)
        if p.coating.ior == 1.6 && p.microfacet.alpha_x == 0.3 && !p.coating.nonlinear
            && p.microfacet.distribution == raycast_render::Distribution::Beckmann
            && p.coating.diffuse == glam::Vec3::splat(0.5)));
    assert!(matches!(
        m[6],
        Material::Lambert {
            two_sided: false,
            ..
        }
    ));
}

/// `bvh` picks a mesh's build preset: on long thin triangles `high_quality` pre-splits
/// them (a tree of another size, the same hits), each preset of one file is loaded once,
/// and a misspelt preset is an error naming the key and the nearest name.
#[cfg(feature = "obj")]
#[test]
fn a_mesh_object_picks_its_bvh_preset() {
    use raycast_core::{Intersect, Interval, Ray};
    let dir = std::env::temp_dir().join(format!("raycast-bvh-key-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // 2,000 small triangles on a floor and 100 needles 0.004 wide and 1.5 long among
    // them, at varied tilts: the needles' boxes are far larger than the average, so the
    // preset cuts them.
    let mut obj = String::new();
    let mut v = 0;
    for k in 0..2100u32 {
        let (x, z) = (
            (k % 50) as f32 * 0.08 - 2.0,
            (k / 50 % 50) as f32 * 0.08 - 2.0,
        );
        let (a, b) = ((k as f32 * 0.37).sin(), (k as f32 * 0.61).cos());
        let tip = if k < 2000 {
            [x + 0.02, 0.0, z + 0.03]
        } else {
            [x + 1.5 * a, 1.5 * b.abs(), z + 0.7]
        };
        let w = if k < 2000 { 0.03 } else { 0.004 };
        writeln!(
            obj,
            "v {x} 0 {z}\nv {} 0 {z}\nv {} {} {}",
            x + w,
            tip[0],
            tip[1],
            tip[2]
        )
        .unwrap();
        writeln!(obj, "f {} {} {}", v + 1, v + 2, v + 3).unwrap();
        v += 3;
    }
    std::fs::write(dir.join("needles.obj"), obj).unwrap();
    let scene = |keys: &str| {
        let text = format!("{CAMERA}[[object]]\nshape = \"mesh\"\npath = \"needles.obj\"\n{keys}");
        Scene::parse(&text, "n.toml", &dir)
    };
    let plain = scene("").unwrap();
    let split = scene("bvh = \"high_quality\"\n").unwrap();
    let detail = |s: &Scene| s.components[1].detail.clone();
    assert_ne!(detail(&plain), detail(&split), "the preset changed nothing");
    let (a, b) = (
        &plain.world.geometry.entries()[0].object,
        &split.world.geometry.entries()[0].object,
    );
    let mut hits = 0;
    for i in 0..64 {
        for j in 0..64 {
            let o = glam::Vec3A::new(i as f32 * 0.0625 - 2.0, 3.0, j as f32 * 0.0625 - 1.8);
            let ray = Ray::new(o, glam::Vec3A::new(0.3, -1.0, 0.2));
            let (ha, hb) = (
                a.intersect(&ray, Interval::POSITIVE),
                b.intersect(&ray, Interval::POSITIVE),
            );
            assert_eq!(ha.map(|h| (h.t, h.prim)), hb.map(|h| (h.t, h.prim)), "{o}");
            hits += usize::from(ha.is_some());
        }
    }
    assert!(hits > 20, "{hits} hits");
    let both = scene("[[object]]\nshape = \"mesh\"\npath = \"needles.obj\"\nbvh = \"high_quality\"\n[[object]]\nshape = \"mesh\"\npath = \"needles.obj\"\nbvh = \"high_quality\"\n").unwrap();
    assert_eq!(
        both.mesh_files.len(),
        2,
        "two presets, two loads; one preset, one"
    );
    let typo = scene("bvh = \"high_qualty\"\n").err().unwrap().to_string();
    assert!(
        typo.contains("object[0].bvh") && typo.contains("did you mean `high_quality`"),
        "{typo}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
