//! The continuous closed loop, the reference the sampled loops converge to.

use crate::analysis::delay::analyze_delayed;
use crate::analysis::frequency::{transfer_function, CompiledTf, Object};
use crate::analysis::stability;
use crate::error::Result;
use crate::math::branch::principal_pow;
use crate::math::laplace::invert_with_poles;
use crate::math::order::Order;
use crate::model::{closed_loop_with, CharPoly, Controller, Params, Plant, Signal};
use num_complex::Complex64 as C;
use serde::Serialize;

/// The continuous-time closed-loop step response `y(t) = L^-1[T(s) v / s]` with `T = Y/V`
/// derived from the block equations, by parabolic-contour inversion with the principal-sheet
/// poles removed first ([`crate::math::laplace`]). `mu` must be rational within `q <= 100` (the poles
/// come from the stability analysis); the transfer function uses the same `p/q`.
pub fn continuous_step(
    controller: Controller,
    mu: f64,
    params: &Params,
    reference: f64,
    times: &[f64],
) -> Result<Vec<f64>> {
    let order = Order::from_f64(mu, 100)?;
    let rep = stability::analyze(controller, order, params)?;
    let poles: Vec<C> = rep.poles_s.iter().map(|p| C::new(p.re, p.im)).collect();
    let tf = transfer_function(controller, Object::ClosedLoop)?;
    let tf = CompiledTf::new(&tf, order.value(), params);
    invert_step(&tf, &poles, reference, times, 0.0)
}

/// `L^-1[s^power T(s) v / s]` at `times` (`power` 0: the step response, 1: its derivative, `mu`:
/// its fractional derivative), with the loop's principal-sheet poles removed first; 0 at
/// `t <= 0`.
fn invert_step(
    tf: &CompiledTf,
    poles: &[C],
    reference: f64,
    times: &[f64],
    power: f64,
) -> Result<Vec<f64>> {
    let f = |s: C| {
        let v = tf.at_complex(s) * reference;
        if power == 0.0 {
            v / s
        } else if power == 1.0 {
            v
        } else {
            v * principal_pow(s, power - 1.0)
        }
    };
    let mut out = invert_with_poles(
        f,
        poles,
        &times.iter().map(|&t| t.max(1e-300)).collect::<Vec<_>>(),
    )?;
    for (o, &t) in out.iter_mut().zip(times) {
        if t <= 0.0 {
            *o = 0.0;
        }
    }
    Ok(out)
}

/// Every series of the continuous loop's step response, named as in the sampled run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContinuousResult {
    /// Times (s).
    pub t: Vec<f64>,
    /// Plant output.
    pub y: Vec<f64>,
    /// Plant input.
    pub u: Vec<f64>,
    /// Observer state `z1`.
    pub z1: Vec<f64>,
    /// Observer state `z2`.
    pub z2: Vec<f64>,
    /// IFESO's `q_hat` (IFADRC only).
    pub q_hat: Option<Vec<f64>>,
    /// True total disturbance as in the sampled run: `y' - b u` (IADRC), `-a0 y + (b0 - b) u`
    /// (FADRC, IFADRC on the paper's plant) or `D^mu y - b u` (FADRC, IFADRC on a user plant); no
    /// external disturbance here.
    pub f_true: Vec<f64>,
    /// The loop's verdict (from the analysis whose poles the inversion removed).
    pub verdict: stability::Verdict,
}

/// The continuous closed loop's response to a reference step `v`: every signal of the loop by
/// inverse Laplace transform of its transfer function from `v` (derived by Cramer's rule).
pub fn continuous_response(
    controller: Controller,
    mu: f64,
    params: &Params,
    reference: f64,
    times: &[f64],
) -> Result<ContinuousResult> {
    continuous_response_on(controller, mu, params, &Plant::paper(), reference, times)
}

/// [`continuous_response`] on a user plant (`mu` is the order the observer assumes). With an
/// input delay the loop's poles are the roots of a quasi-polynomial: none is removed, and the
/// inversion relies on the parabolic contour enclosing them (checked by the caller against the
/// sampled loop as `fs` grows).
pub fn continuous_response_on(
    controller: Controller,
    mu: f64,
    params: &Params,
    plant: &Plant,
    reference: f64,
    times: &[f64],
) -> Result<ContinuousResult> {
    let order = Order::from_f64(mu, 100)?;
    let cp = CharPoly::with_plant(controller, order, plant, 100)?;
    let (poles, verdict) = if cp.has_delay() {
        (vec![], analyze_delayed(&cp, params)?.verdict)
    } else {
        let rep = stability::analyze_with(&cp, params, crate::math::roots::Method::Companion)?;
        let poles: Vec<C> = rep.poles_s.iter().map(|p| C::new(p.re, p.im)).collect();
        (poles, rep.verdict)
    };
    let sys = closed_loop_with(controller, plant.equation());
    let signal = |to: Signal, power: f64| -> Result<Vec<f64>> {
        let tf =
            CompiledTf::with_plant(&sys.transfer(Signal::V, to)?, order.value(), params, plant);
        invert_step(&tf, &poles, reference, times, power)
    };
    let (y, u) = (signal(Signal::Y, 0.0)?, signal(Signal::U, 0.0)?);
    let f_true = match controller {
        Controller::Iadrc => {
            let ydot = signal(Signal::Y, 1.0)?;
            ydot.iter().zip(&u).map(|(d, u)| d - params.b * u).collect()
        }
        _ if !plant.is_paper() => {
            let d_mu = signal(Signal::Y, order.value())?;
            d_mu.iter().zip(&u).map(|(d, u)| d - params.b * u).collect()
        }
        _ => y
            .iter()
            .zip(&u)
            .map(|(y, u)| -params.a0 * y + (params.b0 - params.b) * u)
            .collect(),
    };
    Ok(ContinuousResult {
        t: times.to_vec(),
        z1: signal(Signal::Z1, 0.0)?,
        z2: signal(Signal::Z2, 0.0)?,
        q_hat: match controller {
            Controller::Ifadrc => Some(signal(Signal::QHAT, 0.0)?),
            _ => None,
        },
        y,
        u,
        f_true,
        verdict,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_series_agrees_with_the_loop_equations() {
        // IADRC at the paper's parameters: at the end the loop has settled, y -> v, and the
        // proportional law gives u0 = K (v - z1), u = (u0 - z2) / b.
        let p = Params::paper();
        let t: Vec<f64> = (1..=40).map(|k| k as f64 * 0.005).collect();
        let r = continuous_response(Controller::Iadrc, 0.8, &p, 1.0, &t).unwrap();
        let y_only = continuous_step(Controller::Iadrc, 0.8, &p, 1.0, &t).unwrap();
        for (i, y) in y_only.iter().enumerate() {
            assert!((r.y[i] - y).abs() < 1e-12);
            let u = (p.k * (1.0 - r.z1[i]) - r.z2[i]) / p.b;
            assert!(
                (u - r.u[i]).abs() < 1e-6 * (1.0 + u.abs()),
                "{i}: {u} {}",
                r.u[i]
            );
        }
        assert!((r.y[39] - 1.0).abs() < 0.02);
        assert!(r.q_hat.is_none());
    }
}
