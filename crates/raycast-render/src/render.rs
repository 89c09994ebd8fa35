//! Rendering a [`World`] into a [`Film`].
//!
//! The image (or the [`Window`] of it that [`RenderSettings::crop`] names) is cut into
//! square tiles that are rendered independently, on rayon's work-stealing pool with the
//! `parallel` feature, serially without it.
//!
//! The sampling, filtering, AOV and time-limit rules are stated in the crate docs
//! (*Sampling, filters, time limits and determinism*).

use crate::{AovSample, Film, RayStats, Sampler, SceneGeometry, Window, World};
use glam::{Vec2, Vec3};
use raycast_core::simd::Avx2Fma;
use raycast_core::{Interval, Ray, dispatch};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// How samples are weighted into pixels (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Filter {
    /// Every sample uniformly inside its pixel, equally weighted (the default).
    #[default]
    Box,
    /// A Gaussian of σ = 0.5 pixel truncated at radius 1.5 pixels: softer, less aliasing.
    Gaussian,
}

impl Filter {
    /// Every filter.
    pub const ALL: [Self; 2] = [Self::Box, Self::Gaussian];

    /// Standard deviation of [`Filter::Gaussian`], in pixels.
    pub const GAUSSIAN_SIGMA: f32 = 0.5;

    /// Radius at which [`Filter::Gaussian`] is truncated, in pixels.
    pub const GAUSSIAN_RADIUS: f32 = 1.5;

    /// The lower-case name used in scene files and on the command line.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Box => "box",
            Self::Gaussian => "gaussian",
        }
    }

    /// The filter with that name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Warps a uniform point of `[0, 1)²` to a sample offset from the pixel's corner,
    /// distributed as the filter around the pixel centre `(½, ½)`.
    #[inline]
    #[must_use]
    pub fn warp(self, u: Vec2) -> Vec2 {
        match self {
            Self::Box => u,
            Self::Gaussian => {
                let (s, r_max) = (Self::GAUSSIAN_SIGMA, Self::GAUSSIAN_RADIUS);
                // Invert the radial CDF of the disk-truncated 2D Gaussian.
                let tail = 1.0 - (-r_max * r_max / (2.0 * s * s)).exp();
                let r = s * (-2.0 * (1.0 - u.x * tail).ln()).max(0.0).sqrt();
                let (sin, cos) = raycast_core::sin_cos_turn(u.y);
                Vec2::new(0.5 + r * cos, 0.5 + r * sin)
            }
        }
    }
}

/// The strata of a pixel with `spp` samples: `(nx, ny)` with `nx·ny = spp`, `nx` the
/// largest divisor of `spp` not above `√spp`, and the stride through them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Strata {
    /// Columns of strata.
    pub nx: u32,
    /// Rows of strata.
    pub ny: u32,
    step: u32,
}

const fn gcd(mut a: u32, mut b: u32) -> u32 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Strata {
    /// The strata of `spp ≥ 1` samples.
    #[must_use]
    pub fn new(spp: u32) -> Self {
        let spp = spp.max(1);
        let nx = (1..=spp.isqrt())
            .rev()
            .find(|d| spp.is_multiple_of(*d))
            .unwrap_or(1);
        let mut step = ((f64::from(spp) * 0.618_033_988_75).round() as u32).max(1);
        while gcd(step, spp) != 1 {
            step += 1;
        }
        Self {
            nx,
            ny: spp / nx,
            step,
        }
    }

    /// The stratified point of sample `k` given its jitter `xi` in `[0, 1)²`.
    #[inline]
    #[must_use]
    pub fn point(&self, k: u32, xi: Vec2) -> Vec2 {
        let n = self.nx * self.ny;
        let cell = ((u64::from(k) * u64::from(self.step)) % u64::from(n)) as u32;
        let (cx, cy) = (cell % self.nx, cell / self.nx);
        Vec2::new(
            (cx as f32 + xi.x) / self.nx as f32,
            (cy as f32 + xi.y) / self.ny as f32,
        )
        .min(Vec2::splat(1.0 - f32::EPSILON / 2.0))
    }
}

/// Image size, sampling, window, time and threading of a render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Samples per pixel: with 1 the pixel centre, else stratified inside the pixel.
    pub spp: u32,
    /// Worker threads (`None` or `Some(0)`: all cores). Ignored without the `parallel` feature.
    pub threads: Option<usize>,
    /// Tile edge in pixels.
    pub tile: u32,
    /// Render only this window of the image (`None`: all of it).
    pub crop: Option<Window>,
    /// How samples are weighted into pixels.
    pub filter: Filter,
    /// Stop starting work once this much time has passed (see the module docs).
    pub time_limit: Option<Duration>,
    /// Seeds every pixel's random streams.
    pub seed: u64,
    /// Record the first-hit AOVs (distance, normal, object and primitive ids, albedo). Off
    /// (an image of colour alone), no pixel pays for them: no albedo lookup per sample and
    /// no extra ray through the pixel centre; the film's AOV channels hold misses. The
    /// colour is the same either way.
    pub aovs: bool,
    /// Render only samples `start..end` of the `spp` of every pixel (a sample split, see
    /// the crate docs; `None`: all of them). The strata are those of `spp`.
    pub samples: Option<(u32, u32)>,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            spp: 1,
            threads: None,
            tile: 16,
            crop: None,
            filter: Filter::Box,
            time_limit: None,
            seed: 0,
            aovs: true,
            samples: None,
        }
    }
}

