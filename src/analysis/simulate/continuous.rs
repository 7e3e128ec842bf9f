//! The continuous closed loop, the reference the sampled loops converge to.

use crate::analysis::frequency::{transfer_function, CompiledTf, Object};
use crate::analysis::stability;
use crate::error::Result;
use crate::math::laplace::invert_with_poles;
use crate::math::order::Order;
use crate::model::{Controller, Params};
use num_complex::Complex64 as C;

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
    let tf = CompiledTf::new(
        &transfer_function(controller, Object::ClosedLoop)?,
        order.value(),
        params,
    );
    let poles: Vec<C> = rep.poles_s.iter().map(|p| C::new(p.re, p.im)).collect();
    let f = |s: C| tf.at_complex(s) * reference / s;
    let mut out = invert_with_poles(
        f,
        &poles,
        &times.iter().map(|&t| t.max(1e-300)).collect::<Vec<_>>(),
    )?;
    for (o, &t) in out.iter_mut().zip(times) {
        if t <= 0.0 {
            *o = 0.0;
        }
    }
    Ok(out)
}
