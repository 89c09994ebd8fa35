//! A scene built in Rust, not read from a file: a glass ball and a CSG solid of mixed kinds
//! (a box minus a ball and a cylinder) on a floor, under a quad area light and a constant
//! sky, path traced and written as a PNG. Run with
//! `cargo run --release --example glass_sphere [OUT.png] [SPP]` (`glass_sphere.png`, 64).
//!
//! `scenes/glass_sphere.toml` is the same scene as a file; `tests/code_scenes.rs` holds the
//! two to the same image, bit for bit.

// ci-args: target/glass_sphere.png 2

use raycast::prelude::*;

/// The scene: every name it needs comes from the prelude.
pub fn scene() -> Result<World<Geometry>, Box<dyn std::error::Error>> {
    let camera = Camera::perspective(
        Vec3A::new(0.0, 2.2, 6.0),
        Vec3A::new(0.0, 0.6, 0.0),
        Vec3A::Y,
        40.0,
    )?;
    let mut b = WorldBuilder::new(camera);
    let glass = b.material(Material::glass(1.5, Vec3::ZERO)?);
    let floor = b.material(Material::lambert(Vec3::splat(0.7))?);
    let red = b.material(Material::lambert(Vec3::new(0.8, 0.2, 0.15))?);
    let lamp = b.material(Material::emissive(Vec3::splat(12.0))?);

    b.object(Sphere::new(Vec3A::new(-0.9, 0.8, 0.0), 0.8)?, glass);
    // The floor faces up: edge_u × edge_v = +y.
    let corner = Vec3A::new(-6.0, 0.0, 6.0);
    b.object(
        Quad::new(
            corner,
            Vec3A::new(12.0, 0.0, 0.0),
            Vec3A::new(0.0, 0.0, -12.0),
        )?,
        floor,
    );
    // A box minus a ball (a notch in its top front edge) minus a cylinder (a bore along
    // its own z axis, through the front face): CSG operands of different kinds are `Solid`s.
    let cube = Solid::new(Cuboid::new(
        Vec3A::new(0.4, 0.0, -0.6),
        Vec3A::new(1.6, 1.2, 0.6),
    )?);
    let ball = Solid::new(Sphere::new(Vec3A::new(1.3, 1.2, 0.6), 0.5)?);
    let place = Transform::try_from_srt(
        Vec3::ONE,
        Vec3::new(0.0, 0.0, 30.0),
        Vec3::new(0.9, 0.5, 0.0),
    )?;
    let bore = Cylinder::closed(0.25, -1.0, 1.0)?.transformed(place);
    b.object(
        Csg::new(Op::Difference, [cube, ball, Solid::new(bore)])?,
        red,
    );
    // The light faces down (edge_u × edge_v = −y): its radiance is its material's, once.
    let corner = Vec3A::new(-0.75, 3.5, -0.75);
    b.object(
        Quad::new(corner, Vec3A::new(1.5, 0.0, 0.0), Vec3A::new(0.0, 0.0, 1.5))?,
        lamp,
    );
    b.environment(Environment::Constant(Vec3::splat(0.3)));
    // No integrator set: glass and an emitter pick `path`, as a scene file would.
    Ok(b.build())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "glass_sphere.png".into());
    let spp = args.next().map_or(Ok(64), |s| s.parse())?;
    let world = scene()?;
    let settings = RenderSettings {
        width: 320,
        height: 240,
        spp,
        ..Default::default()
    };
    let film = render(&world, &settings, &|_done, _total| {})?;
    film.write_png(std::path::Path::new(&out), ToneMap::default())?;
    println!("rendered with {:?} to {out}", world.integrator);
    Ok(())
}
