//! The discrete controller in the z-domain: the update equations of
//! [`crate::analysis::simulate`] (and of the exported code, `crate::output::export`) as a
//! linear system in `Z1, Z2, U, Y` at `x = z^-1` (the reference `v` does not change stability).
//!
//! With `T` the step, `Gamma(x) = sum_(i <= L) g_i x^i` the Grünwald–Letnikov polynomial (full
//! memory: `(1 - x)^mu`) and `h = T^mu`, or `H(x)` the filter approximating `s^alpha`:
//!
//! ```text
//! IADRC   [(1-x) + T x beta1, -T x,      -T x b,  -T x beta1]   z1' = z2 + b u + beta1 (y - z1)
//!         [T x beta2,          1-x,       0,      -T x beta2]   z2' = beta2 (y - z1)
//!         [K,                  1,         b,       0        ]   b u = K (v - z1) - z2
//! FADRC   [Gamma + h x beta1,  -h x,      -h x b, -h x beta1]   Gamma z1 = h x rhs1 (GL), z1 = H x rhs1
//!         [h x beta2,          Gamma,     0,      -h x beta2]   (filter: Gamma = 1, h = H(x))
//!         [K,                  1,         b,       0        ]
//! IFADRC  [(1-x) + T x (K + beta1), 0,    0,      -T x beta1]   z1' = u0 + beta1 (y - z1)
//!         [T x beta2,          1-x,       0,      -T x beta2]
//!         [-(beta1 + D),       1,         b,       beta1    ]   b u = u0 - z2 - q_hat, D = Gamma/h or H
//! ```
//!
//! The plant row `[0, 0, -P, 1]` closes the loop; the determinant is `P M43 + M44` with `M4j`
//! the minors of the three rows above, so the loop gain is `L = P M43 / M44` and the controller
//! from `y` to `-u` is `M43 / M44`. Every entry is a polynomial in `x` (or `(1-x)^mu`, analytic
//! for `|x| < 1`), except the filters, whose poles `z = -a1` are counted separately.

use crate::analysis::discrete::Coefficients;
use crate::analysis::simulate::SimConfig;
use crate::error::Result;
use crate::math::fractional::{FracFilter, FracMethod};
use crate::model::Controller;
use num_complex::Complex64 as C;

/// How the controller realises its fractional operator.
#[derive(Debug, Clone)]
enum Operator {
    /// IADRC: none.
    None,
    /// Grünwald–Letnikov with the full memory of the simulator: `Gamma = (1 - x)^mu`.
    GlFull {
        /// `mu`.
        mu: f64,
    },
    /// Grünwald–Letnikov with a memory of `L` samples: `Gamma = sum_(i <= L) g_i x^i`.
    GlTruncated {
        /// `g_0 .. g_L`.
        weights: Vec<f64>,
    },
    /// An IIR approximation of `s^alpha`: `gain prod (b0 + b1 x + b2 x^2)/(1 + a1 x + a2 x^2)`.
    Filter {
        /// Input gain.
        gain: f64,
        /// `[b0, b1, b2, a1, a2]` per section.
        sections: Vec<[f64; 5]>,
        /// Filters in the controller (FADRC 2, IFADRC 1).
        copies: usize,
        /// FADRC of order `mu > 1`: the filter's last section is the accumulator `1/(1 - x)`
        /// (see [`FracFilter::for_method`]), kept out of `sections` and written into the rows
        /// as IADRC's `(1 - x)` (its pole at `z = 1` is the observer's integrator, not a
        /// filter pole on the circle).
        accumulator: bool,
    },
}

/// The accumulator section `1/(1 - x)` of a split filter (exact in every precision).
const ACCUMULATOR: [f64; 5] = [1.0, 0.0, 0.0, -1.0, 0.0];

/// The operator of a filter `gain, sections` for `controller`: FADRC's accumulator split off.
fn filter_operator(
    controller: Controller,
    gain: f64,
    mut sections: Vec<[f64; 5]>,
    copies: usize,
) -> Operator {
    let accumulator = controller == Controller::Fadrc && sections.last() == Some(&ACCUMULATOR);
    if accumulator {
        sections.pop();
    }
    Operator::Filter {
        gain,
        sections,
        copies,
        accumulator,
    }
}

