//! Image textures: the one loader, on the `image` crate (PNG and JPEG), behind the scene's
//! `texture` key and the base-colour maps that mesh files name (MTL `map_Kd`, glTF
//! `baseColorTexture`, as files, buffer views or `data:` URIs).
//!
//! 8- and 16-bit images are sRGB-encoded (the PNG and JPEG default, and what glTF 2.0
//! §3.9.2 prescribes for base colour): each channel is decoded to linear with the
//! IEC 61966-2-1 curve. Grey images give grey texels; alpha is dropped.

use crate::SceneError;
use crate::ctx::{Ctx, TextureKey};
use image::{DynamicImage, ImageFormat, ImageReader};
use raycast_mesh::{TextureRef, TextureSource};
use raycast_render::{Texture, TextureError};
use std::io::Cursor;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Why an image cannot be used as a texture; every variant names the image.
#[derive(Debug, thiserror::Error)]
pub enum ImageLoadError {
    /// The file could not be read.
    #[error("{image}: cannot read: {source}")]
    Io {
        /// The file.
        image: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The bytes are not an image `image` decodes (or one too large for its limits).
    #[error("{image}: cannot decode the image: {source}")]
    Decode {
        /// The file, or the embedded image's label.
        image: String,
        /// The decoder's error.
        source: image::ImageError,
    },
    /// The decoded image is not a usable texture.
    #[error("{image}: {source}")]
    Texture {
        /// The file, or the embedded image's label.
        image: String,
        /// Why.
        source: TextureError,
    },
}

/// sRGB-encoded value in `[0, 1]` → linear (IEC 61966-2-1).
#[inline]
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A decoded image as linear RGB texels, row 0 at the top.
fn linear(img: &DynamicImage, image: &str) -> Result<Texture, ImageLoadError> {
    let (w, h) = (img.width(), img.height());
    let texels = match img {
        // Float images are linear already.
        DynamicImage::ImageRgb32F(_) | DynamicImage::ImageRgba32F(_) => img
            .to_rgb32f()
            .pixels()
            .map(|p| glam::Vec3::from_array(p.0))
            .collect(),
        _ if img.color().bytes_per_pixel() / img.color().channel_count() == 1 => {
            let lut: [f32; 256] = std::array::from_fn(|i| srgb_to_linear(i as f32 / 255.0));
            img.to_rgb8()
                .pixels()
                .map(|p| glam::Vec3::from_array(p.0.map(|c| lut[usize::from(c)])))
                .collect()
        }
        _ => img
            .to_rgb32f()
            .pixels()
            .map(|p| glam::Vec3::from_array(p.0.map(srgb_to_linear)))
            .collect(),
    };
    Texture::new(w, h, texels).map_err(|source| ImageLoadError::Texture {
        image: image.to_owned(),
        source,
    })
}

/// Decodes an image file (its format found from its bytes, else its extension).
pub fn load_file(path: &Path) -> Result<Texture, ImageLoadError> {
    let image = path.display().to_string();
    let io = |source| ImageLoadError::Io {
        image: image.clone(),
        source,
    };
    let bytes = std::fs::read(path).map_err(io)?;
    let hint = ImageFormat::from_path(path).ok();
    decode(&bytes, hint, &image)
}

/// Decodes encoded image bytes; `hint` is used when the bytes do not say their format.
/// `image` names them in errors.
pub fn decode(
    bytes: &[u8],
    hint: Option<ImageFormat>,
    image: &str,
) -> Result<Texture, ImageLoadError> {
    let fail = |source| ImageLoadError::Decode {
        image: image.to_owned(),
        source,
    };
    let mut reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| fail(image::ImageError::IoError(e)))?;
    if let (None, Some(f)) = (reader.format(), hint) {
        reader.set_format(f);
    }
    linear(&reader.decode().map_err(fail)?, image)
}

/// Decodes the image a mesh file's material names.
pub fn load_ref(r: &TextureRef) -> Result<Texture, ImageLoadError> {
    match &r.source {
        TextureSource::File(path) => load_file(path),
        TextureSource::Embedded { bytes, mime, label } => decode(
            bytes,
            mime.as_deref().and_then(ImageFormat::from_mime_type),
            label,
        ),
    }
}

