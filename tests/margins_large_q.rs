//! Margins of delayed loops whose exponents need q = 10 ... 200, against a 30-digit reference
//! computed in `s` with the typed exponents (`tests/reference/make_delayed_margins_reference.py`:
//! the controller's block equations solved at each `j omega`, no polynomial in `w`, the verdict
//! by the argument principle on the interconnection matrix's determinant).
//!
//! Tolerance `1e-8` relative (the issue's): the frequencies are roots refined to rounding in
//! `t = omega^(1/q)`, so their error is about `q` ulps in `omega` (`4e-14` at q = 200), and the
//! margins are values of `L` there.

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
    let text = case["plant"]
        .as_str()
        .unwrap()
        .replace("k/", &format!("{}/", case["k"]))
        .replace("T*", &format!("{}*", case["T"]));
    let plant = Plant::parse(&text)
        .unwrap()
        .with_delay(case["delay"].as_f64().unwrap())
        .unwrap();
    let controller: Controller = case["controller"].as_str().unwrap().parse().unwrap();
    let order = Order::parse(case["mu"].as_str().unwrap()).unwrap();
    let f = |n: &str| case[n].as_f64().unwrap();
    let params = Params::with_omega_o(10.0, 1.0, f("b"), f("K"), f("omega_o"));
    margins(controller, order, &params, &plant, None).unwrap()
}

#[test]
fn delayed_margins_at_large_q_match_the_reference_in_s() {
    let reference: Value =
        serde_json::from_str(include_str!("reference/delayed_margins_reference.json")).unwrap();
    let cases = reference["cases"].as_array().unwrap();
    assert!(cases.len() >= 10);
    for case in cases {
        let label = case["name"].as_str().unwrap();
        let m = foadrc_margins(case);
        let stable = case["verdict"] == "stable";
        assert_eq!(
            m.verdict,
            if stable {
                Verdict::Stable
            } else {
                Verdict::Unstable
            },
            "{label}: {:?}",
            m.notes
        );
        // Every gain crossover, and the summary phase margin.
        let gc = case["gain_crossovers"].as_array().unwrap();
        assert_eq!(m.gain_crossovers.len(), gc.len(), "{label}");
        for (got, want) in m.gain_crossovers.iter().zip(gc) {
            close(label, "wgc", got.omega, number(&want["omega"]).unwrap());
            let pm = number(&want["phase_margin_deg"]).unwrap();
            close(label, "pm", got.phase_margin_deg, pm);
        }
        close(
            label,
            "PM",
            m.phase_margin_deg.unwrap(),
            number(&case["phase_margin_deg"]).unwrap(),
        );
        close(label, "wgc", m.wgc.unwrap(), number(&case["wgc"]).unwrap());
        // Phase crossovers in order, as far as both lists go; all of them when both are whole.
        let pc = case["phase_crossovers"].as_array().unwrap();
        let n = m.phase_crossovers.len().min(pc.len());
        assert!(n >= 4.min(pc.len()), "{label}: {} listed", n);
        for (got, want) in m.phase_crossovers.iter().zip(pc).take(n) {
            close(label, "wpc", got.omega, number(&want["omega"]).unwrap());
            let gm = number(&want["gain_margin_db"]).unwrap();
            close(label, "gm", got.gain_margin_db, gm);
        }
        let cut = m.notes.iter().any(|s| s.contains("listed up to"));
        if case["phase_crossovers_complete"] == true && !cut {
            assert_eq!(m.phase_crossovers.len(), pc.len(), "{label}");
        }
        // The summary gain margin: never from a partial scan unless nothing beyond can be nearer.
        let gm = m
            .gain_margin_db
            .unwrap_or_else(|| panic!("{label}: {:?}", m.notes));
        close(label, "GM", gm, number(&case["gain_margin_db"]).unwrap());
        close(label, "wpc", m.wpc.unwrap(), number(&case["wpc"]).unwrap());
        match number(&case["delay_margin"]) {
            Some(dm) => close(label, "DM", m.delay_margin.unwrap(), dm),
            None => assert_eq!(m.delay_margin, None, "{label}"),
        }
    }
}

/// The issue's rows: before the fix `margins` gave 49.7355 dB at 1136.4 rad/s (q = 50) and no
/// gain margin at all (q = 100), and the q = 100 verdict was "marginal" after 5,000,001 steps.
#[test]
fn the_issue_rows_are_no_longer_optimistic() {
    let reference: Value =
        serde_json::from_str(include_str!("reference/delayed_margins_reference.json")).unwrap();
    for (name, want_db) in [("q50", 22.99644), ("q100_mu1", 15.175979)] {
        let case = reference["cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap();
        let m = foadrc_margins(case);
        let gm = m.gain_margin_db.unwrap();
        assert!((gm - want_db).abs() < 1e-5, "{name}: {gm}");
        assert!(m.wpc.unwrap() < 5.0, "{name}");
    }
}
