//! Assembling the pieces of one image rendered apart into the whole image: pixel windows
//! (`--crop` on many machines) and sample splits (`--samples A..B`: every pixel, some of
//! its samples), or windows of sample splits.
//!
//! Every pixel's samples depend only on its own image coordinates, the sample index and
//! the seed (see [`crate::render`]), so windows assembled into the image equal, bit for
//! bit, one render of the whole image, and the merged EXR is the same file.
//!
//! Sample splits are combined by their weights: the merged value of a pixel is
//! `Σ_g n_g·m_g / Σ_g n_g` over the splits `g` (`m_g` the split's mean, `n_g` its sample
//! count, the `samples` channel every split carries), evaluated in f64 and rounded to f32
//! once; the first-hit AOVs (`t`, `normal`, ids) come from the pixel-centre ray, which
//! every split casts, and are the same in all. A single render sums a pixel's samples in
//! f32 in index order and divides once; f32 addition is not associative, and a split's
//! partial sum would need the running sum of the samples before it, so the merge cannot
//! repeat that order and the result is not bit-identical in general. Both are
//! recursive summations of the same `n = spp` non-negative values, so each lies within
//! `(n + 1)·u` of the exact mean (`u = 2⁻²⁴`, Higham, *Accuracy and Stability of
//! Numerical Algorithms*, 2nd ed., §4.2: recursive summation's error is at most
//! `(n − 1)·u·Σ|x|` to first order, plus one rounding for the reciprocal and one for the
//! product), and they differ by at most [`split_bound`]`(n)` times the larger value. A
//! merge of one split covering every sample is the render itself, bit for bit.

use crate::{Aov, Film, ImageError, SampleSplit, Window};
use std::path::PathBuf;

/// Why pieces cannot be assembled into one image.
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
    /// Two windows of the same samples share pixels.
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
    /// Some pixels are in no window of some samples.
    #[error(
        "{missing} pixels of the {}x{} image are in no input{}, the first ({}, {})",
        size.0, size.1, samples.map_or_else(String::new, |s| format!(" of samples {}", s.text())), pixel.0, pixel.1
    )]
    Gap {
        /// The full image size.
        size: (u32, u32),
        /// How many pixels no input holds.
        missing: u64,
        /// The first of them (row-major).
        pixel: (u32, u32),
        /// The sample split whose windows leave the gap.
        samples: Option<SampleSplit>,
    },
    /// The inputs' sample ranges do not fit together.
    #[error("{}: {problem}", path.display())]
    Samples {
        /// The input that does not fit.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
}

fn names(aovs: &[Aov]) -> String {
    let mut all = vec!["R", "G", "B"];
    all.extend(aovs.iter().flat_map(|a| a.channels()));
    format!("[{}]", all.join(", "))
}

/// The bound on `|merged − single| / max(|merged|, |single|)` for a pixel channel of `n`
/// non-negative samples merged from sample splits: `(2n + 4)·2⁻²⁴`.
///
/// Splits are combined as `Σ_g n_g·m_g / Σ_g n_g` (`m_g` a split's mean, `n_g` its count)
/// in f64, rounded to f32 once. A single render sums a pixel's samples in f32 in index
/// order and divides once; f32 addition is not associative, and continuing that sum
/// across a split would need the running sum of the samples before it, so a merge cannot
/// repeat the order. Both are recursive summations of the same `n` non-negative values,
/// each within `(n + 1)·u` of the exact mean (`u = 2⁻²⁴`; Higham, *Accuracy and Stability
/// of Numerical Algorithms*, 2nd ed., §4.2: `(n − 1)·u·Σ|x|` to first order for the sum,
/// one rounding for the reciprocal, one for the product), so they differ by at most the
/// sum of the two, `(2n + 2)·u`, plus the merge's own f64 work and final rounding, below
/// `2u`.
#[must_use]
pub fn split_bound(n: u32) -> f64 {
    (2.0 * f64::from(n) + 4.0) * f64::from(f32::EPSILON) / 2.0
}

