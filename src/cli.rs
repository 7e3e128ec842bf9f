//! Command-line interface: argument parsing and output formatting only; all work is in the library.

use crate::charpoly::{validate_omega_o, CharPoly, Params};
use crate::error::{Error, Result};
use crate::fractional::FracMethod;
use crate::frequency::{self, Grid, Object, Target};
use crate::model::Controller;
use crate::order::{Order, DEFAULT_Q_MAX};
use crate::plot::{csv_string, Drawable, Figure, Panel, Series};
use crate::roots::Method;
use crate::simulate::{Disturbance, SimConfig};
use crate::stability::{self, StabilityReport};
use crate::sweep::{self, Axis, Base, Param, RunOptions, Shard, SweepSpec, UncertaintyBox};
use clap::{Parser, Subcommand, ValueEnum};
use serde_json::json;
use std::ffi::OsString;
use std::path::PathBuf;

/// foadrc: stability and frequency analysis of fractional-order ADRC.
#[derive(Debug, Parser)]
#[command(name = "foadrc", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// For people.
    Text,
    /// For programs.
    Json,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the closed-loop characteristic polynomial in w = s^(1/q) with symbolic coefficients.
    Derive {
        /// Controller: iadrc, fadrc or ifadrc.
        #[arg(long, value_parser = parse_controller)]
        controller: Controller,
        /// Fractional order of the plant, decimal (0.8) or fraction (4/5).
        #[arg(long, default_value = "0.8")]
        mu: String,
        /// Bound on the denominator q of the rational approximation of mu.
        #[arg(long, default_value_t = DEFAULT_Q_MAX)]
        q_max: u32,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Roots of the characteristic polynomial, Matignon verdict and margin, poles in s.
    Stability {
        /// Controller: iadrc, fadrc or ifadrc.
        #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
        controller: Controller,
        #[command(flatten)]
        loop_args: LoopArgs,
        /// Root finder: companion (faer eigenvalues, the reference) or sparse (fast path).
        #[arg(long, value_enum, default_value_t = RootMethod::Companion)]
        method: RootMethod,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Frequency response (magnitude in dB, unwrapped phase in degrees) of a derived transfer function.
    Bode {
        /// Controller: iadrc, fadrc or ifadrc.
        #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
        controller: Controller,
        /// plant, compensated (Y/U0), closed-loop (Y/V), disturbance (Y/W) or observer-<z1|z2|qhat>-<y|u>.
        #[arg(long, default_value = "compensated")]
        object: String,
        #[command(flatten)]
        loop_args: LoopArgs,
        #[command(flatten)]
        grid: GridArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t = TableFormat::Text)]
        format: TableFormat,
        #[command(flatten)]
        pictures: PictureArgs,
    },
    /// Mismatch Delta = 1 - j w G_o(j w) of the compensated object against 1/s and its MSE |Delta|^2.
    Mse {
        /// Controller: iadrc, fadrc or ifadrc.
        #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
        controller: Controller,
        /// Target: integrator (1/s, eq. 20) or fractional (1/s^mu, FADRC's own target).
        #[arg(long, value_enum, default_value_t = TargetArg::Integrator)]
        target: TargetArg,
        #[command(flatten)]
        loop_args: LoopArgs,
        #[command(flatten)]
        grid: GridArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t = TableFormat::Text)]
        format: TableFormat,
        #[command(flatten)]
        pictures: PictureArgs,
    },
    /// Audit the paper's printed closed forms (eq. 15-19, 22-25) against the derivation.
    Audit {
        /// Output format (text is a Markdown table).
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Sweep parameters into a stability table (and maps for two axes), in parallel and in chunks.
    Sweep {
        /// A TOML sweep spec (see analysis/); flags below override or extend it.
        spec: Option<PathBuf>,
        /// Controllers (repeat or comma-separate; default: the spec's, else all three).
        #[arg(long, value_delimiter = ',', value_parser = parse_controller)]
        controller: Vec<Controller>,
        /// An axis: NAME=lin:FROM:TO:N, NAME=log:FROM:TO:N or NAME=V1,V2,... (NAME: mu a0 b0 b K omega_o).
        #[arg(long, allow_hyphen_values = true)]
        axis: Vec<String>,
        #[command(flatten)]
        base: BaseArgs,
        /// Output directory (chunks, spec.json, sweep.csv, sweep.json, maps). Without it the table goes to stdout.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Table format on stdout.
        #[arg(long, value_enum, default_value_t = SweepFormat::Csv)]
        format: SweepFormat,
        /// Keep the chunks already in --out and compute only the missing ones.
        #[arg(long)]
        resume: bool,
        /// Compute only shard i of n (0-based, i/n); default from SLURM_ARRAY_TASK_ID/COUNT if set.
        #[arg(long)]
        shard: Option<String>,
        /// Worker threads (0: all cores).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Rows per chunk.
        #[arg(long)]
        chunk_size: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Join shard directories of one sweep into the table an unsharded run gives.
    Merge {
        /// Shard directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Critical values of one parameter: every change of verdict, bisected to 1e-9 relative.
    Boundary {
        /// Controller: iadrc, fadrc or ifadrc.
        #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
        controller: Controller,
        /// The parameter to vary: mu a0 b0 b K omega_o.
        #[arg(long)]
        vary: String,
        /// Lower end of the search interval.
        #[arg(long, allow_negative_numbers = true)]
        from: f64,
        /// Upper end of the search interval.
        #[arg(long, allow_negative_numbers = true)]
        to: f64,
        /// Initial samples of the interval (crossings closer than a sample step can be missed).
        #[arg(long, default_value_t = 400)]
        samples: usize,
        #[command(flatten)]
        base: BaseArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Choose K and omega_o maximising the worst-case margin over an uncertainty box.
    Tune {
        /// Controller: iadrc, fadrc or ifadrc.
        #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
        controller: Controller,
        /// An uncertain parameter: NAME=LO:HI (NAME: mu a0 b0 b), e.g. b0=0.5:2 (repeatable).
        #[arg(long = "uncertain", allow_hyphen_values = true)]
        uncertain: Vec<String>,
        /// Points per uncertain range (corners always included).
        #[arg(long, default_value_t = 3)]
        box_points: usize,
        /// Search range of K, LO:HI.
        #[arg(long, default_value = "1:1000")]
        k_range: String,
        /// Search range of omega_o, LO:HI.
        #[arg(long, default_value = "1:10000")]
        omega_o_range: String,
        /// Grid points per design axis (log spaced) before the local refinement.
        #[arg(long, default_value_t = 24)]
        grid: usize,
        /// omega_o at which to report the stable K range (default: the best omega_o).
        #[arg(long = "at-omega-o")]
        at_omega_o: Option<f64>,
        #[command(flatten)]
        base: BaseArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// The main job: reproduce the paper and its verification as a Markdown report with figures.
    Report {
        /// Output directory (README.md, report.json, figures/, sweeps/).
        #[arg(long, default_value = "reports")]
        out: PathBuf,
        /// Directory of the sweep specs (*.toml) to run.
        #[arg(long, default_value = "analysis")]
        analysis: PathBuf,
        /// Resample every sweep axis to this many points (quick runs; default: the specs' grids).
        #[arg(long)]
        map_points: Option<usize>,
        /// Samples along each boundary line before bisection.
        #[arg(long, default_value_t = 400)]
        boundary_samples: usize,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
    },
    /// Write the paper's figures (Fig. 4-9 frequency domain, Fig. 10 roots, Fig. 11-14 time domain) as CSV, PNG, SVG.
    Figures {
        /// Output directory.
        #[arg(long, default_value = "reports/figures")]
        out: PathBuf,
        /// Which figures.
        #[arg(long, value_enum, default_value_t = FigureSet::All)]
        only: FigureSet,
    },
    /// Step response of the sampled loop (exact plant, discrete controller), or of the continuous loop.
    Simulate {
        /// Controller: iadrc, fadrc or ifadrc.
        #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
        controller: Controller,
        #[command(flatten)]
        loop_args: LoopArgs,
        /// Horizon (s).
        #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
        t_end: f64,
        /// Sampling rate (Hz).
        #[arg(long, default_value_t = 8000.0, allow_negative_numbers = true)]
        fs: f64,
        /// Approximation of s^mu in the controller.
        #[arg(long, value_enum, default_value_t = MethodArg::Gl)]
        method: MethodArg,
        /// Order: Oustaloup N (2N+1 sections) or CFE n.
        #[arg(long, default_value_t = 5)]
        order: usize,
        /// Oustaloup band lo:hi in rad/s.
        #[arg(long, default_value = "1e-2:1e5")]
        band: String,
        /// Disturbance: none, step:T0:AMP, sine:AMP:OMEGA or file:PATH.
        #[arg(long, default_value = "none")]
        disturbance: String,
        /// Reference step amplitude.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        reference: f64,
        /// The continuous-time closed loop alone (numerical inverse Laplace transform of Y/V), on the same grid.
        #[arg(long)]
        continuous: bool,
        /// Output format.
        #[arg(long, value_enum, default_value_t = SweepFormat::Json)]
        format: SweepFormat,
        #[command(flatten)]
        pictures: PictureArgs,
    },
}

/// Figure sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FigureSet {
    /// Fig. 4-14.
    All,
    /// Fig. 4-9.
    Frequency,
    /// Fig. 10: the roots at the paper's parameters and the root locus over K.
    Roots,
    /// Fig. 11-14.
    Time,
}

/// Fractional-operator approximation on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Grünwald–Letnikov, full memory.
    Gl,
    /// Oustaloup (order N, band).
    Oustaloup,
    /// CFE of the Tustin operator (order n).
    Cfe,
}

/// Sweep table format on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SweepFormat {
    /// CSV with a header line.
    Csv,
    /// JSON array of row objects.
    Json,
}

/// Optional parameter flags (override a spec's base; unset ones keep it).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct BaseArgs {
    /// Fractional order mu.
    #[arg(long)]
    pub mu: Option<String>,
    /// a0.
    #[arg(long, allow_negative_numbers = true)]
    pub a0: Option<f64>,
    /// b0.
    #[arg(long, allow_negative_numbers = true)]
    pub b0: Option<f64>,
    /// b (default: b0).
    #[arg(long, allow_negative_numbers = true)]
    pub b: Option<f64>,
    /// K.
    #[arg(long = "k", alias = "K", allow_negative_numbers = true)]
    pub k: Option<f64>,
    /// omega_o (rad/s).
    #[arg(long = "omega-o", alias = "omega_o", allow_negative_numbers = true)]
    pub omega_o: Option<f64>,
    /// Bound on q.
    #[arg(long)]
    pub q_max: Option<u32>,
}

