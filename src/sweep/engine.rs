//! The sweep engine: rows computed in parallel chunks (rayon), each row a certified verdict
//! from a cached [`VerdictSolver`]; finished chunks go to the store at once, as parts of the
//! Parquet dataset.

use super::certify::robust_loop_at;
use super::point::{Base, Param};
use super::spec::{SweepSpec, MARGIN_OUTPUTS, ROBUST_MAX_CELLS, ROBUST_OUTPUTS};
use super::store::{
    assemble, chunk_ok, chunk_rows, prepare_dir, write_chunk, write_tables, TableFormats,
};
use super::table::{Column, SweepTable};
use crate::analysis::margins::{MarginSolver, Margins};
use crate::analysis::robust::{Range, RobustOptions};
use crate::analysis::stability::{QuickVerdict, VerdictSolver};
use crate::error::{Error, Result};
use crate::format::push_number;
use crate::math::order::Order;
use crate::model::{CharPoly, Controller, Params};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// A sweep with its axis values expanded.
struct Plan {
    spec: SweepSpec,
    values: Vec<Vec<f64>>,
    per_controller: u64,
    columns: Columns,
}

/// What each row computes: the output columns, and the box of the `robust` ones.
struct Columns {
    outputs: Vec<String>,
    /// The uncertain ranges and the budget of cells per point.
    robust: Option<(Vec<Range>, usize)>,
}

impl Columns {
    fn of(spec: &SweepSpec) -> Result<Columns> {
        let ranges = spec.ranges()?;
        let robust = (!ranges.is_empty())
            .then(|| (ranges, spec.robust_max_cells.unwrap_or(ROBUST_MAX_CELLS)));
        Ok(Columns {
            outputs: spec.outputs.clone(),
            robust,
        })
    }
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
            columns: Columns::of(spec)?,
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

/// Which polynomial: controller, `p`, `q` of the order, the plant's text and the bits of its
/// named parameters' values (they are the polynomial's coefficients and exponents), and
/// whether it has a delay (the delay's value does not change the polynomial's structure).
type DerivedKey = (Controller, u32, u32, PlantKey, bool);

/// A plant as the caches see it: its text and its named parameters' values (bits).
type PlantKey = (Option<String>, Vec<(String, u64)>);

fn plant_key(base: &Base) -> PlantKey {
    let values = base
        .plant_params
        .iter()
        .map(|(n, v)| (n.clone(), v.to_bits()))
        .collect();
    (base.plant.clone(), values)
}

/// Most polynomials kept in [`DERIVED`]: a sweep over a named parameter derives one per value,
/// so the map is emptied when it reaches this size (memory stays bounded; they are rebuilt).
const MAX_DERIVED: usize = 4096;

/// Characteristic polynomials derived once per key and shared by all workers.
type Derived = std::sync::Mutex<HashMap<DerivedKey, std::sync::Arc<CharPoly>>>;

static DERIVED: std::sync::OnceLock<Derived> = std::sync::OnceLock::new();

fn derived(c: Controller, order: Order, base: &Base) -> Result<std::sync::Arc<CharPoly>> {
    let key = (c, order.p, order.q, plant_key(base), base.delay > 0.0);
    let map = DERIVED.get_or_init(Default::default);
    let mut guard = map.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(cp) = guard.get(&key) {
        return Ok(cp.clone());
    }
    if guard.len() >= MAX_DERIVED {
        guard.clear();
    }
    let cp = std::sync::Arc::new(CharPoly::with_plant(c, order, &base.plant()?, base.q_max)?);
    guard.insert(key, cp.clone());
    Ok(cp)
}

/// Per-thread cache of solvers (buffers) and rational orders; polynomials come from [`derived`].
#[derive(Default)]
pub(super) struct SolverCache {
    /// The plant the solvers were built for (they are dropped when it changes).
    plant: Option<PlantKey>,
    solvers: HashMap<(Controller, u32, u32, bool), VerdictSolver>,
    /// Margin solvers by controller, order and delay (bits).
    margin_solvers: HashMap<(Controller, u32, u32, u64), MarginSolver>,
    orders: HashMap<(u64, u32), Order>,
    values: Vec<f64>,
}

impl SolverCache {
    /// The verdict of `c` at `order`, `params` on the plant and delay of `base`.
    pub(super) fn verdict(
        &mut self,
        c: Controller,
        order: Order,
        base: &Base,
        params: &Params,
    ) -> Result<QuickVerdict> {
        self.check_plant(base);
        let delayed = base.delay > 0.0;
        let key = (c, order.p, order.q, delayed);
        let solver = match self.solvers.entry(key) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => e.insert(VerdictSolver::shared(
                derived(c, order, base)?,
                crate::math::roots::Method::Sparse,
            )),
        };
        if delayed {
            solver.verdict_delayed(params, base.delay)
        } else {
            solver.verdict(params)
        }
    }

