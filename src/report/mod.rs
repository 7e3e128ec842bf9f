//! The main job: `foadrc report` reproduces the paper and its verification in one command.
//!
//! [`build`] runs every analysis (derivation, roots, frequency figures, audit, step responses,
//! the sweep specs in `analysis/`, critical boundaries, verification tables), writes the files
//! behind each figure as it goes (so an interruption keeps what was finished), and ends with
//! `README.md` (Markdown with the pictures inline) and `report.json` (every number of the report,
//! machine-readable). Each claim of the paper gets a [`Claim`] whose status is *computed* from
//! those numbers by a stated rule, never written by hand.
//!
//! Output layout (relative to the output directory):
//! - `README.md`, `report.json`;
//! - `figures/`: Fig. 4-14 (CSV, PNG, SVG each), `fig10` the root plot, `step_metrics.csv`;
//! - `sweeps/<spec>/`: `sweep.csv` and the margin maps of each spec in `analysis/`.
//!
//! Nothing in the output depends on the clock or the thread count: re-running gives the same bytes.

use crate::analysis::simulate::SampledLimit;
use crate::error::{Error, Result};
use crate::io::write_atomic;
use crate::model::Controller;
use crate::output::figures::{CurveMetrics, FigureFiles};
use crate::paper::audit::{self, AuditRow};
use crate::paper::verification::{
    behaviour_table, convergence_table, BehaviourRow, ConvergenceRow,
};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

mod claims;
mod derivation;
mod frequency;
mod maps;
mod markdown;
mod proven;
mod robustness;
mod target;
mod verification;

pub use claims::{Claim, ClaimStatus, INTEGRATOR_DB, INTEGRATOR_DEG};
pub use derivation::{PolyRow, RootSummary};
pub use frequency::{BodeDeviation, FamilySpread, MsePoint, CONTROLLER_OMEGAS};
pub use maps::{BoundaryLine, MapCounts, MapSummary};
pub use proven::ProvenBox;
pub use robustness::{RobustnessRow, SampledRobustnessRow, ROBUSTNESS_FS};
pub use target::{TargetRow, TARGET_FS, TARGET_HORIZON, TARGET_LIMIT_SEARCH};
pub use verification::{CountCheck, ObserverGrid, PlantCheck};

/// What to run and where to write it.
#[derive(Debug, Clone)]
pub struct ReportOptions {
    /// Output directory (created if missing).
    pub out: PathBuf,
    /// Directory of the sweep specs (`*.toml`, run in file-name order); `None`: the paper's
    /// specs compiled into the binary (the repository's `analysis/`).
    pub analysis_dir: Option<PathBuf>,
    /// `None`: the specs' own grids. `Some(n)`: every sweep axis resampled to `n` points over
    /// the same range (for quick runs and CI).
    pub map_points: Option<usize>,
    /// Samples along each line of the boundary table before bisection.
    pub boundary_samples: usize,
    /// Print progress to stderr.
    pub progress: bool,
}

impl ReportOptions {
    /// The full report into `out`, with the specs of `analysis/`.
    pub fn new(out: impl Into<PathBuf>) -> ReportOptions {
        ReportOptions {
            out: out.into(),
            analysis_dir: None,
            map_points: None,
            boundary_samples: 400,
            progress: false,
        }
    }

    fn validate(&self) -> Result<()> {
        if let Some(n) = self.map_points {
            if !(2..=2000).contains(&n) {
                return Err(Error::invalid("map_points", n, "2 <= map_points <= 2000"));
            }
        }
        if !(4..=100_000).contains(&self.boundary_samples) {
            return Err(Error::invalid(
                "boundary_samples",
                self.boundary_samples,
                "4 <= boundary_samples <= 100000",
            ));
        }
        Ok(())
    }
}

