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

mod continuous;
mod disturbance;
mod horizon;
mod laws;
mod limits;
mod metrics;
mod plant;

pub use continuous::{
    continuous_response, continuous_response_on, continuous_step, ContinuousResult,
};
pub use disturbance::{Disturbance, Noise};
pub use horizon::{default_horizon, horizon_start, plant_time_scale, Horizon};
pub use limits::{run_behaves, sampled_behaves, sampled_omega_o_limit, SampledLimit};
pub use metrics::{metrics, rejection, undershoot_percent, Metrics, Rejection};
pub use plant::plant_step;

use crate::analysis::stability::{self, Verdict};
use crate::error::{Error, Result};
use crate::math::convolution::run_online;
use crate::math::fractional::{gl_weights, FracMethod};
use crate::math::memo::Memo;
use crate::math::order::{Order, DEFAULT_Q_MAX};
use crate::model::{Actuator, CharPoly, Controller, LimitActivity, ObserverInput, Params, Plant};
use laws::{DiscreteLaw, LawOutput};
use plant::{GeneralKernel, PlantKernel, PowerRatio};
use serde::Serialize;

/// A run has diverged once `|y| > DIVERGENCE_BOUND (|v| + max |w|)` (or, with neither a
/// reference nor a disturbance, `|y| > DIVERGENCE_BOUND`).
pub const DIVERGENCE_BOUND: f64 = 1e3;

/// Most samples one simulation may take (memory ~ 15 doubles per sample).
pub const MAX_SAMPLES: usize = 20_000_000;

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
    /// The true plant (the paper's `b0/(s^mu + a0)` unless set), with its input delay; `mu` is
    /// then the order the observer assumes.
    #[serde(skip_serializing_if = "Plant::is_paper")]
    pub plant: Plant,
    /// Magnitude and slew limits between the controller and the plant ([`Actuator::NONE`]:
    /// none, the linear loop).
    #[serde(skip_serializing_if = "Actuator::is_none")]
    pub actuator: Actuator,
    /// Which control the observer is fed (the applied one unless set: ADRC's anti-windup).
    #[serde(skip_serializing_if = "ObserverInput::is_applied")]
    pub observer_input: ObserverInput,
    /// A load disturbance at the plant input, added to the applied `u` (the plant receives
    /// `u + d`; the observer does not see `d`).
    #[serde(skip_serializing_if = "Disturbance::is_none")]
    pub load: Disturbance,
    /// White measurement noise at the sensor (the controller reads `y + n`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<Noise>,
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
            plant: Plant::paper(),
            actuator: Actuator::NONE,
            observer_input: ObserverInput::Applied,
            load: Disturbance::None,
            noise: None,
        }
    }

    /// The sample instants `t_n = n / fs`, `n = 0 ..= floor(t_end fs)`, after
    /// [`Self::validate`].
    pub fn time_grid(&self) -> Result<Vec<f64>> {
        let n = self.validate()?;
        Ok((0..n).map(|k| k as f64 / self.fs).collect())
    }

    /// Check what the discrete controller depends on: `fs`, `mu`, the parameters, the method
    /// (not the horizon, the reference or the disturbance).
    pub fn validate_controller(&self) -> Result<()> {
        if !(self.fs.is_finite() && self.fs > 0.0) {
            return Err(Error::invalid("fs", self.fs, "a sampling rate > 0 (Hz)"));
        }
        if !(self.mu > 0.0 && self.mu < 2.0) {
            return Err(Error::invalid(
                "mu",
                self.mu,
                "0 < mu < 2 for the time-domain loop",
            ));
        }
        self.params.validate()?;
        self.actuator.validate()?;
        self.method.validate()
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
        self.validate_controller()?;
        if !self.reference.is_finite() {
            return Err(Error::invalid(
                "reference",
                self.reference,
                "a finite step amplitude",
            ));
        }
        self.disturbance.validate()?;
        self.load.validate()?;
        if let Some(noise) = &self.noise {
            noise.validate()?;
        }
        Ok(n as usize)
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
    /// Control held over each sample (the applied one, after the actuator's limits).
    pub u: Vec<f64>,
    /// The computed control before the limits (only with an actuator limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u_computed: Option<Vec<f64>>,
    /// Where the actuator limited the run (only with an actuator limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitActivity>,
    /// Observer state `z1`.
    pub z1: Vec<f64>,
    /// Observer state `z2` (the estimated total disturbance).
    pub z2: Vec<f64>,
    /// IFESO's `q_hat` (IFADRC only).
    pub q_hat: Option<Vec<f64>>,
    /// True total disturbance: `-a0 y + (b0 - b) u + w` (FADRC, IFADRC on the paper's plant),
    /// `D^mu y - b u` by Grünwald–Letnikov on the samples (FADRC, IFADRC on a user plant), or
    /// `y' - b u` (IADRC, with `y'` by backward difference).
    pub f_true: Vec<f64>,
    /// Step-response metrics of the run as it is (see [`SimResult::metrics_withheld`]).
    pub metrics: Metrics,
    /// When the run diverged: the first time `|y|` exceeded [`DIVERGENCE_BOUND`] times the
    /// reference plus the largest disturbance, or a value stopped being finite.
    pub diverged_at: Option<f64>,
    /// The continuous loop's verdict at these parameters (`None` if it could not be analysed).
    pub continuous_verdict: Option<Verdict>,
    /// How the disturbance and the load were rejected (only with one of them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rejection: Option<Rejection>,
    /// With measurement noise: the RMS of the part of `u` the noise causes (`u` minus the same
    /// run without noise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_u_rms: Option<f64>,
    /// Remarks (e.g. an unstable plant's growing kernel).
    pub notes: Vec<String>,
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
    let mut r = run(cfg, None)?;
    if cfg.noise.is_some_and(|n| n.sd > 0.0) {
        let clean = run(
            &SimConfig {
                noise: None,
                ..cfg.clone()
            },
            None,
        )?;
        let sum: f64 =
            r.u.iter()
                .zip(&clean.u)
                .map(|(a, b)| (a - b) * (a - b))
                .sum();
        r.noise_u_rms = Some((sum / r.u.len() as f64).sqrt());
    }
    Ok(r)
}

