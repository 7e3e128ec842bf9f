//! Time domain: the sampled ADRC loops with an exactly simulated plant, and a continuous reference.
//!
//! **Plant.** Under a zero-order-hold input, `1/(s^mu + a0)` is exactly a convolution with the
//! increments `h_m = S(mT) - S((m-1)T)` of its step response `S(t) = t^mu E_{mu,mu+1}(-a0 t^mu)`
//! (Mittag-Leffler, Garrappa's algorithm via the `mittagleffler` crate): no discretisation error
//! at the sampling instants. The disturbance `w` enters as in eq. 2, `y^(mu) + a0 y = b0 u + w`,
//! and is held over each sample too.
//!
//! **Controller** at `fs`: the observer states are updated once per sample (explicit Euler for
//! integer-order derivatives; the chosen approximation of `s^mu` for fractional ones, see
//! [`FracMethod`]). The IFESO's `q_hat = z1' - z1^(mu)` closes an algebraic loop with `u`;
//! substituting the law `b u = u0 - z2 - q_hat` into eq. 5 gives the well-posed form that is
//! discretised here: `z1' = u0 + beta1 (y - z1)`, `z2' = beta2 (y - z1)`,
//! `q_hat = z1' - D^mu z1`, `u = (u0 - z2 - q_hat)/b`.
//!
//! **Cost.** Every full-memory operator (the plant, and Grünwald–Letnikov) runs through
//! [`crate::math::convolution::run_online`]: `O(N log^2 N)` time, `O(N)` memory for `N` samples.

use crate::analysis::frequency::{transfer_function, CompiledTf, Object};
use crate::analysis::stability;
use crate::error::{Error, Result};
use crate::math::convolution::run_online;
use crate::math::fractional::{gl_weights, FracFilter, FracMethod};
use crate::math::grid::{bisect, log_space, Bracket, Midpoint};
use crate::math::laplace::invert_with_poles;
use crate::math::order::Order;
use crate::model::Controller;
use crate::model::Params;
use mittagleffler::MittagLeffler;
use num_complex::Complex64 as C;
use serde::Serialize;

/// Most samples one simulation may take (memory ~ 15 doubles per sample).
pub const MAX_SAMPLES: usize = 20_000_000;

/// The external disturbance `w(t)` (held over each sample).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Disturbance {
    /// No disturbance.
    None,
    /// `amplitude` from `t0` on.
    Step {
        /// Start time (s).
        t0: f64,
        /// Amplitude.
        amplitude: f64,
    },
    /// `amplitude sin(omega t)`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Frequency (rad/s).
        omega: f64,
    },
    /// One value per sample (held; the last value continues).
    Series(Vec<f64>),
}

impl Disturbance {
    /// Parse `none`, `step:T0:AMP`, `sine:AMP:OMEGA` or `file:PATH` (one number per line, or
    /// `t,w` per line with the `w` column taken).
    pub fn parse(text: &str) -> Result<Disturbance> {
        let bad = |why: &str| Error::Parse {
            name: "disturbance",
            input: text.to_string(),
            reason: format!("{why}; expected none, step:T0:AMP, sine:AMP:OMEGA or file:PATH"),
        };
        let num = |t: &str| {
            t.trim()
                .parse::<f64>()
                .map_err(|_| bad(&format!("{t:?} is not a number")))
        };
        let parts: Vec<&str> = text.splitn(2, ':').collect();
        let d = match parts.as_slice() {
            ["none"] => Disturbance::None,
            ["step", rest] => {
                let f: Vec<&str> = rest.split(':').collect();
                if f.len() != 2 {
                    return Err(bad("step takes T0:AMP"));
                }
                Disturbance::Step {
                    t0: num(f[0])?,
                    amplitude: num(f[1])?,
                }
            }
            ["sine", rest] => {
                let f: Vec<&str> = rest.split(':').collect();
                if f.len() != 2 {
                    return Err(bad("sine takes AMP:OMEGA"));
                }
                Disturbance::Sine {
                    amplitude: num(f[0])?,
                    omega: num(f[1])?,
                }
            }
            ["file", path] => {
                let body = std::fs::read_to_string(path).map_err(|e| Error::Io {
                    path: path.to_string(),
                    reason: e.to_string(),
                })?;
                let mut v = Vec::new();
                for (i, line) in body.lines().enumerate() {
                    let line = line.trim();
                    if line.is_empty()
                        || line.starts_with('#')
                        || (i == 0 && line.chars().any(|c| c.is_ascii_alphabetic()))
                    {
                        continue;
                    }
                    let last = line.rsplit(',').next().unwrap_or(line);
                    v.push(last.trim().parse::<f64>().map_err(|_| Error::Parse {
                        name: "disturbance",
                        input: format!("{path}:{}", i + 1),
                        reason: format!("{last:?} is not a number"),
                    })?);
                }
                if v.is_empty() {
                    return Err(bad("the file holds no values"));
                }
                Disturbance::Series(v)
            }
            _ => return Err(bad("unknown kind")),
        };
        d.validate()?;
        Ok(d)
    }

