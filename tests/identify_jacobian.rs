//! The fit's analytic Jacobian on time data (`Model::time_jacobian`) against central differences
//! of the model's own output, column by column: templates with numerator terms, products of
//! parameters (a parameter squared, factors of a product), a free delay, an offset, a joint log
//! with a level per log at rest, uniform and non-uniform sample times.

use foadrc::analysis::identify::{DelayMode, Model, TimeData, TimePlan};
use foadrc::model::plant::PlantValues;

fn prbs(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| if (i * 7919 / 37) % 3 == 0 { 1.0 } else { 0.2 })
        .collect()
}

fn log(n: usize, dt: f64, uniform: bool, first: f64) -> TimeData {
    let t: Vec<f64> = (0..n)
        .map(|i| {
            i as f64 * dt
                + if uniform {
                    0.0
                } else {
                    0.3 * dt * ((i * 13 % 7) as f64 / 7.0)
                }
        })
        .collect();
    let mut u = prbs(n);
    u[0] = first;
    let y: Vec<f64> = (0..n).map(|i| (i as f64 * 0.01).sin()).collect();
    TimeData::new(t, u, y).unwrap()
}

/// Central differences (relative step 1e-4) of `time_output` against `time_jacobian`, every
/// column, to 1e-6 of the output's scale (measured: truncation and rounding leave ~4e-8; the
/// delays are not multiples of the sample step, where the step response's kink at `t = 0`
/// would sit on a sample and a central difference straddle it).
fn check(model: &Model, values: &[f64], data: &TimeData) {
    let plan = TimePlan::new(model, data).unwrap();
    let columns = model.time_jacobian(values, data, &plan).unwrap();
    let free = model.free();
    assert_eq!(columns.len(), free.len());
    let y = model.time_output(values, data, &plan).unwrap();
    let scale = y.iter().fold(1.0f64, |a, v| a.max(v.abs()));
    for (c, &i) in free.iter().enumerate() {
        let h = 1e-4 * values[i].abs().max(1e-3);
        let (mut up, mut down) = (values.to_vec(), values.to_vec());
        up[i] += h;
        down[i] -= h;
        let yu = model.time_output(&up, data, &plan).unwrap();
        let yd = model.time_output(&down, data, &plan).unwrap();
        for (row, ((a, b), d)) in yu.iter().zip(&yd).zip(&columns[c]).enumerate() {
            let fd = (a - b) / (2.0 * h);
            assert!(
                (fd - d).abs() <= 1e-6 * scale,
                "{} column {} row {row}: analytic {d} vs {fd}",
                model.template.text,
                model.parameters[i].name
            );
        }
    }
}

#[test]
fn analytic_columns_equal_central_differences() {
    let fix = PlantValues::new();
    let cases: [(&str, &[f64]); 3] = [
        // k, c, gamma, a1, alpha, a2, beta, delay, offset
        (
            "k*(c*s^gamma + 1)/(a1*s^alpha + a2*s^beta + 1)",
            &[3.2, 0.3, 0.45, 0.05, 1.6, 0.9, 0.7, 0.0153, 0.2],
        ),
        // k, a, T1, T2, delay, offset: the product of two factors has T1*T2 s^1.7.
        (
            "k*(a*s^0.5 + 1)/((T1*s^0.7 + 1)*(T2*s + 1))",
            &[2.0, 0.4, 0.8, 0.3, 0.0207, -0.1],
        ),
        // k, T, alpha, delay, offset: T squared.
        (
            "k/(T*T*s^alpha + T*s^0.9 + 1)",
            &[1.5, 0.6, 1.7, 0.0111, 0.0],
        ),
    ];
    for uniform in [true, false] {
        let data = log(400, 0.005, uniform, 1.0);
        for (text, values) in cases {
            let model = Model::new(text, DelayMode::Free, true, &fix, &[], 1.0).unwrap();
            assert_eq!(model.parameters.len(), values.len(), "{text}");
            check(&model, values, &data);
        }
    }
}

#[test]
fn a_joint_log_has_a_level_column_per_log_at_rest() {
    let fix = PlantValues::new();
    let a = log(300, 0.005, true, 1.0);
    let b = log(250, 0.005, true, 0.2);
    let c = log(200, 0.004, false, 1.0);
    let data = TimeData::joint(vec![(a, true), (b, false), (c, true)]).unwrap();
    let model = Model::joint(
        "k/(a1*s^alpha + a2*s^beta + 1)",
        DelayMode::Free,
        &[true, false, true],
        &fix,
        &[],
        1.0,
    )
    .unwrap();
    let names: Vec<&str> = model.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        ["k", "a1", "alpha", "a2", "beta", "delay", "offset_1", "offset_3"]
    );
    check(
        &model,
        &[3.2, 0.05, 1.6, 0.9, 0.7, 0.0123, 0.5, -0.25],
        &data,
    );
}