impl RenderSettings {
    /// The first sample index each pixel takes.
    #[inline]
    #[must_use]
    pub fn first_sample(&self) -> u32 {
        self.samples.map_or(0, |r| r.0)
    }

    /// The sample indices `start..end` each pixel takes: `samples`, or `0..spp`.
    #[inline]
    #[must_use]
    pub fn sample_range(&self) -> (u32, u32) {
        self.samples.unwrap_or((0, self.spp))
    }

    /// The pixel window rendered: the crop, or the whole image.
    #[inline]
    #[must_use]
    pub fn window(&self) -> Window {
        self.crop.unwrap_or(Window::full(self.width, self.height))
    }

    /// Whether the render must hold the whole window at once: a time limit runs
    /// progressive passes over all of it. Otherwise rows are finished and handed on in
    /// order, and only the tiles in flight are held.
    #[inline]
    #[must_use]
    pub const fn holds_whole_window(&self) -> bool {
        self.time_limit.is_some()
    }

    /// Rows of tiles a streamed render may hold at once with `threads` workers: enough
    /// that every worker has a tile while the oldest row waits for its last one.
    #[must_use]
    pub fn rows_in_flight(&self, threads: usize) -> u64 {
        let per_row = u64::from(self.window().width().div_ceil(self.tile.max(1))).max(1);
        (threads as u64).div_ceil(per_row) + 2
    }

    /// An upper estimate of the bytes the film side of this render holds at its peak with
    /// `threads` workers: the tile accumulators (16 bytes a pixel, 52 with AOVs) of the
    /// rows in flight, or of the whole window under a time limit, the finished row strip
    /// handed to the writer (a [`Film`]: RGB, AOV record and count, 56 bytes a pixel) and
    /// one encoded scan line per channel.
    #[must_use]
    pub fn film_bytes(&self, threads: usize) -> u64 {
        let win = self.window();
        let (w, h) = (u64::from(win.width()), u64::from(win.height()));
        let tile = u64::from(self.tile.max(1));
        let acc = (std::mem::size_of::<Pixel>()
            + if self.aovs {
                std::mem::size_of::<AovSample>()
            } else {
                0
            }) as u64;
        let strip = (std::mem::size_of::<Vec3>() + std::mem::size_of::<AovSample>() + 4) as u64;
        let held_rows = if self.holds_whole_window() {
            h.div_ceil(tile) * tile
        } else {
            self.rows_in_flight(threads) * tile
        };
        // Tiles held, plus the strip being written and its scan line (13 channels at most),
        // plus the offset table (8 bytes a line).
        held_rows.min(h.div_ceil(tile) * tile) * w * acc + tile * w * strip + w * 13 * 4 + h * 8
    }
}

/// Why a render cannot start.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// Zero width, height, samples or tile size.
    #[error(
        "image size, samples per pixel and tile size must be ≥ 1 (got {width}×{height}, {spp} spp, tile {tile})"
    )]
    Empty {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
        /// Samples per pixel.
        spp: u32,
        /// Tile edge.
        tile: u32,
    },
    /// More pixels than memory can index.
    #[error("image of {width}×{height} pixels is too large")]
    TooLarge {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
    /// A crop window that is empty or reaches outside the image.
    #[error(
        "crop window {window} (x0,y0,x1,y1; x1 and y1 exclusive) is empty or outside the {width}x{height} image"
    )]
    Crop {
        /// The window.
        window: Window,
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
    },
    /// A sample range that is empty or reaches past `spp`.
    #[error("samples {start}..{end} are empty or reach past the {spp} samples per pixel")]
    Samples {
        /// First sample.
        start: u32,
        /// One past the last.
        end: u32,
        /// Samples per pixel.
        spp: u32,
    },
    /// A buffer of the render could not be allocated.
    #[error("cannot allocate {bytes} bytes for the {what}")]
    OutOfMemory {
        /// Size of the allocation that failed.
        bytes: u64,
        /// What it was for.
        what: &'static str,
    },
    /// The finished rows could not be written.
    #[error(transparent)]
    Write(#[from] crate::ImageError),
    /// The thread pool could not be created.
    #[cfg(feature = "parallel")]
    #[error("cannot start {threads} render threads: {source}")]
    Threads {
        /// Requested count.
        threads: usize,
        /// The pool's error.
        source: rayon::ThreadPoolBuildError,
    },
}

