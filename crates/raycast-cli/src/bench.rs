//! `raycast bench rays` writes a seeded standard ray set for a mesh; `raycast bench trace`
//! builds the mesh's BVH and traces a ray file, printing build time, throughput (median of
//! repeats), hit count, mean `t` of hits and memory per triangle.
//!
//! Ray file format (any program can produce or consume it): raw little-endian f32, 8 per
//! ray: `ox oy oz tmin dx dy dz tmax` (`tmax` may be `+inf`).
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use rand::{Rng, SeedableRng};
use raycast::core::glam::Vec3A;
use raycast::core::{Aabb, Accuracy, Intersect, Interval, Ray};
use raycast::mesh::{
    BinnedOptions, BuildConfig, Builder, Layout, Mesh, MeshData, MeshOptions, WideConversion,
};
use rayon::prelude::*;

/// `raycast bench rays|trace`.
#[derive(clap::Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    command: BenchCommand,
}

#[derive(clap::Subcommand)]
enum BenchCommand {
    /// Write a standard, seeded ray set for MESH.
    Rays(RaysArgs),
    /// Build MESH's BVH and trace a ray file.
    Trace(TraceArgs),
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Kind {
    /// Camera rays on a 1:1 grid looking at the mesh (coherent).
    Primary,
    /// Random origins in the mesh's box, uniformly random directions.
    Incoherent,
    /// From primary hits (offset by their error bound) to a point light: finite tmax.
    Shadow,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Query {
    /// Closest hit.
    Closest,
    /// Any hit (occlusion, early exit).
    Any,
}

#[derive(clap::Args)]
struct RaysArgs {
    /// The mesh file (.obj, .gltf, .glb).
    mesh: PathBuf,
    /// Which ray set.
    #[arg(long, value_enum)]
    kind: Kind,
    /// Output ray file.
    #[arg(short, long)]
    output: PathBuf,
    /// Number of rays.
    #[arg(long, default_value_t = 1 << 20)]
    count: usize,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Midpoint-subdivide the mesh this many times first (each level: 4× the triangles).
    #[arg(long, default_value_t = 0)]
    subdivide: u32,
    /// Camera field of view in degrees for primary and shadow rays (45 sees the whole
    /// bounding sphere; smaller frames the mesh tighter, so more rays hit).
    #[arg(long, default_value_t = 45.0)]
    fov: f32,
}

#[derive(clap::Args)]
struct TraceArgs {
    /// The mesh file (.obj, .gltf, .glb).
    mesh: PathBuf,
    /// The ray file.
    #[arg(long)]
    rays: PathBuf,
    /// Closest hit or any hit.
    #[arg(long, value_enum, default_value = "closest")]
    query: Query,
    /// Build preset: binned, binned_fast, high_quality (binned over pre-split triangles),
    /// fastest, very_fast, fast, medium, slow, very_slow.
    #[arg(long, default_value = "binned")]
    preset: String,
    /// Tree layout: bvh2, wide or wide-compact.
    #[arg(long, default_value = "wide")]
    layout: String,
    /// How the wide layout is made: the preset's choice, optimal (obvhs's CWBVH
    /// conversion) or greedy (linear-time collapse).
    #[arg(long)]
    wide: Option<String>,
    /// Binned SAH (preset binned): most bins per axis, 2 to 32 (fewer: a faster build).
    #[arg(long)]
    bins: Option<u32>,
    /// Triangle test: robust (watertight) or fast (Möller–Trumbore).
    #[arg(long, default_value = "robust")]
    accuracy: String,
    /// Tracing threads.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Timed repeats (the median is reported).
    #[arg(long, default_value_t = 5)]
    repeats: usize,
    /// Timed builds (the fastest is reported).
    #[arg(long, default_value_t = 1)]
    build_repeats: usize,
    /// Midpoint-subdivide the mesh this many times first (each level: 4× the triangles).
    #[arg(long, default_value_t = 0)]
    subdivide: u32,
}

/// Runs `raycast bench ...`.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    match args.command {
        BenchCommand::Rays(a) => rays(&a),
        BenchCommand::Trace(a) => trace(&a),
    }
}

/// All meshes of the file, placed by their instances, as one triangle soup.
fn load_merged(path: &Path, levels: u32) -> anyhow::Result<MeshData> {
    let file = raycast::mesh::load_file(path)?;
    let mut out = MeshData {
        name: path.display().to_string(),
        ..MeshData::default()
    };
    for inst in &file.instances {
        let m = &file.meshes[inst.mesh];
        let base = u32::try_from(out.positions.len()).context("too many vertices")?;
        out.positions
            .extend(m.positions.iter().map(|&p| inst.transform.point(p)));
        out.indices
            .extend(m.indices.iter().map(|t| t.map(|i| i + base)));
    }
    if out.indices.is_empty() {
        bail!("{}: no triangles", path.display());
    }
    Ok(raycast::mesh::subdivide(&out, levels))
}

