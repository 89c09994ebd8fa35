//! The render loop's guarantees: the same bits for every thread count, tile size, crop
//! window and pass schedule; time limits; ray counts.

use crate::tests::{scene, settings};
use crate::*;
use std::path::PathBuf;
use std::time::Duration;

fn gaussian(spp: u32, threads: Option<usize>, tile: u32) -> RenderSettings {
    RenderSettings {
        filter: Filter::Gaussian,
        seed: 7,
        ..settings(spp, threads, tile)
    }
}

#[test]
fn every_thread_count_tile_size_and_filter_gives_the_same_bits() {
    let w = scene(Integrator::Phong);
    for filter in Filter::ALL {
        let s = |threads, tile| RenderSettings {
            filter,
            ..gaussian(6, threads, tile)
        };
        let base = render(&w, &s(Some(1), 16), &|_, _| {}).unwrap();
        for (threads, tile) in [(Some(2), 16), (Some(3), 5), (None, 1), (Some(2), 64)] {
            let f = render(&w, &s(threads, tile), &|_, _| {}).unwrap();
            assert!(
                f == base,
                "{filter:?}: threads {threads:?} tile {tile} differ"
            );
        }
        assert!(base.sample_counts().iter().all(|&n| n == 6));
    }
    // The filters and the seed do change the image.
    let b = render(&w, &gaussian(6, None, 16), &|_, _| {}).unwrap();
    let boxed = RenderSettings {
        filter: Filter::Box,
        ..gaussian(6, None, 16)
    };
    assert!(render(&w, &boxed, &|_, _| {}).unwrap().pixels() != b.pixels());
    let reseeded = RenderSettings {
        seed: 8,
        ..gaussian(6, None, 16)
    };
    assert!(render(&w, &reseeded, &|_, _| {}).unwrap().pixels() != b.pixels());
}

#[test]
fn renders_without_aovs_have_the_same_colour_and_no_records() {
    for integrator in [Integrator::Phong, Integrator::Path] {
        let w = scene(integrator);
        let with = render(&w, &gaussian(4, None, 8), &|_, _| {}).unwrap();
        let s = RenderSettings {
            aovs: false,
            ..gaussian(4, None, 8)
        };
        let without = render(&w, &s, &|_, _| {}).unwrap();
        assert!(with.pixels() == without.pixels(), "{integrator:?}");
        assert!(with.aov_samples().iter().any(|a| a.object_id >= 0));
        assert!(without.aov_samples().iter().all(|a| *a == AovSample::MISS));
    }
}

#[test]
fn crop_windows_merge_into_the_full_image_bit_for_bit() {
    let w = scene(Integrator::Phong);
    let s = gaussian(5, None, 8);
    let full = render(&w, &s, &|_, _| {}).unwrap();
    let (width, height) = (s.width, s.height);
    // Four uneven windows that tile the 37×23 image, rendered with other tile sizes.
    let windows = [
        Window {
            x0: 0,
            y0: 0,
            x1: 20,
            y1: 9,
        },
        Window {
            x0: 20,
            y0: 0,
            x1: width,
            y1: 9,
        },
        Window {
            x0: 0,
            y0: 9,
            x1: 3,
            y1: height,
        },
        Window {
            x0: 3,
            y0: 9,
            x1: width,
            y1: height,
        },
    ];
    let mut parts = Vec::new();
    for (k, win) in windows.into_iter().enumerate() {
        let cs = RenderSettings {
            crop: Some(win),
            tile: 3 + k as u32,
            threads: Some(1 + k % 2),
            ..s
        };
        let f = render(&w, &cs, &|_, _| {}).unwrap();
        assert_eq!((f.window(), f.full_size()), (win, (width, height)));
        for j in win.y0..win.y1 {
            for i in win.x0..win.x1 {
                assert_eq!(f.rgb(i, j).to_array(), full.rgb(i, j).to_array());
            }
        }
        parts.push((PathBuf::from(format!("w{k}")), f, vec![Aov::Albedo]));
    }
    let (merged, _) = merge_films(&parts).unwrap();
    assert!(merged == full);
    for bad in [
        Window {
            x0: 0,
            y0: 0,
            x1: width + 1,
            y1: 4,
        },
        Window {
            x0: 5,
            y0: 0,
            x1: 5,
            y1: 4,
        },
    ] {
        let cs = RenderSettings {
            crop: Some(bad),
            ..s
        };
        assert!(matches!(
            render(&w, &cs, &|_, _| {}),
            Err(RenderError::Crop { .. })
        ));
    }
}

#[test]
fn a_time_limit_that_is_not_reached_changes_no_bit() {
    let w = scene(Integrator::Phong);
    let s = gaussian(11, Some(2), 8);
    let plain = render_with(&w, &s, &|_| {}).unwrap();
    let limited = RenderSettings {
        time_limit: Some(Duration::from_secs(600)),
        ..s
    };
    let progressive = render_with(&w, &limited, &|_| {}).unwrap();
    assert!(plain.complete && progressive.complete);
    assert!(progressive.film == plain.film);
    assert_eq!(progressive.rays, plain.rays);
}

