//! The film: linear RGB plus AOV planes, and image output.
//!
//! PNG output is 8-bit sRGB after a tone map: the linear value is scaled by `2^exposure`,
//! compressed by a curve that rolls highlights off smoothly (the ACES filmic fit of
//! Narkowicz 2015, `x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14)`, or Reinhard's `x / (1 + x)`),
//! then encoded with the sRGB transfer function (IEC 61966-2-1) and rounded. EXR output
//! (feature `exr`) stores the linear values as 32-bit floats in channels `R`, `G`, `B` and
//! the requested AOVs (see [`Aov`]).

use glam::Vec3;
use std::path::{Path, PathBuf};

/// An arbitrary output variable, taken from the first (pixel-centre) sample of each pixel.
/// Every AOV is stored as 32-bit float EXR channels; ids are integers held exactly in f32
/// (exact up to 2^24).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Aov {
    /// Channel `t`: distance along the unit-length primary ray to the hit, `+inf` on a miss.
    T,
    /// Channels `normal.X`, `normal.Y`, `normal.Z`: the unit geometric normal in world space
    /// (as the shape reports it, not flipped toward the camera), `0` on a miss.
    Normal,
    /// Channel `object_id`: the index of the object in scene order, `-1` on a miss.
    ObjectId,
    /// Channel `prim_id`: the triangle index within a mesh, `-1` for analytic shapes and misses.
    PrimId,
}

impl Aov {
    /// Every AOV, in channel order.
    pub const ALL: [Self; 4] = [Self::T, Self::Normal, Self::ObjectId, Self::PrimId];

    /// The name used on the command line (`--aov t,normal,object_id,prim_id`).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::T => "t",
            Self::Normal => "normal",
            Self::ObjectId => "object_id",
            Self::PrimId => "prim_id",
        }
    }

    /// The AOV with that name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The EXR channel names this AOV writes.
    #[must_use]
    pub const fn channels(self) -> &'static [&'static str] {
        match self {
            Self::T => &["t"],
            Self::Normal => &["normal.X", "normal.Y", "normal.Z"],
            Self::ObjectId => &["object_id"],
            Self::PrimId => &["prim_id"],
        }
    }
}

/// The highlight compression curve of a [`ToneMap`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Curve {
    /// The ACES filmic fit of Narkowicz 2015 (the default): a gentle toe and shoulder.
    #[default]
    Aces,
    /// Reinhard 2002, `x / (1 + x)`.
    Reinhard,
}

impl Curve {
    /// The lower-case name used in scene files.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Aces => "aces",
            Self::Reinhard => "reinhard",
        }
    }

    /// The curve with that name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::Aces, Self::Reinhard]
            .into_iter()
            .find(|c| c.name() == name)
    }

    #[inline]
    fn apply(self, x: f32) -> f32 {
        match self {
            Self::Aces => (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14),
            Self::Reinhard => x / (1.0 + x),
        }
    }
}

/// Linear radiance → display value: `curve(2^exposure · x)`, then sRGB encoding.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ToneMap {
    /// Exposure in stops (`0` leaves the scale alone, `+1` doubles it).
    pub exposure: f32,
    /// Highlight compression.
    pub curve: Curve,
}

impl ToneMap {
    /// One linear channel value to an 8-bit sRGB code. NaN and negative values map to 0,
    /// `+inf` to 255.
    #[inline]
    #[must_use]
    pub fn encode(&self, x: f32) -> u8 {
        let x = x * self.exposure.exp2();
        let y = if x >= f32::MAX {
            1.0
        } else if x > 0.0 {
            self.curve.apply(x).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (srgb_oetf(y) * 255.0 + 0.5) as u8
    }
}

/// The sRGB transfer function on `[0, 1]`.
#[inline]
#[must_use]
pub fn srgb_oetf(y: f32) -> f32 {
    if y <= 0.003_130_8 {
        12.92 * y
    } else {
        1.055 * y.powf(1.0 / 2.4) - 0.055
    }
}

/// What the integrator records at a pixel's first sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AovSample {
    /// Distance along the unit primary ray (`+inf` on a miss).
    pub t: f32,
    /// Unit geometric normal (zero on a miss).
    pub normal: Vec3,
    /// Object index (`-1` on a miss).
    pub object_id: i32,
    /// Triangle index (`-1` when none).
    pub prim_id: i32,
    /// Albedo of the first hit's material (its diffuse or base colour; zero on a miss).
    pub albedo: Vec3,
}

impl AovSample {
    /// The record of a ray that hit nothing.
    pub const MISS: Self = Self {
        t: f32::INFINITY,
        normal: Vec3::ZERO,
        object_id: -1,
        prim_id: -1,
        albedo: Vec3::ZERO,
    };
}

