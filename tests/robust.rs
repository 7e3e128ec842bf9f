//! Robust stability over boxes (`foadrc::analysis::robust`), checked against independent
//! sampling with the certified point verdict: a proof is never contradicted by a sampled point,
//! every counterexample is certified unstable, a box that crosses or touches a stability boundary
//! is never proven, and the Ms bound brackets the `margins` figure.

mod common;

use common::Lcg;
use foadrc::analysis::margins::margins;
use foadrc::analysis::robust::{Range, RobustLoop, RobustOptions, RobustVerdict};
use foadrc::analysis::stability::Verdict;
use foadrc::model::plant::{PlantTemplate, PlantValues};
use foadrc::{Controller, Order, Params};

fn lp(
    controller: Controller,
    plant: &str,
    values: &[(&str, f64)],
    params: Params,
    delay: f64,
    ranges: &[&str],
) -> RobustLoop {
    RobustLoop {
        controller,
        order: Order::parse("0.8").unwrap(),
        params,
        plant: PlantTemplate::parse(plant).unwrap(),
        values: values
            .iter()
            .map(|(n, v)| (n.to_string(), *v))
            .collect::<PlantValues>(),
        delay,
        ranges: ranges.iter().map(|r| Range::parse(r).unwrap()).collect(),
        q_max: 100,
    }
}

/// Corners, edge midpoints and an interior grid of the box (3^n points, n <= 3), plus a
/// finer grid along each axis through the centre.
fn samples(l: &RobustLoop) -> Vec<Vec<f64>> {
    let n = l.ranges.len();
    let per = if n == 1 {
        17
    } else if n == 2 {
        7
    } else {
        4
    };
    let mut out = Vec::new();
    let mut idx = vec![0usize; n];
    loop {
        out.push(
            l.ranges
                .iter()
                .zip(&idx)
                .map(|(r, &i)| r.lo + (r.hi - r.lo) * i as f64 / (per - 1) as f64)
                .collect(),
        );
        let mut k = 0;
        while k < n {
            idx[k] += 1;
            if idx[k] < per {
                break;
            }
            idx[k] = 0;
            k += 1;
        }
        if k == n {
            break;
        }
    }
    out
}

/// Exponents sampled on short decimals (the point verdict needs a small common denominator).
fn snap_exponents(l: &RobustLoop, p: &mut [f64]) {
    for (r, v) in l.ranges.iter().zip(p.iter_mut()) {
        if r.param.name() == "alpha" {
            *v = (*v * 100.0).round() / 100.0;
            *v = v.clamp(r.lo, r.hi);
        }
    }
}

fn random_loop(rng: &mut Lcg) -> RobustLoop {
    let c = Controller::ALL[(rng.next() * 3.0) as usize];
    let k = rng.log_uniform(5.0, 500.0);
    let omega_o = rng.log_uniform(10.0, 2000.0);
    let kind = (rng.next() * 4.0) as usize;
    let width = rng.log_uniform(0.02, 1.5);
    let around = |x: f64, w: f64| {
        let (lo, hi) = (x * (1.0 - 0.5 * w).max(0.05), x * (1.0 + w));
        format!("{}:{}", lo, hi)
    };
    match kind {
        // The paper's plant: gain, pole, gain estimate.
        0 => {
            let a0 = rng.range(-20.0, 40.0);
            let params = Params::with_omega_o(a0, 1.0, 1.0, k, omega_o);
            let mut ranges = vec![format!("b0={}", around(1.0, width))];
            if rng.next() < 0.6 {
                ranges.push(format!("a0={}:{}", a0 - 10.0 * width, a0 + 10.0 * width));
            }
            if rng.next() < 0.4 {
                ranges.push(format!("b={}", around(1.0, 0.5 * width)));
            }
            let refs: Vec<&str> = ranges.iter().map(String::as_str).collect();
            lp(c, "b0/(s^mu + a0)", &[], params, 0.0, &refs)
        }
        // The paper's plant with an uncertain delay (and gain).
        1 => {
            let params = Params::with_omega_o(10.0, 1.0, 1.0, k, omega_o);
            let tau = rng.log_uniform(1e-4, 2e-2);
            let mut ranges = vec![format!("delay=0:{tau}")];
            if rng.next() < 0.5 {
                ranges.push(format!("b0={}", around(1.0, width)));
            }
            let refs: Vec<&str> = ranges.iter().map(String::as_str).collect();
            lp(c, "b0/(s^mu + a0)", &[], params, 0.0, &refs)
        }
        // A user plant with an uncertain order and gain.
        2 => {
            let params = Params::with_omega_o(10.0, 1.0, 1.0, k, omega_o);
            let alpha = (rng.range(0.5, 1.4) * 10.0).round() / 10.0;
            let half = rng.range(0.02, 0.2);
            let ranges = [
                format!("alpha={}:{}", alpha - half, alpha + half),
                format!("k={}", around(1.0, width)),
            ];
            let refs: Vec<&str> = ranges.iter().map(String::as_str).collect();
            lp(
                c,
                "k/(s^alpha + 4*s^0.5 + 3)",
                &[("k", 1.0), ("alpha", alpha)],
                params,
                0.0,
                &refs,
            )
        }
        // A lightly damped user plant over its gain (conditionally stable loops live here).
        _ => {
            let params = Params::with_omega_o(
                10.0,
                1.0,
                1.0,
                rng.log_uniform(1.0, 60.0),
                rng.log_uniform(3.0, 150.0),
            );
            let g = rng.log_uniform(0.01, 50.0);
            let ranges = [format!("g={}", around(g, 2.0 * width))];
            let refs: Vec<&str> = ranges.iter().map(String::as_str).collect();
            lp(c, "g/(s^2 + 0.05*s + 25)", &[("g", g)], params, 0.0, &refs)
        }
    }
}

