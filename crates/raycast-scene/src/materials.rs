//! `[[material]]`: Phong, lambert (a colour or a texture), emissive, glass and mirror
//! materials, each kind taking only its own keys.

use crate::SceneError;
use crate::ctx::Ctx;
use crate::desc::{MaterialDesc, SceneDesc};
use glam::Vec3;
use raycast_render::{Material, Phong};
use std::collections::HashMap;
use std::ops::Range;
use toml::Spanned;

/// Which material keys each kind takes (besides `name` and `kind`), by kind name
/// (`Material::KINDS`).
const KEYS: [(&str, &[&str]); 5] = [
    ("phong", &["ambient", "diffuse", "specular", "shininess"]),
    ("lambert", &["diffuse", "texture"]),
    ("emissive", &["radiance"]),
    ("glass", &["ior", "absorption"]),
    ("mirror", &["reflectance"]),
];

/// The keys kind `kind` takes.
fn keys_of(kind: &str) -> &'static [&'static str] {
    KEYS.iter()
        .find(|(k, _)| *k == kind)
        .map_or(&[], |(_, keys)| keys)
}

/// Material `k`'s kind name, checked.
fn kind_of(cx: &Ctx<'_>, k: usize, m: &MaterialDesc) -> Result<&'static str, SceneError> {
    let Some(kind) = &m.kind else {
        return Ok("phong");
    };
    let kinds = Material::KINDS;
    cx.named(kind, &format!("material[{k}].kind"), &kinds, |n| {
        kinds.into_iter().find(|k| *k == n)
    })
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
        let kind = kind_of(cx, k, m)?;
        if kind != "phong" {
            out.push(light_material(cx, k, kind, m, span)?);
            continue;
        }
        only_keys(cx, k, kind, m)?;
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
fn only_keys(cx: &Ctx<'_>, k: usize, kind: &str, m: &MaterialDesc) -> Result<(), SceneError> {
    for (name, span) in present(m) {
        if !keys_of(kind).contains(&name) {
            return Err(cx.err(
                span,
                format!("material[{k}].{name}"),
                format!(
                    "not a key of material kind `{}` (its keys: {})",
                    kind,
                    keys_of(kind).join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// A `lambert`, `emissive`, `glass` or `mirror` material.
fn light_material(
    cx: &mut Ctx<'_>,
    k: usize,
    kind: &str,
    m: &MaterialDesc,
    span: Range<usize>,
) -> Result<Material, SceneError> {
    only_keys(cx, k, kind, m)?;
    let key = |name: &str| format!("material[{k}].{name}");
    let missing = |name: &str| {
        cx.err(
            span.clone(),
            key(name),
            format!("missing: {kind} materials need it"),
        )
    };
    let built = match kind {
        "lambert" => match (&m.diffuse, &m.texture) {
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
        "emissive" => {
            let r = m.radiance.as_ref().ok_or_else(|| missing("radiance"))?;
            Material::emissive(cx.colour(r, &key("radiance"))?)
                .map_err(|e| cx.err(r.span(), key("radiance"), e.to_string()))?
        }
        "glass" => {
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
        "mirror" => {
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
        _ => Material::DEFAULT,
    };
    Ok(built)
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_material_kind_has_its_keys() {
        let named: Vec<&str> = super::KEYS.iter().map(|(k, _)| *k).collect();
        assert_eq!(named, raycast_render::Material::KINDS);
    }
}