impl BaseArgs {
    /// Apply the given flags to `base` and validate.
    pub fn apply(&self, mut base: Base) -> Result<Base> {
        if let Some(m) = &self.mu {
            base.mu = Order::parse_with_bound(m, self.q_max.unwrap_or(base.q_max))?.mu;
        }
        for (v, slot) in [
            (self.a0, &mut base.a0),
            (self.b0, &mut base.b0),
            (self.k, &mut base.k),
            (self.omega_o, &mut base.omega_o),
        ] {
            if let Some(v) = v {
                *slot = v;
            }
        }
        if self.b.is_some() {
            base.b = self.b;
        }
        if let Some(q) = self.q_max {
            base.q_max = q;
        }
        base.resolve()?;
        Ok(base)
    }
}

fn range_arg(name: &'static str, text: &str) -> Result<(f64, f64)> {
    let bad = || Error::invalid(name, text, "LO:HI with finite numbers");
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    Ok((
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ))
}

/// Tabular output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    /// Aligned columns.
    Text,
    /// JSON object of arrays.
    Json,
    /// CSV with a header line.
    Csv,
}

/// Mismatch target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TargetArg {
    /// 1/s.
    Integrator,
    /// 1/s^mu.
    Fractional,
}

/// Picture files to draw besides the table.
#[derive(Debug, Clone, clap::Args)]
pub struct PictureArgs {
    /// Also draw the result as PNG.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Also draw the result as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

impl PictureArgs {
    fn draw(&self, figure: &Figure) -> Result<()> {
        if let Some(p) = &self.png {
            figure.write_png(p)?;
        }
        if let Some(p) = &self.svg {
            figure.write_svg(p)?;
        }
        Ok(())
    }
}

/// Frequency grid flags.
#[derive(Debug, Clone, clap::Args)]
pub struct GridArgs {
    /// Frequencies in rad/s: lo:hi:n (logarithmic) or a comma-separated list (default: two
    /// decades beyond the loop's characteristic frequencies).
    #[arg(long)]
    pub omega: Option<String>,
}

impl GridArgs {
    fn points(&self, params: &Params, mu: f64) -> Result<Vec<f64>> {
        Ok(match &self.omega {
            Some(text) => Grid::parse(text)?.points(),
            None => Grid::default_for(params, mu).points(),
        })
    }
}

/// Root finder choice on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RootMethod {
    /// Companion-matrix eigenvalues with faer.
    Companion,
    /// Newton-polygon + Newton/Aberth on the sparse polynomial.
    Sparse,
}

