//! `[[material]]`: Phong, lambert (a colour or a texture), emissive, glass, mirror,
//! conductor, rough conductor, rough glass, thin glass, plastic and rough plastic
//! materials. As for shapes, each kind is a struct of its own keys (decoded from the
//! material's table without `name` and `kind`, unknown keys rejected) that builds its
//! render material, registered by one line in [`KINDS`].

use crate::SceneError;
use crate::ctx::{Ctx, V3};
use crate::tree::{At, DeError, Node, Problem, decode, decode_without, did_you_mean, one_of};
use glam::Vec3;
use raycast_render::{
    Coating, Conductor, Distribution, Material, Microfacet, Phong, Plastic, RoughConductor,
    RoughGlass, RoughPlastic, ThinGlass,
};
use serde::Deserialize;
use serde::de::DeserializeOwned;
use std::collections::HashMap;
use std::ops::Range;
use toml::Spanned;

/// One material kind's keys, decoded: builds the render material.
pub(crate) trait MaterialSpec {
    /// The material of the table at `span` (key path `at`), of kind `kind`.
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        span: Range<usize>,
        kind: &str,
    ) -> Result<Material, SceneError>;
}

/// Decodes one material kind's struct from the material's table.
type Decode = fn(&Node<'_>, &At<'_>) -> Result<Box<dyn MaterialSpec>, DeError>;

/// A registered material kind: its `kind` name, its decoder, its keys.
pub(crate) struct MaterialKind {
    name: &'static str,
    decode: Decode,
    keys: fn() -> &'static [&'static str],
}

impl MaterialKind {
    const fn of<T: MaterialSpec + DeserializeOwned + 'static>(name: &'static str) -> Self {
        Self {
            name,
            decode: decode_kind::<T>,
            keys: crate::tree::fields_of::<T>,
        }
    }
}

fn decode_kind<T: MaterialSpec + DeserializeOwned + 'static>(
    node: &Node<'_>,
    at: &At<'_>,
) -> Result<Box<dyn MaterialSpec>, DeError> {
    Ok(Box::new(decode_without::<T>(node, at, COMMON)?))
}

/// Every material kind, in `Material::KINDS` order; the first is the default.
pub(crate) const KINDS: &[MaterialKind] = &[
    MaterialKind::of::<PhongKeys>("phong"),
    MaterialKind::of::<LambertKeys>("lambert"),
    MaterialKind::of::<EmissiveKeys>("emissive"),
    MaterialKind::of::<GlassKeys>("glass"),
    MaterialKind::of::<MirrorKeys>("mirror"),
    MaterialKind::of::<ConductorKeys>("conductor"),
    MaterialKind::of::<RoughConductorKeys>("rough_conductor"),
    MaterialKind::of::<RoughGlassKeys>("rough_glass"),
    MaterialKind::of::<ThinGlassKeys>("thin_glass"),
    MaterialKind::of::<PlasticKeys>("plastic"),
    MaterialKind::of::<RoughPlasticKeys>("rough_plastic"),
];

/// Whether material kind `kind` takes key `key` (readers that write material tables ask).
pub(crate) fn takes(kind: &str, key: &str) -> bool {
    KINDS
        .iter()
        .any(|k| k.name == kind && (k.keys)().contains(&key))
}

/// The keys every material takes besides its kind's.
const COMMON: &[&str] = &["name", "kind"];

/// One `[[material]]`: its name and its kind's keys.
pub(crate) struct MaterialDesc {
    pub name: Spanned<String>,
    kind: &'static str,
    span: Range<usize>,
    spec: Box<dyn MaterialSpec>,
}

