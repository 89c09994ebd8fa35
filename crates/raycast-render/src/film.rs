//! The film: linear RGB plus AOV planes over a pixel window of the full image, and image
//! output.
//!
//! PNG output is 8-bit sRGB after a tone map: the linear value is scaled by `2^exposure`,
//! compressed by a curve that rolls highlights off smoothly (the ACES filmic fit of
//! Narkowicz 2015, `x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14)`, or Reinhard's `x / (1 + x)`),
//! then encoded with the sRGB transfer function (IEC 61966-2-1) and rounded. EXR output
//! (feature `exr`) stores the linear values as 32-bit floats in channels `R`, `G`, `B` and
//! the requested AOVs (see [`Aov`]); a film that covers only a window of the image (a crop)
//! is written with the window as the EXR data window and the full image as the display
//! window (OpenEXR's "Technical Introduction", *Data and display windows*), which is how
//! [`crate::merge`] knows where each piece goes.
//!
//! Every image is written to a temporary file beside the target, flushed to disk and then
//! renamed over it (`write_atomically`): a render that fails or is killed while writing
//! never leaves a half-written file where the last good one was.

use glam::Vec3;
use std::io::Write;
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
    /// Channels `albedo.R`, `albedo.G`, `albedo.B`: the mean over the pixel's samples of the
    /// reflectance of the first surface each camera ray meets (what a denoiser takes as
    /// its albedo guide), `0` where the rays miss.
    Albedo,
    /// Channel `samples`: how many camera samples the pixel got (the requested `spp`, or
    /// fewer where a time limit stopped the render), an integer held exactly in f32.
    Samples,
}

impl Aov {
    /// Every AOV, in channel order.
    pub const ALL: [Self; 6] = [
        Self::T,
        Self::Normal,
        Self::ObjectId,
        Self::PrimId,
        Self::Albedo,
        Self::Samples,
    ];

    /// The name used on the command line (`--aov t,normal,object_id,prim_id,albedo,samples`).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::T => "t",
            Self::Normal => "normal",
            Self::ObjectId => "object_id",
            Self::PrimId => "prim_id",
            Self::Albedo => "albedo",
            Self::Samples => "samples",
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
            Self::Albedo => &["albedo.R", "albedo.G", "albedo.B"],
            Self::Samples => &["samples"],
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

    /// Every curve.
    pub const ALL: [Self; 2] = [Self::Aces, Self::Reinhard];

    /// The curve with that name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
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
pub(crate) fn srgb_oetf(y: f32) -> f32 {
    if y <= 0.003_130_8 {
        12.92 * y
    } else {
        1.055 * y.powf(1.0 / 2.4) - 0.055
    }
}

/// What the integrator records about a camera ray's first hit.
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
    /// Reflectance of the surface hit (zero on a miss).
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

/// Why an image cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The file could not be created, written, renamed or read.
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
    /// The EXR writer or reader failed.
    #[cfg(feature = "exr")]
    #[error("{}: EXR {}: {source}", path.display(), if *reading { "reading" } else { "writing" })]
    Exr {
        /// The file.
        path: PathBuf,
        /// Whether it was being read (else written).
        reading: bool,
        /// The library's error.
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
    /// An EXR read back lacks a channel every raycast image has, holds a channel raycast
    /// never writes, or has a window that is not a pixel window of its display window.
    #[error("{}: not a raycast image: {problem}", path.display())]
    NotRaycast {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
}

/// A rectangle of pixels `x0..x1 × y0..y1` of an image (`x1`, `y1` exclusive), in image
/// coordinates (column, row from the top).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Window {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Window {
    /// The whole of a `width × height` image.
    #[inline]
    #[must_use]
    pub const fn full(width: u32, height: u32) -> Self {
        Self {
            x0: 0,
            y0: 0,
            x1: width,
            y1: height,
        }
    }

    /// Width in pixels (`0` when empty).
    #[inline]
    #[must_use]
    pub const fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    /// Height in pixels (`0` when empty).
    #[inline]
    #[must_use]
    pub const fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// Whether the window holds no pixel.
    #[inline]
    #[must_use]
    pub const fn is_empty(&self) -> bool {
        self.x1 <= self.x0 || self.y1 <= self.y0
    }

    /// Whether the window is non-empty and lies inside a `width × height` image.
    #[inline]
    #[must_use]
    pub const fn fits(&self, width: u32, height: u32) -> bool {
        !self.is_empty() && self.x1 <= width && self.y1 <= height
    }

    /// Whether pixel `(i, j)` is inside.
    #[inline]
    #[must_use]
    pub const fn contains(&self, i: u32, j: u32) -> bool {
        i >= self.x0 && i < self.x1 && j >= self.y0 && j < self.y1
    }
}

impl std::fmt::Display for Window {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{},{},{}", self.x0, self.y0, self.x1, self.y1)
    }
}

