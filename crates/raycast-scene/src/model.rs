//! A model file (glTF, GLB or OBJ) rendered as a scene: its meshes and materials compile
//! as one `shape = "mesh"` object does; its camera, lights and film size are read from what
//! the file says ([`raycast_mesh::LoadedCamera`], [`raycast_mesh::PunctualLight`]) or made
//! up by the rules in the crate docs ("Model files as scenes").

use crate::{Overrides, Scene, SceneError};
use glam::{Vec3, Vec3A};
use raycast_core::Aabb;
use raycast_mesh::{CameraProjection, LoadedCamera, PunctualKind, PunctualLight};
use raycast_render::{Camera, Light};
use std::path::Path;

/// Width of a model scene's image; its height follows the camera's aspect ratio, else 480.
pub const MODEL_WIDTH: u32 = 640;

/// Vertical field of view of the framing camera, in degrees.
pub const FRAMING_FOV_Y: f32 = 40.0;

/// The direction from the model's centre to the framing camera (before normalising): in
/// front (+z, glTF's "front" axis), a little to the right (+x) and above (+y, up).
pub const FRAMING_DIRECTION: [f32; 3] = [0.5, 0.4, 1.0];

/// The framing camera stands this many times the distance at which the bounding sphere
/// exactly fills the vertical field of view.
pub const FRAMING_MARGIN: f32 = 1.1;

/// The default rig's key light: irradiance (white) and where it comes from in the camera's
/// frame `(right, up, backwards)` (up and to the left of the camera).
pub const KEY_LIGHT: (f32, [f32; 3]) = (0.8, [-0.6, 0.8, 1.0]);

/// The default rig's fill light (to the right, lower, weaker).
pub const FILL_LIGHT: (f32, [f32; 3]) = (0.25, [0.8, 0.1, 1.0]);

/// Whether `path` names a model file that [`Scene::load_model`] reads (`.gltf`, `.glb`,
/// `.obj`, case-insensitive).
#[must_use]
pub fn is_model_file(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| {
        ["gltf", "glb", "obj"]
            .iter()
            .any(|m| e.eq_ignore_ascii_case(m))
    })
}

/// A camera position: eye, target, up.
#[derive(Clone, Copy, Debug)]
struct View {
    eye: Vec3A,
    look_at: Vec3A,
    up: Vec3A,
}

impl Scene {
    /// Reads the model file at `path` (`.gltf`, `.glb` or `.obj`) as a scene; see the crate
    /// docs' "Model files as scenes" for the camera, lights, film and integrator it gets.
    /// `over` applies as to a scene file (its `accuracy`; variables have nothing to
    /// replace).
    ///
    /// # Errors
    /// [`SceneError::Model`] naming the file: it cannot be read, does not parse, holds no
    /// triangle mesh, or its camera, lights or materials are invalid.
    pub fn load_model(path: &Path, over: &Overrides) -> Result<Self, SceneError> {
        let file = path.display().to_string();
        let model_err = |problem: String| SceneError::model(&file, problem, None);
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| model_err("not a file name raycast can read".into()))?;
        // Cameras and lights live in glTF only; OBJ files say nothing about them.
        let gltf = !path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("obj"));
        let (cameras, lights) = if gltf {
            let loaded = raycast_mesh::load_file(path)
                .map_err(|e| SceneError::model(&file, e.to_string(), Some(Box::new(e))))?;
            (loaded.cameras, loaded.lights)
        } else {
            (Vec::new(), Vec::new())
        };
        // The meshes and materials compile as one mesh object would.
        let mut object = toml::Table::new();
        object.insert("shape".into(), "mesh".into());
        object.insert("path".into(), name.into());
        let text = format!(
            "[camera]\neye = [0.0, 0.0, 1.0]\nlook_at = [0.0, 0.0, 0.0]\n\n[[object]]\n{}",
            toml::to_string(&object).map_err(|e| model_err(e.to_string()))?
        );
        let base = path.parent().unwrap_or(Path::new(""));
        let mut scene = Self::parse_with(&text, &file, base, over)
            .map_err(|e| SceneError::from_model_compile(&file, e))?;
        let bounds = scene.objects.first().map_or(Aabb::EMPTY, |o| o.bounds);
        if !(bounds.min.is_finite() && bounds.max.is_finite() && bounds.min.cmple(bounds.max).all())
        {
            return Err(model_err(
                "the model's bounds are not finite: it cannot be framed".into(),
            ));
        }
        let (camera, view, aspect) = match cameras.first() {
            Some(c) => file_camera(c).map_err(model_err)?,
            None => framing_camera(bounds).map_err(model_err)?,
        };
        scene.world.camera = camera;
        if let Some(aspect) = aspect.filter(|a| a.is_finite() && *a > 0.0) {
            let h = (MODEL_WIDTH as f32 / aspect).round();
            scene.film.height = h.clamp(1.0, crate::MAX_SIZE as f32) as u32;
        }
        let emits = (scene.world.materials().iter()).any(|m| m.emission() != Vec3::ZERO);
        scene.world.lights = if lights.is_empty() && !emits {
            default_rig(&view).map_err(model_err)?
        } else {
            (lights.iter().enumerate())
                .map(|(k, l)| punctual(l).map_err(|e| format!("light {k}{}: {e}", named(&l.name))))
                .collect::<Result<_, _>>()
                .map_err(model_err)?
        };
        Ok(scene)
    }
}

