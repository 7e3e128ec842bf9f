//! One row of a sweep: the caches of polynomials and solvers shared by a worker's rows
//! ([`SolverCache`]), what a row computes ([`Columns`]) and where its cells go (CSV text or the
//! typed columns of the Parquet parts, [`RowSink`]).

use super::point::robust_loop_at;
use super::point::Base;
use super::spec::{SweepSpec, MARGIN_OUTPUTS, ROBUST_MAX_CELLS, ROBUST_OUTPUTS};
use super::table::{Column, SweepTable};
use crate::analysis::margins::{MarginSolver, Margins};
use crate::analysis::robust::{Range, RobustOptions};
use crate::analysis::stability::{QuickVerdict, VerdictSolver};
use crate::error::Result;
use crate::format::push_number;
use crate::math::order::Order;
use crate::model::{CharPoly, Controller, Params};
use std::collections::HashMap;
use std::fmt::Write as _;

/// What each row computes: the output columns, and the box of the `robust` ones.
pub(super) struct Columns {
    pub(super) outputs: Vec<String>,
    /// The uncertain ranges and the budget of cells per point.
    pub(super) robust: Option<(Vec<Range>, usize)>,
}

impl Columns {
    pub(super) fn of(spec: &SweepSpec) -> Result<Columns> {
        let ranges = spec.ranges()?;
        let robust = (!ranges.is_empty())
            .then(|| (ranges, spec.robust_max_cells.unwrap_or(ROBUST_MAX_CELLS)));
        Ok(Columns {
            outputs: spec.outputs.clone(),
            robust,
        })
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
    pub(super) values: Vec<f64>,
    /// The box point a design search looks at first (the last one that stopped a design).
    pub(super) first_point: usize,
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
pub(super) trait RowSink {
    fn int(&mut self, v: Option<i64>);
    fn float(&mut self, v: Option<f64>);
    fn boolean(&mut self, v: Option<bool>);
    fn text(&mut self, v: &str);
    fn end(&mut self);
}

/// CSV: cells joined by commas, numbers in shortest round-trip form, one line per row.
pub(super) struct CsvSink<'a> {
    pub(super) line: &'a mut String,
    pub(super) first: bool,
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
pub(super) struct ColumnSink<'a> {
    pub(super) table: &'a mut SweepTable,
    pub(super) k: usize,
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

/// One row: `index`, the controller, the point's parameter values `vals`, `p`, `q`, `outputs`.
pub(super) fn emit_point(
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
