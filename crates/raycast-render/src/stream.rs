//! Images written and read by blocks of rows, so that no image is ever held whole.
//!
//! A render hands its finished rows to [`write_image`] as film strips (a [`Film`] over
//! whole rows of the window, top to bottom), and each strip goes to the file at once:
//! PNG rows through the `png` crate's streaming writer, EXR scan lines as one chunk each
//! through the `exr` crate's block writer. An EXR is written as OpenEXR scan-line blocks of
//! one line (RLE compression) in increasing line order (`lineOrder` INCREASING_Y,
//! OpenEXR's "File Layout": the offset table and the chunks follow the order of the
//! lines), so the bytes of an image depend only on its pixels and channels: a render, a
//! merge of crops and a merge of sample splits of the same image are the same file. The
//! exr crate fills the offset table in after the last chunk, the only part of the file
//! that waits; it holds one `u64` per line.
//!
//! [`ExrRows`] reads such a file back block by block, in the same order.

use crate::film::{Aov, Film, ImageError, ToneMap, Window, write_atomically};
use std::io::Write;
use std::path::Path;

/// Samples `start..end` of the `spp` of every pixel: what one machine of a sample-split
/// farm renders (`raycast render --samples A..B`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SampleSplit {
    /// First sample index.
    pub start: u32,
    /// One past the last sample index.
    pub end: u32,
    /// Samples per pixel of the whole render (the strata depend on it).
    pub spp: u32,
}

impl SampleSplit {
    /// The EXR header attribute a split carries (a text attribute).
    pub const ATTRIBUTE: &'static str = "raycastSamples";

    /// Whether the split is every sample of the render.
    #[inline]
    #[must_use]
    pub const fn is_whole(&self) -> bool {
        self.start == 0 && self.end == self.spp
    }

    /// The text of [`SampleSplit::ATTRIBUTE`]: `start..end of spp`.
    #[must_use]
    pub fn text(&self) -> String {
        format!("{}..{} of {}", self.start, self.end, self.spp)
    }

    /// Reads [`SampleSplit::text`] back (`None` unless `start < end ≤ spp`).
    #[must_use]
    pub fn parse(text: &str) -> Option<Self> {
        let (range, spp) = text.split_once(" of ")?;
        let (a, b) = range.split_once("..")?;
        let s = Self {
            start: a.trim().parse().ok()?,
            end: b.trim().parse().ok()?,
            spp: spp.trim().parse().ok()?,
        };
        (s.start < s.end && s.end <= s.spp).then_some(s)
    }
}

/// What an image file holds: the full image size, the window of it, the AOV channels
/// (EXR), the tone map (PNG) and, for a sample split, its samples.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageSpec {
    /// Width and height of the whole image.
    pub full: (u32, u32),
    /// The pixels written (the EXR data window; a PNG is the window alone).
    pub window: Window,
    /// AOV channels after `R`, `G`, `B` (EXR only).
    pub aovs: Vec<Aov>,
    /// PNG tone map.
    pub tone: ToneMap,
    /// The samples of a sample-split render (EXR only; `None` for every sample).
    pub split: Option<SampleSplit>,
}

/// Where a render or a merge sends its finished rows: film strips covering the whole width
/// of the window, in increasing row order, together covering the window once.
pub type StripSink<'a> = dyn FnMut(&Film) -> Result<(), ImageError> + Send + 'a;

enum Format {
    Png,
    #[cfg(feature = "exr")]
    Exr,
}

fn format_of(path: &Path, spec: &ImageSpec) -> Result<Format, ImageError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") if spec.aovs.is_empty() && spec.split.is_none() => Ok(Format::Png),
        Some("png") => Err(ImageError::AovNeedsExr {
            path: path.to_owned(),
        }),
        #[cfg(feature = "exr")]
        Some("exr") => Ok(Format::Exr),
        _ => Err(ImageError::UnsupportedFormat {
            path: path.to_owned(),
        }),
    }
}