impl MaterialDesc {
    /// Reads the material table `node` at `at` (key path `path`).
    pub fn decode(node: &Node<'_>, at: &At<'_>, path: &str) -> Result<Self, DeError> {
        if node.table().is_none() {
            let mut e = node.not_a("a table");
            e.key = Some(path.to_owned());
            return Err(e);
        }
        let field = |key: &str| node.get(key).map(|v| decode(v, &At::Key(at, key)));
        let name: Spanned<String> = field("name").transpose()?.ok_or_else(|| DeError {
            key: Some(format!("{path}.name")),
            ..DeError::at(node.span.clone(), "missing field `name`")
        })?;
        let kind = match field("kind").transpose()? {
            None => &KINDS[0],
            Some(k) => {
                let k: Spanned<String> = k;
                let names: Vec<&str> = KINDS.iter().map(|m| m.name).collect();
                let found = KINDS.iter().find(|m| m.name == k.get_ref());
                found.ok_or_else(|| DeError {
                    key: Some(format!("{path}.kind")),
                    ..DeError::at(
                        k.span(),
                        format!(
                            "unknown variant `{}`, {}{}",
                            k.get_ref(),
                            one_of(&names),
                            did_you_mean(k.get_ref(), &names)
                        ),
                    )
                })?
            }
        };
        let own_key = |e: &DeError, k: &str| e.key.as_deref() == Some(&format!("{path}.{k}"));
        let spec = (kind.decode)(node, at).map_err(|e| match &e.problem {
            Problem::MissingKey(k) if own_key(&e, k) => DeError {
                key: Some(format!("{path}.{k}")),
                ..DeError::at(
                    node.span.clone(),
                    format!("missing: {} materials need it", kind.name),
                )
            },
            Problem::UnknownKey(k, own) if own_key(&e, k) => {
                let elsewhere = KINDS.iter().any(|m| (m.keys)().contains(&k.as_str()));
                if elsewhere {
                    let span = node.get(k).map_or(node.span.clone(), |v| v.span.clone());
                    DeError {
                        key: Some(format!("{path}.{k}")),
                        ..DeError::at(
                            span,
                            format!(
                                "not a key of material kind `{}` (its keys: {})",
                                kind.name,
                                own.join(", ")
                            ),
                        )
                    }
                } else {
                    let mut all: Vec<&str> = own.to_vec();
                    all.extend(COMMON);
                    DeError {
                        message: format!(
                            "unknown field `{k}`{} (the keys of material kind `{}`: {}; of \
                             every material: {})",
                            crate::tree::nearest(k, &all)
                                .map_or_else(String::new, |n| format!(", did you mean `{n}`?")),
                            kind.name,
                            own.join(", "),
                            COMMON.join(", ")
                        ),
                        ..e
                    }
                }
            }
            _ => e,
        })?;
        Ok(Self {
            name,
            kind: kind.name,
            span: node.span.clone(),
            spec,
        })
    }
}

/// The materials of `[[material]]`, and their indices by name.
pub(crate) fn materials<'d>(
    cx: &mut Ctx<'_>,
    descs: &'d [MaterialDesc],
) -> Result<(Vec<Material>, HashMap<&'d str, u32>), SceneError> {
    let mut names = HashMap::new();
    let mut out = Vec::with_capacity(descs.len());
    for (k, m) in descs.iter().enumerate() {
        let at = format!("material[{k}]");
        let name = m.name.get_ref().as_str();
        if names.insert(name, out.len() as u32).is_some() {
            return Err(cx.err(
                m.name.span(),
                format!("{at}.name"),
                format!("material \"{name}\" is defined twice"),
            ));
        }
        out.push(m.spec.build(cx, &at, m.span.clone(), m.kind)?);
    }
    Ok((out, names))
}

/// `kind = "phong"`: `diffuse`, `ambient = diffuse`, `specular = [0, 0, 0]`,
/// `shininess = 32`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PhongKeys {
    ambient: Option<Spanned<V3>>,
    diffuse: Spanned<V3>,
    specular: Option<Spanned<V3>>,
    shininess: Option<Spanned<f32>>,
}