    /// Drop the solvers when the plant changes.
    fn check_plant(&mut self, base: &Base) {
        let same = self.plant.as_ref().is_some_and(|(text, values)| {
            *text == base.plant
                && values.len() == base.plant_params.len()
                && values
                    .iter()
                    .zip(&base.plant_params)
                    .all(|((n, bits), (m, v))| n == m && *bits == v.to_bits())
        });
        if !same {
            self.solvers.clear();
            self.margin_solvers.clear();
            self.plant = Some(plant_key(base));
        }
    }

    /// The robustness figures of `c` at `order`, `params` on the plant and delay of `base`, from
    /// a cached [`MarginSolver`].
    pub(super) fn margins(
        &mut self,
        c: Controller,
        order: Order,
        base: &Base,
        params: &Params,
        fs: Option<f64>,
    ) -> Result<Margins> {
        self.check_plant(base);
        let key = (c, order.p, order.q, base.delay.to_bits());
        let solver = match self.margin_solvers.entry(key) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(MarginSolver::new(c, order, &base.plant()?)?)
            }
        };
        solver.margins(params, fs)
    }

    /// [`Base::resolve`] with the continued-fraction approximation of `mu` cached.
    pub(super) fn resolve(&mut self, base: &Base) -> Result<(Order, Params)> {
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

/// Where a row's cells go: CSV text, or typed columns (the Parquet parts), in header order.
trait RowSink {
    fn int(&mut self, v: Option<i64>);
    fn float(&mut self, v: Option<f64>);
    fn boolean(&mut self, v: Option<bool>);
    fn text(&mut self, v: &str);
    fn end(&mut self);
}

/// CSV: cells joined by commas, numbers in shortest round-trip form, one line per row.
struct CsvSink<'a> {
    line: &'a mut String,
    first: bool,
}

impl CsvSink<'_> {
    fn sep(&mut self) {
        if !self.first {
            self.line.push(',');
        }
        self.first = false;
    }
}

impl RowSink for CsvSink<'_> {
    fn int(&mut self, v: Option<i64>) {
        self.sep();
        if let Some(x) = v {
            let _ = write!(self.line, "{x}");
        }
    }
    fn float(&mut self, v: Option<f64>) {
        self.sep();
        if let Some(x) = v {
            push_number(self.line, x);
        }
    }
    fn boolean(&mut self, v: Option<bool>) {
        self.sep();
        if let Some(x) = v {
            self.line.push_str(if x { "true" } else { "false" });
        }
    }
    fn text(&mut self, v: &str) {
        self.sep();
        self.line.push_str(v);
    }
    fn end(&mut self) {
        self.line.push('\n');
        self.first = true;
    }
}

/// Typed columns: each cell appended to the next column (the types of [`Column::kind`]).
struct ColumnSink<'a> {
    table: &'a mut SweepTable,
    k: usize,
}

impl ColumnSink<'_> {
    fn next(&mut self) -> &mut Column {
        let c = &mut self.table.columns[self.k];
        self.k += 1;
        c
    }
}

