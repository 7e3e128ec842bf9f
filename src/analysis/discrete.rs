//! The discrete controller as it runs on a target: every coefficient of the observer and
//! control law that [`crate::analysis::simulate`] runs ([`Coefficients`]), with a finite
//! Grünwald–Letnikov memory and a precision, the target's arithmetic in Rust ([`Target`], single
//! precision emulated exactly) and the step response with it in the loop ([`quantisation`]).
//! Code generation from these coefficients (C99, `no_std` Rust) is in `crate::output::export`.
//!
//! Grünwald–Letnikov keeps a finite memory of `L` samples (short-memory principle); the weights
//! `g_i` of `s^mu` have one sign for `i >= 2` and sum to 0, so the neglected tail is
//! `sum_(i > L) |g_i| = |sum_(i <= L) g_i|`, and the memory sum is off by at most that times
//! `max |z1|` (reported as `truncation_bound`).

use crate::analysis::simulate::SimConfig;
use crate::error::{Error, Result};
use crate::math::fractional::{gl_weights, limited_step, FracFilter, FracMethod};
use crate::model::{actuator::clamp, Actuator, Controller};
use serde::Serialize;

/// Arithmetic of the exported code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// `double` / `f64`.
    F64,
    /// `float` / `f32` (coefficients rounded to single precision).
    F32,
}

impl Precision {
    /// `x` rounded to this precision (to nearest; `f64` unchanged).
    pub fn round(self, x: f64) -> f64 {
        match self {
            Precision::F64 => x,
            Precision::F32 => x as f32 as f64,
        }
    }
}

/// A real second-order section `(b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)`, run in
/// transposed direct form II: `y = b0 v + s1`, `s1 = b1 v - a1 y + s2`, `s2 = b2 v - a2 y`.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Section {
    /// Numerator.
    pub b0: f64,
    /// See `b0`.
    pub b1: f64,
    /// See `b0`.
    pub b2: f64,
    /// Denominator (`a0 = 1`).
    pub a1: f64,
    /// See `a1`.
    pub a2: f64,
}

impl Section {
    /// `[b0, b1, b2, a1, a2]`.
    pub fn array(&self) -> [f64; 5] {
        [self.b0, self.b1, self.b2, self.a1, self.a2]
    }
}

/// An IIR approximation of `s^alpha`: `gain`, then the sections in cascade.
#[derive(Debug, Clone, Serialize)]
pub struct Filter {
    /// `alpha` (`mu` for IFADRC's derivative, `-mu` for FADRC's integrals).
    pub alpha: f64,
    /// Input gain.
    pub gain: f64,
    /// Second-order sections in cascade.
    pub sections: Vec<Section>,
}

/// Every coefficient of an exported controller.
#[derive(Debug, Clone, Serialize)]
pub struct Coefficients {
    /// The controller.
    pub controller: Controller,
    /// Order the observer assumes.
    pub mu: f64,
    /// Sampling rate (Hz) and step `dt = 1/fs`.
    pub fs: f64,
    /// See `fs`.
    pub dt: f64,
    /// The approximation of `s^mu`.
    pub method: FracMethod,
    /// Arithmetic.
    pub precision: Precision,
    /// Control law `u0 = K (v - z1)`, `u = (u0 - compensation) / b`.
    #[serde(rename = "K")]
    pub k: f64,
    /// See `K`.
    pub b: f64,
    /// Observer gains.
    pub beta1: f64,
    /// See `beta1`.
    pub beta2: f64,
    /// `dt^mu` (Grünwald–Letnikov).
    pub tmu: f64,
    /// Grünwald–Letnikov memory length `L` (samples), if GL.
    pub memory: Option<usize>,
    /// `g_0 .. g_L` (GL).
    pub gl_weights: Vec<f64>,
    /// `sum_(i > L) |g_i|`: the memory sum's error is at most this times `max |x|` (GL).
    pub truncation_bound: Option<f64>,
    /// The filters (Oustaloup, CFE): one for IFADRC's `s^mu`, two for FADRC's `s^-mu`.
    pub filters: Vec<Filter>,
    /// Size of the state in scalars of `precision` (besides one step counter).
    pub state_scalars: usize,
    /// The actuator's limits the code clamps to (none: not written).
    #[serde(skip_serializing_if = "Actuator::is_none")]
    pub actuator: Actuator,
    /// IFADRC's observer step factor while a limit is active
    /// ([`crate::math::fractional::limited_step`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limited_step: Option<f64>,
}