/// [`simulate`] with the controller replaced by `step`: `u_k = step(k, y_k)` (e.g. an exported
/// controller in single precision), the plant, disturbance and metrics as in [`simulate`]. The
/// observer traces `z1`, `z2` of the result are NaN (the controller's state is its own).
pub fn simulate_with_controller(
    cfg: &SimConfig,
    mut step: impl FnMut(usize, f64) -> f64,
) -> Result<SimResult> {
    run(cfg, Some(&mut step))
}

type External<'a> = &'a mut dyn FnMut(usize, f64) -> f64;

fn run(cfg: &SimConfig, mut external: Option<External<'_>>) -> Result<SimResult> {
    let n = cfg.validate()?;
    let dt = 1.0 / cfg.fs;
    let (p, v, controller) = (cfg.params, cfg.reference, cfg.controller);
    let mut notes = Vec::new();
    let mut plant = SampledPlant::new(cfg, n, &mut notes)?;
    let mut kernels = vec![plant.kernel().to_vec()];
    let gl_inputs = if external.is_some() {
        0
    } else {
        DiscreteLaw::gl_inputs(cfg)
    };
    if gl_inputs > 0 {
        let gl = gl_weights(cfg.mu, n);
        kernels.extend(std::iter::repeat_n(gl, gl_inputs));
    }
    let mut law = DiscreteLaw::new(cfg)?;
    let mut out = Trace::new(n);
    let limited = !cfg.actuator.is_none();
    let mut computed = if limited { vec![0.0; n] } else { vec![] };
    let rate_step = cfg.actuator.rate_step(dt);
    let mut u_applied_prev = 0.0;
    let noise = match cfg.noise {
        Some(noise) if noise.sd > 0.0 => noise.samples(n),
        _ => vec![],
    };
    let mut y_prev = 0.0;
    let mut mode = 0.0;
    let mut bad: Option<usize> = None;
    let scale = match v.abs() + cfg.disturbance.max_abs() + cfg.load.max_abs() {
        0.0 => 1.0,
        s => s,
    };
    let mut diverged: Option<usize> = None;
    run_online(n, &kernels, |k, past, x| {
        let t = k as f64 * dt;
        let y = plant.output(k, past[0], mode);
        let y_read = match noise.get(k) {
            Some(n) => y + n,
            None => y,
        };
        let w = cfg.disturbance.at(k, t);
        let d = cfg.load.at(k, t);
        let mut actuator = |u: f64| {
            let a = cfg.actuator.apply(u, u_applied_prev, rate_step);
            if limited {
                computed[k] = u;
            }
            u_applied_prev = a;
            a
        };
        let LawOutput { u, z1, z2, q_hat } = match external.as_mut() {
            Some(step) => LawOutput {
                u: actuator(step(k, y_read)),
                z1: f64::NAN,
                z2: f64::NAN,
                q_hat: f64::NAN,
            },
            None => law.step(k, y_read, past, x, &mut actuator),
        };
        if !(u.is_finite() && y.is_finite()) && bad.is_none() {
            bad = Some(k);
        }
        if diverged.is_none() && !(y.abs() <= DIVERGENCE_BOUND * scale && u.is_finite()) {
            diverged = Some(k);
        }
        out.y[k] = y;
        out.u[k] = u;
        out.z1[k] = z1;
        out.z2[k] = z2;
        out.q_hat[k] = q_hat;
        out.f_true[k] = match controller {
            Controller::Iadrc => {
                let ydot = if k > 0 { (y - y_prev) / dt } else { 0.0 };
                ydot - p.b * u
            }
            _ if plant.is_general() => -p.b * u, // D^mu y is added after the run
            _ => -p.a0 * y + (p.b0 - p.b) * u + w + p.b0 * d,
        };
        y_prev = y;
        x[0] = plant.input(if d == 0.0 { u } else { u + d }, w, &p);
        mode = plant.advance(mode, x[0]);
    });
    if plant.is_general() && controller != Controller::Iadrc {
        let d_mu = gl_derivative(&out.y, cfg.mu, dt);
        for (f, d) in out.f_true.iter_mut().zip(d_mu) {
            *f += d;
        }
    }
    run_notes(&mut notes, diverged, bad, dt);
    let continuous_verdict = continuous_verdict(cfg);
    let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    let m = metrics(&t, &out.y, v);
    let limits = limited.then(|| LimitActivity::of(&cfg.actuator, &computed, &out.u, dt));
    let onset = cfg.disturbance.onset(n, dt).min(cfg.load.onset(n, dt));
    let rejection = rejection(&t, &out.y, v, onset);
    if let Some(a) = &limits {
        if let Some(t0) = a.first_time {
            notes.push(format!(
                "actuator limit active from t = {} on, in {:.1} % of the samples ({:.1} % at u_min/u_max, {:.1} % slew-limited)",
                crate::format::duration(t0),
                100.0 * a.fraction,
                100.0 * a.magnitude_fraction,
                100.0 * a.rate_fraction
            ));
        }
    }
    Ok(SimResult {
        config: cfg.clone(),
        t,
        y: out.y,
        u: out.u,
        u_computed: limited.then_some(computed),
        limits,
        z1: out.z1,
        z2: out.z2,
        q_hat: (controller == Controller::Ifadrc).then_some(out.q_hat),
        f_true: out.f_true,
        metrics: m,
        diverged_at: diverged.map(|k| k as f64 * dt),
        continuous_verdict,
        rejection,
        noise_u_rms: None,
        notes,
    })
}

