//! Loader tests on the small files in `tests/data/` (see `make_gltf.py` there) and on
//! truncated and corrupted copies of them.
#![cfg(all(feature = "obj", feature = "gltf"))]

use glam::{Vec2, Vec3A};
use raycast_mesh::load_file;
use raycast_mesh::{
    CameraProjection, GltfMaterial, LoadedFile, MeshError, MtlMaterial, PunctualKind,
    SurfaceMaterial, TextureSource, UvOrigin,
};
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn load(name: &str) -> LoadedFile {
    load_file(&data(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The error for a file that must fail, checked to name the file and contain `needle`.
fn fails(name: &str, needle: &str) -> MeshError {
    let e = load_file(&data(name)).expect_err(name);
    let text = e.to_string();
    assert!(text.contains(name), "error does not name {name}: {text}");
    assert!(
        text.contains(needle),
        "error for {name} lacks `{needle}`: {text}"
    );
    e
}

fn close(a: Vec3A, b: Vec3A) -> bool {
    (a - b).length() < 1e-5
}

#[test]
fn obj_groups_materials_normals_uvs() {
    let f = load("cube.obj");
    assert_eq!(
        f.meshes.len(),
        2,
        "{:?}",
        f.meshes.iter().map(|m| &m.name).collect::<Vec<_>>()
    );
    let (caps, sides) = (&f.meshes[0], &f.meshes[1]);
    assert_eq!(
        (caps.name.as_str(), sides.name.as_str()),
        ("bottom_top", "sides")
    );
    // Quads become two triangles each.
    assert_eq!((caps.indices.len(), sides.indices.len()), (4, 8));
    // One index per vertex: each corner of each face is its own v/vt/vn triple.
    assert_eq!(caps.positions.len(), 8);
    assert_eq!(caps.normals.as_ref().map(Vec::len), Some(8));
    assert_eq!(caps.uvs.as_ref().map(Vec::len), Some(8));
    // The bottom face's first corner is v1 with vt1 and vn1.
    let first = caps.indices[0][0] as usize;
    assert_eq!(caps.positions[first], Vec3A::ZERO);
    assert_eq!(caps.normals.as_ref().unwrap()[first], -Vec3A::Z);
    assert_eq!(caps.uvs.as_ref().unwrap()[first], Vec2::ZERO);
    // Every cap triangle lies in z = 0 or z = 1 and its normals agree with that.
    for t in &caps.indices {
        let z = caps.positions[t[0] as usize].z;
        assert!(t.iter().all(|&i| caps.positions[i as usize].z == z));
    }

    assert_eq!(f.materials.len(), 2);
    let mtl = |i: Option<usize>| match &f.materials[i.unwrap()] {
        SurfaceMaterial::Mtl(m) => m.clone(),
        other => panic!("not an MTL material: {other:?}"),
    };
    let (matte, shiny) = (mtl(caps.material), mtl(sides.material));
    // What the MTL file says, statement by statement; absent statements stay absent.
    assert_eq!(
        matte,
        MtlMaterial {
            name: "matte".into(),
            kd: Some([0.2, 0.4, 0.6]),
            ns: Some(0.0),
            ..MtlMaterial::default()
        }
    );
    assert_eq!(shiny.name, "shiny");
    assert_eq!(
        (shiny.kd, shiny.ks, shiny.ns, shiny.ke),
        (
            Some([0.9; 3]),
            Some([0.5; 3]),
            Some(200.0),
            Some([1.0, 2.0, 3.0])
        )
    );
    assert_eq!((shiny.pm, shiny.pr), (Some(1.0), Some(0.3)));
    // `map_Kd -s 2 2 1 textures\wood grain.png`: the name beside the MTL, not read here.
    let map = shiny.map_kd.as_ref().unwrap();
    assert_eq!(
        map.source,
        TextureSource::File(data("textures/wood grain.png"))
    );
    assert_eq!(map.referrer, data("cube.mtl"));
    assert_eq!(
        f.materials[sides.material.unwrap()].base_color_texture(),
        Some(map)
    );
    assert_eq!(f.uv_origin, UvOrigin::BottomLeft);

    assert_eq!(f.instances.len(), 2);
    assert!(
        f.instances
            .iter()
            .enumerate()
            .all(|(i, inst)| inst.mesh == i)
    );
    assert!(f.cameras.is_empty());
}

#[test]
fn obj_polygons_are_triangulated_and_lines_dropped() {
    let f = load("pentagon.obj");
    assert_eq!(f.meshes.len(), 1);
    let m = &f.meshes[0];
    assert_eq!(m.name, "pentagon");
    assert_eq!(m.indices.len(), 3);
    assert!(m.normals.is_none() && m.uvs.is_none() && m.material.is_none());
    // A fan: every triangle shares the first corner, which is v1 = (1, 0, 0).
    let hub = m.indices[0][0];
    assert!(m.indices.iter().all(|t| t[0] == hub));
    assert_eq!(m.positions[hub as usize], Vec3A::X);
    // The fan covers the pentagon's area, 5/2·sin(72°).
    let area: f32 = m
        .indices
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            0.5 * (b - a).cross(c - a).length()
        })
        .sum();
    assert!(
        (area - 2.5 * 72f32.to_radians().sin()).abs() < 1e-3,
        "{area}"
    );
}

#[test]
fn obj_partial_attributes_and_missing_mtl_still_load() {
    let f = load("partial_normals.obj");
    assert_eq!(f.meshes[0].indices.len(), 2);
    assert!(f.meshes[0].normals.is_none());
    let f = load("missing_mtl.obj");
    assert!(f.materials.is_empty() && f.meshes[0].material.is_none());
}

#[test]
fn obj_malformed_files_fail_with_named_errors() {
    fails(
        "bad_index.obj",
        "line 5: vertex index 9 is out of range (3 defined)",
    );
    assert!(matches!(
        fails("nan_vertex.obj", "not finite"),
        MeshError::NonFiniteVertex { vertex: 1, .. }
    ));
    assert!(matches!(
        fails("inf_vertex.obj", "not finite"),
        MeshError::NonFiniteVertex { vertex: 2, .. }
    ));
    fails("no_faces.obj", "no triangle mesh");
    fails("nan_normal.obj", "normal 1 is not finite");
    fails("bad_face.obj", "face");
    let e = fails("bad_mtl.obj", "bad.mtl");
    assert!(e.to_string().contains("material"), "{e}");
    fails(
        "huge_relative.obj",
        "line 6: texture coordinate index -4611686018427387904 is out of range",
    );
}

#[test]
fn gltf_external_buffer_hierarchy_material_camera() {
    let f = load("quad.gltf");
    assert_eq!(f.meshes.len(), 1);
    assert_eq!(f.uv_origin, UvOrigin::TopLeft);
    let m = &f.meshes[0];
    assert_eq!(m.name, "quad");
    assert_eq!(m.indices, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(m.positions[2], Vec3A::new(1.0, 1.0, 0.0));
    assert_eq!(m.normals.as_ref().unwrap(), &vec![Vec3A::Z; 4]);
    // Normalised u16 uvs: 65535 is 1.
    assert_eq!(m.uvs.as_ref().unwrap()[2], Vec2::ONE);

    // The file's metallic-roughness factors as written.
    assert_eq!(
        f.materials[m.material.unwrap()],
        SurfaceMaterial::Gltf(GltfMaterial {
            name: "red".into(),
            base_color_factor: [1.0, 0.0, 0.0, 1.0],
            metallic_factor: 0.5,
            roughness_factor: 0.25,
            emissive_factor: [0.0, 0.0, 0.5],
            base_color_texture: None,
        })
    );

    // parent (translate z 5) · child (scale 2): the corner (1, 1, 0) lands at (2, 2, 5).
    assert_eq!(f.instances.len(), 1);
    let xf = f.instances[0].transform;
    assert!(close(
        xf.point(Vec3A::new(1.0, 1.0, 0.0)),
        Vec3A::new(2.0, 2.0, 5.0)
    ));

    // Node "eye" (translate z 10) holds the camera: its world transform and the file's
    // projection parameters (no aspect ratio or zfar given).
    assert_eq!(f.cameras.len(), 1);
    let c = &f.cameras[0];
    assert!(close(
        c.transform.point(Vec3A::ZERO),
        Vec3A::new(0.0, 0.0, 10.0)
    ));
    assert!(close(c.transform.vector(-Vec3A::Z), -Vec3A::Z));
    assert_eq!(
        c.projection,
        CameraProjection::Perspective {
            yfov: 0.8,
            aspect_ratio: None,
            znear: 0.1,
            zfar: None
        }
    );
    assert!(f.lights.is_empty());
}

#[test]
fn gltf_punctual_lights_and_camera_parameters_as_written() {
    let f = load("lights.gltf");
    let c = &f.cameras[0];
    assert_eq!(
        c.projection,
        CameraProjection::Perspective {
            yfov: 0.8,
            aspect_ratio: Some(2.0),
            znear: 0.1,
            zfar: Some(50.0)
        }
    );
    // Pre-order from the scene's roots [parent, eye, bulb, spot]: the parent's children
    // [mesh, sun, bulb2] come first, in the order the file lists them.
    let names: Vec<Option<&str>> = f.lights.iter().map(|l| l.name.as_deref()).collect();
    assert_eq!(names, [None, Some("bulb"), Some("bulb"), None]);
    // bulb2 reuses light 0 at (0, 1, 0) under the parent's translation (0, 0, 5).
    assert!(close(
        f.lights[1].transform.point(Vec3A::ZERO),
        Vec3A::new(0.0, 1.0, 5.0)
    ));
    let (sun, bulb, spot) = (&f.lights[0], &f.lights[2], &f.lights[3]);
    // The extension's defaults: white, intensity 1, no range.
    assert_eq!(
        (sun.kind, sun.color, sun.intensity, sun.range),
        (PunctualKind::Directional, [1.0; 3], 1.0, None)
    );
    assert!(close(
        sun.transform.point(Vec3A::ZERO),
        Vec3A::new(0.0, 0.0, 5.0)
    ));
    assert_eq!(
        (bulb.kind, bulb.color, bulb.intensity, bulb.range),
        (PunctualKind::Point, [1.0, 0.5, 0.25], 20.0, Some(9.0))
    );
    assert!(close(
        bulb.transform.point(Vec3A::ZERO),
        Vec3A::new(1.0, 2.0, 3.0)
    ));
    assert_eq!(
        (spot.kind, spot.intensity),
        (
            PunctualKind::Spot {
                inner_cone_angle: 0.2,
                outer_cone_angle: 0.5
            },
            5.0
        )
    );
    // Rotated −90° about x: the local −z it shines along is world −y.
    assert!(close(spot.transform.vector(-Vec3A::Z), -Vec3A::Y));
}

#[test]
fn gltf_data_uri_u8_indices_fans_and_instances() {
    let f = load("quad_datauri.gltf");
    // Two primitives of one glTF mesh: indexed triangles and a non-indexed fan.
    assert_eq!(f.meshes.len(), 2);
    assert_eq!(
        (f.meshes[0].name.as_str(), f.meshes[1].name.as_str()),
        ("quad/0", "quad/1")
    );
    assert_eq!(f.meshes[0].indices, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(f.meshes[1].indices, vec![[0, 1, 2], [0, 2, 3]]);
    assert!(f.meshes[1].normals.is_none() && f.meshes[1].material.is_none());
    // Two nodes place both primitives: four instances.
    assert_eq!(f.instances.len(), 4);
    let mut meshes: Vec<usize> = f.instances.iter().map(|i| i.mesh).collect();
    meshes.sort_unstable();
    assert_eq!(meshes, vec![0, 0, 1, 1]);
    // Node "m": matrix = rotate 90° about z, then move 3 along x. Node "q": the quaternion.
    let by_matrix = f.instances[0].transform;
    assert!(close(by_matrix.point(Vec3A::X), Vec3A::new(3.0, 1.0, 0.0)));
    let by_quat = f.instances[3].transform;
    assert!(close(by_quat.point(Vec3A::X), Vec3A::Y));
}

#[test]
fn glb_u32_indices_sparse_and_orthographic_camera() {
    let f = load("quad.glb");
    let m = &f.meshes[0];
    assert_eq!(m.indices, vec![[0, 1, 2], [0, 2, 3]]);
    // The sparse accessor moves vertex 2 to (1, 1, 1) and leaves the others.
    assert_eq!(
        m.positions,
        vec![Vec3A::ZERO, Vec3A::X, Vec3A::ONE, Vec3A::Y]
    );
    assert_eq!(
        f.cameras[0].projection,
        CameraProjection::Orthographic {
            xmag: 4.0,
            ymag: 3.0,
            znear: 0.1,
            zfar: 100.0
        }
    );
}

#[test]
fn exported_bunny_glb_matches_the_obj() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
    let glb = load_file(&root.join("bunny.glb")).unwrap();
    let obj = load_file(&root.join("bunny.obj")).unwrap();
    let (g, o) = (&glb.meshes[0], &obj.meshes[0]);
    assert_eq!(
        (g.indices.len(), obj.meshes.len(), glb.meshes.len()),
        (3674, 1, 1)
    );
    assert_eq!(g.indices.len(), o.indices.len());
    // Same triangles in the same order (the OBJ has one index per position).
    for (a, b) in g.indices.iter().zip(&o.indices) {
        for (&i, &j) in a.iter().zip(b) {
            assert!(close(g.positions[i as usize], o.positions[j as usize]));
        }
    }
    assert_eq!(glb.instances.len(), 1);
    // assets/README.md: the small bunny is closed and manifold; the export kept it so.
    assert!(closed(g) && closed(o));
}

/// True when every directed edge appears once and its reverse once: a closed, consistently
/// wound surface (by position, since OBJ/glTF may split vertices at seams).
fn closed(m: &raycast_mesh::MeshData) -> bool {
    let key = |i: u32| m.positions[i as usize].to_array().map(f32::to_bits);
    let mut edges = std::collections::HashMap::new();
    for t in &m.indices {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *edges.entry((key(a), key(b))).or_insert(0) += 1;
        }
    }
    edges
        .iter()
        .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
}

#[test]
fn files_written_by_trimesh_load() {
    let f = load("trimesh_scene.gltf");
    assert_eq!(
        f.meshes
            .iter()
            .map(|m| (m.name.as_str(), m.indices.len()))
            .collect::<Vec<_>>(),
        [("box", 12), ("cyl", 48)]
    );
    assert!(f.meshes.iter().all(closed));
    assert_eq!(f.instances.len(), 2);
    // Node matrices: the box moved 5 along x, the cylinder turned 90° about x (z → −y).
    let place = |mesh: usize, p: Vec3A| {
        f.instances
            .iter()
            .find(|i| i.mesh == mesh)
            .unwrap()
            .transform
            .point(p)
    };
    assert!(close(
        place(0, Vec3A::new(0.5, 1.0, 1.5)),
        Vec3A::new(5.5, 1.0, 1.5)
    ));
    assert!(close(
        place(1, Vec3A::new(0.0, 0.0, 0.5)),
        Vec3A::new(0.0, -0.5, 0.0)
    ));

    let f = load("trimesh_box.obj");
    let m = &f.meshes[0];
    assert_eq!((m.indices.len(), m.positions.len()), (12, 8));
    assert!(closed(m));
    // Corner normals point out of the box: along the corner's own direction.
    let n = m.normals.as_ref().unwrap();
    assert!(
        m.positions
            .iter()
            .zip(n)
            .all(|(p, n)| p.normalize().dot(*n) > 0.5)
    );
}

#[test]
fn gltf_malformed_files_fail_with_named_errors() {
    assert!(matches!(
        fails("bad_index.gltf", "vertex 7"),
        MeshError::IndexOutOfRange {
            index: 7,
            count: 4,
            ..
        }
    ));
    assert!(matches!(
        fails("nan_vertex.gltf", "not finite"),
        MeshError::NonFiniteVertex { vertex: 1, .. }
    ));
    fails("short_buffer.gltf", "declares");
    fails("view_overflow.gltf", "past the end");
    fails("missing_bin.gltf", "not_here.bin");
    fails("cycle.gltf", "node");
    fails("required_ext.gltf", "extensionsRequired");
    fails("float_indices.gltf", "index accessor");
    fails("points.gltf", "no triangle mesh");
    fails("bad_json.gltf", "invalid glTF");
}

/// Truncated and byte-corrupted copies of every good file either load into meshes that
/// validate, or fail with an error naming the copy; none panics.
#[test]
fn truncated_and_corrupted_files_never_panic() {
    let dir = std::env::temp_dir().join(format!("raycast-mesh-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Siblings the good files refer to, copied intact so that each file is what breaks.
    for side in ["quad.bin", "cube.mtl"] {
        std::fs::copy(data(side), dir.join(side)).unwrap();
    }
    let mut rng = raycast_testkit::Rng::new(0x5EED);
    let (mut loaded, mut failed) = (0, 0);
    for name in [
        "cube.obj",
        "pentagon.obj",
        "quad.gltf",
        "quad_datauri.gltf",
        "quad.glb",
        "quad.bin",
    ] {
        let good = std::fs::read(data(name)).unwrap();
        // The .bin is broken under an intact quad.gltf.
        let (target, copy_name) = if name == "quad.bin" {
            ("quad.gltf", "quad.bin")
        } else {
            (name, name)
        };
        if name == "quad.bin" {
            std::fs::copy(data("quad.gltf"), dir.join("quad.gltf")).unwrap();
        }
        for case in 0..160 {
            let mut bytes = good.clone();
            match case % 4 {
                0 => bytes.truncate(rng.below(good.len())),
                1 => {
                    for _ in 0..1 + rng.below(4) {
                        let at = rng.below(bytes.len());
                        bytes[at] = rng.next_u32() as u8;
                    }
                }
                2 => {
                    // Digits and structure characters: corruption that still parses.
                    let at = rng.below(bytes.len());
                    bytes[at] = b"0123456789-.,/e"[rng.below(15)];
                }
                _ => {
                    let at = rng.below(bytes.len());
                    let len = rng.below(bytes.len() - at + 1);
                    bytes.drain(at..at + len);
                }
            }
            std::fs::write(dir.join(copy_name), &bytes).unwrap();
            let path = dir.join(target);
            match load_file(&path) {
                Ok(f) => {
                    loaded += 1;
                    for m in &f.meshes {
                        m.validate("fuzz").unwrap();
                        assert!(m.material.is_none_or(|i| i < f.materials.len()));
                    }
                    assert!(f.instances.iter().all(|i| i.mesh < f.meshes.len()));
                }
                Err(e) => {
                    failed += 1;
                    assert!(e.to_string().contains(target), "{e}");
                }
            }
        }
        if name == "quad.bin" {
            std::fs::write(dir.join("quad.bin"), &good).unwrap();
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    // Both outcomes happen: the corruption is neither always fatal nor always harmless.
    assert!(
        loaded > 50 && failed > 50,
        "loaded {loaded}, failed {failed}"
    );
}

/// A multi-object OBJ merged into one mesh: every object's triangles, indices shifted past
/// the earlier objects' vertices, and a BVH over all of them.
#[test]
fn a_multi_object_obj_merges_into_one_mesh() {
    let file = load("cube.obj");
    assert!(
        file.meshes.len() >= 2,
        "cube.obj has {} objects",
        file.meshes.len()
    );
    let merged = file.merged("cube.obj").unwrap();
    let tris: usize = file
        .instances
        .iter()
        .map(|i| file.meshes[i.mesh].indices.len())
        .sum();
    let verts: usize = file
        .instances
        .iter()
        .map(|i| file.meshes[i.mesh].positions.len())
        .sum();
    assert_eq!(
        (merged.indices.len(), merged.positions.len()),
        (tris, verts)
    );
    // The second part's first triangle points at its own vertices, after the first part's.
    let (a, b) = (
        &file.meshes[file.instances[0].mesh],
        &file.meshes[file.instances[1].mesh],
    );
    let shifted = b.indices[0].map(|i| i + a.positions.len() as u32);
    assert_eq!(merged.indices[a.indices.len()], shifted);
    assert_eq!(
        merged.positions[shifted[0] as usize],
        b.positions[b.indices[0][0] as usize]
    );
    let mesh = raycast_mesh::Mesh::new(merged, raycast_mesh::MeshOptions::default()).unwrap();
    assert_eq!(mesh.triangle_count(), tris);
    // Nothing placed: an error, not a panic.
    assert!(LoadedFile::default().merged("none").is_err());
}

/// Instances of a mesh built by hand, placed by `(mesh, transform)` pairs, sharing one mesh;
/// a batch of rays traced into a slice of hits equals the rays traced one by one.
#[test]
fn meshes_of_ones_own_are_placed_and_traced_in_batches() {
    use raycast_core::{Hit, Intersect, Interval, Pinhole, Ray, Transform};
    use raycast_mesh::{BatchError, BuildConfig, InstanceSet, Mesh, MeshData, MeshOptions};
    use std::sync::Arc;
    let quad = MeshData {
        positions: vec![
            Vec3A::new(-1.0, -1.0, 0.0),
            Vec3A::new(1.0, -1.0, 0.0),
            Vec3A::new(1.0, 1.0, 0.0),
            Vec3A::new(-1.0, 1.0, 0.0),
        ],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    };
    let mesh = Arc::new(Mesh::new(quad, MeshOptions::default()).unwrap());
    let right = Transform::translate(Vec3A::new(1.5, 0.0, 1.0)).unwrap();
    let set = InstanceSet::place(
        [(mesh.clone(), Transform::IDENTITY), (mesh, right)],
        &BuildConfig::default(),
    )
    .unwrap();
    assert_eq!((set.meshes().len(), set.instances().len()), (1, 2));
    assert_eq!(
        set.instances()[1],
        raycast_mesh::MeshInstance::new(0, right)
    );
    let cam = Pinhole::look_at(
        Vec3A::new(0.5, 0.0, -4.0),
        Vec3A::new(0.5, 0.0, 0.0),
        Vec3A::Y,
        60.0,
        48,
        32,
    )
    .unwrap();
    let rays: Vec<Ray> = cam.rays().collect();
    let mut hits = vec![None::<Hit>; rays.len()];
    raycast_mesh::trace_batch(&set, &rays, Interval::POSITIVE, &mut hits).unwrap();
    let one_by_one: Vec<Option<Hit>> = rays
        .iter()
        .map(|r| set.intersect(r, Interval::POSITIVE))
        .collect();
    assert_eq!(hits, one_by_one);
    // Both instances are seen, and some rays miss.
    assert!(
        hits.iter().flatten().any(|h| h.part == 0) && hits.iter().flatten().any(|h| h.part == 1)
    );
    assert!(hits.iter().any(Option::is_none));
    let mut short = vec![None; 3];
    assert_eq!(
        raycast_mesh::trace_batch(&set, &rays, Interval::POSITIVE, &mut short),
        Err(BatchError::LengthMismatch {
            rays: rays.len(),
            hits: 3
        })
    );
}