/// Default Grünwald–Letnikov memory (samples) when none is given: 0.1 s at 8 kHz.
pub const DEFAULT_MEMORY: usize = 800;

impl Coefficients {
    /// The controller of `cfg` (its controller, order, gains, `fs` and method) at `precision`,
    /// with a GL memory of `memory` samples (default [`DEFAULT_MEMORY`]).
    pub fn new(cfg: &SimConfig, memory: Option<usize>, precision: Precision) -> Result<Self> {
        cfg.validate_controller()?;
        let dt = 1.0 / cfg.fs;
        let mu = cfg.mu;
        let p = cfg.params;
        let gl = cfg.method == FracMethod::Gl && cfg.controller != Controller::Iadrc;
        let memory = gl.then(|| memory.unwrap_or(DEFAULT_MEMORY));
        if let Some(l) = memory {
            if !(1..=1_000_000).contains(&l) {
                return Err(Error::invalid(
                    "memory",
                    l,
                    "1 <= memory <= 1000000 samples",
                ));
            }
        }
        let weights = memory.map(|l| gl_weights(mu, l + 1)).unwrap_or_default();
        let truncation_bound = memory.map(|_| weights.iter().sum::<f64>().abs());
        let alpha = match cfg.controller {
            Controller::Fadrc => -mu,
            _ => mu,
        };
        let count = match cfg.controller {
            Controller::Iadrc => 0,
            Controller::Fadrc => 2,
            Controller::Ifadrc => 1,
        };
        let mut filters = Vec::new();
        let mut direct = 1.0 / dt.powf(mu);
        if !gl {
            if let Some(f) = FracFilter::for_method(cfg.method, alpha, dt)? {
                direct = f.direct_term();
                let (gain, sections) = f.coefficients();
                let sections = sections
                    .iter()
                    .map(|&[b0, b1, b2, a1, a2]| Section { b0, b1, b2, a1, a2 })
                    .collect::<Vec<_>>();
                for _ in 0..count {
                    filters.push(Filter {
                        alpha,
                        gain,
                        sections: sections.clone(),
                    });
                }
            }
        }
        let history = memory.map_or(0, |l| l * count);
        let slew = usize::from(cfg.actuator.rate_max.is_finite());
        let state_scalars =
            4 + slew + history + filters.iter().map(|f| 2 * f.sections.len()).sum::<usize>();
        Ok(Coefficients {
            controller: cfg.controller,
            mu,
            fs: cfg.fs,
            dt,
            method: cfg.method,
            precision,
            k: p.k,
            b: p.b,
            beta1: p.beta1,
            beta2: p.beta2,
            tmu: dt.powf(mu),
            memory,
            gl_weights: weights,
            truncation_bound,
            filters,
            state_scalars,
            actuator: cfg.actuator,
            limited_step: (cfg.controller == Controller::Ifadrc && !cfg.actuator.is_none())
                .then(|| limited_step(dt, direct)),
        })
    }

    /// The slew limit's largest step per sample `rate_max dt` (`None`: no slew limit).
    pub fn rate_step(&self) -> Option<f64> {
        let a = self.actuator;
        a.rate_max.is_finite().then(|| a.rate_step(self.dt))
    }

    /// Inputs with a GL history (FADRC 2: `z1`, `z2`; IFADRC 1: `z1`; none without GL).
    pub(crate) fn history_inputs(&self) -> usize {
        if self.memory.is_none() {
            return 0;
        }
        match self.controller {
            Controller::Fadrc => 2,
            _ => 1,
        }
    }
}

/// The method in words (for headers and summaries).
pub fn method_name(m: FracMethod) -> String {
    match m {
        FracMethod::Gl => "Grünwald-Letnikov".into(),
        FracMethod::Oustaloup { order, lo, hi } => {
            format!("Oustaloup N = {order} on [{lo}, {hi}] rad/s")
        }
        FracMethod::Cfe { order } => format!("CFE of the Tustin operator, order {order}"),
    }
}

