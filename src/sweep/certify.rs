//! `tune` certifies its design: the search runs on box points ([`super::design()`]), then the
//! result is proven over the whole box by [`crate::analysis::robust`] (stability, and `Ms`, the
//! phase and the delay margin when limited). A counterexample (a certified-unstable point, a
//! point violating the `Ms` limit, a plant whose phase or delay margin is below the limit) joins
//! the box points and the search runs again, at most [`MAX_ROUNDS`] times. Every limit is then
//! reported as *proven over the box* or *checked at points only* (the noise gain and the sampled
//! loop are point checks; so is everything when `mu`, the observer's own order, is uncertain).
//!
//! With a sampling rate the figures constrained are the certified sampled verdict's at every box
//! point ([`super::design()`]); what is proven over the box is the stability of the continuous
//! loop with the hold's `T/2` in the delay (the first filter of the search). The sampled `Ms`
//! and margins are certified at the box points, not between them: they are *checked at points
//! only*, and the `T/2` loop's Ms and margins, an approximation of them, are not claimed.

use super::design::{design_with, Design, DesignSpec, Stage};
use super::point::{Base, Param};
use super::tune::UncertaintyBox;
use crate::analysis::robust::{
    BoxPoint, DelayMarginProof, PhaseMarginProof, Range, RobustLoop, RobustOptions, RobustVerdict,
    Uncertain,
};
use crate::error::Result;
use crate::model::Controller;

/// Most redesigns after counterexamples.
pub const MAX_ROUNDS: usize = 4;

/// What is proven about a design over the box.
pub const PROVEN: &str = "proven over the box";
pub use super::design::POINTS_ONLY;
/// Without a box the figures are those of the one loop there is.
pub const NO_BOX: &str = "no box (the point)";

/// The robust loop of a design at `(k, omega_o)` over `uncertainty` (the hold's `T/2` added to
/// the delay, as the design's figures have it); `None` when the box holds `mu`.
pub fn robust_loop(
    controller: Controller,
    base: &Base,
    uncertainty: &UncertaintyBox,
    k: f64,
    omega_o: f64,
    hold_delay: f64,
) -> Result<Option<RobustLoop>> {
    let mut point = base.with_b_fixed();
    point.k = k;
    point.omega_o = omega_o;
    let mut ranges = Vec::new();
    for &(p, lo, hi) in &uncertainty.ranges {
        let param = match p {
            Param::A0 => Uncertain::A0,
            Param::B0 => Uncertain::B0,
            Param::B => Uncertain::B,
            Param::Delay => Uncertain::Delay,
            Param::Named(n) => Uncertain::Named(n.to_string()),
            Param::Mu | Param::K | Param::OmegaO => return Ok(None),
        };
        let shift = if p == Param::Delay { hold_delay } else { 0.0 };
        ranges.push(Range {
            param,
            lo: lo + shift,
            hi: hi + shift,
        });
    }
    point.delay += hold_delay;
    robust_loop_at(controller, &point, &ranges).map(Some)
}

pub use super::point::robust_loop_at;

/// [`super::design()`], certified over the box (see the module doc). The design's constraints carry
/// their `proof`; the notes say what was proven, what was added to the box and why.
pub fn certified_design(
    controller: Controller,
    base: &Base,
    uncertainty: &UncertaintyBox,
    spec: &DesignSpec,
) -> Result<Design> {
    certified_design_with(controller, base, uncertainty, spec, &|_| {})
}

