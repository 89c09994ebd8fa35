//! `[film]` and the `[render]` settings: image size, samples, tone map, pixel filter,
//! integrator and the path tracer's limits.

use crate::SceneError;
use crate::ctx::Ctx;
use crate::desc::{RenderDesc, SceneDesc};
use raycast_render::{Curve, Filter, Integrator, PathSettings, ToneMap};
use toml::Spanned;

/// Film settings from `[film]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// PNG tone map.
    pub tone: ToneMap,
    /// Pixel filter, from `[render] filter`.
    pub filter: Filter,
}

/// The largest accepted image edge.
pub const MAX_SIZE: u32 = 16_384;
/// The largest accepted sample count.
pub const MAX_SPP: u32 = 65_536;

/// The film of `[film]` and `[render] filter`.
pub(crate) fn film(cx: &Ctx<'_>, d: &SceneDesc<'_>) -> Result<FilmSettings, SceneError> {
    let f = &d.film;
    let count = |v: &Option<Spanned<u32>>, key: &str, default: u32, max: u32| match v {
        None => Ok(default),
        Some(n) if (1..=max).contains(n.get_ref()) => Ok(*n.get_ref()),
        Some(n) => Err(cx.err(
            n.span(),
            key,
            format!("must lie in 1..={max} (got {})", n.get_ref()),
        )),
    };
    let exposure = f
        .exposure
        .as_ref()
        .map_or(Ok(0.0), |e| cx.finite(e, "film.exposure"))?;
    let curve = match &f.tonemap {
        None => Curve::default(),
        Some(t) => cx.named(
            t,
            "film.tonemap",
            &Curve::ALL.map(Curve::name),
            Curve::from_name,
        )?,
    };
    let filter = match &d.render.filter {
        None => Filter::Box,
        Some(f) => cx.named(
            f,
            "render.filter",
            &Filter::ALL.map(Filter::name),
            Filter::from_name,
        )?,
    };
    Ok(FilmSettings {
        width: count(&f.width, "film.width", 640, MAX_SIZE)?,
        height: count(&f.height, "film.height", 480, MAX_SIZE)?,
        spp: count(&f.spp, "film.spp", 1, MAX_SPP)?,
        tone: ToneMap { exposure, curve },
        filter,
    })
}

/// `[render] integrator`, if given.
pub(crate) fn integrator(cx: &Ctx<'_>, r: &RenderDesc) -> Result<Option<Integrator>, SceneError> {
    let names = Integrator::ALL.map(Integrator::name);
    (r.integrator.as_ref())
        .map(|i| cx.named(i, "render.integrator", &names, Integrator::from_name))
        .transpose()
}

/// `[render] max_depth` (≥ 1, or −1 for no limit) and `rr_depth` (≥ 0).
pub(crate) fn path_settings(cx: &Ctx<'_>, r: &RenderDesc) -> Result<PathSettings, SceneError> {
    let mut p = PathSettings::from_accuracy(cx.accuracy);
    if let Some(v) = &r.max_depth {
        p.max_depth = match *v.get_ref() {
            -1 => u32::MAX,
            n if n >= 1 => u32::try_from(n).unwrap_or(u32::MAX),
            n => {
                return Err(cx.err(
                    v.span(),
                    "render.max_depth",
                    format!("must be ≥ 1, or -1 for no limit (got {n})"),
                ));
            }
        };
    }
    if r.rr_depth.is_none() && cx.accuracy == raycast_core::Accuracy::Exact {
        // Exact: no roulette, however long the paths may be.
        p.rr_depth = p.max_depth;
    }
    if let Some(v) = &r.rr_depth {
        p.rr_depth = u32::try_from(*v.get_ref()).map_err(|_| {
            cx.err(
                v.span(),
                "render.rr_depth",
                format!("must be ≥ 0 (got {})", v.get_ref()),
            )
        })?;
    }
    Ok(p)
}
#[cfg(test)]
mod tests {
    use crate::Scene;
    use raycast_render::Filter;
    use std::path::Path;

    const CAMERA: &str = "[camera]\neye = [0, 1, 5]\nlook_at = [0, 0, 0]\n";

    #[test]
    fn the_filter_key_reaches_the_render_settings() {
        let parse =
            |extra: &str| Scene::parse(&format!("{CAMERA}{extra}"), "f.toml", Path::new("."));
        let default = parse("").unwrap();
        assert_eq!(default.render_settings().filter, Filter::Box);
        let g = parse("[render]\nfilter = \"gaussian\"\n").unwrap();
        assert_eq!(g.film.filter, Filter::Gaussian);
        assert_eq!(g.render_settings().filter, Filter::Gaussian);
        let b = parse("[render]\nfilter = \"box\"\n").unwrap();
        assert_eq!(b.render_settings().filter, Filter::Box);
        let e = parse("[render]\nfilter = \"mitchell\"\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("f.toml:5:10: key `render.filter`") && e.contains("`gaussian`"),
            "{e}"
        );
    }
}
