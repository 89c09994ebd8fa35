//! Memory checked before it is spent: what a render will hold, what the machine (or its
//! cgroup, or `--max-memory`) allows, the one-line refusal when the first exceeds the
//! second, and the same line when an allocation fails anyway (under `ulimit -v` the
//! address space runs out long before the memory does: every thread's malloc arena
//! reserves 64 MiB of it, glibc `mallopt(3)`, `M_ARENA_MAX`).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

/// What the process needs besides the film and the scene: the binary, thread stacks and
/// the allocator's own bookkeeping.
pub const BASE_BYTES: u64 = 64 << 20;

/// The render's estimated peak, kept for the allocation-failure message.
static NEED: AtomicU64 = AtomicU64::new(0);

/// What to change when memory is short.
pub const ADVICE: &str = "render smaller windows with --crop, ask for fewer AOVs, or render a smaller film (--width, --height)";

/// `1.23 GB` style (decimal units, as `free` and `/usr/bin/time` use kB).
pub fn size(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{:.1} kB", b / 1e3)
    }
}

/// A size given as bytes or with a `k`, `M`, `G` or `T` suffix (powers of 1000, or of 1024
/// with `Ki`, `Mi`, `Gi`, `Ti`; a trailing `B` is allowed).
pub fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let t = t.strip_suffix(['B', 'b']).unwrap_or(t);
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let scale: f64 = match unit.trim() {
        "" => 1.0,
        "k" | "K" => 1e3,
        "M" => 1e6,
        "G" => 1e9,
        "T" => 1e12,
        "Ki" => 1024.0,
        "Mi" => 1024.0 * 1024.0,
        "Gi" => 1024.0 * 1024.0 * 1024.0,
        "Ti" => 1024.0 * 1024.0 * 1024.0 * 1024.0,
        _ => {
            return Err(format!(
                "`{text}` is not a size (bytes, or a number with k, M, G, T, Ki, Mi, Gi or Ti)"
            ));
        }
    };
    match num.parse::<f64>() {
        Ok(v) if v > 0.0 && (v * scale).is_finite() && v * scale < 1.8e19 => Ok((v * scale) as u64),
        _ => Err(format!("`{text}` is not a positive size")),
    }
}