impl MaterialSpec for PhongKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        _: Range<usize>,
        _: &str,
    ) -> Result<Material, SceneError> {
        let key = |name: &str| format!("{at}.{name}");
        let diffuse = cx.colour(&self.diffuse, &key("diffuse"))?;
        let ambient =
            (self.ambient.as_ref()).map_or(Ok(diffuse), |c| cx.colour(c, &key("ambient")))?;
        let specular =
            (self.specular.as_ref()).map_or(Ok(Vec3::ZERO), |c| cx.colour(c, &key("specular")))?;
        let shininess = match &self.shininess {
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
            .map_err(|e| cx.err(self.diffuse.span(), key("diffuse"), e.to_string()))?;
        Ok(Material::Phong(phong))
    }
}

/// `kind = "lambert"`: `diffuse`, `texture` or `checkerboard`, `two_sided = true`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LambertKeys {
    diffuse: Option<Spanned<V3>>,
    texture: Option<Spanned<String>>,
    checkerboard: Option<Spanned<CheckerDesc>>,
    two_sided: Option<bool>,
}

/// `checkerboard = { color0 = [0.4, 0.4, 0.4], color1 = [0.2, 0.2, 0.2], scale = 1 }`:
/// `scale` checker periods (pairs of cells) per unit of uv.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CheckerDesc {
    color0: Option<Spanned<V3>>,
    color1: Option<Spanned<V3>>,
    scale: Option<Spanned<f32>>,
}

impl CheckerDesc {
    /// The checkerboard's index in `World::textures` (`key` is its key path).
    pub(crate) fn texture(&self, cx: &mut Ctx<'_>, key: &str) -> Result<u32, SceneError> {
        let colour = |c: &Option<Spanned<V3>>, name: &str, grey: f32| {
            c.as_ref().map_or(Ok(Vec3::splat(grey)), |c| {
                cx.colour(c, &format!("{key}.{name}"))
            })
        };
        let (c0, c1) = (
            colour(&self.color0, "color0", 0.4)?,
            colour(&self.color1, "color1", 0.2)?,
        );
        let cells = match &self.scale {
            None => 2,
            Some(s) => {
                let v = cx.finite(s, &format!("{key}.scale"))?;
                let cells = 2.0 * v;
                if !((1.0..=8192.0).contains(&cells) && cells.fract() == 0.0) {
                    return Err(cx.err(
                        s.span(),
                        format!("{key}.scale"),
                        format!("must be a multiple of 0.5 from 0.5 to 4096 (got {v})"),
                    ));
                }
                cells as u32
            }
        };
        let tex = raycast_render::Texture::checkerboard(c0, c1, cells)
            .expect("colours checked, cells in range");
        cx.textures.push(tex);
        Ok(cx.textures.len() as u32 - 1)
    }
}

impl MaterialSpec for LambertKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        span: Range<usize>,
        kind: &str,
    ) -> Result<Material, SceneError> {
        let base = (&self.diffuse, &self.texture, &self.checkerboard);
        let (albedo, texture) = albedo(cx, at, span, kind, base, None)?;
        Ok(Material::Lambert {
            albedo,
            texture,
            two_sided: self.two_sided.unwrap_or(true),
        })
    }
}

/// A diffuse base's three exclusive keys: `diffuse`, `texture`, `checkerboard`.
type Base<'k> = (
    &'k Option<Spanned<V3>>,
    &'k Option<Spanned<String>>,
    &'k Option<Spanned<CheckerDesc>>,
);