/// One controller as a discrete linear system (see the module documentation).
#[derive(Debug, Clone)]
pub struct DiscreteController {
    /// The controller.
    pub controller: Controller,
    k: f64,
    b: f64,
    beta1: f64,
    beta2: f64,
    dt: f64,
    tmu: f64,
    operator: Operator,
}

impl DiscreteController {
    /// The controller [`crate::analysis::simulate::simulate`] runs for `cfg`: double precision,
    /// Grünwald–Letnikov with the full memory.
    pub fn simulated(cfg: &SimConfig) -> Result<DiscreteController> {
        cfg.validate_controller()?;
        let dt = 1.0 / cfg.fs;
        let p = cfg.params;
        let operator = match (cfg.controller, cfg.method) {
            (Controller::Iadrc, _) => Operator::None,
            (_, FracMethod::Gl) => Operator::GlFull { mu: cfg.mu },
            (c, m) => {
                let alpha = if c == Controller::Fadrc {
                    -cfg.mu
                } else {
                    cfg.mu
                };
                let f = FracFilter::for_method(m, alpha, dt)?.expect("a filter method");
                let (gain, sections) = f.coefficients();
                let copies = if c == Controller::Fadrc { 2 } else { 1 };
                filter_operator(c, gain, sections, copies)
            }
        };
        Ok(DiscreteController {
            controller: cfg.controller,
            k: p.k,
            b: p.b,
            beta1: p.beta1,
            beta2: p.beta2,
            dt,
            tmu: dt.powf(cfg.mu),
            operator,
        })
    }

    /// The exported controller `c`: its coefficients in its precision (single precision
    /// rounds every coefficient, as the generated code holds them).
    pub fn exported(c: &Coefficients) -> DiscreteController {
        let q = |x: f64| c.precision.round(x);
        let operator = match (c.controller, c.memory, c.filters.first()) {
            (Controller::Iadrc, _, _) => Operator::None,
            (_, Some(_), _) => Operator::GlTruncated {
                weights: c.gl_weights.iter().map(|&g| q(g)).collect(),
            },
            (_, None, Some(f)) => filter_operator(
                c.controller,
                q(f.gain),
                f.sections.iter().map(|s| s.array().map(q)).collect(),
                c.filters.len(),
            ),
            (_, None, None) => Operator::None,
        };
        DiscreteController {
            controller: c.controller,
            k: q(c.k),
            b: q(c.b),
            beta1: q(c.beta1),
            beta2: q(c.beta2),
            dt: q(c.dt),
            tmu: q(c.tmu),
            operator,
        }
    }

    /// Poles of the controller's filters at or outside the unit circle (`|z| >= 1 - 1e-12`, the
    /// roots of `z^2 + a1 z + a2` of each section), counted once per filter: `(outside, on the
    /// circle)`.
    pub fn filter_poles_outside(&self) -> (usize, usize) {
        match &self.operator {
            Operator::Filter {
                sections, copies, ..
            } => {
                let (mut outside, mut on) = (0, 0);
                for s in sections {
                    for p in section_poles(s[3], s[4]) {
                        let m = p.norm();
                        if (m - 1.0).abs() <= 1e-12 {
                            on += 1;
                        } else if m > 1.0 {
                            outside += 1;
                        }
                    }
                }
                (outside * copies, on * copies)
            }
            _ => (0, 0),
        }
    }

    /// `Gamma(x)` or the filter's `H(x)` at `x = e^{-j theta}`.
    fn operator_at(&self, x: C) -> C {
        match &self.operator {
            Operator::None => C::new(0.0, 0.0),
            Operator::GlFull { mu } => (1.0 - x).powf(*mu),
            Operator::GlTruncated { weights } => horner4(weights, x),
            Operator::Filter { gain, sections, .. } => {
                sections.iter().fold(C::new(*gain, 0.0), |acc, s| {
                    acc * (s[0] + x * (s[1] + x * s[2])) / (1.0 + x * (s[3] + x * s[4]))
                })
            }
        }
    }

