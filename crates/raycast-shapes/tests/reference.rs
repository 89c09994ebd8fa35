//! The f64 reference of the shapes' tradeoff cases (`benches/support/cases.rs`) checked against
//! the sphere's closed form.

#[path = "../benches/support/cases.rs"]
mod cases;
use cases::*;
use glam::DVec3;
use raycast_core::Intersect;

/// The sampled reference of the non-sphere cases agrees with the sphere's closed form
/// where both apply: every near-sphere ray, to a relative 1e-9 of `t` (f64 roots of the
/// same crossing, one by formula and one by regula falsi to f64 width; the sampling
/// loses rays only within a sample step of tangency, which these 0.9-of-the-radius aims
/// are not).
#[test]
fn sampled_reference_matches_the_sphere_closed_form() {
    let case = cases()
        .into_iter()
        .find(|c| c.name == "sphere/near")
        .expect("sphere/near case");
    // The closed form of the implicit function as written (centre in f64; the shape's
    // own centre is its f32 rounding, 6e-8 away).
    assert!(case.sphere.is_some());
    let (c, r) = (DVec3::new(0.6, -0.48, 0.64) * 5.0, 1.0);
    let bounds = case.shape.bounds();
    let mut both = 0;
    for ray in &case.rays {
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let exact = sphere_root(o, d, c, r);
        let sampled = first_root(case.f, case.keep, ray, &bounds);
        assert_eq!(exact.is_some(), sampled.is_some(), "{ray:?}");
        if let (Some(a), Some(b)) = (exact, sampled) {
            assert!((a - b).abs() <= 1e-9 * a, "closed form {a} but sampled {b}");
            both += 1;
        }
    }
    assert!(both > 1000, "only {both} rays hit");
}
