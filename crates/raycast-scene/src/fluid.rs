//! Building `shape = "fluid"` from its keys: a particle file turned into a
//! [`raycast_fluid::Fluid`] (the keys and their defaults are listed in the crate docs).

use crate::SceneError;
use crate::compile::Compiler;
use crate::desc::ObjectDesc;
use raycast_core::{Intersect, Transform};
use raycast_fluid::{Fluid, FluidLoadError, FluidParams, Method, Volume};
use raycast_render::DynShape;
use toml::Spanned;

/// The fluid of object `k`, placed by `xf`.
pub(crate) fn build(
    c: &Compiler<'_>,
    k: usize,
    o: &Spanned<ObjectDesc>,
    xf: Option<Transform>,
) -> Result<DynShape, SceneError> {
    let d = o.get_ref();
    let key = |name: &str| format!("object[{k}].{name}");
    let file = c.required(k, o, &d.particles, "particles")?;
    let radius = c.required(k, o, &d.radius, "radius")?;
    let mut params = FluidParams::new(c.finite(radius, &key("radius"))?);
    for (v, name, slot) in [
        (&d.cell_size, "cell_size", &mut params.cell_size),
        (&d.kernel_radius, "kernel_radius", &mut params.kernel_radius),
        (&d.iso, "iso", &mut params.iso),
    ] {
        if let Some(v) = v {
            *slot = c.finite(v, &key(name))?;
        }
    }
    if let Some(v) = &d.volume {
        params.volume = match v.get_ref().as_str() {
            "rest" => Volume::Rest,
            "sph" => Volume::Sph,
            other => {
                return Err(c.err(
                    v.span(),
                    key("volume"),
                    format!("unknown volume \"{other}\" (use \"rest\" or \"sph\")"),
                ));
            }
        };
    }
    if let Some(v) = &d.method {
        params.method = match v.get_ref().as_str() {
            "linear" => Method::Linear,
            "neubauer" => Method::Neubauer(3),
            "cubic" => Method::Cubic,
            "marmitt" => Method::Marmitt,
            other => {
                return Err(c.err(
                    v.span(),
                    key("method"),
                    format!(
                        "unknown method \"{other}\" (use \"linear\", \"neubauer\", \"cubic\" or \"marmitt\")"
                    ),
                ));
            }
        };
    }
    params.smooth_normals = d.smooth_normals.as_ref().is_some_and(|b| *b.get_ref());
    let fluid = Fluid::load(c.resolve(file.get_ref()), &params).map_err(|e| match e {
        FluidLoadError::Read(e) => c.err(file.span(), key("particles"), e.to_string()),
        FluidLoadError::Params(e) => {
            // Point at the key the error names, else at the object.
            let msg = e.to_string();
            let named = ["radius", "cell_size", "kernel_radius", "iso"]
                .into_iter()
                .find(|n| msg.contains(&format!("`{n}`")))
                .and_then(|n| d.present_keys().into_iter().find(|(p, _)| *p == n));
            match named {
                Some((n, span)) => c.err(span, key(n), msg),
                None => c.err(o.span(), key("particles"), msg),
            }
        }
    })?;
    Ok(match xf {
        Some(t) => Box::new(fluid.transformed(t)),
        None => Box::new(fluid),
    })
}
