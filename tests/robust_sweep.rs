//! Sweeps over a box: the `robust` column against proofs built by hand and against dense
//! sampling with the companion-matrix verdict, robust maps, named plant parameters as axes and
//! as uncertain ranges, and the spec's errors.

use foadrc::analysis::robust::{Range, RobustLoop, RobustOptions, RobustVerdict};
use foadrc::analysis::stability::{analyze, Verdict};
use foadrc::model::plant::{PlantTemplate, PlantValues};
use foadrc::sweep::{
    evaluate_points, evaluate_points_over, run, Axis, Base, Param, RunOptions, SweepSpec,
    UncertaintyBox, ROBUST_MAX_CELLS,
};
use foadrc::{Controller, Order, Params};

fn robust_spec() -> SweepSpec {
    let mut spec = SweepSpec::new(Base::default());
    spec.controllers = vec![Controller::Iadrc, Controller::Ifadrc];
    spec.axes.push(Axis::parse("K=log:1:1000:4").unwrap());
    spec.axes
        .push(Axis::parse("omega_o=log:10:1000:5").unwrap());
    spec.set_uncertain(vec!["b0=0.5:2".into(), "a0=-20:20".into()]);
    spec.outputs.push("robust_cells".into());
    spec
}

/// The paper's plant at `(a0, b0)` under `c` with gains `(k, omega_o)`: stable by the
/// companion-matrix verdict (a computation that shares nothing with the proof).
fn stable_at(c: Controller, k: f64, omega_o: f64, a0: f64, b0: f64) -> bool {
    let params = Params::with_omega_o(a0, b0, 1.0, k, omega_o);
    analyze(c, Order::parse("0.8").unwrap(), &params)
        .unwrap()
        .verdict
        == Verdict::Stable
}

#[test]
fn the_robust_column_is_the_proof_at_each_point_and_sampling_agrees() {
    let spec = robust_spec();
    assert_eq!(spec.outputs.last().unwrap(), "robust_cells");
    assert!(spec.outputs.iter().any(|o| o == "robust"));
    let table = run(&spec, &RunOptions::default()).unwrap().table.unwrap();
    let (controllers, ks, ws) = (
        table.controllers().unwrap(),
        table.floats("K").unwrap(),
        table.floats("omega_o").unwrap(),
    );
    let (robust, cells) = (
        table.texts("robust").unwrap(),
        table.ints("robust_cells").unwrap(),
    );
    let mut seen = std::collections::BTreeMap::new();
    for i in 0..table.rows() {
        let c = controllers[i];
        let (k, w) = (ks[i].unwrap(), ws[i].unwrap());
        // The same proof, built by hand.
        let lp = RobustLoop {
            controller: c,
            order: Order::parse("0.8").unwrap(),
            params: Params::with_omega_o(10.0, 1.0, 1.0, k, w),
            plant: PlantTemplate::parse("b0/(s^mu + a0)").unwrap(),
            values: PlantValues::new(),
            delay: 0.0,
            ranges: vec![
                Range::parse("b0=0.5:2").unwrap(),
                Range::parse("a0=-20:20").unwrap(),
            ],
            q_max: 100,
        };
        let report = lp
            .prove(&RobustOptions {
                max_cells: ROBUST_MAX_CELLS,
                ..RobustOptions::default()
            })
            .unwrap();
        assert_eq!(robust[i], report.verdict.to_string(), "row {i}");
        assert_eq!(cells[i], Some(report.cells as i64), "row {i}");
        *seen.entry(robust[i].to_string()).or_insert(0) += 1;
        // Dense sampling of the box (7 x 9 points, corners and edges included).
        let mut all_stable = true;
        for ib in 0..7 {
            for ia in 0..9 {
                let b0 = 0.5 + 1.5 * ib as f64 / 6.0;
                let a0 = -20.0 + 40.0 * ia as f64 / 8.0;
                all_stable &= stable_at(c, k, w, a0, b0);
            }
        }
        match report.verdict {
            // Soundness: a proven box has no unstable sample.
            RobustVerdict::RobustlyStable => {
                assert!(all_stable, "row {i}: proven but a sample is unstable")
            }
            // A counterexample is unstable by the companion-matrix verdict too.
            RobustVerdict::NotRobustlyStable => {
                let at = &report.counterexample.as_ref().unwrap().point.values;
                let value = |n: &str| at.iter().find(|(m, _)| m == n).unwrap().1;
                assert!(
                    !stable_at(c, k, w, value("a0"), value("b0")),
                    "row {i}: {at:?}"
                );
            }
            RobustVerdict::Undecided => {}
        }
    }
    // The grid reaches both sides of the robust boundary, and no point is left undecided.
    assert!(
        seen.get("robustly stable").copied().unwrap_or(0) >= 10,
        "{seen:?}"
    );
    assert!(
        seen.get("not robustly stable").copied().unwrap_or(0) >= 5,
        "{seen:?}"
    );
    assert!(!seen.contains_key("undecided"), "{seen:?}");
}

