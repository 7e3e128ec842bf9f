//! `README.md` of the report: every number comes from the [`Report`] it renders.

use super::verification::{
    COUNT_A0S, COUNT_KS, COUNT_MUS, COUNT_OMEGA_OS, SAMPLED_HORIZON, SAMPLED_RANGE,
};
use super::ROBUSTNESS_FS;
use super::{ClaimStatus, Report};
use crate::analysis::simulate::SimConfig;
use crate::format::number;
use crate::model::Controller;
use crate::model::PAPER;
use crate::output::figures::FigureFiles;
use crate::output::plot::round_significant;
use crate::paper::audit::{audit_frequencies, AGREE_TOL, AUDIT_SETS};
use crate::paper::cases::{GainReading, FIGURE_BAND};
use crate::paper::figures::NYQUIST_8KHZ;
use crate::paper::verification::{
    BEHAVIOUR_FS, BEHAVIOUR_HORIZON, CONVERGENCE_COMPARE_RATE, CONVERGENCE_HORIZON,
    CONVERGENCE_RATES,
};
use crate::sweep::BOUNDARY_RTOL;
use std::fmt::Write as _;

fn figure(out: &mut String, f: &FigureFiles) {
    let _ = writeln!(
        out,
        "![{}]({})\n\n*{}* Data: [{}]({}), vector: [{}]({}).\n",
        f.id, f.png, f.caption, f.csv, f.csv, f.svg, f.svg
    );
}

fn find<'a>(r: &'a Report, id: &str) -> Option<&'a FigureFiles> {
    r.figures.iter().find(|f| f.id == id)
}

fn opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| "-".into())
}

fn status(s: ClaimStatus) -> &'static str {
    match s {
        ClaimStatus::Confirmed => "**confirmed**",
        ClaimStatus::Contradicted => "**contradicted**",
        ClaimStatus::NotDecidable => "**not decidable**",
    }
}

fn code(s: &str) -> String {
    if s.is_empty() {
        String::new()
    } else {
        format!("`{s}`")
    }
}

/// `{1, 10, 150, 1e3, 1e4}`: powers of ten from 1000 up in exponent form.
fn set_text(values: &[f64]) -> String {
    let short = |x: &f64| {
        if x.abs() >= 1e3 && 10f64.powi(x.abs().log10().round() as i32) == x.abs() {
            format!("{x:e}")
        } else {
            x.to_string()
        }
    };
    let v: Vec<String> = values.iter().map(short).collect();
    format!("{{{}}}", v.join(", "))
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// Render the whole report: its sections in order.
pub fn render(r: &Report) -> String {
    let mut o = String::new();
    for section in [
        header,
        claims,
        polynomials,
        roots,
        frequency,
        audit,
        time_domain,
        maps,
        verification,
        on_the_target,
        reproduce,
    ] {
        section(&mut o, r);
    }
    o
}

/// Title, provenance and conventions.
fn header(o: &mut String, r: &Report) {
    let grid = match r.map_points {
        None => "the grids of the specs in `analysis/`".to_string(),
        Some(n) => format!("a reduced grid ({n} points per sweep axis)"),
    };
    let _ = writeln!(
        o,
        "# foadrc report: Li & Zhu's IFADRC paper, reproduced and checked\n\n\
         Written by `foadrc report` (foadrc {}) with {grid}. Every number below is computed by the \
         library in this run; `report.json` holds them all, machine-readable. Re-running the \
         command gives the same files.\n\n\
         Conventions: plant `G(s) = b0/(s^mu + a0)`; `mu = p/q`, `w = s^(1/q)`; a loop is stable \
         when every root of its characteristic polynomial has `|arg w| > pi/(2q)`; the margin is \
         `min |arg w| - pi/(2q)` in radians; `beta1 = 2 omega_o`, `beta2 = omega_o^2`; omega in rad/s.\n",
        r.version
    );
}

/// The claims table and its counts.
fn claims(o: &mut String, r: &Report) {
    o.push_str("## Summary: the paper's claims\n\n| # | where | claim | status | evidence |\n|---|---|---|---|---|\n");
    for c in &r.claims {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} |",
            c.id,
            cell(&c.source),
            cell(&c.statement),
            status(c.status),
            cell(&c.evidence)
        );
    }
    let count = |s: ClaimStatus| r.claims.iter().filter(|c| c.status == s).count();
    let _ = writeln!(
        o,
        "\n{} claims: {} confirmed, {} contradicted, {} not decidable.\n",
        r.claims.len(),
        count(ClaimStatus::Confirmed),
        count(ClaimStatus::Contradicted),
        count(ClaimStatus::NotDecidable)
    );
}