impl RowSink for ColumnSink<'_> {
    fn int(&mut self, v: Option<i64>) {
        match self.next() {
            Column::Int(c) => c.push(v),
            Column::Float(c) => c.push(v.map(|x| x as f64)),
            Column::Bool(c) => c.push(None),
            Column::Text(c) => c.push(v.map(|x| x.to_string().into()).unwrap_or_default()),
        }
    }
    fn float(&mut self, v: Option<f64>) {
        match self.next() {
            Column::Float(c) => c.push(v),
            Column::Int(c) => c.push(None),
            Column::Bool(c) => c.push(None),
            Column::Text(c) => c.push(
                v.map(|x| crate::format::number(x).into())
                    .unwrap_or_default(),
            ),
        }
    }
    fn boolean(&mut self, v: Option<bool>) {
        match self.next() {
            Column::Bool(c) => c.push(v),
            Column::Int(c) => c.push(None),
            Column::Float(c) => c.push(None),
            Column::Text(c) => c.push(v.map(|x| x.to_string().into()).unwrap_or_default()),
        }
    }
    fn text(&mut self, v: &str) {
        match self.next() {
            Column::Text(c) => c.push(super::table::intern(v)),
            Column::Int(c) => c.push(v.parse().ok()),
            Column::Float(c) => c.push(v.parse().ok()),
            Column::Bool(c) => c.push(v.parse().ok()),
        }
    }
    fn end(&mut self) {
        self.k = 0;
    }
}

/// Evaluate row `index` and append it to `line` as CSV (with newline).
fn write_row(plan: &Plan, cache: &mut SolverCache, index: u64, line: &mut String) {
    emit_row(plan, cache, index, &mut CsvSink { line, first: true });
}

/// Evaluate row `index` and append it to the columns of `table`.
fn push_row(plan: &Plan, cache: &mut SolverCache, index: u64, table: &mut SweepTable) {
    emit_row(plan, cache, index, &mut ColumnSink { table, k: 0 });
}

fn emit_row(plan: &Plan, cache: &mut SolverCache, index: u64, sink: &mut impl RowSink) {
    let mut vals = std::mem::take(&mut cache.values);
    let (c, base) = plan.point(index, &mut vals);
    emit_point(&plan.columns, cache, index, c, &base, &vals, sink);
    cache.values = vals;
}

/// One row: `index`, the controller, the point's parameter values `vals`, `p`, `q`, `outputs`.
fn emit_point(
    columns: &Columns,
    cache: &mut SolverCache,
    index: u64,
    c: Controller,
    base: &Base,
    vals: &[f64],
    sink: &mut impl RowSink,
) {
    sink.int(Some(index as i64));
    sink.text(c.name());
    for &v in vals {
        sink.float(Some(v));
    }
    let outputs = &columns.outputs;
    let base = base.clone();
    let resolved = cache.resolve(&base);
    match &resolved {
        Ok((o, _)) => {
            sink.int(Some(o.p as i64));
            sink.int(Some(o.q as i64));
        }
        Err(_) => {
            sink.int(None);
            sink.int(None);
        }
    }
    let figures = outputs
        .iter()
        .any(|o| MARGIN_OUTPUTS.contains(&o.as_str()))
        .then(|| {
            resolved
                .clone()
                .and_then(|(order, params)| cache.margins(c, order, &base, &params, None))
        });
    let robust = columns.robust.as_ref().map(|(ranges, max_cells)| {
        let opts = RobustOptions {
            max_cells: *max_cells,
            ..RobustOptions::default()
        };
        robust_loop_at(c, &base, ranges).and_then(|lp| lp.prove(&opts))
    });
    let result = resolved.and_then(|(order, params)| cache.verdict(c, order, &base, &params));
    for out in outputs {
        if let Some(r) = robust
            .as_ref()
            .filter(|_| ROBUST_OUTPUTS.contains(&out.as_str()))
        {
            match (out.as_str(), r) {
                ("robust", Ok(r)) => sink.text(&r.verdict.to_string()),
                ("robust", Err(_)) => sink.text("error"),
                (_, r) => sink.int(r.as_ref().ok().map(|r| r.cells as i64)),
            }
            continue;
        }
        if let Some(m) = figures
            .as_ref()
            .filter(|_| MARGIN_OUTPUTS.contains(&out.as_str()))
        {
            let m = m.as_ref().ok();
            sink.float(m.and_then(|m| match out.as_str() {
                "gain_margin_db" => m.gain_margin_db,
                "phase_margin_deg" => m.phase_margin_deg,
                "delay_margin" => m.delay_margin,
                "ms" => Some(m.ms),
                _ => Some(m.noise_gain_hf).filter(|g| g.is_finite()),
            }));
            continue;
        }
        match &result {
            Err(_) => match out.as_str() {
                "verdict" => sink.text("error"),
                "unstable_count_eig" | "zero_roots" => sink.int(None),
                "certified" => sink.boolean(None),
                _ => sink.float(None),
            },
            Ok(v) => match out.as_str() {
                "verdict" => sink.text(&v.verdict.to_string()),
                "margin" => sink.float(v.margin),
                "margin_s" => sink.float(v.margin_s),
                "unstable_count_eig" => sink.int(Some(v.unstable_count as i64)),
                "zero_roots" => sink.int(Some(v.zero_roots as i64)),
                "certified" => sink.boolean(Some(v.certified)),
                "pole_re" => sink.float(v.dominant_pole.map(|p| p.re)),
                "pole_im" => sink.float(v.dominant_pole.map(|p| p.im)),
                "damping" => sink.float(v.damping),
                _ => sink.float(None),
            },
        }
    }
    sink.end();
}