    fn validate(&self) -> Result<()> {
        let ok = match self {
            Disturbance::None => true,
            Disturbance::Step { t0, amplitude } => t0.is_finite() && amplitude.is_finite(),
            Disturbance::Sine { amplitude, omega } => amplitude.is_finite() && omega.is_finite(),
            Disturbance::Series(v) => v.iter().all(|x| x.is_finite()),
        };
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(
                "disturbance",
                "non-finite value",
                "finite numbers",
            ))
        }
    }

    fn at(&self, n: usize, t: f64) -> f64 {
        match self {
            Disturbance::None => 0.0,
            Disturbance::Step { t0, amplitude } => {
                if t >= *t0 {
                    *amplitude
                } else {
                    0.0
                }
            }
            Disturbance::Sine { amplitude, omega } => amplitude * (omega * t).sin(),
            Disturbance::Series(v) => v[n.min(v.len() - 1)],
        }
    }
}

/// A simulation set-up.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimConfig {
    /// Controller.
    pub controller: Controller,
    /// Plant order (the plant is simulated with it exactly; the controller approximates it).
    pub mu: f64,
    /// Loop parameters.
    pub params: Params,
    /// Sampling rate (Hz).
    pub fs: f64,
    /// Horizon (s).
    pub t_end: f64,
    /// Approximation of `s^mu` in the controller.
    pub method: FracMethod,
    /// Reference step amplitude `v`.
    pub reference: f64,
    /// External disturbance.
    pub disturbance: Disturbance,
}

impl SimConfig {
    /// Section V of the paper: 8 kHz, 0.1 s, Grünwald–Letnikov, unit step, no disturbance.
    pub fn paper(controller: Controller) -> SimConfig {
        SimConfig {
            controller,
            mu: crate::model::PAPER.mu_value,
            params: Params::paper(),
            fs: 8000.0,
            t_end: 0.1,
            method: FracMethod::Gl,
            reference: 1.0,
            disturbance: Disturbance::None,
        }
    }

    /// The sample instants `t_n = n / fs`, `n = 0 ..= floor(t_end fs)`, after
    /// [`Self::validate`].
    pub fn time_grid(&self) -> Result<Vec<f64>> {
        let n = self.validate()?;
        Ok((0..n).map(|k| k as f64 / self.fs).collect())
    }

    /// Check every field; returns the number of samples `floor(t_end fs) + 1`.
    pub fn validate(&self) -> Result<usize> {
        if !(self.fs.is_finite() && self.fs > 0.0) {
            return Err(Error::invalid("fs", self.fs, "a sampling rate > 0 (Hz)"));
        }
        if !(self.t_end.is_finite() && self.t_end > 0.0) {
            return Err(Error::invalid("t_end", self.t_end, "a horizon > 0 (s)"));
        }
        let n = (self.t_end * self.fs).floor() + 1.0;
        if n > MAX_SAMPLES as f64 {
            return Err(Error::invalid(
                "t_end",
                format!("{} s at {} Hz = {n} samples", self.t_end, self.fs),
                "at most 20000000 samples (shorten t_end or lower fs)",
            ));
        }
        if !(self.mu > 0.0 && self.mu < 1.0 + 1e-12) {
            return Err(Error::invalid(
                "mu",
                self.mu,
                "0 < mu <= 1 for the time-domain plant",
            ));
        }
        if !self.reference.is_finite() {
            return Err(Error::invalid(
                "reference",
                self.reference,
                "a finite step amplitude",
            ));
        }
        self.params.validate()?;
        self.method.validate()?;
        self.disturbance.validate()?;
        Ok(n as usize)
    }
}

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

