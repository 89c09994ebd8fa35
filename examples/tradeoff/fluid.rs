//! The isosurface root method per cell (Marmitt et al. 2004's comparison): linear,
//! Neubauer's repeated linear interpolation, the closed-form cubic and Marmitt's isolated
//! secant, against a densely sampled f64 reference of the same trilinear field.

use crate::report::{Area, Check, Ctx, Point, median_max, time};
use raycast::core::{Accuracy, Intersect, Interval, Ray, roots};
use raycast::fluid::{DensityGrid, Fluid, FluidParams, Method};
use raycast_testkit::Rng;
use std::fmt::Write as _;
use std::hint::black_box;

/// Samples per cell of the reference march.
const PER_CELL: f64 = 32.0;

pub fn area(ctx: Ctx) -> Area {
    let file = ctx.pick(
        "assets/fluid/bunny_frame_14_7705_particles.vtk",
        "assets/fluid/cube_2366_particles.vtk",
    );
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
    let particles = raycast::fluid::read_particles(&path).expect("the particle file reads");
    let p = FluidParams::new(0.025);
    let spacing = f64::from(p.cell_size * p.radius);
    let grid = DensityGrid::build(&particles, p.radius, p.cell_size, p.kernel_radius, p.volume)
        .expect("valid grid");
    let iso = f64::from(p.iso);
    let marmitt =
        Fluid::from_grid(grid.clone(), p.iso, Method::Marmitt, false).expect("an untiled grid");
    let b = marmitt.bounds();
    let mut rng = Rng::new(0xF1D);
    let rays: Vec<Ray> = (0..ctx.pick(4000, 300))
        .map(|_| {
            let o = b.center() + 2.0 * b.extent().length() * rng.dir_f32();
            let target = rng.in_box(&b).as_vec3a();
            Ray::new(o, target - o)
        })
        .collect();
    // The reference: the first sign change of field − iso along the f64 ray, sampled
    // PER_CELL times per cell through the box, refined by Illinois to f64 width.
    let reference: Vec<Option<f64>> = rays
        .iter()
        .map(|r| {
            let span = b.intersect_ray(r, Interval::POSITIVE)?;
            let (o, d) = (r.origin.as_dvec3(), r.dir.as_dvec3());
            let g = |t: f64| grid.sample(o + t * d) - iso;
            let (t0, t1) = (f64::from(span.min), f64::from(span.max));
            let steps = ((t1 - t0) * d.length() / spacing * PER_CELL)
                .ceil()
                .max(1.0) as usize;
            let (mut ta, mut fa) = (t0, g(t0));
            for k in 1..=steps {
                let tb = t0 + (t1 - t0) * k as f64 / steps as f64;
                let fb = g(tb);
                if (fa <= 0.0) != (fb <= 0.0) {
                    return Some(roots::illinois(g, ta, tb, fa, fb, 0.0, 200).0);
                }
                (ta, fa) = (tb, fb);
            }
            None
        })
        .collect();
    let methods = [
        ("linear", Method::Linear),
        ("neubauer 1", Method::Neubauer(1)),
        ("neubauer 3 (fast)", Method::Neubauer(3)),
        ("neubauer 8", Method::Neubauer(8)),
        ("cubic", Method::Cubic),
        ("marmitt (robust, exact)", Method::Marmitt),
    ];
    let mut table = String::from(
        "| method | ns/ray median (min–max) | median rel. t error | max rel. t error | missed roots | false hits | rays (reference hits) |\n|---|---|---:|---:|---:|---:|---:|\n",
    );
    let ref_hits = reference.iter().filter(|r| r.is_some()).count();
    let (mut points, mut checks) = (Vec::new(), Vec::new());
    for (name, method) in methods {
        let fluid = marmitt.clone().with_method(method);
        let t = time(ctx.repeats(), 1.0, || {
            for r in &rays {
                black_box(fluid.intersect(black_box(r), Interval::POSITIVE));
            }
            rays.len()
        });
        let (mut errors, mut missed, mut false_hits) = (Vec::new(), 0, 0);
        for (r, t_ref) in rays.iter().zip(&reference) {
            let got = fluid
                .intersect(r, Interval::POSITIVE)
                .map(|h| f64::from(h.t));
            // A root is missed when the method finds nothing, or first finds a root more
            // than a cell beyond the reference's (it skipped one).
            let cell_t = spacing / r.dir.as_dvec3().length();
            match (got, t_ref) {
                (Some(t), Some(t_ref)) if t > t_ref + cell_t => missed += 1,
                (Some(t), Some(t_ref)) => errors.push((t - t_ref).abs() / t_ref.abs()),
                (None, Some(_)) => missed += 1,
                (Some(_), None) => false_hits += 1,
                (None, None) => {}
            }
        }
        let (med, max) = median_max(errors);
        let _ = writeln!(
            table,
            "| {name} | {t} | {med:.1e} | {max:.1e} | {missed} | {false_hits} | {} ({ref_hits}) |",
            rays.len()
        );
        for a in Accuracy::ALL {
            if a != Accuracy::Fast && Method::from_accuracy(a) == method {
                checks.push(Check {
                    preset: a,
                    what: "fluid isosurface: missed roots".to_owned(),
                    count: missed,
                });
            }
        }
        points.push(Point {
            label: name.to_owned(),
            x: t.median,
            y: med.max((missed + false_hits) as f64 / rays.len() as f64),
        });
    }
    Area {
        name: "fluid",
        title: "Isosurface root method per cell",
        about: format!(
            "`{file}` ({} particles, r = 0.025, grid 0.5r, kernel 4r, iso 0.6, SPH volumes): {} seeded rays from 2 box diagonals away aimed into the box. Reference: the same trilinear field minus the iso value, sampled {PER_CELL} times per cell along the f64 ray and the first sign change refined by Illinois in f64. A root is missed when the method finds none or first finds one more than a cell beyond the reference's. The plot's y is the larger of the median relative t error and the fraction of rays missed or falsely hit.",
            particles.len(),
            rays.len()
        ),
        table,
        points,
        x_label: "ns per ray (closest hit)",
        y_label: "median rel. t error or fraction wrong",
        checks,
    }
}