/// Writes the image `spec` describes to `path` (`.png` or `.exr`), atomically: `fill` gets a
/// [`StripSink`] and sends it every row of the window in order, top to bottom; each strip
/// is encoded and written as it arrives. The file is renamed into place only when `fill`
/// succeeds and every row arrived; otherwise the temporary file is removed and `path`
/// keeps what it held. `fill`'s own error is returned as it is.
pub fn write_image<T, E: From<ImageError>>(
    path: &Path,
    spec: &ImageSpec,
    fill: impl FnOnce(&mut StripSink<'_>) -> Result<T, E>,
) -> Result<T, E> {
    let format = format_of(path, spec)?;
    let (mut value, mut failure, mut fill) = (None, None, Some(fill));
    let written = write_atomically(path, |file| {
        let mut run = |sink: &mut StripSink<'_>| match fill.take().map(|f| f(sink)) {
            Some(Ok(v)) => {
                value = Some(v);
                true
            }
            Some(Err(e)) => {
                failure = Some(e);
                false
            }
            None => false,
        };
        match format {
            Format::Png => write_png(file, path, spec, &mut run),
            #[cfg(feature = "exr")]
            Format::Exr => write_exr(file, path, spec, &mut run),
        }
    });
    if let Some(e) = failure {
        return Err(e);
    }
    written?;
    value.ok_or_else(|| {
        E::from(ImageError::Io {
            path: path.to_owned(),
            source: std::io::Error::other("no image was produced"),
        })
    })
}

/// The error that keeps a staged file from being renamed into place when `fill` failed
/// (the caller returns `fill`'s own error instead).
fn stopped(path: &Path) -> ImageError {
    ImageError::Io {
        path: path.to_owned(),
        source: std::io::Error::other("the image was not finished"),
    }
}

/// The error for rows that do not continue the image where it stands.
fn out_of_order(path: &Path, strip: &Film, next: u32, spec: &ImageSpec) -> ImageError {
    ImageError::Io {
        path: path.to_owned(),
        source: std::io::Error::other(format!(
            "rows {}..{} of columns {}..{} sent where row {next} of window {} was due",
            strip.window().y0,
            strip.window().y1,
            strip.window().x0,
            strip.window().x1,
            spec.window
        )),
    }
}

/// Runs `fill` on a sink: `true` when it succeeded, `false` when it failed (its error is
/// kept by [`write_image`], which returns it).
type Run<'r> = dyn FnMut(&mut StripSink<'_>) -> bool + 'r;

fn write_png(
    file: &mut std::io::BufWriter<std::fs::File>,
    path: &Path,
    spec: &ImageSpec,
    run: &mut Run<'_>,
) -> Result<(), ImageError> {
    let png_err = |source| ImageError::Png {
        path: path.to_owned(),
        source,
    };
    let mut enc = png::Encoder::new(file, spec.window.width(), spec.window.height());
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut writer = enc.write_header().map_err(png_err)?;
    let mut stream = writer.stream_writer().map_err(png_err)?;
    let mut next = spec.window.y0;
    let ok = run(&mut |strip: &Film| {
        if strip.window().y0 != next || strip.window().x0 != spec.window.x0 {
            return Err(out_of_order(path, strip, next, spec));
        }
        next = strip.window().y1;
        stream
            .write_all(&strip.to_srgb8(spec.tone))
            .map_err(|source| ImageError::Io {
                path: path.to_owned(),
                source,
            })
    });
    if !ok {
        // `fill` failed: the staged file must not be renamed into place.
        return Err(stopped(path));
    }
    if next != spec.window.y1 {
        return Err(ImageError::Io {
            path: path.to_owned(),
            source: std::io::Error::other(format!(
                "only rows up to {next} of window {} were written",
                spec.window
            )),
        });
    }
    stream.finish().map_err(png_err)?;
    writer.finish().map_err(png_err)
}

/// One EXR channel and where its values live in a [`Film`].
#[cfg(feature = "exr")]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Chan {
    R,
    G,
    B,
    T,
    NormalX,
    NormalY,
    NormalZ,
    ObjectId,
    PrimId,
    AlbedoR,
    AlbedoG,
    AlbedoB,
    Samples,
}

/// Every channel raycast writes, by name.
#[cfg(feature = "exr")]
const CHANNELS: [(&str, Chan); 13] = [
    ("R", Chan::R),
    ("G", Chan::G),
    ("B", Chan::B),
    ("t", Chan::T),
    ("normal.X", Chan::NormalX),
    ("normal.Y", Chan::NormalY),
    ("normal.Z", Chan::NormalZ),
    ("object_id", Chan::ObjectId),
    ("prim_id", Chan::PrimId),
    ("albedo.R", Chan::AlbedoR),
    ("albedo.G", Chan::AlbedoG),
    ("albedo.B", Chan::AlbedoB),
    ("samples", Chan::Samples),
];

