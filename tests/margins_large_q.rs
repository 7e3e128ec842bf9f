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

/// `tune --min-gain-margin` constrains the true gain margin at q = 50: over the box
/// `K in [0.999, 1.001] x omega_o in [0.4999, 0.5001]` the reference's gain margin runs from
/// 22.980 to 23.013 dB (a 3 x 3 grid; nearly linear, so a bilinear interpolation is exact to
/// ~1e-7 dB). A limit of 23 dB picks a design whose reference margin meets it; 23.02 dB is met
/// nowhere and must be refused (before issue 41 `margins` said 49.7 dB here, so both passed).
#[test]
fn tune_min_gain_margin_constrains_the_reference_margin_at_q_50() {
    let reference: Value =
        serde_json::from_str(include_str!("reference/delayed_margins_reference.json")).unwrap();
    let grid: Vec<(f64, f64, f64)> = reference["tune_box"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["K"].as_f64().unwrap(),
                p["omega_o"].as_f64().unwrap(),
                number(&p["gain_margin_db"]).unwrap(),
            )
        })
        .collect();
    assert_eq!(grid.len(), 9);
    // Bilinear interpolation on the 3 x 3 grid (K slowest).
    let at = |k: f64, w: f64| -> f64 {
        let (ks, ws) = ([0.999, 1.0, 1.001], [0.4999, 0.5, 0.5001]);
        let cell = |v: f64, axis: &[f64; 3]| if v <= axis[1] { 0 } else { 1 };
        let (i, j) = (cell(k, &ks), cell(w, &ws));
        let (x, y) = (
            (k - ks[i]) / (ks[i + 1] - ks[i]),
            (w - ws[j]) / (ws[j + 1] - ws[j]),
        );
        let g = |a: usize, b: usize| grid[3 * a + b].2;
        (1.0 - x) * (1.0 - y) * g(i, j)
            + x * (1.0 - y) * g(i + 1, j)
            + (1.0 - x) * y * g(i, j + 1)
            + x * y * g(i + 1, j + 1)
    };
    let tune = |limit: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_foadrc"))
            .args([
                "tune",
                "--controller",
                "ifadrc",
                "--mu",
                "0.9",
                "--b",
                "0.4",
                "--plant",
                "k/(T*s^0.72 + 1)",
                "--set",
                "k=2",
                "--set",
                "T=5",
                "--delay",
                "0.4",
                "--q-max",
                "1000",
                "--k-range",
                "0.999:1.001",
                "--omega-o-range",
                "0.4999:0.5001",
                "--grid",
                "3",
                "--objective",
                "bandwidth",
                "--continuous",
                "--quiet",
                "--format",
                "json",
                "--min-gain-margin",
                limit,
            ])
            .output()
            .unwrap()
    };
    let out = tune("23");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let (k, w) = (doc["K"].as_f64().unwrap(), doc["omega_o"].as_f64().unwrap());
    let truth = at(k, w);
    assert!(
        truth >= 23.0,
        "K = {k}, omega_o = {w}: reference GM {truth} dB < 23"
    );
    let row = doc["constraints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "gain_margin_db")
        .unwrap();
    let reported = row["worst"].as_f64().unwrap();
    assert!((reported - truth).abs() < 1e-5, "{reported} vs {truth}");
    let refused = tune("23.02");
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("no design"));
}
