//! `[[light]]` (point, spot and directional lights) and `[environment]`.

use crate::SceneError;
use crate::ctx::Ctx;
use crate::desc::{LightDesc, SceneDesc};
use raycast_render::{EnvLayout, Environment, Light, SpotFalloff};
use toml::Spanned;

/// Light `k` of `[[light]]`.
pub(crate) fn light(cx: &Ctx<'_>, k: usize, l: &Spanned<LightDesc>) -> Result<Light, SceneError> {
    let key = |name: &str| format!("light[{k}].{name}");
    let d = l.get_ref();
    let kinds = Light::KINDS;
    let kind = cx.named(&d.kind, &key("kind"), &kinds, |n| {
        kinds.into_iter().find(|k| *k == n)
    })?;
    let intensity = cx.colour(&d.intensity, &key("intensity"))?;
    if kind == "spot" {
        return spot_light(cx, k, l);
    }
    if let Some(v) = d.cone_deg.as_ref().or(d.falloff_deg.as_ref()) {
        return Err(cx.err(
            v.span(),
            format!("light[{k}]"),
            "`cone_deg` and `falloff_deg` are keys of spot lights",
        ));
    }
    if let Some(f) = &d.falloff {
        return Err(cx.err(f.span(), key("falloff"), "a key of spot lights"));
    }
    let point = kind == "point";
    let (need, forbid, name) = if point {
        (&d.position, &d.direction, ("position", "direction"))
    } else {
        (&d.direction, &d.position, ("direction", "position"))
    };
    if let Some(f) = forbid {
        return Err(cx.err(f.span(), key(name.1), format!("not a key of {kind} lights")));
    }
    let v = need.as_ref().ok_or_else(|| {
        cx.err(
            l.span(),
            key(name.0),
            format!("missing: {kind} lights need it"),
        )
    })?;
    let v3 = cx.finite(v, &key(name.0))?;
    if point {
        Light::point(v3, intensity)
    } else {
        Light::directional(v3, intensity)
    }
    .map_err(|e| cx.err(v.span(), key(name.0), e.problem()))
}

/// A spot light: `position`, `direction`, `intensity`, `cone_deg = 30`, `falloff_deg = 5`.
fn spot_light(cx: &Ctx<'_>, k: usize, l: &Spanned<LightDesc>) -> Result<Light, SceneError> {
    let key = |name: &str| format!("light[{k}].{name}");
    let d = l.get_ref();
    let need = |v: &Option<Spanned<crate::ctx::V3>>, name: &str| {
        v.as_ref()
            .ok_or_else(|| cx.err(l.span(), key(name), "missing: spot lights need it"))
            .and_then(|v| cx.finite(v, &key(name)))
    };
    let position = need(&d.position, "position")?;
    let direction = need(&d.direction, "direction")?;
    let intensity = cx.colour(&d.intensity, &key("intensity"))?;
    let angle = |v: &Option<Spanned<f32>>, name: &str, default: f32| {
        v.as_ref().map_or(Ok(default), |v| cx.finite(v, &key(name)))
    };
    let cone = angle(&d.cone_deg, "cone_deg", 30.0)?;
    let falloff = angle(&d.falloff_deg, "falloff_deg", 5.0_f32.min(cone))?;
    let names = ["smoothstep", "linear"];
    let fade = match &d.falloff {
        None => SpotFalloff::Smoothstep,
        Some(f) => {
            match cx.named(f, &key("falloff"), &names, |n| {
                names.iter().position(|x| *x == n)
            })? {
                0 => SpotFalloff::Smoothstep,
                _ => SpotFalloff::Linear,
            }
        }
    };
    Light::spot(position, direction, intensity, cone, falloff)
        .map(|l| l.with_spot_falloff(fade))
        .map_err(|e| cx.err(l.span(), format!("light[{k}]"), e.to_string()))
}

/// `[environment]`, if given.
pub(crate) fn environment(
    cx: &Ctx<'_>,
    d: &SceneDesc<'_>,
) -> Result<Option<Environment>, SceneError> {
    let Some(e) = &d.environment else {
        return Ok(None);
    };
    let env = e.get_ref();
    let scale = env
        .scale
        .as_ref()
        .map_or(Ok(1.0), |s| cx.finite(s, "environment.scale"))?;
    if scale < 0.0 {
        let span = env.scale.as_ref().map_or(e.span(), Spanned::span);
        return Err(cx.err(span, "environment.scale", "must not be negative"));
    }
    if let (Some(t), None) = (&env.transform, &env.map) {
        return Err(cx.err(
            t.span(),
            "environment.transform",
            "turns a `map`: a constant `radiance` has none",
        ));
    }
    if let (Some(l), None) = (&env.layout, &env.map) {
        return Err(cx.err(
            l.span(),
            "environment.layout",
            "is a `map`'s: a constant `radiance` has none",
        ));
    }
    let layout = match &env.layout {
        None => EnvLayout::LatLong,
        Some(l) => EnvLayout::from_name(l.get_ref()).ok_or_else(|| {
            let names: Vec<String> = EnvLayout::NAMES
                .iter()
                .map(|(n, _)| format!("`{n}`"))
                .collect();
            cx.err(
                l.span(),
                "environment.layout",
                format!(
                    "unknown layout `{}` (the layouts: {})",
                    l.get_ref(),
                    names.join(", ")
                ),
            )
        })?,
    };
    match (&env.radiance, &env.map) {
        (Some(_), Some(m)) => Err(cx.err(
            m.span(),
            "environment.map",
            "use either `radiance` or `map`",
        )),
        (Some(r), None) => Ok(Some(Environment::Constant(
            cx.colour(r, "environment.radiance")? * scale,
        ))),
        (None, Some(m)) => env_map(cx, m, scale, layout, env.transform.as_ref()).map(Some),
        (None, None) => Err(cx.err(
            e.span(),
            "environment.radiance",
            "missing: give `radiance` or `map`",
        )),
    }
}

#[cfg(feature = "exr")]
fn env_map(
    cx: &Ctx<'_>,
    m: &Spanned<String>,
    scale: f32,
    layout: EnvLayout,
    transform: Option<&Spanned<crate::ctx::TransformDesc>>,
) -> Result<Environment, SceneError> {
    use raycast_render::EnvMap;
    let rotation = cx
        .transform("environment", transform)?
        .map(|t| t.matrix().matrix3);
    if let (Some(r), Some(t)) = (rotation, transform)
        && !EnvMap::is_rotation(r)
    {
        return Err(cx.err(
            t.span(),
            "environment.transform",
            "must be a rotation (no scale, shear or mirror)",
        ));
    }
    let path = cx.resolve(m.get_ref());
    let tex = raycast_render::Texture::load_exr(&path)
        .map_err(|e| cx.err(m.span(), "environment.map", e.to_string()))?;
    let map = EnvMap::with_layout(tex, scale, layout)
        .map_err(|e| cx.err(m.span(), "environment.map", format!("{}: {e}", m.get_ref())))?;
    Ok(Environment::Map(Box::new(match rotation {
        Some(r) => map.rotated(r),
        None => map,
    })))
}

#[cfg(not(feature = "exr"))]
fn env_map(
    cx: &Ctx<'_>,
    m: &Spanned<String>,
    _scale: f32,
    _layout: EnvLayout,
    _transform: Option<&Spanned<crate::ctx::TransformDesc>>,
) -> Result<Environment, SceneError> {
    Err(cx.feature_off(m.span(), "environment.map", "EXR environment maps", "exr"))
}
