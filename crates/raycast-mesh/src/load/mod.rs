//! Mesh file loaders: Wavefront OBJ/MTL (through `tobj`, feature `obj`), glTF 2.0
//! (`.gltf` with external or data-URI buffers, and binary `.glb`, through `gltf`, feature
//! `gltf`) and Stanford PLY (ASCII and binary, through `ply-rs-bw`, feature `ply`).
//! [`load_file`] dispatches on the extension.
//!
//! Sources: the Wavefront OBJ and MTL specifications (Wavefront Advanced Visualizer
//! appendices B1 and B2), Greg Turk's PLY polygon file format and the Khronos glTF 2.0 specification (§3.6 buffers and
//! accessors, §3.5 node hierarchy `world = parent · local`, §3.8 cameras, §3.9 materials).
//!
//! Every mesh that leaves a loader has passed
//! [`MeshData::validate`](crate::MeshData::validate): at least one triangle, finite
//! vertices, indices in range (and finite normals and uvs). Malformed files fail with a
//! [`MeshError`] that names the file and the problem; no input makes a loader panic.
//!
//! Loaders hand over what the file says and leave its meaning to the caller: materials as
//! the format states them ([`SurfaceMaterial::Mtl`](crate::SurfaceMaterial::Mtl) with MTL's `Kd`, `Ks`, `Ns`, `Ke`,
//! `map_Kd`; [`SurfaceMaterial::Gltf`](crate::SurfaceMaterial::Gltf) with glTF's metallic-roughness factors), cameras as
//! a node transform and the file's projection parameters
//! ([`LoadedCamera`](crate::LoadedCamera)), `KHR_lights_punctual` lights with the file's
//! units ([`PunctualLight`](crate::PunctualLight)). `raycast-scene` turns them into render
//! materials, cameras and lights.

#[cfg(feature = "gltf")]
mod gltf;
#[cfg(feature = "obj")]
mod obj;
#[cfg(feature = "ply")]
mod ply;

use crate::{LoadedFile, MeshError};
use std::path::Path;

/// Loads every mesh, material, placement and camera in the file at `path`, choosing the
/// format by extension (`.obj`, `.gltf`, `.glb`, `.ply`, case-insensitive).
///
/// OBJ: polygons are triangulated (as fans), every object/group (and every material change
/// inside one) becomes its own [`MeshData`](crate::MeshData), placed once with the
/// identity; materials come from the `mtllib` files beside it (a missing MTL file leaves
/// the meshes without materials, a malformed one is an error); groups without faces are
/// skipped. glTF: every triangle primitive becomes a
/// [`MeshData`](crate::MeshData), the default scene's node tree is flattened into one
/// [`MeshInstance`](crate::MeshInstance) per placement, cameras become
/// [`LoadedCamera`](crate::LoadedCamera)s and `KHR_lights_punctual` lights
/// [`PunctualLight`](crate::PunctualLight)s, each with its node's world transform. PLY:
/// the `vertex` element's positions (and normals and uvs when every vertex has them), the
/// `face` element's polygons triangulated as fans, one mesh placed once, no materials.
///
/// Normals and uvs are kept as the file stores them ([`LoadedFile::uv_origin`](crate::LoadedFile)
/// says where the format puts uv `(0, 0)`: glTF at the top-left corner of the image, OBJ at
/// the bottom-left). Base-colour textures (MTL `map_Kd`, glTF `baseColorTexture`) are handed
/// over as [`TextureRef`](crate::TextureRef)s, a path or the encoded bytes, not decoded;
/// a glTF primitive's uvs are the set its base-colour texture reads (`texCoord`).
///
/// ```
/// # #[cfg(feature = "gltf")] {
/// use std::path::Path;
/// let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
/// let file = raycast_mesh::load_file(&dir.join("quad.gltf")).unwrap();
/// assert_eq!(file.meshes[0].indices, [[0, 1, 2], [0, 2, 3]]);
/// assert_eq!(file.instances.len(), 1);
/// let err = raycast_mesh::load_file(&dir.join("bad_index.gltf")).unwrap_err();
/// assert!(err.to_string().contains("bad_index.gltf"));
/// # }
/// ```
///
/// # Errors
/// [`MeshError::Io`] when the file cannot be read, [`MeshError::UnknownFormat`] for another
/// extension, [`MeshError::FeatureDisabled`] when the format's loader is compiled out,
/// [`MeshError::Load`] for a file that does not parse, and the validation errors of
/// [`MeshData::validate`](crate::MeshData::validate) for bad geometry. Each names the file.
pub fn load_file(path: &Path) -> Result<LoadedFile, MeshError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let file = || path.display().to_string();
    let loaded = match ext.as_deref() {
        #[cfg(feature = "obj")]
        Some("obj") => obj::load(path),
        #[cfg(not(feature = "obj"))]
        Some("obj") => Err(MeshError::FeatureDisabled {
            file: file(),
            feature: "obj",
        }),
        #[cfg(feature = "gltf")]
        Some("gltf" | "glb") => gltf::load(path),
        #[cfg(not(feature = "gltf"))]
        Some("gltf" | "glb") => Err(MeshError::FeatureDisabled {
            file: file(),
            feature: "gltf",
        }),
        #[cfg(feature = "ply")]
        Some("ply") => ply::load(path),
        #[cfg(not(feature = "ply"))]
        Some("ply") => Err(MeshError::FeatureDisabled {
            file: file(),
            feature: "ply",
        }),
        _ => Err(MeshError::UnknownFormat { file: file() }),
    };
    finish(loaded?, &file())
}