/// Plant and controller parameters shared by the analysis commands (defaults: Section V).
#[derive(Debug, Clone, clap::Args)]
pub struct LoopArgs {
    /// Fractional order of the plant, decimal (0.8) or fraction (4/5).
    #[arg(long, default_value = "0.8")]
    pub mu: String,
    /// Plant pole parameter a0 in b0/(s^mu + a0).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub a0: f64,
    /// Plant gain b0.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub b0: f64,
    /// Controller's gain estimate b (default: b0).
    #[arg(long, allow_negative_numbers = true)]
    pub b: Option<f64>,
    /// Proportional gain K.
    #[arg(
        long = "k",
        alias = "K",
        default_value_t = 150.0,
        allow_negative_numbers = true
    )]
    pub k: f64,
    /// Observer bandwidth omega_o in rad/s (beta1 = 2 omega_o, beta2 = omega_o^2).
    #[arg(
        long = "omega-o",
        alias = "omega_o",
        default_value_t = 400.0,
        allow_negative_numbers = true
    )]
    pub omega_o: f64,
    /// Observer gain beta1 (overrides 2 omega_o).
    #[arg(long, allow_negative_numbers = true)]
    pub beta1: Option<f64>,
    /// Observer gain beta2 (overrides omega_o^2).
    #[arg(long, allow_negative_numbers = true)]
    pub beta2: Option<f64>,
    /// Bound on the denominator q of the rational approximation of mu.
    #[arg(long, default_value_t = DEFAULT_Q_MAX)]
    pub q_max: u32,
}

