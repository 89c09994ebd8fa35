//! The JSON form of the scene format: one schema with the TOML form, so a scene written in
//! either renders the same pixels, and every mistake in a JSON file is located at its line
//! and column with the same key path as in TOML.

mod support;

use proptest::prelude::*;
use raycast_render::{Film, RenderSettings, render};
use raycast_scene::{Overrides, Scene, SceneError};
use std::path::Path;
use support::mutate::{apply, edit};

fn scenes() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

/// A small render of `scene` (its camera, materials and lights; its own film is large).
fn small_film(scene: &Scene) -> Film {
    let settings = RenderSettings {
        width: 48,
        height: 30,
        spp: 2,
        ..scene.render_settings()
    };
    render(&scene.world, &settings, &|_, _| {}).unwrap()
}

/// The two films hold the same bits, and show something (not one flat colour).
fn assert_same_pixels(a: &Film, b: &Film) {
    let bits = |f: &Film| -> Vec<[u32; 3]> {
        f.pixels()
            .iter()
            .map(|p| p.to_array().map(f32::to_bits))
            .collect()
    };
    assert_eq!(bits(a), bits(b));
    let ids = |f: &Film| -> Vec<i32> { f.aov_samples().iter().map(|s| s.object_id).collect() };
    assert_eq!(ids(a), ids(b));
    let first = a.pixels()[0];
    assert!(
        a.pixels().iter().any(|p| *p != first),
        "the image is uniform"
    );
}

#[test]
fn the_json_twin_of_the_quadrics_scene_renders_the_same_pixels() {
    let toml = Scene::load(&scenes().join("quadrics.toml")).unwrap();
    let json = Scene::load(&scenes().join("quadrics.json")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(json.objects, toml.objects);
    assert_eq!(json.film, toml.film);
    assert_eq!(
        format!("{:?}", json.world.lights),
        format!("{:?}", toml.world.lights)
    );
    assert_same_pixels(&small_film(&json), &small_film(&toml));
}

const GROUPS_TOML: &str = r#"
[vars]
r = 0.5
tint = [0.8, 0.2, 0.1]

[camera]
eye = [0.0, 1.0, 7.0]
look_at = [0.0, 1.0, 0.0]

[[light]]
kind = "point"
position = [2.0, 5.0, 4.0]
intensity = [40.0, 40.0, 40.0]

[[material]]
name = "red"
diffuse = "$tint"

[[group]]
name = "pair"
objects = [
  { shape = "sphere", center = [-1.0, 0.0, 0.0], radius = "$r", material = "red" },
  { shape = "sphere", center = [1.0, 0.0, 0.0], radius = "$r", material = "red" },
]

[[object]]
instance = "pair"
transform = { translate = [0.0, 2.0, 0.0] }

[[object]]
shape = "cuboid"
min = [-2.0, -0.5, -1.0]
max = [2.0, 0.0, 1.0]
"#;

const GROUPS_JSON: &str = r#"{
  "vars": {"r": 0.5, "tint": [0.8, 0.2, 0.1]},
  "camera": {"eye": [0.0, 1.0, 7.0], "look_at": [0.0, 1.0, 0.0]},
  "light": [{"kind": "point", "position": [2.0, 5.0, 4.0], "intensity": [40.0, 40.0, 40.0]}],
  "material": [{"name": "red", "diffuse": "$tint"}],
  "group": [
    {
      "name": "pair",
      "objects": [
        {"shape": "sphere", "center": [-1.0, 0.0, 0.0], "radius": "$r", "material": "red"},
        {"shape": "sphere", "center": [1.0, 0.0, 0.0], "radius": "$r", "material": "red"}
      ]
    }
  ],
  "object": [
    {"instance": "pair", "transform": {"translate": [0.0, 2.0, 0.0]}},
    {"shape": "cuboid", "min": [-2.0, -0.5, -1.0], "max": [2.0, 0.0, 1.0]}
  ]
}
"#;

fn over(vars: &[(&str, &str)]) -> Overrides {
    Overrides {
        vars: vars
            .iter()
            .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
            .collect(),
        ..Overrides::default()
    }
}