#[cfg(feature = "exr")]
impl Chan {
    fn named(name: &str) -> Option<Self> {
        CHANNELS.iter().find(|(n, _)| *n == name).map(|c| c.1)
    }

    /// The value of pixel `k` (storage order) of `film`.
    #[inline]
    fn get(self, film: &Film, k: usize) -> f32 {
        let (c, a) = (&film.rgb[k], &film.aov[k]);
        match self {
            Self::R => c.x,
            Self::G => c.y,
            Self::B => c.z,
            Self::T => a.t,
            Self::NormalX => a.normal.x,
            Self::NormalY => a.normal.y,
            Self::NormalZ => a.normal.z,
            Self::ObjectId => a.object_id as f32,
            Self::PrimId => a.prim_id as f32,
            Self::AlbedoR => a.albedo.x,
            Self::AlbedoG => a.albedo.y,
            Self::AlbedoB => a.albedo.z,
            Self::Samples => film.samples[k] as f32,
        }
    }

    /// Stores `v` as the value of pixel `k` of `film`.
    #[inline]
    fn set(self, film: &mut Film, k: usize, v: f32) {
        let a = &mut film.aov[k];
        match self {
            Self::R => film.rgb[k].x = v,
            Self::G => film.rgb[k].y = v,
            Self::B => film.rgb[k].z = v,
            Self::T => a.t = v,
            Self::NormalX => a.normal.x = v,
            Self::NormalY => a.normal.y = v,
            Self::NormalZ => a.normal.z = v,
            Self::ObjectId => a.object_id = v as i32,
            Self::PrimId => a.prim_id = v as i32,
            Self::AlbedoR => a.albedo.x = v,
            Self::AlbedoG => a.albedo.y = v,
            Self::AlbedoB => a.albedo.z = v,
            Self::Samples => film.samples[k] = v as u32,
        }
    }
}

/// The channels of an image with `aovs`, in the order OpenEXR stores them (sorted by
/// name, bytewise).
#[cfg(feature = "exr")]
fn channel_order(aovs: &[Aov]) -> Vec<(&'static str, Chan)> {
    let mut names: Vec<&'static str> = vec!["R", "G", "B"];
    for a in Aov::ALL.into_iter().filter(|a| aovs.contains(a)) {
        names.extend_from_slice(a.channels());
    }
    names.sort_unstable();
    names
        .into_iter()
        .filter_map(|n| Chan::named(n).map(|c| (n, c)))
        .collect()
}

#[cfg(feature = "exr")]
fn exr_error(path: &Path, reading: bool) -> impl Fn(exr::error::Error) -> ImageError + '_ {
    move |source| ImageError::Exr {
        path: path.to_owned(),
        reading,
        source,
    }
}

/// The header of the EXR `spec` describes: one layer of 32-bit float scan lines, RLE,
/// one line per block, increasing line order.
#[cfg(feature = "exr")]
fn exr_header(spec: &ImageSpec) -> exr::meta::header::Header {
    use exr::meta::attribute::{AttributeValue, ChannelDescription, LineOrder, SampleType, Text};
    use exr::meta::header::{Header, ImageAttributes, LayerAttributes};
    use exr::meta::{BlockDescription, attribute::IntegerBounds};
    use exr::prelude::Compression;
    let channels = channel_order(&spec.aovs)
        .into_iter()
        .map(|(name, _)| ChannelDescription::new(name, SampleType::F32, true))
        .collect();
    let w = &spec.window;
    let mut own = LayerAttributes {
        layer_position: exr::math::Vec2(w.x0 as i32, w.y0 as i32),
        ..LayerAttributes::default()
    };
    if let Some(split) = spec.split.filter(|s| !s.is_whole()) {
        own.other.insert(
            Text::from(SampleSplit::ATTRIBUTE),
            AttributeValue::Text(Text::from(split.text().as_str())),
        );
    }
    let display = IntegerBounds::new((0, 0), (spec.full.0 as usize, spec.full.1 as usize));
    Header::new(
        Text::from(""),
        (w.width() as usize, w.height() as usize),
        channels,
    )
    .with_attributes(own)
    .with_shared_attributes(ImageAttributes::new(display))
    .with_encoding(
        Compression::RLE,
        BlockDescription::ScanLines,
        LineOrder::Increasing,
    )
}

