//! Step-response metrics of a sampled output.

use serde::Serialize;

/// Step-response metrics (reference `v`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// 10 % to 90 % rise time (s); `None` if not reached.
    pub rise_time: Option<f64>,
    /// Time after which `|y - v| <= 2 % |v|` (s); `None` if it never settles within the horizon.
    pub settling_time: Option<f64>,
    /// `(max y - v) / v` in percent (0 if no overshoot).
    pub overshoot_percent: f64,
    /// `|v - mean(y)|` over the last 5 % of the horizon.
    pub steady_state_error: f64,
    /// `sum |v - y| T`.
    pub iae: f64,
    /// `sum t |v - y| T`.
    pub itae: f64,
    /// `max |y|` (divergence shows here).
    pub peak_abs: f64,
}

/// How the loop rejected a disturbance that starts at `onset`: `e = y - v` from `onset` on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rejection {
    /// First sample time (s) where the disturbance (or the load) is not zero.
    pub onset: f64,
    /// `sum |y - v| T` from the onset on.
    pub iae: f64,
    /// `max |y - v|` from the onset on.
    pub peak_deviation: f64,
    /// When (s after the onset) that deviation peaks.
    pub peak_after: f64,
    /// Time after the onset from which `|y - v|` stays within 2 % of the peak deviation
    /// (`None`: not within the horizon, e.g. under a sine).
    pub recovery_time: Option<f64>,
}

/// [`Rejection`] of `y` at `t` against the reference `v` for a disturbance starting at sample
/// `onset` (`None` when the disturbance never starts within the horizon).
pub fn rejection(t: &[f64], y: &[f64], v: f64, onset: usize) -> Option<Rejection> {
    if onset >= y.len() {
        return None;
    }
    let dt = if t.len() > 1 { t[1] - t[0] } else { 0.0 };
    let e: Vec<f64> = y[onset..].iter().map(|y| (y - v).abs()).collect();
    let (peak_index, peak) =
        e.iter().enumerate().fold(
            (0, 0.0f64),
            |(i, m), (j, &x)| if x > m { (j, x) } else { (i, m) },
        );
    let band = 0.02 * peak;
    let recovery_time = match e.iter().rposition(|&x| x > band) {
        None => Some(0.0),
        Some(i) if i + 1 < e.len() => Some(t[onset + i + 1] - t[onset]),
        Some(_) => None,
    };
    Some(Rejection {
        onset: t[onset],
        iae: e.iter().sum::<f64>() * dt,
        peak_deviation: peak,
        peak_after: t[onset + peak_index] - t[onset],
        recovery_time,
    })
}

/// Compute [`Metrics`] of `y` sampled at `t` against the step `v`.
pub fn metrics(t: &[f64], y: &[f64], v: f64) -> Metrics {
    let n = y.len();
    let dt = if n > 1 { t[1] - t[0] } else { 0.0 };
    let cross = |level: f64| {
        y.iter()
            .position(|&x| (x - level) * v.signum() >= 0.0)
            .map(|i| t[i])
    };
    let rise_time = match (cross(0.1 * v), cross(0.9 * v)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let band = 0.02 * v.abs();
    let settling_time = match y.iter().rposition(|&x| (x - v).abs() > band) {
        None => Some(0.0),
        Some(i) if i + 1 < n => Some(t[i + 1]),
        Some(_) => None,
    };
    let peak = y
        .iter()
        .fold(f64::NEG_INFINITY, |m, &x| m.max(x * v.signum()));
    let tail = (n / 20).max(1);
    let mean_tail = y[n - tail..].iter().sum::<f64>() / tail as f64;
    let (mut iae, mut itae) = (0.0, 0.0);
    for (ti, yi) in t.iter().zip(y) {
        let e = (v - yi).abs();
        iae += e * dt;
        itae += ti * e * dt;
    }
    Metrics {
        rise_time,
        settling_time,
        overshoot_percent: if v != 0.0 {
            ((peak - v.abs()) / v.abs() * 100.0).max(0.0)
        } else {
            0.0
        },
        steady_state_error: (v - mean_tail).abs(),
        iae,
        itae,
        peak_abs: y.iter().fold(0.0f64, |m, x| m.max(x.abs())),
    }
}

/// The step's initial wrong-way excursion: `max(0, -min(y sgn v)) / |v|` in percent.
pub fn undershoot_percent(y: &[f64], v: f64) -> f64 {
    let low = y.iter().fold(0.0f64, |m, &x| m.min(x * v.signum()));
    -low / v.abs() * 100.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_order_step_has_its_closed_form_metrics() {
        // y = 1 - e^{-t}: rise 10-90 % = ln 9, 2 % settling at ln 50, no overshoot.
        let dt = 1e-4;
        let t: Vec<f64> = (0..=100_000).map(|k| k as f64 * dt).collect();
        let y: Vec<f64> = t.iter().map(|t| 1.0 - (-t).exp()).collect();
        let m = metrics(&t, &y, 1.0);
        assert!((m.rise_time.unwrap() - 9f64.ln()).abs() < 2.0 * dt);
        assert!((m.settling_time.unwrap() - 50f64.ln()).abs() < 2.0 * dt);
        assert_eq!(m.overshoot_percent, 0.0);
        // IAE = integral of e^{-t} over [0, 10] = 1 - e^{-10}, rectangle rule within dt.
        assert!((m.iae - (1.0 - (-10f64).exp())).abs() < 2.0 * dt);
        assert!(m.steady_state_error < 1e-4 && (m.peak_abs - y[y.len() - 1]).abs() < 1e-15);
    }

    #[test]
    fn overshoot_and_unsettled_signals() {
        let t: Vec<f64> = (0..100).map(|k| k as f64).collect();
        let mut y = vec![1.0; 100];
        y[10] = 1.5;
        let m = metrics(&t, &y, 1.0);
        assert!((m.overshoot_percent - 50.0).abs() < 1e-12);
        assert_eq!(m.settling_time, Some(11.0));
        y[99] = 2.0; // leaves the band at the last sample: never settles within the horizon
        assert_eq!(metrics(&t, &y, 1.0).settling_time, None);
        // A negative step is measured against its own sign.
        let neg: Vec<f64> = y.iter().map(|v| -v).collect();
        assert_eq!(metrics(&t, &neg, -1.0).overshoot_percent, 100.0);
    }
}