/// What one input holds.
#[derive(Clone, Debug)]
struct Part {
    path: PathBuf,
    full: (u32, u32),
    window: Window,
    aovs: Vec<Aov>,
    split: Option<SampleSplit>,
}

/// How the inputs fit together: groups of windows of the same samples, in sample order.
struct Plan {
    full: (u32, u32),
    aovs: Vec<Aov>,
    /// Input indices of each group.
    groups: Vec<Vec<usize>>,
    /// The samples of the result (`None`: every sample); only an EXR can carry them.
    #[cfg_attr(not(feature = "exr"), allow(dead_code))]
    split: Option<SampleSplit>,
}

/// Checks that `parts` fit together: the same image size and channels everywhere; the
/// sample ranges (all absent, or all splits of the same `spp`) following on without gap
/// or overlap; and the windows of each range tiling the image, no pixel twice, none
/// missing.
fn plan(parts: &[Part]) -> Result<Plan, MergeError> {
    let Some(p0) = parts.first() else {
        return Err(MergeError::NoInputs);
    };
    for p in parts {
        if p.full != p0.full {
            return Err(MergeError::SizeMismatch {
                path: p.path.clone(),
                size: p.full,
                first: p0.path.clone(),
                first_size: p0.full,
            });
        }
        if p.aovs != p0.aovs {
            return Err(MergeError::ChannelMismatch {
                path: p.path.clone(),
                found: p.aovs.clone(),
                first: p0.path.clone(),
                expected: p0.aovs.clone(),
            });
        }
        let same_spp = match (p.split, p0.split) {
            (None, None) => true,
            (Some(a), Some(b)) => a.spp == b.spp,
            _ => false,
        };
        if !same_spp {
            let what = |s: Option<SampleSplit>| {
                s.map_or("every sample".to_owned(), |s| {
                    format!("samples {}", s.text())
                })
            };
            return Err(MergeError::Samples {
                path: p.path.clone(),
                problem: format!(
                    "holds {}, but {} holds {}",
                    what(p.split),
                    p0.path.display(),
                    what(p0.split)
                ),
            });
        }
    }
    // Group by sample range, in sample order.
    let mut keys: Vec<Option<SampleSplit>> = parts.iter().map(|p| p.split).collect();
    keys.sort();
    keys.dedup();
    let groups: Vec<Vec<usize>> = keys
        .iter()
        .map(|k| (0..parts.len()).filter(|&i| parts[i].split == *k).collect())
        .collect();
    for pair in keys.windows(2) {
        if let [Some(a), Some(b)] = pair
            && a.end != b.start
        {
            let at = groups[keys.iter().position(|k| *k == Some(*b)).unwrap_or(0)][0];
            return Err(MergeError::Samples {
                path: parts[at].path.clone(),
                problem: format!(
                    "samples {} do not follow on from samples {} (every range must start where the one before ends)",
                    b.text(),
                    a.text()
                ),
            });
        }
    }
    for (key, group) in keys.iter().zip(&groups) {
        tiles_image(parts, group, *key)?;
    }
    let split = match (
        keys.first().copied().flatten(),
        keys.last().copied().flatten(),
    ) {
        (Some(a), Some(b)) => Some(SampleSplit {
            start: a.start,
            end: b.end,
            spp: a.spp,
        })
        .filter(|s| !s.is_whole()),
        _ => None,
    };
    Ok(Plan {
        full: p0.full,
        aovs: p0.aovs.clone(),
        groups,
        split,
    })
}