/// `` `name`` `` for messages, or nothing.
fn named(name: &Option<String>) -> String {
    name.as_ref()
        .map_or_else(String::new, |n| format!(" \"{n}\""))
}

/// The camera a glTF camera node describes: the eye at the node's origin looking down its
/// `−z` with its `+y` up; perspective `yfov` as the vertical field of view, orthographic
/// `2·ymag` as the image height. Returns the view and the aspect ratio the file gives
/// (`aspectRatio`, `xmag / ymag`).
fn file_camera(c: &LoadedCamera) -> Result<(Camera, View, Option<f32>), String> {
    let xf = &c.transform;
    let eye = xf.point(Vec3A::ZERO);
    let view = View {
        eye,
        look_at: eye + xf.vector(-Vec3A::Z).normalize_or_zero(),
        up: xf.vector(Vec3A::Y).normalize_or_zero(),
    };
    let bad = |e: raycast_render::CameraError| format!("camera{}: {e}", named(&c.name));
    let (camera, aspect) = match c.projection {
        CameraProjection::Perspective {
            yfov, aspect_ratio, ..
        } => (
            Camera::perspective(view.eye, view.look_at, view.up, yfov.to_degrees()),
            aspect_ratio,
        ),
        CameraProjection::Orthographic { xmag, ymag, .. } => (
            Camera::orthographic(view.eye, view.look_at, view.up, 2.0 * ymag.abs()),
            Some((xmag / ymag).abs()),
        ),
    };
    Ok((camera.map_err(bad)?, view, aspect))
}

/// The framing camera for a model with world bounds `b`: perspective with a vertical field
/// of view of [`FRAMING_FOV_Y`], looking at the bounds' centre from [`FRAMING_DIRECTION`],
/// `+y` up, at [`FRAMING_MARGIN`] times the distance `r / sin(fov/2)` at which the bounding
/// sphere (radius `r`: half the box's diagonal) touches the top and bottom of the image.
/// Images at least as wide as they are high then show the whole model.
fn framing_camera(b: Aabb) -> Result<(Camera, View, Option<f32>), String> {
    let centre = (b.min + b.max) * 0.5;
    let r = ((b.max - b.min).length() * 0.5).max(f32::MIN_POSITIVE.sqrt());
    let distance = FRAMING_MARGIN * r / (FRAMING_FOV_Y.to_radians() * 0.5).sin();
    let view = View {
        eye: centre + Vec3A::from(FRAMING_DIRECTION).normalize() * distance,
        look_at: centre,
        up: Vec3A::Y,
    };
    let camera = Camera::perspective(view.eye, view.look_at, view.up, FRAMING_FOV_Y)
        .map_err(|e| format!("framing camera: {e}"))?;
    Ok((camera, view, None))
}

/// The key and fill lights ([`KEY_LIGHT`], [`FILL_LIGHT`]): directional, so they light a
/// model of any size alike, coming from directions fixed in the camera's frame.
fn default_rig(v: &View) -> Result<Vec<Light>, String> {
    let back = (v.eye - v.look_at).normalize_or(Vec3A::Z);
    let right = v.up.cross(back).normalize_or(Vec3A::X);
    let up = back.cross(right);
    [KEY_LIGHT, FILL_LIGHT]
        .into_iter()
        .map(|(e, [x, y, z])| {
            let from = right * x + up * y + back * z;
            Light::directional(-from, Vec3::splat(e)).map_err(|e| format!("light rig: {e}"))
        })
        .collect()
}

/// A `KHR_lights_punctual` light as a render light, at its node's origin shining along the
/// node's `−z`, with `color × intensity` as the radiant intensity of point and spot lights
/// (the file's candela) and the irradiance of directional lights (the file's lux); spot
/// cones as `outerConeAngle`, fading over `outerConeAngle − innerConeAngle`. `range` is
/// not used (the extension allows ignoring it).
fn punctual(l: &PunctualLight) -> Result<Light, raycast_render::LightError> {
    let xf = &l.transform;
    let position = xf.point(Vec3A::ZERO);
    let direction = xf.vector(-Vec3A::Z);
    let power = Vec3::from(l.color) * l.intensity;
    match l.kind {
        PunctualKind::Point => Light::point(position, power),
        PunctualKind::Directional => Light::directional(direction, power),
        PunctualKind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let outer = outer_cone_angle.to_degrees();
            let inner = inner_cone_angle.to_degrees().clamp(0.0, outer.max(0.0));
            Light::spot(position, direction, power, outer, outer - inner)
        }
    }
}
