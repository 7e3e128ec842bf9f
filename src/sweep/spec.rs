//! Sweep specifications: axes, outputs, chunking; TOML spec files with errors that name the
//! file, the line and the key.

use super::point::{Base, Param, PARAM_NAMES};
use crate::analysis::robust::Range;
use crate::error::{Error, Result};
use crate::math::grid::{lin_space, log_space};
use crate::model::Controller;
use serde::{Deserialize, Serialize};
use std::path::Path;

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

/// A lin-grid value rounded to the decimals its step resolves (9 digits below the step's
/// leading digit), so `K = 50` reads `50`, not `49.99999999999999`, and `-0.3 + 0.6 / 2` is 0.
fn tidy_lin(x: f64, step: f64) -> f64 {
    if step == 0.0 || !step.is_finite() {
        return x;
    }
    let decimals = (9 - step.log10().floor() as i64).clamp(0, 17) as usize;
    format!("{x:.decimals$}").parse().unwrap_or(x)
}

/// A log-grid value rounded to 12 significant digits (the grid's own rounding is ~1e-15).
fn tidy_log(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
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
        axis.check_shape()?;
        Ok(axis)
    }

    /// Check the axis's shape (finite, `1 <= n <= 1e8`, log bounds > 0) without building it.
    pub fn check_shape(&self) -> Result<()> {
        let name = "axis";
        match &self.spacing {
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
                if matches!(self.spacing, Spacing::Log(..)) && !(*a > 0.0 && *b > 0.0) {
                    return Err(Error::invalid(
                        name,
                        format!("{}: log:{a}:{b}", self.param.name()),
                        "log spacing needs bounds > 0",
                    ));
                }
            }
            Spacing::Values(v) => {
                if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
                    return Err(Error::invalid(
                        name,
                        self.param.name(),
                        "a non-empty list of finite values",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The axis values, validated for shape ([`Self::check_shape`]).
    pub fn values(&self) -> Result<Vec<f64>> {
        self.check_shape()?;
        Ok(match &self.spacing {
            Spacing::Log(a, b, n) => log_space(*a, *b, *n).into_iter().map(tidy_log).collect(),
            Spacing::Lin(a, b, n) => {
                let step = (b - a).abs() / (*n).max(2).saturating_sub(1) as f64;
                let v = lin_space(*a, *b, *n);
                v.into_iter().map(|x| tidy_lin(x, step)).collect()
            }
            Spacing::Values(v) => v.clone(),
        })
    }

    /// Number of values (0 for an invalid axis, as [`Axis::values`] would fail), without
    /// computing them.
    pub fn len(&self) -> usize {
        if self.check_shape().is_err() {
            return 0;
        }
        match &self.spacing {
            Spacing::Lin(_, _, n) | Spacing::Log(_, _, n) => *n,
            Spacing::Values(v) => v.len(),
        }
    }

    /// No values (an invalid axis)?
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Is this a logarithmic axis (for maps)?
    pub fn is_log(&self) -> bool {
        matches!(self.spacing, Spacing::Log(..))
    }
}

/// The output columns a sweep can write: the root analysis's, then the robustness figures of
/// [`crate::analysis::margins`] (summary values; `noise_gain` is `|U/Y|` as omega -> infinity),
/// which cost ~1 ms per row and are written only when asked for.
pub const OUTPUTS: [&str; 16] = [
    "verdict",
    "margin",
    "margin_s",
    "unstable_count_eig",
    "zero_roots",
    "certified",
    "pole_re",
    "pole_im",
    "damping",
    "gain_margin_db",
    "phase_margin_deg",
    "delay_margin",
    "ms",
    "noise_gain",
    "robust",
    "robust_cells",
];

/// The columns of a sweep that does not name its outputs (the root analysis's).
pub const DEFAULT_OUTPUTS: usize = 9;

/// The columns of the verdict over the box [`SweepSpec::uncertain`] at each point
/// ([`crate::analysis::robust`]): `robust` is `robustly stable`, `not robustly stable` or
/// `undecided` (`error` where the point is rejected), `robust_cells` the cells the proof took.
pub const ROBUST_OUTPUTS: [&str; 2] = ["robust", "robust_cells"];

/// The robustness-figure columns (see [`OUTPUTS`]).
pub const MARGIN_OUTPUTS: [&str; 5] = [
    "gain_margin_db",
    "phase_margin_deg",
    "delay_margin",
    "ms",
    "noise_gain",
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
    /// The uncertainty box of the `robust` outputs, `NAME=LO:HI` each (`b0=0.5:2`,
    /// `alpha=1.1:1.3`, `delay=0:0.9`): every grid point's controller is proven (or refuted)
    /// over this box of plants. Its parameters cannot also be axes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub uncertain: Vec<String>,
    /// Budget of cells of each point's proof (`None`: [`ROBUST_MAX_CELLS`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust_max_cells: Option<usize>,
}

/// The default budget of cells of a sweep's `robust` verdict per point: a point whose box
/// needs more is `undecided` (the paper's loops need at most a few thousand; `foadrc robust`
/// allows [`crate::analysis::robust::DEFAULT_MAX_CELLS`] for one loop).
pub const ROBUST_MAX_CELLS: usize = 20_000;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    controllers: Option<Vec<toml::Spanned<String>>>,
    outputs: Option<Vec<toml::Spanned<String>>>,
    chunk_size: Option<usize>,
    uncertain: Option<Vec<toml::Spanned<String>>>,
    robust_max_cells: Option<usize>,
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
    plant: Option<String>,
    delay: Option<f64>,
    /// `[base.plant_params]`: values of the plant's named parameters.
    plant_params: Option<std::collections::BTreeMap<String, f64>>,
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
            outputs: OUTPUTS[..DEFAULT_OUTPUTS]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            chunk_size: 4096,
            uncertain: vec![],
            robust_max_cells: None,
        }
    }

    /// The uncertainty box of the `robust` outputs, parsed.
    pub fn ranges(&self) -> Result<Vec<Range>> {
        self.uncertain.iter().map(|u| Range::parse(u)).collect()
    }

    /// Set the box of the `robust` outputs and add them to the outputs (in [`OUTPUTS`] order).
    pub fn set_uncertain(&mut self, uncertain: Vec<String>) {
        self.uncertain = uncertain;
        if !self.uncertain.is_empty() && !self.outputs.iter().any(|o| o == "robust") {
            self.outputs.push("robust".into());
            self.outputs = OUTPUTS
                .iter()
                .filter(|o| self.outputs.iter().any(|c| c == *o))
                .map(|s| s.to_string())
                .collect();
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
            base.plant = b.plant;
            base.delay = b.delay.unwrap_or(0.0);
            base.plant_params = b.plant_params.unwrap_or_default();
        }
        base.validate().map_err(|e| {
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
        spec.robust_max_cells = raw.robust_max_cells;
        if let Some(us) = raw.uncertain {
            for u in &us {
                Range::parse(u.get_ref()).map_err(|e| {
                    spec_error(line_of(text, u.span().start), "uncertain", e.to_string())
                })?;
            }
            spec.set_uncertain(us.iter().map(|u| u.get_ref().clone()).collect());
        }
        for ax in &raw.axis {
            let line = line_of(text, ax.span().start);
            let a = ax.get_ref();
            let param_line = line_of(text, a.param.span().start);
            let param: Param = a
                .param
                .get_ref()
                .parse()
                .and_then(|p| spec.base.check_name(p).map(|()| p))
                .map_err(|e: Error| spec_error(param_line, "param", e.to_string()))?;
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
            self.base.check_name(a.param)?;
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
        self.validate_robust()?;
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

    /// The `robust` outputs need a box, a box needs them, and no axis may range over a
    /// parameter of the box.
    fn validate_robust(&self) -> Result<()> {
        let asked = self
            .outputs
            .iter()
            .any(|o| ROBUST_OUTPUTS.contains(&o.as_str()));
        if asked && self.uncertain.is_empty() {
            return Err(Error::invalid(
                "outputs",
                "robust",
                "an uncertainty box for the robust outputs (--uncertain NAME=LO:HI, or uncertain = [...] in the spec)",
            ));
        }
        if !asked && !self.uncertain.is_empty() {
            return Err(Error::invalid(
                "uncertain",
                self.uncertain.join(" "),
                "robust among the outputs (a box is only used by them)",
            ));
        }
        if self.robust_max_cells == Some(0) {
            return Err(Error::invalid("robust_max_cells", 0, "at least 1 cell"));
        }
        let ranges = self.ranges()?;
        for (i, r) in ranges.iter().enumerate() {
            if ranges[..i].iter().any(|o| o.param == r.param) {
                return Err(Error::invalid(
                    "uncertain",
                    r.param.name(),
                    "each parameter once",
                ));
            }
            if let Some(a) = self.axes.iter().find(|a| a.param.name() == r.param.name()) {
                return Err(Error::invalid(
                    "uncertain",
                    a.param.name(),
                    "a parameter that is not also an axis (a point's box would ignore the axis value)",
                ));
            }
        }
        if let (false, Some(c)) = (ranges.is_empty(), self.controllers.first()) {
            // The box against the plant: names it has, a0/b0 where it uses them.
            super::point::robust_loop_at(*c, &self.base.with_b_fixed(), &ranges)?.validate()?;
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
        let per: u64 = self.axes.iter().map(|a| a.len() as u64).product();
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_values_carry_the_precision_they_have() {
        let k = Axis::parse("K=lin:0:100:11").unwrap().values().unwrap();
        let decades: Vec<f64> = (0..=10).map(|i| 10.0 * i as f64).collect();
        assert_eq!(k, decades); // 0.3 * 100 = 30.000000000000004 untidied
        let k = Axis::parse("K=lin:1:1000:500").unwrap().values().unwrap();
        assert!(k.iter().all(|x| format!("{x}").len() <= 14), "{k:?}");
        let z = Axis::parse("a0=lin:-0.3:0.3:3").unwrap().values().unwrap();
        assert_eq!(z, [-0.3, 0.0, 0.3]);
        let mu = Axis::parse("mu=lin:0.05:0.95:91")
            .unwrap()
            .values()
            .unwrap();
        assert_eq!((mu[2], mu[50]), (0.07, 0.55));
        let w = Axis::parse("omega_o=log:1:1e4:5")
            .unwrap()
            .values()
            .unwrap();
        assert_eq!(w, [1.0, 10.0, 100.0, 1000.0, 10000.0]);
    }

    #[test]
    fn axes_parse_and_name_their_errors() {
        let a = Axis::parse("K=log:1:1000:4").unwrap();
        assert_eq!(a.values().unwrap(), vec![1.0, 10.0, 100.0, 1000.0]);
        for text in ["K=log:1:1000:4", "K=lin:0:1:7", "b=1,2,5"] {
            let axis = Axis::parse(text).unwrap();
            assert_eq!(axis.len(), axis.values().unwrap().len(), "{text}");
        }
        let invalid = Axis {
            param: a.param,
            spacing: Spacing::Log(0.0, 10.0, 3),
        };
        assert!(invalid.values().is_err() && invalid.is_empty());
        assert_eq!(
            Axis::parse("a0=-1,0,1").unwrap().values().unwrap(),
            [-1.0, 0.0, 1.0]
        );
        for (bad, names) in [
            ("K", "missing '='"),
            ("K=lin:1:2", "FROM:TO:N"),
            ("K=log:0:1:3", "bounds > 0"),
            ("2x=1,2", "parameter"),
            ("K=lin:1:2:0", "1 <= n"),
        ] {
            let e = Axis::parse(bad).unwrap_err().to_string();
            assert!(e.contains(names), "{bad}: {e}");
        }
    }

    #[test]
    fn toml_specs_report_file_line_and_key() {
        let ok = "controllers = [\"ifadrc\"]\n[base]\nK = 10\n[[axis]]\nparam = \"omega_o\"\nlog = [1, 100, 3]\n";
        let spec = SweepSpec::from_toml(ok, "s.toml").unwrap();
        assert_eq!((spec.total_rows(), spec.base.k), (3, 10.0));
        let bad = "[[axis]]\nparam = \"omega_o\"\nlog = [-1, 100, 3]\n";
        let e = SweepSpec::from_toml(bad, "s.toml").unwrap_err().to_string();
        assert!(e.contains("s.toml:1") && e.contains("omega_o"), "{e}");
        let e = SweepSpec::from_toml("chunk = 3\n", "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.toml"), "{e}");
    }

    #[test]
    fn set_axis_replaces_and_the_header_follows_the_axes() {
        let mut spec = SweepSpec::new(Base::default());
        spec.set_axis(Axis::parse("K=1,2").unwrap());
        spec.set_axis(Axis::parse("K=3,4,5").unwrap());
        assert_eq!(spec.axes.len(), 1);
        assert_eq!(spec.total_rows(), 9);
        assert!(spec.header().starts_with("index,controller,K,p,q,verdict"));
        assert!(spec.validate().is_ok());
        spec.chunk_size = 0;
        assert!(spec
            .validate()
            .unwrap_err()
            .to_string()
            .contains("chunk_size"));
    }
}