/// Whether the windows of `group` cover the image exactly once.
fn tiles_image(
    parts: &[Part],
    group: &[usize],
    samples: Option<SampleSplit>,
) -> Result<(), MergeError> {
    let (w, h) = parts[group[0]].full;
    // The first shared pixel, row-major, over every pair.
    let mut overlap: Option<((u32, u32), usize, usize)> = None;
    for (n, &a) in group.iter().enumerate() {
        for &b in &group[n + 1..] {
            let (p, q) = (parts[a].window, parts[b].window);
            let (x0, y0) = (p.x0.max(q.x0), p.y0.max(q.y0));
            if x0 < p.x1.min(q.x1)
                && y0 < p.y1.min(q.y1)
                && overlap.is_none_or(|o| (y0, x0) < (o.0.1, o.0.0))
            {
                overlap = Some(((x0, y0), a, b));
            }
        }
    }
    if let Some((pixel, a, b)) = overlap {
        return Err(MergeError::Overlap {
            a: parts[a].path.clone(),
            a_window: parts[a].window,
            b: parts[b].path.clone(),
            b_window: parts[b].window,
            pixel,
        });
    }
    let area = |win: &Window| u64::from(win.width()) * u64::from(win.height());
    let covered: u64 = group.iter().map(|&i| area(&parts[i].window)).sum();
    let missing = u64::from(w) * u64::from(h) - covered;
    if missing == 0 {
        return Ok(());
    }
    // The windows do not overlap: find the first row with a hole, and the hole in it.
    for y in 0..h {
        let mut spans: Vec<(u32, u32)> = group
            .iter()
            .map(|&i| parts[i].window)
            .filter(|win| win.y0 <= y && y < win.y1)
            .map(|win| (win.x0, win.x1))
            .collect();
        spans.sort_unstable();
        let mut x = 0;
        for (x0, x1) in spans {
            if x0 > x {
                break;
            }
            x = x1;
        }
        if x < w {
            return Err(MergeError::Gap {
                size: (w, h),
                missing,
                pixel: (x, y),
                samples,
            });
        }
    }
    Ok(())
}

/// Produces the merged rows in order from the inputs' rows: `row(i)` is the next row of
/// input `i` (each input's rows are asked for in order, from its window's first row to its
/// last), and `sink` gets each merged row.
fn assemble(
    plan: &Plan,
    parts: &[Part],
    row: &mut dyn FnMut(usize) -> Result<Film, MergeError>,
    sink: &mut crate::StripSink<'_>,
) -> Result<(), MergeError> {
    let (w, h) = plan.full;
    for y in 0..h {
        let line = Window {
            x0: 0,
            y0: y,
            x1: w,
            y1: y + 1,
        };
        let mut rows = Vec::with_capacity(plan.groups.len());
        for group in &plan.groups {
            let mut film = Film::windowed(w, h, line);
            for &i in group {
                let win = parts[i].window;
                if win.y0 <= y && y < win.y1 {
                    film.paste(&row(i)?);
                }
            }
            rows.push(film);
        }
        let merged = if rows.len() == 1 {
            rows.pop().unwrap_or_else(|| Film::windowed(w, h, line))
        } else {
            weigh(&rows, line)
        };
        sink(&merged).map_err(MergeError::Write)?;
    }
    Ok(())
}

/// The weighted mean of sample splits of one row (module docs).
fn weigh(rows: &[Film], line: Window) -> Film {
    let (w, h) = rows[0].full_size();
    let mut out = Film::windowed(w, h, line);
    for k in 0..line.width() as usize {
        let n: u64 = rows.iter().map(|r| u64::from(r.samples[k])).sum();
        let mean = |f: &dyn Fn(&Film) -> glam::Vec3| {
            if n == 0 {
                return glam::Vec3::ZERO;
            }
            let s = rows.iter().fold(glam::DVec3::ZERO, |s, r| {
                s + f(r).as_dvec3() * r.samples[k] as f64
            });
            (s / n as f64).as_vec3()
        };
        out.rgb[k] = mean(&|r| r.rgb[k]);
        out.aov[k] = crate::AovSample {
            albedo: mean(&|r| r.aov[k].albedo),
            ..rows[0].aov[k]
        };
        out.samples[k] = u32::try_from(n).unwrap_or(u32::MAX);
    }
    out
}