    /// The minors `(M44, M43)` at `z = e^{j theta}`: the closed loop's characteristic function
    /// is `M44 + P M43` for a plant `P(z)`.
    pub fn minors(&self, theta: f64) -> (C, C) {
        self.minors_at(C::from_polar(1.0, -theta))
    }

    /// [`Self::minors`] at any `x = z^-1`.
    fn minors_at(&self, x: C) -> (C, C) {
        let one = C::new(1.0, 0.0);
        let (k, b, beta1, beta2, dt) = (self.k, self.b, self.beta1, self.beta2, self.dt);
        let filter = matches!(self.operator, Operator::Filter { .. });
        let accumulator = matches!(
            self.operator,
            Operator::Filter {
                accumulator: true,
                ..
            }
        );
        let rows: [[C; 4]; 3] = match self.controller {
            Controller::Iadrc => {
                let t = x * dt;
                [
                    [(one - x) + t * beta1, -t, -t * b, -t * beta1],
                    [t * beta2, one - x, C::new(0.0, 0.0), -t * beta2],
                    [C::new(k, 0.0), one, C::new(b, 0.0), C::new(0.0, 0.0)],
                ]
            }
            Controller::Fadrc => {
                let op = self.operator_at(x);
                // With the accumulator split off, `z = H' x rhs/(1 - x)`: the rows times `1 - x`.
                let (gamma, h) = if accumulator {
                    (one - x, op)
                } else if filter {
                    (one, op)
                } else {
                    (op, C::new(self.tmu, 0.0))
                };
                let t = h * x;
                [
                    [gamma + t * beta1, -t, -t * b, -t * beta1],
                    [t * beta2, gamma, C::new(0.0, 0.0), -t * beta2],
                    [C::new(k, 0.0), one, C::new(b, 0.0), C::new(0.0, 0.0)],
                ]
            }
            Controller::Ifadrc => {
                let op = self.operator_at(x);
                let d = if filter { op } else { op / self.tmu };
                let t = x * dt;
                let zero = C::new(0.0, 0.0);
                [
                    [(one - x) + t * (k + beta1), zero, zero, -t * beta1],
                    [t * beta2, one - x, zero, -t * beta2],
                    [-(d + beta1), one, C::new(b, 0.0), C::new(beta1, 0.0)],
                ]
            }
        };
        let det3 = |c: [usize; 3]| {
            let m = |i: usize, j: usize| rows[i][c[j]];
            m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1))
                - m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0))
                + m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0))
        };
        (det3([0, 1, 2]), det3([0, 1, 3]))
    }
}

/// The poles `z` of a section with denominator `1 + a1 z^-1 + a2 z^-2`: the roots of
/// `z^2 + a1 z + a2` (one pole at `-a1` when `a2 = 0`).
fn section_poles(a1: f64, a2: f64) -> Vec<C> {
    if a2 == 0.0 {
        return vec![C::new(-a1, 0.0)];
    }
    let disc = C::new(a1 * a1 - 4.0 * a2, 0.0).sqrt();
    // The larger root without cancellation, the other from the product a2.
    let big = if a1 >= 0.0 {
        (-a1 - disc) / 2.0
    } else {
        (-a1 + disc) / 2.0
    };
    vec![big, a2 / big]
}

