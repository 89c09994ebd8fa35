//! Writes the seeded tank frame of `raycast_testkit::tank_frame` (a jittered 2r lattice
//! tank with a wavy free surface and a spray of droplets) as a binary little-endian PLY,
//! the frame BENCHMARKS.md measures the fluid grid on:
//!
//! ```text
//! cargo run --release -p raycast-fluid --example tank_frame -- 2000000 /tmp/tank_2m.ply
//! ```
//!
//! Arguments: the particle count, the output file, then optionally the radius (0.01) and
//! the seed (1).

// ci-args: 20000 target/tank_frame_ci.ply

use std::io::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [n, out, rest @ ..] = args.as_slice() else {
        return Err("usage: tank_frame COUNT OUT.ply [RADIUS [SEED]]".into());
    };
    let n: usize = n.parse().map_err(|e| format!("COUNT `{n}`: {e}"))?;
    let r: f32 = match rest.first() {
        Some(s) => s.parse().map_err(|e| format!("RADIUS `{s}`: {e}"))?,
        None => 0.01,
    };
    let seed: u64 = match rest.get(1) {
        Some(s) => s.parse().map_err(|e| format!("SEED `{s}`: {e}"))?,
        None => 1,
    };
    let p = raycast_testkit::tank_frame(n, r, seed);
    let mut w = std::io::BufWriter::new(std::fs::File::create(out)?);
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment raycast_testkit::tank_frame({n}, {r}, {seed})\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        p.len()
    )?;
    for q in &p {
        for c in q.to_array() {
            w.write_all(&c.to_le_bytes())?;
        }
    }
    w.flush()?;
    eprintln!("{out}: {} particles, radius {r}, seed {seed}", p.len());
    Ok(())
}
