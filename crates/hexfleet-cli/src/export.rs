//! `hexfleet export`: a plan file as missions and GIS files.

use std::path::PathBuf;

use anyhow::{Context, Result};
use hexfleet_core::Plan;
use hexfleet_core::export::{AltitudeFrame, Format, export, export_in, is_export_file_name};
use hexfleet_core::io::write_dir_atomic;

/// Arguments of `hexfleet export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The plan file (JSON, from `hexfleet plan --out` or the app).
    #[arg(long)]
    pub plan: PathBuf,
    /// Output format.
    #[arg(long, value_enum)]
    pub format: Format,
    /// Folder to create (or an earlier export to replace), written atomically.
    #[arg(long)]
    pub out: PathBuf,
    /// The mission files' altitudes: relative to home, above mean sea level,
    /// or above the terrain (autopilots that follow it) [default: amsl for a
    /// plan flown over terrain, else relative].
    #[arg(long, value_enum)]
    pub altitude_frame: Option<AltitudeFrame>,
    /// The elevation model the plan was flown over (repeatable): the
    /// recorded terrain is checked against it first.
    #[arg(long, value_name = "FILE")]
    pub dem: Vec<PathBuf>,
}

/// Runs `hexfleet export`: the folder `--out` appears whole or not at all,
/// and an existing folder is replaced only if it holds nothing but files an
/// export writes.
pub fn run(args: &Args) -> Result<()> {
    let text = std::fs::read_to_string(&args.plan).with_context(|| format!("--plan {}", args.plan.display()))?;
    let plan = Plan::from_json(&text).with_context(|| format!("--plan {}", args.plan.display()))?;
    crate::terrain::check(&plan, &args.dem)?;
    let files = match args.altitude_frame {
        Some(frame) => export_in(&plan, args.format, frame),
        None => export(&plan, args.format),
    }
    .with_context(|| format!("--plan {}", args.plan.display()))?;
    let contents: Vec<(&str, &[u8])> = files.iter().map(|f| (f.name.as_str(), f.contents.as_slice())).collect();
    write_dir_atomic(&args.out, &contents, &is_export_file_name)
        .with_context(|| format!("--out {}", args.out.display()))?;
    for file in &files {
        outln!("{:>10} bytes  {}", file.contents.len(), args.out.join(&file.name).display());
    }
    Ok(())
}