/// The albedo of `diffuse` (each channel in `[0, 1]`), or of `texture` or `checkerboard`
/// (white, and the texture's index), exclusive; `default` when none is given, else an
/// error.
fn albedo(
    cx: &mut Ctx<'_>,
    at: &str,
    span: Range<usize>,
    kind: &str,
    (diffuse, texture, checkerboard): Base<'_>,
    default: Option<Vec3>,
) -> Result<(Vec3, Option<u32>), SceneError> {
    let key = |name: &str| format!("{at}.{name}");
    if let Some(c) = checkerboard {
        if diffuse.is_some() || texture.is_some() {
            return Err(cx.err(
                c.span(),
                key("checkerboard"),
                "use one of `diffuse`, `texture` and `checkerboard`",
            ));
        }
        let index = c.get_ref().texture(cx, &key("checkerboard"))?;
        return Ok((Vec3::ONE, Some(index)));
    }
    match (diffuse, texture) {
        (Some(_), Some(t)) => Err(cx.err(
            t.span(),
            key("texture"),
            "use either `diffuse` or `texture`",
        )),
        (Some(c), None) => {
            let albedo = cx.colour(c, &key("diffuse"))?;
            if albedo.max_element() > 1.0 {
                return Err(cx.err(c.span(), key("diffuse"), "must not exceed 1"));
            }
            Ok((albedo, None))
        }
        (None, Some(t)) => {
            let path = cx.resolve(t.get_ref());
            let index = cx.texture_file(&path, t.span(), &key("texture"))?;
            Ok((Vec3::ONE, Some(index)))
        }
        (None, None) => default.map(|d| (d, None)).ok_or_else(|| {
            cx.err(
                span,
                key("diffuse"),
                format!("missing: {kind} materials need it"),
            )
        }),
    }
}

/// `kind = "emissive"`: `radiance`, `two_sided = false`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EmissiveKeys {
    radiance: Spanned<V3>,
    two_sided: Option<bool>,
}

impl MaterialSpec for EmissiveKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        _: Range<usize>,
        _: &str,
    ) -> Result<Material, SceneError> {
        let key = format!("{at}.radiance");
        let r = &self.radiance;
        let radiance = cx.colour(r, &key)?;
        if self.two_sided == Some(true) {
            Material::emissive_two_sided(radiance)
        } else {
            Material::emissive(radiance)
        }
        .map_err(|e| cx.err(r.span(), key, e.to_string()))
    }
}

/// `kind = "glass"`: `ior`, `absorption = [0, 0, 0]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GlassKeys {
    ior: Spanned<f32>,
    absorption: Option<Spanned<V3>>,
}

impl MaterialSpec for GlassKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        _: Range<usize>,
        _: &str,
    ) -> Result<Material, SceneError> {
        let key = |name: &str| format!("{at}.{name}");
        let ior = &self.ior;
        let v = cx.finite(ior, &key("ior"))?;
        if !(v > 0.0) {
            return Err(cx.err(ior.span(), key("ior"), format!("must be > 0 (got {v})")));
        }
        let absorption = (self.absorption.as_ref())
            .map_or(Ok(Vec3::ZERO), |a| cx.colour(a, &key("absorption")))?;
        Material::glass(v, absorption).map_err(|e| cx.err(ior.span(), key("ior"), e.to_string()))
    }
}

/// `kind = "mirror"`: `reflectance`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MirrorKeys {
    reflectance: Spanned<V3>,
}

impl MaterialSpec for MirrorKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        _: Range<usize>,
        _: &str,
    ) -> Result<Material, SceneError> {
        let key = format!("{at}.reflectance");
        let r = &self.reflectance;
        Material::mirror(cx.colour(r, &key)?)
            .map_err(|e| cx.err(r.span(), key, e.to_string().replace("`reflectance` ", "")))
    }
}

/// A conductor's `metal`, `eta` and `k` keys.
type IndexKeys<'k> = (
    &'k Option<Spanned<String>>,
    &'k Option<Spanned<V3>>,
    &'k Option<Spanned<V3>>,
);

