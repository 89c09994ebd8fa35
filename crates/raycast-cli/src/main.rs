//! The `raycast` command-line renderer: `raycast render` turns a scene file (or a glTF/OBJ
//! model file, or the embedded default scene), or a window of it, or some of its samples,
//! into a PNG or an EXR with AOVs, written row by row as the render finishes them;
//! `raycast merge` assembles rendered windows and sample splits into the whole image,
//! `raycast info` summarises a scene, and `raycast bench` runs the ray-tracing benchmarks.
//! Errors, a render that would not fit in memory among them, print one line on standard
//! error and exit with code 2; this is the only raycast crate that prints.

mod bench;
mod memory;
mod merge;
mod progress;

/// Allocation failures end in the one-line out-of-memory message and exit code 2.
#[global_allocator]
static ALLOCATOR: memory::Guard = memory::Guard;

use anyhow::{Context, anyhow, bail};
use clap::{Args, Parser, Subcommand};
use raycast::core::Accuracy;
use raycast::render::{
    Aov, Filter, ImageSpec, Integrator, RenderError, SampleSplit, render_to, write_image,
};
use raycast::scene::{MAX_SIZE, MAX_SPP, Overrides, Scene};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The scene rendered when `raycast render` gets no SCENE.
const DEFAULT_SCENE: &str = include_str!("../../../scenes/default.toml");

#[derive(Parser)]
#[command(
    name = "raycast",
    version,
    about = "Ray casting and ray tracing toolkit"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to a PNG (tone-mapped sRGB) or an EXR (linear float, with AOVs).
    Render(RenderArgs),
    /// Assemble EXR windows rendered with `--crop` into the whole image.
    Merge(merge::MergeArgs),
    /// Print what a scene holds: objects by kind, lights, materials, bounds.
    Info {
        /// The scene file (TOML, JSON, Mitsuba 3 XML or pbrt-v4), or a model file (.gltf, .glb, .obj) as a scene.
        scene: PathBuf,
        /// Set a scene variable, as for `render`.
        #[arg(short = 'D', value_name = "KEY=VALUE", value_parser = parse_define)]
        define: Vec<(String, String)>,
        /// Report the first of these frames of a sequence (default: frame 0).
        #[arg(long, value_name = "A..B", value_parser = progress::parse_frames)]
        frames: Option<(u64, u64)>,
    },
    /// Ray-tracing benchmarks.
    Bench(bench::BenchArgs),
}