/// A ray and its interval, as stored in the file.
type FileRay = (Ray, Interval);

fn rays(a: &RaysArgs) -> anyhow::Result<()> {
    if !(a.fov > 0.0 && a.fov < 180.0) {
        bail!("--fov {} is not between 0 and 180 degrees", a.fov);
    }
    let data = load_merged(&a.mesh, a.subdivide)?;
    let bounds = Aabb::from_points(data.positions.iter().copied());
    let mut rng = rand_pcg::Pcg64::seed_from_u64(a.seed);
    let out: Vec<FileRay> = match a.kind {
        Kind::Primary => camera_rays(&bounds, a.fov, a.count, &mut rng),
        Kind::Incoherent => (0..a.count)
            .map(|_| {
                let big = Aabb::new(
                    bounds.center() - bounds.extent() * 0.6,
                    bounds.center() + bounds.extent() * 0.6,
                );
                let o =
                    big.min + big.extent() * Vec3A::new(rng.random(), rng.random(), rng.random());
                (Ray::new(o, unit(&mut rng)), Interval::POSITIVE)
            })
            .collect(),
        Kind::Shadow => {
            let mesh = Mesh::new(data, MeshOptions::default())?;
            let r = 0.5 * bounds.extent().length();
            let light = bounds.center() + Vec3A::new(1.0, 2.0, 1.5) * r;
            let mut out = Vec::with_capacity(a.count);
            while out.len() < a.count {
                for (ray, range) in camera_rays(&bounds, a.fov, a.count, &mut rng) {
                    if let Some(s) = mesh.intersect_surface(&ray, range) {
                        out.push(s.spawn_ray_to(light));
                        if out.len() == a.count {
                            break;
                        }
                    }
                }
            }
            out
        }
    };
    let mut bytes = Vec::with_capacity(out.len() * 32);
    for (r, i) in &out {
        for v in [
            r.origin.x, r.origin.y, r.origin.z, i.min, r.dir.x, r.dir.y, r.dir.z, i.max,
        ] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    std::fs::write(&a.output, bytes)
        .with_context(|| format!("cannot write {}", a.output.display()))?;
    println!("wrote {} rays to {}", out.len(), a.output.display());
    Ok(())
}

fn unit(rng: &mut impl Rng) -> Vec3A {
    loop {
        let v = Vec3A::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let l = v.length_squared();
        if l > 1e-6 && l <= 1.0 {
            return v / l.sqrt();
        }
    }
}

/// A square grid of jittered pinhole-camera rays with a `fov_deg` field of view, aimed at
/// the box's center (45° sees the whole box).
fn camera_rays(b: &Aabb, fov_deg: f32, count: usize, rng: &mut impl Rng) -> Vec<FileRay> {
    let r = 0.5 * b.extent().length();
    let target = b.center();
    let eye = target + Vec3A::new(0.3, 0.4, 1.0).normalize() * (2.7 * r);
    let fwd = (target - eye).normalize();
    let right = fwd.cross(Vec3A::Y).normalize();
    let up = right.cross(fwd);
    let n = (count as f64).sqrt().ceil() as usize;
    let half = (0.5 * fov_deg).to_radians().tan();
    let mut out = Vec::with_capacity(count);
    'grid: for y in 0..n {
        for x in 0..n {
            if out.len() == count {
                break 'grid;
            }
            let u = ((x as f32 + rng.random::<f32>()) / n as f32 * 2.0 - 1.0) * half;
            let v = (1.0 - (y as f32 + rng.random::<f32>()) / n as f32 * 2.0) * half;
            out.push((
                Ray::new(eye, (fwd + u * right + v * up).normalize()),
                Interval::POSITIVE,
            ));
        }
    }
    out
}

fn read_rays(path: &Path) -> anyhow::Result<Vec<FileRay>> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    if bytes.len() % 32 != 0 {
        bail!(
            "{}: {} bytes is not a whole number of 32-byte rays",
            path.display(),
            bytes.len()
        );
    }
    Ok(bytes
        .chunks_exact(32)
        .map(|c| {
            let f: [f32; 8] = std::array::from_fn(|i| {
                f32::from_le_bytes(c[4 * i..4 * i + 4].try_into().unwrap_or([0; 4]))
            });
            (
                Ray::new(Vec3A::new(f[0], f[1], f[2]), Vec3A::new(f[4], f[5], f[6])),
                Interval::new(f[3], f[7]),
            )
        })
        .collect())
}