/// The rows of a sweep at given points, element-wise (no outer product): row `i` is `base` with
/// each parameter `params[k].0` set to `params[k].1[i]`, for `controllers[i]` (or the only
/// controller), with the columns of a sweep over these parameters
/// ([`SweepSpec::header`]: `index, controller, <params>, p, q, <outputs>`), computed in parallel
/// on `threads` threads (`None`: all cores). Every value is checked before any work starts: the
/// first bad one is the error, with the message a sweep gives.
///
/// ```
/// use foadrc::sweep::{evaluate_points, Base, Param};
/// use foadrc::Controller;
/// let k = [50.0, 150.0, 450.0];
/// let outputs = ["verdict".to_string(), "margin".to_string()];
/// let table = evaluate_points(&Base::default(), &[Controller::Ifadrc], &[(Param::K, &k)], &outputs, Some(1)).unwrap();
/// assert_eq!(table.rows(), 3);
/// assert_eq!(table.texts("verdict").unwrap(), ["stable", "stable", "stable"]);
/// ```
pub fn evaluate_points(
    base: &Base,
    controllers: &[Controller],
    params: &[(Param, &[f64])],
    outputs: &[String],
    threads: Option<usize>,
) -> Result<SweepTable> {
    evaluate_points_over(base, controllers, params, outputs, &[], threads)
}