/// Assembles `parts` (each a film with the path it came from, used in errors) into the
/// whole image. The windows must tile the image exactly: same full size and AOVs
/// everywhere, no pixel twice, none missing.
pub fn merge_films(parts: &[(PathBuf, Film, Vec<Aov>)]) -> Result<(Film, Vec<Aov>), MergeError> {
    let info: Vec<Part> = parts
        .iter()
        .map(|(path, film, aovs)| Part {
            path: path.clone(),
            full: film.full_size(),
            window: film.window(),
            aovs: aovs.clone(),
            split: None,
        })
        .collect();
    let plan = plan(&info)?;
    let mut next: Vec<u32> = parts.iter().map(|p| p.1.window().y0).collect();
    let mut out = Film::new(plan.full.0, plan.full.1);
    assemble(
        &plan,
        &info,
        &mut |i| {
            let y = next[i];
            next[i] += 1;
            Ok(parts[i].1.rows(y, y + 1))
        },
        &mut |strip: &Film| {
            out.paste(strip);
            Ok(())
        },
    )?;
    Ok((out, plan.aovs))
}

/// What [`merge_exr`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Merged {
    /// Width and height of the image.
    pub size: (u32, u32),
    /// How many inputs went into it.
    pub inputs: usize,
    /// How many sample ranges they held (1 for windows of one render).
    pub sample_ranges: usize,
    /// The samples the result holds, when it is itself a split (`None`: every sample).
    pub split: Option<SampleSplit>,
}

/// Reads the EXR pieces `inputs` (windows written by `raycast render --crop`, sample
/// splits written by `--samples`, or windows of splits), assembles them (module docs) and
/// writes the whole image to `output`, atomically, with the same channels. Inputs are
/// read a scan line at a time and each is open only while its rows are being merged, so
/// the merge holds a few rows, never an image.
#[cfg(feature = "exr")]
pub fn merge_exr(inputs: &[PathBuf], output: &std::path::Path) -> Result<Merged, MergeError> {
    let mut parts = Vec::with_capacity(inputs.len());
    for path in inputs {
        let rows = crate::ExrRows::open(path).map_err(MergeError::Read)?;
        let info = rows.info();
        parts.push(Part {
            path: path.clone(),
            full: info.full,
            window: info.window,
            aovs: info.aovs.clone(),
            split: info.split,
        });
    }
    let plan = plan(&parts)?;
    let spec = crate::ImageSpec {
        full: plan.full,
        window: Window::full(plan.full.0, plan.full.1),
        aovs: plan.aovs.clone(),
        tone: crate::ToneMap::default(),
        split: plan.split,
    };
    let mut open: Vec<Option<crate::ExrRows>> = parts.iter().map(|_| None).collect();
    crate::write_image(output, &spec, |sink| {
        assemble(
            &plan,
            &parts,
            &mut |i| {
                let reader = match &mut open[i] {
                    Some(r) => r,
                    slot => {
                        slot.insert(crate::ExrRows::open(&parts[i].path).map_err(MergeError::Read)?)
                    }
                };
                let row = reader.next_row().unwrap_or_else(|| {
                    Err(ImageError::NotRaycast {
                        path: parts[i].path.clone(),
                        problem: "ends before the last row of its data window".to_owned(),
                    })
                });
                if row
                    .as_ref()
                    .is_ok_and(|r| r.window().y1 == parts[i].window.y1)
                {
                    open[i] = None;
                }
                row.map_err(MergeError::Read)
            },
            sink,
        )
    })?;
    Ok(Merged {
        size: plan.full,
        inputs: inputs.len(),
        sample_ranges: plan.groups.len(),
        split: plan.split,
    })
}

impl From<ImageError> for MergeError {
    fn from(e: ImageError) -> Self {
        Self::Write(e)
    }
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