/// Where a render stands, reported after every tile of every pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Camera samples taken so far.
    pub samples_done: u64,
    /// Camera samples of the whole render (`pixels × spp`).
    pub samples_total: u64,
    /// Rays cast so far.
    pub rays: RayStats,
    /// Time since the render started.
    pub elapsed: Duration,
}

/// A finished (or time-limited) render.
#[derive(Clone, Debug, PartialEq)]
pub struct Rendered {
    /// The image.
    pub film: Film,
    /// Every ray cast.
    pub rays: RayStats,
    /// Camera samples taken.
    pub samples: u64,
    /// Wall-clock time of the render.
    pub elapsed: Duration,
    /// Whether every pixel got all its samples (false when the time limit stopped it).
    pub complete: bool,
}

/// A pixel's running colour sum and sample count.
#[derive(Clone, Copy)]
struct Pixel {
    sum: Vec3,
    n: u32,
}

/// The accumulators of one tile: every pixel's [`Pixel`] and, only when the render records
/// AOVs, its first-hit record, whose `albedo` holds the running albedo sum.
struct TileAcc {
    win: Window,
    px: Vec<Pixel>,
    first: Vec<AovSample>,
}

/// The record of the first hit along a camera ray, as [`World::trace`] reports it, without
/// shading.
fn centre_aov<G: SceneGeometry>(world: &World<G>, ray: &Ray) -> AovSample {
    let first = world.geometry.closest(ray, Interval::POSITIVE);
    AovSample {
        albedo: Vec3::ZERO,
        ..world.aov_of(ray, first.as_ref())
    }
}

/// Samples `k0..k1` of every pixel of one tile. With an [`Avx2Fma`] token (chosen once per
/// render) the tile runs in a copy of the loop compiled for AVX2 and FMA (the integrator,
/// the geometry's queries and the shading code inlined into it), as Embree ships kernels
/// per instruction set. No operation is fused or reordered by it (Rust never contracts
/// `a·b + c` on its own), so the image is bit-identical to the portable loop's.
fn render_tile<G: SceneGeometry>(
    simd: Option<Avx2Fma>,
    world: &World<G>,
    s: &RenderSettings,
    strata: Strata,
    acc: &mut TileAcc,
    range: (u32, u32),
    stats: &mut RayStats,
) {
    dispatch!(simd, |_s| render_tile_with(
        world, s, strata, acc, range, stats
    ));
}

/// The loop of [`render_tile`]: each camera sample traced alone, or (with
/// [`crate::Integrator::Path`]) the tile's samples in waves of [`WAVE`] paths.
#[inline(always)]
fn render_tile_with<G: SceneGeometry>(
    world: &World<G>,
    s: &RenderSettings,
    strata: Strata,
    acc: &mut TileAcc,
    (k0, k1): (u32, u32),
    stats: &mut RayStats,
) {
    if matches!(
        world.integrator,
        crate::Integrator::Path | crate::Integrator::Wavefront
    ) {
        render_tile_wave(world, s, strata, acc, (k0, k1), stats);
        return;
    }
    let win = acc.win;
    let mut px = acc.px.iter_mut();
    let mut first = acc.first.iter_mut();
    for j in win.y0..win.y1 {
        for i in win.x0..win.x1 {
            let Some(p) = px.next() else { return };
            let mut rec = first.next();
            let index = u64::from(j) * u64::from(s.width) + u64::from(i);
            for k in k0..k1 {
                let mut sampler = Sampler::new(index, k, s.seed);
                let ray = camera_ray(world, s, strata, (i, j, k), &mut sampler);
                // `trace_with` is always inlined, so the integrator compiles into this
                // loop (and with its instruction set) whatever its size.
                let (l, aov) = if s.aovs {
                    world.trace_with::<true>(&ray, &mut sampler, stats)
                } else {
                    world.trace_with::<false>(&ray, &mut sampler, stats)
                };
                add_sample(world, s, (i, j, k), p, rec.as_deref_mut(), l, aov, stats);
            }
        }
    }
}

/// Camera samples a wave of [`render_tile_wave`] carries at once.
const WAVE: usize = 256;