/// The continuous loop's verdict at the run's parameters (`None` if it cannot be analysed), by
/// the certified fast path (microseconds, also at large q): no roots report needed here.
fn continuous_verdict(cfg: &SimConfig) -> Option<Verdict> {
    let (controller, p) = (cfg.controller, cfg.params);
    if cfg.plant.is_paper() {
        Order::from_f64(cfg.mu, DEFAULT_Q_MAX)
            .and_then(|o| stability::VerdictSolver::new(controller, o).verdict(&p))
            .ok()
            .map(|v| v.verdict)
    } else {
        Order::from_f64(cfg.mu, DEFAULT_Q_MAX)
            .and_then(|o| CharPoly::with_plant(controller, o, &cfg.plant, DEFAULT_Q_MAX))
            .and_then(|cp| {
                stability::VerdictSolver::with_method(cp, crate::math::roots::Method::Sparse)
                    .verdict(&p)
            })
            .ok()
            .map(|v| v.verdict)
    }
}

/// The notes of a run that diverged or stopped being finite.
fn run_notes(notes: &mut Vec<String>, diverged: Option<usize>, bad: Option<usize>, dt: f64) {
    if let Some(k) = diverged {
        notes.push(format!(
            "the loop diverged: |y| exceeded {DIVERGENCE_BOUND:e} (|v| + max |w|) at t = {:.6} s",
            k as f64 * dt
        ));
    }
    if let Some(k) = bad {
        notes.push(format!(
            "non-finite values from t = {:.6} s on",
            k as f64 * dt
        ));
    }
}

impl SimResult {
    /// Why the step-response metrics do not describe a step response, if they do not: the
    /// run diverged, or the continuous loop is unstable (a finite horizon can hide growth).
    pub fn metrics_withheld(&self) -> Option<String> {
        if let Some(t) = self.diverged_at {
            return Some(format!("the sampled loop diverged at t = {t:.6} s"));
        }
        match self.continuous_verdict {
            Some(Verdict::Unstable) => Some("the continuous loop is unstable".into()),
            _ => None,
        }
    }
}