/// A conductor's index: `metal` (a name of Mitsuba 3's list, default `"none"`) or `eta`
/// and `k` together; `specular = [1, 1, 1]`; `two_sided = true`.
fn conductor(
    cx: &mut Ctx<'_>,
    at: &str,
    keys: IndexKeys<'_>,
    specular: &Option<Spanned<V3>>,
    two_sided: Option<bool>,
) -> Result<Conductor, SceneError> {
    let key = |name: &str| format!("{at}.{name}");
    let (eta, k) = match keys {
        (Some(m), Some(e), _) | (Some(m), None, Some(e)) => {
            let which = if keys.1.is_some() { "eta" } else { "k" };
            return Err(cx.err(
                e.span(),
                key(which),
                format!(
                    "give either `metal` (here \"{}\") or `eta` and `k`",
                    m.get_ref()
                ),
            ));
        }
        (None, Some(e), None) => {
            return Err(cx.err(e.span(), key("eta"), "`eta` needs `k` (both, per channel)"));
        }
        (None, None, Some(k)) => {
            return Err(cx.err(k.span(), key("k"), "`k` needs `eta` (both, per channel)"));
        }
        (None, Some(e), Some(k)) => (cx.colour(e, &key("eta"))?, cx.colour(k, &key("k"))?),
        (Some(m), None, None) => match raycast_render::metal(m.get_ref()) {
            Some(ek) => ek,
            None => {
                let mut names: Vec<&str> = raycast_render::METALS.iter().map(|m| m.0).collect();
                names.push("none");
                return Err(cx.err(
                    m.span(),
                    key("metal"),
                    format!(
                        "unknown metal \"{}\" (Mitsuba 3's names: {}){}",
                        m.get_ref(),
                        names.join(", "),
                        did_you_mean(m.get_ref(), &names)
                    ),
                ));
            }
        },
        (None, None, None) => (Vec3::ZERO, Vec3::ONE),
    };
    let specular = match specular {
        Some(s) => {
            let c = cx.colour(s, &key("specular"))?;
            if c.max_element() > 1.0 {
                return Err(cx.err(s.span(), key("specular"), "must not exceed 1"));
            }
            c
        }
        None => Vec3::ONE,
    };
    // Only a given `eta`/`k` can be rejected here (both zero in a channel).
    Conductor::new(eta, k, specular, two_sided.unwrap_or(true)).map_err(|e| {
        let span = keys.1.as_ref().map_or(0..0, Spanned::span);
        cx.err(span, key("eta"), e.to_string())
    })
}

/// The microfacet distribution of `alpha = 0.1` or `alpha_u` and `alpha_v` (each > 0),
/// `distribution = "ggx"` or `"beckmann"`.
fn microfacet(
    cx: &mut Ctx<'_>,
    at: &str,
    span: Range<usize>,
    alpha: &Option<Spanned<f32>>,
    uv: (&Option<Spanned<f32>>, &Option<Spanned<f32>>),
    distribution: &Option<Spanned<String>>,
) -> Result<Microfacet, SceneError> {
    let key = |name: &str| format!("{at}.{name}");
    let distribution = match distribution {
        None => Distribution::Ggx,
        Some(d) => match d.get_ref().as_str() {
            "ggx" => Distribution::Ggx,
            "beckmann" => Distribution::Beckmann,
            other => {
                return Err(cx.err(
                    d.span(),
                    key("distribution"),
                    format!(
                        "unknown distribution `{other}`, expected `ggx` or `beckmann`{}",
                        did_you_mean(other, &["ggx", "beckmann"])
                    ),
                ));
            }
        },
    };
    let new = |ax, ay| Microfacet::new(distribution, ax, ay);
    let positive = |v: &Spanned<f32>, name: &str| -> Result<f32, SceneError> {
        let x = cx.finite(v, &key(name))?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(cx.err(v.span(), key(name), format!("must be > 0 (got {x})")))
        }
    };
    match (alpha, uv) {
        (Some(a), (None, None)) => {
            let a = positive(a, "alpha")?;
            Ok(new(a, a))
        }
        (None, (Some(u), Some(v))) => Ok(new(positive(u, "alpha_u")?, positive(v, "alpha_v")?)),
        (None, (None, None)) => Ok(new(0.1, 0.1)),
        (Some(_), (Some(e), _) | (None, Some(e))) => Err(cx.err(
            e.span(),
            key(if uv.0.is_some() { "alpha_u" } else { "alpha_v" }),
            "give either `alpha` or `alpha_u` and `alpha_v`",
        )),
        (None, (Some(_), None)) => Err(cx.err(span, key("alpha_v"), "missing: `alpha_u` needs it")),
        (None, (None, Some(_))) => Err(cx.err(span, key("alpha_u"), "missing: `alpha_v` needs it")),
    }
}

