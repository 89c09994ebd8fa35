//! `shape = "fluid"`: a particle file turned into a [`raycast_fluid::Fluid`] (the keys and
//! their defaults are listed in the crate docs). Without the `fluid` feature the keys are
//! still read and the object is a located error naming the feature.

use crate::SceneError;
use crate::ctx::{Ctx, Parts};
use crate::geometry::Object;
use crate::kinds::{ShapeSpec, Site};
use raycast_core::{Accuracy, Transform};
use serde::Deserialize;
use toml::Spanned;

/// `shape = "fluid"`'s keys.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(not(feature = "fluid"), allow(dead_code))]
pub(crate) struct FluidKeys {
    particles: Spanned<String>,
    radius: Spanned<f32>,
    cell_size: Option<Spanned<f32>>,
    kernel_radius: Option<Spanned<f32>>,
    iso: Option<Spanned<f32>>,
    volume: Option<Spanned<String>>,
    method: Option<Spanned<String>>,
    smooth_normals: Option<bool>,
}

impl ShapeSpec for FluidKeys {
    #[cfg(feature = "fluid")]
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        Ok((Object::from(self.fluid(cx, site, acc, xf)?), Parts::new()))
    }

    #[cfg(not(feature = "fluid"))]
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        _: Accuracy,
        _: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        Err(cx.feature_off(site.shape_span(), site.at, "fluid objects", "fluid"))
    }

    fn feature(&self) -> &'static str {
        "fluid"
    }
}