#[derive(Args)]
struct RenderArgs {
    /// The scene file (TOML, JSON, Mitsuba 3 XML or pbrt-v4), or a model file (.gltf, .glb, .obj) rendered as a scene with
    /// its cameras, lights and materials; without it, the built-in default scene.
    scene: Option<PathBuf>,
    /// Output image: `.png` or `.exr`. With `--frames`, a pattern: `{}` or `{:0N}` stands for
    /// the frame number, zero-padded to N digits (`out/frame_{:04}.png`).
    #[arg(short, long, default_value = "out.png")]
    output: PathBuf,
    /// Render frames A..B (A included, B not) or frame N of a sequence, one image per frame
    /// in order: the scene's frame patterns (a fluid's `particles = "f_{:04}.bgeo"`) and
    /// `-o` take each frame's number. A frame whose image exists is skipped (see
    /// `--force`); a frame that fails stops the run with exit 2, the frames before it
    /// written.
    #[arg(long, value_name = "A..B", value_parser = progress::parse_frames)]
    frames: Option<(u64, u64)>,
    /// With `--frames`: render frames whose image already exists, too.
    #[arg(long)]
    force: bool,
    /// Image width in pixels (overrides the scene's `[film] width`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_SIZE)))]
    width: Option<u32>,
    /// Image height in pixels (overrides the scene's `[film] height`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_SIZE)))]
    height: Option<u32>,
    /// Samples per pixel (overrides the scene's `[film] spp`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_SPP)))]
    spp: Option<u32>,
    /// Render threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// AOVs to add to an EXR, comma-separated: t, normal, object_id, prim_id, albedo, samples.
    #[arg(long, value_delimiter = ',', value_parser = parse_aov)]
    aov: Vec<Aov>,
    /// Render only the pixel window x0,y0,x1,y1 of the image (x1, y1 exclusive); an EXR
    /// keeps its place in the image for `raycast merge`.
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = progress::parse_crop)]
    crop: Option<raycast::render::Window>,
    /// Pixel filter (overrides the scene's `[render] filter`).
    #[arg(long, value_parser = parse_filter)]
    filter: Option<Filter>,
    /// Stop after this many seconds and write what is done (progressive passes; an EXR
    /// gets the `samples` channel).
    #[arg(long, value_name = "SECONDS", value_parser = progress::parse_seconds)]
    time_limit: Option<std::time::Duration>,
    /// Render only samples A..B (A included, B not) of the `--spp` of every pixel, as one
    /// machine of a sample-split farm: the EXR carries the range and each pixel's sample
    /// count, and `raycast merge` combines splits into the whole render.
    #[arg(long, value_name = "A..B", value_parser = progress::parse_samples)]
    samples: Option<(u32, u32)>,
    /// Refuse to start (exit 2) when the render would need more memory than this (bytes,
    /// or with k, M, G, T, Ki, Mi, Gi, Ti); the machine's available memory and the
    /// cgroup's limit are checked either way.
    #[arg(long, value_name = "SIZE", value_parser = memory::parse_size)]
    max_memory: Option<u64>,
    /// Print primary, shadow and secondary ray counts and rates on standard output.
    #[arg(long)]
    stats: bool,
    /// No progress bar or summary.
    #[arg(short, long)]
    quiet: bool,
    /// Integrator (overrides the scene's `[render] integrator`): cast, normals, phong,
    /// whitted, path (its paths in waves), wavefront (the same as path), path_scalar (one
    /// path at a time: the reference, the same image bit for bit).
    #[arg(long, value_parser = parse_integrator)]
    integrator: Option<Integrator>,
    /// Seed of every pixel's random streams: the same seed gives the same image bit for bit
    /// (any thread count, tile order or crop); another seed, an independent render to
    /// average with it.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Set a scene variable: the file's `"$KEY"` values become VALUE (over its `[vars]`, or a
    /// Mitsuba XML file's `<default name="KEY">`).
    #[arg(short = 'D', value_name = "KEY=VALUE", value_parser = parse_define)]
    define: Vec<(String, String)>,
    /// Speed/accuracy preset of the whole scene (overrides the scene's `[render]
    /// accuracy`; objects with their own `accuracy` keep it): fast, robust, exact.
    #[arg(long, value_parser = parse_accuracy)]
    accuracy: Option<Accuracy>,
}

fn parse_define(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_owned(), v.trim().to_owned())),
        _ => Err(format!("`{text}` is not KEY=VALUE")),
    }
}

fn parse_accuracy(name: &str) -> Result<Accuracy, String> {
    Accuracy::from_name(name.trim())
        .ok_or_else(|| format!("unknown accuracy `{name}` (use fast, robust, exact)"))
}

fn parse_integrator(name: &str) -> Result<Integrator, String> {
    Integrator::from_name(name.trim()).ok_or_else(|| {
        let known: Vec<&str> = Integrator::ALL.iter().map(|i| i.name()).collect();
        format!("unknown integrator `{name}` (use {})", known.join(", "))
    })
}

fn parse_aov(name: &str) -> Result<Aov, String> {
    Aov::from_name(name.trim()).ok_or_else(|| {
        let known: Vec<&str> = Aov::ALL.iter().map(|a| a.name()).collect();
        format!("unknown AOV `{name}` (use {})", known.join(", "))
    })
}

fn parse_filter(name: &str) -> Result<Filter, String> {
    Filter::from_name(name.trim()).ok_or_else(|| {
        let known: Vec<&str> = Filter::ALL.iter().map(|f| f.name()).collect();
        format!("unknown filter `{name}` (use {})", known.join(", "))
    })
}

fn load(path: Option<&Path>, over: &Overrides) -> anyhow::Result<Scene> {
    Ok(match path {
        // A model file is a scene of its own (its cameras, lights and materials).
        Some(p) if raycast::scene::is_model_file(p) => Scene::load_model(p, over)?,
        Some(p) => Scene::load_with(p, over)?,
        None => Scene::parse_with(DEFAULT_SCENE, "<default scene>", Path::new("."), over)?,
    })
}

