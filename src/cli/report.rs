//! `foadrc report`: the main job.

use foadrc::report::{self, ReportOptions};
use foadrc::Result;
use std::path::PathBuf;

/// Flags of `report`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory (README.md, report.json, figures/, sweeps/).
    #[arg(long, default_value = "reports")]
    out: PathBuf,
    /// Directory of the sweep specs (*.toml) to run (default: the paper's specs of analysis/,
    /// compiled in, so the report runs from any directory).
    #[arg(long)]
    analysis: Option<PathBuf>,
    /// Resample every sweep axis to this many points (quick runs; default: the specs' grids).
    #[arg(long)]
    map_points: Option<usize>,
    /// Samples along each boundary line before bisection.
    #[arg(long, default_value_t = 400)]
    boundary_samples: usize,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
}

/// Run `report`.
pub fn run(a: Args) -> Result<String> {
    let opts = ReportOptions {
        out: a.out.clone(),
        analysis_dir: a.analysis,
        map_points: a.map_points,
        boundary_samples: a.boundary_samples,
        progress: !a.quiet,
    };
    let report = report::build(&opts)?;
    let mut text = format!(
        "{}: {} claims, {} figures\n",
        a.out.join("README.md").display(),
        report.claims.len(),
        report.figures.len()
    );
    for c in &report.claims {
        text.push_str(&format!(
            "  {:<4} {:<14} {}\n",
            c.id,
            c.status.to_string(),
            c.statement
        ));
    }
    Ok(text)
}
