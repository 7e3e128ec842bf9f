//! The delay margin proven over the box: [`RobustLoop::prove_delay_margin`].
//!
//! **Why it is the same proof.** The delay margin of a stable loop is the smallest extra input
//! delay at which it is lost, so "`DM >= T` at every point of the box" says: the loop is stable
//! for every point of the box with every extra delay in `[0, T]`. The delay enters the loop only
//! through the total `tau + extra`, so that set of loops is exactly the box with its delay range
//! (or the fixed delay) widened to `[tau_lo, tau_hi + T]`, and the zero-exclusion proof of
//! [`RobustLoop::prove`] over the widened box is a proof of the margin. A certified-unstable
//! point of the widened box, at total delay `tau_c`, is a plant of the box (delay
//! `d = min(tau_hi, tau_c)`) whose loop is lost after an extra delay `tau_c - d <= T`: its delay
//! margin is at most `T`.

use super::{Counterexample, Range, RobustLoop, RobustOptions, RobustVerdict, Uncertain};
use crate::error::{Error, Result};
use serde::Serialize;

/// The outcome of [`RobustLoop::prove_delay_margin`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelayMarginProof {
    /// The margin asked for (s).
    pub limit: f64,
    /// `robustly stable`: `DM >= limit` proven on the whole box; `not robustly stable`: a
    /// plant of the box whose margin is at most `limit`; `undecided` within the budget.
    pub verdict: RobustVerdict,
    /// The total delay range proven (the box's delay widened by `limit`).
    pub delay_range: (f64, f64),
    /// For `not robustly stable`: the certified-unstable point of the widened box (its
    /// `delay` is the total delay).
    pub counterexample: Option<Counterexample>,
    /// For `not robustly stable`: the extra delay at which that plant's loop is lost (`<=
    /// limit`), so its delay margin is at most this.
    pub margin_at_most: Option<f64>,
    /// Cells evaluated.
    pub cells: usize,
    /// Why undecided, what was assumed.
    pub notes: Vec<String>,
}

impl RobustLoop {
    /// The loop whose delay range (or fixed delay) is widened by `extra` seconds at the top.
    pub fn with_extra_delay(&self, extra: f64) -> RobustLoop {
        let mut out = self.clone();
        match out.ranges.iter_mut().find(|r| r.param == Uncertain::Delay) {
            Some(r) => r.hi += extra,
            None => out.ranges.push(Range {
                param: Uncertain::Delay,
                lo: self.delay,
                hi: self.delay + extra,
            }),
        }
        out
    }

    /// Prove `delay margin >= min_delay_margin` (seconds) at every point of the box, or find a
    /// plant of the box whose margin is at most that (see the module doc).
    pub fn prove_delay_margin(
        &self,
        min_delay_margin: f64,
        opts: &RobustOptions,
    ) -> Result<DelayMarginProof> {
        if !(min_delay_margin.is_finite() && min_delay_margin > 0.0) {
            return Err(Error::invalid(
                "min_delay_margin",
                min_delay_margin,
                "a finite delay margin > 0 (seconds)",
            ));
        }
        self.validate()?;
        let widened = self.with_extra_delay(min_delay_margin);
        let range = widened
            .ranges
            .iter()
            .find(|r| r.param == Uncertain::Delay)
            .map(|r| (r.lo, r.hi))
            .expect("the widened box has a delay range");
        let own_hi = self
            .ranges
            .iter()
            .find(|r| r.param == Uncertain::Delay)
            .map_or(self.delay, |r| r.hi);
        let report = widened.prove(&RobustOptions {
            max_ms: None,
            ..opts.clone()
        })?;
        let margin_at_most = report.counterexample.as_ref().and_then(|c| {
            let total = c.point.values.iter().find(|(n, _)| n == "delay")?.1;
            Some((total - total.min(own_hi)).max(0.0))
        });
        Ok(DelayMarginProof {
            limit: min_delay_margin,
            verdict: report.verdict,
            delay_range: range,
            counterexample: report.counterexample,
            margin_at_most,
            cells: report.cells,
            notes: report.notes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::margins::margins;
    use crate::math::order::Order;
    use crate::model::plant::{PlantTemplate, PlantValues};
    use crate::model::Plant;
    use crate::model::{Controller, Params};

    fn paper_loop(ranges: &[&str]) -> RobustLoop {
        RobustLoop {
            controller: Controller::Ifadrc,
            order: Order::parse("0.8").unwrap(),
            params: Params::paper(),
            plant: PlantTemplate::parse("b0/(s^mu + a0)").unwrap(),
            values: PlantValues::new(),
            delay: 0.0,
            ranges: ranges.iter().map(|r| Range::parse(r).unwrap()).collect(),
            q_max: 100,
        }
    }

    #[test]
    fn the_proven_margin_brackets_the_point_margin() {
        // At a box of zero width the proof must agree with the point's delay margin (computed
        // by crossover search, a different method): proven just below it, refuted just above.
        let lp = paper_loop(&["b0=1:1"]);
        let order = Order::parse("0.8").unwrap();
        let plant = Plant::paper();
        let dm = margins(Controller::Ifadrc, order, &Params::paper(), &plant, None)
            .unwrap()
            .delay_margin
            .unwrap();
        let opts = RobustOptions::default();
        let below = lp.prove_delay_margin(0.98 * dm, &opts).unwrap();
        assert_eq!(below.verdict, RobustVerdict::RobustlyStable, "{below:?}");
        let above = lp.prove_delay_margin(1.02 * dm, &opts).unwrap();
        assert_eq!(above.verdict, RobustVerdict::NotRobustlyStable, "{above:?}");
        let at_most = above.margin_at_most.unwrap();
        assert!(
            at_most <= 1.02 * dm && at_most >= 0.98 * dm,
            "{at_most} vs {dm}"
        );
    }

    #[test]
    fn a_delay_range_is_widened_at_its_top() {
        let lp = paper_loop(&["b0=0.5:2", "delay=0:1e-4"]);
        let w = lp.with_extra_delay(2e-4);
        let d = w
            .ranges
            .iter()
            .find(|r| r.param == Uncertain::Delay)
            .unwrap();
        assert_eq!((d.lo, d.hi), (0.0, 1e-4 + 2e-4));
        assert!(lp
            .prove_delay_margin(-1.0, &RobustOptions::default())
            .is_err());
    }
}
