//! Numerical inversion of Laplace transforms on a parabolic Talbot contour, with pole removal.
//!
//! Weideman & Trefethen (2007): `s(theta) = (N/t)(0.1309 - 0.1194 theta^2 + 0.25 i theta)`,
//! midpoint rule with `N` nodes on `(-pi, pi)`. The contour wraps around the negative real axis,
//! so branch cuts of `s^mu` there are allowed. Poles off the axis slow the quadrature down (or lie
//! outside the contour for large `t`), so [`invert_with_poles`] removes the known poles first:
//! each residue `R_p` is computed by the trapezoidal rule on a small circle around `p` (spectrally
//! accurate), `F - sum R_p/(s - p)` is inverted on the parabola, and `sum R_p e^{p t}` is added
//! back exactly. Rounding grows like `e^{0.1309 N}`, so `N` stays small.

use crate::error::{Error, Result};
use num_complex::Complex64 as C;

const A: f64 = 0.1309;
const B: f64 = 0.1194;
const D: f64 = 0.25;
/// Fewest nodes (error ~ e^{-1.0 N} for an analytic integrand: ~1e-14 at 32).
pub const MIN_NODES: usize = 32;
/// Most nodes (rounding amplification e^{0.1309 N} ~ 5e5 at 100).
pub const MAX_NODES: usize = 100;

/// Is the pole `p` inside the contour for `n` nodes at time `t`?
fn encloses(p: C, n: usize, t: f64) -> bool {
    // The contour point with the pole's imaginary part: 0.25 N theta / t = |Im p|.
    let theta = 4.0 * p.im.abs() * t / n as f64;
    theta < std::f64::consts::PI && p.re < n as f64 / t * (A - B * theta * theta)
}

/// The fewest nodes (in `[MIN_NODES, MAX_NODES]`) whose contour at `t` encloses every pole that
/// still matters (`Re(p) t > -35`, i.e. `e^{p t}` above ~6e-16); an error if none does.
pub fn nodes_for(poles: &[C], t: f64) -> Result<usize> {
    let relevant: Vec<&C> = poles.iter().filter(|p| p.re * t > -35.0).collect();
    (MIN_NODES..=MAX_NODES)
        .find(|&n| relevant.iter().all(|&&p| encloses(p, n, t)))
        .ok_or_else(|| {
            Error::Numerical(format!(
                "Laplace inversion at t = {t}: a pole is outside every parabolic contour with <= {MAX_NODES} nodes (a lightly damped pole far from the origin)"
            ))
        })
}

/// `f(t)` from `F(s)` with `n` nodes.
pub fn invert(f: impl Fn(C) -> C, t: f64, n: usize) -> f64 {
    let h = 2.0 * std::f64::consts::PI / n as f64;
    let scale = n as f64 / t;
    let mut sum = C::new(0.0, 0.0);
    for k in 0..n {
        let theta = -std::f64::consts::PI + (k as f64 + 0.5) * h;
        let s = C::new(scale * (A - B * theta * theta), scale * D * theta);
        let ds = C::new(-2.0 * B * scale * theta, scale * D);
        sum += (s * t).exp() * f(s) * ds;
    }
    // (1 / 2 pi i) * h * sum
    (sum * h / C::new(0.0, 2.0 * std::f64::consts::PI)).re
}

/// Nodes on the parabola after pole removal (error ~ e^{-1.0 N} for a cut on the negative axis).
pub const NODES: usize = 48;

/// The parabola with `n` nodes in units of `n/t`: at time `t` the nodes are `s_k = (n/t)
/// sigma_k`, so `e^{s_k t} = e^{n sigma_k}` and `ds_k = (n/t) delta_k` do not depend on `t`. A
/// transform made of powers `c s^beta` then costs one real power per term and time
/// (`s^beta = (n/t)^beta sigma_k^beta` on the principal branch, `n/t > 0`) instead of a complex
/// power and exponential per node ([`invert_smooth_scaled`]).
#[derive(Debug, Clone)]
pub struct Contour {
    sigma: Vec<C>,
    /// `e^{n sigma_k} delta_k`.
    weight: Vec<C>,
}

impl Contour {
    /// The contour of `n` nodes.
    pub fn new(n: usize) -> Contour {
        let h = 2.0 * std::f64::consts::PI / n as f64;
        let nf = n as f64;
        let (sigma, weight) = (0..n)
            .map(|k| {
                let theta = -std::f64::consts::PI + (k as f64 + 0.5) * h;
                let sigma = C::new(A - B * theta * theta, D * theta);
                let delta = C::new(-2.0 * B * theta, D);
                (sigma, (sigma * nf).exp() * delta)
            })
            .unzip();
        Contour { sigma, weight }
    }

    /// `sigma_k`, the nodes at `n/t = 1`.
    pub fn nodes(&self) -> &[C] {
        &self.sigma
    }