/// Everything the report shows; `report.json` is this struct.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Crate version that wrote it.
    pub version: String,
    /// Grid of the maps: `None` = the specs' grids.
    pub map_points: Option<usize>,
    /// The paper's claims with computed statuses.
    pub claims: Vec<Claim>,
    /// Derived polynomials by power (mu = 4/5).
    pub polynomials: Vec<PolyRow>,
    /// Whether the IFADRC polynomial equals the printed eq. 15 term by term.
    pub eq15_agrees: bool,
    /// Roots at the paper's parameters.
    pub paper_roots: Vec<RootSummary>,
    /// Fig. 4 values at chosen frequencies.
    pub mse_points: Vec<MsePoint>,
    /// `min over the grid of e_io / e_ifo` (Fig. 4) and where.
    pub mse_min_ratio: (f64, f64),
    /// Fig. 5-7 spreads.
    pub family_spreads: Vec<FamilySpread>,
    /// High-band spread of Fig. 5 (mu varied, 1e4..1e6 rad/s).
    pub high_band_mu_spread: FamilySpread,
    /// Fig. 8-9 deviations from `1/s`.
    pub bode_deviations: Vec<BodeDeviation>,
    /// The audit of the printed formulas.
    pub audit: Vec<AuditRow>,
    /// Metrics of every step-response curve.
    pub step_metrics: Vec<CurveMetrics>,
    /// Plant checks.
    pub plant_checks: Vec<PlantCheck>,
    /// Sampled vs continuous closed loop.
    pub convergence: Vec<ConvergenceRow>,
    /// Verdict vs simulated behaviour.
    pub behaviour: Vec<BehaviourRow>,
    /// Theorem 1 on a grid.
    pub observer_grid: ObserverGrid,
    /// Root-count cross-check.
    pub count_check: CountCheck,
    /// `|U/Y|` of the feedback controllers at the paper's parameters (columns of [`CONTROLLER_OMEGAS`]).
    pub controller_gains: Vec<(Controller, Vec<f64>)>,
    /// Where the sampled loops (paper parameters) stop working as omega_o grows, at 8 and 16 kHz.
    pub sampled_limits: Vec<SampledLimit>,
    /// The same limits by bisection on the certified sampled verdict (`simulate`'s controller:
    /// f64, full GL memory), 8 and 16 kHz.
    pub certified_limits: Vec<crate::analysis::sampled::CertifiedLimit>,
    /// Section 7.7: the exported controllers at 8 kHz.
    pub target: Vec<TargetRow>,
    /// Robustness figures of the three loops at the paper's parameters and the loop-gain
    /// variations (Section 5.1).
    pub robustness: Vec<RobustnessRow>,
    /// The same loops sampled at 8 kHz: the certified sampled verdict's figures (Section 5.1).
    pub sampled_robustness: Vec<SampledRobustnessRow>,
    /// Section 5.2: the largest boxes proven stable around the paper's point.
    pub proven_boxes: Vec<ProvenBox>,
    /// Sweep maps.
    pub maps: Vec<MapSummary>,
    /// Critical boundaries.
    pub boundaries: Vec<BoundaryLine>,
    /// Every figure (paths relative to the report directory).
    pub figures: Vec<FigureFiles>,
}

/// The steps of [`build`], in order: the progress lines count them from this list.
const STEPS: [&str; 10] = [
    "characteristic polynomials (eq. 15)",
    "roots at the paper's parameters (Fig. 10)",
    "frequency figures (Fig. 4-9) and their numbers",
    "audit of the printed formulas",
    "step responses (Fig. 11-14)",
    "verification: plant, sampled vs continuous, verdict vs simulation, sampled limits, the target at 8 kHz",
    "verification: Theorem 1 grid, root counts",
    "stability maps (analysis/*.toml)",
    "critical boundaries",
    "claims, README.md, report.json",
];

struct Progress {
    show: bool,
    start: Instant,
    step: usize,
}

impl Progress {
    fn next(&mut self) {
        if self.show {
            eprintln!(
                "[{}/{}] {} ({:.1} s)",
                self.step + 1,
                STEPS.len(),
                STEPS[self.step],
                self.start.elapsed().as_secs_f64()
            );
        }
        self.step += 1;
    }
}

fn prefixed(files: Vec<FigureFiles>, prefix: &str) -> Vec<FigureFiles> {
    files
        .into_iter()
        .map(|f| FigureFiles {
            csv: format!("{prefix}/{}", f.csv),
            png: format!("{prefix}/{}", f.png),
            svg: format!("{prefix}/{}", f.svg),
            ..f
        })
        .collect()
}