/// A simulated run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimResult {
    /// The set-up.
    pub config: SimConfig,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Plant output at the sampling instants (exact for the held input).
    pub y: Vec<f64>,
    /// Control held over each sample.
    pub u: Vec<f64>,
    /// Observer state `z1`.
    pub z1: Vec<f64>,
    /// Observer state `z2` (the estimated total disturbance).
    pub z2: Vec<f64>,
    /// IFESO's `q_hat` (IFADRC only).
    pub q_hat: Option<Vec<f64>>,
    /// True total disturbance: `-a0 y + (b0 - b) u + w` (FADRC, IFADRC) or `y' - b u` (IADRC,
    /// with `y'` by backward difference).
    pub f_true: Vec<f64>,
    /// Step-response metrics.
    pub metrics: Metrics,
    /// Remarks (e.g. an unstable plant's growing kernel).
    pub notes: Vec<String>,
}

/// The plant's unit-gain step response `S(t) = t^mu E_{mu,mu+1}(-a0 t^mu)` (`S(0) = 0`).
pub fn plant_step(mu: f64, a0: f64, t: f64) -> Result<f64> {
    if t <= 0.0 {
        return Ok(0.0);
    }
    let tm = t.powf(mu);
    let e = (-a0 * tm).mittag_leffler(mu, mu + 1.0).ok_or_else(|| {
        Error::Numerical(format!(
            "Mittag-Leffler E_(mu, mu+1) failed at z = {}",
            -a0 * tm
        ))
    })?;
    Ok(tm * e.re)
}

