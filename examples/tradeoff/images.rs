//! Whole images: the shipped scenes at each preset against the `Exact` render (time, RMSE,
//! differing pixels, false-colour difference images), and the path tracer's estimator
//! choices against a high-sample reference.

use crate::report::{Area, Check, Ctx, Point, Timing, time, write_png};
use raycast::core::Accuracy;
use raycast::core::glam::Vec3;
use raycast::render::{Film, PathMode, PathSettings, RenderSettings, render};
use raycast::scene::Scene;
use std::fmt::Write as _;
use std::path::Path;

const SCENES: [&str; 4] = ["quadrics", "bunny", "csg", "fluid"];

/// Renders `scene` with `settings`, timed over `repeats` renders (ms).
fn timed(scene: &Scene, settings: &RenderSettings, repeats: usize) -> (Film, Timing) {
    let mut film = None;
    let t = time(repeats, 1e-6, || {
        film = Some(render(&scene.world, settings, &|_, _| {}).expect("the scene renders"));
        1
    });
    (film.expect("rendered"), t)
}

/// RMSE of linear RGB over all channels, and the fraction of pixels whose 8-bit sRGB
/// differs by more than 2 levels in some channel.
fn compare(a: &Film, b: &Film, tone: raycast::render::ToneMap) -> (f64, f64) {
    let (pa, pb) = (a.pixels(), b.pixels());
    let se: f64 = pa
        .iter()
        .zip(pb)
        .map(|(x, y)| f64::from((*x - *y).length_squared()))
        .sum();
    let rmse = (se / (3 * pa.len().max(1)) as f64).sqrt();
    let (sa, sb) = (a.to_srgb8(tone), b.to_srgb8(tone));
    let differ = sa
        .chunks(3)
        .zip(sb.chunks(3))
        .filter(|(x, y)| x.iter().zip(*y).any(|(p, q)| p.abs_diff(*q) > 2))
        .count();
    (rmse, differ as f64 / pa.len().max(1) as f64)
}

/// A false-colour map of the per-pixel difference `max |a − b|` (linear): black where
/// equal, then log-spaced from 10⁻⁴ (blue) through 10⁻² (red) to ≥ 1 (yellow).
fn difference_image(a: &Film, b: &Film) -> Vec<u8> {
    a.pixels()
        .iter()
        .zip(b.pixels())
        .flat_map(|(x, y)| {
            let d = (*x - *y).abs().max_element();
            if d == 0.0 {
                return [0, 0, 0];
            }
            let s = ((d.log10() + 4.0) / 4.0).clamp(0.0, 1.0);
            let ramp = |lo: Vec3, hi: Vec3, f: f32| lo + (hi - lo) * f;
            let (blue, red, yellow) = (
                Vec3::new(0.1, 0.2, 1.0),
                Vec3::new(1.0, 0.1, 0.1),
                Vec3::new(1.0, 1.0, 0.2),
            );
            let c = if s < 0.5 {
                ramp(blue, red, s * 2.0)
            } else {
                ramp(red, yellow, s * 2.0 - 1.0)
            };
            [
                (c.x * 255.0) as u8,
                (c.y * 255.0) as u8,
                (c.z * 255.0) as u8,
            ]
        })
        .collect()
}