#[cfg(feature = "exr")]
fn write_exr(
    file: &mut std::io::BufWriter<std::fs::File>,
    path: &Path,
    spec: &ImageSpec,
    run: &mut Run<'_>,
) -> Result<(), ImageError> {
    use exr::block::writer::ChunksWriter;
    use exr::block::{BlockIndex, UncompressedBlock};
    let err = exr_error(path, false);
    let header = exr_header(spec);
    let chans = channel_order(&spec.aovs);
    let (w, win) = (spec.window.width() as usize, spec.window);
    let mut ok = true;
    let mut failure = None;
    let result = exr::block::write(
        file,
        std::iter::once(header).collect(),
        true,
        |meta, chunks| {
            let mut next = win.y0;
            let mut line = 0usize;
            ok = run(&mut |strip: &Film| {
                if strip.window().y0 != next
                    || strip.window().x0 != win.x0
                    || strip.window().x1 != win.x1
                {
                    return Err(out_of_order(path, strip, next, spec));
                }
                next = strip.window().y1;
                for row in 0..strip.height() as usize {
                    // One scan line: each channel's values in turn, little-endian.
                    let mut data = Vec::with_capacity(w * chans.len() * 4);
                    for (_, c) in &chans {
                        for x in 0..w {
                            data.extend_from_slice(&c.get(strip, row * w + x).to_le_bytes());
                        }
                    }
                    let block = UncompressedBlock {
                        index: BlockIndex {
                            layer: 0,
                            pixel_position: exr::math::Vec2(0, line),
                            pixel_size: exr::math::Vec2(w, 1),
                            level: exr::math::Vec2(0, 0),
                        },
                        data,
                    };
                    let chunk = block.compress_to_chunk(&meta.headers).map_err(&err)?;
                    chunks.write_chunk(line, chunk).map_err(&err)?;
                    line += 1;
                }
                Ok(())
            });
            if !ok {
                return Err(exr::error::Error::Aborted);
            }
            if next != win.y1 {
                failure = Some(format!(
                    "only rows up to {next} of window {win} were written"
                ));
                return Err(exr::error::Error::Aborted);
            }
            Ok(())
        },
    );
    if !ok {
        // `fill` failed: the staged file must not be renamed into place.
        return Err(stopped(path));
    }
    if let Some(problem) = failure {
        return Err(ImageError::Io {
            path: path.to_owned(),
            source: std::io::Error::other(problem),
        });
    }
    result.map_err(err)
}

/// What the header of an EXR written by raycast says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExrInfo {
    /// Width and height of the whole image (the display window).
    pub full: (u32, u32),
    /// The pixels the file holds (the data window).
    pub window: Window,
    /// The AOVs whose channels it holds, in [`Aov::ALL`] order.
    pub aovs: Vec<Aov>,
    /// The samples it holds when it is a sample split.
    pub split: Option<SampleSplit>,
}

/// An EXR written by raycast, read one scan line at a time, top to bottom.
#[cfg(feature = "exr")]
pub struct ExrRows {
    path: std::path::PathBuf,
    info: ExrInfo,
    chans: Vec<Chan>,
    blocks: exr::block::reader::SequentialBlockDecompressor<
        exr::block::reader::AllChunksReader<std::io::BufReader<std::fs::File>>,
    >,
    next: u32,
}

