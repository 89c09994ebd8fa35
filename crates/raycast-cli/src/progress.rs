//! What `raycast render` shows while and after it works: the progress bar (camera samples
//! done, rays per second, time left), the `--stats` report and the `--crop`,
//! `--samples` and `--time-limit` argument parsers.

use raycast::render::{Progress, RayStats, Window};
use std::time::Duration;

/// `x0,y0,x1,y1` (x1 and y1 exclusive) as a window.
pub fn parse_crop(text: &str) -> Result<Window, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let nums: Result<Vec<u32>, _> = parts.iter().map(|p| p.parse::<u32>()).collect();
    match nums.as_deref() {
        Ok(&[x0, y0, x1, y1]) if x1 > x0 && y1 > y0 => Ok(Window { x0, y0, x1, y1 }),
        Ok(&[_, _, _, _]) => Err(format!(
            "crop `{text}` is empty: x1 must exceed x0 and y1 must exceed y0"
        )),
        _ => Err(format!(
            "crop `{text}` is not x0,y0,x1,y1 (four pixel coordinates, x1 and y1 exclusive)"
        )),
    }
}

/// `A..B` (A included, B not, A < B) as a sample range.
pub fn parse_samples(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("samples `{text}` is not A..B (sample indices, A included, B not, A < B)");
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    match (a.trim().parse::<u32>(), b.trim().parse::<u32>()) {
        (Ok(a), Ok(b)) if a < b => Ok((a, b)),
        _ => Err(bad()),
    }
}

/// Frames `A..B` (A included, B not, as Rust ranges) or one frame `N` (`N..N+1`).
pub fn parse_frames(text: &str) -> Result<(u64, u64), String> {
    let bad = || format!("frames `{text}` is not A..B (A included, B not, A < B) or one frame N");
    match text.split_once("..") {
        Some((a, b)) => match (a.trim().parse::<u64>(), b.trim().parse::<u64>()) {
            (Ok(a), Ok(b)) if a < b => Ok((a, b)),
            _ => Err(bad()),
        },
        None => match text.trim().parse::<u64>() {
            Ok(n) if n < u64::MAX => Ok((n, n + 1)),
            _ => Err(bad()),
        },
    }
}

/// A positive number of seconds.
pub fn parse_seconds(text: &str) -> Result<Duration, String> {
    match text.trim().parse::<f64>() {
        Ok(s) if s > 0.0 && s.is_finite() && s < 1e9 => Ok(Duration::from_secs_f64(s)),
        _ => Err(format!(
            "time limit `{text}` is not a positive number of seconds"
        )),
    }
}

/// `1.23 M` style.
fn si(x: f64) -> String {
    if x >= 1e9 {
        format!("{:.2} G", x / 1e9)
    } else if x >= 1e6 {
        format!("{:.2} M", x / 1e6)
    } else if x >= 1e3 {
        format!("{:.2} k", x / 1e3)
    } else {
        format!("{x:.0} ")
    }
}

fn clock(d: Duration) -> String {
    let s = d.as_secs();
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// The bar's message after `p`: rays per second and the time left, which under a time
/// limit is the smaller of the estimate and what remains of the budget.
pub fn bar_message(p: &Progress, limit: Option<Duration>) -> String {
    let secs = p.elapsed.as_secs_f64().max(1e-9);
    let rate = p.rays.total() as f64 / secs;
    let left = if p.samples_done == 0 {
        None
    } else {
        let per = secs / p.samples_done as f64;
        Some(Duration::from_secs_f64(
            per * p.samples_total.saturating_sub(p.samples_done) as f64,
        ))
    };
    let left = match (left, limit) {
        (Some(l), Some(b)) => Some(l.min(b.saturating_sub(p.elapsed))),
        (None, Some(b)) => Some(b.saturating_sub(p.elapsed)),
        (l, None) => l,
    };
    format!(
        "{}rays/s, {} left",
        si(rate),
        left.map_or_else(|| "?".to_owned(), clock)
    )
}

/// The `--stats` report: ray counts and rates by kind, and camera samples.
pub fn stats_report(rays: &RayStats, samples: u64, elapsed: Duration) -> String {
    let secs = elapsed.as_secs_f64().max(1e-9);
    let line = |name: &str, n: u64| {
        format!(
            "{name:<15} {n:>14} {:>12}/s\n",
            si(n as f64 / secs).trim_end()
        )
    };
    let mut out = format!("time            {:>14.3} s\n", elapsed.as_secs_f64());
    out += &line("camera samples", samples);
    out += &line("primary rays", rays.primary);
    out += &line("shadow rays", rays.shadow);
    out += &line("secondary rays", rays.secondary);
    out += &line("all rays", rays.total());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crops_parse_and_reject_bad_windows() {
        assert_eq!(
            parse_crop("1, 2,30,40"),
            Ok(Window {
                x0: 1,
                y0: 2,
                x1: 30,
                y1: 40
            })
        );
        assert!(parse_crop("5,0,5,9").unwrap_err().contains("empty"));
        assert!(parse_crop("1,2,3").unwrap_err().contains("x0,y0,x1,y1"));
        assert!(parse_crop("1,2,3,-4").is_err());
        assert!(parse_seconds("0").is_err() && parse_seconds("nan").is_err());
        assert_eq!(parse_samples("4..12"), Ok((4, 12)));
        for bad in ["4..4", "5..2", "4-12", "..3", "a..b"] {
            assert!(parse_samples(bad).unwrap_err().contains("A..B"), "{bad}");
        }
        assert_eq!(parse_seconds("1.5"), Ok(Duration::from_millis(1500)));
    }

    #[test]
    fn the_bar_estimates_time_left_within_the_budget() {
        let p = Progress {
            samples_done: 25,
            samples_total: 100,
            rays: RayStats {
                primary: 2_000_000,
                shadow: 0,
                secondary: 0,
            },
            elapsed: Duration::from_secs(10),
        };
        assert_eq!(bar_message(&p, None), "200.00 krays/s, 0:00:30 left");
        assert_eq!(
            bar_message(&p, Some(Duration::from_secs(15))),
            "200.00 krays/s, 0:00:05 left"
        );
        let r = stats_report(&p.rays, 25, p.elapsed);
        assert!(
            r.contains("primary rays") && r.contains("200.00 k/s"),
            "{r}"
        );
    }
}
