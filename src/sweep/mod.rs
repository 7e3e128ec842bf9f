//! Parameter sweeps: stability maps over grids, critical boundaries, gain selection, sharding.
//!
//! A sweep is the Cartesian product of its axes (first axis slowest) for each controller
//! (controller slowest of all); row `i` of the table is always the same point, whatever the
//! number of threads or shards. Rows are computed in chunks; with an output directory each
//! finished chunk is written at once (`chunks/chunk-NNNNNN.csv`, atomically renamed), so an
//! interrupted sweep keeps its rows and `resume` completes it without recomputing them. The final
//! table is the concatenation of the chunks in order: sharded runs merged give the same bytes.

use crate::analysis::stability::{QuickVerdict, Verdict, VerdictSolver};
use crate::error::{Error, Result};
use crate::math::order::{Order, DEFAULT_Q_MAX};
use crate::model::Controller;
use crate::model::{validate_omega_o, Params};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A sweepable parameter. Names are the same everywhere: `mu a0 b0 b K omega_o`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Param {
    /// Fractional order (rationally approximated per point).
    #[serde(rename = "mu")]
    Mu,
    /// Plant pole parameter.
    #[serde(rename = "a0")]
    A0,
    /// Plant gain.
    #[serde(rename = "b0")]
    B0,
    /// Controller gain estimate.
    #[serde(rename = "b")]
    B,
    /// Proportional gain.
    #[serde(rename = "K")]
    K,
    /// Observer bandwidth.
    #[serde(rename = "omega_o")]
    OmegaO,
}

const PARAM_NAMES: &str = "one of mu, a0, b0, b, K, omega_o";

impl Param {
    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            Param::Mu => "mu",
            Param::A0 => "a0",
            Param::B0 => "b0",
            Param::B => "b",
            Param::K => "K",
            Param::OmegaO => "omega_o",
        }
    }
}

impl std::str::FromStr for Param {
    type Err = Error;
    fn from_str(s: &str) -> Result<Param> {
        Ok(match s {
            "mu" => Param::Mu,
            "a0" => Param::A0,
            "b0" => Param::B0,
            "b" => Param::B,
            "K" | "k" => Param::K,
            "omega_o" | "omega-o" => Param::OmegaO,
            _ => return Err(Error::invalid("parameter", s, PARAM_NAMES)),
        })
    }
}

/// The fixed values of a sweep (defaults: Section V of the paper; `b = b0` unless set).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Base {
    /// Order.
    pub mu: f64,
    /// `a0`.
    pub a0: f64,
    /// `b0`.
    pub b0: f64,
    /// `b` (`None`: the base `b0`; it stays fixed when `b0` is swept or uncertain, since `b` is
    /// the controller's estimate chosen at design time).
    pub b: Option<f64>,
    /// `K`.
    #[serde(rename = "K")]
    pub k: f64,
    /// `omega_o`.
    pub omega_o: f64,
    /// Bound on `q` for the rational approximation of `mu`.
    pub q_max: u32,
}

impl Default for Base {
    fn default() -> Base {
        Base {
            mu: 0.8,
            a0: 10.0,
            b0: 1.0,
            b: None,
            k: 150.0,
            omega_o: 400.0,
            q_max: DEFAULT_Q_MAX,
        }
    }
}

impl Base {
    /// `b` fixed at its value (the base `b0` if unset), so later changes of `b0` leave it alone.
    pub fn with_b_fixed(mut self) -> Base {
        self.b = Some(self.b.unwrap_or(self.b0));
        self
    }

    /// Set one parameter (`b` becomes fixed when set).
    pub fn set(&mut self, p: Param, v: f64) {
        match p {
            Param::Mu => self.mu = v,
            Param::A0 => self.a0 = v,
            Param::B0 => self.b0 = v,
            Param::B => self.b = Some(v),
            Param::K => self.k = v,
            Param::OmegaO => self.omega_o = v,
        }
    }

    /// The order and validated parameters of this point.
    pub fn resolve(&self) -> Result<(Order, Params)> {
        Ok((Order::from_f64(self.mu, self.q_max)?, self.params()?))
    }

    /// The validated loop parameters (everything but the order).
    pub fn params(&self) -> Result<Params> {
        let omega_o = validate_omega_o(self.omega_o)?;
        let params =
            Params::with_omega_o(self.a0, self.b0, self.b.unwrap_or(self.b0), self.k, omega_o);
        params.validate()?;
        Ok(params)
    }

    /// Check one value of a parameter on its own (for axes, before any work starts).
    fn check(&self, p: Param, v: f64) -> Result<()> {
        let mut b = *self;
        b.set(p, v);
        b.resolve().map(|_| ())
    }
}

/// Values along one axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    /// `n` points from `from` to `to`, equally spaced.
    Lin(f64, f64, usize),
    /// `n` points from `from` to `to`, equally spaced in `log10` (both > 0).
    Log(f64, f64, usize),
    /// Exactly these values.
    Values(Vec<f64>),
}

/// One axis of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The parameter.
    pub param: Param,
    /// Its values.
    pub spacing: Spacing,
}

impl Axis {
    /// Parse `K=lin:1:1000:500`, `omega_o=log:1:1e4:500` or `b=1,2,5`.
    pub fn parse(text: &str) -> Result<Axis> {
        let bad = |reason: &str| {
            Error::Parse {
            name: "axis",
            input: text.to_string(),
            reason: format!("{reason}; expected NAME=lin:FROM:TO:N, NAME=log:FROM:TO:N or NAME=V1,V2,... with NAME {PARAM_NAMES}"),
        }
        };
        let (name, rest) = text.split_once('=').ok_or_else(|| bad("missing '='"))?;
        let param: Param = name.trim().parse()?;
        let num = |t: &str| {
            t.trim()
                .parse::<f64>()
                .map_err(|_| bad(&format!("{t:?} is not a number")))
        };
        let spacing = if let Some(r) = rest
            .strip_prefix("lin:")
            .or_else(|| rest.strip_prefix("log:"))
        {
            let f: Vec<&str> = r.split(':').collect();
            if f.len() != 3 {
                return Err(bad("lin/log take FROM:TO:N"));
            }
            let n: usize = f[2]
                .trim()
                .parse()
                .map_err(|_| bad("N must be a positive integer"))?;
            if rest.starts_with("lin:") {
                Spacing::Lin(num(f[0])?, num(f[1])?, n)
            } else {
                Spacing::Log(num(f[0])?, num(f[1])?, n)
            }
        } else {
            Spacing::Values(rest.split(',').map(num).collect::<Result<Vec<f64>>>()?)
        };
        let axis = Axis { param, spacing };
        axis.values()?;
        Ok(axis)
    }

