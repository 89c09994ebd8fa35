//! Wavefront OBJ and MTL through `tobj` (OBJ spec: Wavefront Advanced Visualizer
//! appendix B1; MTL: appendix B2, with the `Pm`/`Pr` PBR extension of Exocortex/Blender).
//!
//! `tobj` is asked for one index per vertex (`single_index`: a vertex is a distinct
//! `v/vt/vn` triple) and fan-triangulated polygons; points and lines are dropped.

use super::{load_error, material_name, read};
use crate::{
    LoadedFile, MeshData, MeshError, MeshInstance, MtlMaterial, SurfaceMaterial, TextureRef,
    TextureSource, UvOrigin,
};
use glam::{Vec2, Vec3A};
use raycast_core::Transform;
use std::cell::RefCell;
use std::io::BufReader;
use std::path::{Path, PathBuf};

/// What `tobj` is asked for.
#[allow(
    clippy::needless_update,
    reason = "tobj's `merging` and `reordering` features add fields"
)]
fn options() -> tobj::LoadOptions {
    tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    }
}

/// Loads an OBJ file and the MTL files it names.
pub(super) fn load(path: &Path) -> Result<LoadedFile, MeshError> {
    let file = path.display().to_string();
    let bytes = read(path)?;
    let dir = path.parent().unwrap_or(Path::new(""));

    // MTL problems are remembered here: tobj only keeps an error code.
    let mtl_errors = RefCell::new(Vec::new());
    // Each library read, with how many materials it adds: tobj appends them in `mtllib`
    // order, so material `i` comes from the library whose running total first exceeds `i`.
    let libraries = RefCell::new(Vec::<(PathBuf, usize)>::new());
    let load_mtl = |name: &Path| {
        let mtl_path = dir.join(name);
        let parsed = std::fs::read(&mtl_path)
            .map_err(|_| tobj::LoadError::OpenFileFailed)
            .and_then(|b| tobj::load_mtl_buf(&mut BufReader::new(b.as_slice())));
        if let Ok((materials, _)) = &parsed {
            libraries
                .borrow_mut()
                .push((mtl_path.clone(), materials.len()));
        }
        if let Err(e) = &parsed {
            // A missing library is common in files from the wild: load without it.
            if !matches!(e, tobj::LoadError::OpenFileFailed) {
                mtl_errors
                    .borrow_mut()
                    .push(format!("{}: {e}", mtl_path.display()));
            }
        }
        parsed
    };
    check_indices(&bytes).map_err(|m| load_error(&file, m))?;
    // tobj indexes with unchecked arithmetic on indices far out of range (checked above);
    // should another input find a panic there, it becomes an error for this file.
    let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut BufReader::new(bytes.as_slice()), &options(), load_mtl)
    }));
    let (models, materials) = match parsed {
        Ok(Ok(ok)) => ok,
        Ok(Err(e)) => return Err(load_error(&file, e.to_string())),
        Err(_) => {
            return Err(load_error(
                &file,
                "malformed OBJ (the parser gave up on an index)",
            ));
        }
    };
    if let Some(e) = mtl_errors.into_inner().into_iter().next() {
        return Err(load_error(&file, format!("material library {e}")));
    }
    let libraries = libraries.into_inner();
    let library_of = |i: usize| {
        let mut end = 0;
        libraries
            .iter()
            .find(|(_, n)| {
                end += n;
                i < end
            })
            .map_or_else(|| path.to_path_buf(), |(p, _)| p.clone())
    };
    let materials: Vec<SurfaceMaterial> = materials
        .unwrap_or_default()
        .iter()
        .enumerate()
        .map(|(i, m)| material(m, i, &library_of(i)))
        .collect();

    let mut meshes = Vec::with_capacity(models.len());
    for model in models {
        if let Some(mesh) = mesh(model, &file)? {
            meshes.push(mesh);
        }
    }
    let instances = (0..meshes.len())
        .map(|mesh| MeshInstance {
            mesh,
            transform: Transform::IDENTITY,
        })
        .collect();
    Ok(LoadedFile {
        meshes,
        materials,
        instances,
        cameras: Vec::new(),
        lights: Vec::new(),
        uv_origin: UvOrigin::BottomLeft,
    })
}

