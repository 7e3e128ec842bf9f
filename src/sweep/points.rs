//! The sweep engine's rows at given points, element-wise: [`evaluate_points`] (and
//! [`evaluate_points_over`] with a box for the `robust` outputs), the library's and Python's
//! way to evaluate scattered points in parallel.

use super::point::{Base, Param};
use super::row::{emit_point, ColumnSink, Columns, SolverCache};
use super::spec::SweepSpec;
use super::table::SweepTable;
use crate::error::{Error, Result};
use crate::model::Controller;
use rayon::prelude::*;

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