#[test]
fn a_sweep_draws_the_robust_map_of_each_controller() {
    let dir = std::env::temp_dir().join(format!("foadrc-robust-map-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args([
            "sweep",
            "--controller",
            "iadrc,ifadrc",
            "--axis",
            "K=log:1:1000:6",
            "--axis",
            "omega_o=log:10:1000:7",
            "--uncertain",
            "b0=0.5:2",
            "--uncertain",
            "a0=-20:20",
            "--quiet",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for c in ["iadrc", "ifadrc"] {
        for ext in ["png", "svg"] {
            let f = dir.join(format!("map_robust_{c}.{ext}"));
            assert!(
                std::fs::metadata(&f).unwrap().len() > 1000,
                "{}",
                f.display()
            );
        }
    }
    let spec = std::fs::read_to_string(dir.join("spec.json")).unwrap();
    assert!(
        spec.contains("\"uncertain\"") && spec.contains("a0=-20:20"),
        "{spec}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn named_parameters_as_axes_equal_the_plant_written_with_numbers() {
    let base = Base {
        plant: Some("k/(T*s^alpha + c)".into()),
        plant_params: [("k", 2.0), ("T", 1.0), ("alpha", 0.9), ("c", 10.0)]
            .iter()
            .map(|(n, v)| (n.to_string(), *v))
            .collect(),
        ..Base::default()
    };
    let mut spec = SweepSpec::new(base);
    spec.controllers = vec![Controller::Ifadrc];
    spec.axes.push(Axis::parse("alpha=0.5,0.9,1.2").unwrap());
    spec.axes.push(Axis::parse("c=-20,0,20").unwrap());
    assert_eq!(spec.axes[0].param, Param::named("alpha").unwrap());
    let table = run(&spec, &RunOptions::default()).unwrap().table.unwrap();
    let outputs: Vec<String> = spec.outputs.clone();
    let (alphas, cs) = (table.floats("alpha").unwrap(), table.floats("c").unwrap());
    for i in 0..table.rows() {
        let (alpha, c) = (alphas[i].unwrap(), cs[i].unwrap());
        let text = format!(
            "2/(s^{} {} {})",
            foadrc::format::number(alpha),
            if c < 0.0 { "-" } else { "+" },
            foadrc::format::number(c.abs())
        );
        let numbers = Base {
            plant: Some(text.clone()),
            ..Base::default()
        };
        let one = evaluate_points(&numbers, &[Controller::Ifadrc], &[], &outputs, Some(1)).unwrap();
        for o in ["margin", "pole_re", "pole_im"] {
            assert_eq!(
                table.floats(o).unwrap()[i],
                one.floats(o).unwrap()[0],
                "{o} at alpha = {alpha}, c = {c} ({text})"
            );
        }
        assert_eq!(
            table.texts("verdict").unwrap()[i],
            one.texts("verdict").unwrap()[0]
        );
    }
}

#[test]
fn a_named_parameter_is_uncertain_in_a_sweep_and_in_tune() {
    // The plant's own gain k uncertain: the same verdict as b0 uncertain on the paper's plant.
    let named = Base {
        plant: Some("k/(s^mu + a0)".into()),
        plant_params: [("k".to_string(), 1.0)].into_iter().collect(),
        ..Base::default()
    };
    let outputs = ["robust".to_string(), "robust_cells".to_string()];
    let k = [3.0, 150.0];
    let w = [20.0, 400.0];
    let params: [(Param, &[f64]); 2] = [(Param::K, &k), (Param::OmegaO, &w)];
    let by_name = evaluate_points_over(
        &named,
        &[Controller::Ifadrc],
        &params,
        &outputs,
        &["k=0.5:2".into(), "a0=-20:20".into()],
        Some(1),
    )
    .unwrap();
    let by_b0 = evaluate_points_over(
        &Base::default(),
        &[Controller::Ifadrc],
        &params,
        &outputs,
        &["b0=0.5:2".into(), "a0=-20:20".into()],
        Some(1),
    )
    .unwrap();
    assert_eq!(
        by_name.texts("robust").unwrap(),
        by_b0.texts("robust").unwrap()
    );
    assert_eq!(
        by_name.texts("robust").unwrap(),
        ["not robustly stable", "robustly stable"]
    );
    // tune --uncertain takes the name too (its box grid sets the plant's parameter).
    let b = UncertaintyBox::parse(&["k=0.5:2".into()], 3).unwrap();
    assert_eq!(b.ranges, vec![(Param::named("k").unwrap(), 0.5, 2.0)]);
}

#[test]
fn robust_sweeps_refuse_what_cannot_mean_anything() {
    let file = |text: &str| SweepSpec::from_toml(text, "s.toml").map_err(|e| e.to_string());
    // A box parameter on an axis too.
    let e = file("uncertain = [\"b0=0.5:2\"]\n[[axis]]\nparam = \"b0\"\nvalues = [1, 2]\n")
        .unwrap_err();
    assert!(e.contains("b0") && e.contains("not also an axis"), "{e}");
    // The robust output without a box.
    let e = file("outputs = [\"verdict\", \"robust\"]\n").unwrap_err();
    assert!(e.contains("uncertainty box"), "{e}");
    // A bad range, with its line.
    let e = file("chunk_size = 5\nuncertain = [\"K=1:2\"]\n").unwrap_err();
    assert!(e.contains("s.toml:2") && e.contains("K"), "{e}");
    // A name the plant does not have, before any work.
    let e = file("uncertain = [\"zeta=1:2\"]\n").unwrap_err();
    assert!(e.contains("zeta") && e.contains("no parameter"), "{e}");
    let e = evaluate_points_over(
        &Base::default(),
        &[Controller::Ifadrc],
        &[],
        &["robust".into()],
        &["zeta=1:2".into()],
        Some(1),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("zeta"), "{e}");
    // A named exponent whose value does not fit q_max is refused before any work.
    let e = file(
        "[base]\nplant = \"1/(s^alpha + 1)\"\n[base.plant_params]\nalpha = 0.5\n[[axis]]\nparam = \"alpha\"\nvalues = [0.5, 0.1234567]\n",
    )
    .unwrap_err();
    assert!(e.contains("alpha") || e.contains("q_max"), "{e}");
    // A spec with a box round-trips through its JSON (resume and merge read it back).
    let spec = file("uncertain = [\"b0=0.5:2\"]\nrobust_max_cells = 500\n").unwrap();
    let json = serde_json::to_string(&spec).unwrap();
    let back: SweepSpec = serde_json::from_str(&json).unwrap();
    assert_eq!(back, spec);
    assert_eq!(back.robust_max_cells, Some(500));
}
