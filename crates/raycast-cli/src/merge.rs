//! `raycast merge A.exr B.exr … -o FULL.exr`: assembles the EXR windows written by
//! `raycast render --crop` (each placed by its data window) into the whole image, bit for
//! bit the image one machine would have rendered.

use std::path::PathBuf;

/// `raycast merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// The windows (EXR files written with `--crop`), in any order.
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
    let film = raycast::render::merge_exr(&args.inputs, &args.output)?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({}x{}) from {} windows",
            args.output.display(),
            film.width(),
            film.height(),
            args.inputs.len()
        );
    }
    Ok(())
}
