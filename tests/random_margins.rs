//! Verdicts and margins of random loops at q = 10 ... 1000 (issue 37; 229 delayed, 40 without
//! delay, whose crossings take the other path, polynomial roots in `t`) against a 30-digit
//! reference computed in `s` with the typed exponents
//! (`tests/reference/make_random_margins_reference.py`: the controller's block equations solved
//! at each `j omega`, the verdict by the argument principle on the interconnection determinant;
//! no polynomial in `w`, no code shared with foadrc).
//!
//! Compared on every loop: the verdict; every gain crossover and its phase margin; the first
//! three phase crossovers and their gain margins; the summary PM, GM (the crossover nearest to
//! instability) and the delay margin. Tolerance `1e-8` relative (the issue's): foadrc's
//! frequencies are roots refined to rounding in `t = omega^(1/q)` (about `q` ulps in `omega`),
//! the reference's to 25 digits. A summary gain margin that foadrc withholds (its scan stopped
//! where its bound on `|L|` beyond could not exclude a nearer crossover: slowly decaying loops)
//! must have a reason, and the crossovers it lists must agree with the reference's nearest.

use foadrc::analysis::margins::{margins, Margins};
use foadrc::analysis::stability::Verdict;
use foadrc::model::Plant;
use foadrc::{Controller, Order, Params};
use serde_json::Value;

const RTOL: f64 = 1e-8;

fn number(v: &Value) -> Option<f64> {
    v.as_str().map(|s| s.parse().unwrap())
}

fn close(label: &str, what: &str, got: f64, want: f64) {
    assert!(
        (got - want).abs() <= RTOL * want.abs(),
        "{label}: {what} = {got}, reference {want} (relative error {:.2e})",
        (got - want).abs() / want.abs()
    );
}

fn foadrc_margins(case: &Value) -> Margins {
    let f = |n: &str| case[n].as_f64().unwrap();
    let text = format!("{}/({}*s^{} + 1)", f("k"), f("T"), f("alpha"));
    let plant = Plant::parse(&text).unwrap().with_delay(f("delay")).unwrap();
    let controller: Controller = case["controller"].as_str().unwrap().parse().unwrap();
    let order = Order::parse(case["mu"].as_str().unwrap()).unwrap();
    let params = Params::with_omega_o(10.0, 1.0, f("b"), f("K"), f("omega_o"));
    margins(controller, order, &params, &plant, None).unwrap()
}

