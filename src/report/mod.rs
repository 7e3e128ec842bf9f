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

use crate::analysis::frequency::{mismatch, response, Object, Target};
use crate::analysis::stability::{analyze, analyze_polynomial, Verdict};
use crate::error::{Error, Result};
use crate::math::order::Order;
use crate::math::roots::Method;
use crate::model::Controller;
use crate::model::{CharPoly, Params};
use crate::output::figures::{BehaviourRow, ConvergenceRow, CurveMetrics, FigureFiles};
use crate::paper::audit::{self, AuditRow};
use crate::sweep::{self, Axis, Base, Crossing, Param, RunOptions, Spacing, SweepSpec};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

mod markdown;

/// What to run and where to write it.
#[derive(Debug, Clone)]
pub struct ReportOptions {
    /// Output directory (created if missing).
    pub out: PathBuf,
    /// Directory of the sweep specs (`*.toml`, run in file-name order).
    pub analysis_dir: PathBuf,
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
            analysis_dir: PathBuf::from("analysis"),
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

/// Status of one claim of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ClaimStatus {
    /// The toolkit's numbers support the claim.
    Confirmed,
    /// The toolkit's numbers contradict it.
    Contradicted,
    /// The numbers cannot settle it (the claim or the set-up is ambiguous), with the reason.
    NotDecidable,
}

impl std::fmt::Display for ClaimStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ClaimStatus::Confirmed => "confirmed",
            ClaimStatus::Contradicted => "contradicted",
            ClaimStatus::NotDecidable => "not decidable",
        })
    }
}

/// One claim of the paper with its computed status.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Claim {
    /// Short id (`"C1"`).
    pub id: String,
    /// Where the paper makes it.
    pub source: String,
    /// The claim, paraphrased.
    pub statement: String,
    /// Computed status.
    pub status: ClaimStatus,
    /// The numbers behind the status and the rule applied.
    pub evidence: String,
}

/// One power of `w` in the derived characteristic polynomials (mu = 4/5).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PolyRow {
    /// Power of `w`.
    pub power: u32,
    /// Coefficient per controller (IADRC, FADRC, IFADRC), empty where absent.
    pub coefficients: [String; 3],
    /// The printed eq. 15 coefficient (IFADRC), empty where absent.
    pub printed_eq15: String,
}

/// The root analysis of one controller at the paper's parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RootSummary {
    /// Controller.
    pub controller: Controller,
    /// Degree in `w`.
    pub degree: u32,
    /// Verdict.
    pub verdict: Verdict,
    /// Margin `min |arg w| - pi/(2q)` (rad).
    pub margin: Option<f64>,
    /// Roots in the sector: eigenvalues / argument principle.
    pub unstable_count_eig: u32,
    /// From the argument principle.
    pub unstable_count_winding: Option<u32>,
    /// All roots certified.
    pub certified: bool,
    /// Largest inclusion radius.
    pub max_error_bound: f64,
    /// Largest residual `|P(w)| / sum |a_k| |w|^k` over the roots.
    pub max_relative_residual: f64,
    /// Rightmost principal-sheet pole `(Re s, Im s)`.
    pub dominant_pole: Option<(f64, f64)>,
    /// Principal-sheet pole count.
    pub principal_poles: usize,
    /// Notes of the analysis.
    pub notes: Vec<String>,
}

/// Ratios of the Fig. 4 mismatches at chosen frequencies.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MsePoint {
    /// Frequency (rad/s).
    pub omega: f64,
    /// `e_io`.
    pub e_io: f64,
    /// `e_ifo`.
    pub e_ifo: f64,
    /// `e_fo` against `1/s^mu`.
    pub e_fo_fractional: f64,
}

/// How much a family of MSE curves (Fig. 5-7) moves when one parameter changes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilySpread {
    /// Figure id.
    pub figure: String,
    /// The varied parameter and its values.
    pub varied: String,
    /// Frequency band (rad/s).
    pub band: (f64, f64),
    /// `max over omega of (max_j e_io - min_j e_io)`.
    pub io_absolute: f64,
    /// The same for `e_ifo`.
    pub ifo_absolute: f64,
    /// `max over omega of log10(max_j e_io / min_j e_io)` (decades).
    pub io_decades: f64,
    /// The same for `e_ifo`.
    pub ifo_decades: f64,
}

/// Largest deviation of a compensated object from `1/s` over the figure band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BodeDeviation {
    /// Controller.
    pub controller: Controller,
    /// Plant order.
    pub mu: f64,
    /// `max |20 log10 |G_o(j w)| + 20 log10 w|` (dB).
    pub max_db: f64,
    /// `max |arg G_o(j w) + 90 deg|` (deg, wrapped to [-180, 180)).
    pub max_deg: f64,
}

/// The plant simulation against independent step responses.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlantCheck {
    /// What is compared.
    pub check: String,
    /// Largest relative difference.
    pub max_rel_diff: f64,
    /// Tolerance and its reason.
    pub tolerance: String,
    /// Within tolerance.
    pub passes: bool,
}

/// Theorem 1 on a grid: the IFESO's characteristic polynomial `s^(1+mu) + beta1 s + beta2`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObserverGrid {
    /// Orders tested.
    pub mus: Vec<f64>,
    /// `beta1`, `beta2` range (both log-spaced over it) and points per axis.
    pub beta_range: (f64, f64, usize),
    /// Cases.
    pub cases: usize,
    /// Stable / unstable / marginal counts.
    pub stable: usize,
    /// Unstable count.
    pub unstable: usize,
    /// Marginal count.
    pub marginal: usize,
    /// Smallest margin (rad) and where.
    pub min_margin: (f64, String),
}

/// Root counts from eigenvalues and the argument principle on a grid of loops.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CountCheck {
    /// Loops analysed.
    pub loops: usize,
    /// Loops where both counts exist and agree.
    pub agree: usize,
    /// Loops where the argument principle could not decide.
    pub undecided: usize,
    /// Loops where they disagree (each one named).
    pub disagree: Vec<String>,
    /// Largest relative residual of any root.
    pub max_relative_residual: f64,
}

/// A sweep spec's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapSummary {
    /// Spec file stem.
    pub name: String,
    /// The spec's own description (its leading comment).
    pub description: String,
    /// Axes, in words.
    pub axes: String,
    /// Rows of the table.
    pub rows: u64,
    /// Per controller: (controller, stable, unstable, marginal, min margin, max margin).
    pub per_controller: Vec<MapCounts>,
    /// Figures (paths relative to the report directory).
    pub figures: Vec<FigureFiles>,
    /// The table (relative path).
    pub csv: String,
}