/// Run the sampled loop.
///
/// ```
/// use foadrc::analysis::simulate::{simulate, SimConfig};
/// use foadrc::Controller;
/// let mut cfg = SimConfig::paper(Controller::Ifadrc);
/// cfg.t_end = 0.05;
/// let r = simulate(&cfg).unwrap();
/// assert!(r.metrics.steady_state_error < 0.02);
/// ```
pub fn simulate(cfg: &SimConfig) -> Result<SimResult> {
    let n = cfg.validate()?;
    let dt = 1.0 / cfg.fs;
    let p = cfg.params;
    let mu = cfg.mu;
    let mut notes = Vec::new();
    // Plant kernel. A stable plant: increments of S(t) from the Mittag-Leffler function. An
    // unstable one (a0 < 0) has the real pole lambda = |a0|^(1/mu) on the principal sheet with
    // residue R = 1/(mu |a0|) in S(s) = 1/(s (s^mu + a0)): its mode R e^{lambda t} is run as an
    // exact recursion and only the bounded rest S - R e^{lambda t} (inverted from the pole-free
    // transform) goes through the convolution, so no digits are lost to a growing kernel.
    let unstable_mode = (p.a0 < 0.0).then(|| ((-p.a0).powf(1.0 / mu), 1.0 / (mu * -p.a0)));
    let mut h = vec![0.0; n];
    match unstable_mode {
        None => {
            let mut s_prev = 0.0;
            for (m, hm) in h.iter_mut().enumerate().skip(1) {
                let s = plant_step(mu, p.a0, m as f64 * dt)?;
                *hm = s - s_prev;
                s_prev = s;
            }
        }
        Some((lambda, residue)) => {
            let times: Vec<f64> = (1..n).map(|m| m as f64 * dt).collect();
            let plant = |s: C| (s * (crate::math::branch::principal_pow(s, mu) + p.a0)).inv();
            let (_, rest) =
                crate::math::laplace::invert_smooth(plant, &[C::new(lambda, 0.0)], &times)?;
            let mut prev = -residue; // S_rest(0) = S(0) - R = -R
            for (m, hm) in h.iter_mut().enumerate().skip(1) {
                *hm = rest[m - 1] - prev;
                prev = rest[m - 1];
            }
            if !(lambda * cfg.t_end).is_finite() || lambda * cfg.t_end > 700.0 {
                return Err(Error::invalid("t_end", cfg.t_end, "a horizon with |a0|^(1/mu) t_end <= 700 for an unstable plant (e^(lambda t) must stay finite)"));
            }
            notes.push(format!(
                "unstable plant: its mode e^({lambda:.4} t) is simulated by an exact recursion, the rest by convolution"
            ));
        }
    }
    let gl = gl_weights(mu, n);
    let uses_gl = cfg.method == FracMethod::Gl && cfg.controller != Controller::Iadrc;
    let mut kernels = vec![h];
    if uses_gl {
        kernels.push(gl.clone());
        if cfg.controller == Controller::Fadrc {
            kernels.push(gl.clone());
        }
    }
    // Filters: FADRC integrates (s^-mu) two states; IFADRC differentiates (s^mu) z1.
    let (mut f1, mut f2, mut dmu) = (None, None, None);
    match cfg.controller {
        Controller::Fadrc => {
            f1 = FracFilter::for_method(cfg.method, -mu, dt)?;
            f2 = FracFilter::for_method(cfg.method, -mu, dt)?;
        }
        Controller::Ifadrc => dmu = FracFilter::for_method(cfg.method, mu, dt)?,
        Controller::Iadrc => {}
    }
    let tmu = dt.powf(mu);
    let mut out_y = vec![0.0; n];
    let mut out_u = vec![0.0; n];
    let mut out_z1 = vec![0.0; n];
    let mut out_z2 = vec![0.0; n];
    let mut out_q = vec![0.0; n];
    let mut out_f = vec![0.0; n];
    let (mut z1, mut z2) = (0.0, 0.0);
    let (mut rhs1, mut rhs2) = (0.0, 0.0); // fractional right-hand sides of the previous step (FADRC)
    let mut y_prev = 0.0;
    let v = cfg.reference;
    // Exact recursion of the unstable mode: E_(n+1) = e^{lambda T} E_n + R (e^{lambda T} - 1) x_n.
    let (grow, gain) = unstable_mode
        .map(|(l, r)| ((l * dt).exp(), r * ((l * dt).exp() - 1.0)))
        .unwrap_or((0.0, 0.0));
    let mut mode = 0.0;
    let controller = cfg.controller;
    let mut bad: Option<usize> = None;
    run_online(n, &kernels, |k, past, x| {
        let t = k as f64 * dt;
        let y = past[0] + mode;
        let w = cfg.disturbance.at(k, t);
        let u;
        match controller {
            Controller::Iadrc => {
                let u0 = p.k * (v - z1);
                u = (u0 - z2) / p.b;
                out_z1[k] = z1;
                out_z2[k] = z2;
                let d1 = z2 + p.b * u + p.beta1 * (y - z1);
                let d2 = p.beta2 * (y - z1);
                z1 += dt * d1;
                z2 += dt * d2;
            }
            Controller::Fadrc => {
                if k > 0 {
                    if uses_gl {
                        // T^-mu sum_j g_j z_(k-j) = rhs_(k-1)  =>  z_k = T^mu rhs - sum_(j>=1) g_j z_(k-j)
                        z1 = tmu * rhs1 - past[1];
                        z2 = tmu * rhs2 - past[2];
                    } else {
                        z1 = f1.as_mut().map(|f| f.step(rhs1)).unwrap_or(0.0);
                        z2 = f2.as_mut().map(|f| f.step(rhs2)).unwrap_or(0.0);
                    }
                }
                let u0 = p.k * (v - z1);
                u = (u0 - z2) / p.b;
                out_z1[k] = z1;
                out_z2[k] = z2;
                rhs1 = z2 + p.b * u + p.beta1 * (y - z1);
                rhs2 = p.beta2 * (y - z1);
                if uses_gl {
                    x[1] = z1;
                    x[2] = z2;
                }
            }
            Controller::Ifadrc => {
                let dmu_z1 = if uses_gl {
                    (z1 + past[1]) / tmu
                } else {
                    dmu.as_mut().map(|f| f.step(z1)).unwrap_or(0.0)
                };
                let u0 = p.k * (v - z1);
                let z1dot = u0 + p.beta1 * (y - z1);
                let q_hat = z1dot - dmu_z1;
                u = (u0 - z2 - q_hat) / p.b;
                out_z1[k] = z1;
                out_z2[k] = z2;
                out_q[k] = q_hat;
                if uses_gl {
                    x[1] = z1;
                }
                let d2 = p.beta2 * (y - z1);
                z1 += dt * z1dot;
                z2 += dt * d2;
            }
        }
        if !(u.is_finite() && y.is_finite()) && bad.is_none() {
            bad = Some(k);
        }
        out_y[k] = y;
        out_u[k] = u;
        out_f[k] = match controller {
            Controller::Iadrc => {
                let ydot = if k > 0 { (y - y_prev) / dt } else { 0.0 };
                ydot - p.b * u
            }
            _ => -p.a0 * y + (p.b0 - p.b) * u + w,
        };
        y_prev = y;
        x[0] = if u.is_finite() { p.b0 * u + w } else { 0.0 };
        mode = grow * mode + gain * x[0];
    });
    if let Some(k) = bad {
        notes.push(format!(
            "the loop diverged: non-finite values from t = {:.6} s on",
            k as f64 * dt
        ));
    }
    let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    let m = metrics(&t, &out_y, v);
    Ok(SimResult {
        config: cfg.clone(),
        t,
        y: out_y,
        u: out_u,
        z1: out_z1,
        z2: out_z2,
        q_hat: (controller == Controller::Ifadrc).then_some(out_q),
        f_true: out_f,
        metrics: m,
        notes,
    })
}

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