/// The pixels of a [`Window`] of a `full_width × full_height` image: linear RGB, the AOV
/// record and the sample count of each. Pixels are addressed in image coordinates, so
/// `(window.x0, window.y0)` is the first.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    full_width: u32,
    full_height: u32,
    window: Window,
    pub(crate) rgb: Vec<Vec3>,
    pub(crate) aov: Vec<AovSample>,
    pub(crate) samples: Vec<u32>,
}

impl Film {
    /// A black `width × height` film covering the whole image, every AOV at its miss value
    /// and no samples.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        Self::windowed(width, height, Window::full(width, height))
    }

    /// A black film over `window` of a `full_width × full_height` image. An empty window, or
    /// one reaching outside the image, is clipped to it.
    #[must_use]
    pub fn windowed(full_width: u32, full_height: u32, window: Window) -> Self {
        let window = Window {
            x0: window.x0.min(full_width),
            y0: window.y0.min(full_height),
            x1: window.x1.min(full_width).max(window.x0.min(full_width)),
            y1: window.y1.min(full_height).max(window.y0.min(full_height)),
        };
        let n = window.width() as usize * window.height() as usize;
        Self {
            full_width,
            full_height,
            window,
            rgb: vec![Vec3::ZERO; n],
            aov: vec![AovSample::MISS; n],
            samples: vec![0; n],
        }
    }

    /// Width of the film's window in pixels.
    #[inline]
    #[must_use]
    pub const fn width(&self) -> u32 {
        self.window.width()
    }

    /// Height of the film's window in pixels.
    #[inline]
    #[must_use]
    pub const fn height(&self) -> u32 {
        self.window.height()
    }

    /// The size of the whole image the window belongs to.
    #[inline]
    #[must_use]
    pub const fn full_size(&self) -> (u32, u32) {
        (self.full_width, self.full_height)
    }

    /// The pixels this film holds.
    #[inline]
    #[must_use]
    pub const fn window(&self) -> Window {
        self.window
    }

    /// The storage index of image pixel `(i, j)`; panics outside the window (a caller bug).
    #[inline]
    fn index(&self, i: u32, j: u32) -> usize {
        assert!(
            self.window.contains(i, j),
            "pixel ({i}, {j}) outside {}",
            self.window
        );
        (j - self.window.y0) as usize * self.window.width() as usize + (i - self.window.x0) as usize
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

    /// How many camera samples pixel `(i, j)` got.
    #[inline]
    #[must_use]
    pub fn samples(&self, i: u32, j: u32) -> u32 {
        self.samples[self.index(i, j)]
    }

    /// Stores pixel `(i, j)`: its colour, AOV record and sample count.
    #[inline]
    pub fn set(&mut self, i: u32, j: u32, rgb: Vec3, aov: AovSample, samples: u32) {
        let k = self.index(i, j);
        self.rgb[k] = rgb;
        self.aov[k] = aov;
        self.samples[k] = samples;
    }

    /// All pixels' linear RGB in row-major order over the window.
    #[must_use]
    pub fn pixels(&self) -> &[Vec3] {
        &self.rgb
    }

    /// All pixels' AOV records in row-major order over the window.
    #[must_use]
    pub fn aov_samples(&self) -> &[AovSample] {
        &self.aov
    }

    /// All pixels' sample counts in row-major order over the window.
    #[must_use]
    pub fn sample_counts(&self) -> &[u32] {
        &self.samples
    }

    /// The image as 8-bit sRGB triples, row-major.
    #[must_use]
    pub fn to_srgb8(&self, tone: ToneMap) -> Vec<u8> {
        self.rgb
            .iter()
            .flat_map(|c| [tone.encode(c.x), tone.encode(c.y), tone.encode(c.z)])
            .collect()
    }

    /// Writes by extension: `.png` (tone-mapped, no AOVs, the window's pixels only) or
    /// `.exr` (linear, with `aovs`, placed in the full image), atomically.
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

    /// Rows `y0..y1` of the film (clipped to its window), as a film of their own.
    #[must_use]
    pub fn rows(&self, y0: u32, y1: u32) -> Self {
        let win = Window {
            y0: y0.clamp(self.window.y0, self.window.y1),
            y1: y1.clamp(self.window.y0, self.window.y1),
            ..self.window
        };
        let w = self.window.width() as usize;
        let (a, b) = (
            (win.y0 - self.window.y0) as usize * w,
            (win.y1 - self.window.y0) as usize * w,
        );
        Self {
            full_width: self.full_width,
            full_height: self.full_height,
            window: win,
            rgb: self.rgb[a..b].to_vec(),
            aov: self.aov[a..b].to_vec(),
            samples: self.samples[a..b].to_vec(),
        }
    }

    /// Copies every pixel of `part` (a film of the same image) into this film; pixels of
    /// `part` outside this film's window are left out.
    pub fn paste(&mut self, part: &Self) {
        let win = part.window;
        let mut k = 0;
        for j in win.y0..win.y1 {
            for i in win.x0..win.x1 {
                if self.window.contains(i, j) {
                    let at = self.index(i, j);
                    self.rgb[at] = part.rgb[k];
                    self.aov[at] = part.aov[k];
                    self.samples[at] = part.samples[k];
                }
                k += 1;
            }
        }
    }

    /// What [`Film::write`] writes: this film's image with `aovs`.
    fn spec(&self, tone: ToneMap, aovs: &[Aov]) -> crate::ImageSpec {
        crate::ImageSpec {
            full: self.full_size(),
            window: self.window,
            aovs: aovs.to_vec(),
            tone,
            split: None,
        }
    }

    /// Writes an 8-bit sRGB PNG after the tone map `tone`, atomically.
    pub fn write_png(&self, path: &Path, tone: ToneMap) -> Result<(), ImageError> {
        crate::write_image(path, &self.spec(tone, &[]), |sink| {
            crate::stream::send_rows(self, 16, sink)
        })
    }

    /// Writes a 32-bit float EXR with channels `R`, `G`, `B` and those of `aovs`, the
    /// film's window as the data window and the full image as the display window,
    /// atomically (the layout is in [`crate::write_image`]'s module).
    #[cfg(feature = "exr")]
    pub fn write_exr(&self, path: &Path, aovs: &[Aov]) -> Result<(), ImageError> {
        crate::write_image(path, &self.spec(ToneMap::default(), aovs), |sink| {
            crate::stream::send_rows(self, 16, sink)
        })
    }

    /// Reads an EXR written by [`Film::write_exr`] (or by a render or a merge): the film
    /// (window and full size from the data and display windows) and the AOVs whose
    /// channels it holds. Channels of AOVs the file lacks read as their miss values
    /// (sample counts as `0`).
    #[cfg(feature = "exr")]
    pub fn read_exr(path: &Path) -> Result<(Self, Vec<Aov>), ImageError> {
        let mut rows = crate::ExrRows::open(path)?;
        let info = rows.info().clone();
        let mut film = Self::windowed(info.full.0, info.full.1, info.window);
        while let Some(row) = rows.next_row() {
            film.paste(&row?);
        }
        Ok((film, info.aovs))
    }
}

