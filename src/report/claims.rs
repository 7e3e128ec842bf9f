//! The paper's claims: each status follows from the report's numbers by the rule stated in
//! its evidence, one function per claim.

use super::frequency::BODE_MUS;
use super::{BodeDeviation, FamilySpread, Report};
use crate::analysis::stability::Verdict;
use crate::math::fractional::FracMethod;
use crate::model::Controller;
use crate::output::figures::CurveMetrics;
use crate::paper::audit::AuditRow;
use crate::paper::cases::{
    GainReading, CONTROLLER_GAINS, FIGURE_BAND, FREQUENCY_A0, FREQUENCY_OMEGA_O, PAPER_CFE,
    PLANT_GAINS,
};
use crate::paper::verification::{BEHAVIOUR_FS, BEHAVIOUR_HORIZON};
use serde::Serialize;

/// Status of one claim of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ClaimStatus {
    /// The toolkit's numbers support the claim.
    Confirmed,
    /// The toolkit's numbers contradict it.
    Contradicted,
    /// The numbers cannot settle it (the claim or the set-up is ambiguous), with the reason.
    NotDecidable,
}

impl std::fmt::Display for ClaimStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ClaimStatus::Confirmed => "confirmed",
            ClaimStatus::Contradicted => "contradicted",
            ClaimStatus::NotDecidable => "not decidable",
        })
    }
}

/// One claim of the paper with its computed status.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Claim {
    /// Short id (`"C1"`).
    pub id: String,
    /// Where the paper makes it.
    pub source: String,
    /// The claim, paraphrased.
    pub statement: String,
    /// Computed status.
    pub status: ClaimStatus,
    /// The numbers behind the status and the rule applied.
    pub evidence: String,
}

/// Deviation from `1/s` under which a compensated object counts as "an integrator" (1 dB, 5 deg:
/// within what a Bode plot at the paper's scale can show).
pub const INTEGRATOR_DB: f64 = 1.0;
/// See [`INTEGRATOR_DB`].
pub const INTEGRATOR_DEG: f64 = 5.0;

/// A claim before numbering: where, what, the computed status, the evidence.
struct Finding {
    source: String,
    statement: String,
    status: ClaimStatus,
    evidence: String,
}

fn finding(source: &str, statement: &str, status: ClaimStatus, evidence: String) -> Finding {
    Finding {
        source: source.into(),
        statement: statement.into(),
        status,
        evidence,
    }
}

/// Every claim, numbered `C1, C2, ...` in the order of the paper's argument.
pub(super) fn claims(r: &Report) -> Vec<Claim> {
    let mut all: Vec<Finding> = r.audit.iter().map(printed_formula).collect();
    all.push(theorem1(r));
    all.push(theorem2(r));
    all.extend(fig10(r));
    all.push(fig4(r));
    all.extend(r.family_spreads.iter().map(family));
    all.extend(fig8_9(r));
    all.push(high_band(r));
    all.extend(fig11(r, FracMethod::Gl));
    all.extend(fig11(r, PAPER_CFE));
    all.extend(loop_gain(r));
    all.extend(robustness_figures(r));
    all.extend(sampled_robustness_figures(r));
    all.into_iter()
        .enumerate()
        .map(|(i, f)| Claim {
            id: format!("C{}", i + 1),
            source: f.source,
            statement: f.statement,
            status: f.status,
            evidence: f.evidence,
        })
        .collect()
}

/// `{0.5, 1, 2}`.
fn set_text(values: &[f64]) -> String {
    let v: Vec<String> = values.iter().map(|x| x.to_string()).collect();
    format!("{{{}}}", v.join(", "))
}

/// `1e-2..1e6`.
fn band_text(lo: f64, hi: f64) -> String {
    format!("{lo:.0e}..{hi:.0e}")
}