/// Why an image cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The file could not be created or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// Output path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The PNG encoder failed.
    #[error("{}: PNG encoding failed: {source}", path.display())]
    Png {
        /// Output path.
        path: PathBuf,
        /// The encoder error.
        source: png::EncodingError,
    },
    /// The EXR writer failed.
    #[cfg(feature = "exr")]
    #[error("{}: EXR writing failed: {source}", path.display())]
    Exr {
        /// Output path.
        path: PathBuf,
        /// The writer error.
        source: exr::error::Error,
    },
    /// The extension names no format this build writes.
    #[error("{}: unsupported output format (use .png{})", path.display(), if cfg!(feature = "exr") { " or .exr" } else { "; .exr needs the `exr` feature" })]
    UnsupportedFormat {
        /// Output path.
        path: PathBuf,
    },
    /// AOVs were requested for an output that cannot hold them.
    #[error("{}: AOVs need EXR output (.exr)", path.display())]
    AovNeedsExr {
        /// Output path.
        path: PathBuf,
    },
}

/// A `width × height` image of linear RGB with its AOV planes, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    width: u32,
    height: u32,
    rgb: Vec<Vec3>,
    aov: Vec<AovSample>,
}

impl Film {
    /// A black film with every AOV at its miss value.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        Self {
            width,
            height,
            rgb: vec![Vec3::ZERO; n],
            aov: vec![AovSample::MISS; n],
        }
    }

    /// Width in pixels.
    #[inline]
    #[must_use]
    pub const fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[inline]
    #[must_use]
    pub const fn height(&self) -> u32 {
        self.height
    }

    #[inline]
    fn index(&self, i: u32, j: u32) -> usize {
        j as usize * self.width as usize + i as usize
    }

    /// The linear RGB of pixel `(i, j)`.
    #[inline]
    #[must_use]
    pub fn rgb(&self, i: u32, j: u32) -> Vec3 {
        self.rgb[self.index(i, j)]
    }

    /// The AOV record of pixel `(i, j)`.
    #[inline]
    #[must_use]
    pub fn aov(&self, i: u32, j: u32) -> AovSample {
        self.aov[self.index(i, j)]
    }

    /// Stores pixel `(i, j)`.
    #[inline]
    pub fn set(&mut self, i: u32, j: u32, rgb: Vec3, aov: AovSample) {
        let k = self.index(i, j);
        self.rgb[k] = rgb;
        self.aov[k] = aov;
    }

    /// All pixels' linear RGB in row-major order.
    #[must_use]
    pub fn pixels(&self) -> &[Vec3] {
        &self.rgb
    }

    /// All pixels' AOV records in row-major order.
    #[must_use]
    pub fn aov_samples(&self) -> &[AovSample] {
        &self.aov
    }

    /// The image as 8-bit sRGB triples, row-major.
    #[must_use]
    pub fn to_srgb8(&self, tone: ToneMap) -> Vec<u8> {
        self.rgb
            .iter()
            .flat_map(|c| [tone.encode(c.x), tone.encode(c.y), tone.encode(c.z)])
            .collect()
    }

    /// Writes by extension: `.png` (tone-mapped, no AOVs) or `.exr` (linear, with `aovs`).
    pub fn write(&self, path: &Path, tone: ToneMap, aovs: &[Aov]) -> Result<(), ImageError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") if aovs.is_empty() => self.write_png(path, tone),
            Some("png") => Err(ImageError::AovNeedsExr {
                path: path.to_owned(),
            }),
            #[cfg(feature = "exr")]
            Some("exr") => self.write_exr(path, aovs),
            _ => Err(ImageError::UnsupportedFormat {
                path: path.to_owned(),
            }),
        }
    }

    /// Writes an 8-bit sRGB PNG after the tone map `tone`.
    pub fn write_png(&self, path: &Path, tone: ToneMap) -> Result<(), ImageError> {
        let io = |source| ImageError::Io {
            path: path.to_owned(),
            source,
        };
        let png_err = |source| ImageError::Png {
            path: path.to_owned(),
            source,
        };
        let file = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
        let mut enc = png::Encoder::new(file, self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut w = enc.write_header().map_err(png_err)?;
        w.write_image_data(&self.to_srgb8(tone)).map_err(png_err)?;
        w.finish().map_err(png_err)
    }

    /// Writes a 32-bit float EXR with channels `R`, `G`, `B` and those of `aovs`.
    #[cfg(feature = "exr")]
    pub fn write_exr(&self, path: &Path, aovs: &[Aov]) -> Result<(), ImageError> {
        use exr::prelude::{
            AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes,
            WritableImage,
        };
        let plane = |f: &dyn Fn(usize) -> f32| (0..self.rgb.len()).map(f).collect::<Vec<f32>>();
        let mut channels = vec![
            ("R", plane(&|k| self.rgb[k].x)),
            ("G", plane(&|k| self.rgb[k].y)),
            ("B", plane(&|k| self.rgb[k].z)),
        ];
        for aov in Aov::ALL.into_iter().filter(|a| aovs.contains(a)) {
            match aov {
                Aov::T => channels.push(("t", plane(&|k| self.aov[k].t))),
                Aov::Normal => {
                    channels.push(("normal.X", plane(&|k| self.aov[k].normal.x)));
                    channels.push(("normal.Y", plane(&|k| self.aov[k].normal.y)));
                    channels.push(("normal.Z", plane(&|k| self.aov[k].normal.z)));
                }
                Aov::ObjectId => {
                    channels.push(("object_id", plane(&|k| self.aov[k].object_id as f32)))
                }
                Aov::PrimId => channels.push(("prim_id", plane(&|k| self.aov[k].prim_id as f32))),
            }
        }
        let list: Vec<AnyChannel<FlatSamples>> = channels
            .into_iter()
            .map(|(name, v)| AnyChannel::new(name, FlatSamples::F32(v)))
            .collect();
        let size = (self.width as usize, self.height as usize);
        let layer = Layer::new(
            size,
            LayerAttributes::default(),
            Encoding::FAST_LOSSLESS,
            AnyChannels::sort(list.into()),
        );
        Image::from_layer(layer)
            .write()
            .to_file(path)
            .map_err(|source| ImageError::Exr {
                path: path.to_owned(),
                source,
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tone_map_is_monotonic_and_rolls_off_highlights() {
        for curve in [Curve::Aces, Curve::Reinhard] {
            let tm = ToneMap {
                exposure: 0.0,
                curve,
            };
            let codes: Vec<u8> = (0..200).map(|k| tm.encode(k as f32 * 0.05)).collect();
            assert!(
                codes.windows(2).all(|w| w[0] <= w[1]),
                "{curve:?} not monotonic"
            );
            assert_eq!(tm.encode(0.0), 0);
            // Values above 1 are not clipped flat: 1, 2 and 4 stay distinguishable.
            assert!(
                tm.encode(1.0) < tm.encode(2.0) && tm.encode(2.0) < tm.encode(4.0),
                "{curve:?}"
            );
            assert_eq!(tm.encode(f32::INFINITY), 255);
            assert_eq!(tm.encode(f32::NAN), 0);
            assert_eq!(tm.encode(-3.0), 0);
        }
        // Exposure +1 stop equals doubling the input.
        let (a, b) = (
            ToneMap {
                exposure: 1.0,
                curve: Curve::Aces,
            },
            ToneMap::default(),
        );
        assert_eq!(a.encode(0.3), b.encode(0.6));
    }

    #[test]
    fn srgb_matches_reference_points() {
        assert_eq!(srgb_oetf(0.0), 0.0);
        assert!((srgb_oetf(1.0) - 1.0).abs() < 1e-6);
        // 18% grey encodes to about 46% (code 118).
        assert!((srgb_oetf(0.18) * 255.0 - 117.65).abs() < 0.05);
    }

    #[test]
    fn aov_names_round_trip() {
        for a in Aov::ALL {
            assert_eq!(Aov::from_name(a.name()), Some(a));
        }
        assert_eq!(Aov::from_name("depth"), None);
        assert_eq!(Aov::Normal.channels(), ["normal.X", "normal.Y", "normal.Z"]);
    }

    #[test]
    fn write_refuses_unknown_formats_and_aovs_in_png() {
        let f = Film::new(2, 2);
        let dir = std::env::temp_dir();
        assert!(matches!(
            f.write(&dir.join("x.jpg"), ToneMap::default(), &[]),
            Err(ImageError::UnsupportedFormat { .. })
        ));
        assert!(matches!(
            f.write(&dir.join("x.png"), ToneMap::default(), &[Aov::T]),
            Err(ImageError::AovNeedsExr { .. })
        ));
    }

    #[cfg(feature = "exr")]
    #[test]
    fn exr_round_trips_channels() {
        use exr::prelude::ReadChannels;
        use exr::prelude::ReadLayers;
        let mut f = Film::new(3, 2);
        f.set(
            1,
            0,
            Vec3::new(1.5, 2.0, 3.0),
            AovSample {
                t: 2.5,
                normal: Vec3::Y,
                object_id: 7,
                prim_id: 12,
                albedo: Vec3::ONE,
            },
        );
        let path =
            std::env::temp_dir().join(format!("raycast-render-film-{}.exr", std::process::id()));
        f.write_exr(&path, &Aov::ALL).unwrap();
        let img = exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .from_file(&path)
            .unwrap();
        std::fs::remove_file(&path).ok();
        let layer = &img.layer_data;
        let get = |name: &str| {
            let c = layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name.to_string() == name)
                .unwrap_or_else(|| panic!("{name}"));
            c.sample_data.values_as_f32().collect::<Vec<f32>>()
        };
        assert_eq!(get("R")[1], 1.5);
        assert_eq!(get("B")[1], 3.0);
        assert_eq!(get("t")[1], 2.5);
        assert_eq!(get("t")[0], f32::INFINITY);
        assert_eq!(get("normal.Y")[1], 1.0);
        assert_eq!(get("object_id"), [-1.0, 7.0, -1.0, -1.0, -1.0, -1.0]);
        assert_eq!(get("prim_id")[1], 12.0);
        assert_eq!(layer.channel_data.list.len(), 9);
    }
}