/// [`evaluate_points`] with the `robust` outputs over the box `uncertain` (`NAME=LO:HI` each,
/// as [`SweepSpec::uncertain`]): every point's controller proven or refuted over it.
///
/// ```
/// use foadrc::sweep::{evaluate_points_over, Base, Param};
/// use foadrc::Controller;
/// let k = [150.0];
/// let outputs = ["verdict".to_string(), "robust".to_string()];
/// let uncertain = ["b0=0.5:2".to_string()];
/// let table = evaluate_points_over(&Base::default(), &[Controller::Ifadrc], &[(Param::K, &k)], &outputs, &uncertain, Some(1)).unwrap();
/// assert_eq!(table.texts("robust").unwrap(), ["robustly stable"]);
/// ```
pub fn evaluate_points_over(
    base: &Base,
    controllers: &[Controller],
    params: &[(Param, &[f64])],
    outputs: &[String],
    uncertain: &[String],
    threads: Option<usize>,
) -> Result<SweepTable> {
    let n = params
        .first()
        .map(|p| p.1.len())
        .unwrap_or(controllers.len().max(1));
    if controllers.is_empty() || (controllers.len() != 1 && controllers.len() != n) {
        return Err(Error::invalid(
            "controller",
            format!("{} controllers for {n} points", controllers.len()),
            "one controller, or one per point",
        ));
    }
    for (i, (p, v)) in params.iter().enumerate() {
        if v.len() != n {
            return Err(Error::invalid(
                "parameters",
                format!(
                    "{} has {} values, {} has {n}",
                    p.name(),
                    v.len(),
                    params[0].0.name()
                ),
                "the same number of values for every parameter (element-wise)",
            ));
        }
        if params[..i].iter().any(|q| q.0 == *p) {
            return Err(Error::invalid(
                "parameters",
                p.name(),
                "each parameter once",
            ));
        }
    }
    for (i, o) in outputs.iter().enumerate() {
        if !super::spec::OUTPUTS.contains(&o.as_str()) || outputs[..i].contains(o) {
            return Err(Error::invalid(
                "outputs",
                o,
                "distinct names among verdict, margin, margin_s, unstable_count_eig, zero_roots, certified, pole_re, pole_im, damping, gain_margin_db, phase_margin_deg, delay_margin, ms, noise_gain, robust, robust_cells",
            ));
        }
    }
    base.validate()?;
    let spec = SweepSpec {
        base: base.clone(),
        axes: vec![],
        controllers: controllers.to_vec(),
        outputs: outputs.to_vec(),
        chunk_size: 1,
        uncertain: uncertain.to_vec(),
        robust_max_cells: None,
    };
    spec.validate()?;
    let columns = Columns::of(&spec)?;
    for r in columns.robust.iter().flat_map(|(ranges, _)| ranges) {
        if let Some((p, _)) = params.iter().find(|(p, _)| p.name() == r.param.name()) {
            return Err(Error::invalid(
                "uncertain",
                p.name(),
                "a parameter that is not also an axis (a point's box would ignore the point's value)",
            ));
        }
    }
    let fixed = base.with_b_fixed();
    for (p, v) in params {
        for &x in v.iter() {
            fixed.check(*p, x)?;
        }
    }
    let mut header = vec!["index".to_string(), "controller".to_string()];
    header.extend(params.iter().map(|p| p.0.name().to_string()));
    header.extend(["p", "q"].map(String::from));
    header.extend(outputs.iter().cloned());
    let block = 256usize;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| Error::Numerical(format!("thread pool: {e}")))?;
    let blocks: Vec<SweepTable> = pool.install(|| {
        (0..n.div_ceil(block))
            .into_par_iter()
            .map_init(SolverCache::default, |cache, b| {
                let mut table = SweepTable::empty(&header);
                let mut vals = vec![0.0; params.len()];
                for i in b * block..((b + 1) * block).min(n) {
                    let mut point = fixed.clone();
                    for (k, (p, v)) in params.iter().enumerate() {
                        point.set(*p, v[i]);
                        vals[k] = v[i];
                    }
                    let c = controllers[if controllers.len() == 1 { 0 } else { i }];
                    let sink = &mut ColumnSink {
                        table: &mut table,
                        k: 0,
                    };
                    emit_point(&columns, cache, i as u64, c, &point, &vals, sink);
                }
                table
            })
            .collect()
    });
    SweepTable::concat(&header, blocks)
}

