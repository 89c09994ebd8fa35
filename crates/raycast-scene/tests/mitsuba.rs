//! Mitsuba 3 XML scenes through `Scene::load`: the twin of a TOML scene renders the same
//! pixels; `<default>` gives way to the caller's variables; Mitsuba's conventions (the
//! default BSDF, one-sided emitters); and every mistake, the reader's own or one the
//! compiler finds later, located in the XML file it is in, included files too.

use raycast_render::{Material, ObjectId, render};
use raycast_scene::{Overrides, Scene};
use std::path::{Path, PathBuf};

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/mitsuba")
}

fn pixels(s: &Scene) -> Vec<glam::Vec3> {
    render(&s.world, &s.render_settings(), &|_, _| {})
        .unwrap()
        .pixels()
        .to_vec()
}

#[test]
fn the_xml_scene_and_its_toml_twin_render_the_same_pixels() {
    let xml = Scene::load(&scenes().join("spheres.xml")).unwrap_or_else(|e| panic!("{e}"));
    let toml = Scene::load(&scenes().join("spheres.toml")).unwrap();
    assert_eq!((xml.film.width, xml.film.height, xml.film.spp), (48, 32, 4));
    assert_eq!(xml.film.filter, toml.film.filter);
    let (a, b) = (pixels(&xml), pixels(&toml));
    assert!(
        a.iter().any(|p| p.max_element() > 0.1),
        "a black image proves nothing"
    );
    assert!(
        a == b,
        "the XML scene renders other pixels than its TOML twin"
    );
}

#[test]
fn the_callers_variables_win_over_defaults() {
    let path = scenes().join("spheres.xml");
    let over = |vars: &[(&str, &str)]| Overrides {
        vars: vars
            .iter()
            .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
            .collect(),
        ..Overrides::default()
    };
    let s = Scene::load_with(&path, &over(&[("spp", "9"), ("red", "0.25")])).unwrap();
    assert_eq!(s.film.spp, 9);
    // The second sphere's material is `$red`.
    let m = s.world.material(ObjectId(1));
    assert!(
        matches!(m, Material::Lambert { albedo, .. } if *albedo == glam::Vec3::splat(0.25)),
        "{m:?}"
    );
    let e = Scene::load_with(&path, &over(&[("spp", "lots")])).unwrap_err();
    let e = e.to_string();
    assert!(
        e.contains("spheres.xml:26:49: key `integer.sample_count`: \"lots\" is not a whole number (from the variable $spp)"),
        "{e}"
    );
}

const SENSOR: &str = r#"<sensor type="perspective"><float name="fov" value="40"/><transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform><film type="hdrfilm"><integer name="width" value="5"/><integer name="height" value="5"/><rfilter type="box"/></film><sampler type="independent"><integer name="sample_count" value="1"/></sampler></sensor>"#;

fn parse(body: &str) -> Result<Scene, String> {
    let text = format!("<scene version=\"3.0.0\">\n{SENSOR}\n{body}\n</scene>\n");
    Scene::parse(&text, "s.xml", Path::new(".")).map_err(|e| e.to_string())
}