    /// The axis values, validated for shape (finite, n >= 1, log bounds > 0).
    pub fn values(&self) -> Result<Vec<f64>> {
        let name = "axis";
        let v = match &self.spacing {
            Spacing::Lin(a, b, n) | Spacing::Log(a, b, n) => {
                if !(a.is_finite() && b.is_finite()) {
                    return Err(Error::invalid(
                        name,
                        format!("{}: {a}..{b}", self.param.name()),
                        "finite bounds",
                    ));
                }
                if *n == 0 || *n > 100_000_000 {
                    return Err(Error::invalid(
                        name,
                        format!("{}: n = {n}", self.param.name()),
                        "1 <= n <= 100000000 points",
                    ));
                }
                let log = matches!(self.spacing, Spacing::Log(..));
                if log && !(*a > 0.0 && *b > 0.0) {
                    return Err(Error::invalid(
                        name,
                        format!("{}: log:{a}:{b}", self.param.name()),
                        "log spacing needs bounds > 0",
                    ));
                }
                (0..*n)
                    .map(|k| {
                        let t = if *n == 1 {
                            0.0
                        } else {
                            k as f64 / (*n - 1) as f64
                        };
                        if k + 1 == *n && *n > 1 {
                            *b
                        } else if log {
                            10f64.powf(a.log10() + t * (b.log10() - a.log10()))
                        } else {
                            a + t * (b - a)
                        }
                    })
                    .collect()
            }
            Spacing::Values(v) => {
                if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
                    return Err(Error::invalid(
                        name,
                        self.param.name(),
                        "a non-empty list of finite values",
                    ));
                }
                v.clone()
            }
        };
        Ok(v)
    }

    /// Is this a logarithmic axis (for maps)?
    pub fn is_log(&self) -> bool {
        matches!(self.spacing, Spacing::Log(..))
    }
}

/// The output columns a sweep can write.
pub const OUTPUTS: [&str; 8] = [
    "verdict",
    "margin",
    "unstable_count",
    "zero_roots",
    "certified",
    "pole_re",
    "pole_im",
    "damping",
];