/// eq. 15-19, 22-25 as printed against the derivation.
fn printed_formula(row: &AuditRow) -> Finding {
    let status = if row.agrees {
        ClaimStatus::Confirmed
    } else {
        ClaimStatus::Contradicted
    };
    let evidence = if row.agrees {
        format!(
            "matches the derivation from the block equations (max relative difference {:.1e}){}",
            row.max_rel_diff,
            if row.note.is_empty() {
                String::new()
            } else {
                format!("; {}", row.note)
            }
        )
    } else {
        format!(
            "differs from the derivation by up to {:.2e} (relative) at {}; corrected form in Section 4",
            row.max_rel_diff, row.worst_at
        )
    };
    let section = match row.equation.as_str() {
        "eq. 15" => "Sec. III-B",
        "eq. 16" | "eq. 17" => "Sec. IV-A",
        "eq. 18" | "eq. 19" => "Sec. IV-B",
        _ => "Sec. IV-C",
    };
    finding(
        &format!("{section}, {}", row.equation),
        &row.claim,
        status,
        evidence,
    )
}

/// Theorem 1 on a grid.
fn theorem1(r: &Report) -> Finding {
    let g = &r.observer_grid;
    let status = if g.unstable > 0 {
        ClaimStatus::Contradicted
    } else if g.marginal == 0 {
        ClaimStatus::Confirmed
    } else {
        ClaimStatus::NotDecidable
    };
    let (mu_lo, mu_hi) = (
        g.mus.first().copied().unwrap_or(f64::NAN),
        g.mus.last().copied().unwrap_or(f64::NAN),
    );
    finding(
        "Sec. III-A, Theorem 1",
        "the IFESO is BIBO stable for all beta1 > 0, beta2 > 0 and mu in (0, 1)",
        status,
        format!(
            "characteristic polynomial s^(1+mu) + beta1 s + beta2 (derived from eq. 5) on {} points (mu = {mu_lo:.2}..{mu_hi:.2}, beta1, beta2 = {:.0e}..{:.0e}, {} each, log): {} stable, {} unstable, {} marginal; smallest margin {:+.4} rad at {}. A grid, not a proof",
            g.cases, g.beta_range.0, g.beta_range.1, g.beta_range.2, g.stable, g.unstable, g.marginal, g.min_margin.0, g.min_margin.1
        ),
    )
}

/// Theorem 2 as a criterion: simulated behaviour and root counts agree with the verdict.
fn theorem2(r: &Report) -> Finding {
    let agree = r.behaviour.iter().filter(|b| b.agrees).count();
    let counts_ok = r.count_check.disagree.is_empty();
    finding(
        "Sec. III-B, Theorem 2",
        "the loop is BIBO stable when every root w_i of eq. 15 satisfies |arg w_i| > pi/(2q)",
        if agree == r.behaviour.len() && counts_ok {
            ClaimStatus::Confirmed
        } else {
            ClaimStatus::Contradicted
        },
        format!(
            "verdict vs {} s simulations at {} kHz: {agree} of {} loops behave as the verdict says (stable, unstable and near-boundary cases); eigenvalue and argument-principle root counts agree on {} of {} loops ({} undecided)",
            BEHAVIOUR_HORIZON,
            BEHAVIOUR_FS.0 / 1000.0,
            r.behaviour.len(),
            r.count_check.agree,
            r.count_check.loops,
            r.count_check.undecided
        ),
    )
}

/// Section V, Fig. 10: the IFADRC's roots at the paper's parameters.
fn fig10(r: &Report) -> Option<Finding> {
    let ifadrc = r
        .paper_roots
        .iter()
        .find(|s| s.controller == Controller::Ifadrc)?;
    Some(finding(
        "Sec. V, Fig. 10",
        "at mu = 0.8, a0 = 10, b0 = b = 1, K = 150, omega_o = 400 all roots of eq. 15 lie in the stable region",
        if ifadrc.verdict == Verdict::Stable {
            ClaimStatus::Confirmed
        } else {
            ClaimStatus::Contradicted
        },
        format!(
            "{} roots, verdict {}, margin {:+.6} rad (certified: {}), {} roots in the sector by the argument principle",
            ifadrc.degree,
            ifadrc.verdict,
            ifadrc.margin.unwrap_or(f64::NAN),
            ifadrc.certified,
            ifadrc
                .unstable_count_winding
                .map(|n| n.to_string())
                .unwrap_or_else(|| "?".into())
        ),
    ))
}