#[test]
fn a_spent_time_limit_writes_what_it_has() {
    let w = scene(Integrator::Phong);
    let s = RenderSettings {
        time_limit: Some(Duration::ZERO),
        ..gaussian(8, None, 8)
    };
    let r = render_with(&w, &s, &|_| {}).unwrap();
    assert!(!r.complete);
    assert_eq!(r.samples, 0);
    assert!(r.film.sample_counts().iter().all(|&n| n == 0));
    assert!(r.film.pixels().iter().all(|&c| c == glam::Vec3::ZERO));
    // A budget that runs out part way: every pixel holds whole passes, no more than spp,
    // and the counts add up to the samples reported.
    let big = RenderSettings {
        width: 300,
        height: 200,
        time_limit: Some(Duration::from_millis(30)),
        ..gaussian(64, Some(2), 8)
    };
    let r = render_with(&w, &big, &|_| {}).unwrap();
    let passes = [0, 1, 2, 4, 8, 16, 32, 48, 64];
    assert!(
        r.film.sample_counts().iter().all(|n| passes.contains(n)),
        "a pixel stopped inside a pass"
    );
    let sum: u64 = r.film.sample_counts().iter().map(|&n| u64::from(n)).sum();
    assert_eq!(sum, r.samples);
    assert_eq!(r.complete, r.samples == 300 * 200 * 64);
}

#[test]
fn rays_are_counted_by_kind_and_progress_reaches_the_total() {
    let w = scene(Integrator::Cast);
    let s = settings(4, Some(2), 8);
    let last = std::sync::Mutex::new(None::<Progress>);
    let r = render_with(&w, &s, &|p| {
        let mut l = last.lock().unwrap();
        if l.is_none_or(|q| q.samples_done < p.samples_done) {
            *l = Some(*p);
        }
    })
    .unwrap();
    let pixels = 37 * 23;
    // One primary ray per sample, plus the centre ray the AOVs come from.
    assert_eq!(r.samples, pixels * 4);
    assert_eq!(r.rays.primary, pixels * 5);
    assert_eq!((r.rays.shadow, r.rays.secondary), (0, 0));
    let last = last.into_inner().unwrap().unwrap();
    assert_eq!(
        (last.samples_done, last.samples_total),
        (pixels * 4, pixels * 4)
    );
    assert_eq!(last.rays, r.rays);
    // Phong casts a shadow ray per light where the light faces the surface.
    let p = render_with(&scene(Integrator::Phong), &s, &|_| {}).unwrap();
    assert!(
        p.rays.shadow > 0 && p.rays.shadow <= 3 * pixels * 4,
        "{:?}",
        p.rays
    );
}

/// The tile loop compiled for AVX2 and FMA (taken where the CPU has them) gives the
/// portable loop's image bit for bit, for every integrator and the path tracer's materials
/// (lambert, Phong, emitters, absorbing glass) and lights. On a CPU without them both runs
/// take the portable loop and the test compares it with itself.
#[test]
fn avx2_and_portable_tile_loops_give_the_same_bits() {
    use raycast_core::simd::Avx2Fma;
    let worlds = [
        ("phong", scene(Integrator::Phong)),
        ("whitted", scene(Integrator::Whitted)),
        ("path", scene(Integrator::Path)),
        (
            "area light",
            crate::light_tests::lit_floor(PathMode::Mis, 5, true),
        ),
        ("glass", crate::transport_tests::glass_furnace(1.5, 0.8, 1)),
    ];
    let s = RenderSettings {
        filter: Filter::Gaussian,
        ..settings(3, Some(1), 8)
    };
    let bits = |f: &Film| {
        f.pixels()
            .iter()
            .flat_map(|p| p.to_array().map(f32::to_bits))
            .collect::<Vec<u32>>()
    };
    let render_simd = |w: &World, simd: Option<Avx2Fma>| {
        let mut film = Film::windowed(s.width, s.height, s.window());
        crate::render::render_to_with(simd, w, &s, &|_| {}, &mut |strip: &Film| {
            film.paste(strip);
            Ok(())
        })
        .unwrap();
        film
    };
    for (name, w) in &worlds {
        let fast = render_simd(w, Avx2Fma::detect());
        let portable = render_simd(w, None);
        assert!(
            fast.pixels().iter().any(|p| p.max_element() > 0.0),
            "{name} is black"
        );
        assert!(
            bits(&fast) == bits(&portable),
            "{name}: the two loops differ"
        );
        assert!(
            fast.aov_samples() == portable.aov_samples(),
            "{name}: AOVs differ"
        );
    }
}
