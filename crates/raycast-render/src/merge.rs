//! Assembling the pixel windows of one image, rendered apart (`--crop` on many machines),
//! into the whole image. Every pixel's samples depend only on its own image coordinates
//! (see [`crate::render`]), so the assembled film equals, bit for bit, the film of one
//! render of the whole image.

use crate::{Aov, Film, ImageError, Window};
use std::path::PathBuf;

/// Why windows cannot be assembled into one image.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// Nothing to merge.
    #[error("no images to merge")]
    NoInputs,
    /// An input could not be read.
    #[error(transparent)]
    Read(ImageError),
    /// The assembled image could not be written.
    #[error(transparent)]
    Write(ImageError),
    /// Two inputs belong to images of different sizes.
    #[error(
        "{}: part of a {}x{} image, but {} is part of a {}x{} image",
        path.display(), size.0, size.1, first.display(), first_size.0, first_size.1
    )]
    SizeMismatch {
        /// The input that disagrees.
        path: PathBuf,
        /// Its full image size.
        size: (u32, u32),
        /// The first input.
        first: PathBuf,
        /// The first input's full image size.
        first_size: (u32, u32),
    },
    /// Two inputs hold different channels.
    #[error(
        "{}: channels {} differ from {}'s {}",
        path.display(), names(found), first.display(), names(expected)
    )]
    ChannelMismatch {
        /// The input that disagrees.
        path: PathBuf,
        /// Its AOVs.
        found: Vec<Aov>,
        /// The first input.
        first: PathBuf,
        /// The first input's AOVs.
        expected: Vec<Aov>,
    },
    /// Two windows share pixels.
    #[error(
        "{} (window {a_window}) and {} (window {b_window}) both hold pixel ({}, {})",
        a.display(), b.display(), pixel.0, pixel.1
    )]
    Overlap {
        /// One input.
        a: PathBuf,
        /// Its window.
        a_window: Window,
        /// The other input.
        b: PathBuf,
        /// Its window.
        b_window: Window,
        /// The first shared pixel (row-major).
        pixel: (u32, u32),
    },
    /// Some pixels are in no window.
    #[error(
        "{missing} pixels of the {}x{} image are in no input, the first ({}, {})",
        size.0, size.1, pixel.0, pixel.1
    )]
    Gap {
        /// The full image size.
        size: (u32, u32),
        /// How many pixels no input holds.
        missing: u64,
        /// The first of them (row-major).
        pixel: (u32, u32),
    },
}

fn names(aovs: &[Aov]) -> String {
    let mut all = vec!["R", "G", "B"];
    all.extend(aovs.iter().flat_map(|a| a.channels()));
    format!("[{}]", all.join(", "))
}

/// Assembles `parts` (each a film with the path it came from, used in errors) into the
/// whole image. The windows must tile the image exactly: same full size and AOVs
/// everywhere, no pixel twice, none missing.
pub fn merge_films(parts: &[(PathBuf, Film, Vec<Aov>)]) -> Result<(Film, Vec<Aov>), MergeError> {
    let Some((first, f0, aovs0)) = parts.first() else {
        return Err(MergeError::NoInputs);
    };
    let (w, h) = f0.full_size();
    for (path, film, aovs) in parts {
        if film.full_size() != (w, h) {
            return Err(MergeError::SizeMismatch {
                path: path.clone(),
                size: film.full_size(),
                first: first.clone(),
                first_size: (w, h),
            });
        }
        if aovs != aovs0 {
            return Err(MergeError::ChannelMismatch {
                path: path.clone(),
                found: aovs.clone(),
                first: first.clone(),
                expected: aovs0.clone(),
            });
        }
    }
    // Which input holds each pixel.
    let mut owner = vec![usize::MAX; w as usize * h as usize];
    let mut out = Film::new(w, h);
    for (k, (path, film, _)) in parts.iter().enumerate() {
        let win = film.window();
        for j in win.y0..win.y1 {
            for i in win.x0..win.x1 {
                let slot = &mut owner[j as usize * w as usize + i as usize];
                if *slot != usize::MAX {
                    let (other, of, _) = &parts[*slot];
                    return Err(MergeError::Overlap {
                        a: other.clone(),
                        a_window: of.window(),
                        b: path.clone(),
                        b_window: win,
                        pixel: (i, j),
                    });
                }
                *slot = k;
                out.set(i, j, film.rgb(i, j), film.aov(i, j), film.samples(i, j));
            }
        }
    }
    let missing = owner.iter().filter(|&&o| o == usize::MAX).count() as u64;
    if let Some(first_gap) = owner.iter().position(|&o| o == usize::MAX) {
        return Err(MergeError::Gap {
            size: (w, h),
            missing,
            pixel: (
                (first_gap % w as usize) as u32,
                (first_gap / w as usize) as u32,
            ),
        });
    }
    Ok((out, aovs0.clone()))
}

