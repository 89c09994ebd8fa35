//! The loader never panics: random bytes, and random mutations of the shipped scenes
//! (bytes deleted, inserted, replaced, numbers and keys swapped), either compile or fail
//! with a located error.

use proptest::prelude::*;
use raycast_scene::{Scene, SceneError};
use std::path::Path;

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

#[derive(Clone, Debug)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, usize),
    Replace(usize, u8),
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut b = text.as_bytes().to_vec();
    for e in edits {
        let n = b.len().max(1);
        match *e {
            Edit::Delete(at, len) => {
                let at = at % n;
                let end = (at + len % 16).min(b.len());
                b.drain(at.min(b.len())..end);
            }
            Edit::Insert(at, piece) => {
                let at = (at % n).min(b.len());
                b.splice(at..at, PIECES[piece % PIECES.len()].bytes());
            }
            Edit::Replace(at, byte) => {
                if !b.is_empty() {
                    let at = at % b.len();
                    b[at] = byte;
                }
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<usize>()).prop_map(|(a, l)| Edit::Delete(a, l)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, p)| Edit::Insert(a, p)),
        (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Edit::Replace(a, b)),
    ]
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
        check(parse(&apply(SCENES[scene].1, &edits)));
    }
}

#[test]
fn the_unmutated_scenes_compile() {
    for (name, text) in SCENES {
        assert!(parse(text).is_ok(), "{name}");
    }
}
