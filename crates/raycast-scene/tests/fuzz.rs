//! The loader never panics: random bytes, and random mutations of the shipped scenes
//! (bytes deleted, inserted, replaced, numbers and keys swapped), either compile or fail
//! with a located error.

mod support;

use proptest::prelude::*;
use raycast_scene::{Scene, SceneError};
use std::path::Path;
use support::mutate::{apply, edit};

/// Small shipped scenes (the ones whose meshes and particle files load fast).
const SCENES: [(&str, &str); 4] = [
    (
        "one_sphere.toml",
        include_str!("../../../scenes/one_sphere.toml"),
    ),
    ("default.toml", include_str!("../../../scenes/default.toml")),
    ("csg.toml", include_str!("../../../scenes/csg.toml")),
    (
        "quadrics.toml",
        include_str!("../../../scenes/quadrics.toml"),
    ),
];

/// Pieces a mutation may insert: TOML punctuation, extreme numbers, keys and values of
/// the format.
const PIECES: [&str; 24] = [
    "=",
    "[",
    "]",
    "{",
    "}",
    ",",
    "\"",
    "\n",
    "[[object]]\n",
    "[[group]]\n",
    "nan",
    "inf",
    "-1",
    "0",
    "1e39",
    "-0.0",
    "1e-45",
    "\"$x\"",
    "shape = \"mesh\"",
    "instance = \"g\"",
    "csg = \"union\"",
    "radius = ",
    "transform = { scale = [0, 0, 0] }",
    "[vars]\nx = 1\n",
];

fn parse(text: &str) -> Result<Scene, SceneError> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    Scene::parse(text, "fuzz.toml", &dir)
}

/// A located error names the file; only a file that cannot be read has no place.
fn check(result: Result<Scene, SceneError>) {
    if let Err(e) = result {
        let text = e.to_string();
        assert!(text.starts_with("fuzz.toml:"), "{text}");
        assert!(!text.contains('\n'), "one line: {text:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        check(parse(&String::from_utf8_lossy(&bytes)));
    }

    #[test]
    fn mutated_scenes_never_panic(
        scene in 0..SCENES.len(),
        edits in proptest::collection::vec(edit(), 1..6),
    ) {
        check(parse(&apply(SCENES[scene].1, &edits, &PIECES)));
    }
}

/// pbrt-v4's punctuation, directives and extreme values, for mutations of the pbrt scene.
const PBRT_PIECES: [&str; 20] = [
    "\"",
    "[",
    "]",
    "#",
    "\n",
    "nan",
    "-inf",
    "1e39",
    "-1",
    "9223372036854775807",
    "AttributeBegin\n",
    "AttributeEnd\n",
    "ObjectBegin \"ball\"\n",
    "ObjectEnd\n",
    "ReverseOrientation\n",
    "Scale 1 1 -1\n",
    "WorldBegin\n",
    "\"float radius\" ",
    "\"integer indices\" [0 1 2]",
    "Include \"spheres.pbrt\"\n",
];

/// `scenes/pbrt/spheres.pbrt` as `fuzz.pbrt` (its include beside it): a located error
/// names it or the included file.
fn check_pbrt(text: &str) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/pbrt");
    if let Err(e) = Scene::parse(text, "fuzz.pbrt", &dir) {
        let text = e.to_string();
        let include = dir.join("spheres").display().to_string();
        assert!(
            text.starts_with("fuzz.pbrt:") || text.starts_with(&include),
            "{text}"
        );
        assert!(!text.contains('\n'), "one line: {text:?}");
    }
}

const PBRT: &str = include_str!("../../../scenes/pbrt/spheres.pbrt");

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mutated_pbrt_scenes_never_panic(edits in proptest::collection::vec(edit(), 1..6)) {
        check_pbrt(&apply(PBRT, &edits, &PBRT_PIECES));
    }
}

#[test]
fn the_unmutated_scenes_compile() {
    for (name, text) in SCENES {
        assert!(parse(text).is_ok(), "{name}");
    }
}