/// `MemAvailable` of a `/proc/meminfo` text, in bytes.
pub fn mem_available(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The headroom a cgroup leaves: its limit minus its use, from the cgroup v2 files
/// `memory.max` and `memory.current` (or v1's `memory.limit_in_bytes` and
/// `memory.usage_in_bytes`). `None` when there is no limit (`max`, or v1's huge
/// "unlimited" value).
pub fn cgroup_headroom(limit: &str, usage: &str) -> Option<u64> {
    let limit: u64 = limit.trim().parse().ok()?;
    if limit >= 1 << 62 {
        return None;
    }
    let usage: u64 = usage.trim().parse().unwrap_or(0);
    Some(limit.saturating_sub(usage))
}

/// The memory this process may still spend, and where the figure comes from: the smaller
/// of `MemAvailable` and the headroom of the process's cgroup.
pub fn available() -> Option<(u64, &'static str)> {
    let read = |p: &str| std::fs::read_to_string(p).ok();
    let mut best: Option<(u64, &'static str)> = read("/proc/meminfo")
        .as_deref()
        .and_then(mem_available)
        .map(|b| (b, "MemAvailable"));
    // The cgroup of this process (v2: one line `0::/path`), else the root of the mounts.
    let own = read("/proc/self/cgroup")
        .and_then(|t| {
            t.lines()
                .find_map(|l| l.strip_prefix("0::").map(|p| p.trim().to_owned()))
        })
        .unwrap_or_default();
    let dirs = [format!("/sys/fs/cgroup{own}"), "/sys/fs/cgroup".to_owned()];
    let mut cgroup = None;
    for d in &dirs {
        if let (Some(l), Some(u)) = (
            read(&format!("{d}/memory.max")),
            read(&format!("{d}/memory.current")),
        ) {
            cgroup = cgroup_headroom(&l, &u);
            break;
        }
    }
    if cgroup.is_none()
        && let (Some(l), Some(u)) = (
            read("/sys/fs/cgroup/memory/memory.limit_in_bytes"),
            read("/sys/fs/cgroup/memory/memory.usage_in_bytes"),
        )
    {
        cgroup = cgroup_headroom(&l, &u);
    }
    if let Some(c) = cgroup
        && best.is_none_or(|b| c < b.0)
    {
        best = Some((c, "the cgroup's memory limit"));
    }
    best
}

/// What a render will hold at its peak.
pub struct Need {
    /// Film: tile accumulators, the strip being written, the offset table.
    pub film: u64,
    /// Scene: BVHs, meshes, fluid grids (already loaded).
    pub scene: u64,
    /// How the film was described (size, AOVs, whole-window or streamed).
    pub what: String,
}

impl Need {
    /// Everything: film, scene and [`BASE_BYTES`].
    pub const fn total(&self) -> u64 {
        self.film + self.scene + BASE_BYTES
    }
}

/// The refusal, when `need` exceeds `--max-memory` or what the machine has left. The scene
/// is loaded already, so what is left is compared with the film and the base alone.
pub fn check(
    need: &Need,
    max_memory: Option<u64>,
    left: Option<(u64, &str)>,
) -> Result<(), String> {
    NEED.store(need.total(), Ordering::Relaxed);
    let line = |limit: u64, source: &str| {
        format!(
            "the render needs about {} ({}: film {}, scene {}) but {} is available ({source}); {ADVICE}",
            size(need.total()),
            need.what,
            size(need.film),
            size(need.scene),
            size(limit),
        )
    };
    if let Some(max) = max_memory
        && need.total() > max
    {
        return Err(line(max, "--max-memory"));
    }
    if let Some((left, source)) = left
        && need.film + BASE_BYTES > left
    {
        return Err(line(left + need.scene, source));
    }
    Ok(())
}

/// The line for a render whose allocation of `bytes` failed.
pub fn out_of_memory_line(bytes: u64) -> String {
    let mut buf = Line::default();
    write_oom(&mut buf, bytes);
    buf.as_str().to_owned()
}

/// Writes the allocation-failure line without allocating.
fn write_oom(out: &mut impl std::fmt::Write, bytes: u64) {
    let need = NEED.load(Ordering::Relaxed);
    let mut sz = Line::default();
    let _ = write_size(&mut sz, bytes);
    let _ = write!(out, "out of memory: cannot allocate {}", sz.as_str());
    if need > 0 {
        let mut n = Line::default();
        let _ = write_size(&mut n, need);
        let _ = write!(out, " (the render needs about {})", n.as_str());
    }
    let _ = write!(out, "; {ADVICE}");
}

/// [`size`] into a formatter.
fn write_size(out: &mut impl std::fmt::Write, bytes: u64) -> std::fmt::Result {
    let b = bytes as f64;
    if b >= 1e9 {
        write!(out, "{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        write!(out, "{:.1} MB", b / 1e6)
    } else {
        write!(out, "{:.1} kB", b / 1e3)
    }
}

use std::fmt::Write as _;

/// A line of text on the stack (what does not fit is cut).
struct Line {
    buf: [u8; 320],
    len: usize,
}

impl Default for Line {
    fn default() -> Self {
        Self {
            buf: [0; 320],
            len: 0,
        }
    }
}

impl Line {
    fn as_str(&self) -> &str {
        std::str::from_utf8(&self.buf[..self.len]).unwrap_or("out of memory")
    }
}

impl std::fmt::Write for Line {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let room = self.buf.len() - self.len;
        // Cut at a character boundary.
        let mut n = s.len().min(room);
        while !s.is_char_boundary(n) {
            n -= 1;
        }
        self.buf[self.len..self.len + n].copy_from_slice(&s.as_bytes()[..n]);
        self.len += n;
        Ok(())
    }
}

/// The system allocator, but an allocation that fails ends the process with the one-line
/// message and exit code 2 instead of Rust's abort. The message is formatted on the stack
/// and written to standard error directly, since nothing more can be allocated.
pub struct Guard;

impl Guard {
    #[cold]
    fn fail(layout: Layout) -> ! {
        let mut line = Line::default();
        let _ = line.write_str("error: ");
        write_oom(&mut line, layout.size() as u64);
        let _ = line.write_str("\n");
        let _ = std::io::Write::write_all(&mut std::io::stderr(), line.as_str().as_bytes());
        std::process::exit(2)
    }
}

// SAFETY: every method forwards to `System` with the caller's arguments unchanged, so
// `System`'s guarantees hold; the only addition is what happens when it returns null.
unsafe impl GlobalAlloc for Guard {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded as `GlobalAlloc::alloc` requires (non-zero size, from the caller).
        let p = unsafe { System.alloc(layout) };
        if p.is_null() {
            Self::fail(layout);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if p.is_null() {
            Self::fail(layout);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from this allocator, which is `System`, with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as `dealloc`; `new_size` is the caller's.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            Self::fail(Layout::from_size_align(new_size, layout.align()).unwrap_or(layout));
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_units() {
        assert_eq!(parse_size("4096"), Ok(4096));
        assert_eq!(parse_size("12G"), Ok(12_000_000_000));
        assert_eq!(parse_size("1.5 GB"), Ok(1_500_000_000));
        assert_eq!(parse_size("2Gi"), Ok(2 << 30));
        assert_eq!(parse_size("300M"), Ok(300_000_000));
        assert!(parse_size("lots").is_err() && parse_size("0").is_err());
        assert!(parse_size("5Q").unwrap_err().contains("not a size"));
        assert_eq!(size(1_234_000_000), "1.2 GB");
        assert_eq!(size(56_000_000), "56.0 MB");
    }

    #[test]
    fn the_machine_and_cgroup_figures_are_read_from_their_files() {
        let meminfo = "MemTotal:       24000000 kB\nMemFree:        20000000 kB\nMemAvailable:   22000000 kB\n";
        assert_eq!(mem_available(meminfo), Some(22_000_000 * 1024));
        assert_eq!(mem_available("MemTotal: 5 kB\n"), None);
        assert_eq!(cgroup_headroom("max\n", "123\n"), None);
        assert_eq!(cgroup_headroom("1000000\n", "250000\n"), Some(750_000));
        assert_eq!(cgroup_headroom("9223372036854771712\n", "5\n"), None);
        assert!(available().is_some_and(|(b, _)| b > 0));
    }

    #[test]
    fn a_need_beyond_the_limit_is_refused_with_one_line_naming_both() {
        let need = Need {
            film: 4_000_000_000,
            scene: 1_000_000,
            what: "16384x16384, t, normal, albedo, whole window".to_owned(),
        };
        let e = check(&need, Some(2_000_000_000), None).unwrap_err();
        assert!(!e.contains('\n'));
        assert!(
            e.contains("about 4.1 GB") && e.contains("2.0 GB is available (--max-memory)"),
            "{e}"
        );
        assert!(e.contains("--crop") && e.contains("fewer AOVs"), "{e}");
        let e = check(&need, None, Some((1_000_000_000, "MemAvailable"))).unwrap_err();
        assert!(e.contains("(MemAvailable)"), "{e}");
        assert!(
            check(
                &need,
                Some(5_000_000_000),
                Some((8_000_000_000, "MemAvailable"))
            )
            .is_ok()
        );
        let line = out_of_memory_line(3_000_000_000);
        assert!(
            line.starts_with("out of memory: cannot allocate 3.0 GB (the render needs about"),
            "{line}"
        );
    }
}
