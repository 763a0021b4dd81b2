//! `hexfleet export`: a plan file as missions and GIS files.

use anyhow::{Context, Result};
use hexfleet_core::Plan;
use hexfleet_core::export::export;
use hexfleet_core::io::write_atomic;

use crate::args::ExportArgs;

/// Runs `hexfleet export`.
pub fn run(args: &ExportArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.plan).with_context(|| format!("--plan {}", args.plan.display()))?;
    let plan = Plan::from_json(&text).with_context(|| format!("--plan {}", args.plan.display()))?;
    let files = export(&plan, args.format.into()).context("--plan: cannot geo-reference this plan")?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("--out {}", args.out.display()))?;
    for file in &files {
        let path = args.out.join(&file.name);
        write_atomic(&path, file.contents.as_bytes()).with_context(|| format!("cannot write {}", path.display()))?;
        println!("{:>10} bytes  {}", file.contents.len(), path.display());
    }
    Ok(())
}