/// A complete sweep specification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// Fixed values.
    pub base: Base,
    /// Axes (first slowest).
    pub axes: Vec<Axis>,
    /// Controllers (slowest of all).
    pub controllers: Vec<Controller>,
    /// Output columns, a subset of [`OUTPUTS`] in that order.
    pub outputs: Vec<String>,
    /// Rows per chunk (the unit of checkpointing and sharding).
    pub chunk_size: usize,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    controllers: Option<Vec<toml::Spanned<String>>>,
    outputs: Option<Vec<toml::Spanned<String>>>,
    chunk_size: Option<usize>,
    base: Option<BaseFile>,
    #[serde(default)]
    axis: Vec<toml::Spanned<AxisFile>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BaseFile {
    mu: Option<f64>,
    a0: Option<f64>,
    b0: Option<f64>,
    b: Option<f64>,
    #[serde(rename = "K")]
    k: Option<f64>,
    omega_o: Option<f64>,
    q_max: Option<u32>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisFile {
    param: toml::Spanned<String>,
    lin: Option<(f64, f64, usize)>,
    log: Option<(f64, f64, usize)>,
    values: Option<Vec<f64>>,
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

impl SweepSpec {
    /// A spec with the paper's base values, no axes and all three controllers.
    pub fn new(base: Base) -> SweepSpec {
        SweepSpec {
            base,
            axes: vec![],
            controllers: Controller::ALL.to_vec(),
            outputs: OUTPUTS.iter().map(|s| s.to_string()).collect(),
            chunk_size: 4096,
        }
    }

    /// Read and parse a TOML spec file.
    pub fn from_file(path: &Path) -> Result<SweepSpec> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        SweepSpec::from_toml(&text, &path.display().to_string())
    }

    /// Add `axis`, replacing an axis over the same parameter.
    pub fn set_axis(&mut self, axis: Axis) {
        self.axes.retain(|a| a.param != axis.param);
        self.axes.push(axis);
    }

    /// Parse a TOML spec; errors name the file, the line and the key.
    pub fn from_toml(text: &str, file: &str) -> Result<SweepSpec> {
        let spec_error = |line: usize, key: &str, reason: String| Error::Parse {
            name: "sweep spec",
            input: format!("{file}:{line} ({key})"),
            reason,
        };
        let raw: SpecFile = toml::from_str(text).map_err(|e| {
            let line = e.span().map(|s| line_of(text, s.start)).unwrap_or(0);
            spec_error(line, "toml", e.message().to_string())
        })?;
        let mut base = Base::default();
        if let Some(b) = raw.base {
            let fields = [
                (Param::Mu, b.mu),
                (Param::A0, b.a0),
                (Param::B0, b.b0),
                (Param::K, b.k),
                (Param::OmegaO, b.omega_o),
            ];
            for (p, v) in fields {
                if let Some(v) = v {
                    base.set(p, v);
                }
            }
            base.b = b.b;
            if let Some(q) = b.q_max {
                base.q_max = q;
            }
        }
        base.resolve().map_err(|e| {
            spec_error(
                line_of(text, text.find("[base]").unwrap_or(0)),
                "base",
                e.to_string(),
            )
        })?;
        let mut spec = SweepSpec::new(base);
        if let Some(cs) = raw.controllers {
            spec.controllers = cs
                .iter()
                .map(|c| {
                    c.get_ref().parse::<Controller>().map_err(|e| {
                        spec_error(line_of(text, c.span().start), "controllers", e.to_string())
                    })
                })
                .collect::<Result<Vec<_>>>()?;
        }
        if let Some(os) = raw.outputs {
            let mut chosen = Vec::new();
            for o in &os {
                if !OUTPUTS.contains(&o.get_ref().as_str()) {
                    return Err(spec_error(
                        line_of(text, o.span().start),
                        "outputs",
                        format!(
                            "unknown output {:?}; expected some of {}",
                            o.get_ref(),
                            OUTPUTS.join(", ")
                        ),
                    ));
                }
                chosen.push(o.get_ref().clone());
            }
            spec.outputs = OUTPUTS
                .iter()
                .filter(|o| chosen.iter().any(|c| c == *o))
                .map(|s| s.to_string())
                .collect();
        }
        if let Some(c) = raw.chunk_size {
            spec.chunk_size = c;
        }
        for ax in &raw.axis {
            let line = line_of(text, ax.span().start);
            let a = ax.get_ref();
            let param: Param = a.param.get_ref().parse().map_err(|e: Error| {
                spec_error(line_of(text, a.param.span().start), "param", e.to_string())
            })?;
            let spacing = match (&a.lin, &a.log, &a.values) {
                (Some((f, t, n)), None, None) => Spacing::Lin(*f, *t, *n),
                (None, Some((f, t, n)), None) => Spacing::Log(*f, *t, *n),
                (None, None, Some(v)) => Spacing::Values(v.clone()),
                _ => return Err(spec_error(
                    line,
                    "axis",
                    "give exactly one of lin = [from, to, n], log = [from, to, n], values = [...]"
                        .into(),
                )),
            };
            let axis = Axis { param, spacing };
            let values = axis
                .values()
                .map_err(|e| spec_error(line, param.name(), e.to_string()))?;
            for v in values {
                spec.base
                    .with_b_fixed()
                    .check(param, v)
                    .map_err(|e| spec_error(line, param.name(), e.to_string()))?;
            }
            spec.axes.push(axis);
        }
        spec.validate().map_err(|e| Error::Parse {
            name: "sweep spec",
            input: file.to_string(),
            reason: e.to_string(),
        })?;
        Ok(spec)
    }

    /// Check the spec: controllers, chunk size, distinct axes, every axis value on its own.
    pub fn validate(&self) -> Result<()> {
        if self.controllers.is_empty() {
            return Err(Error::invalid(
                "controllers",
                "[]",
                "at least one of iadrc, fadrc, ifadrc",
            ));
        }
        if self.chunk_size == 0 || self.chunk_size > 10_000_000 {
            return Err(Error::invalid(
                "chunk_size",
                self.chunk_size,
                "1 <= chunk_size <= 10000000",
            ));
        }
        for (i, a) in self.axes.iter().enumerate() {
            if self.axes[..i].iter().any(|b| b.param == a.param) {
                return Err(Error::invalid(
                    "axis",
                    a.param.name(),
                    "each parameter on at most one axis",
                ));
            }
            for v in a.values()? {
                self.base.with_b_fixed().check(a.param, v)?;
            }
        }
        let total = self.total_rows();
        if total > 2_000_000_000 {
            return Err(Error::invalid(
                "axis",
                total,
                "at most 2e9 rows in one sweep (split it into several)",
            ));
        }
        Ok(())
    }

    /// Whether the table can be drawn as margin maps: two axes, with verdict and margin among
    /// the outputs.
    pub fn has_maps(&self) -> bool {
        self.axes.len() == 2
            && self.outputs.iter().any(|o| o == "margin")
            && self.outputs.iter().any(|o| o == "verdict")
    }

    /// Number of rows.
    pub fn total_rows(&self) -> u64 {
        let per: u64 = self
            .axes
            .iter()
            .map(|a| a.values().map(|v| v.len() as u64).unwrap_or(0))
            .product();
        per * self.controllers.len() as u64
    }

    /// Number of chunks.
    pub fn chunk_count(&self) -> u64 {
        self.total_rows().div_ceil(self.chunk_size as u64)
    }

    /// The CSV header line.
    pub fn header(&self) -> String {
        let mut cols = vec!["index".to_string(), "controller".to_string()];
        cols.extend(self.axes.iter().map(|a| a.param.name().to_string()));
        cols.push("p".into());
        cols.push("q".into());
        cols.extend(self.outputs.iter().cloned());
        cols.join(",")
    }
}

/// A sweep with its axis values expanded.
struct Plan {
    spec: SweepSpec,
    values: Vec<Vec<f64>>,
    per_controller: u64,
}

impl Plan {
    fn new(spec: &SweepSpec) -> Result<Plan> {
        spec.validate()?;
        let values: Vec<Vec<f64>> = spec
            .axes
            .iter()
            .map(|a| a.values())
            .collect::<Result<_>>()?;
        let per_controller = values.iter().map(|v| v.len() as u64).product();
        Ok(Plan {
            spec: spec.clone(),
            values,
            per_controller,
        })
    }

    /// Controller and point of row `index`; the axis values go to `vals`.
    fn point(&self, index: u64, vals: &mut Vec<f64>) -> (Controller, Base) {
        let c = self.spec.controllers[(index / self.per_controller) as usize];
        let mut rest = index % self.per_controller;
        vals.clear();
        vals.resize(self.values.len(), 0.0);
        for k in (0..self.values.len()).rev() {
            let n = self.values[k].len() as u64;
            vals[k] = self.values[k][(rest % n) as usize];
            rest /= n;
        }
        let mut base = self.spec.base.with_b_fixed();
        for (a, &v) in self.spec.axes.iter().zip(vals.iter()) {
            base.set(a.param, v);
        }
        (c, base)
    }
}

/// Characteristic polynomials derived once per (controller, p, q) and shared by all workers.
type Derived =
    std::sync::Mutex<HashMap<(Controller, u32, u32), std::sync::Arc<crate::model::CharPoly>>>;

static DERIVED: std::sync::OnceLock<Derived> = std::sync::OnceLock::new();

fn derived(c: Controller, order: Order) -> std::sync::Arc<crate::model::CharPoly> {
    let map = DERIVED.get_or_init(Default::default);
    let mut guard = map.lock().unwrap_or_else(|e| e.into_inner());
    guard
        .entry((c, order.p, order.q))
        .or_insert_with(|| std::sync::Arc::new(crate::model::CharPoly::derive(c, order)))
        .clone()
}

/// Per-thread cache of solvers (buffers) and rational orders; polynomials come from [`derived`].
#[derive(Default)]
struct SolverCache {
    solvers: HashMap<(Controller, u32, u32), VerdictSolver>,
    orders: HashMap<(u64, u32), Order>,
    values: Vec<f64>,
}

impl SolverCache {
    fn verdict(&mut self, c: Controller, order: Order, params: &Params) -> Result<QuickVerdict> {
        let solver = self
            .solvers
            .entry((c, order.p, order.q))
            .or_insert_with(|| {
                VerdictSolver::shared(derived(c, order), crate::math::roots::Method::Sparse)
            });
        solver.verdict(params)
    }

    /// [`Base::resolve`] with the continued-fraction approximation of `mu` cached.
    fn resolve(&mut self, base: &Base) -> Result<(Order, Params)> {
        let key = (base.mu.to_bits(), base.q_max);
        let order = match self.orders.get(&key) {
            Some(o) => *o,
            None => {
                let o = Order::from_f64(base.mu, base.q_max)?;
                self.orders.insert(key, o);
                o
            }
        };
        Ok((order, base.params()?))
    }
}

/// Evaluate row `index` and append it to `line` as CSV (with newline).
fn write_row(plan: &Plan, cache: &mut SolverCache, index: u64, line: &mut String) {
    let mut vals = std::mem::take(&mut cache.values);
    let (c, base) = plan.point(index, &mut vals);
    let _ = write!(line, "{index},{}", c.name());
    for v in &vals {
        let _ = write!(line, ",{v}");
    }
    cache.values = vals;
    let resolved = cache.resolve(&base);
    match &resolved {
        Ok((o, _)) => {
            let _ = write!(line, ",{},{}", o.p, o.q);
        }
        Err(_) => line.push_str(",,"),
    }
    let result = resolved.and_then(|(order, params)| cache.verdict(c, order, &params));
    for out in &plan.spec.outputs {
        line.push(',');
        match &result {
            Err(_) => {
                if out == "verdict" {
                    line.push_str("error");
                }
            }
            Ok(v) => {
                let _ = match out.as_str() {
                    "verdict" => write!(line, "{}", v.verdict),
                    "margin" => write_opt(line, v.margin),
                    "unstable_count" => write!(line, "{}", v.unstable_count),
                    "zero_roots" => write!(line, "{}", v.zero_roots),
                    "certified" => write!(line, "{}", v.certified),
                    "pole_re" => write_opt(line, v.dominant_pole.map(|p| p.re)),
                    "pole_im" => write_opt(line, v.dominant_pole.map(|p| p.im)),
                    "damping" => write_opt(line, v.damping),
                    _ => Ok(()),
                };
            }
        }
    }
    line.push('\n');
}

fn write_opt(line: &mut String, v: Option<f64>) -> std::fmt::Result {
    match v {
        Some(x) => write!(line, "{x}"),
        None => Ok(()),
    }
}

/// Rows evaluated together by one worker inside a chunk.
const ROW_BLOCK: u64 = 16;

/// Which part of a sweep this process computes: chunks with `chunk % count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Shard {
    /// This shard, `0 <= index < count`.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parse `i/n` (0-based `i`).
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = || Error::invalid("shard", text, "i/n with 0 <= i < n (0-based), e.g. 3/16");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (i, n): (u64, u64) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || i >= n {
            return Err(bad());
        }
        Ok(Shard { index: i, count: n })
    }

    /// From a Slurm array job: `SLURM_ARRAY_TASK_ID` (offset by `SLURM_ARRAY_TASK_MIN`, so
    /// `--array=1-16` works) and `SLURM_ARRAY_TASK_COUNT`; `None` outside an array job.
    pub fn from_slurm(env: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>> {
        let (Some(id), Some(count)) = (env("SLURM_ARRAY_TASK_ID"), env("SLURM_ARRAY_TASK_COUNT"))
        else {
            return Ok(None);
        };
        let min = env("SLURM_ARRAY_TASK_MIN").unwrap_or_else(|| "0".into());
        let parse = |name: &'static str, v: &str| {
            v.trim()
                .parse::<u64>()
                .map_err(|_| Error::invalid(name, v, "a non-negative integer"))
        };
        let (id, count, min) = (
            parse("SLURM_ARRAY_TASK_ID", &id)?,
            parse("SLURM_ARRAY_TASK_COUNT", &count)?,
            parse("SLURM_ARRAY_TASK_MIN", &min)?,
        );
        if id < min || count == 0 || id - min >= count {
            return Err(Error::invalid(
                "SLURM_ARRAY_TASK_ID",
                id,
                "an id in [SLURM_ARRAY_TASK_MIN, MIN + SLURM_ARRAY_TASK_COUNT)",
            ));
        }
        Ok(Some(Shard {
            index: id - min,
            count,
        }))
    }

    fn owns(&self, chunk: u64) -> bool {
        chunk % self.count == self.index
    }
}

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Directory for chunks, spec and final table (`None`: keep rows in memory only).
    pub out_dir: Option<PathBuf>,
    /// The part to compute.
    pub shard: Shard,
    /// Skip chunks already on disk (they must belong to the same spec).
    pub resume: bool,
    /// Threads (`0`: all cores).
    pub threads: usize,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Stop after this many chunks have been computed (for tests of interruption).
    pub max_chunks: Option<u64>,
}

