//! Analytic shapes with nothing but `raycast-core` and `raycast-shapes`: a few shapes built
//! with their named constructors, placed by transforms, and a grid of pinhole rays traced
//! against them, printed as ASCII art (the first hit's normal shaded against a light).
//!
//! `cargo run -p raycast-shapes --example shapes_alone`

use raycast_core::glam::Vec3A;
use raycast_core::{Intersect, Interval, Pinhole, SurfaceHit, Transform};
use raycast_shapes::{Analytic, Cuboid, Cylinder, Disk, Sphere};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Shapes in their local frames, placed in the world by transforms (`a * b`: b first).
    let can = Cylinder::closed(0.6, -0.8, 0.8)?;
    let shapes: Vec<(Analytic, Transform)> = vec![
        (
            Sphere::new(Vec3A::ZERO, 1.0)?.into(),
            Transform::translate(Vec3A::new(-1.6, 0.0, 0.0))?,
        ),
        (
            can.into(),
            Transform::translate(Vec3A::new(1.5, 0.0, 0.0))? * Transform::rotate(Vec3A::X, 70.0)?,
        ),
        (
            Cuboid::new(Vec3A::splat(-0.4), Vec3A::splat(0.4))?.into(),
            Transform::translate(Vec3A::new(0.0, 0.9, 0.5))? * Transform::rotate(Vec3A::Y, 30.0)?,
        ),
        (
            Disk::circle(4.0, 0.0)?.into(),
            Transform::translate(Vec3A::new(0.0, -1.0, 0.0))? * Transform::rotate(Vec3A::X, -90.0)?,
        ),
    ];
    let placed: Vec<_> = shapes
        .into_iter()
        .map(|(s, xf)| s.transformed(xf))
        .collect();

    let (w, h) = (72, 28);
    let eye = Vec3A::new(0.0, 1.0, -6.0);
    // Terminal cells are about twice as tall as wide: an image of 2h rows, every other one.
    let cam = Pinhole::look_at(eye, Vec3A::ZERO, Vec3A::Y, 40.0, w, 2 * h)?;
    let light = Vec3A::new(-0.5, 1.0, -0.7).normalize();
    let ramp = b" .:-=+*#%@";
    let mut hits = 0;
    for y in 0..h {
        let mut line = String::with_capacity(w as usize);
        for x in 0..w {
            let ray = cam.ray(x, 2 * y);
            let nearest: Option<SurfaceHit> = placed
                .iter()
                .filter_map(|s| s.intersect_surface(&ray, Interval::POSITIVE))
                .min_by(|a, b| a.t.total_cmp(&b.t));
            line.push(match nearest {
                Some(s) => {
                    hits += 1;
                    let lit = s.facing(ray.dir).dot(light).max(0.0);
                    ramp[1 + (lit * (ramp.len() - 2) as f32).round() as usize] as char
                }
                None => ' ',
            });
        }
        println!("{line}");
    }
    println!("{hits} of {} rays hit", w * h);
    Ok(())
}