/// The checks every loader's output passes before it is returned.
fn finish(loaded: LoadedFile, file: &str) -> Result<LoadedFile, MeshError> {
    if loaded.meshes.is_empty() {
        return Err(load_error(file, "the file holds no triangle mesh"));
    }
    for mesh in &loaded.meshes {
        mesh.validate(file)?;
        // Attributes feed shading: a NaN there is as wrong as in a position.
        let normal = mesh
            .normals
            .iter()
            .flatten()
            .position(|n| !n.is_finite())
            .map(|i| ("normal", i));
        let uv = mesh
            .uvs
            .iter()
            .flatten()
            .position(|t| !t.is_finite())
            .map(|i| ("uv", i));
        if let Some((what, i)) = normal.or(uv) {
            return Err(load_error(
                file,
                format!("mesh `{}` {what} {i} is not finite", mesh.name),
            ));
        }
        if let Some(m) = mesh.material.filter(|&m| m >= loaded.materials.len()) {
            return Err(load_error(
                file,
                format!(
                    "mesh `{}` uses material {m}, which does not exist",
                    mesh.name
                ),
            ));
        }
    }
    if let Some(i) = loaded
        .instances
        .iter()
        .find(|i| i.mesh >= loaded.meshes.len())
    {
        return Err(load_error(
            file,
            format!("an instance places mesh {}, which does not exist", i.mesh),
        ));
    }
    Ok(loaded)
}

/// A [`MeshError::Load`] for `file`.
fn load_error(file: &str, message: impl Into<String>) -> MeshError {
    MeshError::Load {
        file: file.to_owned(),
        message: message.into(),
    }
}

/// Reads the whole file, naming it in the error.
#[cfg(any(feature = "obj", feature = "gltf", feature = "ply"))]
fn read(path: &Path) -> Result<Vec<u8>, MeshError> {
    std::fs::read(path).map_err(|source| MeshError::Io {
        file: path.display().to_string(),
        source,
    })
}

/// `name`, or `material{index}` for a material the file leaves unnamed.
#[cfg(any(feature = "obj", feature = "gltf"))]
fn material_name(name: Option<&str>, index: usize) -> String {
    name.map_or_else(|| format!("material{index}"), str::to_owned)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_extensions_and_missing_files_name_the_file() {
        let e = load_file(Path::new("model.stl")).unwrap_err();
        assert!(
            matches!(e, MeshError::UnknownFormat { .. }) && e.to_string().contains("model.stl"),
            "{e}"
        );
        let e = load_file(Path::new("no_such_dir/none")).unwrap_err();
        assert!(matches!(e, MeshError::UnknownFormat { .. }), "{e}");
        #[cfg(feature = "obj")]
        {
            let e = load_file(Path::new("no_such_dir/missing.OBJ")).unwrap_err();
            assert!(
                matches!(e, MeshError::Io { .. }) && e.to_string().contains("missing.OBJ"),
                "{e}"
            );
        }
    }

    #[test]
    fn compiled_out_formats_say_which_feature() {
        let check = |name: &str, feature: &str| {
            let e = load_file(Path::new(name)).unwrap_err();
            assert!(
                matches!(e, MeshError::FeatureDisabled { feature: f, .. } if f == feature),
                "{e}"
            );
            assert!(
                e.to_string().contains(name) && e.to_string().contains(feature),
                "{e}"
            );
        };
        // With the feature on, the same names reach the loader, which names the missing
        // file: the test checks something under every feature set (CI also runs the library
        // tests without default features, where the first branch runs).
        let loads = |name: &str| {
            let e = load_file(Path::new(name)).unwrap_err();
            assert!(
                !matches!(e, MeshError::FeatureDisabled { .. }) && e.to_string().contains(name),
                "{e}"
            );
        };
        if cfg!(not(feature = "obj")) {
            check("a.obj", "obj");
        } else {
            loads("no_such_dir/a.obj");
        }
        if cfg!(not(feature = "gltf")) {
            check("a.glb", "gltf");
            check("a.gltf", "gltf");
        } else {
            loads("no_such_dir/a.glb");
            loads("no_such_dir/a.gltf");
        }
        if cfg!(not(feature = "ply")) {
            check("a.ply", "ply");
        } else {
            loads("no_such_dir/a.ply");
        }
    }
}
