//! The PLY loader on files each test writes (ASCII, binary little- and big-endian, and
//! malformed ones) and on `assets/bunny.ply`, which Mitsuba 3 wrote from `assets/bunny.obj`
//! (assets/README.md).
#![cfg(feature = "ply")]

use glam::{Vec2, Vec3A};
use raycast_mesh::{LoadedFile, MeshError, UvOrigin, load_file};
use std::path::PathBuf;

/// Writes `bytes` to a fresh file `name` in this test's own temporary folder.
fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("raycast-ply-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn load(name: &str, bytes: &[u8]) -> LoadedFile {
    load_file(&write(name, bytes)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The error for a file that must fail, checked to name the file and contain `needle`.
fn fails(name: &str, bytes: &[u8], needle: &str) -> MeshError {
    let e = load_file(&write(name, bytes)).expect_err(name);
    let text = e.to_string();
    assert!(text.contains(name), "error does not name {name}: {text}");
    assert!(
        text.contains(needle),
        "error for {name} lacks `{needle}`: {text}"
    );
    e
}

/// A unit square (a quad face) and a triangle above it, with normals and uvs.
const POSITIONS: [[f32; 3]; 5] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.5, 0.5, 1.0],
];
const FACES: [&[u32]; 2] = [&[0, 1, 2, 3], &[0, 1, 4]];