#[test]
fn proofs_are_never_contradicted_by_sampling_and_counterexamples_are_unstable() {
    let mut rng = Lcg(2024);
    let opts = RobustOptions {
        max_cells: 40_000,
        ..RobustOptions::default()
    };
    let (mut proven, mut refuted, mut undecided, mut skipped) = (0, 0, 0, 0);
    let (mut clear, mut clear_proven) = (0, 0);
    let mut loops = 0;
    while loops < 320 {
        let l = random_loop(&mut rng);
        let Ok(report) = l.prove(&opts) else {
            skipped += 1;
            continue;
        };
        loops += 1;
        // Independent sampling: certified point verdicts on a grid of the box.
        let mut unstable_seen = false;
        let mut all_clear = true;
        for mut p in samples(&l) {
            snap_exponents(&l, &mut p);
            let Ok(v) = l.point_verdict(&p) else {
                all_clear = false;
                continue;
            };
            if v.verdict == Verdict::Unstable && v.certified {
                unstable_seen = true;
                assert_ne!(
                    report.verdict,
                    RobustVerdict::RobustlyStable,
                    "proven, but certified unstable at {p:?}: {l:?}"
                );
            }
            let well_inside =
                v.verdict == Verdict::Stable && v.certified && v.margin_s.is_none_or(|m| m > 0.05);
            all_clear &= well_inside;
        }
        match report.verdict {
            RobustVerdict::RobustlyStable => proven += 1,
            RobustVerdict::NotRobustlyStable => {
                refuted += 1;
                let c = report.counterexample.as_ref().expect("a counterexample");
                let point: Vec<f64> = c.point.values.iter().map(|(_, v)| *v).collect();
                for (r, v) in l.ranges.iter().zip(&point) {
                    assert!(r.lo <= *v && *v <= r.hi, "counterexample outside the box");
                }
                let again = l.point_verdict(&point).unwrap();
                assert_eq!(again.verdict, Verdict::Unstable);
                assert!(again.certified);
            }
            RobustVerdict::Undecided => undecided += 1,
        }
        let _ = unstable_seen;
        if all_clear {
            clear += 1;
            if report.verdict == RobustVerdict::RobustlyStable {
                clear_proven += 1;
            }
        }
    }
    eprintln!(
        "{loops} loops ({skipped} skipped as invalid): {proven} proven, {refuted} refuted, {undecided} undecided; boxes whose samples all have margin_s > 0.05: {clear}, of them proven {clear_proven}"
    );
    assert!(
        proven >= 60 && refuted >= 60,
        "a mix of outcomes: {proven} / {refuted}"
    );
    // Completeness where it should be: clearly stable boxes are proven (all but a few).
    assert!(
        clear_proven as f64 >= 0.95 * clear as f64,
        "{clear_proven} of {clear} clearly stable boxes proven"
    );
}