impl LoopArgs {
    /// The validated order and parameters.
    pub fn resolve(&self) -> Result<(Order, Params)> {
        let order = Order::parse_with_bound(&self.mu, self.q_max)?;
        let omega_o = if self.beta1.is_some() && self.beta2.is_some() {
            self.omega_o
        } else {
            validate_omega_o(self.omega_o)?
        };
        let mut params =
            Params::with_omega_o(self.a0, self.b0, self.b.unwrap_or(self.b0), self.k, omega_o);
        if let Some(b1) = self.beta1 {
            params.beta1 = b1;
        }
        if let Some(b2) = self.beta2 {
            params.beta2 = b2;
        }
        params.validate()?;
        Ok((order, params))
    }
}

fn parse_controller(s: &str) -> std::result::Result<Controller, String> {
    s.parse::<Controller>().map_err(|e| e.to_string())
}

/// Run the CLI with the given arguments; returns the process exit code.
pub fn run(args: impl IntoIterator<Item = OsString>) -> i32 {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match execute(cli) {
        Ok(out) => {
            print!("{out}");
            0
        }
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}

fn execute(cli: Cli) -> Result<String> {
    match cli.command {
        Command::Derive {
            controller,
            mu,
            q_max,
            format,
        } => derive(controller, &mu, q_max, format),
        Command::Stability {
            controller,
            loop_args,
            method,
            format,
        } => {
            let (order, params) = loop_args.resolve()?;
            let method = match method {
                RootMethod::Companion => Method::Companion,
                RootMethod::Sparse => Method::Sparse,
            };
            let cp = CharPoly::derive(controller, order);
            let report = stability::analyze_with(&cp, &params, method)?;
            Ok(match format {
                Format::Json => to_json(&report)?,
                Format::Text => stability_text(&report),
            })
        }
        Command::Bode {
            controller,
            object,
            loop_args,
            grid,
            format,
            pictures,
        } => {
            let object: Object = object.parse()?;
            let (order, params) = loop_args.resolve()?;
            let omega = grid.points(&params, order.mu)?;
            let r = frequency::response(controller, object, order.mu, &params, &omega)?;
            let title = format!(
                "{} {}, mu = {}",
                controller.name().to_uppercase(),
                object_name(&object),
                order.mu
            );
            let mag = Panel {
                title,
                x_label: "omega (rad/s)".into(),
                y_label: "magnitude (dB)".into(),
                log_x: true,
                series: vec![Series::new("", omega.clone(), r.magnitude_db.clone())],
                ..Panel::default()
            };
            let phase = Panel {
                x_label: "omega (rad/s)".into(),
                y_label: "phase (deg)".into(),
                log_x: true,
                series: vec![Series::new("", omega.clone(), r.phase_deg.clone())],
                ..Panel::default()
            };
            pictures.draw(&Figure {
                panels: vec![mag, phase],
                width: 1000,
                height: 900,
            })?;
            columns_out(
                format,
                &["omega", "magnitude_db", "phase_deg"],
                &[&r.omega, &r.magnitude_db, &r.phase_deg],
            )
        }
        Command::Mse {
            controller,
            target,
            loop_args,
            grid,
            format,
            pictures,
        } => {
            let (order, params) = loop_args.resolve()?;
            let omega = grid.points(&params, order.mu)?;
            let target = match target {
                TargetArg::Integrator => Target::Integrator,
                TargetArg::Fractional => Target::FractionalIntegrator,
            };
            let m = frequency::mismatch(controller, order.mu, &params, &omega, target)?;
            let panel = Panel {
                title: format!(
                    "{} MSE |Delta|^2, mu = {}",
                    controller.name().to_uppercase(),
                    order.mu
                ),
                x_label: "omega (rad/s)".into(),
                y_label: "e = |Delta|^2".into(),
                log_x: true,
                log_y: true,
                series: vec![Series::new("", omega.clone(), m.mse.clone())],
            };
            pictures.draw(&Figure {
                panels: vec![panel],
                width: 1000,
                height: 650,
            })?;
            columns_out(
                format,
                &["omega", "delta_re", "delta_im", "mse"],
                &[&m.omega, &m.delta_re, &m.delta_im, &m.mse],
            )
        }
        Command::Audit { format } => {
            let rows = crate::audit::run();
            Ok(match format {
                Format::Json => to_json(&rows)?,
                Format::Text => crate::audit::to_markdown(&rows),
            })
        }
        Command::Sweep {
            spec,
            controller,
            axis,
            base,
            out,
            format,
            resume,
            shard,
            threads,
            chunk_size,
            quiet,
        } => {
            let mut sp = match &spec {
                Some(path) => {
                    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
                        path: path.display().to_string(),
                        reason: e.to_string(),
                    })?;
                    SweepSpec::from_toml(&text, &path.display().to_string())?
                }
                None => SweepSpec::new(Base::default()),
            };
            sp.base = base.apply(sp.base)?;
            if !controller.is_empty() {
                sp.controllers = controller;
            }
            for a in &axis {
                let a = Axis::parse(a)?;
                sp.axes.retain(|b| b.param != a.param);
                sp.axes.push(a);
            }
            if let Some(c) = chunk_size {
                sp.chunk_size = c;
            }
            sp.validate()?;
            let shard = match shard {
                Some(t) => Shard::parse(&t)?,
                None => Shard::from_slurm(|k| std::env::var(k).ok())?.unwrap_or(Shard::ALL),
            };
            if shard != Shard::ALL && out.is_none() {
                return Err(Error::invalid(
                    "shard",
                    format!("{}/{}", shard.index, shard.count),
                    "a sharded sweep needs --out DIR (merge the shard directories afterwards)",
                ));
            }
            if resume && out.is_none() {
                return Err(Error::invalid(
                    "resume",
                    "--resume",
                    "an --out DIR holding the earlier run",
                ));
            }
            let opts = RunOptions {
                out_dir: out.clone(),
                shard,
                resume,
                threads,
                progress: !quiet,
                max_chunks: None,
            };
            let summary = sweep::run(&sp, &opts)?;
            if let (Some(dir), Some(csv)) = (&out, &summary.csv) {
                if sp.has_maps() {
                    crate::figures::sweep_maps(&sp, csv, dir)?;
                }
            }
            match (&out, summary.csv) {
                (None, Some(csv)) => Ok(match format {
                    SweepFormat::Csv => csv,
                    SweepFormat::Json => sweep::csv_to_json(&csv),
                }),
                (Some(dir), csv) => Ok(format!(
                    "{} rows in {} chunks: {} computed now, {} kept from before; {}\n",
                    summary.total_rows,
                    summary.chunks,
                    summary.computed_chunks,
                    summary.reused_chunks,
                    if csv.is_some() {
                        format!("table {}", dir.join("sweep.csv").display())
                    } else {
                        "incomplete (other shards pending: foadrc merge)".into()
                    }
                )),
                (None, None) => Err(Error::Numerical("sweep incomplete".into())),
            }
        }
        Command::Merge { dirs, out } => {
            let summary = sweep::merge(&dirs, &out)?;
            let spec_text =
                std::fs::read_to_string(out.join("spec.json")).map_err(|e| Error::Io {
                    path: out.display().to_string(),
                    reason: e.to_string(),
                })?;
            let sp: SweepSpec =
                serde_json::from_str(&spec_text).map_err(|e| Error::Numerical(e.to_string()))?;
            if let Some(csv) = &summary.csv {
                if sp.has_maps() {
                    crate::figures::sweep_maps(&sp, csv, &out)?;
                }
            }
            Ok(format!(
                "{} rows from {} chunks -> {}\n",
                summary.total_rows,
                summary.chunks,
                out.join("sweep.csv").display()
            ))
        }
        Command::Boundary {
            controller,
            vary,
            from,
            to,
            samples,
            base,
            format,
        } => {
            let param: Param = vary.parse()?;
            let b = base.apply(Base::default())?;
            let crossings = sweep::boundaries(controller, &b, param, from, to, samples)?;
            Ok(match format {
                Format::Json => {
                    let first = crossings.first();
                    to_json(&json!({
                        "parameter": param.name(),
                        "critical": first.map(|c| c.critical),
                        "lower": first.map(|c| c.lower),
                        "upper": first.map(|c| c.upper),
                        "verdict_below": first.map(|c| c.verdict_below),
                        "verdict_above": first.map(|c| c.verdict_above),
                        "crossings": crossings,
                    }))?
                }
                Format::Text => {
                    if crossings.is_empty() {
                        format!(
                            "no change of stability for {} in [{from}, {to}] ({samples} samples)\n",
                            param.name()
                        )
                    } else {
                        crossings
                            .iter()
                            .map(|c| format!("{} = {:.12e} (bracket [{:.12e}, {:.12e}]): {} below, {} above\n", c.parameter, c.critical, c.lower, c.upper, c.verdict_below, c.verdict_above))
                            .collect()
                    }
                }
            })
        }
        Command::Tune {
            controller,
            uncertain,
            box_points,
            k_range,
            omega_o_range,
            grid,
            at_omega_o,
            base,
            format,
        } => {
            let b = base.apply(Base::default())?;
            let mut ranges = Vec::new();
            for u in &uncertain {
                let (name, r) = u
                    .split_once('=')
                    .ok_or_else(|| Error::invalid("uncertain", u, "NAME=LO:HI, e.g. b0=0.5:2"))?;
                let p: Param = name.parse()?;
                if matches!(p, Param::K | Param::OmegaO) {
                    return Err(Error::invalid("uncertain", u, "a plant or model parameter (mu a0 b0 b); K and omega_o are the design variables"));
                }
                let (lo, hi) = range_arg("uncertain", r)?;
                ranges.push((p, lo, hi));
            }
            if box_points < 2 {
                return Err(Error::invalid(
                    "box_points",
                    box_points,
                    "at least 2 (the corners)",
                ));
            }
            let ub = UncertaintyBox {
                ranges,
                points: box_points,
            };
            let t = sweep::tune(
                controller,
                &b,
                &ub,
                range_arg("k_range", &k_range)?,
                range_arg("omega_o_range", &omega_o_range)?,
                grid,
                at_omega_o,
            )?;
            Ok(match format {
                Format::Json => to_json(&t)?,
                Format::Text => {
                    let w = &t.best.worst_point;
                    let mut s = format!(
                        "{}: best K = {:.6}, omega_o = {:.6} rad/s, worst-case margin {:+.6e} rad ({} at mu = {}, a0 = {}, b0 = {}, b = {})\n",
                        controller.name().to_uppercase(), t.best.k, t.best.omega_o, t.best.worst_margin, t.best.worst_verdict, w.mu, w.a0, w.b0, w.b.unwrap_or(w.b0)
                    );
                    s.push_str(&format!(
                        "stable K over the whole box at omega_o = {}:",
                        t.omega_o_for_k_range
                    ));
                    if t.stable_k_ranges.is_empty() {
                        s.push_str(" none in the search range");
                    }
                    for (lo, hi) in &t.stable_k_ranges {
                        s.push_str(&format!(" [{lo:.6}, {hi:.6}]"));
                    }
                    s.push_str(&format!("\n({} verdicts)\n", t.evaluations));
                    s
                }
            })
        }
        Command::Report {
            out,
            analysis,
            map_points,
            boundary_samples,
            quiet,
        } => {
            let opts = crate::report::ReportOptions {
                out: out.clone(),
                analysis_dir: analysis,
                map_points,
                boundary_samples,
                progress: !quiet,
            };
            let report = crate::report::build(&opts)?;
            let mut text = format!(
                "{}: {} claims, {} figures\n",
                out.join("README.md").display(),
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
        Command::Figures { out, only } => {
            let mut files = Vec::new();
            let mut text = String::new();
            if matches!(only, FigureSet::All | FigureSet::Frequency) {
                files.extend(crate::figures::frequency_figures(&out)?);
            }
            if matches!(only, FigureSet::All | FigureSet::Roots) {
                files.extend(crate::figures::root_figures(&out)?);
            }
            if matches!(only, FigureSet::All | FigureSet::Time) {
                let (f, metrics) = crate::figures::time_figures(&out)?;
                files.extend(f);
                text.push_str(&format!(
                    "{:<12} {:<58} {:>10} {:>10} {:>11} {:>10}\n",
                    "figure", "curve", "rise (s)", "settle (s)", "overshoot %", "ss error"
                ));
                let opt =
                    |v: Option<f64>| v.map(|x| format!("{x:.5}")).unwrap_or_else(|| "-".into());
                for m in &metrics {
                    text.push_str(&format!(
                        "{:<12} {:<58} {:>10} {:>10} {:>11} {:>10.2e}\n",
                        m.figure,
                        m.label,
                        opt(m.metrics.rise_time),
                        opt(m.metrics.settling_time),
                        if m.metrics.peak_abs > 10.0 {
                            "diverges".to_string()
                        } else {
                            format!("{:.3}", m.metrics.overshoot_percent)
                        },
                        m.metrics.steady_state_error
                    ));
                }
            }
            if matches!(only, FigureSet::All | FigureSet::Time) {
                text.push_str(
                    "\nsampled (GL) vs continuous closed loop, max |y - y_c| over 40 ms:\n",
                );
                for r in crate::figures::convergence_table()? {
                    let gaps: Vec<String> =
                        r.fs.iter()
                            .zip(&r.gap)
                            .map(|(f, g)| format!("{:.0} kHz {g:.2e}", f / 1000.0))
                            .collect();
                    let orders: Vec<String> = r.order.iter().map(|o| format!("{o:.2}")).collect();
                    text.push_str(&format!(
                        "  {:<7} {}  observed order {}\n",
                        r.controller.name(),
                        gaps.join(", "),
                        orders.join(", ")
                    ));
                }
                text.push_str("\nstability verdict vs simulated behaviour (4 s; |y - v| over 50-60 % -> 90-100 % of the horizon):\n");
                for r in crate::figures::behaviour_table()? {
                    text.push_str(&format!(
                        "  {:<7} {:<58} {:<9} margin {:+.3e}  32 kHz {:.2e} -> {:.2e}  8 kHz {:.2e} -> {:.2e}  {}{}\n",
                        r.controller.name(), r.case, r.verdict.to_string(), r.margin.unwrap_or(f64::NAN),
                        r.envelope_32k.0, r.envelope_32k.1, r.envelope_8k.0, r.envelope_8k.1,
                        if r.agrees { "agrees" } else { "DISAGREES" },
                        if r.sampling_finding { "; finding: the 8 kHz loop behaves differently" } else { "" }
                    ));
                }
            }
            let list: String = files
                .iter()
                .map(|f| {
                    format!(
                        "{}: {}/{{{}, {}, {}}}\n",
                        f.id,
                        out.display(),
                        f.csv,
                        f.png,
                        f.svg
                    )
                })
                .collect();
            Ok(list + &text)
        }
        Command::Simulate {
            controller,
            loop_args,
            t_end,
            fs,
            method,
            order,
            band,
            disturbance,
            reference,
            continuous,
            format,
            pictures,
        } => {
            let (ord, params) = loop_args.resolve()?;
            let method = match method {
                MethodArg::Gl => FracMethod::Gl,
                MethodArg::Oustaloup => {
                    let (lo, hi) = range_arg("band", &band)?;
                    FracMethod::Oustaloup { order, lo, hi }
                }
                MethodArg::Cfe => FracMethod::Cfe { order },
            };
            let cfg = SimConfig {
                controller,
                mu: ord.mu,
                params,
                fs,
                t_end,
                method,
                reference,
                disturbance: Disturbance::parse(&disturbance)?,
            };
            let n = cfg.samples()?;
            if continuous {
                let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
                let y =
                    crate::simulate::continuous_step(controller, ord.mu, &params, reference, &t)?;
                let m = crate::simulate::metrics(&t, &y, reference);
                let panel = Panel {
                    title: format!(
                        "{} continuous closed loop",
                        controller.name().to_uppercase()
                    ),
                    x_label: "t (s)".into(),
                    y_label: "y".into(),
                    series: vec![Series::new("y", t.clone(), y.clone())],
                    ..Panel::default()
                };
                pictures.draw(&Figure {
                    panels: vec![panel],
                    width: 1000,
                    height: 520,
                })?;
                return match format {
                    SweepFormat::Json => to_json(&json!({"t": t, "y": y, "metrics": m})),
                    SweepFormat::Csv => csv_string(&["t", "y"], &[&t, &y])
                        .ok_or_else(|| Error::Numerical("CSV".into())),
                };
            }
            let r = crate::simulate::simulate(&cfg)?;
            for note in &r.notes {
                eprintln!("note: {note}");
            }
            let ypanel = Panel {
                title: format!(
                    "{} step response, {} Hz, {:?}",
                    controller.name().to_uppercase(),
                    fs,
                    method
                ),
                x_label: "t (s)".into(),
                y_label: "y".into(),
                series: vec![Series::new(
                    "y",
                    r.t.clone(),
                    r.y.iter().map(|y| y.clamp(-1e3, 1e3)).collect(),
                )],
                ..Panel::default()
            };
            let upanel = Panel {
                x_label: "t (s)".into(),
                y_label: "u".into(),
                series: vec![Series::new(
                    "u",
                    r.t.clone(),
                    r.u.iter().map(|u| u.clamp(-1e6, 1e6)).collect(),
                )],
                ..Panel::default()
            };
            pictures.draw(&Figure {
                panels: vec![ypanel, upanel],
                width: 1000,
                height: 900,
            })?;
            match format {
                SweepFormat::Json => to_json(&json!({
                    "t": r.t, "y": r.y, "u": r.u, "z1": r.z1, "z2": r.z2, "q_hat": r.q_hat,
                    "f_true": r.f_true, "metrics": r.metrics, "notes": r.notes,
                })),
                SweepFormat::Csv => {
                    let q = r.q_hat.clone().unwrap_or_else(|| vec![f64::NAN; r.t.len()]);
                    csv_string(
                        &["t", "y", "u", "z1", "z2", "q_hat", "f_true"],
                        &[&r.t, &r.y, &r.u, &r.z1, &r.z2, &q, &r.f_true],
                    )
                    .ok_or_else(|| Error::Numerical("CSV".into()))
                }
            }
        }
    }
}

fn object_name(object: &Object) -> String {
    match object {
        Object::Plant => "plant Y/U".into(),
        Object::Compensated => "compensated object Y/U0".into(),
        Object::ClosedLoop => "closed loop Y/V".into(),
        Object::Disturbance => "disturbance response Y/W".into(),
        Object::Controller => "feedback controller U/Y".into(),
        Object::Observer { from, to } => format!("observer {to}/{from}"),
    }
}

fn columns_out(format: TableFormat, names: &[&str], cols: &[&[f64]]) -> Result<String> {
    Ok(match format {
        TableFormat::Json => {
            let mut map = serde_json::Map::new();
            for (n, c) in names.iter().zip(cols) {
                map.insert(n.to_string(), json!(c));
            }
            to_json(&serde_json::Value::Object(map))?
        }
        TableFormat::Csv => csv_string(names, cols)
            .ok_or_else(|| Error::Numerical("CSV columns of unequal length".into()))?,
        TableFormat::Text => {
            let mut out = names
                .iter()
                .map(|n| format!("{n:>18}"))
                .collect::<Vec<_>>()
                .join(" ")
                + "\n";
            for i in 0..cols.first().map(|c| c.len()).unwrap_or(0) {
                out.push_str(
                    &cols
                        .iter()
                        .map(|c| format!("{:>18.10e}", c[i]))
                        .collect::<Vec<_>>()
                        .join(" "),
                );
                out.push('\n');
            }
            out
        }
    })
}

fn to_json<T: serde::Serialize>(value: &T) -> Result<String> {
    serde_json::to_string_pretty(value)
        .map(|s| s + "\n")
        .map_err(|e| Error::Numerical(format!("JSON output: {e}")))
}

fn stability_text(r: &StabilityReport) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let p = &r.params;
    let _ = writeln!(
        out,
        "{} with mu = {} ~ {}/{} (|mu - p/q| = {:.2e}), a0 = {}, b0 = {}, b = {}, K = {}, beta1 = {}, beta2 = {}",
        r.controller.name().to_uppercase(),
        r.mu,
        r.p,
        r.q,
        r.mu_error,
        p.a0,
        p.b0,
        p.b,
        p.k,
        p.beta1,
        p.beta2
    );
    let poly: Vec<String> = r
        .polynomial
        .iter()
        .map(|t| format!("{:+.6e} w^{}", t.coef, t.power))
        .collect();
    let _ = writeln!(out, "P(w) = {}", poly.join(" "));
    let _ = writeln!(
        out,
        "degree {} (nominal {}), exponent gcd {}, roots at w = 0: {}",
        r.degree, r.nominal_degree, r.exponent_gcd, r.zero_roots
    );
    let margin = r
        .margin
        .map(|m| format!("{m:+.6e} rad"))
        .unwrap_or_else(|| "n/a".into());
    let _ = writeln!(
        out,
        "verdict: {} (margin {margin}; sector |arg w| < pi/(2q) = {:.6} rad; {})",
        r.verdict.to_string().to_uppercase(),
        r.threshold,
        if r.certified {
            "roots certified"
        } else {
            "roots NOT certified"
        }
    );
    let winding = r
        .unstable_count_winding
        .map(|c| c.to_string())
        .unwrap_or_else(|| "undecided".into());
    let _ = writeln!(
        out,
        "roots inside the sector: {} (eigenvalues), {} (argument principle)",
        r.unstable_count_eig, winding
    );
    for n in &r.notes {
        let _ = writeln!(out, "note: {n}");
    }
    let _ = writeln!(
        out,
        "\n{:>4} {:>22} {:>22} {:>12} {:>10} {:>9}",
        "#", "re w", "im w", "|arg w|", "bound", "sector"
    );
    for (i, root) in r.roots.iter().enumerate() {
        let side = if root.abs_arg > r.threshold {
            "outside"
        } else {
            "INSIDE"
        };
        let _ = writeln!(
            out,
            "{:>4} {:>22.15e} {:>22.15e} {:>12.8} {:>10.2e} {:>9}",
            i + 1,
            root.re,
            root.im,
            root.abs_arg,
            root.error_bound,
            side
        );
    }
    let _ = writeln!(
        out,
        "\npoles on the principal sheet (|arg w| < pi/q), s = w^q:"
    );
    if r.poles_s.is_empty() {
        let _ = writeln!(out, "  none");
    }
    for pole in &r.poles_s {
        let _ = writeln!(out, "  s = {:+.10e} {:+.10e} j", pole.re, pole.im);
    }
    out
}