fn normal(i: usize) -> [f32; 3] {
    if i == 4 {
        [0.0, -1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    }
}

fn uv(i: usize) -> [f32; 2] {
    [POSITIONS[i][0], POSITIONS[i][1] * 0.5]
}

const ASCII: &str = "ply
format ascii 1.0
comment written by the test
element vertex 5
property float x
property float y
property float z
property float nx
property float ny
property float nz
property float u
property float v
element face 2
property list uchar int vertex_indices
end_header
0 0 0 0 0 1 0 0
1 0 0 0 0 1 1 0
1 1 0 0 0 1 1 0.5
0 1 0 0 0 1 0 0.5
0.5 0.5 1 0 -1 0 0.5 0.25
4 0 1 2 3
3 0 1 4
";

/// The same mesh as a binary body: positions as doubles, normals as floats, uvs as `s t`,
/// an extra `uchar red` property, face lists of `uchar uint` named `vertex_index`, and an
/// `edge` element the loader skips.
fn binary(big: bool) -> Vec<u8> {
    let order = if big { "big" } else { "little" };
    let mut out = format!(
        "ply\nformat binary_{order}_endian 1.0\nelement vertex 5\nproperty double x\n\
         property double y\nproperty double z\nproperty float nx\nproperty float ny\n\
         property float nz\nproperty uchar red\nproperty float s\nproperty float t\n\
         element face 2\nproperty list uchar uint vertex_index\nelement edge 1\n\
         property int vertex1\nproperty int vertex2\nend_header\n"
    )
    .into_bytes();
    let f64b = |x: f64| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    let f32b = |x: f32| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    let u32b = |x: u32| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    for (i, p) in POSITIONS.iter().enumerate() {
        for &c in p {
            out.extend(f64b(f64::from(c)));
        }
        for c in normal(i) {
            out.extend(f32b(c));
        }
        out.push(200);
        for c in uv(i) {
            out.extend(f32b(c));
        }
    }
    for face in FACES {
        out.push(face.len() as u8);
        for &i in face {
            out.extend(u32b(i));
        }
    }
    for i in [0_u32, 4] {
        out.extend(u32b(i));
    }
    out
}

fn check_square_and_triangle(file: &LoadedFile) {
    assert_eq!((file.meshes.len(), file.instances.len()), (1, 1));
    assert_eq!(file.uv_origin, UvOrigin::BottomLeft);
    let m = &file.meshes[0];
    // The quad as a fan from its first vertex, then the triangle.
    assert_eq!(m.indices, [[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
    let want: Vec<Vec3A> = POSITIONS.iter().map(|&p| Vec3A::from(p)).collect();
    assert_eq!(m.positions, want);
    let normals: Vec<Vec3A> = (0..5).map(|i| Vec3A::from(normal(i))).collect();
    assert_eq!(m.normals.as_deref(), Some(&normals[..]));
    let uvs: Vec<Vec2> = (0..5).map(|i| Vec2::from(uv(i))).collect();
    assert_eq!(m.uvs.as_deref(), Some(&uvs[..]));
    assert!(file.materials.is_empty() && m.material.is_none());
}

#[test]
fn ascii_and_both_binary_orders_read_the_same_mesh() {
    check_square_and_triangle(&load("square.ply", ASCII.as_bytes()));
    check_square_and_triangle(&load("square_le.ply", &binary(false)));
    check_square_and_triangle(&load("square_be.PLY", &binary(true)));
}

#[test]
fn vertices_without_normals_or_uvs_leave_them_out() {
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                property float z\nproperty float nx\nelement face 1\n\
                property list uchar int vertex_indices\nend_header\n\
                0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n";
    let file = load("bare.ply", text.as_bytes());
    let m = &file.meshes[0];
    assert_eq!(m.indices, [[0, 1, 2]]);
    // `nx` alone is not a normal.
    assert!(m.normals.is_none() && m.uvs.is_none());
}

#[test]
fn malformed_files_fail_with_errors_naming_the_file_and_the_problem() {
    let head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                property float z\n";
    let faces = |n: usize| format!("element face {n}\nproperty list uchar int vertex_indices\n");
    let verts = "0 0 0\n1 0 0\n0 1 0\n";
    let bad_index = format!("{head}{}end_header\n{verts}3 0 1 7\n", faces(1));
    let e = fails(
        "bad_index.ply",
        bad_index.as_bytes(),
        "face 0 uses vertex 7",
    );
    assert!(e.to_string().contains("only 3"), "{e}");
    let short = format!("{head}{}end_header\n{verts}3 0 1 2\n2 0 1\n", faces(2));
    fails("short_face.ply", short.as_bytes(), "face 1 has 2 vertices");
    let negative = format!("{head}{}end_header\n{verts}3 0 -1 2\n", faces(1));
    fails("negative.ply", negative.as_bytes(), "not a list of indices");
    let no_faces = format!("{head}{}end_header\n{verts}", faces(0));
    fails("no_faces.ply", no_faces.as_bytes(), "no faces");
    let only_points = format!("{head}end_header\n{verts}");
    fails("points.ply", only_points.as_bytes(), "no faces");
    let no_z = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
                element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0\n";
    fails("no_z.ply", no_z.as_bytes(), "vertex 0 lacks");
    fails(
        "not_ply.ply",
        b"solid cube\nfacet normal 0 0 1\n",
        "invalid PLY",
    );
    let truncated = format!("{head}{}end_header\n{verts}", faces(1));
    fails("truncated.ply", truncated.as_bytes(), "invalid PLY");
    // A NaN coordinate (binary, so no text form is involved) is the validator's error.
    let mut nan = binary(false);
    // The body: 5 vertices of 45 bytes, faces of 17 and 13 bytes, one 8-byte edge.
    let body = nan.len() - (5 * 45 + 17 + 13 + 8);
    nan[body + 8..body + 16].copy_from_slice(&f64::NAN.to_le_bytes());
    let e = fails("nan.ply", &nan, "vertex 0 is not finite");
    assert!(
        matches!(e, MeshError::NonFiniteVertex { vertex: 0, .. }),
        "{e}"
    );
    let e = load_file(std::path::Path::new("no_such_dir/missing.ply")).unwrap_err();
    assert!(matches!(e, MeshError::Io { .. }) && e.to_string().contains("missing.ply"));
}

#[test]
fn truncated_copies_never_panic() {
    let good = binary(true);
    let mut failed = 0;
    for cut in (0..good.len()).step_by(7) {
        let name = format!("cut{cut}.ply");
        if load_file(&write(&name, &good[..cut])).is_err() {
            failed += 1;
        }
    }
    // Every cut loses part of the body (the last one its final edge).
    assert_eq!(failed, good.len().div_ceil(7));
}

#[test]
fn mitsubas_bunny_matches_the_obj_it_was_written_from() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
    let ply = load_file(&root.join("bunny.ply")).unwrap();
    let obj_path = root.join("bunny.obj");
    let text = std::fs::read_to_string(obj_path).unwrap();
    let obj_positions: Vec<Vec3A> = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let c: Vec<f32> = l.split_whitespace().map(|w| w.parse().unwrap()).collect();
            Vec3A::new(c[0], c[1], c[2])
        })
        .collect();
    let obj_faces: Vec<[u32; 3]> = text
        .lines()
        .filter_map(|l| l.strip_prefix("f "))
        .map(|l| {
            let i: Vec<u32> = l
                .split_whitespace()
                .map(|w| w.split('/').next().unwrap().parse::<u32>().unwrap() - 1)
                .collect();
            [i[0], i[1], i[2]]
        })
        .collect();
    let m = &ply.meshes[0];
    assert_eq!((m.positions.len(), m.indices.len()), (1839, 3674));
    // The same triangles in the same order, at the same points.
    for (a, b) in m.indices.iter().zip(&obj_faces) {
        for (&i, &j) in a.iter().zip(b) {
            let d = m.positions[i as usize] - obj_positions[j as usize];
            assert!(d.length() < 1e-6, "{d}");
        }
    }
    // Mitsuba stores the vertex normals it computed: unit length, one per vertex.
    let normals = m.normals.as_ref().expect("normals");
    assert!(normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-3));
}