/// What a sweep with an input delay should say: its verdicts come from the argument principle,
/// which gives no roots, so the margin and pole columns of those rows are empty.
fn delay_notes(spec: &SweepSpec) -> Vec<String> {
    let delayed = spec.base.delay > 0.0 || spec.axes.iter().any(|a| a.param == Param::Delay);
    if !delayed {
        return vec![];
    }
    vec!["rows with a delay > 0: verdict and unstable count by the argument principle on the imaginary axis (a quasi-polynomial has no companion roots), so margin, margin_s, pole and damping are empty there".into()]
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
    /// Remove the files of an earlier run in `out_dir` first (else they are an error).
    pub force: bool,
    /// Threads (`0`: all cores).
    pub threads: usize,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Stop after this many chunks have been computed (for tests of interruption).
    pub max_chunks: Option<u64>,
    /// Tables written beside the dataset when the sweep is complete (`--table csv|json`).
    pub tables: TableFormats,
    /// Bisect every crossing of the maps' stability boundary on the verdict along its grid edge
    /// (instead of interpolating the margin linearly).
    pub refine_boundary: bool,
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
        if self.resume && self.force {
            return Err(Error::invalid(
                "force",
                "--force with --resume",
                "one of them: --resume continues a run, --force starts over",
            ));
        }
        if self.out_dir.is_none() && self.force {
            return Err(Error::invalid(
                "force",
                "--force",
                "an --out DIR whose earlier run to remove",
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
            force: false,
            threads: 0,
            progress: false,
            max_chunks: None,
            tables: TableFormats::default(),
            refine_boundary: false,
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
    /// The final table as CSV (header + rows) when complete and asked for: always without an
    /// output directory, with one when `sweep.csv` was written (`--table csv`).
    #[serde(skip)]
    pub csv: Option<String>,
    /// The same table, parsed once (maps, counts and JSON read it).
    #[serde(skip)]
    pub table: Option<SweepTable>,
    /// What the run could not do as asked (a format limit, ...), in words.
    pub notes: Vec<String>,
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
        prepare_dir(dir, spec, opts.resume, opts.force)?;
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
    let header: Vec<String> = spec.header().split(',').map(str::to_string).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| Error::Numerical(format!("thread pool: {e}")))?;
    let in_memory: Vec<(u64, String, Option<SweepTable>)> = pool.install(|| {
        todo.par_iter()
            .map(|&chunk| -> Result<(u64, String, Option<SweepTable>)> {
                // Rows of a chunk in blocks, also in parallel, joined in order.
                let rows = chunk_rows(spec, chunk);
                let starts: Vec<u64> = (rows.start..rows.end).step_by(ROW_BLOCK as usize).collect();
                let block_rows = |start: u64| start..(start + ROW_BLOCK).min(rows.end);
                let mut kept = None;
                let text = if let Some(dir) = &opts.out_dir {
                    // Typed columns straight into the Parquet part: no text in between.
                    let blocks: Vec<SweepTable> = starts
                        .into_par_iter()
                        .map_init(SolverCache::default, |cache, start| {
                            let mut t = SweepTable::empty(&header);
                            for i in block_rows(start) {
                                push_row(&plan, cache, i, &mut t);
                            }
                            t
                        })
                        .collect();
                    let table = SweepTable::concat(&header, blocks)?;
                    write_chunk(dir, spec, chunk, &table)?;
                    kept = Some(table);
                    String::new()
                } else {
                    let blocks: Vec<String> = starts
                        .into_par_iter()
                        .map_init(SolverCache::default, |cache, start| {
                            let mut text = String::with_capacity(160 * ROW_BLOCK as usize);
                            for i in block_rows(start) {
                                write_row(&plan, cache, i, &mut text);
                            }
                            text
                        })
                        .collect();
                    blocks.concat()
                };
                bar.inc(1);
                Ok((chunk, text, kept))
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
        table: None,
        notes: delay_notes(spec),
    };
    if let Some(dir) = &opts.out_dir {
        if (0..chunks).all(|c| chunk_ok(dir, spec, c)) {
            // Computed now in full: the tables in memory are the parts' rows; else read the parts.
            let table = if computed == chunks {
                let mut parts = in_memory;
                parts.sort_by_key(|r| r.0);
                let parts = parts
                    .into_iter()
                    .map(|(_, _, t)| t.ok_or_else(|| Error::System("a part without rows".into())))
                    .collect::<Result<Vec<_>>>()?;
                SweepTable::concat(&header, parts)?
            } else {
                assemble(dir, spec)?
            };
            summary.csv = write_tables(dir, spec, &table, opts.tables, &mut summary.notes)?;
            summary.complete = true;
            summary.table = Some(table);
        }
    } else if computed == chunks {
        let mut rows = in_memory;
        rows.sort_by_key(|r| r.0);
        let mut csv = spec.header() + "\n";
        for (_, t, _) in rows {
            csv.push_str(&t);
        }
        summary.complete = true;
        summary.table = Some(SweepTable::parse(&csv)?);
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