/// The render command: one image, or with `--frames` one per frame, in order, until one
/// fails. The scene is compiled again for each frame.
fn run_render(args: &RenderArgs) -> anyhow::Result<()> {
    // A name that is not UTF-8 text holds no pattern: it is used as it is.
    let pattern = match args.output.to_str() {
        Some(text) => Some(
            raycast::scene::frames::FramePattern::parse(text)
                .with_context(|| format!("-o {text}"))?,
        ),
        None => None,
    };
    let name = |frame: u64| {
        pattern
            .as_ref()
            .map_or_else(|| args.output.clone(), |p| PathBuf::from(p.expand(frame)))
    };
    let Some((first, end)) = args.frames else {
        return render_frame(args, None, &name(0));
    };
    if end - first > 1 && !pattern.as_ref().is_some_and(|p| p.is_sequence()) {
        bail!(
            "-o {}: --frames {first}..{end} renders {} images, and the output name has no frame placeholder (use `{{}}` or `{{:0N}}`, as in out/frame_{{:04}}.png)",
            args.output.display(),
            end - first
        );
    }
    let (mut rendered, mut skipped) = (0, 0);
    for frame in first..end {
        let output = name(frame);
        if output.exists() && !args.force {
            skipped += 1;
            if !args.quiet {
                eprintln!(
                    "skipped frame {frame}: {} exists (--force renders it again)",
                    output.display()
                );
            }
            continue;
        }
        if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("frame {frame}: creating {}", dir.display()))?;
        }
        // A scene error names the frame already (at the key whose pattern it expanded).
        render_frame(args, Some(frame), &output).map_err(|e| {
            if e.is::<raycast::scene::SceneError>() {
                e
            } else {
                e.context(format!("frame {frame}"))
            }
        })?;
        rendered += 1;
    }
    if !args.quiet {
        eprintln!("frames {first}..{end}: {rendered} rendered, {skipped} skipped");
    }
    Ok(())
}