/// The four scenes at every preset, as a Markdown section (images written to `out`).
pub fn scenes(ctx: Ctx, root: &Path, out: &Path) -> anyhow::Result<String> {
    let mut md = String::from(
        "### Whole images: the shipped scenes at each preset\n\nEach scene rendered with `raycast render --accuracy PRESET` (`Scene::load_with`), same seed, at half the scene's width and height with its samples per pixel; time: median of 3 renders (min–max; one render where it takes over 5 s), all cores. Compared with the `Exact` render: RMSE of linear RGB and the fraction of pixels whose 8-bit sRGB differs by more than 2 levels. Difference images: black where equal, then log-spaced from 10⁻⁴ (blue) through 10⁻² (red) to ≥ 1 (yellow).\n\n| scene | preset | render ms median (min–max) | RMSE vs exact | pixels differing | difference |\n|---|---|---:|---:|---:|---|\n",
    );
    for name in SCENES {
        let path = root.join(format!("scenes/{name}.toml"));
        let mut films = Vec::new();
        for a in Accuracy::ALL {
            let over = raycast::scene::Overrides {
                accuracy: Some(a),
                ..Default::default()
            };
            let scene = Scene::load_with(&path, &over)?;
            let mut settings = scene.render_settings();
            // Half the scene's size (a quarter in the quick run, at 1 sample).
            let shrink = ctx.pick(2, 4);
            settings.width = (settings.width / shrink).max(8);
            settings.height = (settings.height / shrink).max(8);
            if ctx.quick {
                settings.spp = 1;
            }
            // Three timed renders, or one when a render takes more than 5 s.
            let (film, mut t) = timed(&scene, &settings, 1);
            if !ctx.quick && t.median < 5000.0 {
                (_, t) = timed(&scene, &settings, 3);
            }
            films.push((a, film, t, scene.film.tone, settings));
        }
        let exact = &films[2].1;
        for (a, film, t, tone, s) in &films {
            let (rmse, differ) = compare(film, exact, *tone);
            let cell = if *a == Accuracy::Exact {
                let png = out.join(format!("{name}-exact.png"));
                if !ctx.quick {
                    write_png(&png, s.width, s.height, &exact.to_srgb8(*tone))?;
                }
                format!("![{name} exact]({})", rel(root, &png))
            } else {
                let png = out.join(format!("diff-{name}-{}.png", a.name()));
                if !ctx.quick {
                    write_png(&png, s.width, s.height, &difference_image(film, exact))?;
                }
                format!("![{name} {} − exact]({})", a.name(), rel(root, &png))
            };
            let _ = writeln!(
                md,
                "| {name} | {} | {t} | {rmse:.2e} | {:.3} % | {cell} |",
                a.name(),
                100.0 * differ
            );
        }
    }
    md.push('\n');
    Ok(md)
}

fn rel(root: &Path, p: &Path) -> String {
    p.strip_prefix(root).unwrap_or(p).display().to_string()
}

/// The relative bias of `film`'s image mean against `reference`'s (independent renders
/// of one scene) and its standard error, both as fractions of the reference's mean: the
/// per-pixel differences of the RGB means are independent with mean zero when both
/// estimators are unbiased, so their mean over `N` pixels is normal with standard error
/// `sd/√N`.
fn image_bias(film: &Film, reference: &Film) -> (f64, f64) {
    let d: Vec<f64> = film
        .pixels()
        .iter()
        .zip(reference.pixels())
        .map(|(x, y)| f64::from((*x - *y).element_sum()) / 3.0)
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let level = reference
        .pixels()
        .iter()
        .map(|p| f64::from(p.element_sum()) / 3.0)
        .sum::<f64>()
        / n;
    (mean / level, (var / n).sqrt() / level)
}