/// Fig. 4: `e_ifo < e_io` everywhere.
fn fig4(r: &Report) -> Finding {
    let (ratio, at) = r.mse_min_ratio;
    let p100 = r.mse_points.iter().find(|p| p.omega == 100.0);
    let (lo, hi, n) = FIGURE_BAND;
    finding(
        "Sec. IV-C, Fig. 4",
        "the IFESO converts the plant into 1/s better than the IESO (e_ifo < e_io)",
        if ratio > 1.0 {
            ClaimStatus::Confirmed
        } else {
            ClaimStatus::Contradicted
        },
        format!(
            "e_io / e_ifo >= {ratio:.3} on all {n} frequencies {} rad/s (smallest at {at:.3e} rad/s){}",
            band_text(lo, hi),
            p100.map(|p| format!("; at 100 rad/s e_io = {:.3e}, e_ifo = {:.3e}", p.e_io, p.e_ifo))
                .unwrap_or_default()
        ),
    )
}

/// Fig. 5-7: `e_ifo` varies less than `e_io` with one parameter.
fn family(s: &FamilySpread) -> Finding {
    let abs_less = s.ifo_absolute < s.io_absolute;
    let dec_less = s.ifo_decades < s.io_decades;
    finding(
        &format!("Sec. IV-C, {}", s.figure.replace("fig", "Fig. ")),
        &format!("e_ifo varies less than e_io when {} changes", s.varied_parameter.name()),
        match (abs_less, dec_less) {
            (true, true) => ClaimStatus::Confirmed,
            (false, false) => ClaimStatus::Contradicted,
            _ => ClaimStatus::NotDecidable,
        },
        format!(
            "{}, {} rad/s: largest spread across the family, absolute e_io {:.3e} vs e_ifo {:.3e}, in decades e_io {:.2} vs e_ifo {:.2}{}",
            s.varied, band_text(s.band.0, s.band.1), s.io_absolute, s.ifo_absolute, s.io_decades, s.ifo_decades,
            if abs_less != dec_less { " (the two measures disagree: e_ifo is tiny but moves by more decades)" } else { "" }
        ),
    )
}

/// Fig. 8-9: `G_ifo` is `1/s` over the band, `G_io` is not.
fn fig8_9(r: &Report) -> Option<Finding> {
    let dev = |c: Controller, mu: f64| {
        r.bode_deviations
            .iter()
            .find(|d| d.controller == c && d.mu == mu)
    };
    let [mu_a, mu_b] = BODE_MUS;
    let io6 = dev(Controller::Iadrc, mu_a)?;
    let io9 = dev(Controller::Iadrc, mu_b)?;
    let ifo6 = dev(Controller::Ifadrc, mu_a)?;
    let ifo9 = dev(Controller::Ifadrc, mu_b)?;
    let fits = |d: &BodeDeviation| d.max_db <= INTEGRATOR_DB && d.max_deg <= INTEGRATOR_DEG;
    let ifo_fits = fits(ifo6) && fits(ifo9);
    let io_fits = fits(io6) || fits(io9);
    Some(finding(
        "Sec. IV-C, Fig. 8-9",
        "G_ifo equals 1/s over the whole band, G_io does not",
        match (ifo_fits, io_fits) {
            (true, false) => ClaimStatus::Confirmed,
            _ => ClaimStatus::Contradicted,
        },
        format!(
            "largest deviation from 1/s over {} rad/s (a0 = {FREQUENCY_A0}, omega_o = {FREQUENCY_OMEGA_O}): G_ifo {:.3} dB / {:.2} deg (mu = {mu_a}), {:.3} dB / {:.2} deg (mu = {mu_b}); G_io {:.2} dB / {:.1} deg (mu = {mu_a}), {:.2} dB / {:.1} deg (mu = {mu_b}); rule: within {INTEGRATOR_DB} dB and {INTEGRATOR_DEG} deg. The paper's Fig. 8 and 9 use different mu ({mu_a} and {mu_b}); both are shown here for both objects",
            band_text(FIGURE_BAND.0, FIGURE_BAND.1),
            ifo6.max_db, ifo6.max_deg, ifo9.max_db, ifo9.max_deg, io6.max_db, io6.max_deg, io9.max_db, io9.max_deg
        ),
    ))
}