/// [`render_tile_with`] for [`crate::Integrator::Path`]: the tile's camera samples,
/// in pixel order and each pixel's samples in order, go through the path tracer in waves
/// of [`WAVE`] paths ([`crate::integrator::Wave`]), and are added to their pixels in the
/// same order as the sample-by-sample loop adds them, with the same numbers.
#[inline(always)]
fn render_tile_wave<G: SceneGeometry>(
    world: &World<G>,
    s: &RenderSettings,
    strata: Strata,
    acc: &mut TileAcc,
    (k0, k1): (u32, u32),
    stats: &mut RayStats,
) {
    let win = acc.win;
    let mut wave = crate::integrator::Wave::with_capacity(WAVE, s.aovs);
    // The (pixel slot, i, j, k) of each path of the wave, in the order the loop above takes
    // them: a wave is run when full and at the end of the tile.
    let mut batch = Vec::with_capacity(WAVE);
    let mut slot = 0;
    for j in win.y0..win.y1 {
        for i in win.x0..win.x1 {
            let index = u64::from(j) * u64::from(s.width) + u64::from(i);
            for k in k0..k1 {
                let mut sampler = Sampler::new(index, k, s.seed);
                let ray = camera_ray(world, s, strata, (i, j, k), &mut sampler);
                wave.push(ray, sampler);
                batch.push((slot, i, j, k));
                if wave.len() == WAVE {
                    run_wave(world, s, acc, &mut wave, &batch, stats);
                    batch.clear();
                }
            }
            slot += 1;
        }
    }
    if wave.len() > 0 {
        run_wave(world, s, acc, &mut wave, &batch, stats);
    }
}

/// Traces the paths of `wave` and adds them to their pixels of `acc`, the slots and
/// samples `batch` names; empties the wave.
#[inline(always)]
fn run_wave<G: SceneGeometry>(
    world: &World<G>,
    s: &RenderSettings,
    acc: &mut TileAcc,
    wave: &mut crate::integrator::Wave,
    batch: &[(usize, u32, u32, u32)],
    stats: &mut RayStats,
) {
    world.radiance_wave(wave, stats);
    for (n, &(slot, i, j, k)) in batch.iter().enumerate() {
        let (Some(p), rec) = (acc.px.get_mut(slot), acc.first.get_mut(slot)) else {
            return;
        };
        let aov = wave.aovs().get(n).copied().unwrap_or(AovSample::MISS);
        add_sample(world, s, (i, j, k), p, rec, wave.radiance()[n], aov, stats);
    }
    wave.clear();
}

/// The camera ray of sample `k` of pixel `(i, j)`: through the pixel centre with one
/// sample a pixel, else through its stratified point warped by the filter (two numbers
/// from `sampler`).
#[inline(always)]
fn camera_ray<G: SceneGeometry>(
    world: &World<G>,
    s: &RenderSettings,
    strata: Strata,
    (i, j, k): (u32, u32, u32),
    sampler: &mut Sampler,
) -> Ray {
    if s.spp == 1 {
        world.camera.center_ray(i, j, s.width, s.height)
    } else {
        let offset = s.filter.warp(strata.point(k, sampler.next_2d()));
        world.camera.ray(i, j, offset, s.width, s.height)
    }
}

/// Adds camera sample `k` of pixel `(i, j)`, radiance `l` with first-hit record `aov`, to
/// the pixel's accumulator `p` and (when AOVs are recorded) its record `rec`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn add_sample<G: SceneGeometry>(
    world: &World<G>,
    s: &RenderSettings,
    (i, j, k): (u32, u32, u32),
    p: &mut Pixel,
    rec: Option<&mut AovSample>,
    l: Vec3,
    aov: AovSample,
    stats: &mut RayStats,
) {
    if let Some(r) = rec {
        if k == s.first_sample() {
            let hit = if s.spp == 1 {
                aov
            } else {
                stats.primary += 1;
                centre_aov(world, &world.camera.center_ray(i, j, s.width, s.height))
            };
            *r = AovSample {
                albedo: r.albedo,
                ..hit
            };
        }
        r.albedo += aov.albedo;
    }
    p.sum += l;
    p.n += 1;
}

/// Renders `world` with `settings`, calling `progress(done, total)` (in camera samples)
/// after each tile, from whichever thread finished it. [`render_with`] reports more.
pub fn render<G: SceneGeometry>(
    world: &World<G>,
    settings: &RenderSettings,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Film, RenderError> {
    render_with(world, settings, &|p: &Progress| {
        progress(p.samples_done, p.samples_total);
    })
    .map(|r| r.film)
}

/// The sample ranges of the passes: all at once, or progressive under a time limit.
fn schedule(spp: u32, progressive: bool) -> Vec<(u32, u32)> {
    if !progressive {
        return vec![(0, spp)];
    }
    let mut passes = Vec::new();
    let (mut k, mut batch) = (0, 1);
    while k < spp {
        let end = k.saturating_add(batch).min(spp);
        passes.push((k, end));
        k = end;
        if passes.len() > 1 {
            batch = (batch * 2).min(16);
        }
    }
    passes
}

/// Renders `world` with `settings`, calling `progress` after each tile of each pass, from
/// whichever thread finished it; returns the film with the ray counts and timing. The
/// film is built from the rows [`render_to`] hands on.
pub fn render_with<G: SceneGeometry>(
    world: &World<G>,
    settings: &RenderSettings,
    progress: &(dyn Fn(&Progress) + Sync),
) -> Result<Rendered, RenderError> {
    let mut film = Film::windowed(settings.width, settings.height, settings.window());
    let done = render_to(world, settings, progress, &mut |strip: &Film| {
        film.paste(strip);
        Ok(())
    })?;
    Ok(Rendered {
        film,
        rays: done.rays,
        samples: done.samples,
        elapsed: done.elapsed,
        complete: done.complete,
    })
}

/// What [`render_to`] reports once every row is handed on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderSummary {
    /// Every ray cast.
    pub rays: RayStats,
    /// Camera samples taken.
    pub samples: u64,
    /// Wall-clock time of the render.
    pub elapsed: Duration,
    /// Whether every pixel got all its samples (false when the time limit stopped it).
    pub complete: bool,
}