/// The path tracer's estimators on the Cornell box against a high-sample reference.
///
/// Checks (in both runs): every estimator's image mean agrees with the reference's within
/// 4 standard errors (a false alarm has probability 2Φ(−4) ≈ 6e-5 per estimator), and the
/// standard error is at most 5 %/6.33 of the mean, so an estimator that loses or adds 5 %
/// of the energy lies 6.33 standard errors off and fails with probability ≥ 99 %. The
/// checks take renders of their own, sized for that.
pub fn path_area(ctx: Ctx, root: &Path) -> Area {
    let scene = Scene::load(&root.join("scenes/cornell.toml")).expect("cornell.toml compiles");
    let mut world = scene.world;
    let size = ctx.pick(64, 16);
    let settings = |spp: u32, seed: u64| RenderSettings {
        width: size,
        height: size,
        spp,
        seed,
        ..RenderSettings::default()
    };
    let max_depth = 8;
    // The reference: MIS, no roulette, many samples, another seed.
    world.path = PathSettings {
        max_depth,
        rr_depth: max_depth,
        mode: PathMode::Mis,
    };
    let ref_spp = ctx.pick(1024, 16);
    let reference = render(&world, &settings(ref_spp, 99), &|_, _| {}).expect("renders");
    let spp = ctx.pick(16, 2);
    let mut methods: Vec<(String, PathSettings)> = Accuracy::ALL
        .into_iter()
        .map(|a| {
            let mut p = PathSettings::from_accuracy(a);
            p.max_depth = max_depth;
            if a == Accuracy::Exact {
                p.rr_depth = max_depth;
            }
            (format!("MIS, rr_depth {} ({})", p.rr_depth, a.name()), p)
        })
        .collect();
    for (label, mode) in [
        ("light sampling only", PathMode::NeeOnly),
        ("BSDF sampling only", PathMode::BsdfOnly),
    ] {
        methods.push((
            format!("{label}, rr_depth 5"),
            PathSettings {
                max_depth,
                rr_depth: 5,
                mode,
            },
        ));
    }
    let mut table = String::from(
        "| estimator | render ms median (min–max) | RMSE vs reference | RMSE × √time | image mean vs reference |\n|---|---:|---:|---:|---:|\n",
    );
    let mut points = Vec::new();
    let mut checks = Vec::new();
    // The bias check's own renders, the same in both runs: a 16 × 16 image (the standard
    // error depends on the samples taken, not on the image size), the reference at 1024
    // samples per pixel and each estimator at 256, BSDF sampling alone (the noisiest) at
    // 2048.
    let check_settings = |spp: u32, seed: u64| RenderSettings {
        width: 16,
        height: 16,
        ..settings(spp, seed)
    };
    world.path = PathSettings {
        max_depth,
        rr_depth: max_depth,
        mode: PathMode::Mis,
    };
    let check_reference = render(&world, &check_settings(1024, 98), &|_, _| {}).expect("renders");
    for (label, p) in methods {
        world.path = p;
        let mut film = None;
        let t = time(ctx.pick(3, 1), 1e-6, || {
            film = Some(render(&world, &settings(spp, 1), &|_, _| {}).expect("renders"));
            1
        });
        let film = film.expect("rendered");
        let se: f64 = film
            .pixels()
            .iter()
            .zip(reference.pixels())
            .map(|(x, y)| f64::from((*x - *y).length_squared()))
            .sum();
        let rmse = (se / (3 * film.pixels().len()) as f64).sqrt();
        let check_spp = if p.mode == PathMode::BsdfOnly {
            2048
        } else {
            256
        };
        let check_film =
            render(&world, &check_settings(check_spp, 2), &|_, _| {}).expect("renders");
        let (bias, bias_se) = image_bias(&check_film, &check_reference);
        let preset = match p.mode {
            PathMode::Mis if p.rr_depth == 1 => Accuracy::Fast,
            PathMode::Mis if p.rr_depth >= max_depth => Accuracy::Exact,
            _ => Accuracy::Robust,
        };
        checks.push(Check {
            preset,
            what: format!(
                "path {label}: image mean {:+.2} % off the reference (± {:.2} %), beyond 4 standard errors",
                100.0 * bias,
                100.0 * bias_se
            ),
            count: usize::from(bias.abs() > 4.0 * bias_se),
        });
        checks.push(Check {
            preset,
            what: format!(
                "path {label}: standard error of the image mean {:.2} %, too large to see a 5 % error",
                100.0 * bias_se
            ),
            count: usize::from(bias_se > 0.05 / 6.33),
        });
        let _ = writeln!(
            table,
            "| {label} | {t} | {rmse:.4} | {:.4} | {:+.2} % ± {:.2} % |",
            rmse * t.median.sqrt(),
            100.0 * bias,
            100.0 * bias_se
        );
        points.push(Point {
            label,
            x: t.median,
            y: rmse,
        });
    }
    Area {
        name: "path",
        title: "Path-tracing estimators (Cornell box)",
        about: format!(
            "`scenes/cornell.toml` at {size}×{size}, {spp} samples per pixel, max_depth {max_depth}, against a reference of {ref_spp} samples per pixel (MIS, no roulette, another seed). Russian roulette is unbiased: it trades noise for time; the one-strategy estimators are unbiased here too but noisier. `RMSE × √time` is the efficiency (lower is better: equal-time noise). The presets map to the first three rows (`PathSettings::from_accuracy`). The last column is each estimator's image mean against the reference's with its standard error (from the per-pixel differences of 16 × 16 renders of their own: the reference at 1024 samples per pixel, the estimators at 256, BSDF sampling alone at 2048); the run fails when one lies beyond 4 standard errors or the standard error exceeds 0.79 % (5 %/6.33, so a 5 % energy error cannot pass)."
        ),
        table,
        points,
        x_label: "render ms",
        y_label: "RMSE vs reference",
        checks,
    }
}