/// Renders `frame` (the scene's frame patterns at that number; `None`: frame 0) to `output`.
fn render_frame(args: &RenderArgs, frame: Option<u64>, output: &Path) -> anyhow::Result<()> {
    // Check the output before spending time on the render.
    let ext = output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") if !args.aov.is_empty() => {
            bail!("{}: AOVs need EXR output (.exr)", output.display())
        }
        Some("png" | "exr") => {}
        _ => bail!(
            "{}: unsupported output format (use .png or .exr)",
            output.display()
        ),
    }
    let over = Overrides {
        vars: args.define.clone(),
        accuracy: args.accuracy,
        frame,
    };
    let mut scene = load(args.scene.as_deref(), &over)?;
    if let Some(i) = args.integrator {
        scene.world.integrator = i;
    }
    let mut settings = scene.render_settings();
    settings.width = args.width.unwrap_or(settings.width);
    settings.height = args.height.unwrap_or(settings.height);
    settings.spp = args.spp.unwrap_or(settings.spp);
    settings.threads = args.threads.map(usize::from);
    settings.crop = args.crop;
    settings.filter = args.filter.unwrap_or(settings.filter);
    settings.time_limit = args.time_limit;
    settings.seed = args.seed;
    if let Some(c) = args.crop
        && !c.fits(settings.width, settings.height)
    {
        bail!(
            "--crop {c} (x0,y0,x1,y1; x1 and y1 exclusive) reaches outside the {}x{} image",
            settings.width,
            settings.height
        );
    }
    let mut aovs = args.aov.clone();
    let exr = ext.as_deref() == Some("exr");
    if exr && args.time_limit.is_some() && !aovs.contains(&Aov::Samples) {
        aovs.push(Aov::Samples);
    }
    let split = match args.samples {
        None => None,
        Some(_) if !exr => bail!(
            "{}: --samples needs EXR output (.exr), which carries the range and the sample counts",
            output.display()
        ),
        Some(_) if args.time_limit.is_some() => {
            bail!("--samples renders a fixed range of samples and cannot take --time-limit")
        }
        Some((a, b)) if b > settings.spp => bail!(
            "--samples {a}..{b} reaches past the {} samples per pixel (set --spp to the whole render's)",
            settings.spp
        ),
        Some((a, b)) => {
            if !aovs.contains(&Aov::Samples) {
                aovs.push(Aov::Samples);
            }
            settings.samples = Some((a, b));
            Some(SampleSplit {
                start: a,
                end: b,
                spp: settings.spp,
            })
        }
    };
    // The sample count is the film's own; every other AOV needs the first-hit records.
    settings.aovs = aovs.iter().any(|a| *a != Aov::Samples);

    let window = settings.window();
    // Memory: what the film and the scene will hold against what may be spent.
    let threads = settings.threads.unwrap_or_else(rayon::current_num_threads);
    let names: Vec<&str> = aovs.iter().map(|a| a.name()).collect();
    let need = memory::Need {
        film: settings.film_bytes(threads),
        scene: scene.components.iter().map(|c| c.bytes as u64).sum(),
        what: format!(
            "{}x{} pixels{}{}",
            window.width(),
            window.height(),
            if names.is_empty() {
                String::new()
            } else {
                format!(" with {}", names.join(", "))
            },
            if settings.holds_whole_window() {
                ", held whole for --time-limit"
            } else {
                ""
            }
        ),
    };
    memory::check(&need, args.max_memory, memory::available()).map_err(|line| anyhow!(line))?;

    let (first, end) = settings.sample_range();
    let total = u64::from(window.width()) * u64::from(window.height()) * u64::from(end - first);
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(total)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} rendering [{bar:40}] {percent:>3}% {elapsed_precise} {msg}",
        )
        .context("progress bar template")?
        .progress_chars("=> "),
    );
    let limit = settings.time_limit;
    let spec = ImageSpec {
        full: (settings.width, settings.height),
        window,
        aovs: aovs.clone(),
        tone: scene.film.tone,
        split,
    };
    // Rows go to the file as they finish; it is renamed into place only at the end.
    let done = write_image(output, &spec, |sink| -> anyhow::Result<_> {
        let done = render_to(
            &scene.world,
            &settings,
            &|p| {
                bar.set_position(p.samples_done);
                bar.set_message(progress::bar_message(p, limit));
            },
            sink,
        )
        .map_err(|e| match e {
            RenderError::OutOfMemory { bytes, .. } => anyhow!(memory::out_of_memory_line(bytes)),
            e => e.into(),
        })?;
        bar.finish_and_clear();
        // A CSG query that could not be answered reported a miss: the image is wrong
        // there, so it is not written.
        if let Some((at, n)) = scene.incomplete_csg_rays().first() {
            bail!(
                "{}: key `{at}`: {n} rays crossed the CSG tree's surfaces more than {} times and could not be answered; no image written",
                args.scene
                    .as_ref()
                    .map_or_else(|| "the default scene".into(), |p| p.display().to_string()),
                raycast::core::MAX_CROSSINGS
            );
        }
        Ok(done)
    })?;
    if args.stats {
        print!(
            "{}",
            progress::stats_report(&done.rays, done.samples, done.elapsed)
        );
    }
    if !args.quiet {
        let secs = done.elapsed.as_secs_f64().max(1e-9);
        let stopped = if done.complete {
            String::new()
        } else {
            format!(
                ", stopped by the time limit after {} of {total} samples",
                done.samples
            )
        };
        eprintln!(
            "wrote {} ({}x{}{}, {}{stopped}) in {secs:.2} s ({:.2} M camera samples/s, {:.2} M rays/s)",
            output.display(),
            window.width(),
            window.height(),
            args.crop.map_or_else(String::new, |c| format!(
                " window {c} of {}x{}",
                settings.width, settings.height
            )),
            split.map_or_else(
                || format!("{} spp", settings.spp),
                |s| format!("samples {}", s.text())
            ),
            done.samples as f64 / secs / 1e6,
            done.rays.total() as f64 / secs / 1e6,
        );
    }
    Ok(())
}

fn fmt3(v: raycast::core::glam::Vec3A) -> String {
    format!("[{:.4}, {:.4}, {:.4}]", v.x, v.y, v.z)
}