fn trace(a: &TraceArgs) -> anyhow::Result<()> {
    let Some(build) = BuildConfig::from_name(&a.preset) else {
        bail!(
            "unknown preset `{}` (expected one of {})",
            a.preset,
            BuildConfig::NAMES.join(", ")
        );
    };
    let Some(layout) = Layout::from_name(&a.layout) else {
        bail!("unknown layout `{}` (bvh2, wide or wide-compact)", a.layout)
    };
    let Some(accuracy) = Accuracy::from_name(&a.accuracy) else {
        bail!("unknown accuracy `{}` (fast, robust or exact)", a.accuracy)
    };
    let build = match a.wide.as_deref() {
        None => build,
        Some("optimal") => build.with_wide(WideConversion::Optimal),
        Some("greedy") => build.with_wide(WideConversion::Greedy),
        Some(other) => bail!("unknown wide conversion `{other}` (optimal or greedy)"),
    };
    let build = match a.bins {
        None => build,
        Some(bins @ 2..=32) => match build.builder {
            Builder::BinnedSah(o) => BuildConfig {
                builder: Builder::BinnedSah(BinnedOptions {
                    max_bins: bins,
                    ..o
                }),
                ..build
            },
            Builder::Ploc(_) => bail!("--bins applies to the binned presets only"),
        },
        Some(other) => bail!("--bins {other}: expected 2 to 32"),
    };
    if a.threads == 0 || a.repeats == 0 {
        bail!("--threads and --repeats must be at least 1");
    }
    let data = load_merged(&a.mesh, a.subdivide)?;
    let rays = read_rays(&a.rays)?;
    let tris = data.indices.len();
    let options = MeshOptions {
        accuracy,
        build: build.with_layout(layout),
    };
    let (mut build_ms, mut mesh) = (f64::INFINITY, None);
    for _ in 0..a.build_repeats.max(1) {
        let copy = data.clone();
        let start = Instant::now();
        let m = Mesh::new(copy, options)?;
        build_ms = build_ms.min(start.elapsed().as_secs_f64() * 1e3);
        mesh = Some(m);
    }
    let Some(mesh) = mesh else {
        bail!("no build ran")
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()?;
    let trace_once = || -> (usize, f64) {
        let chunk = rays.len().div_ceil(a.threads * 64).max(1);
        pool.install(|| {
            rays.par_chunks(chunk)
                .map(|c| {
                    let (mut hits, mut sum_t) = (0usize, 0f64);
                    for (ray, range) in c {
                        match a.query {
                            Query::Closest => {
                                if let Some(h) = mesh.intersect(ray, *range) {
                                    hits += 1;
                                    sum_t += f64::from(h.t);
                                }
                            }
                            Query::Any => hits += usize::from(mesh.intersect_any(ray, *range)),
                        }
                    }
                    (hits, sum_t)
                })
                .reduce(|| (0, 0.0), |x, y| (x.0 + y.0, x.1 + y.1))
        })
    };
    let (hits, sum_t) = trace_once(); // warm-up, and the counts
    let mut rates: Vec<f64> = (0..a.repeats)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(trace_once());
            rays.len() as f64 / t.elapsed().as_secs_f64() / 1e6
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    let median = rates[rates.len() / 2];
    println!("mesh        {} ({tris} triangles)", a.mesh.display());
    println!(
        "build       {build_ms:.1} ms (preset {}, layout {}, accuracy {})",
        a.preset, a.layout, a.accuracy
    );
    println!(
        "rays        {} ({}, {} threads, {} repeats)",
        rays.len(),
        if a.query == Query::Closest {
            "closest"
        } else {
            "any"
        },
        a.threads,
        a.repeats
    );
    println!(
        "Mrays/s     {median:.3} (median; min {:.3}, max {:.3})",
        rates[0],
        rates[rates.len() - 1]
    );
    println!("hits        {hits}");
    if a.query == Query::Closest && hits > 0 {
        println!("mean t      {:.6}", sum_t / hits as f64);
    } else {
        println!("mean t      -");
    }
    println!(
        "references  {} ({:.3} a triangle)",
        mesh.bvh().references(),
        mesh.bvh().references() as f64 / tris as f64
    );
    println!(
        "bytes/tri   {:.1}",
        mesh.accel_memory_bytes() as f64 / tris as f64
    );
    let hist = mesh.bvh().leaf_histogram();
    let sizes: Vec<String> = (1..hist.len())
        .filter(|&n| hist[n] > 0)
        .map(|n| format!("{n}: {}", hist[n]))
        .collect();
    println!(
        "leaves      {} (by size {})",
        hist.iter().sum::<usize>(),
        sizes.join(", ")
    );
    // A four-wide leaf test costs about as much as a node visit.
    println!(
        "sah cost    {:.3} (node 1, triangle 0.25)",
        mesh.bvh().sah_cost(1.0, 0.25)
    );
    Ok(())
}
