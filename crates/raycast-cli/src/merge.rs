//! `raycast merge A.exr B.exr … -o FULL.exr`: assembles the EXR windows written by
//! `raycast render --crop` (each placed by its data window) into the whole image, bit for
//! bit the image one machine would have rendered, and combines the sample splits written
//! by `raycast render --samples A..B` (or windows of them) by their sample counts.

use std::path::PathBuf;

/// `raycast merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// The pieces (EXR files written with `--crop`, `--samples`, or both), in any order.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The whole image (`.exr`).
    #[arg(short, long)]
    output: PathBuf,
    /// No summary.
    #[arg(short, long)]
    quiet: bool,
}

pub fn run(args: &MergeArgs) -> anyhow::Result<()> {
    let ext = args.output.extension().and_then(|e| e.to_str());
    if !ext.is_some_and(|e| e.eq_ignore_ascii_case("exr")) {
        anyhow::bail!("{}: merge writes EXR only (.exr)", args.output.display());
    }
    let m = raycast::render::merge_exr(&args.inputs, &args.output)?;
    if !args.quiet {
        let ranges = if m.sample_ranges > 1 {
            format!(" holding {} sample ranges", m.sample_ranges)
        } else {
            String::new()
        };
        let split = m
            .split
            .map_or_else(String::new, |s| format!(", samples {}", s.text()));
        eprintln!(
            "wrote {} ({}x{}{split}) from {} inputs{ranges}",
            args.output.display(),
            m.size.0,
            m.size.1,
            m.inputs
        );
    }
    Ok(())
}