/// After Fig. 9: the IFESO's high-frequency estimation does not move with mu.
fn high_band(r: &Report) -> Finding {
    let h = &r.high_band_mu_spread;
    finding(
        "Sec. IV-C, after Fig. 9",
        "as mu changes, the IESO's high-frequency estimation varies greatly while the IFESO's stays unchanged",
        if h.ifo_absolute < 0.01 * h.io_absolute && h.ifo_absolute < 1e-3 {
            ClaimStatus::Confirmed
        } else {
            ClaimStatus::Contradicted
        },
        format!(
            "{}, {} rad/s: spread of e_io {:.3e} (absolute), {:.2} decades; of e_ifo {:.3e}, {:.2} decades; rule: e_ifo spread below 1e-3 and below 1 % of e_io's",
            h.varied, band_text(h.band.0, h.band.1), h.io_absolute, h.io_decades, h.ifo_absolute, h.ifo_decades
        ),
    )
}

/// The 2 % settling time of a curve; a diverging curve never settles.
fn settle(m: &CurveMetrics) -> f64 {
    match m.metrics.settling_time {
        Some(t) if m.metrics.peak_abs < 10.0 => t,
        _ => f64::INFINITY,
    }
}

fn ms(t: f64) -> String {
    if t.is_finite() {
        format!("{:.2} ms", t * 1e3)
    } else {
        "never (2 %)".into()
    }
}

/// The Fig. 11 curve of `c` with `method` (no gain variation).
fn fig11_curve(r: &Report, c: Controller, method: FracMethod) -> Option<&CurveMetrics> {
    r.step_metrics
        .iter()
        .find(|m| m.key.controller == c && m.key.method == method && m.key.gain.is_none())
}

/// Fig. 11: the IFADRC settles first, under Grünwald–Letnikov and under the paper's CFE-5.
fn fig11(r: &Report, method: FracMethod) -> Option<Finding> {
    let io = fig11_curve(r, Controller::Iadrc, method)?;
    let fo = fig11_curve(r, Controller::Fadrc, method)?;
    let ifo = fig11_curve(r, Controller::Ifadrc, method)?;
    let best = settle(ifo) < settle(io) && settle(ifo) < settle(fo);
    Some(if method == FracMethod::Gl {
        finding(
            "Sec. V, Fig. 11 (Grünwald–Letnikov at 8 kHz)",
            "the IFADRC has a better step response than the IADRC and the FADRC",
            if best {
                ClaimStatus::Confirmed
            } else {
                ClaimStatus::Contradicted
            },
            format!(
                "2 % settling time IFADRC {}, IADRC {}, FADRC {}; overshoot {:.2} / {:.2} / {:.2} %; steady-state error {:.1e} / {:.1e} / {:.1e}; rule: shortest settling time",
                ms(settle(ifo)), ms(settle(io)), ms(settle(fo)),
                ifo.metrics.overshoot_percent, io.metrics.overshoot_percent, fo.metrics.overshoot_percent,
                ifo.metrics.steady_state_error, io.metrics.steady_state_error, fo.metrics.steady_state_error
            ),
        )
    } else {
        finding(
            "Sec. V, Fig. 11 (the paper's 'discrete order 5')",
            "the same, with the discretisation the paper names",
            if best {
                ClaimStatus::Confirmed
            } else {
                ClaimStatus::NotDecidable
            },
            format!(
                "the paper does not define 'discrete order 5'; read as the order-5 CFE of the Tustin operator at 8 kHz: IFADRC settling {} (peak |y| {:.2e}), IADRC {}, FADRC {} (steady-state error {:.1e}){}. If that is the paper's discretisation its Fig. 11 cannot be reproduced; under Grünwald–Letnikov (claim above) it can",
                ms(settle(ifo)), ifo.metrics.peak_abs, ms(settle(io)), ms(settle(fo)), fo.metrics.steady_state_error,
                r.target
                    .iter()
                    .find(|t| t.controller == Controller::Ifadrc && t.method == method)
                    .map(|t| format!("; the certified sampled verdict of that IFADRC (Section 7.7): {}, {} pole(s) outside |z| = 1", t.verdict, t.unstable_count.map(|c| c.to_string()).unwrap_or_else(|| "?".into())))
                    .unwrap_or_default()
            ),
        )
    })
}