/// Renders `world` with `settings` and hands the finished rows to `sink` as film strips
/// (one row of tiles each, the whole width of the window), top to bottom, as soon as
/// each is done: rows are rendered in order by all threads, and the thread that
/// completes the oldest unfinished row hands it on, so at most
/// [`RenderSettings::rows_in_flight`] rows of tiles are held at once. Under a time limit
/// the passes cover the whole window (held as tile accumulators: 16 bytes a pixel, 52 with AOVs) and
/// the rows are handed on at the end. `progress` is called after each tile of each pass.
/// The first error of `sink` stops the render and is returned.
pub fn render_to<G: SceneGeometry>(
    world: &World<G>,
    settings: &RenderSettings,
    progress: &(dyn Fn(&Progress) + Sync),
    sink: &mut crate::StripSink<'_>,
) -> Result<RenderSummary, RenderError> {
    render_to_with(Avx2Fma::detect(), world, settings, progress, sink)
}

/// [`render_to`] with the tile loop of `simd` (`None`: the portable one).
pub(crate) fn render_to_with<G: SceneGeometry>(
    simd: Option<Avx2Fma>,
    world: &World<G>,
    settings: &RenderSettings,
    progress: &(dyn Fn(&Progress) + Sync),
    sink: &mut crate::StripSink<'_>,
) -> Result<RenderSummary, RenderError> {
    let start = Instant::now();
    let s = *settings;
    if s.width == 0 || s.height == 0 || s.spp == 0 || s.tile == 0 {
        return Err(RenderError::Empty {
            width: s.width,
            height: s.height,
            spp: s.spp,
            tile: s.tile,
        });
    }
    if u64::from(s.width) * u64::from(s.height) > (isize::MAX as u64) / 64 {
        return Err(RenderError::TooLarge {
            width: s.width,
            height: s.height,
        });
    }
    let window = s.window();
    if !window.fits(s.width, s.height) {
        return Err(RenderError::Crop {
            window,
            width: s.width,
            height: s.height,
        });
    }
    let (first, end) = s.sample_range();
    if first >= end || end > s.spp {
        return Err(RenderError::Samples {
            start: first,
            end,
            spp: s.spp,
        });
    }
    let grid = TileGrid {
        window,
        tile: s.tile,
    };
    let strata = Strata::new(s.spp);
    let pixels = u64::from(window.width()) * u64::from(window.height());
    let total = pixels * u64::from(end - first);
    let deadline = s.time_limit.map(|t| start + t);
    let counters = [(); 4].map(|()| AtomicU64::new(0));
    let stopped = AtomicBool::new(false);
    let pass = |acc: &mut TileAcc, range: (u32, u32)| {
        if deadline.is_some_and(|d| Instant::now() >= d) {
            stopped.store(true, Ordering::Relaxed);
            return;
        }
        let mut stats = RayStats::default();
        render_tile(simd, world, &s, strata, acc, range, &mut stats);
        let n = acc.px.len() as u64 * u64::from(range.1 - range.0);
        let add = |c: &AtomicU64, v: u64| c.fetch_add(v, Ordering::Relaxed) + v;
        let report = Progress {
            samples_done: add(&counters[0], n),
            samples_total: total,
            rays: RayStats {
                primary: add(&counters[1], stats.primary),
                shadow: add(&counters[2], stats.shadow),
                secondary: add(&counters[3], stats.secondary),
            },
            elapsed: start.elapsed(),
        };
        progress(&report);
    };
    let complete = AtomicBool::new(true);
    let finish = |row: Vec<TileAcc>, sink: &mut crate::StripSink<'_>| {
        let (strip, whole) = strip_of(&s, window, &row, end - first);
        if !whole {
            complete.store(false, Ordering::Relaxed);
        }
        sink(&strip).map_err(RenderError::Write)
    };
    if s.holds_whole_window() {
        // Progressive passes over every tile of the window, then the rows in order.
        let mut tiles = Vec::new();
        tiles
            .try_reserve_exact(grid.count())
            .map_err(|_| out_of_memory::<TileAcc>(grid.count(), "tile list"))?;
        for t in 0..grid.count() {
            tiles.push(TileAcc::new(grid.tile(t), s.aovs)?);
        }
        with_pool(s.threads, || {
            for range in schedule(s.spp, true) {
                if stopped.load(Ordering::Relaxed) {
                    break;
                }
                for_each_tile(&mut tiles, |acc| pass(acc, range));
            }
        })?;
        let per_row = grid.per_row();
        let mut tiles = tiles.into_iter();
        for _ in 0..grid.rows() {
            finish(tiles.by_ref().take(per_row).collect(), sink)?;
        }
    } else {
        let flow = Flow::new(grid, s.aovs, s.rows_in_flight(pool_threads(s.threads)));
        let sink = std::sync::Mutex::new(sink);
        with_pool(s.threads, || {
            on_every_thread(|| {
                flow.work(
                    |acc| pass(acc, (first, end)),
                    |row| {
                        let mut sink = sink
                            .lock()
                            .unwrap_or_else(std::sync::PoisonError::into_inner);
                        finish(row, &mut **sink)
                    },
                );
            });
        })?;
        flow.result()?;
    }
    let load = |k: usize| counters[k].load(Ordering::Relaxed);
    Ok(RenderSummary {
        rays: RayStats {
            primary: load(1),
            shadow: load(2),
            secondary: load(3),
        },
        samples: load(0),
        elapsed: start.elapsed(),
        complete: complete.load(Ordering::Relaxed) && !stopped.load(Ordering::Relaxed),
    })
}