/// Groups, instances, inline tables and variables (the file's and `-D`'s) read the same
/// from either form.
#[test]
fn groups_and_variables_render_the_same_in_both_forms() {
    for vars in [&[][..], &[("r", "0.3")][..]] {
        let o = over(vars);
        let toml = Scene::parse_with(GROUPS_TOML, "g.toml", Path::new("."), &o).unwrap();
        let json = Scene::parse_with(GROUPS_JSON, "g.json", Path::new("."), &o)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(json.objects, toml.objects);
        assert_same_pixels(&small_film(&json), &small_film(&toml));
    }
    // The override reached the spheres: the placed pair spans x in [-1 - r, 1 + r].
    let json = Scene::parse_with(GROUPS_JSON, "g.json", Path::new("."), &over(&[])).unwrap();
    assert!((json.objects[0].bounds.min.x + 1.5).abs() < 1e-5);
    let json = Scene::parse_with(
        GROUPS_JSON,
        "g.json",
        Path::new("."),
        &over(&[("r", "0.3")]),
    )
    .unwrap();
    assert!((json.objects[0].bounds.min.x + 1.3).abs() < 1e-5);
}

/// The camera on line 2, then `rest` from line 3.
fn with_camera(rest: &str) -> String {
    format!("{{\n  \"camera\": {{\"eye\": [0, 1, 5], \"look_at\": [0, 0, 0]}},\n{rest}\n}}\n")
}

fn error(text: &str, vars: &[(&str, &str)]) -> String {
    Scene::parse_with(text, "s.json", Path::new("."), &over(vars))
        .map(|_| "compiled".to_owned())
        .unwrap_or_else(|e| e.to_string())
}

#[test]
fn mistakes_in_json_are_located_in_the_json_file() {
    let cases: &[(&str, &str)] = &[
        // Unknown keys: at the key.
        (
            "  \"object\": [\n    {\"shape\": \"sphere\", \"radius\": 1},\n    {\"shape\": \"sphere\", \"radius\": 1, \"centre\": [0, 0, 0]}\n  ]",
            "s.json:5:38: key `object[1].centre`: unknown field `centre`, did you mean `center`? (the keys of shape `sphere`: center, radius, z_min, z_max, phi_max; of every object: material, transform, accuracy)",
        ),
        (
            "  \"film\": {\"width\": 8, \"widht\": 3}",
            "s.json:3:24: key `film.widht`: unknown field `widht`, expected one of `width`, `height`, `spp`, `exposure`, `tonemap` (did you mean `width`?)",
        ),
        (
            "  \"scene\": {}",
            "s.json:3:3: key `scene`: unknown field `scene`, expected one of `camera`, `film`, `render`, `light`, `material`, `environment`, `object`, `group`, `vars`",
        ),
        (
            "  \"object\": [{\"shape\": \"sphere\", \"radius\": 1,\n    \"transform\": {\"scale\": [1, 1, 1], \"shear\": 2}}]",
            "s.json:4:39: key `object[0].transform.shear`: unknown field `shear`, expected one of `translate`, `rotate_deg`, `scale`, `matrix`",
        ),
        (
            "  \"object\": [{\"shape\": \"plane\", \"point\": [0, 0, 0], \"normal\": [0, 1, 0], \"radius\": 2}]",
            "s.json:3:84: key `object[0].radius`: not a key of shape `plane` (its keys: point, normal)",
        ),
        // Wrong types and bad values: at the value.
        (
            "  \"object\": [{\"shape\": \"sphere\",\n               \"radius\": \"big\"}]",
            "s.json:4:26: key `object[0].radius`: invalid type: string \"big\", expected a number",
        ),
        (
            "  \"film\": {\"spp\": 2.5}",
            "s.json:3:19: key `film.spp`: invalid type: floating point `2.5`, expected a whole number ≥ 0",
        ),
        (
            "  \"object\": [{\"shape\": \"sphere\", \"radius\": 1, \"center\": [0, 0]}]",
            "s.json:3:57: key `object[0].center`: invalid length 2, expected an array of length 3",
        ),
        (
            "  \"object\": [{\"shape\": \"sphere\", \"radius\": -1}]",
            "s.json:3:44: key `object[0].radius`: must be > 0 (got -1)",
        ),
        (
            "  \"object\": [{\"shape\": \"sphere\", \"radius\": 1, \"material\": \"blue\"}]",
            "s.json:3:59: key `object[0].material`: no material named \"blue\" (known: none are defined)",
        ),
        (
            "  \"group\": [{\"name\": \"g\", \"objects\": [\n    {\"shape\": \"sphere\", \"radius\": -1}]}]",
            "s.json:4:35: key `group[0].objects[0].radius`: must be > 0 (got -1)",
        ),
        // Missing keys: at the enclosing object.
        (
            "  \"object\": [\n    {\"shape\": \"sphere\", \"radius\": 1},\n    {\"shape\": \"sphere\"}]",
            "s.json:5:5: key `object[1].radius`: missing: shape `sphere` needs it",
        ),
        (
            "  \"light\": [{\"kind\": \"point\", \"intensity\": [1, 1, 1]}]",
            "s.json:3:13: key `light[0].position`: missing: point lights need it",
        ),
        (
            "  \"object\": [{\"shape\": \"quadric\", \"matrix\": [1, 0], \"bounds\": {\"min\": [0, 0, 0]}}]",
            "s.json:3:63: key `object[0].bounds.max`: missing field `max`",
        ),
        // Variables: at the reference.
        (
            "  \"vars\": {\"r\": 1},\n  \"object\": [{\"shape\": \"sphere\", \"radius\": \"$q\"}]",
            "s.json:4:44: key `$q`: undefined variable (known: r)",
        ),
        (
            "  \"vars\": {\"r\": -2},\n  \"object\": [{\"shape\": \"sphere\", \"radius\": \"$r\"}]",
            "s.json:4:44: key `object[0].radius`: must be > 0 (got -2) (from the variable \"$r\")",
        ),
        // What TOML has no form of, and what is not JSON.
        (
            "  \"object\": [{\"shape\": \"sphere\", \"radius\": null}]",
            "s.json:3:44: key `object[0].radius`: `null` is not a value (leave the key out for its default)",
        ),
        (
            "  \"film\": {\"width\": 8, \"width\": 9}",
            "s.json:3:24: duplicate key `width`",
        ),
        (
            "  \"object\": [{\"shape\": \"sphere\" \"radius\": 1}]",
            "s.json:3:32: expected comma",
        ),
        (
            "  \"film\": {\"width\": 8,}",
            "s.json:3:22: trailing commas are not allowed",
        ),
    ];
    let wrong: Vec<String> = cases
        .iter()
        .filter_map(|(rest, want)| {
            let got = error(&with_camera(rest), &[]);
            (got != *want).then(|| format!("{rest}\n  got:  {got}\n  want: {want}"))
        })
        .collect();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // The root object's own problems point at it.
    assert_eq!(
        error("\n  {\"film\": {}}", &[]),
        "s.json:2:3: key `camera`: missing field `camera`"
    );
    assert_eq!(
        error(
            "{\"camera\": {\"kind\": \"orthographic\", \"eye\": [0, 0, 1], \"look_at\": [0, 0, 0]}}",
            &[]
        ),
        "s.json:1:12: key `camera.height`: missing: orthographic cameras need it"
    );
    assert_eq!(
        error("[]", &[]),
        "s.json:1:1: a scene is a JSON object (`{ … }`)"
    );
    // A command-line value that does not fit is reported at its reference in the file.
    let text = with_camera(
        "  \"vars\": {\"r\": 1},\n  \"object\": [{\"shape\": \"sphere\", \"radius\": \"$r\"}]",
    );
    assert_eq!(
        error(&text, &[("r", "wide")]),
        "s.json:4:44: key `object[0].radius`: invalid type: string \"wide\", expected a number (from the variable \"$r\")"
    );
    assert_eq!(error(&text, &[("r", "0.5")]), "compiled");
}