/// `sum_i c_i x^i` as four interleaved Horner chains in `x^4` (independent dependency chains:
/// the memory polynomial has ~800 terms and one chain is latency-bound).
fn horner4(c: &[f64], x: C) -> C {
    let x2 = x * x;
    let x4 = x2 * x2;
    let mut acc = [C::new(0.0, 0.0); 4];
    let blocks = c.len() / 4;
    for i in (0..blocks).rev() {
        for (r, a) in acc.iter_mut().enumerate() {
            *a = *a * x4 + c[4 * i + r];
        }
    }
    let head = acc[0] + x * acc[1] + x2 * (acc[2] + x * acc[3]);
    // The last `len % 4` coefficients: x^(4 blocks) sum_j c_(4 blocks + j) x^j.
    let tail = c[4 * blocks..]
        .iter()
        .rev()
        .fold(C::new(0.0, 0.0), |acc, g| acc * x + g);
    head + tail * x4.powu(blocks as u32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::discrete::{Precision, Target};

    /// `sum_n u_n r^-n e^{-j n theta}` of the exported controller's response to a unit impulse
    /// in `y` (v = 0), run by [`Target`] (the generated code's arithmetic).
    fn impulse_transform(c: &Coefficients, r: f64, theta: f64, n: usize) -> C {
        let mut t = Target::new(c);
        let z_inv = C::from_polar(1.0 / r, -theta);
        let mut power = C::new(1.0, 0.0);
        let mut acc = C::new(0.0, 0.0);
        for i in 0..n {
            let u = t.step(0.0, if i == 0 { 1.0 } else { 0.0 });
            acc += power * u;
            power *= z_inv;
        }
        acc
    }

    #[test]
    fn filter_poles_are_counted_where_they_are() {
        let mut cfg = SimConfig::paper(Controller::Fadrc);
        cfg.method = FracMethod::Cfe { order: 5 };
        let mut d = DiscreteController::simulated(&cfg).unwrap();
        assert_eq!(d.filter_poles_outside(), (0, 0));
        // One real pole moved to z = 1.5, one complex pair to |z| = 1 exactly: counted per filter
        // (FADRC has two).
        if let Operator::Filter { sections, .. } = &mut d.operator {
            sections[0][3] = -1.5;
            sections[0][4] = 0.0;
            sections[1][3] = -2.0 * 0.6;
            sections[1][4] = 1.0; // z^2 - 1.2 z + 1: |z| = 1
        }
        assert_eq!(d.filter_poles_outside(), (2, 4));
        assert_eq!(section_poles(-0.5, 0.0), vec![C::new(0.5, 0.0)]);
        let p = section_poles(0.3, 0.02); // (z + 0.1)(z + 0.2)
        assert!(
            (p[0] + 0.2).norm() < 1e-15 && (p[1] + 0.1).norm() < 1e-15,
            "{p:?}"
        );
    }

    #[test]
    fn interleaved_horner_is_horner() {
        let x = C::from_polar(0.999, 0.7);
        for n in [0usize, 1, 3, 4, 5, 8, 801] {
            let c: Vec<f64> = (0..n).map(|i| 1.0 / (i as f64 + 1.0)).collect();
            let plain = c.iter().rev().fold(C::new(0.0, 0.0), |acc, g| acc * x + g);
            assert!(
                (horner4(&c, x) - plain).norm() <= 1e-14 * (1.0 + plain.norm()),
                "{n}"
            );
        }
    }

    #[test]
    fn minors_are_the_recursions_transfer_function() {
        // Independent: the time-domain recursion (Target) against the z-domain algebra, at
        // |z| = 1.02 where the impulse response's transform converges: -U/Y = M43/M44 there.
        let methods = [
            FracMethod::Gl,
            FracMethod::Oustaloup {
                order: 3,
                lo: 1e-2,
                hi: 1e5,
            },
            FracMethod::Cfe { order: 4 },
        ];
        // Orders below and above 1 (FADRC's accumulator is written into the rows above 1).
        let cases = [Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc]
            .into_iter()
            .flat_map(|c| [(c, 0.8), (c, 1.31)]);
        for (controller, mu) in cases {
            for method in methods {
                let mut cfg = SimConfig::paper(controller);
                cfg.method = method;
                cfg.mu = mu;
                let coefs = Coefficients::new(&cfg, Some(300), Precision::F64).unwrap();
                let d = DiscreteController::exported(&coefs);
                for theta in [0.05, 0.7, 2.5] {
                    let r = 1.02;
                    let transform = impulse_transform(&coefs, r, theta, 4000);
                    let (m44, m43) = d.minors_at(C::from_polar(1.0 / r, -theta));
                    let algebra = -m43 / m44;
                    assert!(
                        (transform - algebra).norm() <= 1e-9 * algebra.norm(),
                        "{controller:?} mu {mu} {method:?} theta {theta}: {transform} vs {algebra}"
                    );
                }
            }
        }
    }
}