fn out_of_memory<T>(count: usize, what: &'static str) -> RenderError {
    RenderError::OutOfMemory {
        bytes: (count as u64).saturating_mul(std::mem::size_of::<T>() as u64),
        what,
    }
}

impl TileAcc {
    /// A blank accumulator over `win`, or the error naming its size when it cannot be
    /// allocated.
    fn new(win: Window, aovs: bool) -> Result<Self, RenderError> {
        let n = win.width() as usize * win.height() as usize;
        let mut px = Vec::new();
        px.try_reserve_exact(n)
            .map_err(|_| out_of_memory::<Pixel>(n, "film tiles"))?;
        px.resize(
            n,
            Pixel {
                sum: Vec3::ZERO,
                n: 0,
            },
        );
        let mut first = Vec::new();
        if aovs {
            first
                .try_reserve_exact(n)
                .map_err(|_| out_of_memory::<AovSample>(n, "film tiles' AOVs"))?;
            first.resize(
                n,
                AovSample {
                    albedo: Vec3::ZERO,
                    ..AovSample::MISS
                },
            );
        }
        Ok(Self { win, px, first })
    }
}

/// The film strip of one finished row of tiles (sorted left to right), and whether every
/// pixel got its `want` samples.
fn strip_of(s: &RenderSettings, window: Window, row: &[TileAcc], want: u32) -> (Film, bool) {
    let (y0, y1) = row.first().map_or((0, 0), |t| (t.win.y0, t.win.y1));
    let mut film = Film::windowed(s.width, s.height, Window { y0, y1, ..window });
    let mut whole = true;
    for t in row {
        let mut px = t.px.iter();
        let mut first = t.first.iter();
        for j in t.win.y0..t.win.y1 {
            for i in t.win.x0..t.win.x1 {
                if let Some(p) = px.next() {
                    whole &= p.n == want;
                    let inv = if p.n == 0 { 0.0 } else { 1.0 / p.n as f32 };
                    let aov = first.next().map_or(AovSample::MISS, |r| AovSample {
                        albedo: r.albedo * inv,
                        ..*r
                    });
                    film.set(i, j, p.sum * inv, aov, p.n);
                }
            }
        }
    }
    (film, whole)
}

/// The tiles of a window, row by row, left to right.
#[derive(Clone, Copy)]
struct TileGrid {
    window: Window,
    tile: u32,
}

impl TileGrid {
    fn per_row(&self) -> usize {
        self.window.width().div_ceil(self.tile) as usize
    }

    fn rows(&self) -> usize {
        self.window.height().div_ceil(self.tile) as usize
    }

    fn count(&self) -> usize {
        self.per_row() * self.rows()
    }

    /// Tile `t` (row-major).
    fn tile(&self, t: usize) -> Window {
        let (ty, tx) = ((t / self.per_row()) as u32, (t % self.per_row()) as u32);
        let x0 = self.window.x0 + tx * self.tile;
        let y0 = self.window.y0 + ty * self.tile;
        Window {
            x0,
            y0,
            x1: (x0 + self.tile).min(self.window.x1),
            y1: (y0 + self.tile).min(self.window.y1),
        }
    }
}