/// [`certified_design`], telling `progress` where it is.
pub fn certified_design_with(
    controller: Controller,
    base: &Base,
    uncertainty: &UncertaintyBox,
    spec: &DesignSpec,
    progress: &(dyn Fn(Stage) + Sync),
) -> Result<Design> {
    let mut ub = uncertainty.clone();
    let mut notes = Vec::new();
    // A redesign that returns the same design after its counterexample joined the box (the
    // point figures meet the limit there, at the rounding of the figures) ends the rounds.
    let mut previous = None;
    for round in 0..=MAX_ROUNDS {
        let mut d = design_with(controller, base, &ub, spec, progress)?;
        progress(Stage::Proof { round });
        let hold = d.hold_delay.unwrap_or(0.0);
        let Some(lp) = robust_loop(controller, base, &ub, d.k, d.omega_o, hold)? else {
            notes.push(
                "mu (the observer's own order) is uncertain: every limit is checked at the box points only"
                    .to_string(),
            );
            mark(&mut d, Proven::default());
            d.notes.extend(notes);
            return Ok(d);
        };
        if lp.ranges.is_empty() {
            // No box: the point figures are the whole truth.
            for c in &mut d.constraints {
                c.proof = NO_BOX;
            }
            return Ok(d);
        }
        let continuous = spec.sampling.is_none();
        let (report, delay_margin, phase_margin) = prove_limits(&lp, spec)?;
        let stable = report.verdict == RobustVerdict::RobustlyStable;
        let ms_proven = report.ms.as_ref().and_then(|m| m.proven) == Some(true);
        // A counterexample to stability, or the point where |S| exceeds the limit, or a plant
        // of the box whose delay margin is below the limit.
        let refuting = match (&report.counterexample, &report.ms, &delay_margin) {
            (Some(c), _, _) => Some((c.point.clone(), "certified unstable")),
            (None, Some(m), _) if m.violated => Some((m.at.clone(), "violates the Ms limit")),
            (None, _, Some(d)) if d.counterexample.is_some() => {
                Some((dm_plant(&lp, d), "has a delay margin below the limit"))
            }
            _ => phase_margin
                .as_ref()
                .and_then(|p| p.counterexample.clone())
                .map(|p| (p, "has a phase margin below the limit")),
        };
        let dm_proven = delay_margin
            .as_ref()
            .is_some_and(|d| d.verdict == RobustVerdict::RobustlyStable);
        let pm_proven = phase_margin
            .as_ref()
            .is_some_and(|p| p.verdict == RobustVerdict::RobustlyStable);
        match refuting {
            Some((point, why)) if round < MAX_ROUNDS && previous != Some((d.k, d.omega_o)) => {
                previous = Some((d.k, d.omega_o));
                let values: Vec<(Param, f64)> = point
                    .values
                    .iter()
                    .map(|(n, v)| {
                        let p: Param = n.parse().expect("a box parameter");
                        let shift = if p == Param::Delay { hold } else { 0.0 };
                        (p, v - shift)
                    })
                    .collect();
                notes.push(format!(
                    "round {}: K = {}, omega_o = {} {why} at {}: the point joins the box and the search runs again",
                    round + 1,
                    crate::format::number(d.k),
                    crate::format::number(d.omega_o),
                    values
                        .iter()
                        .map(|(p, v)| format!("{} = {}", p.name(), crate::format::number(*v)))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
                ub.extra_points.push(values);
                continue;
            }
            _ => {}
        }
        notes.push(verdict_note(&report, hold));
        if !continuous {
            notes.push(
                "Ms, the phase, gain and delay margins and the noise gain are the certified sampled verdict's at every box point (checked at points only)".into(),
            );
        }
        if let Some(pm) = &phase_margin {
            notes.push(phase_margin_note(pm));
        }
        if let Some(dm) = &delay_margin {
            notes.push(delay_margin_note(dm));
        }
        mark(
            &mut d,
            Proven {
                stable,
                ms: stable && ms_proven,
                phase_margin: pm_proven,
                delay_margin: dm_proven,
            },
        );
        d.notes.extend(notes);
        return Ok(d);
    }
    unreachable!("the loop returns in its last round")
}

/// The proofs over the box of a design's loop: stability (and `Ms` against its limit), then,
/// once stability is proven, the delay margin (the box's delay widened by the limit) and the
/// phase margin. With a sampling rate only stability is proven (see the module documentation).
#[allow(clippy::type_complexity)]
fn prove_limits(
    lp: &RobustLoop,
    spec: &DesignSpec,
) -> Result<(
    crate::analysis::robust::RobustReport,
    Option<DelayMarginProof>,
    Option<PhaseMarginProof>,
)> {
    let continuous = spec.sampling.is_none();
    let opts = RobustOptions {
        max_ms: spec.limits.max_ms.filter(|_| continuous),
        ..RobustOptions::default()
    };
    let report = lp.prove(&opts)?;
    let stable = report.verdict == RobustVerdict::RobustlyStable;
    let delay_margin = match spec.limits.min_delay_margin {
        Some(t) if stable && continuous => Some(lp.prove_delay_margin(t, &opts)?),
        _ => None,
    };
    let phase_margin = match spec.limits.min_phase_margin {
        Some(deg) if stable && continuous => Some(lp.prove_phase_margin(deg, &opts)?),
        _ => None,
    };
    Ok((report, delay_margin, phase_margin))
}

/// What the proof found, in one sentence for the design's notes.
fn verdict_note(report: &crate::analysis::robust::RobustReport, hold: f64) -> String {
    let hold_note = if hold > 0.0 {
        format!(
            " (continuous loop with the hold's T/2 = {} s in the delay)",
            crate::format::number(hold)
        )
    } else {
        String::new()
    };
    match report.verdict {
        RobustVerdict::RobustlyStable => format!(
            "stability proven over the whole box{hold_note} ({} cells){}",
            report.cells,
            report
                .ms
                .as_ref()
                .map(|m| match m.proven {
                    Some(true) => format!(
                        "; Ms <= {:.4} certified over the box ({:.4} attained)",
                        m.upper, m.attained
                    ),
                    _ if m.violated => format!(
                        "; Ms {:.4} exceeds the limit at a box point (after the redesigns)",
                        m.attained
                    ),
                    _ => format!(
                        "; Ms over the box certified <= {:.4}, {:.4} attained: the limit is not proven",
                        m.upper, m.attained
                    ),
                })
                .unwrap_or_default()
        ),
        RobustVerdict::NotRobustlyStable => format!(
            "the design is NOT stable over the whole box{hold_note}: certified unstable at {} (after the redesigns)",
            report
                .counterexample
                .as_ref()
                .map(|c| c
                    .point
                    .values
                    .iter()
                    .map(|(n, v)| format!("{n} = {}", crate::format::number(*v)))
                    .collect::<Vec<_>>()
                    .join(", "))
                .unwrap_or_default()
        ),
        RobustVerdict::Undecided => format!(
            "stability over the whole box undecided{hold_note}: {}",
            report.notes.join("; ")
        ),
    }
}

/// Which of a design's limits are proven over the box.
#[derive(Debug, Clone, Copy, Default)]
struct Proven {
    stable: bool,
    ms: bool,
    phase_margin: bool,
    delay_margin: bool,
}

fn mark(d: &mut Design, proven: Proven) {
    for c in &mut d.constraints {
        c.proof = match c.name {
            "stable" if proven.stable => PROVEN,
            "ms" if proven.ms => PROVEN,
            "phase_margin_deg" if proven.phase_margin => PROVEN,
            "delay_margin" if proven.delay_margin => PROVEN,
            _ => POINTS_ONLY,
        };
    }
}

/// What the phase-margin proof found, for the design's notes.
fn phase_margin_note(p: &PhaseMarginProof) -> String {
    let limit = crate::format::number(p.limit);
    match p.verdict {
        RobustVerdict::RobustlyStable => format!(
            "phase margin >= {limit} deg proven over the whole box ({} cells)",
            p.cells
        ),
        RobustVerdict::NotRobustlyStable => format!(
            "phase margin >= {limit} deg NOT met over the whole box{} (after the redesigns)",
            p.phase_margin_deg
                .map(|pm| format!(": {} deg at a point of the box", crate::format::number(pm)))
                .unwrap_or_default()
        ),
        RobustVerdict::Undecided => format!(
            "phase margin >= {limit} deg over the whole box undecided: {}",
            p.notes.join("; ")
        ),
    }
}

/// The plant of the box behind a delay-margin counterexample: its coordinates, with the total
/// delay brought back into the box's own delay range (the rest is the extra delay at which the
/// loop is lost).
fn dm_plant(lp: &crate::analysis::robust::RobustLoop, d: &DelayMarginProof) -> BoxPoint {
    let own_hi = lp
        .ranges
        .iter()
        .find(|r| r.param == Uncertain::Delay)
        .map_or(lp.delay, |r| r.hi);
    let mut point = d
        .counterexample
        .as_ref()
        .map(|c| c.point.clone())
        .unwrap_or(BoxPoint { values: vec![] });
    let has_delay_range = lp.ranges.iter().any(|r| r.param == Uncertain::Delay);
    point
        .values
        .retain(|(n, _)| n != "delay" || has_delay_range);
    for (n, v) in &mut point.values {
        if n == "delay" {
            *v = v.min(own_hi);
        }
    }
    point
}

/// What the delay-margin proof found, for the design's notes.
fn delay_margin_note(d: &DelayMarginProof) -> String {
    let limit = crate::format::number(d.limit);
    match d.verdict {
        RobustVerdict::RobustlyStable => format!(
            "delay margin >= {limit} s proven over the whole box ({} cells)",
            d.cells
        ),
        RobustVerdict::NotRobustlyStable => format!(
            "delay margin >= {limit} s NOT met over the whole box: a plant of the box has delay margin <= {} s (after the redesigns)",
            crate::format::number(d.margin_at_most.unwrap_or(d.limit))
        ),
        RobustVerdict::Undecided => format!(
            "delay margin >= {limit} s over the whole box undecided: {}",
            d.notes.join("; ")
        ),
    }
}