/// Where the sampled loop stops working as `omega_o` grows (the continuous verdict does not see
/// the sampling): the result of [`sampled_omega_o_limit`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledLimit {
    /// Controller.
    pub controller: Controller,
    /// Sampling rate (Hz).
    pub fs: f64,
    /// Horizon of each run (s).
    pub t_end: f64,
    /// The scanned `omega_o` values and whether the sampled loop behaved (see [`sampled_behaves`]).
    pub scan: Vec<(f64, bool)>,
    /// Largest `omega_o` found behaving below the first failure (`None`: the first point failed).
    pub last_good: Option<f64>,
    /// Smallest failing `omega_o` found after bisection (`None`: no failure in the range).
    pub first_bad: Option<f64>,
    /// Continuous-loop verdict at `first_bad` (stable there: the failure is the sampling's).
    pub continuous_verdict_at_bad: Option<stability::Verdict>,
}

/// The sampled loop *behaves* unless it diverges: a non-finite sample, `|y| >= 10 |v|`, or an
/// error envelope `max |y - v|` over the last 10 % of the horizon above `1e-6 |v|` and more than
/// twice the envelope over 50-60 % (growth, not a slow but decaying oscillation). A
/// finite-horizon test: a loop growing by less than 2x over 40 % of the horizon passes.
pub fn sampled_behaves(cfg: &SimConfig) -> Result<bool> {
    let r = simulate(cfg)?;
    let n = r.y.len();
    let v = cfg.reference.abs();
    if r.y.iter().any(|y| !y.is_finite()) || r.metrics.peak_abs >= 10.0 * v {
        return Ok(false);
    }
    let envelope = |a: usize, b: usize| {
        r.y[n * a / 10..n * b / 10]
            .iter()
            .fold(0.0f64, |m, y| m.max((y - cfg.reference).abs()))
    };
    let late = envelope(9, 10);
    Ok(!(late > 1e-6 * v && late > 2.0 * envelope(5, 6)))
}

/// Scan `omega_o` over `points` log-spaced values in `[lo, hi]` (other parameters from `base`,
/// `beta1 = 2 omega_o`, `beta2 = omega_o^2`), find the first value where the sampled loop stops
/// behaving, and bisect (in log space, `bisections` times) between it and the last good one.
pub fn sampled_omega_o_limit(
    base: &SimConfig,
    (lo, hi): (f64, f64),
    points: usize,
    bisections: usize,
) -> Result<SampledLimit> {
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
        return Err(Error::invalid(
            "omega_o range",
            format!("{lo}:{hi}"),
            "0 < lo < hi",
        ));
    }
    if points < 2 {
        return Err(Error::invalid("points", points, "at least 2"));
    }
    let params_at = |omega_o: f64| {
        let p = base.params;
        Params::with_omega_o(p.a0, p.b0, p.b, p.k, omega_o)
    };
    let at = |omega_o: f64| -> Result<bool> {
        let mut cfg = base.clone();
        cfg.params = params_at(omega_o);
        sampled_behaves(&cfg)
    };
    let mut scan = Vec::with_capacity(points);
    let mut last_good = None;
    let mut first_bad = None;
    for omega_o in log_space(lo, hi, points) {
        let ok = at(omega_o)?;
        scan.push((omega_o, ok));
        if !ok {
            first_bad = Some(omega_o);
            break;
        }
        last_good = Some(omega_o);
    }
    if let (Some(good), Some(bad)) = (last_good, first_bad) {
        let start = Bracket {
            lo: good,
            hi: bad,
            at_lo: true,
            at_hi: false,
        };
        let b = bisect(
            start,
            Midpoint::Geometric,
            bisections,
            |_, _| Ok(false),
            at,
            |a, b| a == b,
        )?;
        last_good = Some(b.lo);
        first_bad = Some(b.hi);
    }
    let continuous_verdict_at_bad = match first_bad {
        Some(w) => Some(
            stability::analyze(
                base.controller,
                Order::from_f64(base.mu, 100)?,
                &params_at(w),
            )?
            .verdict,
        ),
        None => None,
    };
    Ok(SampledLimit {
        controller: base.controller,
        fs: base.fs,
        t_end: base.t_end,
        scan,
        last_good,
        first_bad,
        continuous_verdict_at_bad,
    })
}