/// A relative index `> 0`.
fn ior(cx: &mut Ctx<'_>, at: &str, ior: &Spanned<f32>) -> Result<f32, SceneError> {
    let key = format!("{at}.ior");
    let v = cx.finite(ior, &key)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(cx.err(ior.span(), key, format!("must be > 0 (got {v})")))
    }
}

/// `kind = "conductor"`: `metal = "none"` or `eta` and `k`, `specular = [1, 1, 1]`,
/// `two_sided = true`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConductorKeys {
    metal: Option<Spanned<String>>,
    eta: Option<Spanned<V3>>,
    k: Option<Spanned<V3>>,
    specular: Option<Spanned<V3>>,
    two_sided: Option<bool>,
}

impl MaterialSpec for ConductorKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        _: Range<usize>,
        _: &str,
    ) -> Result<Material, SceneError> {
        let keys = (&self.metal, &self.eta, &self.k);
        Ok(Material::Conductor(conductor(
            cx,
            at,
            keys,
            &self.specular,
            self.two_sided,
        )?))
    }
}

/// `kind = "rough_conductor"`: the conductor's keys, `alpha = 0.1` or `alpha_u` and
/// `alpha_v`, `distribution = "ggx"` (or `"beckmann"`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RoughConductorKeys {
    metal: Option<Spanned<String>>,
    eta: Option<Spanned<V3>>,
    k: Option<Spanned<V3>>,
    specular: Option<Spanned<V3>>,
    two_sided: Option<bool>,
    alpha: Option<Spanned<f32>>,
    alpha_u: Option<Spanned<f32>>,
    alpha_v: Option<Spanned<f32>>,
    distribution: Option<Spanned<String>>,
}

impl MaterialSpec for RoughConductorKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        span: Range<usize>,
        _: &str,
    ) -> Result<Material, SceneError> {
        let keys = (&self.metal, &self.eta, &self.k);
        let conductor = conductor(cx, at, keys, &self.specular, self.two_sided)?;
        let uv = (&self.alpha_u, &self.alpha_v);
        let microfacet = microfacet(cx, at, span, &self.alpha, uv, &self.distribution)?;
        Ok(Material::RoughConductor(RoughConductor {
            conductor,
            microfacet,
        }))
    }
}

/// `kind = "rough_glass"`: `ior`, `alpha = 0.1` or `alpha_u` and `alpha_v`,
/// `distribution = "ggx"` (or `"beckmann"`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RoughGlassKeys {
    ior: Spanned<f32>,
    alpha: Option<Spanned<f32>>,
    alpha_u: Option<Spanned<f32>>,
    alpha_v: Option<Spanned<f32>>,
    distribution: Option<Spanned<String>>,
}

impl MaterialSpec for RoughGlassKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        span: Range<usize>,
        _: &str,
    ) -> Result<Material, SceneError> {
        let ior_v = ior(cx, at, &self.ior)?;
        let uv = (&self.alpha_u, &self.alpha_v);
        let microfacet = microfacet(cx, at, span, &self.alpha, uv, &self.distribution)?;
        RoughGlass::new(ior_v, microfacet)
            .map(Material::RoughGlass)
            .map_err(|e| cx.err(self.ior.span(), format!("{at}.ior"), e.to_string()))
    }
}

/// `kind = "thin_glass"`: `ior`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ThinGlassKeys {
    ior: Spanned<f32>,
}

impl MaterialSpec for ThinGlassKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        _: Range<usize>,
        _: &str,
    ) -> Result<Material, SceneError> {
        let v = ior(cx, at, &self.ior)?;
        ThinGlass::new(v)
            .map(Material::ThinGlass)
            .map_err(|e| cx.err(self.ior.span(), format!("{at}.ior"), e.to_string()))
    }
}