/// Relative spread `(max - min) / nominal` of the settling times of one reading of Fig. 12-14.
fn gain_spread(r: &Report, c: Controller, reading: GainReading) -> f64 {
    let curves: Vec<&CurveMetrics> = r
        .step_metrics
        .iter()
        .filter(|m| m.key.controller == c && m.key.gain.map(|g| g.0) == Some(reading))
        .collect();
    let nominal = curves
        .iter()
        .find(|m| m.key.is_nominal())
        .map(|m| settle(m))
        .unwrap_or(f64::NAN);
    let (lo, hi) = curves
        .iter()
        .map(|m| settle(m))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), t| {
            (l.min(t), h.max(t))
        });
    if hi.is_infinite() {
        f64::INFINITY
    } else {
        (hi - lo) / nominal
    }
}

/// Fig. 12-14 under both readings of "loop gain variation": two claims.
fn loop_gain(r: &Report) -> Vec<Finding> {
    let spread = |c| {
        (
            gain_spread(r, c, GainReading::PlantGain),
            gain_spread(r, c, GainReading::ControllerGain),
        )
    };
    let ((io_b, io_k), (fo_b, fo_k), (ifo_b, ifo_k)) = (
        spread(Controller::Iadrc),
        spread(Controller::Fadrc),
        spread(Controller::Ifadrc),
    );
    let pct = |x: f64| {
        if x.is_finite() {
            format!("{:.0} %", 100.0 * x)
        } else {
            "unbounded (a curve never settles)".into()
        }
    };
    let evidence = format!(
        "relative spread (max - min) / nominal of the 2 % settling time: b0 in {} with b = 1 held: IADRC {}, FADRC {}, IFADRC {}; K in {}: IADRC {}, FADRC {}, IFADRC {}",
        set_text(&PLANT_GAINS), pct(io_b), pct(fo_b), pct(ifo_b), set_text(&CONTROLLER_GAINS), pct(io_k), pct(fo_k), pct(ifo_k)
    );
    let iadrc_worse = io_b > fo_b.max(ifo_b) && io_k > fo_k.max(ifo_k);
    let iadrc_better = io_b <= fo_b.min(ifo_b) || io_k <= fo_k.min(ifo_k);
    vec![
        finding(
            "Sec. V, Fig. 12-14; Sec. VI",
            "the FADRC and the IFADRC are robust to loop gain variation (the IADRC, by contrast, is not)",
            if iadrc_worse {
                ClaimStatus::Confirmed
            } else if iadrc_better {
                ClaimStatus::Contradicted
            } else {
                ClaimStatus::NotDecidable
            },
            format!("{evidence}; rule: confirmed if the IADRC's spread exceeds both others' under both readings, contradicted if it is the smallest under either. 'Loop gain' is not defined in the paper; both readings are shown"),
        ),
        finding(
            "Abstract, Sec. I, Sec. VI",
            "the IFADRC is more robust than the IADRC",
            if ifo_b < io_b && ifo_k < io_k {
                ClaimStatus::Confirmed
            } else if ifo_b >= io_b && ifo_k >= io_k {
                ClaimStatus::Contradicted
            } else {
                ClaimStatus::NotDecidable
            },
            format!("{evidence}; rule: smaller spread under both readings"),
        ),
    ]
}