fn check(case: &Value, label: &str, stats: &mut Stats) {
    let m = foadrc_margins(case);
    let count = case["unstable_count"].as_u64().unwrap();
    let want = if count == 0 {
        Verdict::Stable
    } else {
        Verdict::Unstable
    };
    assert_eq!(m.verdict, want, "{label}: {:?}", m.notes);
    let gc = case["gain_crossovers"].as_array().unwrap();
    assert_eq!(
        m.gain_crossovers.len(),
        gc.len(),
        "{label}: gain crossovers"
    );
    for (got, want) in m.gain_crossovers.iter().zip(gc) {
        close(label, "wgc", got.omega, number(&want["omega"]).unwrap());
        let pm = number(&want["phase_margin_deg"]).unwrap();
        close(label, "pm", got.phase_margin_deg, pm);
    }
    if let Some(pm) = number(&case["phase_margin_deg"]) {
        close(label, "PM", m.phase_margin_deg.unwrap(), pm);
        close(label, "wgc", m.wgc.unwrap(), number(&case["wgc"]).unwrap());
    } else {
        assert_eq!(m.phase_margin_deg, None, "{label}");
    }
    for want in case["phase_crossovers"].as_array().unwrap() {
        let i = want["index"].as_u64().unwrap() as usize;
        if i >= 3 {
            continue;
        }
        let got = m
            .phase_crossovers
            .get(i)
            .unwrap_or_else(|| panic!("{label}: phase crossover {i} missing"));
        close(label, "wpc", got.omega, number(&want["omega"]).unwrap());
        let gm = number(&want["gain_margin_db"]).unwrap();
        close(label, "gm", got.gain_margin_db, gm);
    }
    // The scan skips none: as many crossovers as the reference's dense grid where both lists
    // are whole; below foadrc's cut (after 200 roots of Im L, both signs of Re L) the same ones,
    // matched by frequency to 1e-8 (the reference's list: doubles, 10 digits).
    let count = case["phase_crossover_count"].as_u64().unwrap() as usize;
    let omegas: Vec<f64> = case["phase_crossover_omegas"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let cut = m.notes.iter().any(|s| s.contains("listed up to"));
    if case["phase_crossovers_complete"] == true && !cut {
        assert_eq!(m.phase_crossovers.len(), count, "{label}: phase crossovers");
        stats.whole_lists += 1;
    }
    // Up to the lower of the two lists' last frequencies, the same crossovers.
    let last = m.phase_crossovers.last().map_or(0.0, |c| c.omega);
    let reach = omegas.last().map_or(0.0, |&w| w).min(last) * (1.0 + 1e-9);
    let theirs: Vec<f64> = omegas.into_iter().filter(|&w| w <= reach).collect();
    let ours: Vec<f64> = m
        .phase_crossovers
        .iter()
        .map(|c| c.omega)
        .filter(|&w| w <= reach)
        .collect();
    assert_eq!(
        ours.len(),
        theirs.len(),
        "{label}: crossovers up to {reach}"
    );
    for (got, want) in ours.iter().zip(&theirs) {
        assert!(
            (got - want).abs() <= 1e-8 * want,
            "{label}: {got} vs {want}"
        );
    }
    stats.matched_crossovers += ours.len();
    match (m.gain_margin_db, number(&case["gain_margin_db"])) {
        (Some(gm), Some(want)) => {
            close(label, "GM", gm, want);
            close(label, "wpc", m.wpc.unwrap(), number(&case["wpc"]).unwrap());
            stats.gain_margins += 1;
        }
        (None, Some(want)) => {
            // Withheld: the bound on |L| beyond the cut does not exclude a nearer crossover.
            // The listed ones must still be right: the reference's nearest is foadrc's nearest
            // listed when it lies before the cut, and no listed one is nearer otherwise.
            assert!(m.gain_margin_withheld.is_some(), "{label}: no reason");
            let cut = m.phase_crossovers.last().map_or(0.0, |c| c.omega);
            let listed = m
                .phase_crossovers
                .iter()
                .min_by(|a, b| a.gain_margin_db.abs().total_cmp(&b.gain_margin_db.abs()));
            let wpc = number(&case["wpc"]).unwrap();
            match listed {
                Some(c) if wpc <= cut => {
                    close(label, "listed GM", c.gain_margin_db, want);
                    close(label, "listed wpc", c.omega, wpc);
                }
                Some(c) => assert!(c.gain_margin_db.abs() >= want.abs() * (1.0 - RTOL)),
                None => {}
            }
            stats.withheld += 1;
        }
        (got, None) => assert_eq!(got, None, "{label}: GM without a reference crossover"),
    }
    match number(&case["delay_margin"]) {
        Some(dm) => {
            close(label, "DM", m.delay_margin.unwrap(), dm);
            stats.delay_margins += 1;
        }
        None => assert_eq!(m.delay_margin, None, "{label}"),
    }
    stats.q.push(
        foadrc::CharPoly::with_plant(
            case["controller"].as_str().unwrap().parse().unwrap(),
            Order::parse(case["mu"].as_str().unwrap()).unwrap(),
            &Plant::parse(&format!("1/(s^{} + 1)", case["alpha"])).unwrap(),
            u32::MAX,
        )
        .unwrap()
        .q,
    );
}

#[derive(Default)]
struct Stats {
    whole_lists: usize,
    matched_crossovers: usize,
    gain_margins: usize,
    withheld: usize,
    delay_margins: usize,
    q: Vec<u32>,
}

#[test]
fn random_loops_match_the_reference_in_s() {
    let reference: Value =
        serde_json::from_str(include_str!("reference/random_margins_reference.json")).unwrap();
    let cases = reference["cases"].as_array().unwrap();
    let delayed = cases
        .iter()
        .filter(|c| c["delay"].as_f64() > Some(0.0))
        .count();
    assert!(delayed >= 200, "{delayed} delayed loops");
    assert!(
        cases.len() - delayed >= 30,
        "{} delay-free",
        cases.len() - delayed
    );
    let mut stats = Stats::default();
    for (i, case) in cases.iter().enumerate() {
        let label = format!(
            "loop {i} ({} mu {} alpha {} tau {})",
            case["controller"], case["mu"], case["alpha"], case["delay"]
        );
        check(case, &label, &mut stats);
    }
    // The draw covers what it claims: q from 10 to 1000, stable and unstable loops, summary
    // gain and delay margins compared on most loops.
    let (lo, hi) = (stats.q.iter().min().unwrap(), stats.q.iter().max().unwrap());
    println!(
        "{} loops, q {lo}..{hi} ({} at q >= 100), {} whole phase-crossover lists, {} crossovers matched, {} summary gain margins, {} withheld, {} delay margins",
        cases.len(),
        stats.q.iter().filter(|&&q| q >= 100).count(),
        stats.whole_lists,
        stats.matched_crossovers,
        stats.gain_margins,
        stats.withheld,
        stats.delay_margins
    );
    assert!(*lo <= 10 && *hi == 1000, "q from {lo} to {hi}");
    assert!(stats.q.iter().filter(|&&q| q >= 100).count() >= 100);
    assert!(
        stats.gain_margins >= 180,
        "{} gain margins",
        stats.gain_margins
    );
    assert!(
        stats.delay_margins >= 80,
        "{} delay margins",
        stats.delay_margins
    );
    assert!(stats.withheld <= 5, "{} withheld", stats.withheld);
}
