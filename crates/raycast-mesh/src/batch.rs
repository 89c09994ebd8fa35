//! Tracing many rays at once: a slice of rays into a slice of hits, on rayon's threads
//! with the `parallel` feature (in chunks, so small batches stay on one thread).

use raycast_core::{Hit, Intersect, Interval, Ray};

/// Why a batch cannot be traced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BatchError {
    /// The output slice is not as long as the ray slice.
    #[error("{rays} rays but {hits} output slots")]
    LengthMismatch {
        /// Rays given.
        rays: usize,
        /// Output slots given.
        hits: usize,
    },
}

/// Rays per task: below this a batch is traced on the calling thread.
#[cfg(feature = "parallel")]
const CHUNK: usize = 1024;

/// `hits[i] = shape.intersect(&rays[i], range)` for every `i` (closest hits), on rayon's
/// threads with the `parallel` feature. Works for any [`Intersect`] shape: a mesh, an
/// [`InstanceSet`](crate::InstanceSet), an analytic shape.
///
/// ```
/// use raycast_core::{Hit, Intersect, Interval, Pinhole, glam::Vec3A};
/// use raycast_mesh::{Mesh, MeshData, MeshOptions, trace_batch};
///
/// let quad = MeshData {
///     positions: vec![Vec3A::new(-1.0, -1.0, 0.0), Vec3A::new(1.0, -1.0, 0.0), Vec3A::new(1.0, 1.0, 0.0), Vec3A::new(-1.0, 1.0, 0.0)],
///     indices: vec![[0, 1, 2], [0, 2, 3]],
///     ..Default::default()
/// };
/// let mesh = Mesh::new(quad, MeshOptions::default())?;
/// let cam = Pinhole::look_at(Vec3A::new(0.0, 0.0, -3.0), Vec3A::ZERO, Vec3A::Y, 30.0, 16, 16)?;
/// let rays: Vec<_> = cam.rays().collect();
/// let mut hits = vec![None::<Hit>; rays.len()];
/// trace_batch(&mesh, &rays, Interval::POSITIVE, &mut hits)?;
/// assert!(hits.iter().all(|h| h.is_some())); // the quad fills the view
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn trace_batch<S: Intersect + Sync + ?Sized>(
    shape: &S,
    rays: &[Ray],
    range: Interval,
    hits: &mut [Option<Hit>],
) -> Result<(), BatchError> {
    if rays.len() != hits.len() {
        return Err(BatchError::LengthMismatch {
            rays: rays.len(),
            hits: hits.len(),
        });
    }
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        hits.par_chunks_mut(CHUNK)
            .zip(rays.par_chunks(CHUNK))
            .for_each(|(h, r)| trace_chunk(shape, r, range, h));
    }
    #[cfg(not(feature = "parallel"))]
    trace_chunk(shape, rays, range, hits);
    Ok(())
}

fn trace_chunk<S: Intersect + ?Sized>(
    shape: &S,
    rays: &[Ray],
    range: Interval,
    hits: &mut [Option<Hit>],
) {
    for (h, r) in hits.iter_mut().zip(rays) {
        *h = shape.intersect(r, range);
    }
}
