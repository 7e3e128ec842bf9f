//! A large box (more than 16 grid points) is searched on an active set of its points: the
//! design must still meet every limit at every point, its reported worst cases must be the
//! worst over every point (computed here directly by `margins` at each), and it must be the
//! design the search on every point finds.

use foadrc::analysis::margins::margins;
use foadrc::analysis::stability::Verdict;
use foadrc::model::Plant;
use foadrc::sweep::design::{design, design_on_every_point, DesignSpec, Limits, Objective};
use foadrc::sweep::{Base, Param, UncertaintyBox};
use foadrc::{Controller, Order, Params};

/// `b0 in [0.5, 2] x a0 in [-20, 20]` at 5 points each (25 > 16), the continuous bandwidth
/// objective under `Ms <= 1.4`, `PM >= 45 deg`.
#[test]
fn a_large_box_on_an_active_set_meets_every_limit_at_every_point() {
    let ub = UncertaintyBox {
        ranges: vec![(Param::B0, 0.5, 2.0), (Param::A0, -20.0, 20.0)],
        points: 5,
        extra_points: vec![],
    };
    let spec = DesignSpec {
        objective: Objective::Bandwidth,
        limits: Limits {
            max_ms: Some(1.4),
            min_phase_margin: Some(45.0),
            ..Limits::default()
        },
        sampling: None,
        k_range: (10.0, 1000.0),
        omega_o_range: (10.0, 5000.0),
        grid: 8,
    };
    let d = design(Controller::Iadrc, &Base::default(), &ub, &spec).unwrap();
    let set: usize = d
        .search
        .split("on an active set of ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no active set in {}", d.search));
    assert!(set < 25, "{}", d.search);
    let order = Order::parse("0.8").unwrap();
    let mut figures = Vec::new();
    for i in 0..5 {
        for j in 0..5 {
            let (b0, a0) = (0.5 + 1.5 * i as f64 / 4.0, -20.0 + 40.0 * j as f64 / 4.0);
            let p = Params::with_omega_o(a0, b0, 1.0, d.k, d.omega_o);
            figures.push(margins(Controller::Iadrc, order, &p, &Plant::paper(), None).unwrap());
        }
    }
    assert!(figures.iter().all(|m| m.verdict == Verdict::Stable));
    let max_ms = figures.iter().map(|m| m.ms).fold(0.0, f64::max);
    let min_pm = figures
        .iter()
        .map(|m| m.phase_margin_deg.unwrap_or(f64::INFINITY))
        .fold(f64::INFINITY, f64::min);
    let min_bw = figures
        .iter()
        .map(|m| m.bandwidth.unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(max_ms <= 1.4 && min_pm >= 45.0, "Ms {max_ms}, PM {min_pm}");
    let worst = |name: &str| d.constraints.iter().find(|c| c.name == name).unwrap().worst;
    assert_eq!(worst("ms"), Some(max_ms));
    assert_eq!(worst("phase_margin_deg"), Some(min_pm));
    assert_eq!(d.objective_value, min_bw);
    let every = design_on_every_point(Controller::Iadrc, &Base::default(), &ub, &spec).unwrap();
    assert_eq!(
        (d.k, d.omega_o),
        (every.k, every.omega_o),
        "{}",
        every.search
    );
    assert_eq!(d.objective_value, every.objective_value);
}