#[cfg(feature = "exr")]
impl ExrRows {
    /// Opens `path` and reads its header. Files that are not raycast images (unknown or
    /// non-float channels, an AOV with some of its channels, a data window outside the
    /// display window, tiles, blocks out of line order, more than one layer) are errors.
    pub fn open(path: &Path) -> Result<Self, ImageError> {
        use exr::block::reader::ChunksReader;
        use exr::meta::attribute::{AttributeValue, LineOrder, SampleType};
        let not_raycast = |problem: String| ImageError::NotRaycast {
            path: path.to_owned(),
            problem,
        };
        let file = std::fs::File::open(path).map_err(|source| ImageError::Io {
            path: path.to_owned(),
            source,
        })?;
        let reader =
            exr::block::read(std::io::BufReader::new(file), true).map_err(exr_error(path, true))?;
        let [header] = reader.headers() else {
            return Err(not_raycast(format!(
                "{} layers, not one",
                reader.headers().len()
            )));
        };
        if !matches!(header.blocks, exr::meta::BlockDescription::ScanLines)
            || header.line_order != LineOrder::Increasing
            || header.compression.scan_lines_per_block() != 1
        {
            return Err(not_raycast(
                "not one-line scan-line blocks in increasing line order".to_owned(),
            ));
        }
        let display = header.shared_attributes.display_window;
        let pos = header.own_attributes.layer_position;
        let size = header.layer_size;
        let coord = |v: i64| u32::try_from(v).ok();
        let window = (
            coord(i64::from(pos.0) - i64::from(display.position.0)),
            coord(i64::from(pos.1) - i64::from(display.position.1)),
            coord(size.0 as i64),
            coord(size.1 as i64),
        );
        let full = (coord(display.size.0 as i64), coord(display.size.1 as i64));
        let ((Some(x0), Some(y0), Some(w), Some(h)), (Some(fw), Some(fh))) = (window, full) else {
            return Err(not_raycast(format!(
                "data window at {pos:?} of size {size:?} is not inside the display window"
            )));
        };
        let window = Window {
            x0,
            y0,
            x1: x0.saturating_add(w),
            y1: y0.saturating_add(h),
        };
        if !window.fits(fw, fh) {
            return Err(not_raycast(format!(
                "data window {window} is not inside the {fw}x{fh} display window"
            )));
        }
        let mut names = Vec::new();
        let mut chans = Vec::new();
        for c in &header.channels.list {
            let name = c.name.to_string();
            let Some(chan) = Chan::named(&name) else {
                return Err(not_raycast(format!("unknown channel `{name}`")));
            };
            if c.sample_type != SampleType::F32 || c.sampling != exr::math::Vec2(1, 1) {
                return Err(not_raycast(format!("channel `{name}` is not 32-bit float")));
            }
            chans.push(chan);
            names.push(name);
        }
        for base in ["R", "G", "B"] {
            if !names.iter().any(|n| n == base) {
                return Err(not_raycast(format!("no `{base}` channel")));
            }
        }
        let mut aovs = Vec::new();
        for a in Aov::ALL {
            let have = a
                .channels()
                .iter()
                .filter(|c| names.iter().any(|n| n == *c));
            match have.count() {
                0 => {}
                k if k == a.channels().len() => aovs.push(a),
                _ => {
                    return Err(not_raycast(format!(
                        "AOV `{}` needs channels {}",
                        a.name(),
                        a.channels().join(", ")
                    )));
                }
            }
        }
        let split = match header
            .own_attributes
            .other
            .get(SampleSplit::ATTRIBUTE.as_bytes())
        {
            None => None,
            Some(AttributeValue::Text(t)) => {
                Some(SampleSplit::parse(&t.to_string()).ok_or_else(|| {
                    not_raycast(format!(
                        "`{}` is not `A..B of N`: `{t}`",
                        SampleSplit::ATTRIBUTE
                    ))
                })?)
            }
            Some(_) => {
                return Err(not_raycast(format!(
                    "`{}` is not a text attribute",
                    SampleSplit::ATTRIBUTE
                )));
            }
        };
        let blocks = reader
            .all_chunks(true)
            .map_err(exr_error(path, true))?
            .sequential_decompressor(true);
        Ok(Self {
            path: path.to_owned(),
            info: ExrInfo {
                full: (fw, fh),
                window,
                aovs,
                split,
            },
            chans,
            blocks,
            next: window.y0,
        })
    }

    /// What the header says.
    #[must_use]
    pub const fn info(&self) -> &ExrInfo {
        &self.info
    }

    /// The next scan line as a one-row film strip, `None` after the last.
    pub fn next_row(&mut self) -> Option<Result<Film, ImageError>> {
        let win = self.info.window;
        if self.next >= win.y1 {
            return None;
        }
        let block = match self.blocks.decompress_next_block()? {
            Ok(b) => b,
            Err(e) => return Some(Err(exr_error(&self.path, true)(e))),
        };
        let y = win.y0 as usize + block.index.pixel_position.1;
        if y != self.next as usize || block.index.pixel_size.1 != 1 {
            return Some(Err(ImageError::NotRaycast {
                path: self.path.clone(),
                problem: format!("block of row {y} where row {} was due", self.next),
            }));
        }
        let row = Window {
            y0: self.next,
            y1: self.next + 1,
            ..win
        };
        let mut film = Film::windowed(self.info.full.0, self.info.full.1, row);
        let w = win.width() as usize;
        for (c, bytes) in self.chans.iter().zip(block.data.chunks_exact(w * 4)) {
            for (x, v) in bytes.chunks_exact(4).enumerate() {
                c.set(&mut film, x, f32::from_le_bytes([v[0], v[1], v[2], v[3]]));
            }
        }
        self.next += 1;
        Some(Ok(film))
    }
}