fn derive(controller: Controller, mu: &str, q_max: u32, format: Format) -> Result<String> {
    let order = Order::parse_with_bound(mu, q_max)?;
    let cp = CharPoly::derive(controller, order);
    Ok(match format {
        Format::Json => {
            let terms: Vec<_> = cp
                .terms
                .iter()
                .rev()
                .map(|t| json!({"power": t.power, "coefficient": t.coefficient.to_string()}))
                .collect();
            let v = json!({
                "controller": controller.name(),
                "mu": order.mu,
                "p": order.p,
                "q": order.q,
                "mu_error": order.error,
                "characteristic_in_s": cp.in_s.to_string(),
                "terms": terms,
            });
            serde_json::to_string_pretty(&v).map_err(|e| Error::Numerical(e.to_string()))? + "\n"
        }
        Format::Text => format!(
            "{} closed-loop characteristic polynomial\n\
             mu = {} ~ {}/{} (|mu - p/q| = {:.3e}), w = s^(1/{}), s = w^{}, s^mu = w^{}\n\
             in s and r = s^mu: {}\n\n{}",
            controller.name().to_uppercase(),
            order.mu,
            order.p,
            order.q,
            order.error,
            order.q,
            order.q,
            order.p,
            cp.in_s,
            cp.to_text()
        ),
    })
}