/// The plastics' shared keys decoded into their coating.
fn coating(
    cx: &mut Ctx<'_>,
    at: &str,
    span: Range<usize>,
    kind: &str,
    base: Base<'_>,
    (ior_key, specular): (&Option<Spanned<f32>>, &Option<Spanned<V3>>),
    (nonlinear, two_sided): (Option<bool>, Option<bool>),
) -> Result<Coating, SceneError> {
    let key = |name: &str| format!("{at}.{name}");
    let (rho, tex) = albedo(cx, at, span.clone(), kind, base, Some(Vec3::splat(0.5)))?;
    let eta = ior_key.as_ref().map_or(Ok(1.49), |i| ior(cx, at, i))?;
    let spec = match specular {
        Some(s) => {
            let c = cx.colour(s, &key("specular"))?;
            if c.max_element() > 1.0 {
                return Err(cx.err(s.span(), key("specular"), "must not exceed 1"));
            }
            c
        }
        None => Vec3::ONE,
    };
    let mut c = Coating::new(
        rho,
        spec,
        eta,
        nonlinear.unwrap_or(false),
        two_sided.unwrap_or(true),
    )
    .map_err(|e| cx.err(span, key("diffuse"), e.to_string()))?;
    c.texture = tex;
    Ok(c)
}

/// `kind = "plastic"`: `diffuse = [0.5, 0.5, 0.5]` or `texture`, `ior = 1.49`,
/// `specular = [1, 1, 1]`, `nonlinear = false`, `two_sided = true`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlasticKeys {
    diffuse: Option<Spanned<V3>>,
    texture: Option<Spanned<String>>,
    checkerboard: Option<Spanned<CheckerDesc>>,
    ior: Option<Spanned<f32>>,
    specular: Option<Spanned<V3>>,
    nonlinear: Option<bool>,
    two_sided: Option<bool>,
}

impl MaterialSpec for PlasticKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        span: Range<usize>,
        kind: &str,
    ) -> Result<Material, SceneError> {
        let coating = coating(
            cx,
            at,
            span,
            kind,
            (&self.diffuse, &self.texture, &self.checkerboard),
            (&self.ior, &self.specular),
            (self.nonlinear, self.two_sided),
        )?;
        Ok(Material::Plastic(Plastic { coating }))
    }
}

/// `kind = "rough_plastic"`: the plastic's keys, `alpha = 0.1`, `distribution = "ggx"` (or
/// `"beckmann"`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RoughPlasticKeys {
    diffuse: Option<Spanned<V3>>,
    texture: Option<Spanned<String>>,
    checkerboard: Option<Spanned<CheckerDesc>>,
    ior: Option<Spanned<f32>>,
    specular: Option<Spanned<V3>>,
    nonlinear: Option<bool>,
    two_sided: Option<bool>,
    alpha: Option<Spanned<f32>>,
    distribution: Option<Spanned<String>>,
}

impl MaterialSpec for RoughPlasticKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        at: &str,
        span: Range<usize>,
        kind: &str,
    ) -> Result<Material, SceneError> {
        let coating = coating(
            cx,
            at,
            span.clone(),
            kind,
            (&self.diffuse, &self.texture, &self.checkerboard),
            (&self.ior, &self.specular),
            (self.nonlinear, self.two_sided),
        )?;
        let g = microfacet(
            cx,
            at,
            span.clone(),
            &self.alpha,
            (&None, &None),
            &self.distribution,
        )?;
        RoughPlastic::new(coating, g)
            .map(Material::RoughPlastic)
            .map_err(|e| cx.err(span, format!("{at}.alpha"), e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_render_material_kind_is_registered() {
        let named: Vec<&str> = super::KINDS.iter().map(|k| k.name).collect();
        assert_eq!(named, raycast_render::Material::KINDS);
    }
}
