//! The tables the reader writes for each plugin, printed as inline TOML (numbers rounded
//! to 6 decimals), and its own errors. Refresh with `UPDATE_EXPECT=1 cargo test -p
//! raycast-scene --lib mitsuba`.

use super::read;
use crate::tree::{Node, Value};
use expect_test::{Expect, expect};
use std::path::Path;

const SENSOR: &str = r#"<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="40"/><integer name="height" value="20"/></film></sensor>"#;

fn show(n: &Node<'_>) -> String {
    match &n.value {
        Value::Bool(b) => b.to_string(),
        Value::Int(i) => i.to_string(),
        Value::Float(x) => {
            let r = (x * 1e6).round() / 1e6;
            if r == 0.0 {
                "0".to_owned()
            } else {
                format!("{r}")
            }
        }
        Value::Str(s) => format!("{s:?}"),
        Value::Datetime(d) => d.clone(),
        Value::Array(items) => {
            format!(
                "[{}]",
                items.iter().map(show).collect::<Vec<_>>().join(", ")
            )
        }
        Value::Table(entries) => format!(
            "{{ {} }}",
            entries
                .iter()
                .map(|e| format!("{} = {}", e.key, show(&e.value)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The sections `keys` of the scene `body` (inside `<scene>`, after a sensor), one line
/// each (arrays one item a line), or the error.
fn tables(body: &str, keys: &[&str]) -> String {
    let text = format!("<scene version=\"3.0.0\">{SENSOR}{body}</scene>");
    match read(&text, "s.xml", Path::new("."), &[]) {
        Err(e) => e.to_string(),
        Ok(xml) => {
            let mut out = Vec::new();
            for k in keys {
                match xml.root.get(k).map(|n| &n.value) {
                    Some(Value::Array(items)) => {
                        out.extend(items.iter().map(|i| format!("{k}: {}", show(i))));
                    }
                    Some(_) => out.push(format!("{k}: {}", show(xml.root.get(k).unwrap()))),
                    None => out.push(format!("{k}: none")),
                }
            }
            out.join("\n")
        }
    }
}

fn check(body: &str, keys: &[&str], want: Expect) {
    want.assert_eq(&tables(body, keys));
}

#[test]
fn bsdfs_become_the_material_kinds() {
    check(
        r#"<bsdf type="diffuse" id="d"/>
           <bsdf type="twosided" id="two"><bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.3, 0.4"/></bsdf></bsdf>
           <bsdf type="dielectric" id="water"><string name="int_ior" value="water"/><string name="ext_ior" value="air"/></bsdf>
           <bsdf type="dielectric" id="bk7"/>
           <bsdf type="thindielectric" id="thin"><float name="int_ior" value="1.5"/></bsdf>
           <bsdf type="roughdielectric" id="rough_glass"><float name="alpha" value="0.2"/><string name="distribution" value="ggx"/></bsdf>
           <bsdf type="conductor" id="gold"><string name="material" value="Au"/></bsdf>
           <bsdf type="conductor" id="mirror"><rgb name="specular_reflectance" value="0.9"/></bsdf>
           <bsdf type="twosided" id="custom"><bsdf type="conductor"><rgb name="eta" value="0.2, 0.9, 1.1"/><rgb name="k" value="3.9, 2.4, 2.2"/></bsdf></bsdf>
           <bsdf type="roughconductor" id="brushed"><float name="alpha_u" value="0.05"/><float name="alpha_v" value="0.3"/></bsdf>
           <bsdf type="plastic" id="plastic"><rgb name="diffuse_reflectance" value="0.1, 0.2, 0.8"/><boolean name="nonlinear" value="true"/></bsdf>
           <bsdf type="roughplastic" id="rough_plastic"><float name="int_ior" value="1.6"/><float name="alpha" value="0.3"/></bsdf>
           <bsdf type="diffuse" id="tex"><texture type="bitmap" name="reflectance"><string name="filename" value="wood.png"/></texture></bsdf>
           <texture type="checkerboard" id="checks"><rgb name="color1" value="0.1, 0.2, 0.3"/><transform name="to_uv"><scale x="4" y="4"/></transform></texture>
           <bsdf type="diffuse" id="checked"><ref name="reflectance" id="checks"/></bsdf>"#,
        &["material"],
        expect![[r#"
            material: { name = "d", kind = "lambert", diffuse = [0.5, 0.5, 0.5], two_sided = false }
            material: { name = "two", kind = "lambert", diffuse = [0.2, 0.3, 0.4], two_sided = true }
            material: { name = "water", kind = "glass", ior = 1.332631 }
            material: { name = "bk7", kind = "glass", ior = 1.504183 }
            material: { name = "thin", kind = "thin_glass", ior = 1.499585 }
            material: { name = "rough_glass", kind = "rough_glass", ior = 1.504183, alpha = 0.2, distribution = "ggx" }
            material: { name = "gold", kind = "conductor", metal = "Au", two_sided = false }
            material: { name = "mirror", kind = "conductor", metal = "none", specular = [0.9, 0.9, 0.9], two_sided = false }
            material: { name = "custom", kind = "conductor", eta = [0.2, 0.9, 1.1], k = [3.9, 2.4, 2.2], two_sided = true }
            material: { name = "brushed", kind = "rough_conductor", metal = "none", alpha_u = 0.05, alpha_v = 0.3, distribution = "beckmann", two_sided = false }
            material: { name = "plastic", kind = "plastic", diffuse = [0.1, 0.2, 0.8], ior = 1.489587, nonlinear = true, two_sided = false }
            material: { name = "rough_plastic", kind = "rough_plastic", diffuse = [0.5, 0.5, 0.5], ior = 1.599557, alpha = 0.3, distribution = "beckmann", two_sided = false }
            material: { name = "tex", kind = "lambert", texture = "wood.png", two_sided = false }
            material: { name = "checked", kind = "lambert", checkerboard = { color0 = [0.4, 0.4, 0.4], color1 = [0.1, 0.2, 0.3], scale = 4 }, two_sided = false }"#]],
    );
}

#[test]
fn shapes_become_objects_in_their_own_frames() {
    check(
        r#"<shape type="sphere"><point name="center" value="1, 2, 3"/><float name="radius" value="0.5"/></shape>
           <shape type="rectangle"><boolean name="flip_normals" value="true"/></shape>
           <shape type="cube"><transform name="to_world"><scale value="2"/><translate x="1"/></transform></shape>
           <shape type="disk"/>
           <shape type="cylinder"><point name="p0" value="0, 1, 0"/><point name="p1" value="0, 1, 3"/><float name="radius" value="0.25"/></shape>
           <shape type="ply"><string name="filename" value="m.ply"/><boolean name="face_normals" value="true"/><boolean name="flip_normals" value="true"/></shape>
           <shape type="obj"><string name="filename" value="m.obj"/></shape>"#,
        &["object", "material"],
        expect![[r#"
            object: { shape = "sphere", center = [1, 2, 3], radius = 0.5, material = "mitsuba default diffuse" }
            object: { shape = "quad", corner = [-1, -1, 0], edge_u = [0, 2, 0], edge_v = [2, 0, 0], material = "mitsuba default diffuse" }
            object: { shape = "cuboid", min = [-1, -1, -1], max = [1, 1, 1], transform = { matrix = [2, 0, 0, 1, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1] }, material = "mitsuba default diffuse" }
            object: { shape = "disk", radius = 1, material = "mitsuba default diffuse" }
            object: { shape = "cylinder", radius = 0.25, z_min = 0, z_max = 3, transform = { matrix = [0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 1] }, material = "mitsuba default diffuse" }
            object: { shape = "mesh", path = "m.ply", flip_normals = true, face_normals = true, material = "mitsuba default diffuse" }
            object: { shape = "mesh", path = "m.obj", smooth_normals = true, material = "mitsuba default diffuse" }
            material: { name = "mitsuba default diffuse", kind = "lambert", diffuse = [0.5, 0.5, 0.5], two_sided = false }"#]],
    );
}

#[test]
fn emitters_become_lights_the_environment_and_emissive_materials() {
    check(
        r#"<emitter type="point"><point name="position" value="1, 2, 3"/><rgb name="intensity" value="5"/></emitter>
           <emitter type="directional"><vector name="direction" value="0, -1, 0"/><rgb name="irradiance" value="2"/></emitter>
           <emitter type="spot"><transform name="to_world"><lookat origin="0, 4, 0" target="0, 0, 0" up="0, 0, 1"/></transform><float name="cutoff_angle" value="30"/></emitter>
           <emitter type="envmap"><string name="filename" value="sky.exr"/><float name="scale" value="2"/></emitter>
           <shape type="sphere"><emitter type="area"><rgb name="radiance" value="3, 2, 1"/></emitter><bsdf type="diffuse"/></shape>"#,
        &["light", "environment", "material"],
        expect![[r#"
            light: { kind = "point", position = [1, 2, 3], intensity = [5, 5, 5] }
            light: { kind = "directional", direction = [0, -1, 0], intensity = [2, 2, 2] }
            light: { kind = "spot", position = [0, 4, 0], direction = [0, -1, 0], intensity = [1, 1, 1], cone_deg = 30, falloff_deg = 7.5, falloff = "linear" }
            environment: { map = "sky.exr", scale = 2, transform = { matrix = [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1] } }
            material: { name = "area#1", kind = "emissive", radiance = [3, 2, 1] }"#]],
    );
}

#[test]
fn fov_axes_become_the_vertical_field_of_view() {
    // A 40 × 20 film: aspect 2. tan(45°) = 1 along the named axis.
    let fov_y = |axis: &str| {
        let text = format!(
            r#"<scene version="3.0.0"><sensor type="perspective"><float name="fov" value="90"/><string name="fov_axis" value="{axis}"/><film type="hdrfilm"><integer name="width" value="40"/><integer name="height" value="20"/></film></sensor></scene>"#
        );
        let xml = read(&text, "s.xml", Path::new("."), &[]).unwrap();
        match xml.root.get("camera").unwrap().get("fov_y").unwrap().value {
            Value::Float(f) => (f.to_radians() / 2.0).tan(),
            _ => panic!(),
        }
    };
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(fov_y("x"), 0.5) && close(fov_y("larger"), 0.5));
    assert!(close(fov_y("y"), 1.0) && close(fov_y("smaller"), 1.0));
    assert!(close(fov_y("diagonal"), 1.0 / 5f64.sqrt()));
}

#[test]
fn the_camera_frame_follows_to_world() {
    check(
        r#""#,
        &["camera", "film", "render"],
        expect![[r#"
            camera: { eye = [0, 0, 0], look_at = [0, 0, 1], up = [0, 1, 0], fov_y = 21.902139 }
            film: { width = 40, height = 20, spp = 4 }
            render: { filter = "gaussian", integrator = "path", max_depth = -1, rr_depth = 5 }"#]],
    );
    let text = r#"<scene version="3.0.0"><sensor type="orthographic"><transform name="to_world"><scale value="3"/><rotate y="1" angle="90"/><translate z="5"/></transform><film type="hdrfilm"><integer name="width" value="30"/><integer name="height" value="10"/></film><sampler type="stratified"><integer name="sample_count" value="10"/></sampler></sensor><integrator type="direct"/></scene>"#;
    let xml = read(text, "s.xml", Path::new("."), &[]).unwrap();
    let got: Vec<String> = ["camera", "film", "render"]
        .iter()
        .map(|k| show(xml.root.get(k).unwrap()))
        .collect();
    // Scaled by 3, turned +90° about y (+z → +x), moved to z = 5; sees x ∈ [−3, 3] of a
    // 3:1 film, 2 units high.
    expect![[r#"
        [
            "{ eye = [0, 0, 5], look_at = [1, 0, 5], up = [0, 3, 0], kind = \"orthographic\", height = 2 }",
            "{ width = 30, height = 10, spp = 16 }",
            "{ filter = \"gaussian\", integrator = \"path\", max_depth = 2 }",
        ]
    "#]]
    .assert_debug_eq(&got);
}

/// The reader's own errors, as `FILE:LINE:COL: key …`.
fn error(text: &str) -> String {
    read(text, "e.xml", Path::new("."), &[])
        .err()
        .map_or_else(|| "no error".to_owned(), |e| e.to_string())
}

#[test]
fn reader_errors_are_located_at_the_element_or_attribute() {
    let cases = [
        // Unsupported element, plugin type, parameter, attribute.
        r#"<medium type="homogeneous"/>"#,
        r#"<shape type="torus"/>"#,
        r#"<shape type="sphere"><float name="raduis" value="1"/></shape>"#,
        r#"<shape type="sphere"><float name="radius" valeu="1"/></shape>"#,
        r#"<shape type="sphere"><bsdf type="hair"/></shape>"#,
        r#"<shape type="sphere"><blob/></shape>"#,
        // Bad values.
        r#"<shape type="sphere"><float name="radius" value="one"/></shape>"#,
        r#"<shape type="sphere"><float name="radius" value="nan"/></shape>"#,
        r#"<shape type="sphere"><string name="radius" value="1"/></shape>"#,
        r#"<bsdf type="dielectric"><string name="int_ior" value="watr"/></bsdf>"#,
        r#"<shape type="sphere"><transform name="to_world"><rotate x="1"/></transform></shape>"#,
        r#"<shape type="sphere"><transform name="to_world"><matrix value="1 2 3"/></transform></shape>"#,
        // Parameters and references.
        r#"<shape type="sphere"><float name="radius" value="$r"/></shape>"#,
        r#"<shape type="sphere"><ref id="nowhere"/></shape>"#,
        r#"<texture type="bitmap" id="t"><string name="filename" value="a.png"/></texture><shape type="sphere"><ref id="t"/></shape>"#,
        r#"<include filename="no_such.xml"/>"#,
        r#"<shape type="sphere"><float name="radius" value="1"/><float name="radius" value="2"/></shape>"#,
        r#"<shape type="sphere"><boolean name="flip_normals" value="true"/></shape>"#,
        r#"<emitter type="area"/>"#,
    ];
    let scene = |body: &str| format!("<scene version=\"3.0.0\">\n{SENSOR}\n{body}\n</scene>");
    let got: Vec<String> = cases.iter().map(|c| error(&scene(c))).collect();
    expect![[r#"
        [
            "e.xml:3:1: key `medium`: <medium> at the top of the scene is unsupported (raycast reads <default>, <include>, <sensor>, <integrator>, <shape>, <bsdf>, <texture> and <emitter>)",
            "e.xml:3:14: key `shape.type`: shape type \"torus\" is unsupported (raycast reads sphere, rectangle, cube, disk, cylinder, obj, ply)",
            "e.xml:3:35: key `shape.raduis`: parameter `raduis` of <shape type=\"sphere\"> is unsupported (raycast reads center, radius, to_world, flip_normals) (did you mean `radius`?)",
            "e.xml:3:43: key `float.valeu`: unknown attribute `valeu` of <float> (its attributes: name, value) (did you mean `value`?)",
            "e.xml:3:34: key `bsdf.type`: BSDF type \"hair\" is unsupported (raycast reads diffuse, dielectric, thindielectric, roughdielectric, conductor, roughconductor, plastic, roughplastic, twosided)",
            "e.xml:3:22: key `blob`: element <blob> is unsupported inside <shape type=\"sphere\">",
            "e.xml:3:50: key `float.radius`: \"one\" is not a number",
            "e.xml:3:50: key `float.radius`: \"nan\" is not a number",
            "e.xml:3:51: key `shape.radius`: parameter `radius` of <shape type=\"sphere\"> is a <string>, expected a <float>",
            "e.xml:3:55: key `bsdf.int_ior`: unknown index of refraction \"watr\" (expected one of `vacuum`, `helium`, `hydrogen`, `air`, `carbon dioxide`, `water`, `acetone`, `ethanol`, `carbon tetrachloride`, `glycerol`, `benzene`, `silicone oil`, `bromine`, `water ice`, `fused quartz`, `pyrex`, `acrylic glass`, `polypropylene`, `bk7`, `sodium chloride`, `amber`, `pet`, `diamond`) (did you mean `water`?)",
            "e.xml:3:49: key `rotate.angle`: missing: <rotate> needs `angle`",
            "e.xml:3:64: key `matrix.value`: \"1 2 3\" is not 16 numbers (a 4×4 matrix, row by row) or 9 (3×3)",
            "e.xml:3:50: key `float.value`: undefined parameter `$r` (define it with <default name=\"r\" value=\"…\"/> or `-D r=…`)",
            "e.xml:3:22: key `ref.id`: no element with id \"nowhere\" is declared before this <ref>",
            "e.xml:3:101: key `shape`: <ref id=\"t\"> inside <shape type=\"sphere\"> is unsupported",
            "e.xml:3:20: key `include.filename`: cannot read no_such.xml: No such file or directory (os error 2)",
            "e.xml:3:67: key `shape.radius`: parameter `radius` is given twice",
            "e.xml:3:58: key `shape.flip_normals`: `flip_normals` on a <shape type=\"sphere\"> is unsupported (raycast turns rectangles and meshes over)",
            "e.xml:3:1: key `emitter`: an area emitter belongs inside a <shape>",
        ]
    "#]].assert_debug_eq(&got);
    let whole = [
        "<scene version=\"3.0.0\"><shape type=\"sphere\"></scene>",
        "<scene><shape type=\"sphere\"/></scene>",
        "<scene version=\"0.6.0\"/>",
        "<scene version=\"3.0.0\"/>",
        "<scenery version=\"3.0.0\"/>",
        "<scene version=\"3.0.0\"><sensor type=\"perspective\"><transform name=\"to_world\"><scale x=\"-1\"/></transform></sensor></scene>",
        "<scene version=\"3.0.0\"><sensor type=\"perspective\"><transform name=\"to_world\"><scale value=\"0\"/></transform></sensor></scene>",
    ];
    let got: Vec<String> = whole.iter().map(|c| error(c)).collect();
    expect![[r#"
        [
            "e.xml:1:45: key `xml`: not well-formed XML: expected 'shape' tag, not 'scene' at 1:45",
            "e.xml:1:1: key `scene.version`: missing: <scene> needs `version` (\"3.0.0\")",
            "e.xml:1:17: key `scene.version`: version \"0.6.0\" is unsupported: raycast reads Mitsuba 2 and 3 scenes (\"2.x\" or \"3.x\"; older versions name parameters differently)",
            "e.xml:1:1: key `scene`: the scene has no <sensor>: raycast needs a camera",
            "e.xml:1:1: key `scenery`: the root element is <scenery>, a Mitsuba scene's is <scene>",
            "e.xml:1:51: key `sensor.to_world`: a mirrored camera (`to_world` with a reflection) is unsupported",
            "e.xml:1:51: key `sensor.to_world`: is singular: the camera has no frame",
        ]
    "#]].assert_debug_eq(&got);
}
