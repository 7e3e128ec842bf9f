//! The phase margin proven over the box: [`RobustLoop::prove_phase_margin`].
//!
//! **Why it is a zero-exclusion proof.** The phase margin is the distance of the loop's phase
//! at its gain crossovers (`|L(j omega)| = 1`) from `-180` degrees, at the crossover nearest to
//! instability. `PM >= phi_min` at a point of the box says that no crossover has a phase within
//! `phi_min` of `-180` degrees, i.e. `1 + e^{j phi} L(j omega) != 0` for every `omega >= 0` and
//! every `phi` in `[-phi_min, phi_min]`; multiplied by `D A`, that is
//! `f_phi(j omega) = D A + e^{j phi} e^{-j omega tau} N B != 0`. So the proof is the branch and
//! bound of [`RobustLoop::prove`] with `phi` as one more interval dimension of every cell (the
//! enclosure's delay factor takes the angle `phi - omega tau`); above `Omega` the leading terms
//! give `|L| < 1`, no crossover at all. With the loop stable on the box (proven first, by the
//! same search with `phi = 0`), the exclusion is a proof of the margin at every point.
//!
//! **Refutations** are points of the box whose phase margin, by the crossover search of
//! [`crate::analysis::margins`], is below the limit: corners and centre first, then the
//! centres of the cells the search could not resolve.

use super::{BoxPoint, RobustLoop, RobustOptions, RobustVerdict};
use crate::error::{Error, Result};
use serde::Serialize;

/// The outcome of [`RobustLoop::prove_phase_margin`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhaseMarginProof {
    /// The margin asked for (degrees).
    pub limit: f64,
    /// `robustly stable`: `PM >= limit` proven on the whole box (and the loop stable there);
    /// `not robustly stable`: a point of the box whose margin is below the limit, or whose
    /// loop is unstable; `undecided` within the budget.
    pub verdict: RobustVerdict,
    /// For `not robustly stable`: where.
    pub counterexample: Option<BoxPoint>,
    /// The phase margin there (degrees; `None` where the loop is unstable).
    pub phase_margin_deg: Option<f64>,
    /// Cells evaluated (both searches).
    pub cells: usize,
    /// Why undecided, what was assumed.
    pub notes: Vec<String>,
}

impl RobustLoop {
    /// Prove `phase margin >= min_phase_margin` (degrees) at every point of the box, or find a
    /// point of the box below it (see the module doc).
    pub fn prove_phase_margin(
        &self,
        min_phase_margin: f64,
        opts: &RobustOptions,
    ) -> Result<PhaseMarginProof> {
        if !(min_phase_margin > 0.0 && min_phase_margin < 180.0) {
            return Err(Error::invalid(
                "min_phase_margin",
                min_phase_margin,
                "a phase margin in (0, 180) degrees",
            ));
        }
        self.validate()?;
        let mut out = PhaseMarginProof {
            limit: min_phase_margin,
            verdict: RobustVerdict::Undecided,
            counterexample: None,
            phase_margin_deg: None,
            cells: 0,
            notes: vec![],
        };
        let below = |theta: &[f64]| -> Option<(BoxPoint, f64)> {
            let pm = self.point_margins(theta).ok()?.phase_margin_deg?;
            (pm < min_phase_margin).then(|| (self.point(theta), pm))
        };
        let refute_at = |points: &[Vec<f64>], out: &mut PhaseMarginProof| -> bool {
            for p in points {
                if let Some((point, pm)) = below(&self.snap(p)) {
                    out.verdict = RobustVerdict::NotRobustlyStable;
                    out.counterexample = Some(point);
                    out.phase_margin_deg = Some(pm);
                    return true;
                }
            }
            false
        };
        if refute_at(&self.corner_points(), &mut out) {
            return Ok(out);
        }
        let opts = RobustOptions {
            max_ms: None,
            ..opts.clone()
        };
        // The loop itself first: a margin is only a figure of a stable loop.
        let stability = self.prove(&opts)?;
        out.cells = stability.cells;
        match stability.verdict {
            RobustVerdict::NotRobustlyStable => {
                out.verdict = RobustVerdict::NotRobustlyStable;
                out.counterexample = stability.counterexample.map(|c| c.point);
                out.notes
                    .push("the loop is unstable at that point: no phase margin there".into());
                return Ok(out);
            }
            RobustVerdict::Undecided => {
                out.notes
                    .push("stability over the box is undecided, so is the margin".into());
                out.notes.extend(stability.notes);
                return Ok(out);
            }
            RobustVerdict::RobustlyStable => {}
        }
        let rotated = self.prove_rotated(&opts, Some(min_phase_margin.to_radians()))?;
        out.cells += rotated.cells;
        match rotated.verdict {
            RobustVerdict::RobustlyStable => out.verdict = RobustVerdict::RobustlyStable,
            _ => {
                let centres: Vec<Vec<f64>> = rotated
                    .open_cells
                    .iter()
                    .map(|c| c.ranges.iter().map(|(_, lo, hi)| 0.5 * (lo + hi)).collect())
                    .collect();
                if !refute_at(&centres, &mut out) {
                    out.notes.push(format!(
                        "a crossover within {min_phase_margin} degrees of -180 could be neither excluded nor found at a point ({} cells)",
                        rotated.cells
                    ));
                    out.notes.extend(rotated.notes);
                }
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::robust::Range;
    use crate::math::order::Order;
    use crate::model::plant::{PlantTemplate, PlantValues};
    use crate::model::{Controller, Params};

    fn paper_loop(c: Controller, ranges: &[&str]) -> RobustLoop {
        RobustLoop {
            controller: c,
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
        // A box of zero width: proven just below the point's phase margin (crossover search),
        // refuted just above.
        for c in Controller::ALL {
            let lp = paper_loop(c, &["b0=1:1"]);
            let pm = lp.point_margins(&[1.0]).unwrap().phase_margin_deg.unwrap();
            let opts = RobustOptions::default();
            let proven = lp.prove_phase_margin(pm - 0.5, &opts).unwrap();
            assert_eq!(
                proven.verdict,
                RobustVerdict::RobustlyStable,
                "{c:?} {pm}: {proven:?}"
            );
            let refuted = lp.prove_phase_margin(pm + 0.5, &opts).unwrap();
            assert_eq!(
                refuted.verdict,
                RobustVerdict::NotRobustlyStable,
                "{c:?}: {refuted:?}"
            );
            assert!(refuted.phase_margin_deg.unwrap() < pm + 0.5);
        }
        assert!(paper_loop(Controller::Iadrc, &["b0=1:1"])
            .prove_phase_margin(180.0, &RobustOptions::default())
            .is_err());
    }
}