/// The same two claims read a third way: by the worst Ms, phase margin and delay margin over the
/// paper's parameters and both loop-gain readings (Section 5.1).
fn robustness_figures(r: &Report) -> Vec<Finding> {
    let worst = Controller::ALL.map(|c| super::robustness::worst(&r.robustness, c));
    robustness_reading("by robustness figures", String::new(), worst, "")
}

/// The same two claims read a fourth way: on the loop the paper runs, sampled at 8 kHz, by the
/// worst figures of the certified sampled verdict over the same cases (Section 5.1), with the
/// rules of the third reading.
fn sampled_robustness_figures(r: &Report) -> Vec<Finding> {
    let worst = Controller::ALL.map(|c| super::robustness::worst_sampled(&r.sampled_robustness, c));
    robustness_reading(
        "by sampled robustness figures",
        format!(
            "sampled at {} kHz (certified sampled verdict, the controller as simulated), ",
            super::robustness::ROBUSTNESS_FS / 1000.0
        ),
        worst,
        " (as the third reading)",
    )
}

/// C21 and C22 read on the worst figures `[IADRC, FADRC, IFADRC]` by [`robustness_rules`];
/// `tag` names the reading in the source, `preamble` opens the evidence, `rule_note` follows
/// the word "rule".
fn robustness_reading(
    tag: &str,
    preamble: String,
    [io, fo, ifo]: [Worst; 3],
    rule_note: &str,
) -> Vec<Finding> {
    let show = |(ms, pm, dm): (f64, f64, f64)| {
        format!(
            "Ms {ms:.3}, phase margin {pm:.1} deg, delay margin {:.3} ms",
            dm * 1e3
        )
    };
    let evidence = format!(
        "{preamble}worst over the paper's parameters, b0 in {} (b = 1) and K in {}: IADRC {}; FADRC {}; IFADRC {}",
        set_text(&PLANT_GAINS),
        set_text(&CONTROLLER_GAINS),
        show(io),
        show(fo),
        show(ifo)
    );
    let (c21, c22, ifo_over_io) = robustness_rules(io, fo, ifo);
    let count = |v: &[bool]| v.iter().filter(|&&x| x).count();
    vec![
        finding(
            &format!("Sec. V, Fig. 12-14; Sec. VI ({tag})"),
            "the FADRC and the IFADRC are robust to loop gain variation (the IADRC, by contrast, is not)",
            c21,
            format!("{evidence}; rule{rule_note}: confirmed if the IADRC has the largest worst Ms and the smallest worst phase and delay margins, contradicted if it is the most robust on at least two of the three"),
        ),
        finding(
            &format!("Abstract, Sec. I, Sec. VI ({tag})"),
            "the IFADRC is more robust than the IADRC",
            c22,
            format!(
                "{evidence}; the IFADRC is ahead on {} of the three ({}); rule{rule_note}: confirmed if ahead on all three, contradicted if on none",
                count(&ifo_over_io),
                ["Ms", "phase margin", "delay margin"]
                    .iter()
                    .zip(ifo_over_io)
                    .map(|(n, b)| format!("{n}: {}", if b { "ahead" } else { "behind" }))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ),
    ]
}

/// Worst `(Ms, phase margin, delay margin)` of one loop.
type Worst = (f64, f64, f64);

/// Per figure: is `a` more robust than `b` (smaller Ms, larger margins)?
fn more_robust(a: Worst, b: Worst) -> [bool; 3] {
    [a.0 < b.0, a.1 > b.1, a.2 > b.2]
}

/// The rules of C21 and C22 on the worst figures of the three loops; also the IFADRC's lead
/// over the IADRC per figure.
fn robustness_rules(io: Worst, fo: Worst, ifo: Worst) -> (ClaimStatus, ClaimStatus, [bool; 3]) {
    let count = |v: &[bool]| v.iter().filter(|&&x| x).count();
    // The IADRC is the least robust on a figure when both others beat it there.
    let iadrc_worst: Vec<bool> = (0..3)
        .map(|k| more_robust(fo, io)[k] && more_robust(ifo, io)[k])
        .collect();
    let iadrc_best: Vec<bool> = (0..3)
        .map(|k| more_robust(io, fo)[k] && more_robust(io, ifo)[k])
        .collect();
    let c21 = if count(&iadrc_worst) == 3 {
        ClaimStatus::Confirmed
    } else if count(&iadrc_best) >= 2 {
        ClaimStatus::Contradicted
    } else {
        ClaimStatus::NotDecidable
    };
    let ifo_over_io = more_robust(ifo, io);
    let c22 = match count(&ifo_over_io) {
        3 => ClaimStatus::Confirmed,
        0 => ClaimStatus::Contradicted,
        _ => ClaimStatus::NotDecidable,
    };
    (c21, c22, ifo_over_io)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::cases::Varied;

    fn row(agrees: bool) -> AuditRow {
        AuditRow {
            equation: "eq. 17".into(),
            claim: "compensated object".into(),
            agrees,
            max_rel_diff: if agrees { 1e-13 } else { 0.5 },
            worst_at: "omega = 1".into(),
            corrected: None,
            note: String::new(),
        }
    }

    #[test]
    fn robustness_rules_need_every_figure() {
        use ClaimStatus::*;
        let weak = (1.5, 50.0, 1e-4);
        let strong = (1.1, 80.0, 1e-3);
        // The IADRC worst on all three: C21 confirmed; the IFADRC ahead on all three: C22 too.
        assert_eq!(robustness_rules(weak, strong, strong).0, Confirmed);
        assert_eq!(robustness_rules(weak, strong, strong).1, Confirmed);
        // The IADRC best on two of three: C21 contradicted; the IFADRC behind on all: C22 too.
        let (c21, c22, lead) = robustness_rules(strong, weak, weak);
        assert_eq!((c21, c22, lead), (Contradicted, Contradicted, [false; 3]));
        // Split figures (the report's case): neither.
        let ifo = (1.0, 115.0, 2.5e-4);
        let io = (1.45, 50.0, 6.3e-4);
        let (c21, c22, lead) = robustness_rules(io, (1.1, 77.0, 5.8e-4), ifo);
        assert_eq!((c21, c22), (NotDecidable, NotDecidable));
        assert_eq!(lead, [true, true, false]);
    }

    #[test]
    fn printed_formulas_are_confirmed_only_when_they_agree() {
        let yes = printed_formula(&row(true));
        assert_eq!(yes.status, ClaimStatus::Confirmed);
        assert_eq!(yes.source, "Sec. IV-A, eq. 17");
        let no = printed_formula(&row(false));
        assert_eq!(no.status, ClaimStatus::Contradicted);
        assert!(no.evidence.contains("5.00e-1"), "{}", no.evidence);
    }

    fn spread(io: (f64, f64), ifo: (f64, f64)) -> FamilySpread {
        FamilySpread {
            figure: "fig6".into(),
            varied: "a0 in {1, 10, 100}".into(),
            varied_parameter: Varied::A0,
            band: (1e-2, 1e6),
            io_absolute: io.0,
            ifo_absolute: ifo.0,
            io_decades: io.1,
            ifo_decades: ifo.1,
        }
    }

    #[test]
    fn family_rule_needs_both_measures() {
        assert_eq!(
            family(&spread((1.0, 3.0), (0.1, 1.0))).status,
            ClaimStatus::Confirmed
        );
        assert_eq!(
            family(&spread((0.1, 1.0), (1.0, 3.0))).status,
            ClaimStatus::Contradicted
        );
        let split = family(&spread((1.0, 1.0), (1e-6, 3.0)));
        assert_eq!(split.status, ClaimStatus::NotDecidable);
        assert!(split.statement.ends_with("when a0 changes"));
        assert!(split.evidence.contains("1e-2..1e6 rad/s"));
    }

    #[test]
    fn texts_of_sets_and_times() {
        assert_eq!(set_text(&PLANT_GAINS), "{0.5, 1, 2}");
        assert_eq!(band_text(1e-2, 1e6), "1e-2..1e6");
        assert_eq!(ms(0.02834), "28.34 ms");
        assert_eq!(ms(f64::INFINITY), "never (2 %)");
    }
}