/// Section 1: the derived polynomials next to the printed eq. 15.
fn polynomials(o: &mut String, r: &Report) {
    let _ = writeln!(
        o,
        "## 1. Characteristic polynomials (eq. 15)\n\n\
         Derived as the determinant of each closed loop's interconnection matrix (plant, observer, \
         control law as block equations in `s` and `r = s^mu`), then `s = w^q`, `r = w^p`; shown for \
         `mu = 4/5` (`q = 5`). The IFADRC column {} the printed eq. 15 term by term.\n",
        if r.eq15_agrees {
            "equals"
        } else {
            "**differs from**"
        }
    );
    o.push_str(
        "| power of w | IADRC | FADRC | IFADRC | eq. 15 as printed |\n|---|---|---|---|---|\n",
    );
    for row in &r.polynomials {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} |",
            row.power,
            code(&row.coefficients[0]),
            code(&row.coefficients[1]),
            code(&row.coefficients[2]),
            code(&row.printed_eq15)
        );
    }
    o.push('\n');
}

/// Section 2: the roots at the paper's parameters (Fig. 10).
fn roots(o: &mut String, r: &Report) {
    let p = PAPER;
    let _ = write!(o, "## 2. Roots at the paper's parameters (Fig. 10)\n\n`mu = {} = 4/5`, `a0 = {}`, `b0 = b = {}`, `K = {}`, `omega_o = {}`. Each root carries a proven inclusion disc; \"certified\" means the discs are disjoint and each lies on one side of the sector boundary.\n\n", p.mu, p.a0, p.b0, p.k, p.omega_o);
    if let Some(f) = find(r, "fig10") {
        figure(o, f);
    }
    o.push_str("| controller | degree | verdict | margin in w (rad) | margin in s = q x margin (rad) | in sector: eigenvalues / argument principle | certified | largest disc radius | largest relative residual | dominant pole s | poles on the principal sheet |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for s in &r.paper_roots {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} / {} | {} | {:.2e} | {:.2e} | {} | {} |",
            s.controller.name().to_uppercase(),
            s.degree,
            s.verdict,
            opt(s.margin, |m| format!("{m:+.6}")),
            opt(s.margin_s, |m| format!("{m:+.6}")),
            s.unstable_count_eig,
            s.unstable_count_winding
                .map(|n| n.to_string())
                .unwrap_or_else(|| "?".into()),
            s.certified,
            s.max_error_bound,
            s.max_relative_residual,
            s.dominant_pole
                .map(|(re, im)| format!("{re:.4} {:+.4}j", im))
                .unwrap_or_else(|| "-".into()),
            s.principal_poles
        );
    }
    if let Some(f) = find(r, "fig10_locus") {
        o.push('\n');
        figure(o, f);
    }
    o.push_str("\nA loop without poles on the principal sheet (`|arg w| < pi/q`) has no exponential modes: its response comes from the branch cut of `s^mu` alone and approaches the reference algebraically (slowly), as the FADRC does in Fig. 11.\n\n");
}

/// Section 3: Fig. 4-9 and their numbers.
fn frequency(o: &mut String, r: &Report) {
    o.push_str("## 3. Frequency analysis (Fig. 4-9)\n\nThe compensated objects `G_o = Y/U0` are derived from the block equations (Cramer's rule), not taken from eq. 17 and 19 (see Section 4 for why). `Delta = 1 - j omega G_o(j omega)`, `e = |Delta|^2`; `a0 = 10`, `omega_o = 1600`, `b = b0 = 1` unless varied.\n\n");
    o.push_str(
        "| omega (rad/s) | e_io | e_ifo | e_io / e_ifo | e_fo vs 1/s^mu |\n|---|---|---|---|---|\n",
    );
    for p in &r.mse_points {
        let _ = writeln!(
            o,
            "| {:.0e} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |",
            p.omega,
            p.e_io,
            p.e_ifo,
            p.e_io / p.e_ifo,
            p.e_fo_fractional
        );
    }
    let _ = writeln!(
        o,
        "\nSmallest `e_io / e_ifo` over the Fig. 4 grid: {:.3} at {:.3e} rad/s.\n",
        r.mse_min_ratio.0, r.mse_min_ratio.1
    );
    for id in ["fig4", "fig5", "fig6", "fig7"] {
        if let Some(f) = find(r, id) {
            figure(o, f);
        }
    }
    o.push_str("How much each family moves (largest spread across the curves of a figure at one frequency):\n\n| figure | varied | band (rad/s) | e_io spread | e_ifo spread | e_io spread (decades) | e_ifo spread (decades) |\n|---|---|---|---|---|---|---|\n");
    for s in r
        .family_spreads
        .iter()
        .chain(std::iter::once(&r.high_band_mu_spread))
    {
        let _ = writeln!(
            o,
            "| {} | {} | {:.0e}..{:.0e} | {:.3e} | {:.3e} | {:.2} | {:.2} |",
            s.figure,
            s.varied,
            s.band.0,
            s.band.1,
            s.io_absolute,
            s.ifo_absolute,
            s.io_decades,
            s.ifo_decades
        );
    }
    o.push('\n');
    for id in ["fig8", "fig9"] {
        if let Some(f) = find(r, id) {
            figure(o, f);
        }
    }
    let _ = write!(o, "Largest deviation of the compensated objects from `1/s` over {:.0e}..{:.0e} rad/s:\n\n| object | mu | magnitude (dB) | phase (deg) |\n|---|---|---|---|\n", FIGURE_BAND.0, FIGURE_BAND.1);
    for d in &r.bode_deviations {
        let _ = writeln!(
            o,
            "| {} | {} | {:.3} | {:.2} |",
            if d.controller == Controller::Iadrc {
                "G_io"
            } else {
                "G_ifo"
            },
            d.mu,
            d.max_db,
            d.max_deg
        );
    }
    o.push('\n');
}

