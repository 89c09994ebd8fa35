//! What every area of the report returns, the timing helper, and the plots.

use plotters::prelude::*;
use raycast::core::Accuracy;
use std::fmt;
use std::path::Path;
use std::time::Instant;

/// How much to measure.
#[derive(Clone, Copy, Debug)]
pub struct Ctx {
    /// The quick mode: smaller inputs, one timing repeat, guarantees checked.
    pub quick: bool,
}

impl Ctx {
    /// Timing repeats (the median and spread are over these).
    pub fn repeats(self) -> usize {
        if self.quick { 1 } else { 5 }
    }

    /// `full` in the full run, `quick` in the quick one.
    pub fn pick<T>(self, full: T, quick: T) -> T {
        if self.quick { quick } else { full }
    }
}

/// A median with the smallest and largest of the repeats.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    pub median: f64,
    pub lo: f64,
    pub hi: f64,
}

impl fmt::Display for Timing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = if self.median >= 100.0 { 0 } else { 1 };
        write!(
            f,
            "{:.p$} ({:.p$}–{:.p$})",
            self.median,
            self.lo,
            self.hi,
            p = p
        )
    }
}

/// Runs `f` `repeats` times and returns its time per unit (`f`'s result: how many units
/// it did), in nanoseconds, with `scale` applied (1e-6 for milliseconds).
/// With more than one repeat, one untimed run first warms the caches and branch
/// predictors (else the first method of a table pays for them).
pub fn time(repeats: usize, scale: f64, mut f: impl FnMut() -> usize) -> Timing {
    if repeats > 1 {
        std::hint::black_box(f());
    }
    let mut v: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let start = Instant::now();
            let n = f().max(1);
            start.elapsed().as_nanos() as f64 * scale / n as f64
        })
        .collect();
    v.sort_by(f64::total_cmp);
    Timing {
        median: v[v.len() / 2],
        lo: v[0],
        hi: v[v.len() - 1],
    }
}

/// Median and maximum of `v` (NaN when empty).
pub fn median_max(mut v: Vec<f64>) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[v.len() - 1])
}

/// A guarantee to hold in the quick run: `count` must be zero.
#[derive(Clone, Debug)]
pub struct Check {
    pub preset: Accuracy,
    pub what: String,
    pub count: usize,
}

/// One method as a point of its area's plot.
#[derive(Clone, Debug)]
pub struct Point {
    pub label: String,
    pub x: f64,
    pub y: f64,
}

/// One area of the report.
pub struct Area {
    /// Short name (the plot file and the command-line filter).
    pub name: &'static str,
    /// Section title.
    pub title: &'static str,
    /// What was measured and how (Markdown paragraph).
    pub about: String,
    /// The Markdown table.
    pub table: String,
    /// The plot's points, its axis names, and the floor that stands for a zero `y`.
    pub points: Vec<Point>,
    pub x_label: &'static str,
    pub y_label: &'static str,
    /// The guarantees the quick run asserts.
    pub checks: Vec<Check>,
}

/// The indices of the points on the Pareto front (no other point is at least as good in
/// both coordinates and better in one), by increasing `x`.
pub fn pareto(points: &[Point]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| {
            !points.iter().enumerate().any(|(j, q)| {
                j != i
                    && q.x <= points[i].x
                    && q.y <= points[i].y
                    && (q.x < points[i].x || q.y < points[i].y)
            })
        })
        .collect();
    idx.sort_by(|&a, &b| points[a].x.total_cmp(&points[b].x));
    idx
}

/// Where a zero error is drawn on a log axis.
pub const ZERO_FLOOR: f64 = 1e-17;

/// Draws `area`'s log–log plot into `path` (PNG): every method a labelled point, the
/// Pareto front a line. Zero errors sit at [`ZERO_FLOOR`].
pub fn plot(area: &Area, path: &Path) -> anyhow::Result<()> {
    let pts: Vec<Point> = area
        .points
        .iter()
        .filter(|p| p.x.is_finite() && p.x > 0.0 && p.y.is_finite())
        .map(|p| Point {
            y: p.y.max(ZERO_FLOOR),
            ..p.clone()
        })
        .collect();
    anyhow::ensure!(!pts.is_empty(), "{}: no points to plot", area.name);
    let (w, h) = (900u32, 600u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let span = |v: &mut dyn Iterator<Item = f64>| {
            let (lo, hi) = v.fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
            (lo / 2.0, hi * 2.0)
        };
        let (x0, x1) = span(&mut pts.iter().map(|p| p.x));
        let (y0, y1) = span(&mut pts.iter().map(|p| p.y));
        let mut chart = ChartBuilder::on(&root)
            .caption(area.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc(area.x_label)
            .y_desc(area.y_label)
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&|x| format!("{x:.1e}"))
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .label_style(("sans-serif", 13))
            .draw()?;
        let front = pareto(&pts);
        chart.draw_series(LineSeries::new(
            front.iter().map(|&i| (pts[i].x, pts[i].y)),
            ShapeStyle::from(&RED).stroke_width(2),
        ))?;
        for (i, p) in pts.iter().enumerate() {
            let on = front.contains(&i);
            let colour = if on { RED } else { BLUE };
            chart.draw_series(std::iter::once(Circle::new((p.x, p.y), 5, colour.filled())))?;
            chart.draw_series(std::iter::once(
                EmptyElement::at((p.x, p.y))
                    + Text::new(
                        p.label.clone(),
                        (7, -6),
                        ("sans-serif", 12).into_font().color(&BLACK),
                    ),
            ))?;
        }
        root.present()?;
    }
    write_png(path, w, h, &buf)
}

/// Writes 8-bit RGB pixels as a PNG.
pub fn write_png(path: &Path, w: u32, h: u32, rgb: &[u8]) -> anyhow::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut enc = png::Encoder::new(file, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(())
}

/// Makes the plots' font known to plotters (the DejaVu Sans under `assets/fonts`).
pub fn register_font() -> anyhow::Result<()> {
    static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| anyhow::anyhow!("the plot font does not parse"))
}