#[test]
fn a_json_file_on_disk_is_read_as_json() {
    let dir = std::env::temp_dir().join(format!("raycast-json-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.JSON");
    std::fs::write(
        &path,
        with_camera("  \"object\": [{\"shape\": \"sphere\", \"radius\": 0}]"),
    )
    .unwrap();
    let e = Scene::load(&path).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}:3:44: key `object[0].radius`: must be > 0 (got 0)",
            path.display()
        )
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Pieces a mutation may insert: JSON punctuation, extreme numbers, keys and values.
const PIECES: [&str; 20] = [
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "\\",
    "null",
    "true",
    "-",
    "1e39",
    "0",
    "-1",
    "nan",
    "\"$x\"",
    "\"vars\": {\"x\": 1},",
    "\"shape\": \"mesh\",",
    "{\"a\": 1}",
    "\"\\u00",
];

/// A located error names the file, on one line.
fn check(result: Result<Scene, SceneError>) {
    if let Err(e) = result {
        let text = e.to_string();
        assert!(text.starts_with("fuzz.json:"), "{text}");
        assert!(!text.contains('\n'), "one line: {text:?}");
    }
}

const QUADRICS_JSON: &str = include_str!("../../../scenes/quadrics.json");

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mutated_json_scenes_never_panic(
        scene in 0..2usize,
        edits in proptest::collection::vec(edit(), 1..6),
    ) {
        let text = [QUADRICS_JSON, GROUPS_JSON][scene];
        check(Scene::parse(&apply(text, &edits, &PIECES), "fuzz.json", &scenes()));
    }

    #[test]
    fn random_bytes_as_json_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        check(Scene::parse(&String::from_utf8_lossy(&bytes), "fuzz.json", &scenes()));
    }
}