impl RunOptions {
    /// Check that the options fit together: sharding and resuming need an output directory.
    pub fn validate(&self) -> Result<()> {
        if self.out_dir.is_none() && self.shard != Shard::ALL {
            return Err(Error::invalid(
                "shard",
                format!("{}/{}", self.shard.index, self.shard.count),
                "a sharded sweep needs --out DIR (merge the shard directories afterwards)",
            ));
        }
        if self.out_dir.is_none() && self.resume {
            return Err(Error::invalid(
                "resume",
                "--resume",
                "an --out DIR holding the earlier run",
            ));
        }
        Ok(())
    }
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            out_dir: None,
            shard: Shard::ALL,
            resume: false,
            threads: 0,
            progress: false,
            max_chunks: None,
        }
    }
}

/// What a run did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Rows in the whole sweep.
    pub total_rows: u64,
    /// Chunks in the whole sweep.
    pub chunks: u64,
    /// Chunks computed by this run.
    pub computed_chunks: u64,
    /// Chunks found on disk and kept (resume).
    pub reused_chunks: u64,
    /// Whether the final table is complete (all chunks present).
    pub complete: bool,
    /// The final table as CSV (header + rows) when complete.
    #[serde(skip)]
    pub csv: Option<String>,
}

fn chunk_path(dir: &Path, chunk: u64) -> PathBuf {
    dir.join("chunks").join(format!("chunk-{chunk:06}.csv"))
}

