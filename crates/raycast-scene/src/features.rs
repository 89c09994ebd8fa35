//! What each Cargo feature of this crate adds to the scene format, and the located error
//! a scene gets when it uses a feature this build was compiled without (`csg` nodes,
//! `shape = "fluid"`, `.obj` and `.gltf`/`.glb` mesh files, EXR environment maps): the
//! description still parses, so the error can point at the key and name the feature
//! (`Ctx::feature_off`; `crate::csg` and `crate::fluid` raise it).

/// A CSG node's count of the queries it could not answer.
#[cfg(feature = "csg")]
pub(crate) type CsgCounter = raycast_csg::IncompleteRays;

/// Without the `csg` feature no node exists, so none counts anything.
#[cfg(not(feature = "csg"))]
#[derive(Clone, Debug)]
pub(crate) struct CsgCounter;

#[cfg(not(feature = "csg"))]
impl CsgCounter {
    pub(crate) const fn get(&self) -> u64 {
        0
    }
}

/// The problem text for `what` (plural: "fluid objects") in a build without `feature`.
pub(crate) fn missing(what: &str, feature: &str) -> String {
    format!(
        "{what} need the `{feature}` feature, which this build of raycast was compiled \
         without (enable the `{feature}` feature of `raycast` or `raycast-scene`)"
    )
}

/// The scene at `path`, or `None` when it uses a feature this build was compiled without:
/// then the error must name that feature, and the feature must indeed be off. For tests
/// that walk the shipped scenes under every feature set.
#[cfg(test)]
pub(crate) fn load_if_built(path: &std::path::Path) -> Option<crate::Scene> {
    let e = match crate::Scene::load(path) {
        Ok(s) => return Some(s),
        Err(e) => e.to_string(),
    };
    let off = [
        ("obj", cfg!(feature = "obj")),
        ("gltf", cfg!(feature = "gltf")),
        ("ply", cfg!(feature = "ply")),
        ("csg", cfg!(feature = "csg")),
        ("fluid", cfg!(feature = "fluid")),
        ("exr", cfg!(feature = "exr")),
    ]
    .into_iter()
    .filter(|&(_, on)| !on)
    .any(|(f, _)| e.contains(&format!("need the `{f}` feature, which this build")));
    assert!(off, "{}: {e}", path.display());
    None
}

#[cfg(test)]
mod tests {
    use crate::Scene;
    use std::path::Path;

    const CAMERA: &str = "[camera]\neye = [0.0, 1.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n";

    fn parse(toml: &str) -> Result<Scene, String> {
        Scene::parse(
            &format!("{CAMERA}{toml}"),
            "s.toml",
            Path::new("no_such_dir"),
        )
        .map_err(|e| e.to_string())
    }

    /// `off` is the error of a build without `feature`, located and naming it; with the
    /// feature the scene gets past that point (`on` is what then happens).
    fn check(toml: &str, feature_on: bool, off: &str, on: impl FnOnce(Result<Scene, String>)) {
        let got = parse(toml);
        if feature_on {
            if let Err(e) = &got {
                assert!(!e.contains("feature, which this build"), "{e}");
            }
            on(got);
        } else {
            assert_eq!(got.err().as_deref(), Some(off), "{toml}");
        }
    }

    fn fails_with(needle: &str) -> impl FnOnce(Result<Scene, String>) + '_ {
        move |r| {
            let e = r
                .err()
                .unwrap_or_else(|| panic!("loads, expected {needle}"));
            assert!(e.contains(needle), "{e}");
        }
    }

    const HOW: &str = "which this build of raycast was compiled without (enable the";

    #[test]
    fn fluid_objects_need_the_fluid_feature() {
        check(
            "[[object]]\nshape = \"sphere\"\nradius = 1\n\
             [[object]]\nshape = \"fluid\"\nparticles = \"drops.txt\"\nradius = 0.1\n",
            cfg!(feature = "fluid"),
            &format!(
                "s.toml:8:9: key `object[1]`: fluid objects need the `fluid` feature, {HOW} \
                 `fluid` feature of `raycast` or `raycast-scene`)"
            ),
            fails_with("drops.txt"),
        );
    }

    #[test]
    fn csg_nodes_need_the_csg_feature() {
        check(
            "[[object]]\ncsg = \"union\"\nleft = { shape = \"sphere\", radius = 1 }\n\
             right = { shape = \"sphere\", radius = 1, center = [0.5, 0, 0] }\n",
            cfg!(feature = "csg"),
            &format!(
                "s.toml:5:7: key `object[0]`: `csg` nodes need the `csg` feature, {HOW} \
                 `csg` feature of `raycast` or `raycast-scene`)"
            ),
            |r| assert_eq!(r.map(|s| s.objects.len()), Ok(1)),
        );
    }

    #[test]
    fn mesh_formats_need_their_features() {
        for (file, feature, name, on) in [
            ("a.obj", "obj", "OBJ", cfg!(feature = "obj")),
            ("a.gltf", "gltf", "glTF", cfg!(feature = "gltf")),
            ("a.glb", "gltf", "glTF", cfg!(feature = "gltf")),
            ("a.ply", "ply", "PLY", cfg!(feature = "ply")),
        ] {
            check(
                &format!("[[object]]\nshape = \"mesh\"\npath = \"{file}\"\n"),
                on,
                &format!(
                    "s.toml:6:8: key `object[0].path`: no_such_dir/{file}: {name} mesh files \
                     need the `{feature}` feature, {HOW} `{feature}` feature of `raycast` or \
                     `raycast-scene`)"
                ),
                fails_with("cannot read"),
            );
        }
    }

    #[test]
    fn exr_maps_need_the_exr_feature() {
        check(
            "[environment]\nmap = \"sky.exr\"\n",
            cfg!(feature = "exr"),
            &format!(
                "s.toml:5:7: key `environment.map`: EXR environment maps need the `exr` \
                 feature, {HOW} `exr` feature of `raycast` or `raycast-scene`)"
            ),
            fails_with("sky.exr"),
        );
    }
}