/// Section 4: the audit of the printed formulas.
fn audit(o: &mut String, r: &Report) {
    let omegas = audit_frequencies();
    let _ = write!(o, "## 4. Audit of the printed formulas\n\nEach printed equation evaluated as printed against the derivation on {} frequencies ({:.0e}..{:.0e} rad/s) and {} parameter sets (eq. 17 and 19 also with `b != b0`); \"agrees\" means a relative difference below {:.0e} everywhere.\n\n", omegas.len(), omegas[0], omegas[omegas.len() - 1], AUDIT_SETS.len(), AGREE_TOL);
    o.push_str(&crate::paper::audit::to_markdown(&r.audit));
    o.push('\n');
}

/// Section 5: the step responses (Fig. 11-14) and their metrics.
fn time_domain(o: &mut String, r: &Report) {
    o.push_str("## 5. Step responses (Fig. 11-14)\n\nThe sampled loops at 8 kHz: the plant is exact under the zero-order hold (convolution with its Mittag-Leffler step response), the controller uses explicit Euler for integer derivatives and Grünwald–Letnikov (full memory) for `s^mu` unless stated. Fig. 11 also shows the continuous closed loop (dashed, inverse Laplace transform). 'Loop gain variation' (Fig. 12-14) is not defined in the paper; two readings are shown: the plant gain `b0` changes while the controller keeps `b = 1`, and the controller gain `K` changes.\n\n");
    for id in ["fig11", "fig11_cfe5", "fig12", "fig13", "fig14"] {
        if let Some(f) = find(r, id) {
            figure(o, f);
        }
    }
    let _ = write!(o, "Metrics of every curve (also in [figures/step_metrics.csv](figures/step_metrics.csv)); settling is the 2 % band, steady-state error the mean over the last 5 % of the {} s horizon:\n\n| figure | curve | rise time (ms) | settling time (ms) | overshoot (%) | steady-state error | peak abs(y) |\n|---|---|---|---|---|---|---|\n", SimConfig::paper(Controller::Ifadrc).t_end);
    for m in &r.step_metrics {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {:.3e} | {:.3e} |",
            m.figure,
            cell(&m.label),
            opt(m.metrics.rise_time, |t| format!("{:.3}", t * 1e3)),
            opt(m.metrics.settling_time, |t| format!("{:.3}", t * 1e3)),
            if m.metrics.peak_abs > 10.0 {
                format!("diverges ({:.1e})", m.metrics.overshoot_percent)
            } else {
                format!("{:.3}", m.metrics.overshoot_percent)
            },
            m.metrics.steady_state_error,
            m.metrics.peak_abs
        );
    }
    o.push('\n');
    robustness(o, r);
    proven_boxes(o, r);
}