fn run_info(path: &Path, vars: &[(String, String)], frame: Option<u64>) -> anyhow::Result<()> {
    let over = Overrides {
        vars: vars.to_vec(),
        accuracy: None,
        frame,
    };
    let scene = load(Some(path), &over)?;
    let w = &scene.world;
    let count = |names: &mut dyn Iterator<Item = &'static str>| {
        let mut by: BTreeMap<&str, usize> = BTreeMap::new();
        for n in names {
            *by.entry(n).or_default() += 1;
        }
        by.iter()
            .map(|(k, n)| format!("{k} {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!("scene: {}", path.display());
    if let Some(f) = scene.frame {
        println!("frame: {f} (of a sequence)");
    }
    let kind = match w.camera.projection() {
        raycast::render::Projection::Perspective { .. } => "perspective",
        raycast::render::Projection::Orthographic { .. } => "orthographic",
    };
    println!("camera: {kind}, eye {}", fmt3(w.camera.eye()));
    println!(
        "film: {}x{}, {} spp, {} filter",
        scene.film.width,
        scene.film.height,
        scene.film.spp,
        scene.film.filter.name()
    );
    println!("integrator: {}", w.integrator.name());
    println!(
        "objects: {} ({})",
        scene.objects.len(),
        count(&mut scene.objects.iter().map(|o| o.kind))
    );
    println!(
        "lights: {} ({})",
        w.lights.len(),
        count(&mut w.lights.iter().map(|l| l.kind()))
    );
    // Emissive objects light sampling aims at (`lights` counts the point, spot and
    // directional lights only).
    println!("area lights: {}", w.area_lights().len());
    match &w.environment {
        Some(env) => println!("environment: {env}"),
        None => {
            let b = w.background;
            println!("environment: none (background [{}, {}, {}])", b.x, b.y, b.z);
        }
    }
    println!("materials: {}", w.materials().len());
    for (file, triangles) in &scene.mesh_files {
        println!(
            "mesh file: {} ({triangles} triangles, loaded once)",
            file.display()
        );
    }
    let bounded: Vec<_> = scene
        .objects
        .iter()
        .filter(|o| o.bounds.is_finite())
        .collect();
    let unbounded = scene.objects.len() - bounded.len();
    let b = bounded
        .iter()
        .fold(raycast::core::Aabb::EMPTY, |b, o| b.union(o.bounds));
    if bounded.is_empty() {
        println!("bounds: none ({unbounded} unbounded)");
    } else {
        println!(
            "bounds: {} .. {} ({unbounded} unbounded)",
            fmt3(b.min),
            fmt3(b.max)
        );
    }
    println!("components:");
    for c in &scene.components {
        println!("  {c}");
    }
    let features: Vec<&str> = scene.features.iter().copied().collect();
    println!("features: {}", features.join(", "));
    for (k, o) in scene.objects.iter().enumerate() {
        if o.bounds.is_finite() {
            println!(
                "  {k}: {} {} .. {}",
                o.kind,
                fmt3(o.bounds.min),
                fmt3(o.bounds.max)
            );
        } else {
            println!("  {k}: {} (unbounded)", o.kind);
        }
    }
    Ok(())
}

/// The error and its causes on one line. A library error that already quotes its cause
/// (a scene error names the mesh error that made it) keeps it as its `source()` too, so a
/// cause whose text is already in the line is not repeated.
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string().replace('\n', " ");
        if !line.contains(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
    }
    line
}

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so printing to a closed pipe (`raycast info scene.toml | head`)
    // would panic inside `println!`; with the default action the process ends quietly, as
    // other Unix tools do.
    #[cfg(unix)]
    // SAFETY: called first in `main`, before any thread exists; `signal` with `SIG_DFL` only
    // sets the disposition of one signal.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version go to standard output and succeed.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let text = e.to_string();
            let first = text
                .lines()
                .next()
                .unwrap_or("invalid usage")
                .trim_start_matches("error: ");
            eprintln!("error: {first} (see `raycast --help`)");
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Render(args) => run_render(&args),
        Command::Merge(args) => merge::run(&args),
        Command::Info {
            scene,
            define,
            frames,
        } => run_info(&scene, &define, frames.map(|f| f.0)),
        Command::Bench(args) => bench::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}
