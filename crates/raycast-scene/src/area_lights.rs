//! Tests of the area lights the scene compiler makes of emissive objects (through
//! [`crate::WorldBuilder`]): an object is an area light when its material (or, for a mesh
//! without a `material` key, a part's material from its file: MTL `Ke`, glTF
//! `emissiveFactor`) is emissive and its kind gives light sampling something to aim at: a
//! whole sphere, a disk, a quad or a cuboid (placed by any transform), or a mesh (each
//! emissive placement's triangles, in world space).

use crate::Scene;
use raycast_render::{Integrator, Material, RenderSettings, render};
use std::path::Path;

const CAMERA: &str = "[camera]\neye = [0.0, 1.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n";

fn parse(toml: &str) -> Result<Scene, String> {
    Scene::parse(&format!("{CAMERA}{toml}"), "s.toml", Path::new(".")).map_err(|e| e.to_string())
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
    assert!(matches!(w.materials()[0], Material::Lambert { .. }));
    assert_eq!(w.materials()[1].emission().x, 15.0);
    assert!(matches!(w.materials()[2], Material::Glass { ior, .. } if ior == 1.33));
    assert!(matches!(w.materials()[3], Material::Mirror { .. }));
    assert_eq!(w.area_lights().len(), 1);
    assert_eq!(w.area_lights()[0].object.0, 0);
    // The placed sphere's area is its own.
    let area = w.area_lights()[0].shape.area();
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
        (
            "[environment]\nradiance = [1, 1, 1]\nlayout = \"equal_area\"\n",
            "s.toml:6:10: key `environment.layout`: is a `map`'s: a constant `radiance` has none",
        ),
        (
            "[environment]\nmap = \"sky.exr\"\nlayout = \"cube\"\n",
            "s.toml:6:10: key `environment.layout`: unknown layout `cube` (the layouts: `lat_long`, `equal_area`)",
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
        assert_eq!(phong.world.area_lights().len(), 1, "{name}");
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
    assert_eq!(boxed.world.area_lights().len(), 1);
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
    assert_eq!(s.world.area_lights().len(), 1);
    // Mitsuba's light: a 0.46 × 0.38 rectangle.
    let area = s.world.area_lights()[0].shape.area();
    assert!((area - 0.46 * 0.38).abs() < 1e-4, "{area}");
    assert_eq!(s.world.integrator, Integrator::Path);
}
