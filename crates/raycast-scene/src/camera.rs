//! `[camera]`: the view and the projection.

use crate::SceneError;
use crate::ctx::Ctx;
use crate::desc::CameraDesc;
use glam::Vec3A;
use raycast_render::{Camera, CameraError};
use toml::Spanned;

/// The camera of `[camera]`.
pub(crate) fn camera(cx: &Ctx<'_>, c: &Spanned<CameraDesc>) -> Result<Camera, SceneError> {
    let d = c.get_ref();
    let eye = cx.finite(&d.eye, "camera.eye")?;
    let look_at = cx.finite(&d.look_at, "camera.look_at")?;
    let up =
        d.up.as_ref()
            .map_or(Ok(Vec3A::Y), |u| cx.finite(u, "camera.up"))?;
    let fov_y = d
        .fov_y
        .as_ref()
        .map_or(Ok(40.0), |f| cx.finite(f, "camera.fov_y"))?;
    let height = d
        .height
        .as_ref()
        .map(|h| cx.finite(h, "camera.height"))
        .transpose()?;
    let names = Camera::PROJECTIONS;
    let orthographic = match &d.kind {
        None => false,
        Some(k) => {
            cx.named(k, "camera.kind", &names, |n| {
                names.iter().position(|p| *p == n)
            })? == 1
        }
    };
    let cam = match orthographic {
        false => Camera::perspective(eye, look_at, up, fov_y),
        true => {
            let h = height.ok_or_else(|| {
                cx.err(
                    c.span(),
                    "camera.height",
                    "missing: orthographic cameras need it",
                )
            })?;
            Camera::orthographic(eye, look_at, up, h)
        }
    };
    let cam = cam.map(|c| {
        if d.mirror_x == Some(true) {
            c.mirrored()
        } else {
            c
        }
    });
    cam.map_err(|e| {
        let (span, key, problem) = match e {
            CameraError::NoViewDirection => (
                d.look_at.span(),
                "camera.look_at",
                "equals `eye`: no view direction".to_owned(),
            ),
            CameraError::UpParallel => (
                d.up.as_ref().map_or(c.span(), Spanned::span),
                "camera.up",
                "is zero or parallel to the view direction".to_owned(),
            ),
            CameraError::FieldOfView(f) => (
                d.fov_y.as_ref().map_or(c.span(), Spanned::span),
                "camera.fov_y",
                format!("must lie in (0, 180) degrees (got {f})"),
            ),
            CameraError::Height(h) => (
                d.height.as_ref().map_or(c.span(), Spanned::span),
                "camera.height",
                format!("must be > 0 (got {h})"),
            ),
            CameraError::NotFinite(name) => {
                (c.span(), "camera", format!("`{name}` must be finite"))
            }
        };
        cx.err(span, key, problem)
    })
}
