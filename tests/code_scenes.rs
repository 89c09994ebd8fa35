//! A scene built in Rust (`examples/glass_sphere.rs`, through `WorldBuilder`) and the same
//! scene as a file (`scenes/glass_sphere.toml`) make the same world: the same lights, the
//! same integrator, and the same image bit for bit.

#[allow(dead_code)]
#[path = "../examples/glass_sphere.rs"]
mod glass_sphere;

use raycast::prelude::*;
use std::path::Path;

#[test]
fn the_code_scene_and_its_file_render_the_same_image() {
    let code = glass_sphere::scene().unwrap();
    let file = Scene::load(Path::new("scenes/glass_sphere.toml")).unwrap();
    assert_eq!(code.integrator, Integrator::Path);
    assert_eq!(code.integrator, file.world.integrator);
    assert_eq!(code.area_lights().len(), 1);
    assert_eq!(file.world.area_lights().len(), 1);
    assert_eq!(code.area_lights()[0].radiance, Vec3::splat(12.0));
    assert_eq!(code.materials(), file.world.materials());
    let settings = RenderSettings {
        width: 48,
        height: 36,
        spp: 4,
        ..Default::default()
    };
    let a = render(&code, &settings, &|_, _| {}).unwrap();
    let b = render(&file.world, &settings, &|_, _| {}).unwrap();
    let mut lit = 0;
    for y in 0..36 {
        for x in 0..48 {
            assert_eq!(a.rgb(x, y), b.rgb(x, y), "pixel ({x}, {y})");
            assert_eq!(
                a.aov(x, y).object_id,
                b.aov(x, y).object_id,
                "pixel ({x}, {y})"
            );
            lit += usize::from(a.rgb(x, y).max_element() > 0.0);
        }
    }
    // The ball, the floor and the CSG solid are in view, lit by the lamp and the sky.
    let ids: std::collections::BTreeSet<i32> = (0..36)
        .flat_map(|y| (0..48).map(move |x| (x, y)))
        .map(|(x, y)| a.aov(x, y).object_id)
        .collect();
    assert!(ids.is_superset(&[0, 1, 2].into()), "objects seen: {ids:?}");
    assert!(lit > 48 * 36 / 2);
}