fn canonical(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

impl Ctx<'_> {
    /// The index in `World::textures` of the image file `path` (the scene's `texture`
    /// key, relative to the scene), loaded once however many materials name it.
    pub(crate) fn texture_file(
        &mut self,
        path: &Path,
        span: Range<usize>,
        key: &str,
    ) -> Result<u32, SceneError> {
        let id = (canonical(path), String::new());
        self.texture_index(id, || load_file(path))
            .map_err(|e| self.err(span, key, e.to_string()))
    }

    /// The index in `World::textures` of the image a mesh file's material names, loaded
    /// once. The error names the image and the file that refers to it.
    pub(crate) fn texture_ref(&mut self, r: &TextureRef, material: &str) -> Result<u32, String> {
        let id = match &r.source {
            TextureSource::File(p) => (canonical(p), String::new()),
            TextureSource::Embedded { label, .. } => (canonical(&r.referrer), label.clone()),
        };
        self.texture_index(id, || load_ref(r)).map_err(|e| {
            format!(
                "{}: material \"{material}\": base-colour texture {e}",
                r.referrer.display()
            )
        })
    }

    fn texture_index(
        &mut self,
        id: TextureKey,
        load: impl FnOnce() -> Result<Texture, ImageLoadError>,
    ) -> Result<u32, ImageLoadError> {
        if let Some(&i) = self.texture_ids.get(&id) {
            return Ok(i);
        }
        let i = self.textures.len() as u32;
        self.textures.push(load()?);
        self.texture_ids.insert(id, i);
        Ok(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use image::{ImageBuffer, Luma, Rgb};

    fn encode(img: DynamicImage, format: ImageFormat) -> Vec<u8> {
        let mut out = Cursor::new(Vec::new());
        img.write_to(&mut out, format).unwrap();
        out.into_inner()
    }

    #[test]
    fn srgb_decodes_to_linear() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        // The curve's published value for 128/255.
        assert!((srgb_to_linear(128.0 / 255.0) - 0.215_861).abs() < 1e-5);
        // The linear segment below the knee.
        assert!((srgb_to_linear(0.04) - 0.04 / 12.92).abs() < 1e-9);
    }

    #[test]
    fn png_8_and_16_bit_and_grey_decode_alike() {
        let rgb = ImageBuffer::from_fn(2, 1, |x, _| Rgb([if x == 0 { 255u8 } else { 128 }, 0, 64]));
        let t = decode(&encode(rgb.into(), ImageFormat::Png), None, "a.png").unwrap();
        assert_eq!((t.width(), t.height()), (2, 1));
        assert_eq!(t.texel(0, 0).x, 1.0);
        let want = srgb_to_linear(128.0 / 255.0);
        assert!((t.texel(1, 0).x - want).abs() < 1e-6);
        assert!((t.texel(1, 0).z - srgb_to_linear(64.0 / 255.0)).abs() < 1e-6);
        // 16 bits: 0x8080 is 128/255 exactly.
        let wide = ImageBuffer::from_pixel(1, 1, Rgb([0x8080u16, 0, 0]));
        let t = decode(
            &encode(DynamicImage::ImageRgb16(wide), ImageFormat::Png),
            None,
            "w.png",
        )
        .unwrap();
        assert!((t.texel(0, 0).x - want).abs() < 1e-5);
        let grey = ImageBuffer::from_pixel(1, 1, Luma([128u8]));
        let t = decode(&encode(grey.into(), ImageFormat::Png), None, "g.png").unwrap();
        assert!((t.texel(0, 0) - Vec3::splat(want)).abs().max_element() < 1e-6);
    }

    #[test]
    fn jpeg_decodes() {
        // JPEG is lossy: a flat colour comes back within a few levels.
        let flat = ImageBuffer::from_pixel(16, 16, Rgb([200u8, 100, 30]));
        let t = decode(&encode(flat.into(), ImageFormat::Jpeg), None, "a.jpg").unwrap();
        let want = Vec3::new(200.0, 100.0, 30.0).map(|c| srgb_to_linear(c / 255.0));
        let got = t.texel(8, 8);
        assert!((got - want).abs().max_element() < 0.02, "{got} vs {want}");
    }

    #[test]
    fn bad_bytes_and_missing_files_name_the_image() {
        let e = decode(b"not an image", None, "junk.png").unwrap_err();
        assert!(matches!(e, ImageLoadError::Decode { .. }), "{e}");
        assert!(e.to_string().starts_with("junk.png: cannot decode"), "{e}");
        // A truncated PNG: the signature is right, the data is not.
        let rgb = ImageBuffer::from_pixel(4, 4, Rgb([1u8, 2, 3]));
        let png = encode(rgb.into(), ImageFormat::Png);
        let e = decode(&png[..png.len() / 2], None, "cut.png").unwrap_err();
        assert!(e.to_string().starts_with("cut.png: cannot decode"), "{e}");
        let e = load_file(Path::new("no_such_dir/none.png")).unwrap_err();
        assert!(matches!(e, ImageLoadError::Io { .. }), "{e}");
        assert!(
            e.to_string()
                .starts_with("no_such_dir/none.png: cannot read"),
            "{e}"
        );
    }
}