/// Section 5.1: the robustness figures of the loops of Fig. 11-14.
fn robustness(o: &mut String, r: &Report) {
    let _ = write!(o, "### 5.1 Robustness figures of these loops\n\nThe continuous loop broken at the plant input, `L = G H` with `u = -H y + ...` (`foadrc margins`): phase margin `180 + arg L` and gain margin `-20 log10 |L|` at the crossing nearest to instability (python-control's convention; none: no such crossing, the margin is infinite), the delay margin (the smallest input delay that destabilises), peak sensitivities `Ms`, `Mt`, the closed-loop bandwidth of `V -> Y` and the feedback's noise gain `|U/Y|` as omega -> infinity and at the {} kHz Nyquist frequency. The loop-gain variations are those of Fig. 12-14 (`omega_o = {}`).\n\n| controller | case | verdict | Ms | Mt | phase margin (deg) | gain margin (dB) | delay margin (ms) | bandwidth (rad/s) | noise gain inf | noise gain at Nyquist |\n|---|---|---|---|---|---|---|---|---|---|---|\n", ROBUSTNESS_FS / 1000.0, crate::model::PAPER.omega_o);
    for row in &r.robustness {
        let case = match row.reading {
            None => "paper".to_string(),
            Some(GainReading::PlantGain) => format!("b0 = {} (b = 1)", row.b0),
            Some(GainReading::ControllerGain) => format!("K = {}", row.k),
        };
        let _ = writeln!(
            o,
            "| {} | {case} | {} | {:.4} | {:.4} | {} | {} | {} | {} | {:.4} | {:.4} |",
            row.controller.name().to_uppercase(),
            row.verdict,
            row.ms,
            row.mt,
            row.phase_margin_deg
                .map_or("none".into(), |x| format!("{x:.2}")),
            row.gain_margin_db
                .map_or("none".into(), |x| format!("{x:.2}")),
            row.delay_margin
                .map_or("none".into(), |x| format!("{:.4}", x * 1e3)),
            opt(row.bandwidth, |x| format!("{x:.2}")),
            row.noise_gain_hf,
            row.noise_gain_nyquist
        );
    }
    o.push_str("\nThe paper's robustness claims read by these figures are in the summary (the third reading): a loop is *more robust* on a figure when its worst value over the rows is better (smaller Ms, larger phase and delay margins).\n\n");
    sampled_robustness(o, r);
}

/// Section 5.1, continued: the same cases on the loop the paper runs, sampled at 8 kHz.
fn sampled_robustness(o: &mut String, r: &Report) {
    let fs = crate::report::ROBUSTNESS_FS;
    let _ = write!(o, "**Sampled at {} kHz.** The paper's evidence is its {} kHz simulation, so the same cases are read on the sampled loop by the certified sampled verdict (`foadrc stability --fs {}`, the controller as `simulate` runs it: explicit Euler, full Grünwald–Letnikov memory; the plant held exactly by the zero-order hold): `Ms = max 1/|1 + L(e^(j omega T))|` with its frequency, the gain and phase margins nearest to instability, and the delay margin in ms and in samples.\n\n| controller | case | sampled verdict | Ms | at (rad/s) | gain margin (dB) | phase margin (deg) | delay margin (ms) | delay margin (samples) |\n|---|---|---|---|---|---|---|---|---|\n", fs / 1000.0, fs / 1000.0, fs);
    for row in &r.sampled_robustness {
        let case = match row.reading {
            None => "paper".to_string(),
            Some(GainReading::PlantGain) => format!("b0 = {} (b = 1)", row.b0),
            Some(GainReading::ControllerGain) => format!("K = {}", row.k),
        };
        let at = if (row.omega_ms - std::f64::consts::PI * fs).abs() <= 1e-6 * row.omega_ms {
            format!("{:.1} (Nyquist)", row.omega_ms)
        } else {
            format!("{:.1}", row.omega_ms)
        };
        let _ = writeln!(
            o,
            "| {} | {case} | {}{} | {:.4} | {at} | {} | {} | {} | {} |",
            row.controller.name().to_uppercase(),
            row.verdict,
            if row.certified {
                ""
            } else {
                " (not certified)"
            },
            row.ms,
            row.gain_margin_db
                .map_or("none".into(), |x| format!("{x:.2}")),
            row.phase_margin_deg
                .map_or("none".into(), |x| format!("{x:.2}")),
            row.delay_margin
                .map_or("none".into(), |x| format!("{:.4}", x * 1e3)),
            row.delay_margin_samples
                .map_or("none".into(), |x| format!("{x:.2}")),
        );
    }
    o.push_str("\nWhy they differ from the continuous figures: the zero-order hold adds about half a sample of delay (`T/2`, a phase lag `omega T/2` that reaches 90 deg at the Nyquist frequency), and the IFADRC's feedback keeps the gain `|U/Y| -> beta1/b` of its `q_hat` path up to the Nyquist frequency (Section 3, `controller_gain`) where the IADRC's and FADRC's roll off: the lag meets that gain at `pi fs`, where the IFADRC's Nyquist curve comes closest to -1. The fourth reading of the robustness claims (the last two of the summary) uses these figures with the third reading's rules.\n\n");
    if let Some(f) = find(r, super::robustness::RETURN_DIFFERENCE_FIGURE) {
        figure(o, f);
    }
}