#[cfg(feature = "fluid")]
impl FluidKeys {
    /// The fluid of the object at `site`, placed by `xf`.
    fn fluid(
        &self,
        c: &mut Ctx<'_>,
        site: &Site<'_>,
        accuracy: Accuracy,
        xf: Option<Transform>,
    ) -> Result<raycast_core::Solid, SceneError> {
        use crate::frames::FramePattern;
        use crate::geometry::Component;
        use raycast_core::Intersect;
        use raycast_fluid::{Fluid, FluidLoadError, FluidParams, Method, Volume};
        let at = site.at;
        let key = |name: &str| format!("{at}.{name}");
        let file = &self.particles;
        let mut params = FluidParams::new(c.finite(&self.radius, &key("radius"))?);
        params.method = Method::from_accuracy(accuracy);
        for (v, name, slot) in [
            (&self.cell_size, "cell_size", &mut params.cell_size),
            (
                &self.kernel_radius,
                "kernel_radius",
                &mut params.kernel_radius,
            ),
            (&self.iso, "iso", &mut params.iso),
        ] {
            if let Some(v) = v {
                *slot = c.finite(v, &key(name))?;
            }
        }
        if let Some(v) = &self.volume {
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
        if let Some(v) = &self.method {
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
        params.smooth_normals = self.smooth_normals.unwrap_or(false);
        let pattern = FramePattern::parse(file.get_ref())
            .map_err(|e| c.err(file.span(), key("particles"), e.to_string()))?;
        // A sequence's errors name the frame they were read at.
        let frame = if pattern.is_sequence() {
            c.sequence = true;
            format!("frame {}: ", c.frame)
        } else {
            String::new()
        };
        let started = std::time::Instant::now();
        let path = c.resolve(&pattern.expand(c.frame));
        let fluid = Fluid::load(path, &params).map_err(|e| match e {
            FluidLoadError::Read(e) => c.err_from(file.span(), key("particles"), &frame, e),
            FluidLoadError::Params(e) => {
                // Point at the key the error names, else at the particle file.
                let named = e
                    .parameter()
                    .and_then(|n| site.value_span(n).map(|span| (n, span)));
                match named {
                    Some((n, span)) => c.err_from(span, key(n), &frame, e),
                    None => c.err_from(site.span(), key("particles"), &frame, e),
                }
            }
        })?;
        let stats = fluid.grid().stats();
        c.components.push(Component {
            name: format!("fluid {at}"),
            detail: fluid_detail(&stats),
            bytes: stats.bytes,
            build: started.elapsed(),
        });
        Ok(match xf {
            Some(t) => raycast_core::Solid::new(fluid.transformed(t)),
            None => raycast_core::Solid::new(fluid),
        })
    }
}

/// What `raycast info` says of a fluid's grid: its blocks, dense and tiles, with their
/// bytes, against the same blocks all dense and a dense grid over the box; then the bytes
/// each stage of the build held at its peak.
#[cfg(feature = "fluid")]
fn fluid_detail(s: &raycast_fluid::GridStats) -> String {
    let mib = |b: usize| b as f64 / (1024.0 * 1024.0);
    format!(
        "{} grid blocks: {} dense ({:.1} MiB), {} tiles ({:.1} KiB), table {:.1} KiB \
         (all dense: {:.1} MiB; a dense grid: {:.1} MiB); build peaks: particle copy {:.1} MiB, \
         neighbours {:.1} MiB, mapping {:.1} MiB",
        s.blocks,
        s.dense_blocks,
        mib(s.block_bytes),
        s.tiles,
        s.tile_bytes as f64 / 1024.0,
        s.table_bytes as f64 / 1024.0,
        mib(s.untiled_bytes),
        mib(s.dense_bytes),
        mib(s.memory.particles),
        mib(s.memory.neighbours),
        mib(s.memory.mapping),
    )
}

#[cfg(all(test, feature = "fluid"))]
mod tests {
    use crate::Scene;
    use std::path::Path;

    fn scene(object: &str) -> Result<Scene, crate::SceneError> {
        let text = format!(
            "[camera]\neye = [0.0, 1.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n\n[[object]]\nshape = \"fluid\"\n{object}"
        );
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/fluid");
        Scene::parse(&text, "f.toml", &base)
    }

    #[test]
    fn every_fluid_key_is_read() {
        let s = scene(
            "particles = \"cube_2366_particles.vtk\"\nradius = 0.025\ncell_size = 1.0\nkernel_radius = 4.0\niso = 0.6\nvolume = \"rest\"\nmethod = \"cubic\"\nsmooth_normals = true\n",
        )
        .unwrap();
        assert_eq!(s.objects.len(), 1);
    }

    #[test]
    fn bad_fluid_keys_name_the_key() {
        let e =
            scene("particles = \"cube_2366_particles.vtk\"\nradius = 0.025\nmethod = \"newton\"\n")
                .unwrap_err()
                .to_string();
        assert!(
            e.starts_with("f.toml:9:10: key `object[0].method`: unknown method"),
            "{e}"
        );
        let e = scene("particles = \"missing.bgeo\"\nradius = 0.025\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("key `object[0].particles`") && e.contains("missing.bgeo"),
            "{e}"
        );
        let e =
            scene("particles = \"cube_2366_particles.vtk\"\nradius = 0.025\ncell_size = -1.0\n")
                .unwrap_err()
                .to_string();
        assert!(e.contains("key `object[0].cell_size`"), "{e}");
        let e = scene("radius = 0.025\n").unwrap_err().to_string();
        assert!(
            e.contains("object[0].particles") && e.contains("missing"),
            "{e}"
        );
        let e = scene("particles = \"cube_2366_particles.vtk\"\nradius = 0.025\npath = \"x\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a key of shape `fluid`"), "{e}");
    }

    /// A `particles` pattern reads the file of the frame asked for (frame 0 without one);
    /// a missing frame and a malformed pattern are errors at the key, naming the frame.
    #[test]
    fn particle_patterns_read_the_frame_asked_for() {
        let dir = std::env::temp_dir().join(format!("raycast-scene-frames-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/fluid");
        std::fs::copy(src.join("cube_2366_particles.vtk"), dir.join("f_0000.vtk")).unwrap();
        std::fs::copy(src.join("cube_2366_particles.vtk"), dir.join("f_0001.vtk")).unwrap();
        std::fs::write(dir.join("f_0003.vtk"), b"\x00\xffgarbage").unwrap();
        let scene = |particles: &str, frame: Option<u64>| {
            let text = format!(
                "[camera]\neye = [0.0, 1.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n\n[[object]]\nshape = \"fluid\"\nparticles = \"{particles}\"\nradius = 0.025\n"
            );
            let over = crate::Overrides {
                frame,
                ..Default::default()
            };
            Scene::parse_with(&text, "f.toml", &dir, &over)
        };
        assert_eq!(scene("f_{:04}.vtk", Some(1)).unwrap().frame, Some(1));
        assert_eq!(scene("f_{:04}.vtk", None).unwrap().frame, Some(0));
        assert_eq!(scene("f_0001.vtk", Some(1)).unwrap().frame, None);
        let e = scene("f_{:04}.vtk", Some(2)).unwrap_err().to_string();
        assert!(
            e.starts_with("f.toml:7:13: key `object[0].particles`: frame 2: ")
                && e.contains("f_0002.vtk"),
            "{e}"
        );
        let e = scene("f_{:04}.vtk", Some(3)).unwrap_err().to_string();
        assert!(
            e.starts_with("f.toml:7:13: key `object[0].particles`: frame 3: ")
                && e.contains("f_0003.vtk"),
            "{e}"
        );
        let e = scene("f_{}.vtk", Some(1)).unwrap_err().to_string();
        assert!(e.contains("frame 1: ") && e.contains("f_1.vtk"), "{e}");
        let e = scene("f_{:x}.vtk", Some(1)).unwrap_err().to_string();
        assert!(
            e.starts_with("f.toml:7:13: key `object[0].particles`: `{:x}` at byte 2 is not a frame placeholder"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// `raycast info` reports the fluid's grid as the fluid crate counts it: dense blocks,
    /// tiles and the build's stages, and the component's bytes are the grid's.
    #[test]
    fn info_reports_dense_blocks_tiles_and_build_stages() {
        let s = scene(
            "particles = \"dam_break_frame_23_24389_particles.bgeo\"\nradius = 0.025\ncell_size = 1.0\n",
        )
        .unwrap();
        let c = s
            .components
            .iter()
            .find(|c| c.name.starts_with("fluid"))
            .unwrap();
        let file = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../assets/fluid/dam_break_frame_23_24389_particles.bgeo");
        let mut params = raycast_fluid::FluidParams::new(0.025);
        params.cell_size = 1.0;
        let stats = raycast_fluid::Fluid::load(file, &params)
            .unwrap()
            .grid()
            .stats();
        assert!(stats.tiles > 0 && stats.dense_blocks > 0, "{stats:?}");
        assert_eq!(c.bytes, stats.bytes);
        assert_eq!(c.detail, super::fluid_detail(&stats));
        for part in [
            &format!("{} grid blocks: {} dense", stats.blocks, stats.dense_blocks),
            &format!("{} tiles", stats.tiles),
            "neighbours",
            "mapping",
        ] {
            assert!(c.detail.contains(part), "{part}: {}", c.detail);
        }
    }
}