/// The plant as the sampled loop sees it: the paper's (Mittag-Leffler kernel, unchanged) or a
/// general one ([`GeneralKernel`], with the disturbance's response computed ahead: it does not
/// depend on the loop).
enum SampledPlant {
    Paper(PlantKernel),
    General {
        kernel: GeneralKernel,
        /// The response to the disturbance alone, `L^-1[W(s)/D(s)]` at the samples.
        disturbance_response: Vec<f64>,
    },
}

impl SampledPlant {
    fn new(cfg: &SimConfig, n: usize, notes: &mut Vec<String>) -> Result<SampledPlant> {
        let dt = 1.0 / cfg.fs;
        let p = cfg.params;
        if cfg.plant.is_paper() {
            let key = [cfg.mu, p.a0, dt, cfg.t_end].map(f64::to_bits);
            let plant = PAPER_KERNELS
                .get_or_build((key, n), n, || {
                    PlantKernel::new(cfg.mu, p.a0, dt, n, cfg.t_end)
                })?
                .as_ref()
                .clone();
            if let Some((lambda, _)) = plant.unstable {
                notes.push(format!(
                    "unstable plant: its mode e^({lambda:.4} t) is simulated by an exact recursion, the rest by convolution"
                ));
            }
            return Ok(SampledPlant::Paper(plant));
        }
        let key = (
            format!("{:?}", cfg.plant),
            [cfg.mu, p.a0, p.b0, dt].map(f64::to_bits),
            n,
        );
        let (kernel, poles) = GENERAL_KERNELS
            .get_or_build(key, n, || general_kernel(&cfg.plant, cfg.mu, &p, dt, n))?
            .as_ref()
            .clone();
        let plant = cfg.plant.clone().with_delay(0.0)?;
        let (mu, a0, b0) = (cfg.mu, p.a0, p.b0);
        let growing = kernel.growing_modes();
        if !growing.is_empty() {
            notes.push(format!(
                "plant modes with Re s >= 0 ({}) are simulated by exact recursions, the rest by convolution",
                growing.iter().map(|p| format!("{:.4}{:+.4}i", p.re * cfg.fs, p.im * cfg.fs)).collect::<Vec<_>>().join(", ")
            ));
        }
        let mut disturbance_response = vec![0.0; n];
        if cfg.disturbance != Disturbance::None {
            let [_, den] = plant.power_terms(mu, a0, b0);
            let one_over_d = PowerRatio::new([vec![(1.0, 0.0)], den]);
            let mut wk = GeneralKernel::new(&one_over_d, &poles, 0.0, dt, n)?;
            let h = std::mem::take(&mut wk.h);
            run_online(n, &[h], |k, past, x| {
                disturbance_response[k] = past[0] + wk.mode_output(k);
                x[0] = cfg.disturbance.at(k, k as f64 * dt);
                wk.push(x[0]);
            });
        }
        Ok(SampledPlant::General {
            kernel,
            disturbance_response,
        })
    }

    fn kernel(&self) -> &[f64] {
        match self {
            SampledPlant::Paper(k) => &k.h,
            SampledPlant::General { kernel, .. } => &kernel.h,
        }
    }

    fn is_general(&self) -> bool {
        matches!(self, SampledPlant::General { .. })
    }

    /// `y_k` from the convolution sum `past` (and the paper plant's mode state).
    fn output(&mut self, k: usize, past: f64, mode: f64) -> f64 {
        match self {
            SampledPlant::Paper(_) => past + mode,
            SampledPlant::General {
                kernel,
                disturbance_response,
            } => past + kernel.mode_output(k) + disturbance_response[k],
        }
    }

    /// The convolution input of the held `u` and disturbance `w` (0 once `u` is not finite).
    fn input(&self, u: f64, w: f64, p: &Params) -> f64 {
        match self {
            SampledPlant::Paper(_) if u.is_finite() => p.b0 * u + w,
            SampledPlant::General { .. } if u.is_finite() => u,
            _ => 0.0,
        }
    }

    /// Advance the paper plant's mode, record the general plant's input.
    fn advance(&mut self, mode: f64, x: f64) -> f64 {
        match self {
            SampledPlant::Paper(k) => k.advance_mode(mode, x),
            SampledPlant::General { kernel, .. } => {
                kernel.push(x);
                0.0
            }
        }
    }
}

/// The paper plant's kernels by `(mu, a0, dt, t_end)` bits and samples.
static PAPER_KERNELS: Memo<([u64; 4], usize), PlantKernel> = Memo::new();
/// General plants' kernels and poles by the plant (its `Debug` text: terms, values and delay),
/// `(mu, a0, b0, dt)` bits and samples.
#[allow(clippy::type_complexity)]
static GENERAL_KERNELS: Memo<
    (String, [u64; 4], usize),
    (GeneralKernel, Vec<num_complex::Complex64>),
