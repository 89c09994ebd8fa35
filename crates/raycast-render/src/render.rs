//! Rendering a [`World`] into a [`Film`]: the image is cut into square tiles that are
//! rendered independently (on rayon's work-stealing pool with the `parallel` feature,
//! serially without it). Each pixel draws its jitter from its own PCG32 stream seeded by its
//! index (O'Neill 2014), so the image does not depend on the thread count or tile order.

use crate::{AovSample, Film, SceneGeometry, World};
use glam::{Vec2, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg32;

/// Image size, sampling and threading of a render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Samples per pixel: the first at the pixel centre, the rest jittered uniformly inside it.
    pub spp: u32,
    /// Worker threads (`None` or `Some(0)`: all cores). Ignored without the `parallel` feature.
    pub threads: Option<usize>,
    /// Tile edge in pixels.
    pub tile: u32,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            spp: 1,
            threads: None,
            tile: 16,
        }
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

#[derive(Clone, Copy)]
struct Tile {
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
}

type TileOut = Vec<(Vec3, AovSample)>;

fn render_tile<G: SceneGeometry>(world: &World<G>, s: &RenderSettings, t: Tile) -> TileOut {
    let mut out = Vec::with_capacity(((t.x1 - t.x0) * (t.y1 - t.y0)) as usize);
    for j in t.y0..t.y1 {
        for i in t.x0..t.x1 {
            let index = u64::from(j) * u64::from(s.width) + u64::from(i);
            let mut rng = Pcg32::seed_from_u64(index);
            let (mut sum, aov) = world.trace(&world.camera.center_ray(i, j, s.width, s.height));
            for _ in 1..s.spp {
                let offset = Vec2::new(rng.random(), rng.random());
                sum += world
                    .trace(&world.camera.ray(i, j, offset, s.width, s.height))
                    .0;
            }
            out.push((sum / s.spp as f32, aov));
        }
    }
    out
}

/// Renders `world` with `settings`, calling `progress(done, total)` (in pixels) after each
/// tile, from whichever thread finished it.
pub fn render<G: SceneGeometry>(
    world: &World<G>,
    settings: &RenderSettings,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Film, RenderError> {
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
    let tiles: Vec<Tile> = (0..s.height.div_ceil(s.tile))
        .flat_map(|ty| {
            (0..s.width.div_ceil(s.tile)).map(move |tx| Tile {
                x0: tx * s.tile,
                y0: ty * s.tile,
                x1: ((tx + 1) * s.tile).min(s.width),
                y1: ((ty + 1) * s.tile).min(s.height),
            })
        })
        .collect();
    let total = u64::from(s.width) * u64::from(s.height);
    let done = std::sync::atomic::AtomicU64::new(0);
    let run = |t: &Tile| {
        let out = render_tile(world, &s, *t);
        let d = done.fetch_add(out.len() as u64, std::sync::atomic::Ordering::Relaxed)
            + out.len() as u64;
        progress(d, total);
        out
    };
    let results = run_tiles(&tiles, &s, run)?;
    let mut film = Film::new(s.width, s.height);
    for (t, out) in tiles.iter().zip(results) {
        let mut px = out.into_iter();
        for j in t.y0..t.y1 {
            for i in t.x0..t.x1 {
                if let Some((rgb, aov)) = px.next() {
                    film.set(i, j, rgb, aov, s.spp);
                }
            }
        }
    }
    Ok(film)
}

#[cfg(feature = "parallel")]
fn run_tiles(
    tiles: &[Tile],
    s: &RenderSettings,
    run: impl Fn(&Tile) -> TileOut + Sync + Send,
) -> Result<Vec<TileOut>, RenderError> {
    use rayon::prelude::*;
    match s.threads {
        None => Ok(tiles.par_iter().map(run).collect()),
        Some(threads) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|source| RenderError::Threads { threads, source })?;
            Ok(pool.install(|| tiles.par_iter().map(&run).collect()))
        }
    }
}

#[cfg(not(feature = "parallel"))]
fn run_tiles(
    tiles: &[Tile],
    _s: &RenderSettings,
    run: impl Fn(&Tile) -> TileOut + Sync + Send,
) -> Result<Vec<TileOut>, RenderError> {
    Ok(tiles.iter().map(run).collect())
}