/// Section 5.2: the largest boxes proven stable.
fn proven_boxes(o: &mut String, r: &Report) {
    o.push_str("### 5.2 Proven over a range

The figures above hold at points. Here each loop is *proven* stable over a box of plants around the paper's point (`foadrc robust --grow`): zero exclusion of the characteristic function `f(j omega; theta)` by interval branch and bound over frequency and the box (outward rounding; the high-frequency end closed by the dominant terms), with the certified point verdict at the paper's point. The reference box (`r = 1`) is scaled by `r` about the paper's point; `r` is the largest proven scaling, bisected to 1e-3 relative, and the slightly larger box just beyond is refuted by a certified-unstable point where one was found. The plant order is the true plant's `b0/(s^alpha + a0)` while every observer keeps `mu = 0.8`.

| controller | uncertainty | reference box (r = 1) | largest proven r | proven box | just beyond r | proofs |
|---|---|---|---|---|---|---|
");
    let ranges = |rs: &[crate::analysis::robust::Range]| {
        rs.iter()
            .map(|x| format!("`{}` in [{}, {}]", x.param.name(), fmt4(x.lo), fmt4(x.hi)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for row in &r.proven_boxes {
        let beyond = match (&row.beyond, row.beyond_verdict) {
            (Some(p), _) => format!(
                "unstable at {}",
                p.iter()
                    .map(|(n, v)| format!("`{n}` = {}", fmt4(*v)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            (None, Some(v)) => v.to_string(),
            (None, None) if row.capped => "(search capped)".into(),
            (None, None) => "-".into(),
        };
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {beyond} | {} |",
            row.controller.name().to_uppercase(),
            row.family,
            ranges(&row.reference),
            row.r.map_or("none".into(), |x| format!("{x:.4}")),
            ranges(&row.proven_box),
            row.proofs
        );
    }
    let best = |family: &str| {
        r.proven_boxes
            .iter()
            .filter(|b| b.family == family)
            .max_by(|a, b| a.r.unwrap_or(0.0).total_cmp(&b.r.unwrap_or(0.0)))
            .map(|b| b.controller.name().to_uppercase())
            .unwrap_or_default()
    };
    let _ = writeln!(
        o,
        "
A proven reading of the paper's robustness claims: the loop proven over the largest gain-and-pole box is the {}, over the largest plant-order box the {} (the claims' statuses in the summary keep their stated rules on the point figures).
",
        best("gain and pole"),
        best("plant order")
    );
}

fn fmt4(x: f64) -> String {
    crate::format::number(crate::output::plot::round_significant(x, 4))
}

/// Section 6: the stability maps and the critical boundaries.
fn maps(o: &mut String, r: &Report) {
    o.push_str("## 6. Stability maps and critical boundaries\n\n");
    if r.maps.is_empty() {
        o.push_str("No sweep specs (`*.toml`) in the analysis directory: no maps.\n\n");
    }
    for m in &r.maps {
        let _ = writeln!(
            o,
            "### {}\n\n{}\n\nAxes: {}; {} rows in the Parquet file [{}]({}) (pandas, polars, DuckDB read it directly).\n",
            m.name, m.description, m.axes, m.rows, m.csv, m.csv
        );
        o.push_str("| controller | stable | unstable | marginal | margin range (rad) |\n|---|---|---|---|---|\n");
        for c in &m.per_controller {
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {:+.4} .. {:+.4} |",
                c.controller.name().to_uppercase(),
                c.stable,
                c.unstable,
                c.marginal,
                c.margin_range.0,
                c.margin_range.1
            );
        }
        o.push('\n');
        for f in &m.figures {
            figure(o, f);
        }
    }
    let _ = write!(o, "### Critical values along one parameter\n\nEvery change between stable and not stable in the range, bisected to {BOUNDARY_RTOL:.0e} relative (`foadrc boundary`) and printed with the digits the bracket resolves; along `mu` the verdict is a function of `p/q` (`q <= 100`), so the bracket is two neighbouring orders.\n\n| controller | at | parameter | range | critical values (verdict below -> above) |\n|---|---|---|---|---|\n");
    for b in &r.boundaries {
        let crossings = if b.crossings.is_empty() {
            format!("none: {} over the whole range", b.verdict_at_start)
        } else {
            b.crossings
                .iter()
                .map(|c| {
                    // As many digits as the bracket resolves (along mu: two neighbouring p/q).
                    let at = number(round_significant(c.critical, c.digits() as i32));
                    let orders = match (&c.lower_order, &c.upper_order) {
                        (Some(lo), Some(hi)) => format!(", between orders {lo} and {hi}"),
                        _ => String::new(),
                    };
                    format!("{at} ({} -> {}{orders})", c.verdict_below, c.verdict_above)
                })
                .collect::<Vec<_>>()
                .join("; ")
        };
        let _ = writeln!(
            o,
            "| {} | {} | {} | {}..{} | {} |",
            b.controller.name().to_uppercase(),
            b.at,
            b.parameter,
            b.range.0,
            b.range.1,
            crossings
        );
    }
    o.push('\n');
}

/// Section 7: the independent checks.
fn verification(o: &mut String, r: &Report) {
    o.push_str("## 7. Verification\n\n### 7.1 The simulated plant against exact step responses\n\n| check | largest relative difference | tolerance | passes |\n|---|---|---|---|\n");
    for p in &r.plant_checks {
        let _ = writeln!(
            o,
            "| {} | {:.2e} | {} | {} |",
            cell(&p.check),
            p.max_rel_diff,
            cell(&p.tolerance),
            if p.passes { "yes" } else { "**no**" }
        );
    }
    let rates: Vec<String> = CONVERGENCE_RATES
        .iter()
        .map(|f| format!("{} kHz", f / 1000.0))
        .collect();
    let _ = write!(o, "\n### 7.2 Sampled loops against the continuous closed loop\n\nLargest `|y_sampled - y_continuous|` at common {} kHz instants over {} ms (Grünwald–Letnikov, paper parameters). Explicit Euler and Grünwald–Letnikov are first-order methods: the gap should halve with the sampling period (observed order ~1).\n\n| controller | {} | observed orders |\n|---|---|---|---|---|\n", CONVERGENCE_COMPARE_RATE / 1000.0, CONVERGENCE_HORIZON * 1e3, rates.join(" | "));
    for c in &r.convergence {
        let _ = writeln!(
            o,
            "| {} | {} | {} |",
            c.controller.name().to_uppercase(),
            c.gap
                .iter()
                .map(|g| format!("{g:.3e}"))
                .collect::<Vec<_>>()
                .join(" | "),
            c.order
                .iter()
                .map(|x| format!("{x:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let (fast, slow) = (BEHAVIOUR_FS.0 / 1000.0, BEHAVIOUR_FS.1 / 1000.0);
    let _ = write!(o, "\n### 7.3 Stability verdict against simulated behaviour\n\n{BEHAVIOUR_HORIZON} s step responses; `|y - v|` is the envelope over 50-60 % and 90-100 % of the horizon. A stable verdict must decay, an unstable one grow (at {fast} kHz, close to the continuous loop); a different behaviour at {slow} kHz is a property of the sampled controller, reported as a finding. Section 7.6 locates where this happens.\n\n| controller | case | verdict | margin (rad) | {fast} kHz envelope | {slow} kHz envelope | agrees | {slow} kHz differs |\n|---|---|---|---|---|---|---|---|\n");
    for b in &r.behaviour {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {:.2e} -> {:.2e} | {:.2e} -> {:.2e} | {} | {} |",
            b.controller.name().to_uppercase(),
            cell(&b.case),
            b.verdict,
            opt(b.margin, |m| format!("{m:+.4e}")),
            b.envelope_32k.0,
            b.envelope_32k.1,
            b.envelope_8k.0,
            b.envelope_8k.1,
            if b.agrees { "yes" } else { "**no**" },
            if b.sampling_finding { "**yes**" } else { "no" }
        );
    }
    let g = &r.observer_grid;
    let _ = writeln!(
        o,
        "\n### 7.4 Theorem 1 on a grid\n\nThe IFESO alone (eq. 5 with `y`, `u` as inputs) has the characteristic function `s^(1+mu) + beta1 s + beta2`. On {} points (mu = 0.05, 0.10, ..., 0.95; `beta1`, `beta2` log-spaced over {:.0e}..{:.0e}, {} values each): {} stable, {} unstable, {} marginal; smallest margin {:+.6} rad at {}.\n",
        g.cases, g.beta_range.0, g.beta_range.1, g.beta_range.2, g.stable, g.unstable, g.marginal, g.min_margin.0, g.min_margin.1
    );
    let cc = &r.count_check;
    let _ = writeln!(
        o,
        "### 7.5 Root counts: eigenvalues against the argument principle\n\n{} loops ({} controllers x mu in {{{}}} x a0 in {} x K in {} x omega_o in {}): the number of roots inside the sector from the companion eigenvalues and from the winding of P along the sector rays agree on {}, {} undecided, {} disagree{}. Largest relative residual `|P(w)| / sum |a_k| |w|^k` of any root: {:.2e}.\n",
        cc.loops,
        Controller::ALL.len(),
        COUNT_MUS.join(", "),
        set_text(&COUNT_A0S),
        set_text(&COUNT_KS),
        set_text(&COUNT_OMEGA_OS),
        cc.agree,
        cc.undecided,
        cc.disagree.len(),
        if cc.disagree.is_empty() {
            String::new()
        } else {
            format!(" ({})", cc.disagree.join("; "))
        },
        cc.max_relative_residual
    );

    let (lo, hi, points, bisections) = SAMPLED_RANGE;
    let _ = write!(o, "### 7.6 Where the sampled loops stop working\n\nThe paper's loop (`mu = 0.8`, `a0 = 10`, `b0 = b = 1`, `K = 150`) with the observer bandwidth raised: the continuous loop stays stable (Section 6), the sampled one (explicit Euler + Grünwald–Letnikov) does not. Each run is {SAMPLED_HORIZON} s; a run *behaves* unless it diverges: a non-finite sample, `|y| >= 10`, or an error envelope over the last 10 % above 1e-6 and more than twice that over 50-60 %. Scan of {points} log-spaced `omega_o` in {lo}..{hi}, then {bisections} bisections.\n\n| controller | fs (Hz) | last omega_o that behaves | first that does not | omega_o T there | continuous verdict there |\n|---|---|---|---|---|---|\n");
    for l in &r.sampled_limits {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} |",
            l.controller.name().to_uppercase(),
            l.fs,
            opt(l.last_good, |w| format!("{w:.1}")),
            l.first_bad
                .map(|w| format!("{w:.1}"))
                .unwrap_or_else(|| format!("none up to {hi}")),
            opt(l.first_bad, |w| format!("{:.3}", w / l.fs)),
            l.continuous_verdict_at_bad
                .map(|v| v.to_string())
                .unwrap_or_else(|| "-".into())
        );
    }
    let _ = write!(o, "\nA likely reason the IFADRC gives out first, consistent with the order of the three limits: its feedback controller does not roll off. With `q_hat = z1' - z1^(mu)` and `z1' = u0 + beta1 (y - z1)`, eq. 6 becomes `b u = -z2 - beta1 (y - z1) + s^mu z1`: a share `-beta1/b` of the measurement goes straight to `u` (and measurement noise with it), while the IADRC's `U/Y` falls as `1/omega` and the FADRC's as `1/omega^mu` (test: `tests/frequency.rs`, against the hand elimination):\n\n| controller | \\|U/Y\\| at 1e2 rad/s | 1e4 rad/s | 8 kHz Nyquist ({:.0} rad/s) | 1e6 rad/s |\n|---|---|---|---|---|\n", NYQUIST_8KHZ);
    for (c, g) in &r.controller_gains {
        let _ = writeln!(
            o,
            "| {} | {} |",
            c.name().to_uppercase(),
            g.iter()
                .map(|x| format!("{x:.4}"))
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
    o.push('\n');
    if let Some(f) = find(r, "controller_gain") {
        figure(o, f);
    }
}

/// Section 7.7: the exported controllers at 8 kHz, by the certified sampled verdict.
fn on_the_target(o: &mut String, r: &Report) {
    use super::{TARGET_FS, TARGET_HORIZON, TARGET_LIMIT_SEARCH};
    let (lo, hi, points, tol) = TARGET_LIMIT_SEARCH;
    let _ = write!(o, "### 7.7 On the target at {} kHz\n\nThe controller as `foadrc export` writes it (C99 / `no_std` Rust, static state; Grünwald–Letnikov with a memory of {} samples) against the plant held exactly by a zero-order hold, judged by the discrete Nyquist criterion (`foadrc stability --fs`): the winding of the characteristic function on the unit circle, the held plant's response from the aliasing sum with a proven tail bound (Hurwitz zeta tails of its high-frequency expansion), the controller's own filter poles counted. *Limit*: the last stable `omega_o` (`K = 150`, `beta1 = 2 omega_o`, `beta2 = omega_o^2`) after a scan of {points} log-spaced values in {lo}..{hi} and bisection to {tol:.0e} relative, f64 and f32 coefficients. Margins at the paper's design (`omega_o = 400`): PM, GM nearest to instability, delay margin in samples, `Ms`. *f32 step*: the exported single-precision controller in the loop (every operation rounded to f32) against `simulate` over {} s, unit step. State: scalars of the exported state (GL history included).\n\n| controller | method | verdict at omega_o = 400 (poles outside) | f32 | PM (deg) | GM (dB) | DM (samples) | Ms | limit omega_o (f64) | omega_o T | limit (f32) | f32 step: max \\|dy\\| | max \\|du\\| | state |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n", TARGET_FS / 1000.0, crate::output::export::DEFAULT_MEMORY, TARGET_HORIZON);
    let fixed = |x: Option<f64>, d: usize| {
        x.map(|x| format!("{x:.d$}"))
            .unwrap_or_else(|| "none".into())
    };
    let limit =
        |l: &crate::analysis::sampled::CertifiedLimit| match (l.last_stable, l.first_unstable) {
            (Some(a), Some(_)) => format!("{a:.2}"),
            (Some(_), None) => format!("none up to {hi}"),
            (None, _) => format!("below {lo}"),
        };
    for t in &r.target {
        let method = if t.controller == Controller::Iadrc {
            "none (integer order)".to_string()
        } else {
            t.method_name.clone()
        };
        let _ = writeln!(
            o,
            "| {} | {} | {} ({}) | {} | {} | {} | {} | {:.4} | {} | {} | {} | {} | {} | {} |",
            t.controller.name().to_uppercase(),
            method,
            t.verdict,
            t.unstable_count
                .map(|c| c.to_string())
                .unwrap_or_else(|| "?".into()),
            t.verdict_f32,
            fixed(t.phase_margin_deg, 2),
            fixed(t.gain_margin_db, 2),
            fixed(t.delay_margin_samples, 3),
            t.ms,
            limit(&t.limit),
            t.limit
                .last_stable
                .map(|w| format!("{:.4}", w / TARGET_FS))
                .unwrap_or_else(|| "-".into()),
            limit(&t.limit_f32),
            if t.f32_diverged {
                "diverges".to_string()
            } else {
                format!("{:.2e}", t.f32_max_abs_dy)
            },
            if t.f32_diverged {
                "-".to_string()
            } else {
                format!("{:.2e}", t.f32_max_abs_du)
            },
            t.state_scalars
        );
    }
    if let Some(cfe) = r.target.iter().find(|t| {
        t.controller == Controller::Ifadrc
            && matches!(t.method, crate::math::fractional::FracMethod::Cfe { .. })
    }) {
        let _ = write!(
            o,
            "\nThe CFE-5 finding of Section 5 (claim C18), restated with the verdict: the sampled IFADRC with the order-5 CFE of the Tustin operator is **{}** at the paper's design ({} closed-loop pole(s) outside the unit circle, certified); it is stable only up to `omega_o = {}` rad/s, against {} under Grünwald–Letnikov.\n",
            cfe.verdict,
            cfe.unstable_count.map(|c| c.to_string()).unwrap_or_else(|| "?".into()),
            limit(&cfe.limit),
            r.target
                .iter()
                .find(|t| t.controller == Controller::Ifadrc && t.method == crate::math::fractional::FracMethod::Gl)
                .map(|t| limit(&t.limit))
                .unwrap_or_default()
        );
    }
    let _ = write!(o, "\nThe limits of Section 7.6 (simulation scans of `simulate`'s controller: full memory, f64) by bisection on the certified verdict instead. A 1 s run near the limit grows too slowly for the scan's rule (2x between 50-60 % and 90-100 % of the run) to catch, so the scan's last behaving value can lie above the certified limit by that margin; `tests/sampled.rs` runs 140 designs 0.1-20 % either side of the certified limits for 2 s (30 s when a run is still growing slowly) with no disagreement.\n\n| controller | fs (Hz) | certified limit omega_o | simulation scan: last behaving .. first not | certified relative to the scan's last behaving |\n|---|---|---|---|---|\n");
    for (c, s) in r.certified_limits.iter().zip(&r.sampled_limits) {
        let gap = match (c.last_stable, s.last_good) {
            (Some(w), Some(a)) => format!("{:+.2e}", w / a - 1.0),
            _ => "-".into(),
        };
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} .. {} | {gap} |",
            s.controller.name().to_uppercase(),
            c.fs,
            limit(c),
            opt(s.last_good, |w| format!("{w:.1}")),
            opt(s.first_bad, |w| format!("{w:.1}")),
        );
    }
    o.push('\n');
}

/// Section 8: how to reproduce.
fn reproduce(o: &mut String, _r: &Report) {
    o.push_str("## 8. Reproduce\n\n```sh\ncargo run --release -- report --out reports\n```\n\nSingle analyses: `foadrc derive`, `stability`, `bode`, `mse`, `audit`, `figures`, `simulate`, `sweep`, `boundary`, `tune` (see the repository README).\n");
}