/// Sends `film` to `sink` in strips of `rows` rows (the last may be shorter).
pub fn send_rows(film: &Film, rows: u32, sink: &mut StripSink<'_>) -> Result<(), ImageError> {
    let win = film.window();
    let mut y = win.y0;
    while y < win.y1 {
        let y1 = (y + rows.max(1)).min(win.y1);
        sink(&film.rows(y, y1))?;
        y = y1;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_text_round_trips_and_refuses_nonsense() {
        let s = SampleSplit {
            start: 4,
            end: 12,
            spp: 16,
        };
        assert_eq!(s.text(), "4..12 of 16");
        assert_eq!(SampleSplit::parse(&s.text()), Some(s));
        assert!(!s.is_whole());
        for bad in [
            "4..4 of 16",
            "8..4 of 16",
            "0..17 of 16",
            "0..4",
            "a..b of c",
        ] {
            assert_eq!(SampleSplit::parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn rows_arrive_in_order_once_each_and_a_failing_sink_stops_the_render() {
        use crate::{Integrator, RenderError, RenderSettings, render_to, render_with};
        let w = crate::tests::scene(Integrator::Phong);
        let s = RenderSettings {
            tile: 4,
            ..crate::tests::settings(3, Some(2), 4)
        };
        let mut rows = Vec::new();
        let mut film = Film::windowed(s.width, s.height, s.window());
        render_to(&w, &s, &|_| {}, &mut |strip: &Film| {
            rows.push((strip.window().y0, strip.window().y1, strip.width()));
            film.paste(strip);
            Ok(())
        })
        .unwrap();
        let want: Vec<(u32, u32, u32)> = (0..23u32.div_ceil(4))
            .map(|r| (r * 4, (r * 4 + 4).min(23), 37))
            .collect();
        assert_eq!(rows, want);
        assert!(film == render_with(&w, &s, &|_| {}).unwrap().film);
        // The third row's write fails: the render stops with that error.
        let mut calls = 0;
        let r = render_to(&w, &s, &|_| {}, &mut |_: &Film| {
            calls += 1;
            if calls == 3 {
                return Err(ImageError::Io {
                    path: "x.exr".into(),
                    source: std::io::Error::other("disk full"),
                });
            }
            Ok(())
        });
        assert!(
            matches!(r, Err(RenderError::Write(ImageError::Io { .. }))),
            "{r:?}"
        );
        assert_eq!(calls, 3);
    }

    #[test]
    fn an_image_whose_rows_fail_or_come_out_of_order_is_not_written() {
        let dir = std::env::temp_dir().join(format!("raycast-stream-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("frame.png");
        let mut good = Film::new(6, 4);
        good.set(2, 1, glam::Vec3::ONE, crate::AovSample::MISS, 1);
        good.write_png(&path, ToneMap::default()).unwrap();
        let before = std::fs::read(&path).unwrap();
        let spec = ImageSpec {
            full: (6, 4),
            window: Window::full(6, 4),
            aovs: Vec::new(),
            tone: ToneMap::default(),
            split: None,
        };
        // The render behind the rows fails after the first two.
        let r: Result<(), ImageError> = write_image(&path, &spec, |sink| {
            sink(&Film::new(6, 4).rows(0, 2))?;
            Err(ImageError::NotRaycast {
                path: path.clone(),
                problem: "stopped".into(),
            })
        });
        assert!(matches!(r, Err(ImageError::NotRaycast { .. })), "{r:?}");
        // Rows that skip some, or stop short of the last.
        let r = write_image(&path, &spec, |sink| sink(&Film::new(6, 4).rows(1, 4)));
        assert!(r.unwrap_err().to_string().contains("row 0"));
        let r = write_image(&path, &spec, |sink| sink(&Film::new(6, 4).rows(0, 3)));
        assert!(r.unwrap_err().to_string().contains("only rows up to 3"));
        assert_eq!(std::fs::read(&path).unwrap(), before);
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(names, ["frame.png"]);
        std::fs::remove_dir_all(dir).ok();
    }

    #[cfg(feature = "exr")]
    #[test]
    fn channels_are_stored_sorted_by_name() {
        let names: Vec<&str> = channel_order(&[Aov::T, Aov::Albedo, Aov::Samples])
            .iter()
            .map(|c| c.0)
            .collect();
        assert_eq!(
            names,
            [
                "B", "G", "R", "albedo.B", "albedo.G", "albedo.R", "samples", "t"
            ]
        );
    }
}