/// Removes the temporary files `PREFIX PID.N.tmp` beside `path` that a process killed
/// while writing left behind: those whose process no longer runs (`/proc/PID` is gone;
/// where there is no `/proc`, nothing is removed).
fn sweep_dead_temporaries(path: &Path, prefix: &std::ffi::OsStr) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let prefix = prefix.to_string_lossy();
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        let pid = name
            .strip_prefix(prefix.as_ref())
            .and_then(|rest| rest.strip_suffix(".tmp"))
            .and_then(|rest| rest.split_once('.'))
            .and_then(|(pid, n)| n.parse::<u64>().ok().and(pid.parse::<u32>().ok()));
        if let Some(pid) = pid
            && !Path::new(&format!("/proc/{pid}")).exists()
        {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Writes `path` through `write`, atomically: the bytes go to a new temporary file in the
/// same folder (`.NAME.PID.N.tmp`: hidden, and not ending in the target's extension, so
/// a `*.exr` pattern never picks it up), which is flushed and synced to disk and then
/// renamed over `path` (a rename within one file system replaces the target in one step,
/// POSIX `rename(2)`). When `write` fails, or anything before the rename does, the
/// temporary file is removed and whatever `path` held before is untouched. A process
/// killed while writing cannot remove its temporary file; the next write of the same
/// `path` removes those of processes that no longer run.
pub(crate) fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> Result<(), ImageError>,
) -> Result<(), ImageError> {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let io = |source| ImageError::Io {
        path: path.to_owned(),
        source,
    };
    let name = path.file_name().ok_or_else(|| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file name",
        ))
    })?;
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut prefix = std::ffi::OsString::from(".");
    prefix.push(name);
    prefix.push(".");
    sweep_dead_temporaries(path, &prefix);
    let mut tmp_name = prefix;
    tmp_name.push(format!("{}.{n}.tmp", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let result = (|| {
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(io)?;
        let mut out = std::io::BufWriter::with_capacity(1 << 20, file);
        write(&mut out)?;
        out.flush().map_err(io)?;
        out.get_ref().sync_all().map_err(io)?;
        drop(out);
        std::fs::rename(&tmp, path).map_err(io)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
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
        assert_eq!(Aov::Albedo.channels(), ["albedo.R", "albedo.G", "albedo.B"]);
    }

    fn listing(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_failed_write_leaves_the_last_good_file_in_place() {
        let dir = std::env::temp_dir().join(format!("raycast-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("image.png");
        let mut good = Film::new(4, 3);
        good.set(1, 1, Vec3::ONE, AovSample::MISS, 1);
        good.write(&path, ToneMap::default(), &[]).unwrap();
        let before = std::fs::read(&path).unwrap();
        // A writer that dies half way through, as a killed or failing render would.
        let r = write_atomically(&path, |out| {
            out.write_all(&before[..before.len() / 2]).unwrap();
            out.flush().unwrap();
            Err(ImageError::Io {
                path: path.clone(),
                source: std::io::Error::other("disk on fire"),
            })
        });
        assert!(matches!(r, Err(ImageError::Io { .. })));
        assert_eq!(std::fs::read(&path).unwrap(), before);
        // A real encoder failure: PNG refuses a 0×0 image after the file is open.
        let r = Film::new(0, 0).write(&path, ToneMap::default(), &[]);
        assert!(matches!(r, Err(ImageError::Png { .. })), "{r:?}");
        assert_eq!(std::fs::read(&path).unwrap(), before);
        // No temporary file is left behind, and a good write replaces the file.
        assert_eq!(listing(&dir), ["image.png"]);
        Film::new(5, 5)
            .write(&path, ToneMap::default(), &[])
            .unwrap();
        assert_ne!(std::fs::read(&path).unwrap(), before);
        assert_eq!(listing(&dir), ["image.png"]);
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn windowed_films_address_pixels_in_image_coordinates() {
        let win = Window {
            x0: 2,
            y0: 1,
            x1: 5,
            y1: 3,
        };
        let mut f = Film::windowed(8, 6, win);
        assert_eq!((f.width(), f.height(), f.full_size()), (3, 2, (8, 6)));
        f.set(4, 2, Vec3::X, AovSample::MISS, 3);
        assert_eq!(f.pixels()[5], Vec3::X);
        assert_eq!(f.samples(4, 2), 3);
        assert_eq!(f.sample_counts().iter().sum::<u32>(), 3);
        assert!(win.fits(8, 6) && !win.fits(4, 6));
        assert!(
            !Window {
                x0: 3,
                y0: 0,
                x1: 3,
                y1: 1
            }
            .fits(8, 6)
        );
        // Windows beyond the image are clipped to it.
        let g = Film::windowed(
            4,
            4,
            Window {
                x0: 2,
                y0: 2,
                x1: 9,
                y1: 9,
            },
        );
        assert_eq!((g.width(), g.height()), (2, 2));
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
                albedo: Vec3::new(0.25, 0.5, 0.75),
            },
            9,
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
        assert_eq!(get("albedo.G")[1], 0.5);
        assert_eq!(get("samples"), [0.0, 9.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(layer.channel_data.list.len(), 13);
    }
}