/// The exported controller run in Rust, operation for operation as the generated code, in its
/// precision: single precision is emulated exactly (each `+ - * /` done in `f64` and rounded to
/// `f32`, which is the correctly rounded `f32` result since 53 >= 2 x 24 + 2). For closed-loop
/// runs of the target's arithmetic ([`crate::analysis::simulate::simulate_with_controller`]).
#[derive(Debug, Clone)]
pub struct Target {
    controller: Controller,
    precision: Precision,
    k: f64,
    b: f64,
    beta1: f64,
    beta2: f64,
    dt: f64,
    tmu: f64,
    g: Vec<f64>,
    gain: f64,
    sections: Vec<[f64; 5]>,
    z1: f64,
    z2: f64,
    rhs1: f64,
    rhs2: f64,
    steps: u64,
    history: Vec<Vec<f64>>,
    pos: usize,
    filter: Vec<Vec<[f64; 2]>>,
    /// `(u_min, u_max)` in the precision.
    magnitude: (f64, f64),
    /// `rate_max dt` in the precision, if slew-limited.
    rate_step: Option<f64>,
    /// The previously applied control (slew limit).
    u_prev: f64,
    /// IFADRC's step factor while limited, in the precision.
    limited_step: f64,
}

impl Target {
    /// The controller of `c`, at rest.
    pub fn new(c: &Coefficients) -> Target {
        let q = |x: f64| c.precision.round(x);
        let memory = c.memory.unwrap_or(0);
        let (gain, sections) = c.filters.first().map_or((0.0, vec![]), |f| {
            let s = f.sections.iter().map(|s| s.array().map(q)).collect();
            (q(f.gain), s)
        });
        Target {
            controller: c.controller,
            precision: c.precision,
            k: q(c.k),
            b: q(c.b),
            beta1: q(c.beta1),
            beta2: q(c.beta2),
            dt: q(c.dt),
            tmu: q(c.tmu),
            g: c.gl_weights.iter().map(|&g| q(g)).collect(),
            gain,
            z1: 0.0,
            z2: 0.0,
            rhs1: 0.0,
            rhs2: 0.0,
            steps: 0,
            history: vec![vec![0.0; memory]; c.history_inputs()],
            pos: 0,
            filter: vec![vec![[0.0; 2]; sections.len()]; c.filters.len()],
            sections,
            magnitude: (q(c.actuator.u_min), q(c.actuator.u_max)),
            rate_step: c.rate_step().map(q),
            u_prev: 0.0,
            limited_step: q(c.limited_step.unwrap_or(1.0)),
        }
    }

    /// The actuator as the generated code runs it: slew, then magnitude (the simulator's
    /// comparisons, in the precision).
    fn limit(&mut self, u: f64) -> f64 {
        let r = self.rounding();
        let mut a = u;
        if let Some(step) = self.rate_step {
            a = clamp(a, r(self.u_prev - step), r(self.u_prev + step));
        }
        a = clamp(a, self.magnitude.0, self.magnitude.1);
        self.u_prev = a;
        a
    }

