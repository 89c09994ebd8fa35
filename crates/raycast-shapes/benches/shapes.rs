//! Criterion groups `shapes/{shape}/{accuracy}`: closest hit plus surface record over the
//! fixed "near" ray set of each shape in `support/cases.rs` (the far, small and grazing sets are in
//! the tradeoff report, `cargo xtask tradeoff shapes`).

use criterion::{Criterion, criterion_group, criterion_main};
use raycast_core::{Accuracy, Intersect, Interval};
use std::hint::black_box;

#[path = "support/cases.rs"]
mod cases;

fn shapes(c: &mut Criterion) {
    for case in cases::cases() {
        let Some(shape_name) = case.name.strip_suffix("/near") else {
            continue;
        };
        let mut group = c.benchmark_group(format!("shapes/{shape_name}"));
        for accuracy in Accuracy::ALL {
            let shape = case.shape.clone().with_accuracy(accuracy);
            let rays = &case.rays[..case.rays.len().min(256)];
            group.bench_function(accuracy.name(), |b| {
                b.iter(|| {
                    for r in rays {
                        if let Some(h) = shape.intersect(black_box(r), Interval::POSITIVE) {
                            black_box(shape.surface(r, &h));
                        }
                    }
                });
            });
        }
        group.finish();
    }
}

criterion_group!(benches, shapes);
criterion_main!(benches);
