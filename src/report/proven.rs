//! Section 5.2: the largest box around the paper's point over which each loop is *proven*
//! stable ([`crate::analysis::robust`], `--grow`): in the plant gain and pole `(b0, a0)`, and in
//! the true plant's order (`b0/(s^alpha + a0)` with `alpha` uncertain while the observer keeps
//! `mu = 0.8`).

use crate::analysis::robust::{Range, RobustLoop, RobustOptions, RobustVerdict};
use crate::error::Result;
use crate::math::order::Order;
use crate::model::plant::{PlantTemplate, PlantValues};
use crate::model::{Controller, Params};
use serde::Serialize;

/// The reference boxes (scaled by `r` about the paper's point): `(family, plant, ranges)`.
pub const BOXES: [(&str, &str, &[&str]); 2] = [
    ("gain and pole", "b0/(s^mu + a0)", &["b0=0.5:2", "a0=0:20"]),
    ("plant order", "b0/(s^alpha + a0)", &["alpha=0.7:0.9"]),
];

/// One loop's largest proven box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProvenBox {
    /// Controller.
    pub controller: Controller,
    /// Which uncertainty (`gain and pole`, `plant order`).
    pub family: &'static str,
    /// The reference box (`r = 1`).
    pub reference: Vec<Range>,
    /// The largest proven scaling about the paper's point (`None`: not even the point).
    pub r: Option<f64>,
    /// `r` reached the search's cap.
    pub capped: bool,
    /// The box at `r`.
    pub proven_box: Vec<Range>,
    /// Just beyond `r`: a certified-unstable point of the slightly larger box, if one was
    /// found, as `(name, value)` pairs.
    pub beyond: Option<Vec<(String, f64)>>,
    /// The verdict just beyond `r`.
    pub beyond_verdict: Option<RobustVerdict>,
    /// Proofs run by the bisection.
    pub proofs: usize,
}

fn paper_loop(controller: Controller, plant: &str, ranges: &[&str]) -> Result<RobustLoop> {
    let plant = PlantTemplate::parse(plant)?;
    let mut values = PlantValues::new();
    if plant.index("alpha").is_some() {
        values.insert("alpha".into(), 0.8);
    }
    Ok(RobustLoop {
        controller,
        order: Order::parse(crate::model::PAPER.mu)?,
        params: Params::paper(),
        plant,
        values,
        delay: 0.0,
        ranges: ranges
            .iter()
            .map(|r| Range::parse(r))
            .collect::<Result<_>>()?,
        q_max: crate::math::order::DEFAULT_Q_MAX,
    })
}

/// The rows of Section 5.2: three controllers x the two reference boxes.
pub fn rows() -> Result<Vec<ProvenBox>> {
    let mut out = Vec::new();
    for (family, plant, ranges) in BOXES {
        for controller in Controller::ALL {
            let lp = paper_loop(controller, plant, ranges)?;
            let g = lp.grow(&RobustOptions::default())?;
            let proven_box = g.r.map(|r| lp.scaled(r).ranges).unwrap_or_default();
            out.push(ProvenBox {
                controller,
                family,
                reference: lp.ranges.clone(),
                r: g.r,
                capped: g.capped,
                proven_box,
                beyond: g
                    .beyond
                    .as_ref()
                    .and_then(|b| b.counterexample.as_ref())
                    .map(|c| c.point.values.clone()),
                beyond_verdict: g.beyond.as_ref().map(|b| b.verdict),
                proofs: g.proofs,
            });
        }
    }
    Ok(out)
}
