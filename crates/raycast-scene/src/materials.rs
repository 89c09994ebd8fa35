//! `[[material]]`: Phong, lambert (a colour or a texture), emissive, glass and mirror
//! materials, each kind taking only its own keys.

use crate::SceneError;
use crate::ctx::Ctx;
use crate::desc::{MaterialDesc, MaterialKind, SceneDesc};
use glam::Vec3;
use raycast_render::{Material, Phong};
use std::collections::HashMap;
use std::ops::Range;
use toml::Spanned;

/// Which material keys each kind takes (besides `name` and `kind`).
const fn keys_of(kind: MaterialKind) -> &'static [&'static str] {
    match kind {
        MaterialKind::Phong => &["ambient", "diffuse", "specular", "shininess"],
        MaterialKind::Lambert => &["diffuse", "texture"],
        MaterialKind::Emissive => &["radiance"],
        MaterialKind::Glass => &["ior", "absorption"],
        MaterialKind::Mirror => &["reflectance"],
    }
}

const fn kind_name(kind: MaterialKind) -> &'static str {
    match kind {
        MaterialKind::Phong => "phong",
        MaterialKind::Lambert => "lambert",
        MaterialKind::Emissive => "emissive",
        MaterialKind::Glass => "glass",
        MaterialKind::Mirror => "mirror",
    }
}

fn present(m: &MaterialDesc) -> Vec<(&'static str, Range<usize>)> {
    fn s<T>(v: &Option<Spanned<T>>) -> Option<Range<usize>> {
        v.as_ref().map(Spanned::span)
    }
    [
        ("ambient", s(&m.ambient)),
        ("diffuse", s(&m.diffuse)),
        ("specular", s(&m.specular)),
        ("shininess", s(&m.shininess)),
        ("texture", s(&m.texture)),
        ("radiance", s(&m.radiance)),
        ("ior", s(&m.ior)),
        ("absorption", s(&m.absorption)),
        ("reflectance", s(&m.reflectance)),
    ]
    .into_iter()
    .filter_map(|(k, v)| v.map(|v| (k, v)))
    .collect()
}

/// The materials of `[[material]]`, and their indices by name.
pub(crate) fn materials<'d>(
    cx: &mut Ctx<'_>,
    d: &'d SceneDesc<'_>,
) -> Result<(Vec<Material>, HashMap<&'d str, u32>), SceneError> {
    let mut names = HashMap::new();
    let mut out = Vec::with_capacity(d.material.len());
    for (k, m) in d.material.iter().enumerate() {
        let key = |name: &str| format!("material[{k}].{name}");
        let span = m.span();
        let m = m.get_ref();
        let name = m.name.get_ref().as_str();
        if names.insert(name, out.len() as u32).is_some() {
            return Err(cx.err(
                m.name.span(),
                key("name"),
                format!("material \"{name}\" is defined twice"),
            ));
        }
        if m.kind != MaterialKind::Phong {
            out.push(light_material(cx, k, m, span)?);
            continue;
        }
        only_keys(cx, k, m)?;
        let diffuse_key = m
            .diffuse
            .as_ref()
            .ok_or_else(|| cx.err(span, key("diffuse"), "missing: phong materials need it"))?;
        let diffuse = cx.colour(diffuse_key, &key("diffuse"))?;
        let ambient = m
            .ambient
            .as_ref()
            .map_or(Ok(diffuse), |c| cx.colour(c, &key("ambient")))?;
        let specular = m
            .specular
            .as_ref()
            .map_or(Ok(Vec3::ZERO), |c| cx.colour(c, &key("specular")))?;
        let shininess = match &m.shininess {
            None => 32.0,
            Some(s) => {
                let v = cx.finite(s, &key("shininess"))?;
                if v < 0.0 {
                    return Err(cx.err(
                        s.span(),
                        key("shininess"),
                        format!("must be ≥ 0 (got {v})"),
                    ));
                }
                v
            }
        };
        let phong = Phong::new(ambient, diffuse, specular, shininess)
            .map_err(|e| cx.err(diffuse_key.span(), key("diffuse"), e.to_string()))?;
        out.push(Material::Phong(phong));
    }
    Ok((out, names))
}

/// Keys of other material kinds are errors, not silently ignored.
pub(crate) fn only_keys(cx: &Ctx<'_>, k: usize, m: &MaterialDesc) -> Result<(), SceneError> {
    for (name, span) in present(m) {
        if !keys_of(m.kind).contains(&name) {
            return Err(cx.err(
                span,
                format!("material[{k}].{name}"),
                format!(
                    "not a key of material kind `{}` (its keys: {})",
                    kind_name(m.kind),
                    keys_of(m.kind).join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// A `lambert`, `emissive`, `glass` or `mirror` material.
pub(crate) fn light_material(
    cx: &mut Ctx<'_>,
    k: usize,
    m: &MaterialDesc,
    span: Range<usize>,
) -> Result<Material, SceneError> {
    only_keys(cx, k, m)?;
    let key = |name: &str| format!("material[{k}].{name}");
    let missing = |name: &str| {
        cx.err(
            span.clone(),
            key(name),
            format!("missing: {} materials need it", kind_name(m.kind)),
        )
    };
    let built = match m.kind {
        MaterialKind::Lambert => match (&m.diffuse, &m.texture) {
            (Some(_), Some(t)) => {
                return Err(cx.err(
                    t.span(),
                    key("texture"),
                    "use either `diffuse` or `texture`",
                ));
            }
            (Some(c), None) => {
                let c = cx.colour(c, &key("diffuse"))?;
                Material::lambert(c).map_err(|e| {
                    cx.err(
                        m.diffuse.as_ref().map_or(span.clone(), Spanned::span),
                        key("diffuse"),
                        e.to_string().replace("`diffuse` ", ""),
                    )
                })?
            }
            (None, Some(t)) => {
                let path = cx.resolve(t.get_ref());
                let index = cx.texture_file(&path, t.span(), &key("texture"))?;
                Material::Lambert {
                    albedo: Vec3::ONE,
                    texture: Some(index),
                }
            }
            (None, None) => return Err(missing("diffuse")),
        },
        MaterialKind::Emissive => {
            let r = m.radiance.as_ref().ok_or_else(|| missing("radiance"))?;
            Material::emissive(cx.colour(r, &key("radiance"))?)
                .map_err(|e| cx.err(r.span(), key("radiance"), e.to_string()))?
        }
        MaterialKind::Glass => {
            let ior = m.ior.as_ref().ok_or_else(|| missing("ior"))?;
            let v = cx.finite(ior, &key("ior"))?;
            if !(v > 0.0) {
                return Err(cx.err(ior.span(), key("ior"), format!("must be > 0 (got {v})")));
            }
            let absorption = m
                .absorption
                .as_ref()
                .map_or(Ok(Vec3::ZERO), |a| cx.colour(a, &key("absorption")))?;
            Material::glass(v, absorption)
                .map_err(|e| cx.err(ior.span(), key("ior"), e.to_string()))?
        }
        MaterialKind::Mirror => {
            let r = m
                .reflectance
                .as_ref()
                .ok_or_else(|| missing("reflectance"))?;
            Material::mirror(cx.colour(r, &key("reflectance"))?).map_err(|e| {
                cx.err(
                    r.span(),
                    key("reflectance"),
                    e.to_string().replace("`reflectance` ", ""),
                )
            })?
        }
        // `materials` builds Phong materials itself and never calls this for them.
        MaterialKind::Phong => Material::DEFAULT,
    };
    Ok(built)
}