/// The IFADRC on a lightly damped plant is conditionally stable in the plant gain: stable for
/// `b0 < 0.4505` and `b0 > 8.634`, unstable in between. Over `b0 in [0.3, 20]` the corners
/// and the centre are stable, so three samples are fooled; the proof is not.
#[test]
fn a_box_stable_at_corners_and_centre_but_not_inside_is_refuted() {
    let params = Params::with_omega_o(10.0, 10.15, 1.0, 2.0, 5.0);
    let l = lp(
        Controller::Ifadrc,
        "b0/(s^2 + 0.05*s + 25)",
        &[],
        params,
        0.0,
        &["b0=0.3:20"],
    );
    for b0 in [0.3, 10.15, 20.0] {
        let v = l.point_verdict(&[b0]).unwrap();
        assert_eq!(v.verdict, Verdict::Stable, "b0 = {b0}");
    }
    let r = l.prove(&RobustOptions::default()).unwrap();
    assert_eq!(r.verdict, RobustVerdict::NotRobustlyStable);
    let c = r.counterexample.unwrap();
    let b0 = c.point.values[0].1;
    assert!(b0 > 0.45 && b0 < 8.64, "{b0}");
    assert_eq!(l.point_verdict(&[b0]).unwrap().verdict, Verdict::Unstable);
    // The stable branch above the second crossing is proven, up to 1e-9 of the crossing.
    let above = lp(
        Controller::Ifadrc,
        "b0/(s^2 + 0.05*s + 25)",
        &[],
        params,
        0.0,
        &["b0=8.63379133:20"],
    );
    assert_eq!(
        above.prove(&RobustOptions::default()).unwrap().verdict,
        RobustVerdict::RobustlyStable
    );
}

/// A box that reaches the stability boundary (its end on the unstable side of the bisected
/// crossing, or exactly at a crossing found by `boundary`) is never proven.
#[test]
fn a_box_reaching_a_stability_boundary_is_never_proven() {
    let base = Params::with_omega_o(10.0, 10.15, 1.0, 2.0, 5.0);
    // The crossing near 8.6338, bisected by the library's boundary search.
    let crossing = {
        let b = foadrc::sweep::Base {
            plant: Some("b0/(s^2 + 0.05*s + 25)".into()),
            b: Some(1.0),
            k: 2.0,
            omega_o: 5.0,
            ..foadrc::sweep::Base::default()
        };
        let found = foadrc::sweep::boundary(
            Controller::Ifadrc,
            &b,
            foadrc::sweep::Param::B0,
            5.0,
            12.0,
            200,
        )
        .unwrap();
        found.crossings[0].clone()
    };
    assert_eq!(crossing.verdict_below, Verdict::Unstable);
    for lo in [crossing.lower, crossing.lower - 1e-6, 1.0] {
        let l = lp(
            Controller::Ifadrc,
            "b0/(s^2 + 0.05*s + 25)",
            &[],
            base,
            0.0,
            &[&format!("b0={lo}:20")],
        );
        let r = l
            .prove(&RobustOptions {
                max_cells: 20_000,
                ..RobustOptions::default()
            })
            .unwrap();
        assert_ne!(r.verdict, RobustVerdict::RobustlyStable, "b0 from {lo}");
    }
}

#[test]
fn the_paper_loops_are_proven_over_the_gain_and_pole_box() {
    for c in Controller::ALL {
        let l = lp(
            c,
            "b0/(s^mu + a0)",
            &[],
            Params::paper(),
            0.0,
            &["b0=0.5:2", "a0=-20:20"],
        );
        let r = l.prove(&RobustOptions::default()).unwrap();
        assert_eq!(
            r.verdict,
            RobustVerdict::RobustlyStable,
            "{c:?}: {:?}",
            r.notes
        );
        assert!(r.open_cells.is_empty());
    }
    // An uncertain plant order with the observer at mu = 0.8, and a delay: three parameters.
    let l = lp(
        Controller::Ifadrc,
        "b0/(s^alpha + a0)",
        &[("alpha", 0.8)],
        Params::paper(),
        0.0,
        &["alpha=0.7:0.9", "b0=0.8:1.25", "delay=0:0.0001"],
    );
    let r = l.prove(&RobustOptions::default()).unwrap();
    assert_eq!(r.verdict, RobustVerdict::RobustlyStable, "{:?}", r.notes);
    // With up to 0.2 ms of delay it is not: at alpha = 0.7, b0 = 1.25 the critical delay is
    // 0.138 ms (`foadrc stability --plant "b0/(s^0.7 + a0)" --b0 1.25 --b 1 --delay 0.0002`).
    let mut longer = l.clone();
    longer.ranges[2] = Range::parse("delay=0:0.0002").unwrap();
    let r = longer.prove(&RobustOptions::default()).unwrap();
    assert_eq!(r.verdict, RobustVerdict::NotRobustlyStable);
    let c = r.counterexample.unwrap();
    assert_eq!(c.point.values[2], ("delay".to_string(), 0.0002));
}