/// The rows of tiles of a streamed render: workers take tiles in row-major order, never
/// more than `ahead` rows past the oldest row not yet handed on, and the worker that
/// completes the oldest row hands it (and any complete rows after it) on while the others
/// keep rendering.
struct Flow {
    grid: TileGrid,
    aovs: bool,
    ahead: usize,
    next_tile: AtomicU64,
    state: std::sync::Mutex<FlowState>,
    turn: std::sync::Condvar,
}

struct FlowState {
    /// The oldest row not yet handed on.
    next_row: usize,
    /// Finished tiles of the rows from `next_row` on.
    done: std::collections::BTreeMap<usize, Vec<TileAcc>>,
    /// Whether a worker is handing rows on.
    handing: bool,
    error: Option<RenderError>,
}

impl Flow {
    fn new(grid: TileGrid, aovs: bool, ahead: u64) -> Self {
        Self {
            grid,
            aovs,
            ahead: usize::try_from(ahead).unwrap_or(usize::MAX).max(1),
            next_tile: AtomicU64::new(0),
            state: std::sync::Mutex::new(FlowState {
                next_row: 0,
                done: std::collections::BTreeMap::new(),
                handing: false,
                error: None,
            }),
            turn: std::sync::Condvar::new(),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, FlowState> {
        self.state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// One worker: takes tiles until none is left or an error stops the render.
    fn work(
        &self,
        render: impl Fn(&mut TileAcc),
        hand_on: impl Fn(Vec<TileAcc>) -> Result<(), RenderError>,
    ) {
        let per_row = self.grid.per_row();
        loop {
            let t = self.next_tile.fetch_add(1, Ordering::Relaxed) as usize;
            if t >= self.grid.count() {
                return;
            }
            let row = t / per_row;
            {
                let mut st = self.lock();
                while row >= st.next_row + self.ahead && st.error.is_none() {
                    st = self
                        .turn
                        .wait(st)
                        .unwrap_or_else(std::sync::PoisonError::into_inner);
                }
                if st.error.is_some() {
                    return;
                }
            }
            let mut acc = match TileAcc::new(self.grid.tile(t), self.aovs) {
                Ok(acc) => acc,
                Err(e) => return self.fail(e),
            };
            render(&mut acc);
            let mut st = self.lock();
            st.done.entry(row).or_default().push(acc);
            if st.handing {
                continue;
            }
            st.handing = true;
            // Hand on every complete row from the oldest, without the lock while writing.
            loop {
                let next = st.next_row;
                if st.error.is_some() || st.done.get(&next).is_none_or(|r| r.len() < per_row) {
                    break;
                }
                let mut tiles = st.done.remove(&next).unwrap_or_default();
                drop(st);
                tiles.sort_by_key(|a| a.win.x0);
                let result = hand_on(tiles);
                st = self.lock();
                st.next_row += 1;
                if let Err(e) = result {
                    st.error.get_or_insert(e);
                }
                self.turn.notify_all();
            }
            st.handing = false;
        }
    }

    fn fail(&self, e: RenderError) {
        self.lock().error.get_or_insert(e);
        self.turn.notify_all();
    }

    /// The first error, once every worker has stopped.
    fn result(&self) -> Result<(), RenderError> {
        self.lock().error.take().map_or(Ok(()), Err)
    }
}

/// How many workers a render with `threads` runs.
#[cfg(feature = "parallel")]
fn pool_threads(threads: Option<usize>) -> usize {
    match threads {
        None | Some(0) => rayon::current_num_threads(),
        Some(n) => n,
    }
}

#[cfg(not(feature = "parallel"))]
fn pool_threads(_threads: Option<usize>) -> usize {
    1
}

/// Runs `work` once on every thread of the current pool.
#[cfg(feature = "parallel")]
fn on_every_thread(work: impl Fn() + Sync) {
    rayon::broadcast(|_| work());
}

#[cfg(not(feature = "parallel"))]
fn on_every_thread(work: impl Fn() + Sync) {
    work();
}

#[cfg(feature = "parallel")]
fn with_pool(threads: Option<usize>, body: impl FnOnce() + Send) -> Result<(), RenderError> {
    match threads {
        None | Some(0) => {
            body();
            Ok(())
        }
        Some(threads) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|source| RenderError::Threads { threads, source })?;
            pool.install(body);
            Ok(())
        }
    }
}

#[cfg(feature = "parallel")]
fn for_each_tile(tiles: &mut [TileAcc], f: impl Fn(&mut TileAcc) + Sync + Send) {
    use rayon::prelude::*;
    tiles.par_iter_mut().for_each(f);
}

#[cfg(not(feature = "parallel"))]
fn with_pool(_threads: Option<usize>, body: impl FnOnce() + Send) -> Result<(), RenderError> {
    body();
    Ok(())
}

#[cfg(not(feature = "parallel"))]
fn for_each_tile(tiles: &mut [TileAcc], f: impl Fn(&mut TileAcc) + Sync + Send) {
    tiles.iter_mut().for_each(f);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strata_tile_the_pixel_once_each() {
        for spp in [1, 2, 3, 4, 7, 8, 9, 12, 16, 30, 64, 97] {
            let st = Strata::new(spp);
            assert_eq!(st.nx * st.ny, spp);
            assert!(st.nx <= st.ny && st.nx * st.nx <= spp);
            // Every stratum is visited exactly once by samples 0..spp.
            let mut seen = vec![false; spp as usize];
            for k in 0..spp {
                let p = st.point(k, Vec2::splat(0.5));
                let (cx, cy) = ((p.x * st.nx as f32) as u32, (p.y * st.ny as f32) as u32);
                let cell = (cy * st.nx + cx) as usize;
                assert!(!seen[cell], "spp {spp}: stratum {cell} twice");
                seen[cell] = true;
                // Jitter stays inside the stratum, and below 1 even at its upper edge.
                let top = st.point(k, Vec2::splat(1.0 - f32::EPSILON / 2.0));
                assert!(top.x < 1.0 && top.y < 1.0);
                let q = st.point(k, Vec2::splat(0.999));
                assert_eq!((q.x * st.nx as f32) as u32, cx, "spp {spp}");
            }
            assert!(seen.iter().all(|&s| s));
        }
        assert_eq!((Strata::new(8).nx, Strata::new(8).ny), (2, 4));
        assert_eq!((Strata::new(16).nx, Strata::new(16).ny), (4, 4));
    }

    #[test]
    fn the_first_samples_spread_over_the_pixel() {
        // With 16 strata, the first four samples fall in four different rows and columns
        // of the 4×4 grid... at least in two of each.
        let st = Strata::new(16);
        let cells: Vec<(u32, u32)> = (0..4)
            .map(|k| {
                let p = st.point(k, Vec2::splat(0.5));
                ((p.x * 4.0) as u32, (p.y * 4.0) as u32)
            })
            .collect();
        let rows: std::collections::BTreeSet<u32> = cells.iter().map(|c| c.1).collect();
        let cols: std::collections::BTreeSet<u32> = cells.iter().map(|c| c.0).collect();
        assert!(rows.len() >= 2 && cols.len() >= 2, "{cells:?}");
    }

    #[test]
    fn gaussian_warp_follows_the_truncated_gaussian() {
        let (s, r_max) = (Filter::GAUSSIAN_SIGMA, Filter::GAUSSIAN_RADIUS);
        let n = 256u32;
        let st = Strata::new(n * n);
        let (mut inside_sigma, mut mean) = (0u32, Vec2::ZERO);
        for k in 0..n * n {
            let p = Filter::Gaussian.warp(st.point(k, Vec2::splat(0.5))) - Vec2::splat(0.5);
            assert!(p.length() <= r_max * (1.0 + 1e-6), "{p}");
            inside_sigma += u32::from(p.length() < s);
            mean += p;
        }
        // P(r < σ) for the 2D Gaussian truncated at R: (1 − e^{−1/2}) / (1 − e^{−R²/2σ²}).
        let want =
            (1.0 - (-0.5f64).exp()) / (1.0 - (-f64::from(r_max * r_max / (2.0 * s * s))).exp());
        let got = f64::from(inside_sigma) / f64::from(n * n);
        assert!((got - want).abs() < 2e-3, "{got} vs {want}");
        assert!((mean / (n * n) as f32).length() < 1e-3, "{mean}");
        // The box filter leaves points where they are.
        assert_eq!(
            Filter::Box.warp(Vec2::new(0.25, 0.75)),
            Vec2::new(0.25, 0.75)
        );
        for f in Filter::ALL {
            assert_eq!(Filter::from_name(f.name()), Some(f));
        }
    }

    #[test]
    fn progressive_schedules_cover_every_sample_once() {
        for spp in [1, 2, 3, 5, 17, 100] {
            for progressive in [false, true] {
                let passes = schedule(spp, progressive);
                assert_eq!(passes.first().map(|p| p.0), Some(0));
                assert_eq!(passes.last().map(|p| p.1), Some(spp));
                assert!(passes.windows(2).all(|w| w[0].1 == w[1].0));
                assert!(
                    passes
                        .iter()
                        .all(|p| p.0 < p.1 && p.1 - p.0 <= 16 || !progressive)
                );
            }
        }
        assert_eq!(
            schedule(10, true),
            [(0, 1), (1, 2), (2, 4), (4, 8), (8, 10)]
        );
    }
}