/// Verdict counts of one controller in a map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapCounts {
    /// Controller.
    pub controller: Controller,
    /// Stable points.
    pub stable: u64,
    /// Unstable points.
    pub unstable: u64,
    /// Marginal points.
    pub marginal: u64,
    /// Smallest and largest margin (rad).
    pub margin_range: (f64, f64),
}

/// Critical values along one parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundaryLine {
    /// Controller.
    pub controller: Controller,
    /// The base point, in words.
    pub at: String,
    /// Parameter varied.
    pub parameter: String,
    /// Range searched.
    pub range: (f64, f64),
    /// Verdict changes found.
    pub crossings: Vec<Crossing>,
    /// The verdict at the start of the range (the verdict everywhere when there is no crossing).
    pub verdict_at_start: Verdict,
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
    pub sampled_limits: Vec<crate::analysis::simulate::SampledLimit>,
    /// Sweep maps.
    pub maps: Vec<MapSummary>,
    /// Critical boundaries.
    pub boundaries: Vec<BoundaryLine>,
    /// Every figure (paths relative to the report directory).
    pub figures: Vec<FigureFiles>,
}

struct Progress {
    show: bool,
    start: Instant,
    step: usize,
}

const STEPS: usize = 10;

impl Progress {
    fn next(&mut self, what: &str) {
        self.step += 1;
        if self.show {
            eprintln!(
                "[{}/{STEPS}] {what} ({:.1} s)",
                self.step,
                self.start.elapsed().as_secs_f64()
            );
        }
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
    let specs = load_specs(opts)?;
    let mut progress = Progress {
        show: opts.progress,
        start: Instant::now(),
        step: 0,
    };
    let fig_dir = opts.out.join("figures");
    std::fs::create_dir_all(&fig_dir).map_err(|e| Error::io(&fig_dir, e))?;
    let mut figures = Vec::new();

    progress.next("characteristic polynomials (eq. 15)");
    let polynomials = polynomial_rows();

    progress.next("roots at the paper's parameters (Fig. 10)");
    let paper_roots = paper_roots()?;
    figures.extend(prefixed(
        crate::output::figures::root_figures(&fig_dir)?,
        "figures",
    ));

    progress.next("frequency figures (Fig. 4-9) and their numbers");
    figures.extend(prefixed(
        crate::output::figures::frequency_figures(&fig_dir)?,
        "figures",
    ));
    let (mse_points, mse_min_ratio) = mse_numbers()?;
    let family_spreads = family_spreads()?;
    let high_band_mu_spread = spread(
        "fig5",
        "mu in {0.2, 0.4, 0.6, 0.8}",
        &[0.2, 0.4, 0.6, 0.8].map(|m| (m, 10.0, 1600.0)),
        (1e4, 1e6),
    )?;
    let bode_deviations = bode_deviations()?;

    progress.next("audit of the printed formulas");
    let audit_rows = audit::run();
    let eq15_agrees = audit_rows
        .iter()
        .any(|r| r.equation == "eq. 15" && r.agrees);

    progress.next("step responses (Fig. 11-14)");
    let (time_files, step_metrics) = crate::output::figures::time_figures(&fig_dir)?;
    figures.extend(prefixed(time_files, "figures"));
    write_metrics_csv(&fig_dir.join("step_metrics.csv"), &step_metrics)?;

    progress
        .next("verification: plant, sampled vs continuous, verdict vs simulation, sampled limits");
    // Independent computations: run side by side (results do not depend on the order).
    let (first, (behaviour, sampled_limits)) = rayon::join(
        || -> Result<_> {
            Ok((
                plant_checks()?,
                crate::output::figures::convergence_table()?,
            ))
        },
        || rayon::join(crate::output::figures::behaviour_table, sampled_limits),
    );
    let ((plant_checks, convergence), behaviour, sampled_limits) =
        (first?, behaviour?, sampled_limits?);

    progress.next("verification: Theorem 1 grid, root counts");
    let (observer_grid, count_check) = rayon::join(observer_grid, count_check);
    let (observer_grid, count_check) = (observer_grid?, count_check?);

    progress.next("stability maps (analysis/*.toml)");
    let maps = run_maps(opts, specs)?;
    for m in &maps {
        figures.extend(m.figures.iter().cloned());
    }

    progress.next("critical boundaries");
    let boundaries = boundary_lines(opts.boundary_samples)?;

    progress.next("claims, README.md, report.json");
    let mut report = Report {
        version: env!("CARGO_PKG_VERSION").into(),
        map_points: opts.map_points,
        claims: Vec::new(),
        polynomials,
        eq15_agrees,
        paper_roots,
        mse_points,
        mse_min_ratio,
        family_spreads,
        high_band_mu_spread,
        bode_deviations,
        audit: audit_rows,
        step_metrics,
        plant_checks,
        convergence,
        behaviour,
        observer_grid,
        count_check,
        controller_gains: controller_gains()?,
        sampled_limits,
        maps,
        boundaries,
        figures,
    };
    report.claims = claims(&report);
    let json = serde_json::to_string_pretty(&report)
        .map_err(|e| Error::Numerical(format!("report JSON: {e}")))?;
    write(&opts.out.join("report.json"), &(json + "\n"))?;
    write(&opts.out.join("README.md"), &markdown::render(&report))?;
    if opts.progress {
        eprintln!(
            "done in {:.1} s: {}",
            progress.start.elapsed().as_secs_f64(),
            opts.out.join("README.md").display()
        );
    }
    Ok(report)
}

use crate::sweep::write_atomic as write;

// ---------------------------------------------------------------------------------------------
// Derivation and roots.
// ---------------------------------------------------------------------------------------------

fn polynomial_rows() -> Vec<PolyRow> {
    let order = Order::from_fraction(4, 5).expect("4/5 is a valid order");
    let polys: Vec<CharPoly> = Controller::ALL
        .iter()
        .map(|&c| CharPoly::derive(c, order))
        .collect();
    let mut powers: Vec<u32> = polys
        .iter()
        .flat_map(|cp| cp.terms.iter().map(|t| t.power))
        .chain(audit::PRINTED_EQ15.iter().map(|t| t.0))
        .collect();
    powers.sort_unstable_by(|a, b| b.cmp(a));
    powers.dedup();
    let rows = powers
        .into_iter()
        .map(|power| PolyRow {
            power,
            coefficients: std::array::from_fn(|i| {
                polys[i]
                    .terms
                    .iter()
                    .find(|t| t.power == power)
                    .map(|t| t.coefficient.to_string())
                    .unwrap_or_default()
            }),
            printed_eq15: audit::PRINTED_EQ15
                .iter()
                .find(|t| t.0 == power)
                .map(|t| t.1.to_string())
                .unwrap_or_default(),
        })
        .collect();
    rows
}

fn relative_residual(poly: &crate::SparsePoly, re: f64, im: f64) -> f64 {
    let z = num_complex::Complex64::new(re, im);
    let scale: f64 = poly
        .terms()
        .map(|(e, c)| c.abs() * z.norm().powi(e as i32))
        .sum();
    poly.eval(z).norm() / scale
}

fn summarize(
    rep: &crate::analysis::stability::StabilityReport,
    poly: &crate::SparsePoly,
) -> RootSummary {
    let dominant = rep
        .poles_s
        .iter()
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .map(|p| (p.re, p.im));
    RootSummary {
        controller: rep.controller,
        degree: rep.degree,
        verdict: rep.verdict,
        margin: rep.margin,
        unstable_count_eig: rep.unstable_count_eig,
        unstable_count_winding: rep.unstable_count_winding,
        certified: rep.certified,
        max_error_bound: rep.roots.iter().fold(0.0, |m, r| m.max(r.error_bound)),
        max_relative_residual: rep
            .roots
            .iter()
            .fold(0.0, |m, r| m.max(relative_residual(poly, r.re, r.im))),
        dominant_pole: dominant,
        principal_poles: rep.poles_s.len(),
        notes: rep.notes.clone(),
    }
}

fn paper_roots() -> Result<Vec<RootSummary>> {
    let order = Order::from_fraction(4, 5)?;
    let params = Params::paper();
    Controller::ALL
        .iter()
        .map(|&c| {
            let rep = analyze(c, order, &params)?;
            Ok(summarize(
                &rep,
                &CharPoly::derive(c, order).numeric(&params),
            ))
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Frequency numbers.
// ---------------------------------------------------------------------------------------------

fn fig_params(a0: f64, omega_o: f64) -> Params {
    Params::with_omega_o(a0, 1.0, 1.0, 150.0, omega_o)
}

fn mse_numbers() -> Result<(Vec<MsePoint>, (f64, f64))> {
    let p = fig_params(10.0, 1600.0);
    let at = [1.0, 100.0, 1e4, 1e6];
    let io = mismatch(Controller::Iadrc, 0.6, &p, &at, Target::Integrator)?;
    let ifo = mismatch(Controller::Ifadrc, 0.6, &p, &at, Target::Integrator)?;
    let fo = mismatch(
        Controller::Fadrc,
        0.6,
        &p,
        &at,
        Target::FractionalIntegrator,
    )?;
    let points = (0..at.len())
        .map(|i| MsePoint {
            omega: at[i],
            e_io: io.mse[i],
            e_ifo: ifo.mse[i],
            e_fo_fractional: fo.mse[i],
        })
        .collect();
    let grid = crate::output::figures::figure_grid();
    let io = mismatch(Controller::Iadrc, 0.6, &p, &grid, Target::Integrator)?;
    let ifo = mismatch(Controller::Ifadrc, 0.6, &p, &grid, Target::Integrator)?;
    let min_ratio = grid
        .iter()
        .zip(io.mse.iter().zip(&ifo.mse))
        .map(|(&w, (a, b))| (a / b, w))
        .fold((f64::INFINITY, 0.0), |m, r| if r.0 < m.0 { r } else { m });
    Ok((points, min_ratio))
}

fn spread(
    figure: &str,
    varied: &str,
    cases: &[(f64, f64, f64)],
    band: (f64, f64),
) -> Result<FamilySpread> {
    let grid: Vec<f64> = crate::output::figures::figure_grid()
        .into_iter()
        .filter(|w| *w >= band.0 * (1.0 - 1e-12) && *w <= band.1 * (1.0 + 1e-12))
        .collect();
    let mut curves = [Vec::new(), Vec::new()];
    for &(mu, a0, omega_o) in cases {
        let p = fig_params(a0, omega_o);
        for (k, c) in [Controller::Iadrc, Controller::Ifadrc]
            .into_iter()
            .enumerate()
        {
            curves[k].push(mismatch(c, mu, &p, &grid, Target::Integrator)?.mse);
        }
    }
    let measure = |family: &[Vec<f64>]| -> (f64, f64) {
        (0..grid.len()).fold((0.0f64, 0.0f64), |(abs, dec), i| {
            let (lo, hi) = family.iter().fold((f64::INFINITY, 0.0f64), |(l, h), e| {
                (l.min(e[i]), h.max(e[i]))
            });
            (abs.max(hi - lo), dec.max((hi / lo).log10()))
        })
    };
    let (io_absolute, io_decades) = measure(&curves[0]);
    let (ifo_absolute, ifo_decades) = measure(&curves[1]);
    Ok(FamilySpread {
        figure: figure.into(),
        varied: varied.into(),
        band,
        io_absolute,
        ifo_absolute,
        io_decades,
        ifo_decades,
    })
}

fn family_spreads() -> Result<Vec<FamilySpread>> {
    let band = (1e-2, 1e6);
    Ok(vec![
        spread(
            "fig5",
            "mu in {0.2, 0.4, 0.6, 0.8}",
            &[0.2, 0.4, 0.6, 0.8].map(|m| (m, 10.0, 1600.0)),
            band,
        )?,
        spread(
            "fig6",
            "a0 in {1, 10, 100}",
            &[1.0, 10.0, 100.0].map(|a| (0.6, a, 1600.0)),
            band,
        )?,
        spread(
            "fig7",
            "omega_o in {400, 800, 1600, 3200}",
            &[400.0, 800.0, 1600.0, 3200.0].map(|o| (0.6, 10.0, o)),
            band,
        )?,
    ])
}

fn bode_deviations() -> Result<Vec<BodeDeviation>> {
    let grid = crate::output::figures::figure_grid();
    let p = fig_params(10.0, 1600.0);
    let mut out = Vec::new();
    for c in [Controller::Iadrc, Controller::Ifadrc] {
        for mu in [0.6, 0.9] {
            let r = response(c, Object::Compensated, mu, &p, &grid)?;
            let max_db = grid
                .iter()
                .zip(&r.magnitude_db)
                .fold(0.0f64, |m, (w, db)| m.max((db + 20.0 * w.log10()).abs()));
            let max_deg = r.phase_deg.iter().fold(0.0f64, |m, ph| {
                m.max(((ph + 90.0 + 180.0).rem_euclid(360.0) - 180.0).abs())
            });
            out.push(BodeDeviation {
                controller: c,
                mu,
                max_db,
                max_deg,
            });
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Time domain and verification.
// ---------------------------------------------------------------------------------------------

fn write_metrics_csv(path: &Path, metrics: &[CurveMetrics]) -> Result<()> {
    let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    let mut csv = String::from(
        "figure,curve,rise_time_s,settling_time_s,overshoot_percent,steady_state_error,iae,itae,peak_abs\n",
    );
    for m in metrics {
        csv.push_str(&format!(
            "{},\"{}\",{},{},{},{},{},{},{}\n",
            m.figure,
            m.label.replace('"', "'"),
            opt(m.metrics.rise_time),
            opt(m.metrics.settling_time),
            m.metrics.overshoot_percent,
            m.metrics.steady_state_error,
            m.metrics.iae,
            m.metrics.itae,
            m.metrics.peak_abs
        ));
    }
    write(path, &csv)
}

fn plant_checks() -> Result<Vec<PlantCheck>> {
    use crate::analysis::simulate::{plant_step, simulate, Disturbance, SimConfig};
    use num_complex::Complex64 as C;
    let mut out = Vec::new();
    let times = [1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.0];
    // Closed forms: mu = 1 and mu = 1/2 (erfc).
    let mut worst = 0.0f64;
    for a in [10.0f64, 2.5, -3.0] {
        for &t in &times {
            let exact = (1.0 - (-a * t).exp()) / a;
            worst = worst.max((plant_step(1.0, a, t)? - exact).abs() / exact.abs());
        }
    }
    out.push(PlantCheck {
        check: "step response, mu = 1: (1 - e^(-a0 t)) / a0, a0 in {10, 2.5, -3}, t in 1e-4..1 s"
            .into(),
        max_rel_diff: worst,
        tolerance: "1e-12 (a few ulps of the Mittag-Leffler series)".into(),
        passes: worst <= 1e-12,
    });
    let erfc_closed = |a: f64, t: f64| (1.0 - (a * a * t).exp() * libm::erfc(a * t.sqrt())) / a;
    let mut worst = 0.0f64;
    for a in [10.0f64, 2.5, -3.0] {
        for &t in &times {
            let exact = erfc_closed(a, t);
            worst = worst.max((plant_step(0.5, a, t)? - exact).abs() / exact.abs());
        }
    }
    out.push(PlantCheck {
        check: "step response, mu = 1/2: (1 - e^(a0^2 t) erfc(a0 sqrt t)) / a0, same a0 and t"
            .into(),
        max_rel_diff: worst,
        tolerance: "1e-11 (libm erfc is accurate to ~1 ulp; e^(a0^2 t) amplifies its rounding)"
            .into(),
        passes: worst <= 1e-11,
    });
    let mut worst = 0.0f64;
    for mu in [0.3, 0.6, 0.8, 0.95] {
        let ts = [1e-3, 0.05, 0.5, 2.0];
        let inv = crate::math::laplace::invert_with_poles(
            |s: C| (s * (s.powf(mu) + 10.0)).inv(),
            &[],
            &ts,
        )?;
        for (t, v) in ts.iter().zip(inv) {
            worst = worst.max((plant_step(mu, 10.0, *t)? - v).abs() / v.abs());
        }
    }
    out.push(PlantCheck {
        check: "step response, mu in {0.3, 0.6, 0.8, 0.95}, a0 = 10: Mittag-Leffler vs inverse Laplace transform of 1/(s (s^mu + a0)) (parabolic contour)".into(),
        max_rel_diff: worst,
        tolerance: "1e-10 (contour quadrature error ~1e-12, with the conditioning of the sum)".into(),
        passes: worst <= 1e-10,
    });
    // The simulated plant (controller off, driven by a unit step disturbance) against it.
    for a0 in [10.0, -3.0] {
        let mut cfg = SimConfig::paper(Controller::Iadrc);
        cfg.params.k = 0.0;
        cfg.params.beta1 = 0.0;
        cfg.params.beta2 = 0.0;
        cfg.params.a0 = a0;
        cfg.t_end = 0.5;
        cfg.disturbance = Disturbance::Step {
            t0: 0.0,
            amplitude: 1.0,
        };
        let r = simulate(&cfg)?;
        let ts: Vec<f64> = (1..=10).map(|k| r.t[k * (r.t.len() - 1) / 10]).collect();
        let inv = crate::math::laplace::invert_with_poles(
            |s: C| (s * (s.powf(0.8) + a0)).inv(),
            &if a0 < 0.0 {
                vec![C::new((-a0).powf(1.0 / 0.8), 0.0)]
            } else {
                vec![]
            },
            &ts,
        )?;
        let mut worst = 0.0f64;
        for (k, v) in (1..=10).zip(inv) {
            let i = k * (r.t.len() - 1) / 10;
            worst = worst.max((r.y[i] - v).abs() / v.abs());
        }
        out.push(PlantCheck {
            check: format!("simulated plant (8 kHz, controller off, unit step input), mu = 0.8, a0 = {a0}: y vs inverse Laplace transform at 10 instants to 0.5 s"),
            max_rel_diff: worst,
            tolerance: "1e-9 (exact under the zero-order hold; the inversion's quadrature error)".into(),
            passes: worst <= 1e-9,
        });
    }
    Ok(out)
}

/// Frequencies (rad/s) of the controller-gain table: 1e2, 1e4, the Nyquist frequency of 8 kHz
/// sampling (pi 8000), 1e6.
pub const CONTROLLER_OMEGAS: [f64; 4] = [1e2, 1e4, std::f64::consts::PI * 8000.0, 1e6];

fn controller_gains() -> Result<Vec<(Controller, Vec<f64>)>> {
    Controller::ALL
        .iter()
        .map(|&c| {
            let r = response(
                c,
                Object::Feedback,
                0.8,
                &Params::paper(),
                &CONTROLLER_OMEGAS,
            )?;
            Ok((
                c,
                r.magnitude_db
                    .iter()
                    .map(|db| 10f64.powf(db / 20.0))
                    .collect(),
            ))
        })
        .collect()
}

/// Range, scan points and bisections of the sampled-limit search.
const SAMPLED_RANGE: (f64, f64, usize, usize) = (100.0, 10_000.0, 21, 8);

fn sampled_limits() -> Result<Vec<crate::analysis::simulate::SampledLimit>> {
    use crate::analysis::simulate::{sampled_omega_o_limit, SimConfig};
    use rayon::prelude::*;
    let cases: Vec<(Controller, f64)> = [8000.0, 16000.0]
        .iter()
        .flat_map(|&fs| Controller::ALL.iter().map(move |&c| (c, fs)))
        .collect();
    cases
        .into_par_iter()
        .map(|(c, fs)| {
            let mut cfg = SimConfig::paper(c);
            cfg.fs = fs;
            cfg.t_end = 1.0;
            let (lo, hi, points, bisections) = SAMPLED_RANGE;
            sampled_omega_o_limit(&cfg, (lo, hi), points, bisections)
        })
        .collect()
}

fn observer_grid() -> Result<ObserverGrid> {
    let sys = crate::model::observer_alone(Controller::Ifadrc);
    let char_s = sys.characteristic();
    let mus: Vec<f64> = (1..=19).map(|k| k as f64 * 0.05).collect();
    let (lo, hi, n) = (1e-3f64, 1e6f64, 19usize);
    let betas = crate::math::grid::log_space(lo, hi, n);
    let mut grid = ObserverGrid {
        mus: mus.clone(),
        beta_range: (lo, hi, n),
        cases: 0,
        stable: 0,
        unstable: 0,
        marginal: 0,
        min_margin: (f64::INFINITY, String::new()),
    };
    for &mu in &mus {
        let order = Order::from_f64(mu, 100)?;
        let terms = char_s.substitute_w(order.p, order.q);
        let nominal = terms.last().map(|t| t.0).unwrap_or(0);
        for &beta1 in &betas {
            for &beta2 in &betas {
                let mut p = Params::paper();
                p.beta1 = beta1;
                p.beta2 = beta2;
                let values = p.values();
                let poly =
                    crate::SparsePoly::new(terms.iter().map(|(e, c)| (*e, c.eval_params(&values))));
                let a = analyze_polynomial(&poly, nominal, order.q, Method::Companion)?;
                grid.cases += 1;
                match a.verdict {
                    Verdict::Stable => grid.stable += 1,
                    Verdict::Unstable => grid.unstable += 1,
                    Verdict::Marginal => grid.marginal += 1,
                }
                if let Some(m) = a.margin {
                    if m < grid.min_margin.0 {
                        grid.min_margin = (
                            m,
                            format!("mu = {mu:.2}, beta1 = {beta1:.3e}, beta2 = {beta2:.3e}"),
                        );
                    }
                }
            }
        }
    }
    Ok(grid)
}

fn count_check() -> Result<CountCheck> {
    let mut check = CountCheck {
        loops: 0,
        agree: 0,
        undecided: 0,
        disagree: Vec::new(),
        max_relative_residual: 0.0,
    };
    let ks = [1.0, 10.0, 150.0, 1e3, 1e4];
    let oms = [1.0, 20.0, 400.0, 1e4];
    for c in Controller::ALL {
        for mu in ["0.5", "0.8", "0.73"] {
            let order = Order::parse(mu)?;
            let cp = CharPoly::derive(c, order);
            for a0 in [10.0, -10.0] {
                for &k in &ks {
                    for &om in &oms {
                        let p = Params::with_omega_o(a0, 1.0, 1.0, k, om);
                        // The degree-273 case exercises the fast path (Newton-polygon starts,
                        // Halley, Aberth, faer fallback); the others the companion eigenvalues.
                        let method = if order.q > 20 {
                            Method::Sparse
                        } else {
                            Method::Companion
                        };
                        let rep = crate::analysis::stability::analyze_with(&cp, &p, method)?;
                        let poly = cp.numeric(&p);
                        check.loops += 1;
                        for r in &rep.roots {
                            check.max_relative_residual = check
                                .max_relative_residual
                                .max(relative_residual(&poly, r.re, r.im));
                        }
                        match rep.unstable_count_winding {
                            None => check.undecided += 1,
                            Some(n) if n == rep.unstable_count_eig => check.agree += 1,
                            Some(n) => check.disagree.push(format!(
                                "{c} mu = {mu} a0 = {a0} K = {k} omega_o = {om}: eigenvalues {} vs argument principle {n}",
                                rep.unstable_count_eig
                            )),
                        }
                    }
                }
            }
        }
    }
    Ok(check)
}

// ---------------------------------------------------------------------------------------------
// Maps and boundaries.
// ---------------------------------------------------------------------------------------------

fn resample(axis: &Axis, n: usize) -> Axis {
    let spacing = match &axis.spacing {
        Spacing::Lin(a, b, _) => Spacing::Lin(*a, *b, n),
        Spacing::Log(a, b, _) => Spacing::Log(*a, *b, n),
        Spacing::Values(v) => Spacing::Values(
            (0..n.min(v.len()))
                .map(|k| v[k * (v.len() - 1) / (n.min(v.len()) - 1).max(1)])
                .collect(),
        ),
    };
    Axis {
        param: axis.param,
        spacing,
    }
}

fn spec_description(text: &str) -> String {
    text.lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| l.trim_start_matches('#').trim())
        .filter(|l| !l.starts_with("Run:") && !l.starts_with("cargo "))
        .collect::<Vec<_>>()
        .join(" ")
}

fn describe_axis(a: &Axis) -> String {
    match &a.spacing {
        Spacing::Lin(x, y, n) => format!("{} lin {x}..{y} ({n} points)", a.param.name()),
        Spacing::Log(x, y, n) => format!("{} log {x}..{y} ({n} points)", a.param.name()),
        Spacing::Values(v) => format!("{} in {v:?}", a.param.name()),
    }
}

/// A sweep spec read from `analysis/`: file stem, text, parsed (and resampled) spec.
struct LoadedSpec {
    name: String,
    text: String,
    spec: SweepSpec,
}

/// Read and check every spec before any work starts, so a bad file fails the run at once.
fn load_specs(opts: &ReportOptions) -> Result<Vec<LoadedSpec>> {
    let dir = &opts.analysis_dir;
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    let mut out = Vec::new();
    for path in paths {
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let mut spec = SweepSpec::from_toml(&text, &path.display().to_string())?;
        if let Some(n) = opts.map_points {
            spec.axes = spec.axes.iter().map(|a| resample(a, n)).collect();
        }
        spec.validate()?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        out.push(LoadedSpec { name, text, spec });
    }
    Ok(out)
}

fn run_maps(opts: &ReportOptions, specs: Vec<LoadedSpec>) -> Result<Vec<MapSummary>> {
    let mut out = Vec::new();
    for LoadedSpec { name, text, spec } in specs {
        let sweep_dir = opts.out.join("sweeps").join(&name);
        if sweep_dir.exists() {
            // Stale chunks of an earlier, different grid must not mix with this run.
            std::fs::remove_dir_all(&sweep_dir).map_err(|e| Error::io(&sweep_dir, e))?;
        }
        let summary = sweep::run(
            &spec,
            &RunOptions {
                out_dir: Some(sweep_dir.clone()),
                progress: opts.progress,
                ..RunOptions::default()
            },
        )?;
        let csv = summary
            .csv
            .ok_or_else(|| Error::Numerical(format!("sweep {name} did not complete")))?;
        let figures = if spec.has_maps() {
            crate::output::figures::sweep_maps(&spec, &csv, &sweep_dir)?
        } else {
            Vec::new()
        };
        // The chunks are the checkpoint of the run and the JSON repeats the CSV: the complete
        // table replaces both.
        let chunks = sweep_dir.join("chunks");
        if chunks.exists() {
            std::fs::remove_dir_all(&chunks).map_err(|e| Error::io(&chunks, e))?;
        }
        let json = sweep_dir.join("sweep.json");
        if json.exists() {
            std::fs::remove_file(&json).map_err(|e| Error::io(&json, e))?;
        }
        out.push(MapSummary {
            description: spec_description(&text),
            axes: spec
                .axes
                .iter()
                .map(describe_axis)
                .collect::<Vec<_>>()
                .join(" x "),
            rows: summary.total_rows,
            per_controller: map_counts(&spec, &csv),
            figures: prefixed(figures, &format!("sweeps/{name}"))
                .into_iter()
                .map(|f| FigureFiles {
                    id: format!("{name}/{}", f.id),
                    ..f
                })
                .collect(),
            csv: format!("sweeps/{name}/sweep.csv"),
            name,
        });
    }
    Ok(out)
}

fn map_counts(spec: &SweepSpec, csv: &str) -> Vec<MapCounts> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n);
    let (Some(ci), Some(vi)) = (col("controller"), col("verdict")) else {
        return Vec::new();
    };
    let mi = col("margin");
    let mut counts: Vec<MapCounts> = spec
        .controllers
        .iter()
        .map(|&c| MapCounts {
            controller: c,
            stable: 0,
            unstable: 0,
            marginal: 0,
            margin_range: (f64::INFINITY, f64::NEG_INFINITY),
        })
        .collect();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let Some(c) = counts.iter_mut().find(|c| c.controller.name() == f[ci]) else {
            continue;
        };
        match f[vi] {
            "stable" => c.stable += 1,
            "unstable" => c.unstable += 1,
            _ => c.marginal += 1,
        }
        if let Some(m) = mi.and_then(|i| f[i].parse::<f64>().ok()) {
            c.margin_range = (c.margin_range.0.min(m), c.margin_range.1.max(m));
        }
    }
    counts
}

fn boundary_lines(samples: usize) -> Result<Vec<BoundaryLine>> {
    let paper = Base::default();
    let unstable = Base {
        a0: -10.0,
        omega_o: 20.0,
        ..Base::default()
    };
    let lines: [(&str, Base, Param, f64, f64); 5] = [
        ("paper plant, omega_o = 400", paper, Param::K, 1e-2, 1e6),
        ("paper plant, K = 150", paper, Param::OmegaO, 1e-1, 1e6),
        ("paper gains, mu = 0.8", paper, Param::A0, -1000.0, 1000.0),
        (
            "1/(s^0.8 - 10), K = 150, omega_o = 20",
            unstable,
            Param::B,
            0.1,
            100.0,
        ),
        (
            "1/(s^mu - 10), K = 150, omega_o = 20, b = 1",
            unstable,
            Param::Mu,
            0.05,
            0.95,
        ),
    ];
    let mut out = Vec::new();
    for (at, base, param, from, to) in lines {
        let mut start = base;
        start.set(param, from);
        let (order, params) = start.resolve()?;
        for c in Controller::ALL {
            out.push(BoundaryLine {
                controller: c,
                at: at.into(),
                parameter: param.name().into(),
                range: (from, to),
                crossings: sweep::boundaries(c, &base, param, from, to, samples)?,
                verdict_at_start: analyze(c, order, &params)?.verdict,
            });
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Claims: each status follows from the numbers by the rule stated in its evidence.
// ---------------------------------------------------------------------------------------------

/// Deviation from `1/s` under which a compensated object counts as "an integrator" (1 dB, 5 deg:
/// within what a Bode plot at the paper's scale can show).
pub const INTEGRATOR_DB: f64 = 1.0;
/// See [`INTEGRATOR_DB`].
pub const INTEGRATOR_DEG: f64 = 5.0;

fn settle(m: &CurveMetrics) -> f64 {
    match m.metrics.settling_time {
        Some(t) if m.metrics.peak_abs < 10.0 => t,
        _ => f64::INFINITY,
    }
}

fn curve<'a>(r: &'a Report, figure: &str, label_part: &str) -> Option<&'a CurveMetrics> {
    r.step_metrics
        .iter()
        .find(|m| m.figure == figure && m.label.contains(label_part))
}

/// Relative spread `(max - min) / nominal` of the settling times of one reading of Fig. 12-14.
fn gain_spread(r: &Report, c: Controller, reading: &str, nominal: &str) -> f64 {
    let fig = match c {
        Controller::Iadrc => "fig12",
        Controller::Fadrc => "fig13",
        Controller::Ifadrc => "fig14",
    };
    let ts: Vec<f64> = r
        .step_metrics
        .iter()
        .filter(|m| m.figure == fig && m.label.contains(reading))
        .map(settle)
        .collect();
    let nominal = r
        .step_metrics
        .iter()
        .find(|m| m.figure == fig && m.label.contains(reading) && m.label.contains(nominal))
        .map(settle)
        .unwrap_or(f64::NAN);
    let (lo, hi) = ts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), t| {
            (l.min(*t), h.max(*t))
        });
    if hi.is_infinite() {
        f64::INFINITY
    } else {
        (hi - lo) / nominal
    }
}

fn ms(t: f64) -> String {
    if t.is_finite() {
        format!("{:.2} ms", t * 1e3)
    } else {
        "never (2 %)".into()
    }
}

fn claims(r: &Report) -> Vec<Claim> {
    let mut out = Vec::new();
    let mut push = |source: &str, statement: &str, status: ClaimStatus, evidence: String| {
        out.push(Claim {
            id: format!("C{}", out.len() + 1),
            source: source.into(),
            statement: statement.into(),
            status,
            evidence,
        });
    };
    // Printed formulas.
    for row in &r.audit {
        let status = if row.agrees {
            ClaimStatus::Confirmed
        } else {
            ClaimStatus::Contradicted
        };
        let evidence = if row.agrees {
            format!(
                "matches the derivation from the block equations (max relative difference {:.1e}){}",
                row.max_rel_diff,
                if row.note.is_empty() {
                    String::new()
                } else {
                    format!("; {}", row.note)
                }
            )
        } else {
            format!(
                "differs from the derivation by up to {:.2e} (relative) at {}; corrected form in Section 4",
                row.max_rel_diff, row.worst_at
            )
        };
        let section = match row.equation.as_str() {
            "eq. 15" => "Sec. III-B",
            "eq. 16" | "eq. 17" => "Sec. IV-A",
            "eq. 18" | "eq. 19" => "Sec. IV-B",
            _ => "Sec. IV-C",
        };
        push(
            &format!("{section}, {}", row.equation),
            &row.claim,
            status,
            evidence,
        );
    }
    // Theorem 1.
    let g = &r.observer_grid;
    push(
        "Sec. III-A, Theorem 1",
        "the IFESO is BIBO stable for all beta1 > 0, beta2 > 0 and mu in (0, 1)",
        if g.unstable > 0 {
            ClaimStatus::Contradicted
        } else if g.marginal == 0 {
            ClaimStatus::Confirmed
        } else {
            ClaimStatus::NotDecidable
        },
        format!(
            "characteristic polynomial s^(1+mu) + beta1 s + beta2 (derived from eq. 5) on {} points (mu = 0.05..0.95, beta1, beta2 = {:.0e}..{:.0e}, {} each, log): {} stable, {} unstable, {} marginal; smallest margin {:+.4} rad at {}. A grid, not a proof",
            g.cases, g.beta_range.0, g.beta_range.1, g.beta_range.2, g.stable, g.unstable, g.marginal, g.min_margin.0, g.min_margin.1
        ),
    );
    // Theorem 2 as a criterion: simulated behaviour agrees with the verdict.
    let agree = r.behaviour.iter().filter(|b| b.agrees).count();
    let counts_ok = r.count_check.disagree.is_empty();
    push(
        "Sec. III-B, Theorem 2",
        "the loop is BIBO stable when every root w_i of eq. 15 satisfies |arg w_i| > pi/(2q)",
        if agree == r.behaviour.len() && counts_ok {
            ClaimStatus::Confirmed
        } else {
            ClaimStatus::Contradicted
        },
        format!(
            "verdict vs 4 s simulations at 32 kHz: {agree} of {} loops behave as the verdict says (stable, unstable and near-boundary cases); eigenvalue and argument-principle root counts agree on {} of {} loops ({} undecided)",
            r.behaviour.len(),
            r.count_check.agree,
            r.count_check.loops,
            r.count_check.undecided
        ),
    );
    // Section V, Fig. 10.
    if let Some(ifadrc) = r
        .paper_roots
        .iter()
        .find(|s| s.controller == Controller::Ifadrc)
    {
        push(
            "Sec. V, Fig. 10",
            "at mu = 0.8, a0 = 10, b0 = b = 1, K = 150, omega_o = 400 all roots of eq. 15 lie in the stable region",
            if ifadrc.verdict == Verdict::Stable {
                ClaimStatus::Confirmed
            } else {
                ClaimStatus::Contradicted
            },
            format!(
                "{} roots, verdict {}, margin {:+.6} rad (certified: {}), {} roots in the sector by the argument principle",
                ifadrc.degree,
                ifadrc.verdict,
                ifadrc.margin.unwrap_or(f64::NAN),
                ifadrc.certified,
                ifadrc
                    .unstable_count_winding
                    .map(|n| n.to_string())
                    .unwrap_or_else(|| "?".into())
            ),
        );
    }
    // Fig. 4.
    let (ratio, at) = r.mse_min_ratio;
    let p100 = r.mse_points.iter().find(|p| p.omega == 100.0);
    push(
        "Sec. IV-C, Fig. 4",
        "the IFESO converts the plant into 1/s better than the IESO (e_ifo < e_io)",
        if ratio > 1.0 {
            ClaimStatus::Confirmed
        } else {
            ClaimStatus::Contradicted
        },
        format!(
            "e_io / e_ifo >= {ratio:.3} on all 401 frequencies 1e-2..1e6 rad/s (smallest at {at:.3e} rad/s){}",
            p100.map(|p| format!("; at 100 rad/s e_io = {:.3e}, e_ifo = {:.3e}", p.e_io, p.e_ifo))
                .unwrap_or_default()
        ),
    );
    // Fig. 5-7.
    for s in &r.family_spreads {
        let abs_less = s.ifo_absolute < s.io_absolute;
        let dec_less = s.ifo_decades < s.io_decades;
        push(
            &format!("Sec. IV-C, {}", s.figure.replace("fig", "Fig. ")),
            &format!("e_ifo varies less than e_io when {} changes", s.varied.split(' ').next().unwrap_or("")),
            match (abs_less, dec_less) {
                (true, true) => ClaimStatus::Confirmed,
                (false, false) => ClaimStatus::Contradicted,
                _ => ClaimStatus::NotDecidable,
            },
            format!(
                "{}, 1e-2..1e6 rad/s: largest spread across the family, absolute e_io {:.3e} vs e_ifo {:.3e}, in decades e_io {:.2} vs e_ifo {:.2}{}",
                s.varied, s.io_absolute, s.ifo_absolute, s.io_decades, s.ifo_decades,
                if abs_less != dec_less { " (the two measures disagree: e_ifo is tiny but moves by more decades)" } else { "" }
            ),
        );
    }
    // Fig. 8-9.
    let dev = |c: Controller, mu: f64| {
        r.bode_deviations
            .iter()
            .find(|d| d.controller == c && d.mu == mu)
    };
    if let (Some(io6), Some(io9), Some(ifo6), Some(ifo9)) = (
        dev(Controller::Iadrc, 0.6),
        dev(Controller::Iadrc, 0.9),
        dev(Controller::Ifadrc, 0.6),
        dev(Controller::Ifadrc, 0.9),
    ) {
        let fits = |d: &BodeDeviation| d.max_db <= INTEGRATOR_DB && d.max_deg <= INTEGRATOR_DEG;
        let ifo_fits = fits(ifo6) && fits(ifo9);
        let io_fits = fits(io6) || fits(io9);
        push(
            "Sec. IV-C, Fig. 8-9",
            "G_ifo equals 1/s over the whole band, G_io does not",
            match (ifo_fits, io_fits) {
                (true, false) => ClaimStatus::Confirmed,
                _ => ClaimStatus::Contradicted,
            },
            format!(
                "largest deviation from 1/s over 1e-2..1e6 rad/s (a0 = 10, omega_o = 1600): G_ifo {:.3} dB / {:.2} deg (mu = 0.6), {:.3} dB / {:.2} deg (mu = 0.9); G_io {:.2} dB / {:.1} deg (mu = 0.6), {:.2} dB / {:.1} deg (mu = 0.9); rule: within {INTEGRATOR_DB} dB and {INTEGRATOR_DEG} deg. The paper's Fig. 8 and 9 use different mu (0.6 and 0.9); both are shown here for both objects",
                ifo6.max_db, ifo6.max_deg, ifo9.max_db, ifo9.max_deg, io6.max_db, io6.max_deg, io9.max_db, io9.max_deg
            ),
        );
    }
    let h = &r.high_band_mu_spread;
    push(
        "Sec. IV-C, after Fig. 9",
        "as mu changes, the IESO's high-frequency estimation varies greatly while the IFESO's stays unchanged",
        if h.ifo_absolute < 0.01 * h.io_absolute && h.ifo_absolute < 1e-3 {
            ClaimStatus::Confirmed
        } else {
            ClaimStatus::Contradicted
        },
        format!(
            "mu in {{0.2, 0.4, 0.6, 0.8}}, 1e4..1e6 rad/s: spread of e_io {:.3e} (absolute), {:.2} decades; of e_ifo {:.3e}, {:.2} decades; rule: e_ifo spread below 1e-3 and below 1 % of e_io's",
            h.io_absolute, h.io_decades, h.ifo_absolute, h.ifo_decades
        ),
    );
    // Fig. 11.
    let gl: Vec<Option<&CurveMetrics>> = ["IADRC", "FADRC", "IFADRC"]
        .iter()
        .map(|n| curve(r, "fig11", &format!(": {n}")))
        .collect();
    if let [Some(io), Some(fo), Some(ifo)] = gl[..] {
        let best = settle(ifo) < settle(io) && settle(ifo) < settle(fo);
        push(
            "Sec. V, Fig. 11 (Grünwald–Letnikov at 8 kHz)",
            "the IFADRC has a better step response than the IADRC and the FADRC",
            if best {
                ClaimStatus::Confirmed
            } else {
                ClaimStatus::Contradicted
            },
            format!(
                "2 % settling time IFADRC {}, IADRC {}, FADRC {}; overshoot {:.2} / {:.2} / {:.2} %; steady-state error {:.1e} / {:.1e} / {:.1e}; rule: shortest settling time",
                ms(settle(ifo)), ms(settle(io)), ms(settle(fo)),
                ifo.metrics.overshoot_percent, io.metrics.overshoot_percent, fo.metrics.overshoot_percent,
                ifo.metrics.steady_state_error, io.metrics.steady_state_error, fo.metrics.steady_state_error
            ),
        );
    }
    let cfe: Vec<Option<&CurveMetrics>> = ["IADRC", "FADRC", "IFADRC"]
        .iter()
        .map(|n| curve(r, "fig11_cfe5", &format!(": {n}")))
        .collect();
    if let [Some(io), Some(fo), Some(ifo)] = cfe[..] {
        let best = settle(ifo) < settle(io) && settle(ifo) < settle(fo);
        push(
            "Sec. V, Fig. 11 (the paper's 'discrete order 5')",
            "the same, with the discretisation the paper names",
            if best {
                ClaimStatus::Confirmed
            } else {
                ClaimStatus::NotDecidable
            },
            format!(
                "the paper does not define 'discrete order 5'; read as the order-5 CFE of the Tustin operator at 8 kHz: IFADRC settling {} (peak |y| {:.2e}), IADRC {}, FADRC {} (steady-state error {:.1e}). If that is the paper's discretisation its Fig. 11 cannot be reproduced; under Grünwald–Letnikov (claim above) it can",
                ms(settle(ifo)), ifo.metrics.peak_abs, ms(settle(io)), ms(settle(fo)), fo.metrics.steady_state_error
            ),
        );
    }
    // Fig. 12-14.
    let spreads: Vec<(Controller, f64, f64)> = Controller::ALL
        .iter()
        .map(|&c| {
            (
                c,
                gain_spread(r, c, "plant gain", "b0 = 1 "),
                gain_spread(r, c, "controller gain", "K = 150"),
            )
        })
        .collect();
    let [(_, io_b, io_k), (_, fo_b, fo_k), (_, ifo_b, ifo_k)] = spreads[..] else {
        return out;
    };
    let pct = |x: f64| {
        if x.is_finite() {
            format!("{:.0} %", 100.0 * x)
        } else {
            "unbounded (a curve never settles)".into()
        }
    };
    let evidence = format!(
        "relative spread (max - min) / nominal of the 2 % settling time: b0 in {{0.5, 1, 2}} with b = 1 held: IADRC {}, FADRC {}, IFADRC {}; K in {{75, 150, 300}}: IADRC {}, FADRC {}, IFADRC {}",
        pct(io_b), pct(fo_b), pct(ifo_b), pct(io_k), pct(fo_k), pct(ifo_k)
    );
    let iadrc_worse = io_b > fo_b.max(ifo_b) && io_k > fo_k.max(ifo_k);
    let iadrc_better = io_b <= fo_b.min(ifo_b) || io_k <= fo_k.min(ifo_k);
    push(
        "Sec. V, Fig. 12-14; Sec. VI",
        "the FADRC and the IFADRC are robust to loop gain variation (the IADRC, by contrast, is not)",
        if iadrc_worse {
            ClaimStatus::Confirmed
        } else if iadrc_better {
            ClaimStatus::Contradicted
        } else {
            ClaimStatus::NotDecidable
        },
        format!("{evidence}; rule: confirmed if the IADRC's spread exceeds both others' under both readings, contradicted if it is the smallest under either. 'Loop gain' is not defined in the paper; both readings are shown"),
    );
    push(
        "Abstract, Sec. I, Sec. VI",
        "the IFADRC is more robust than the IADRC",
        if ifo_b < io_b && ifo_k < io_k {
            ClaimStatus::Confirmed
        } else if ifo_b >= io_b && ifo_k >= io_k {
            ClaimStatus::Contradicted
        } else {
            ClaimStatus::NotDecidable
        },
        format!("{evidence}; rule: smaller spread under both readings"),
    );
    out
}