/// Reads the EXR windows `inputs` (written by `raycast render --crop`), assembles them with
/// [`merge_films`] and writes the whole image to `output` (atomically, with the same
/// channels). Returns the assembled film.
#[cfg(feature = "exr")]
pub fn merge_exr(inputs: &[PathBuf], output: &std::path::Path) -> Result<Film, MergeError> {
    let mut parts = Vec::with_capacity(inputs.len());
    for p in inputs {
        let (film, aovs) = Film::read_exr(p).map_err(MergeError::Read)?;
        parts.push((p.clone(), film, aovs));
    }
    let (film, aovs) = merge_films(&parts)?;
    film.write_exr(output, &aovs).map_err(MergeError::Write)?;
    Ok(film)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AovSample;
    use glam::Vec3;

    /// A film over `win` of a 6×4 image whose pixel values encode their coordinates.
    fn part(win: Window) -> Film {
        let mut f = Film::windowed(6, 4, win);
        for j in win.y0..win.y1 {
            for i in win.x0..win.x1 {
                let aov = AovSample {
                    object_id: (j * 6 + i) as i32,
                    ..AovSample::MISS
                };
                f.set(i, j, Vec3::new(i as f32, j as f32, 0.5), aov, i + j);
            }
        }
        f
    }

    fn win(x0: u32, y0: u32, x1: u32, y1: u32) -> Window {
        Window { x0, y0, x1, y1 }
    }

    fn named(films: &[Window], aovs: &[Aov]) -> Vec<(PathBuf, Film, Vec<Aov>)> {
        films
            .iter()
            .enumerate()
            .map(|(k, w)| (PathBuf::from(format!("p{k}.exr")), part(*w), aovs.to_vec()))
            .collect()
    }

    #[test]
    fn windows_assemble_into_the_whole_image() {
        let whole = part(Window::full(6, 4));
        let parts = named(
            &[win(0, 0, 4, 1), win(4, 0, 6, 4), win(0, 1, 4, 4)],
            &[Aov::ObjectId],
        );
        let (film, aovs) = merge_films(&parts).unwrap();
        assert_eq!(aovs, [Aov::ObjectId]);
        assert!(film == whole);
    }

    #[test]
    fn overlaps_gaps_and_mismatches_are_errors() {
        assert!(matches!(merge_films(&[]), Err(MergeError::NoInputs)));
        let e = merge_films(&named(&[win(0, 0, 4, 4), win(3, 0, 6, 4)], &[])).unwrap_err();
        assert!(
            matches!(e, MergeError::Overlap { pixel: (3, 0), .. }),
            "{e}"
        );
        assert!(e.to_string().contains("p0.exr") && e.to_string().contains("p1.exr"));
        let e = merge_films(&named(&[win(0, 0, 3, 4), win(4, 0, 6, 4)], &[])).unwrap_err();
        assert!(
            matches!(
                e,
                MergeError::Gap {
                    missing: 4,
                    pixel: (3, 0),
                    ..
                }
            ),
            "{e}"
        );
        let mut parts = named(&[win(0, 0, 3, 4), win(3, 0, 6, 4)], &[Aov::T]);
        parts[1].2 = vec![Aov::T, Aov::Samples];
        let e = merge_films(&parts).unwrap_err();
        assert!(matches!(e, MergeError::ChannelMismatch { .. }), "{e}");
        assert!(e.to_string().contains("samples"), "{e}");
        let mut parts = named(&[win(0, 0, 3, 4), win(3, 0, 6, 4)], &[]);
        parts[1].1 = Film::windowed(7, 4, win(3, 0, 7, 4));
        let e = merge_films(&parts).unwrap_err();
        assert!(
            matches!(e, MergeError::SizeMismatch { size: (7, 4), .. }),
            "{e}"
        );
    }

    #[cfg(feature = "exr")]
    #[test]
    fn exr_windows_round_trip_and_merge_to_the_same_bytes() {
        let dir = std::env::temp_dir().join(format!("raycast-merge-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let aovs = [Aov::ObjectId, Aov::Samples];
        let whole = dir.join("whole.exr");
        part(Window::full(6, 4)).write_exr(&whole, &aovs).unwrap();
        let mut inputs = Vec::new();
        for (k, w) in [win(0, 0, 6, 2), win(0, 2, 5, 4), win(5, 2, 6, 4)]
            .into_iter()
            .enumerate()
        {
            let p = dir.join(format!("part{k}.exr"));
            part(w).write_exr(&p, &aovs).unwrap();
            let (back, back_aovs) = Film::read_exr(&p).unwrap();
            assert_eq!(back.window(), w);
            assert_eq!(back.full_size(), (6, 4));
            assert_eq!(back_aovs, aovs);
            assert!(back == part(w));
            inputs.push(p);
        }
        let merged = dir.join("merged.exr");
        merge_exr(&inputs, &merged).unwrap();
        assert_eq!(
            std::fs::read(&merged).unwrap(),
            std::fs::read(&whole).unwrap()
        );
        std::fs::remove_dir_all(dir).ok();
    }
}