fn chunk_rows(spec: &SweepSpec, chunk: u64) -> std::ops::Range<u64> {
    let start = chunk * spec.chunk_size as u64;
    start..(start + spec.chunk_size as u64).min(spec.total_rows())
}

/// Compute (part of) a sweep.
///
/// ```
/// use foadrc::sweep::{run, Axis, Base, RunOptions, SweepSpec};
/// let mut spec = SweepSpec::new(Base::default());
/// spec.axes.push(Axis::parse("K=log:1:1000:4").unwrap());
/// let summary = run(&spec, &RunOptions::default()).unwrap();
/// let csv = summary.csv.unwrap();
/// assert_eq!(csv.lines().count(), 1 + 3 * 4);
/// assert!(csv.lines().nth(1).unwrap().starts_with("0,iadrc,1,4,5,stable"));
/// ```
pub fn run(spec: &SweepSpec, opts: &RunOptions) -> Result<RunSummary> {
    opts.validate()?;
    let plan = Plan::new(spec)?;
    let chunks = spec.chunk_count();
    if let Some(dir) = &opts.out_dir {
        prepare_dir(dir, spec, opts.resume)?;
    }
    let owned: Vec<u64> = (0..chunks).filter(|&c| opts.shard.owns(c)).collect();
    let (done, pending): (Vec<u64>, Vec<u64>) = owned
        .into_iter()
        .partition(|&c| opts.resume && opts.out_dir.as_ref().is_some_and(|d| chunk_ok(d, spec, c)));
    let todo: Vec<u64> = pending
        .into_iter()
        .take(opts.max_chunks.map(|m| m as usize).unwrap_or(usize::MAX))
        .collect();
    let reused = done.len() as u64;
    let bar = progress_bar(opts.progress, todo.len() as u64);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| Error::Numerical(format!("thread pool: {e}")))?;
    let in_memory: Vec<(u64, String)> = pool.install(|| {
        todo.par_iter()
            .map(|&chunk| -> Result<(u64, String)> {
                // Rows of a chunk in blocks, also in parallel, joined in order.
                let rows = chunk_rows(spec, chunk);
                let starts: Vec<u64> = (rows.start..rows.end).step_by(ROW_BLOCK as usize).collect();
                let blocks: Vec<String> = starts
                    .into_par_iter()
                    .map_init(SolverCache::default, |cache, start| {
                        let mut text = String::with_capacity(160 * ROW_BLOCK as usize);
                        for i in start..(start + ROW_BLOCK).min(rows.end) {
                            write_row(&plan, cache, i, &mut text);
                        }
                        text
                    })
                    .collect();
                let mut text = blocks.concat();
                if let Some(dir) = &opts.out_dir {
                    write_atomic(&chunk_path(dir, chunk), &text)?;
                    text.clear();
                }
                bar.inc(1);
                Ok((chunk, text))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    bar.finish_and_clear();
    let computed = in_memory.len() as u64;
    let mut summary = RunSummary {
        total_rows: spec.total_rows(),
        chunks,
        computed_chunks: computed,
        reused_chunks: reused,
        complete: false,
        csv: None,
    };
    if let Some(dir) = &opts.out_dir {
        if (0..chunks).all(|c| chunk_ok(dir, spec, c)) {
            let csv = assemble(dir, spec)?;
            write_atomic(&dir.join("sweep.csv"), &csv)?;
            write_json_table(dir, &csv, spec.total_rows())?;
            summary.complete = true;
            summary.csv = Some(csv);
        }
    } else if computed == chunks {
        let mut rows = in_memory;
        rows.sort_by_key(|r| r.0);
        let mut csv = spec.header() + "\n";
        for (_, t) in rows {
            csv.push_str(&t);
        }
        summary.complete = true;
        summary.csv = Some(csv);
    }
    Ok(summary)
}

fn progress_bar(show: bool, n: u64) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(n);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "sweep {bar:40} {pos}/{len} chunks, {elapsed} elapsed, eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Write `text` to `path` through a temporary file and a rename: readers never see a half file.
pub(crate) fn write_atomic(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

fn spec_json(spec: &SweepSpec) -> String {
    serde_json::to_string_pretty(spec).unwrap_or_default() + "\n"
}

fn prepare_dir(dir: &Path, spec: &SweepSpec, resume: bool) -> Result<()> {
    std::fs::create_dir_all(dir.join("chunks")).map_err(|e| Error::io(dir, e))?;
    let spec_path = dir.join("spec.json");
    let wanted = spec_json(spec);
    match std::fs::read_to_string(&spec_path) {
        Ok(existing) if existing == wanted => Ok(()),
        Ok(_) if resume => Err(Error::io(
            &spec_path,
            "--resume: this directory holds a different sweep (spec.json differs)",
        )),
        Ok(_) | Err(_) => {
            if !resume {
                // A fresh run: drop chunks of any earlier sweep in this directory.
                if let Ok(entries) = std::fs::read_dir(dir.join("chunks")) {
                    for e in entries.flatten() {
                        let _ = std::fs::remove_file(e.path());
                    }
                }
            }
            write_atomic(&spec_path, &wanted)
        }
    }
}

/// Is chunk `c` on disk with the right number of rows, starting at the right index?
fn chunk_ok(dir: &Path, spec: &SweepSpec, c: u64) -> bool {
    let Ok(text) = std::fs::read_to_string(chunk_path(dir, c)) else {
        return false;
    };
    let rows = chunk_rows(spec, c);
    text.lines().count() as u64 == rows.end - rows.start
        && text.split(',').next().and_then(|i| i.parse::<u64>().ok()) == Some(rows.start)
}

fn assemble(dir: &Path, spec: &SweepSpec) -> Result<String> {
    let mut csv = spec.header() + "\n";
    for c in 0..spec.chunk_count() {
        let p = chunk_path(dir, c);
        csv.push_str(&std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?);
    }
    Ok(csv)
}

/// Largest table also written as `sweep.json` (JSON is ~3x the CSV; beyond this, CSV only).
pub const MAX_JSON_ROWS: u64 = 200_000;

fn write_json_table(dir: &Path, csv: &str, rows: u64) -> Result<()> {
    let path = dir.join("sweep.json");
    if rows <= MAX_JSON_ROWS {
        write_atomic(&path, &csv_to_json(csv))
    } else {
        // A stale JSON of an earlier, smaller sweep must not stay next to this table.
        let _ = std::fs::remove_file(&path);
        Ok(())
    }
}

/// The sweep table as a JSON array of row objects (numbers as numbers, empty fields as null).
pub fn csv_to_json(csv: &str) -> String {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let rows: Vec<serde_json::Value> = lines
        .map(|l| {
            let mut m = serde_json::Map::new();
            for (k, v) in header.iter().zip(l.split(',')) {
                let val = if v.is_empty() {
                    serde_json::Value::Null
                } else if let Ok(i) = v.parse::<i64>() {
                    i.into()
                } else if let Ok(f) = v.parse::<f64>() {
                    serde_json::json!(f)
                } else if v == "true" || v == "false" {
                    (v == "true").into()
                } else {
                    v.into()
                };
                m.insert(k.to_string(), val);
            }
            serde_json::Value::Object(m)
        })
        .collect();
    serde_json::to_string_pretty(&rows).unwrap_or_default() + "\n"
}

/// The spec of the sweep stored in `dir` (its `spec.json`).
pub fn read_spec(dir: &Path) -> Result<SweepSpec> {
    let path = dir.join("spec.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::io(&path, e))
}

/// Join shard directories into the table an unsharded run gives (byte for byte).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<RunSummary> {
    let first = dirs.first().ok_or_else(|| {
        Error::invalid("merge", "no directories", "one or more shard directories")
    })?;
    let spec_text = std::fs::read_to_string(first.join("spec.json"))
        .map_err(|e| Error::io(&first.join("spec.json"), e))?;
    let spec: SweepSpec =
        serde_json::from_str(&spec_text).map_err(|e| Error::io(&first.join("spec.json"), e))?;
    for d in dirs {
        let t = std::fs::read_to_string(d.join("spec.json"))
            .map_err(|e| Error::io(&d.join("spec.json"), e))?;
        if t != spec_text {
            return Err(Error::io(
                &d.join("spec.json"),
                "belongs to a different sweep than the first directory",
            ));
        }
    }
    let mut csv = spec.header() + "\n";
    for c in 0..spec.chunk_count() {
        let holder = dirs.iter().find(|d| chunk_ok(d, &spec, c)).ok_or_else(|| {
            Error::invalid(
                "merge",
                format!("chunk {c}"),
                "every chunk present in some shard directory (run the missing shards, or --resume)",
            )
        })?;
        let p = chunk_path(holder, c);
        csv.push_str(&std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?);
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    write_atomic(&out.join("spec.json"), &spec_text)?;
    write_atomic(&out.join("sweep.csv"), &csv)?;
    write_json_table(out, &csv, spec.total_rows())?;
    Ok(RunSummary {
        total_rows: spec.total_rows(),
        chunks: spec.chunk_count(),
        computed_chunks: 0,
        reused_chunks: spec.chunk_count(),
        complete: true,
        csv: Some(csv),
    })
}

// ---------------------------------------------------------------------------------------------
// Critical values along one parameter.
// ---------------------------------------------------------------------------------------------

/// A change of verdict along one parameter, refined by bisection.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Crossing {
    /// The parameter varied.
    pub parameter: String,
    /// Midpoint of the final bracket.
    pub critical: f64,
    /// Lower end of the bracket.
    pub lower: f64,
    /// Upper end of the bracket.
    pub upper: f64,
    /// Verdict at `lower`.
    pub verdict_below: Verdict,
    /// Verdict at `upper`.
    pub verdict_above: Verdict,
}

/// Relative tolerance of the bisection.
pub const BOUNDARY_RTOL: f64 = 1e-9;

/// All changes between stable and not stable along `param` in `[from, to]`.
///
/// The interval is sampled (`samples` points, logarithmic when both ends are positive and span
/// more than a decade), each change is bisected to `BOUNDARY_RTOL` relative. For `mu`, the
/// bracket also stops when both ends round to the same `p/q` (resolution limited by `q_max`).
pub fn boundaries(
    controller: Controller,
    base: &Base,
    param: Param,
    from: f64,
    to: f64,
    samples: usize,
) -> Result<Vec<Crossing>> {
    if !(from.is_finite() && to.is_finite() && from < to) {
        return Err(Error::invalid(
            "from/to",
            format!("{from}..{to}"),
            "finite bounds with from < to",
        ));
    }
    if samples < 2 {
        return Err(Error::invalid("samples", samples, "at least 2"));
    }
    let mut cache = SolverCache::default();
    let base = &base.with_b_fixed();
    let mut verdict_at = |x: f64| -> Result<Verdict> {
        let mut b = *base;
        b.set(param, x);
        let (order, params) = cache.resolve(&b)?;
        Ok(cache.verdict(controller, order, &params)?.verdict)
    };
    let axis = Axis {
        param,
        spacing: if from > 0.0 && to / from > 10.0 {
            Spacing::Log(from, to, samples)
        } else {
            Spacing::Lin(from, to, samples)
        },
    };
    let xs = axis.values()?;
    let mut verdicts = Vec::with_capacity(xs.len());
    for &x in &xs {
        verdicts.push(verdict_at(x)?);
    }
    let stable = |v: Verdict| v == Verdict::Stable;
    let mut out = Vec::new();
    for k in 1..xs.len() {
        if stable(verdicts[k - 1]) == stable(verdicts[k]) {
            continue;
        }
        let (mut lo, mut hi) = (xs[k - 1], xs[k]);
        let (mut vlo, mut vhi) = (verdicts[k - 1], verdicts[k]);
        for _ in 0..200 {
            if (hi - lo) <= BOUNDARY_RTOL * lo.abs().max(hi.abs()) {
                break;
            }
            if param == Param::Mu {
                let (a, b) = (
                    Order::from_f64(lo, base.q_max)?,
                    Order::from_f64(hi, base.q_max)?,
                );
                if (a.p, a.q) == (b.p, b.q) {
                    break;
                }
            }
            let mid = 0.5 * (lo + hi);
            let vm = verdict_at(mid)?;
            if stable(vm) == stable(vlo) {
                lo = mid;
                vlo = vm;
            } else {
                hi = mid;
                vhi = vm;
            }
        }
        out.push(Crossing {
            parameter: param.name().into(),
            critical: 0.5 * (lo + hi),
            lower: lo,
            upper: hi,
            verdict_below: vlo,
            verdict_above: vhi,
        });
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Gain selection.
// ---------------------------------------------------------------------------------------------

/// An uncertainty box: each listed parameter ranges over `[lo, hi]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UncertaintyBox {
    /// `(parameter, lo, hi)`.
    pub ranges: Vec<(Param, f64, f64)>,
    /// Points per range (>= 2; the corners are always included).
    pub points: usize,
}

impl UncertaintyBox {
    /// Parse `NAME=LO:HI` entries (NAME: mu a0 b0 b) with `points` per range.
    ///
    /// ```
    /// use foadrc::sweep::{Param, UncertaintyBox};
    /// let b = UncertaintyBox::parse(&["b0=0.5:2".to_string()], 3).unwrap();
    /// assert_eq!(b.ranges, vec![(Param::B0, 0.5, 2.0)]);
    /// assert!(UncertaintyBox::parse(&["K=1:2".to_string()], 3).is_err());
    /// ```
    pub fn parse(entries: &[String], points: usize) -> Result<UncertaintyBox> {
        let mut ranges = Vec::new();
        for u in entries {
            let bad = || Error::invalid("uncertain", u, "NAME=LO:HI, e.g. b0=0.5:2");
            let (name, range) = u.split_once('=').ok_or_else(bad)?;
            let p: Param = name.trim().parse()?;
            if matches!(p, Param::K | Param::OmegaO) {
                return Err(Error::invalid("uncertain", u, "a plant or model parameter (mu a0 b0 b); K and omega_o are the design variables"));
            }
            let (lo, hi) = range.split_once(':').ok_or_else(bad)?;
            let num = |t: &str| t.trim().parse::<f64>().map_err(|_| bad());
            ranges.push((p, num(lo)?, num(hi)?));
        }
        let b = UncertaintyBox { ranges, points };
        b.validate()?;
        Ok(b)
    }

    /// Check the point count and every range (`lo <= hi`, not NaN).
    pub fn validate(&self) -> Result<()> {
        if self.points < 2 {
            return Err(Error::invalid(
                "box_points",
                self.points,
                "at least 2 (the corners)",
            ));
        }
        for &(p, lo, hi) in &self.ranges {
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(Error::invalid("uncertainty range", p.name(), "lo <= hi"));
            }
        }
        Ok(())
    }

    /// Every point of the box grid (`points` per range, corners included), around `base`.
    fn grid_points(&self, base: &Base) -> Vec<Base> {
        let mut out = vec![*base];
        for &(p, lo, hi) in &self.ranges {
            let n = self.points;
            let mut next = Vec::with_capacity(out.len() * n);
            for b in &out {
                for k in 0..n {
                    let mut c = *b;
                    c.set(p, lo + (hi - lo) * k as f64 / (n - 1) as f64);
                    next.push(c);
                }
            }
            out = next;
        }
        out
    }
}

/// The worst case of one design over the box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorstCase {
    /// `K`.
    #[serde(rename = "K")]
    pub k: f64,
    /// `omega_o`.
    pub omega_o: f64,
    /// Smallest margin over the box (radians; negative: unstable somewhere).
    pub worst_margin: f64,
    /// The box point where it occurs.
    pub worst_point: Base,
    /// The verdict there.
    pub worst_verdict: Verdict,
}

fn worst_case(
    controller: Controller,
    points: &[Base],
    k: f64,
    omega_o: f64,
    cache: &mut SolverCache,
) -> Result<WorstCase> {
    let mut worst: Option<WorstCase> = None;
    for p in points {
        let mut b = *p;
        b.k = k;
        b.omega_o = omega_o;
        let (order, params) = cache.resolve(&b)?;
        let v = cache.verdict(controller, order, &params)?;
        let m = match (v.verdict, v.margin) {
            (Verdict::Marginal, Some(m)) => m.min(0.0),
            (_, Some(m)) => m,
            (_, None) => f64::NEG_INFINITY,
        };
        if worst.as_ref().is_none_or(|w| m < w.worst_margin) {
            worst = Some(WorstCase {
                k,
                omega_o,
                worst_margin: m,
                worst_point: b,
                worst_verdict: v.verdict,
            });
        }
    }
    worst.ok_or_else(|| Error::invalid("box", "empty", "at least one point"))
}

/// Result of [`tune`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TuneResult {
    /// The controller.
    pub controller: Controller,
    /// The best design found and its worst case.
    pub best: WorstCase,
    /// `omega_o` at which the stable K range is given.
    pub omega_o_for_k_range: f64,
    /// Intervals of K (within the search range) stable over the whole box at that `omega_o`.
    pub stable_k_ranges: Vec<(f64, f64)>,
    /// Designs evaluated.
    pub evaluations: u64,
}

/// Maximise the worst-case margin over the box on a log grid of `(K, omega_o)`, refine by a
/// compass search in log space, and find the K intervals that are stable over the whole box.
pub fn tune(
    controller: Controller,
    base: &Base,
    uncertainty: &UncertaintyBox,
    k_range: (f64, f64),
    omega_o_range: (f64, f64),
    grid: usize,
    omega_o_for_k_range: Option<f64>,
) -> Result<TuneResult> {
    for (name, (lo, hi)) in [("k_range", k_range), ("omega_o_range", omega_o_range)] {
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
            return Err(Error::invalid(name, format!("{lo}:{hi}"), "0 < lo < hi"));
        }
    }
    if grid < 2 {
        return Err(Error::invalid("grid", grid, "at least 2"));
    }
    uncertainty.validate()?;
    for &(p, lo, hi) in &uncertainty.ranges {
        base.check(p, lo)?;
        base.check(p, hi)?;
    }
    let points = uncertainty.grid_points(&base.with_b_fixed());
    let ks = Axis {
        param: Param::K,
        spacing: Spacing::Log(k_range.0, k_range.1, grid),
    }
    .values()?;
    let ws = Axis {
        param: Param::OmegaO,
        spacing: Spacing::Log(omega_o_range.0, omega_o_range.1, grid),
    }
    .values()?;
    let designs: Vec<(f64, f64)> = ks
        .iter()
        .flat_map(|&k| ws.iter().map(move |&w| (k, w)))
        .collect();
    let results: Vec<WorstCase> = designs
        .par_iter()
        .map_init(SolverCache::default, |cache, &(k, w)| {
            worst_case(controller, &points, k, w, cache)
        })
        .collect::<Result<_>>()?;
    let mut evaluations = (results.len() * points.len()) as u64;
    let mut best = results
        .into_iter()
        .fold(None::<WorstCase>, |b, r| match b {
            Some(b) if b.worst_margin >= r.worst_margin => Some(b),
            _ => Some(r),
        })
        .ok_or_else(|| Error::Numerical("empty design grid".into()))?;
    // Compass search in (log K, log omega_o), kept inside the ranges.
    let mut cache = SolverCache::default();
    let mut step = ((k_range.1 / k_range.0).log10() / (grid - 1) as f64).max(1e-3);
    while step > 1e-4 {
        let mut improved = false;
        for (dk, dw) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
            let k = (best.k * 10f64.powf(dk * step)).clamp(k_range.0, k_range.1);
            let w = (best.omega_o * 10f64.powf(dw * step)).clamp(omega_o_range.0, omega_o_range.1);
            let cand = worst_case(controller, &points, k, w, &mut cache)?;
            evaluations += points.len() as u64;
            if cand.worst_margin > best.worst_margin {
                best = cand;
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    // Stable K intervals at the chosen omega_o.
    let w = omega_o_for_k_range.unwrap_or(best.omega_o);
    validate_omega_o(w)?;
    let ks = Axis {
        param: Param::K,
        spacing: Spacing::Log(k_range.0, k_range.1, 200),
    }
    .values()?;
    let mut stable = Vec::with_capacity(ks.len());
    for &k in &ks {
        stable.push(
            worst_case(controller, &points, k, w, &mut cache)?.worst_verdict == Verdict::Stable,
        );
        evaluations += points.len() as u64;
    }
    let mut refine = |mut lo: f64, mut hi: f64, lo_stable: bool| -> Result<f64> {
        while hi - lo > BOUNDARY_RTOL * hi {
            let mid = 0.5 * (lo + hi);
            let s = worst_case(controller, &points, mid, w, &mut cache)?.worst_verdict
                == Verdict::Stable;
            if s == lo_stable {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(0.5 * (lo + hi))
    };
    let mut ranges = Vec::new();
    let mut start: Option<f64> = if stable[0] { Some(ks[0]) } else { None };
    for i in 1..ks.len() {
        if stable[i] != stable[i - 1] {
            let edge = refine(ks[i - 1], ks[i], stable[i - 1])?;
            if stable[i] {
                start = Some(edge);
            } else if let Some(s) = start.take() {
                ranges.push((s, edge));
            }
        }
    }
    if let Some(s) = start {
        ranges.push((s, ks[ks.len() - 1]));
    }
    Ok(TuneResult {
        controller,
        best,
        omega_o_for_k_range: w,
        stable_k_ranges: ranges,
        evaluations,
    })
}