/// Run everything and write the report. Returns what was written.
///
/// ```no_run
/// use foadrc::report::{build, ReportOptions};
/// let mut opts = ReportOptions::new("reports");
/// opts.map_points = Some(24); // a quick run
/// let report = build(&opts).unwrap();
/// assert!(report.claims.iter().any(|c| c.id == "C1"));
/// ```
pub fn build(opts: &ReportOptions) -> Result<Report> {
    opts.validate()?;
    let specs = maps::load_specs(opts)?;
    let mut progress = Progress {
        show: opts.progress,
        start: Instant::now(),
        step: 0,
    };
    let fig_dir = opts.out.join("figures");
    std::fs::create_dir_all(&fig_dir).map_err(|e| Error::io(&fig_dir, e))?;
    // What a killed report left: its temporaries go (the figures it finished are rewritten;
    // `sweeps/<spec>/` is removed whole before each map runs).
    crate::io::remove_temporaries(&opts.out)?;
    crate::io::remove_temporaries(&fig_dir)?;
    let mut figures = Vec::new();
    let in_figures = |files| prefixed(files, "figures");

    progress.next();
    let polynomials = derivation::polynomial_rows();

    progress.next();
    let paper_roots = derivation::paper_roots()?;
    figures.extend(in_figures(crate::output::figures::root_figures(&fig_dir)?));

    progress.next();
    figures.extend(in_figures(crate::output::figures::frequency_figures(
        &fig_dir,
    )?));
    let frequency = frequency::numbers()?;

    progress.next();
    let audit_rows = audit::run();
    let eq15_agrees = audit_rows
        .iter()
        .any(|r| r.equation == "eq. 15" && r.agrees);

    progress.next();
    let (time_files, step_metrics) = crate::output::figures::time_figures(&fig_dir)?;
    figures.extend(in_figures(time_files));
    verification::write_metrics_csv(&fig_dir.join("step_metrics.csv"), &step_metrics)?;

    progress.next();
    // Independent computations: run side by side (results do not depend on the order).
    let (first, (behaviour, sampled_limits)) = rayon::join(
        || -> Result<_> { Ok((verification::plant_checks()?, convergence_table()?)) },
        || rayon::join(behaviour_table, verification::sampled_limits),
    );
    let ((plant_checks, convergence), behaviour, sampled_limits) =
        (first?, behaviour?, sampled_limits?);
    let (certified_limits, target) = rayon::join(target::simulated_limits, target::rows);
    let (certified_limits, target) = (certified_limits?, target?);

    progress.next();
    let (observer_grid, count_check) =
        rayon::join(verification::observer_grid, verification::count_check);
    let (observer_grid, count_check) = (observer_grid?, count_check?);

    progress.next();
    let maps = maps::run_maps(opts, specs)?;
    figures.extend(maps.iter().flat_map(|m| m.figures.iter().cloned()));

    progress.next();
    let boundaries = maps::boundary_lines(opts.boundary_samples)?;
    let robustness = robustness::rows()?;
    let sampled_robustness = robustness::sampled_rows(&robustness)?;
    figures.extend(in_figures(vec![robustness::return_difference_figure(
        &fig_dir,
    )?]));
    let proven_boxes = proven::rows()?;

    progress.next();
    let mut report = Report {
        version: env!("CARGO_PKG_VERSION").into(),
        map_points: opts.map_points,
        claims: Vec::new(),
        polynomials,
        eq15_agrees,
        paper_roots,
        mse_points: frequency.mse_points,
        mse_min_ratio: frequency.mse_min_ratio,
        family_spreads: frequency.family_spreads,
        high_band_mu_spread: frequency.high_band_mu_spread,
        bode_deviations: frequency.bode_deviations,
        audit: audit_rows,
        step_metrics,
        plant_checks,
        convergence,
        behaviour,
        observer_grid,
        count_check,
        controller_gains: frequency.controller_gains,
        sampled_limits,
        certified_limits,
        target,
        robustness,
        sampled_robustness,
        proven_boxes,
        maps,
        boundaries,
        figures,
    };
    report.claims = claims::claims(&report);
    let json = serde_json::to_string_pretty(&report)
        .map_err(|e| Error::Numerical(format!("report JSON: {e}")))?;
    write_atomic(&opts.out.join("report.json"), &(json + "\n"))?;
    write_atomic(&opts.out.join("README.md"), &markdown::render(&report))?;
    if opts.progress {
        eprintln!(
            "done in {:.1} s: {}",
            progress.start.elapsed().as_secs_f64(),
            opts.out.join("README.md").display()
        );
    }
    Ok(report)
}