> = Memo::new();

/// The kernel of a general plant and the principal-sheet poles of its denominator.
fn general_kernel(
    plant: &Plant,
    mu: f64,
    p: &Params,
    dt: f64,
    n: usize,
) -> Result<(GeneralKernel, Vec<num_complex::Complex64>)> {
    let order = Order::from_f64(mu, DEFAULT_Q_MAX)?;
    let (q, den) = plant.denominator_in_w(order.p, order.q, p.a0, p.b0);
    let poles: Vec<num_complex::Complex64> = if den.degree() == 0 {
        vec![]
    } else {
        stability::analyze_polynomial(&den, den.degree(), q, crate::math::roots::Method::Companion)?
            .poles_s
            .iter()
            .map(|s| num_complex::Complex64::new(s.re, s.im))
            .collect()
    };
    let free = plant.clone().with_delay(0.0)?;
    let (a0, b0) = (p.a0, p.b0);
    let transfer = PowerRatio::new(free.power_terms(mu, a0, b0));
    Ok((
        GeneralKernel::new(&transfer, &poles, plant.delay, dt, n)?,
        poles,
    ))
}

/// The response of the sampled loop of `cfg` (its controller, plant, actuator, rate and
/// horizon) to a unit load step at the plant input from `t = 0`, reference 0: its rejection.
pub fn load_step_rejection(cfg: &SimConfig) -> Result<Rejection> {
    let run = simulate(&SimConfig {
        reference: 0.0,
        load: Disturbance::Step {
            t0: 0.0,
            amplitude: 1.0,
        },
        ..cfg.clone()
    })?;
    run.rejection
        .ok_or_else(|| Error::Numerical("the load step did not start".into()))
}

/// The plant's exact output at the samples `t_n = n / fs` for inputs held over each sample
/// (`inputs[n]` on `[t_n, t_(n+1))`), with its delay: no discretisation error.
///
/// ```
/// use foadrc::analysis::simulate::plant_samples;
/// use foadrc::model::Plant;
/// use foadrc::Params;
/// // 1/(s + 1) with a unit step: 1 - e^-t at the samples.
/// let g = Plant::parse("1/(s + 1)").unwrap();
/// let y = plant_samples(&g, 0.8, &Params::paper(), 10.0, &[1.0; 11]).unwrap();
/// assert!((y[10] - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
/// ```
pub fn plant_samples(
    plant: &Plant,
    mu: f64,
    params: &Params,
    fs: f64,
    inputs: &[f64],
) -> Result<Vec<f64>> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(Error::invalid("fs", fs, "a sampling rate > 0 (Hz)"));
    }
    if let Some(bad) = inputs.iter().find(|x| !x.is_finite()) {
        return Err(Error::invalid("inputs", bad, "finite held inputs"));
    }
    let n = inputs.len();
    if n == 0 {
        return Ok(vec![]);
    }
    let (mut kernel, _) = general_kernel(plant, mu, params, 1.0 / fs, n)?;
    let h = std::mem::take(&mut kernel.h);
    let mut y = vec![0.0; n];
    run_online(n, &[h], |k, past, x| {
        y[k] = past[0] + kernel.mode_output(k);
        x[0] = inputs[k];
        kernel.push(x[0]);
    });
    Ok(y)
}

/// `D^mu y` at the samples by Grünwald–Letnikov (`T^-mu sum_j g_j y_(n-j)`).
fn gl_derivative(y: &[f64], mu: f64, dt: f64) -> Vec<f64> {
    let n = y.len();
    let g = gl_weights(mu, n);
    let scale = dt.powf(-mu);
    let mut out = vec![0.0; n];
    run_online(n, std::slice::from_ref(&g), |k, past, x| {
        out[k] = scale * (g[0] * y[k] + past[0]);
        x[0] = y[k];
    });
    out
}

/// The series a run records, one value per sample.
struct Trace {
    y: Vec<f64>,
    u: Vec<f64>,
    z1: Vec<f64>,
    z2: Vec<f64>,
    q_hat: Vec<f64>,
    f_true: Vec<f64>,
}

impl Trace {
    fn new(n: usize) -> Trace {
        let zeros = || vec![0.0; n];
        Trace {
            y: zeros(),
            u: zeros(),
            z1: zeros(),
            z2: zeros(),
            q_hat: zeros(),
            f_true: zeros(),
        }
    }
}