    /// `f(t)` from the values `F(s_k)` at the nodes of time `t` (in node order).
    fn invert(&self, t: f64, values: &[C]) -> f64 {
        let n = self.sigma.len() as f64;
        let h = 2.0 * std::f64::consts::PI / n;
        let sum: C = self.weight.iter().zip(values).map(|(w, v)| w * v).sum();
        // (1 / 2 pi i) h (n/t) sum
        (sum * (h * n / t) / C::new(0.0, 2.0 * std::f64::consts::PI)).re
    }
}

/// [`invert_smooth`] for a transform evaluated at every node of a time at once:
/// `at_nodes(scale, out)` writes `F(scale sigma_k)` into `out[k]` ([`Contour::nodes`],
/// [`NODES`] of them, `scale = NODES/t`); `f` evaluates `F` anywhere (the residue circles).
/// The same quadrature as [`invert_smooth`]; the values differ from it by rounding only.
pub fn invert_smooth_scaled(
    f: impl Fn(C) -> C,
    mut at_nodes: impl FnMut(f64, &mut [C]),
    poles: &[C],
    times: &[f64],
) -> Result<(Vec<C>, Vec<f64>)> {
    let residues = residues(&f, poles)?;
    let contour = Contour::new(NODES);
    let mut values = vec![C::new(0.0, 0.0); NODES];
    let out = times
        .iter()
        .map(|&t| {
            if !(t > 0.0 && t.is_finite()) {
                return Err(Error::invalid("t", t, "times > 0"));
            }
            let scale = NODES as f64 / t;
            at_nodes(scale, &mut values);
            for (v, sigma) in values.iter_mut().zip(contour.nodes()) {
                let s = sigma * scale;
                for (&p, &r) in poles.iter().zip(&residues) {
                    *v -= r / (s - p);
                }
            }
            Ok(contour.invert(t, &values))
        })
        .collect::<Result<Vec<f64>>>()?;
    Ok((residues, out))
}

/// The residues of `f` at `poles` (simple, separated from each other and the cut).
fn residues(f: &impl Fn(C) -> C, poles: &[C]) -> Result<Vec<C>> {
    let mut residues = Vec::with_capacity(poles.len());
    for (i, &p) in poles.iter().enumerate() {
        let mut gap = if p.re < 0.0 { p.im.abs() } else { p.norm() };
        for (j, &q) in poles.iter().enumerate() {
            if i != j {
                gap = gap.min((p - q).norm());
            }
        }
        let separated = gap > 1e-9 * p.norm().max(1.0); // false for NaN too
        if !separated {
            return Err(Error::Numerical(format!(
                "Laplace inversion: pole {p} too close to another pole or to the branch cut"
            )));
        }
        residues.push(residue(f, p, 0.25 * gap));
    }
    Ok(residues)
}

/// Residue of `f` at the simple pole `p`, by the trapezoidal rule on the circle `|s - p| = rho`.
pub fn residue(f: &impl Fn(C) -> C, p: C, rho: f64) -> C {
    let m = 64;
    let mut sum = C::new(0.0, 0.0);
    for k in 0..m {
        let e = C::from_polar(
            1.0,
            2.0 * std::f64::consts::PI * (k as f64 + 0.5) / m as f64,
        );
        // (1/2 pi i) oint f ds with ds = i rho e dtheta  ->  (rho / m) sum f e
        sum += f(p + e * rho) * e;
    }
    sum * rho / m as f64
}

/// `f(t)` for each `t` from `F(s)` with known poles `poles` (simple, on the principal sheet).
///
/// Errors if a time is not positive or the poles are too close to each other or to the branch cut
/// for a residue circle.
pub fn invert_with_poles(f: impl Fn(C) -> C, poles: &[C], times: &[f64]) -> Result<Vec<f64>> {
    let (residues, mut values) = invert_smooth(f, poles, times)?;
    for (v, &t) in values.iter_mut().zip(times) {
        for (&p, &r) in poles.iter().zip(&residues) {
            *v += (r * (p * t).exp()).re;
        }
    }
    Ok(values)
}