    /// One sample: `v(t_n)`, `y(t_n)` in (rounded to the precision), `u` out.
    pub fn step(&mut self, v: f64, y: f64) -> f64 {
        let r = self.rounding();
        let (v, y) = (r(v), r(y));
        let (k, b, beta1, beta2, dt) = (self.k, self.b, self.beta1, self.beta2, self.dt);
        let gl = !self.history.is_empty();
        let u = match self.controller {
            Controller::Iadrc => {
                let (z1, z2) = (self.z1, self.z2);
                let u0 = r(k * r(v - z1));
                let u = self.limit(r(r(u0 - z2) / b));
                let d1 = r(r(z2 + r(b * u)) + r(beta1 * r(y - z1)));
                let d2 = r(beta2 * r(y - z1));
                self.z1 = r(z1 + r(dt * d1));
                self.z2 = r(z2 + r(dt * d2));
                u
            }
            Controller::Fadrc => {
                if self.steps > 0 {
                    if gl {
                        self.z1 = r(r(self.tmu * self.rhs1) - self.past(0));
                        self.z2 = r(r(self.tmu * self.rhs2) - self.past(1));
                    } else {
                        self.z1 = self.filter_step(0, self.rhs1);
                        self.z2 = self.filter_step(1, self.rhs2);
                    }
                }
                let (z1, z2) = (self.z1, self.z2);
                let u0 = r(k * r(v - z1));
                let u = self.limit(r(r(u0 - z2) / b));
                self.rhs1 = r(r(z2 + r(b * u)) + r(beta1 * r(y - z1)));
                self.rhs2 = r(beta2 * r(y - z1));
                if gl {
                    self.history[0][self.pos] = z1;
                    self.history[1][self.pos] = z2;
                    self.pos = (self.pos + 1) % self.history[0].len();
                }
                u
            }
            Controller::Ifadrc => {
                let (z1, z2) = (self.z1, self.z2);
                let dmu = if gl {
                    r(r(z1 + self.past(0)) / self.tmu)
                } else {
                    self.filter_step(0, z1)
                };
                let u0 = r(k * r(v - z1));
                let z1dot = r(u0 + r(beta1 * r(y - z1)));
                let q_hat = r(z1dot - dmu);
                let u_c = r(r(r(u0 - z2) - q_hat) / b);
                let u = self.limit(u_c);
                let z1dot = if u == u_c {
                    z1dot
                } else {
                    r(r(z1dot + r(b * r(u - u_c))) * self.limited_step)
                };
                if gl {
                    self.history[0][self.pos] = z1;
                    self.pos = (self.pos + 1) % self.history[0].len();
                }
                let d2 = r(beta2 * r(y - z1));
                self.z1 = r(z1 + r(dt * z1dot));
                self.z2 = r(z2 + r(dt * d2));
                u
            }
        };
        self.steps += 1;
        u
    }

    /// Rounding of one operation's result to the target's precision.
    fn rounding(&self) -> impl Fn(f64) -> f64 {
        let precision = self.precision;
        move |x| precision.round(x)
    }

    /// `sum_(i = 1 .. min(k, L)) g_i x_(k-i)` of input `j`, in the generated code's order.
    fn past(&self, j: usize) -> f64 {
        let r = self.rounding();
        let h = &self.history[j];
        let memory = h.len();
        let n = (self.steps as usize).min(memory);
        let mut acc = 0.0;
        for i in 1..=n {
            acc = r(acc + r(self.g[i] * h[(self.pos + memory - i) % memory]));
        }
        acc
    }

    fn filter_step(&mut self, f: usize, x: f64) -> f64 {
        let r = self.rounding();
        let mut v = r(x * self.gain);
        for (c, st) in self.sections.iter().zip(self.filter[f].iter_mut()) {
            let y = r(r(c[0] * v) + st[0]);
            st[0] = r(r(r(c[1] * v) - r(c[3] * y)) + st[1]);
            st[1] = r(r(c[2] * v) - r(c[4] * y));
            v = y;
        }
        v
    }
}

/// The step response with the exported controller in the loop at `precision` against
/// `simulate`'s (double precision, full memory) on the horizon of `cfg`.
#[derive(Debug, Clone, Serialize)]
pub struct QuantisationReport {
    /// Horizon (s).
    pub t_end: f64,
    /// Largest `|y_target - y_simulate|` over the horizon.
    pub max_abs_dy: f64,
    /// Largest `|u_target - u_simulate|` over the horizon.
    pub max_abs_du: f64,
    /// Largest `|y_simulate|` (for scale).
    pub max_abs_y: f64,
    /// Whether the loop with the target's controller diverged, and when (s).
    pub diverged_at: Option<f64>,
}

/// Re-run the step response of `cfg` with the controller of `c` (its precision and memory) in
/// the loop, and compare it with [`crate::analysis::simulate::simulate`].
pub fn quantisation(cfg: &SimConfig, c: &Coefficients) -> Result<QuantisationReport> {
    use crate::analysis::simulate::{simulate, simulate_with_controller};
    let reference = simulate(cfg)?;
    let mut target = Target::new(c);
    let v = cfg.reference;
    let run = simulate_with_controller(cfg, |_, y| target.step(v, y))?;
    let max_diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f64, f64::max)
    };
    Ok(QuantisationReport {
        t_end: cfg.t_end,
        max_abs_dy: max_diff(&run.y, &reference.y),
        max_abs_du: max_diff(&run.u, &reference.u),
        max_abs_y: reference.y.iter().fold(0.0f64, |m, y| m.max(y.abs())),
        diverged_at: run.diverged_at,
    })
}