/// Rejects face, line and point indices that refer to no element, naming the line: `0`,
/// relative indices reaching before the first element, absolute ones past the last. tobj
/// would compute such indices with overflowing arithmetic.
fn check_indices(bytes: &[u8]) -> Result<(), String> {
    let text = String::from_utf8_lossy(bytes);
    // Absolute indices may refer forward, so they are checked against the totals.
    let mut total = [0i64; 3];
    for line in text.lines() {
        match line.split_whitespace().next() {
            Some("v") => total[0] += 1,
            Some("vt") => total[1] += 1,
            Some("vn") => total[2] += 1,
            _ => {}
        }
    }
    const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    let mut seen = [0i64; 3];
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => seen[0] += 1,
            Some("vt") => seen[1] += 1,
            Some("vn") => seen[2] += 1,
            Some("f" | "l" | "p") => {
                for word in words {
                    for (k, part) in word.split('/').enumerate().take(3) {
                        // Unparsable parts are tobj's to report.
                        let Ok(i) = part.parse::<i64>() else { continue };
                        let ok = if i < 0 {
                            -i <= seen[k]
                        } else {
                            i >= 1 && i <= total[k]
                        };
                        if !ok {
                            let have = if i < 0 { seen[k] } else { total[k] };
                            return Err(format!(
                                "line {}: {} index {i} is out of range ({have} defined)",
                                n + 1,
                                KINDS[k]
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// One tobj model as [`MeshData`]; `None` for a group without faces.
fn mesh(model: tobj::Model, file: &str) -> Result<Option<MeshData>, MeshError> {
    let m = model.mesh;
    if m.indices.is_empty() {
        return Ok(None);
    }
    if !m.indices.len().is_multiple_of(3) || !m.positions.len().is_multiple_of(3) {
        return Err(load_error(
            file,
            format!("object `{}`: faces did not triangulate", model.name),
        ));
    }
    let count = m.positions.len() / 3;
    let positions = m
        .positions
        .chunks_exact(3)
        .map(|p| Vec3A::new(p[0], p[1], p[2]))
        .collect();
    let indices = m
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    // Faces that give some vertices a normal (or uv) and others none leave tobj's arrays
    // shorter than the positions: such partial attributes are dropped.
    let normals = (m.normals.len() == 3 * count).then(|| {
        m.normals
            .chunks_exact(3)
            .map(|n| Vec3A::new(n[0], n[1], n[2]))
            .collect()
    });
    let uvs = (m.texcoords.len() == 2 * count).then(|| {
        m.texcoords
            .chunks_exact(2)
            .map(|t| Vec2::new(t[0], t[1]))
            .collect()
    });
    Ok(Some(MeshData {
        name: model.name,
        positions,
        indices,
        normals,
        uvs,
        material: m.material_id,
    }))
}

/// An MTL material of library `mtl` as its statements: `Kd`, `Ks`, `Ns`, `Ke`, `map_Kd`,
/// and `Pm`/`Pr` when they parse as numbers.
fn material(m: &tobj::Material, index: usize, mtl: &Path) -> SurfaceMaterial {
    let param = |key: &str| {
        m.unknown_param
            .get(key)
            .and_then(|v| v.trim().parse::<f32>().ok())
    };
    SurfaceMaterial::Mtl(MtlMaterial {
        name: material_name(Some(m.name.as_str()).filter(|n| !n.is_empty()), index),
        kd: m.diffuse,
        ks: m.specular,
        ns: m.shininess,
        ke: m.emissive,
        pm: param("Pm"),
        pr: param("Pr"),
        map_kd: m
            .diffuse_texture
            .as_deref()
            .and_then(map_file_name)
            .map(|name| TextureRef {
                source: TextureSource::File(mtl.parent().unwrap_or(Path::new("")).join(name)),
                referrer: mtl.to_path_buf(),
            }),
    })
}

/// The file name of a texture map statement's arguments (`-s 2 2 1 wood.png` → `wood.png`):
/// the options of MTL appendix B2 ("Texture map statements") are skipped, the rest is the
/// name, spaces and all; Windows separators become `/`. `None` when no name is left.
fn map_file_name(args: &str) -> Option<String> {
    // Options and how many arguments each takes; `-o`, `-s`, `-t` take one to three numbers.
    const FIXED: [(&str, usize); 9] = [
        ("-blendu", 1),
        ("-blendv", 1),
        ("-cc", 1),
        ("-clamp", 1),
        ("-mm", 2),
        ("-texres", 1),
        ("-bm", 1),
        ("-imfchan", 1),
        ("-boost", 1),
    ];
    let mut words = args.split_whitespace().peekable();
    let mut rest = Vec::new();
    while let Some(w) = words.next() {
        if !rest.is_empty() {
            rest.push(w);
        } else if let Some(&(_, n)) = FIXED.iter().find(|(o, _)| *o == w) {
            for _ in 0..n {
                words.next();
            }
        } else if matches!(w, "-o" | "-s" | "-t") {
            for _ in 0..3 {
                if words.next_if(|a| a.parse::<f32>().is_ok()).is_none() {
                    break;
                }
            }
        } else {
            rest.push(w);
        }
    }
    (!rest.is_empty()).then(|| rest.join(" ").replace('\\', "/"))
}

#[cfg(test)]
mod tests {
    use super::map_file_name;

    #[test]
    fn map_statements_yield_the_file_name() {
        assert_eq!(map_file_name("wood.png").as_deref(), Some("wood.png"));
        assert_eq!(
            map_file_name("-s 2 2 1 -o 0.5 -bm 0.3 -clamp on my wood.png").as_deref(),
            Some("my wood.png")
        );
        assert_eq!(
            map_file_name("-s 2 tex\\a.jpg").as_deref(),
            Some("tex/a.jpg")
        );
        assert_eq!(map_file_name("-mm 0 1"), None);
    }
}