/// At a box of zero width the certified Ms bound brackets the `margins` figure (an independent
/// computation: certified roots of |S|' = 0).
#[test]
fn the_ms_bound_brackets_the_margins_figure() {
    for c in Controller::ALL {
        for (b0, a0) in [(1.0, 10.0), (2.0, -20.0), (0.5, 0.0)] {
            let params = Params::with_omega_o(a0, b0, 1.0, 150.0, 400.0);
            let l = lp(
                c,
                "b0/(s^mu + a0)",
                &[],
                params,
                0.0,
                &[&format!("b0={b0}:{b0}")],
            );
            let r = l
                .prove(&RobustOptions {
                    max_ms: Some(100.0),
                    ms_tolerance: 1e-4,
                    ..RobustOptions::default()
                })
                .unwrap();
            let ms = r.ms.unwrap();
            let plant = foadrc::model::Plant::paper();
            let m = margins(c, Order::parse("0.8").unwrap(), &params, &plant, None).unwrap();
            assert!(
                ms.attained <= m.ms * (1.0 + 1e-9) && m.ms <= ms.upper * (1.0 + 1e-9),
                "{c:?} b0 {b0} a0 {a0}: attained {} margins {} upper {}",
                ms.attained,
                m.ms,
                ms.upper
            );
            assert!(
                ms.upper <= ms.attained * (1.0 + 1e-4) || !r.notes.is_empty(),
                "{c:?} b0 {b0} a0 {a0}: {ms:?} {:?}",
                r.notes
            );
        }
    }
}

/// The attained Ms is a value at a point of the box, so it is at least the largest point `Ms`
/// of the box's corners (where `|S|` peaks when it is monotone in the parameters) even when the
/// refinement stops at a small budget: compared with `margins` at every corner (certified
/// roots of `|S|' = 0`, another code path).
#[test]
fn the_attained_ms_reaches_every_corner() {
    for (c, budget) in [
        (Controller::Iadrc, 60),
        (Controller::Ifadrc, 60),
        (Controller::Fadrc, 400),
    ] {
        let params = Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 400.0);
        let l = lp(
            c,
            "b0/(s^mu + a0)",
            &[],
            params,
            0.0,
            &["b0=0.5:2", "a0=-20:20"],
        );
        let r = l
            .prove(&RobustOptions {
                max_ms: Some(100.0),
                max_cells: budget,
                ..RobustOptions::default()
            })
            .unwrap();
        assert_eq!(
            r.verdict,
            RobustVerdict::RobustlyStable,
            "{c:?}: {:?}",
            r.notes
        );
        let ms = r.ms.unwrap();
        let plant = foadrc::model::Plant::paper();
        for (b0, a0) in [(0.5, -20.0), (0.5, 20.0), (2.0, -20.0), (2.0, 20.0)] {
            let at = Params::with_omega_o(a0, b0, 1.0, 150.0, 400.0);
            let m = margins(c, Order::parse("0.8").unwrap(), &at, &plant, None).unwrap();
            assert!(
                m.ms <= ms.attained * (1.0 + 1e-6) && ms.attained <= ms.upper,
                "{c:?} corner b0 {b0} a0 {a0}: margins Ms {} > attained {} (upper {})",
                m.ms,
                ms.attained,
                ms.upper
            );
        }
    }
}

#[test]
fn bad_ranges_are_named() {
    for (text, what) in [
        ("b0", "NAME=LO:HI"),
        ("b0=2:1", "LO <= HI"),
        ("K=1:2", "design"),
        ("omega_o=1:2", "design"),
        ("b0=1:inf", "finite"),
        ("2x=1:2", "identifier"),
    ] {
        let e = Range::parse(text).unwrap_err().to_string();
        assert!(e.contains(what), "{text}: {e}");
    }
    let base = |ranges: &[&str]| {
        lp(
            Controller::Iadrc,
            "k/(s^alpha + 1)",
            &[("k", 1.0), ("alpha", 0.8)],
            Params::paper(),
            0.0,
            ranges,
        )
    };
    for (ranges, what) in [
        (vec!["b=-1:1"], "excludes 0"),
        (vec!["delay=-1:1"], ">= 0"),
        (vec!["alpha=-0.5:1"], "[0, 20]"),
        (vec!["alpha=0.5:30"], "[0, 20]"),
        (vec!["b0=1:2"], "has no b0"),
        (vec!["a0=1:2"], "has no a0"),
        (vec!["x=1:2"], "no parameter \"x\""),
        (vec!["k=1:2", "k=1:3"], "once"),
    ] {
        let e = base(&ranges)
            .prove(&RobustOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(what), "{ranges:?}: {e}");
    }
    let e = base(&["k=1:2"])
        .prove(&RobustOptions {
            max_ms: Some(0.5),
            ..RobustOptions::default()
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("max_ms"), "{e}");
}