#[test]
fn a_shape_without_a_bsdf_is_mitsubas_grey_diffuse() {
    let s = parse(r#"<shape type="sphere"/>"#).unwrap();
    let m = s.world.material(ObjectId(0));
    assert!(
        matches!(m, Material::Lambert { albedo, texture: None, two_sided: false } if *albedo == glam::Vec3::splat(0.5)),
        "{m:?}"
    );
}

#[test]
fn an_area_emitter_shines_from_the_front_only() {
    // A rectangle facing the camera (+z) glows; turned over it is black from here.
    let centre = |flip: &str| {
        let body = format!(
            r#"<integrator type="path"><integer name="max_depth" value="1"/></integrator>
               <shape type="rectangle"><boolean name="flip_normals" value="{flip}"/>
               <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>"#
        );
        pixels(&parse(&body).unwrap())[12].x
    };
    assert_eq!(centre("false"), 3.0);
    assert_eq!(centre("true"), 0.0);
}

#[test]
fn the_compilers_checks_point_into_the_xml() {
    let e = parse(r#"<shape type="sphere"><float name="radius" value="-1"/></shape>"#).unwrap_err();
    assert_eq!(
        e,
        "s.xml:3:50: key `object[0].radius`: must be > 0 (got -1)"
    );
    let e = parse(r#"<shape type="ply"><string name="filename" value="none.ply"/></shape>"#)
        .unwrap_err();
    assert!(e.starts_with("s.xml:3:50: key `object[0].path`: "), "{e}");
    let e =
        parse(r#"<bsdf type="diffuse"><rgb name="reflectance" value="2"/></bsdf>"#).unwrap_err();
    assert!(
        e.starts_with("s.xml:3:53: key `material[0].diffuse`"),
        "{e}"
    );
}

#[test]
fn errors_in_included_files_name_that_file() {
    let dir = std::env::temp_dir().join(format!("raycast-xml-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    let tri = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
               property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
               end_header\n-1 -1 0\n1 -1 0\n0 1 0\n3 0 1 2\n";
    std::fs::write(dir.join("parts/tri.ply"), tri).unwrap();
    let write = |name: &str, body: &str| {
        std::fs::write(
            dir.join(name),
            format!("<scene version=\"3.0.0\">\n{body}\n</scene>\n"),
        )
        .unwrap();
    };
    // The mesh path is relative to the included file.
    write(
        "parts/good.xml",
        r#"<shape type="ply"><string name="filename" value="tri.ply"/></shape>"#,
    );
    write("parts/unsupported.xml", "<shape type=\"torus\"/>");
    write(
        "parts/bad_radius.xml",
        "<shape type=\"sphere\">\n  <float name=\"radius\" value=\"0\"/></shape>",
    );
    write(
        "parts/nested.xml",
        "<include filename=\"unsupported.xml\"/>",
    );
    write("parts/itself.xml", "<include filename=\"itself.xml\"/>");
    let main = |include: &str| {
        let name = format!("main_{}.xml", include.replace(['/', '.'], "_"));
        let body = format!(
            "{SENSOR}\n<include filename=\"{include}\"/>\n<shape type=\"sphere\"><float name=\"radius\" value=\"$r\"/></shape>"
        );
        std::fs::write(
            dir.join(&name),
            format!(
                "<scene version=\"3.0.0\">\n<default name=\"r\" value=\"0.5\"/>\n{body}\n</scene>\n"
            ),
        )
        .unwrap();
        Scene::load(&dir.join(name)).map_err(|e| e.to_string())
    };
    if cfg!(feature = "ply") {
        let s = main("parts/good.xml").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((s.objects.len(), s.mesh_files[0].1), (2, 1));
    }
    let at = |file: &str| dir.join("parts").join(file).display().to_string();
    let e = main("parts/unsupported.xml").unwrap_err();
    assert!(
        e.starts_with(&format!(
            "{}:2:14: key `shape.type`: shape type \"torus\" is unsupported",
            at("unsupported.xml")
        )),
        "{e}"
    );
    let e = main("parts/nested.xml").unwrap_err();
    assert!(
        e.starts_with(&format!("{}:2:14:", at("unsupported.xml"))),
        "{e}"
    );
    let e = main("parts/bad_radius.xml").unwrap_err();
    assert_eq!(
        e,
        format!(
            "{}:3:31: key `object[0].radius`: must be > 0 (got 0)",
            at("bad_radius.xml")
        )
    );
    let e = main("parts/itself.xml").unwrap_err();
    assert!(
        e.contains("itself.xml:2:20: key `include.filename`: includes nest deeper than 16 files"),
        "{e}"
    );
    let e = main("parts/missing.xml").unwrap_err();
    assert!(
        e.contains("main_parts_missing_xml.xml:4:20: key `include.filename`: cannot read"),
        "{e}"
    );
    // After an include, errors are the including file's again.
    write("parts/empty.xml", "");
    let e = {
        let name = "after.xml";
        std::fs::write(
            dir.join(name),
            format!("<scene version=\"3.0.0\">\n{SENSOR}\n<include filename=\"parts/empty.xml\"/>\n<shape type=\"cone\"/>\n</scene>\n"),
        )
        .unwrap();
        Scene::load(&dir.join(name)).unwrap_err().to_string()
    };
    assert!(
        e.starts_with(&format!(
            "{}:4:14: key `shape.type`",
            dir.join("after.xml").display()
        )),
        "{e}"
    );
}

#[test]
fn a_checkerboard_texture_alternates_its_colours_over_the_uv_square() {
    // The rectangle [-1, 1]² seen whole by an orthographic camera on a 4 × 4 film: uv
    // (0, 0) at the bottom left; 2 × 2 cells, `color0` where the cells' parities agree.
    let text = r#"<scene version="3.0.0">
        <sensor type="orthographic">
            <transform name="to_world"><lookat origin="0, 0, 3" target="0, 0, 0" up="0, 1, 0"/></transform>
            <film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/><rfilter type="box"/></film>
            <sampler type="independent"><integer name="sample_count" value="1"/></sampler>
        </sensor>
        <shape type="rectangle">
            <bsdf type="diffuse">
                <texture type="checkerboard" name="reflectance">
                    <rgb name="color0" value="0.9, 0.1, 0.1"/>
                    <rgb name="color1" value="0.1, 0.1, 0.9"/>
                </texture>
            </bsdf>
        </shape>
    </scene>"#;
    let s = Scene::parse(text, "c.xml", Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
    let film = render(&s.world, &s.render_settings(), &|_, _| {}).unwrap();
    let albedo = |x: usize, y: usize| film.aov_samples()[y * 4 + x].albedo;
    let (c0, c1) = (
        glam::Vec3::new(0.9, 0.1, 0.1),
        glam::Vec3::new(0.1, 0.1, 0.9),
    );
    // Rows from the top: the top-left cell is (0, 1), odd against even: `color1`.
    for (x, y, want) in [
        (0, 3, c0),
        (1, 2, c0),
        (3, 3, c1),
        (0, 0, c1),
        (3, 0, c0),
        (2, 1, c0),
    ] {
        assert!(
            (albedo(x, y) - want).abs().max_element() < 1e-6,
            "{x} {y}: {}",
            albedo(x, y)
        );
    }
    let e = Scene::parse(
        &text.replace(
            "<rgb name=\"color0\" value=\"0.9, 0.1, 0.1\"/>",
            "<transform name=\"to_uv\"><rotate z=\"1\" angle=\"10\"/></transform>",
        ),
        "c.xml",
        Path::new("."),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("key `texture.to_uv`: a `to_uv` other than one scale"),
        "{e}"
    );
}

#[test]
fn spot_lights_take_mitsubas_linear_fade() {
    let light = |extra: &str| {
        let text = format!(
            "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n[[light]]\nkind = \"spot\"\n\
             position = [0, 3, 0]\ndirection = [0, -1, 0]\nintensity = [1, 1, 1]\n{extra}\n"
        );
        Scene::parse(&text, "l.toml", Path::new(".")).map_err(|e| e.to_string())
    };
    let lin = light("falloff = \"linear\"").unwrap();
    let smooth = light("falloff = \"smoothstep\"").unwrap();
    assert_eq!(smooth.world.lights, light("").unwrap().world.lights);
    assert_ne!(lin.world.lights, smooth.world.lights);
    let e = light("falloff = \"cubic\"").unwrap_err();
    assert!(
        e.starts_with("l.toml:9:11: key `light[0].falloff`: unknown"),
        "{e}"
    );
    let text = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n[[light]]\nkind = \"point\"\n\
                position = [0, 3, 0]\nintensity = [1, 1, 1]\nfalloff = \"linear\"\n";
    let e = Scene::parse(text, "p.toml", Path::new("."))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "p.toml:8:11: key `light[0].falloff`: a key of spot lights"
    );
}
