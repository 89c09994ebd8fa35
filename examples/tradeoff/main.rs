//! The speed-against-accuracy report, `cargo xtask tradeoff [--quick] [--write] [AREA...]`:
//! every method of every area on the same fixed inputs, timed (median of repeats with the
//! spread) and compared with its f64, brute-force or high-sample reference; one log–log
//! plot per area with the Pareto front, and for the shipped scenes whole images at each
//! preset against the `Exact` render. Run in release: the timings mean nothing otherwise.
//!
//! `--quick` shrinks the inputs, times once, writes nothing, and fails (exit status 1)
//! when a preset breaks its guarantee (for example `Robust`: zero leaks, zero self-hits,
//! zero missed roots); it asserts no timing. `--write` puts the report between the
//! `tradeoff report` markers of BENCHMARKS.md and the plots and difference images under
//! `docs/tradeoff/`; without it they go to `target/tradeoff/`.
// ci-args: --quick

mod bvh;
mod bvolume;
mod csg;
mod fluid;
mod images;
mod report;
mod shapes;
mod spawn;
mod triangles;

use report::{Area, Ctx};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const AREAS: [&str; 12] = [
    "quadrics",
    "torus",
    "implicit",
    "parametric",
    "triangles",
    "bvh",
    "bvolume",
    "spawn",
    "csg",
    "fluid",
    "path",
    "images",
];

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let write = args.iter().any(|a| a == "--write");
    let mut wanted: Vec<&str> = args
        .iter()
        .map(String::as_str)
        .filter(|a| !a.starts_with("--"))
        .collect();
    // `shapes` names the four analytic areas together.
    if let Some(i) = wanted.iter().position(|a| *a == "shapes") {
        wanted.splice(i..=i, ["quadrics", "torus", "implicit", "parametric"]);
    }
    if let Some(bad) = wanted.iter().find(|a| !AREAS.contains(a) && **a != "all") {
        eprintln!(
            "unknown area `{bad}`: expected shapes or one of {}",
            AREAS.join(", ")
        );
        std::process::exit(2);
    }
    let all = wanted.is_empty() || wanted.contains(&"all");
    let want = |name: &str| all || wanted.contains(&name);
    let ctx = Ctx { quick };
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let out_dir = if write {
        root.join("docs/tradeoff")
    } else {
        root.join("target/tradeoff")
    };
    report::register_font()?;

    let load = |when: &str| {
        let l = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
        let l: Vec<&str> = l.split_whitespace().take(3).collect();
        if l.is_empty() {
            String::new()
        } else {
            format!("load average {} {when}", l.join(" "))
        }
    };
    let load_before = load("before");
    let start = std::time::Instant::now();
    let mut areas: Vec<Area> = Vec::new();
    if ["quadrics", "torus", "implicit", "parametric"]
        .iter()
        .any(|a| want(a))
    {
        let t = std::time::Instant::now();
        let got: Vec<Area> = shapes::areas(ctx)
            .into_iter()
            .filter(|a| want(a.name))
            .collect();
        eprintln!("shapes: {:.1} s", t.elapsed().as_secs_f64());
        areas.extend(got);
    }
    let mut run = |name: &str, f: &dyn Fn() -> Vec<Area>| {
        if want(name) {
            let t = std::time::Instant::now();
            let got = f();
            eprintln!("{name}: {:.1} s", t.elapsed().as_secs_f64());
            areas.extend(got);
        }
    };
    run("triangles", &|| vec![triangles::area(ctx)]);
    run("bvh", &|| vec![bvh::area(ctx)]);
    run("bvolume", &|| vec![bvolume::area(ctx)]);
    run("spawn", &|| vec![spawn::area(ctx)]);
    run("csg", &|| vec![csg::area(ctx)]);
    run("fluid", &|| vec![fluid::area(ctx)]);
    run("path", &|| vec![images::path_area(ctx, &root)]);
    let mut image_section = String::new();
    if want("images") {
        let t = std::time::Instant::now();
        image_section = images::scenes(ctx, &root, &out_dir)?;
        eprintln!("images: {:.1} s", t.elapsed().as_secs_f64());
    }

    // The guarantees.
    let mut broken = Vec::new();
    for a in &areas {
        for c in &a.checks {
            if c.count != 0 {
                broken.push(format!(
                    "{}: {} {}: {}",
                    a.name,
                    c.preset.name(),
                    c.what,
                    c.count
                ));
            }
        }
    }
    let checked: usize = areas.iter().map(|a| a.checks.len()).sum();
    if quick {
        eprintln!(
            "tradeoff --quick: {checked} guarantees checked in {:.1} s",
            start.elapsed().as_secs_f64()
        );
        if !broken.is_empty() {
            for b in &broken {
                eprintln!("BROKEN {b}");
            }
            std::process::exit(1);
        }
        return Ok(());
    }

    let mut md = String::new();
    let _ = writeln!(
        md,
        "Written by `cargo xtask tradeoff --write` ({:.0} s on this machine, release build, {load_before}, {}). Every area: each method on the same fixed inputs; time as the median of 5 repeats with (min–max); error against the reference named in the area's text. Plots: log–log, each method a point, the Pareto front in red (points no other point beats in both time and error); a zero error is drawn at {:.0e}. {} guarantees checked, {} broken{}.\n",
        start.elapsed().as_secs_f64(),
        load("after"),
        report::ZERO_FLOOR,
        checked,
        broken.len(),
        if broken.is_empty() {
            String::new()
        } else {
            format!(": {}", broken.join("; "))
        }
    );
    for a in &areas {
        let png = out_dir.join(format!("{}.png", a.name));
        report::plot(a, &png)?;
        let rel = png
            .strip_prefix(&root)
            .unwrap_or(&png)
            .display()
            .to_string();
        let _ = writeln!(
            md,
            "### {}\n\n{}\n\n{}\n![{} plot]({rel})\n",
            a.title, a.about, a.table, a.name
        );
    }
    md.push_str(&image_section);
    if write {
        splice(&root.join("BENCHMARKS.md"), &md)?;
        eprintln!("wrote BENCHMARKS.md and {}", out_dir.display());
    } else {
        std::fs::create_dir_all(&out_dir)?;
        std::fs::write(out_dir.join("report.md"), &md)?;
        println!("{md}");
    }
    eprintln!("tradeoff: {:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}

const BEGIN: &str = "<!-- tradeoff report: written by `cargo xtask tradeoff --write` -->";
const END: &str = "<!-- end of the tradeoff report -->";

/// Replaces the text between the report markers of `path` (appending them when absent).
fn splice(path: &Path, md: &str) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(path)?;
    let body = format!("{BEGIN}\n\n{md}\n{END}");
    let new = match (text.find(BEGIN), text.find(END)) {
        (Some(a), Some(b)) if b > a => format!("{}{body}{}", &text[..a], &text[b + END.len()..]),
        _ => format!("{text}\n## Speed against accuracy: the report\n\n{body}\n"),
    };
    std::fs::write(path, new)?;
    Ok(())
}