/// The residues `R_p` of `F` at `poles` and the inverse of the pole-free part
/// `F - sum R_p / (s - p)` at `times` (so `f(t) = smooth(t) + sum R_p e^{p t}`). Keeping the two
/// apart lets a caller handle growing modes `e^{p t}` exactly (e.g. by a recursion).
pub fn invert_smooth(f: impl Fn(C) -> C, poles: &[C], times: &[f64]) -> Result<(Vec<C>, Vec<f64>)> {
    let residues = residues(&f, poles)?;
    let smooth = |s: C| {
        let mut v = f(s);
        for (&p, &r) in poles.iter().zip(&residues) {
            v -= r / (s - p);
        }
        v
    };
    let values = times
        .iter()
        .map(|&t| {
            if !(t > 0.0 && t.is_finite()) {
                return Err(Error::invalid("t", t, "times > 0"));
            }
            Ok(invert(smooth, t, NODES))
        })
        .collect::<Result<Vec<f64>>>()?;
    Ok((residues, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_transforms() {
        for t in [0.01, 0.5, 1.0] {
            let n = nodes_for(&[C::new(-1.0, 0.0)], t).unwrap();
            let v = invert(|s| (s * (s + 1.0)).inv(), t, n);
            assert!((v - (1.0 - (-t).exp())).abs() < 1e-11, "t {t}: {v}");
            // Damped oscillation: 1/((s + 1)^2 + 100) -> e^{-t} sin(10 t) / 10.
            let poles = [C::new(-1.0, 10.0), C::new(-1.0, -10.0)];
            let n = nodes_for(&poles, t).unwrap().max(80);
            let v = invert(|s| ((s + 1.0) * (s + 1.0) + 100.0).inv(), t, n);
            assert!(
                (v - (-t).exp() * (10.0 * t).sin() / 10.0).abs() < 1e-10,
                "t {t}: {v}"
            );
        }
    }

    #[test]
    fn pole_removal_handles_lightly_damped_poles_at_long_times() {
        let poles = [C::new(-1.0, 10.0), C::new(-1.0, -10.0)];
        let ts = [0.01, 0.5, 1.0, 5.0, 20.0];
        let v = invert_with_poles(|s| ((s + 1.0) * (s + 1.0) + 100.0).inv(), &poles, &ts).unwrap();
        for (t, v) in ts.iter().zip(v) {
            assert!(
                (v - (-t).exp() * (10.0 * t).sin() / 10.0).abs() < 1e-12,
                "t {t}: {v}"
            );
        }
        // With a branch cut too: 1/(s (s^0.5 + 1)) -> 1 - e^t erfc(sqrt t) (closed form).
        let v = invert_with_poles(|s| (s * (s.sqrt() + 1.0)).inv(), &[], &[0.1, 1.0, 4.0]).unwrap();
        for (t, v) in [0.1f64, 1.0, 4.0].iter().zip(v) {
            let exact = 1.0 - t.exp() * libm::erfc(t.sqrt());
            assert!((v - exact).abs() < 1e-11, "t {t}: {v} vs {exact}");
        }
        assert!(invert_with_poles(|s| s.inv(), &[], &[0.0]).is_err());
    }

    #[test]
    fn the_scaled_contour_gives_the_closed_forms() {
        // 1/(s ((s + 1)^2 + 100)) with its poles removed, and 1/(s (s^0.5 + 1)) with the cut,
        // both evaluated node by node from sigma_k and n/t as a power-sum transform would.
        let poles = [C::new(-1.0, 10.0), C::new(-1.0, -10.0)];
        let oscillator = |s: C| (s * ((s + 1.0) * (s + 1.0) + 100.0)).inv();
        let nodes = Contour::new(NODES).nodes().to_vec();
        let ts = [0.01, 0.5, 1.0, 5.0, 20.0];
        let at = |f: fn(C) -> C| {
            let nodes = nodes.clone();
            move |scale: f64, out: &mut [C]| {
                for (v, z) in out.iter_mut().zip(&nodes) {
                    *v = f(z * scale);
                }
            }
        };
        let (res, v) = invert_smooth_scaled(oscillator, at(oscillator), &poles, &ts).unwrap();
        for (t, v) in ts.iter().zip(v) {
            let modes: f64 = poles
                .iter()
                .zip(&res)
                .map(|(p, r)| (r * (p * t).exp()).re)
                .sum();
            // e^{-t} (-cos 10t - sin(10 t)/10) / 101 + 1/101.
            let exact = (1.0 - (-t).exp() * ((10.0 * t).cos() + (10.0 * t).sin() / 10.0)) / 101.0;
            assert!(
                (v + modes - exact).abs() < 1e-13,
                "t {t}: {} vs {exact}",
                v + modes
            );
        }
        let cut = |s: C| (s * (s.sqrt() + 1.0)).inv();
        let (_, v) = invert_smooth_scaled(cut, at(cut), &[], &[0.1, 1.0, 4.0]).unwrap();
        for (t, v) in [0.1f64, 1.0, 4.0].iter().zip(v) {
            let exact = 1.0 - t.exp() * libm::erfc(t.sqrt());
            assert!((v - exact).abs() < 1e-11, "t {t}: {v} vs {exact}");
        }
        assert!(invert_smooth_scaled(cut, at(cut), &[], &[-1.0]).is_err());
    }

    #[test]
    fn unreachable_poles_are_an_error() {
        // Undamped, far out: no parabola of <= 100 nodes encloses it at t = 10.
        assert!(nodes_for(&[C::new(-0.1, 1e4)], 10.0).is_err());
    }
}
