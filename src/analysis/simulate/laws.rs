//! The discrete controllers: observer update and control law of each loop, one sample at a time.
//!
//! Integer-order derivatives by explicit Euler; `s^mu` by the chosen [`FracMethod`]. With
//! Grünwald–Letnikov the memory sums come from the online convolution (`past[j]` is
//! `sum_(i>=1) g_i x_j(k-i)` of input `j`, and the law writes `x[j]` for the next step).

use super::SimConfig;
use crate::error::Result;
use crate::math::fractional::{limited_step, FracFilter, FracMethod};
use crate::model::{Controller, ObserverInput, Params};

/// One sample's output of a controller.
pub(super) struct LawOutput {
    /// Control held over the sample.
    pub u: f64,
    /// Observer states at the sample.
    pub z1: f64,
    /// See `z1`.
    pub z2: f64,
    /// IFESO's `q_hat` (0 otherwise).
    pub q_hat: f64,
}

/// The discrete observer + law of one loop, with its state.
pub(super) struct DiscreteLaw {
    controller: Controller,
    p: Params,
    v: f64,
    dt: f64,
    tmu: f64,
    uses_gl: bool,
    /// Feed the observer the applied control (anti-windup) or the computed one.
    input: ObserverInput,
    /// IFADRC's step factor while the limit is active ([`limited_step`]).
    limited: f64,
    z1: f64,
    z2: f64,
    /// Fractional right-hand sides of the previous step (FADRC).
    rhs1: f64,
    rhs2: f64,
    /// FADRC integrates (`s^-mu`) two states; IFADRC differentiates (`s^mu`) `z1`.
    f1: Option<FracFilter>,
    f2: Option<FracFilter>,
    dmu: Option<FracFilter>,
}

impl DiscreteLaw {
    pub(super) fn new(cfg: &SimConfig) -> Result<DiscreteLaw> {
        let dt = 1.0 / cfg.fs;
        let mu = cfg.mu;
        let (mut f1, mut f2, mut dmu) = (None, None, None);
        match cfg.controller {
            Controller::Fadrc => {
                f1 = FracFilter::for_method(cfg.method, -mu, dt)?;
                f2 = FracFilter::for_method(cfg.method, -mu, dt)?;
            }
            Controller::Ifadrc => dmu = FracFilter::for_method(cfg.method, mu, dt)?,
            Controller::Iadrc => {}
        }
        Ok(DiscreteLaw {
            controller: cfg.controller,
            p: cfg.params,
            v: cfg.reference,
            dt,
            tmu: dt.powf(mu),
            uses_gl: Self::uses_gl(cfg),
            input: cfg.observer_input,
            limited: match &dmu {
                Some(f) => limited_step(dt, f.direct_term()),
                None => limited_step(dt, 1.0 / dt.powf(mu)),
            },
            z1: 0.0,
            z2: 0.0,
            rhs1: 0.0,
            rhs2: 0.0,
            f1,
            f2,
            dmu,
        })
    }

    /// Whether the loop runs Grünwald–Letnikov memory sums through the convolution.
    pub(super) fn uses_gl(cfg: &SimConfig) -> bool {
        cfg.method == FracMethod::Gl && cfg.controller != Controller::Iadrc
    }

    /// How many GL memory inputs the loop needs besides the plant (FADRC 2, IFADRC 1, else 0).
    pub(super) fn gl_inputs(cfg: &SimConfig) -> usize {
        match (Self::uses_gl(cfg), cfg.controller) {
            (false, _) | (true, Controller::Iadrc) => 0,
            (true, Controller::Fadrc) => 2,
            (true, Controller::Ifadrc) => 1,
        }
    }

    /// Sample `k` with measurement `y`; `past`/`x` as in the module documentation; `actuator`
    /// maps the computed control to the applied one ([`crate::model::actuator`]), and the
    /// returned `u` is the applied one.
    pub(super) fn step(
        &mut self,
        k: usize,
        y: f64,
        past: &[f64],
        x: &mut [f64],
        actuator: &mut dyn FnMut(f64) -> f64,
    ) -> LawOutput {
        match self.controller {
            Controller::Iadrc => self.step_ieso(y, actuator),
            Controller::Fadrc => self.step_feso(k, y, past, x, actuator),
            Controller::Ifadrc => self.step_ifeso(y, past, x, actuator),
        }
    }

    /// IADRC's and FADRC's law `b u = K (v - z1) - z2`: the applied control and the one the
    /// observer is fed.
    fn law(&self, z1: f64, z2: f64, actuator: &mut dyn FnMut(f64) -> f64) -> (f64, f64) {
        let p = self.p;
        let u0 = p.k * (self.v - z1);
        let u_c = (u0 - z2) / p.b;
        let u_a = actuator(u_c);
        (u_a, self.fed(u_c, u_a))
    }

    /// The control the observer is fed: the applied `u_a` or the computed `u`.
    fn fed(&self, u: f64, u_a: f64) -> f64 {
        match self.input {
            ObserverInput::Applied => u_a,
            ObserverInput::Computed => u,
        }
    }

    fn step_ieso(&mut self, y: f64, actuator: &mut dyn FnMut(f64) -> f64) -> LawOutput {
        let (p, dt) = (self.p, self.dt);
        let (z1, z2) = (self.z1, self.z2);
        let (u_a, u) = self.law(z1, z2, actuator);
        let d1 = z2 + p.b * u + p.beta1 * (y - z1);
        let d2 = p.beta2 * (y - z1);
        self.z1 += dt * d1;
        self.z2 += dt * d2;
        LawOutput {
            u: u_a,
            z1,
            z2,
            q_hat: 0.0,
        }
    }

    fn step_feso(
        &mut self,
        k: usize,
        y: f64,
        past: &[f64],
        x: &mut [f64],
        actuator: &mut dyn FnMut(f64) -> f64,
    ) -> LawOutput {
        let p = self.p;
        if k > 0 {
            if self.uses_gl {
                // T^-mu sum_j g_j z_(k-j) = rhs_(k-1)  =>  z_k = T^mu rhs - sum_(j>=1) g_j z_(k-j)
                self.z1 = self.tmu * self.rhs1 - past[1];
                self.z2 = self.tmu * self.rhs2 - past[2];
            } else {
                self.z1 = self.f1.as_mut().map(|f| f.step(self.rhs1)).unwrap_or(0.0);
                self.z2 = self.f2.as_mut().map(|f| f.step(self.rhs2)).unwrap_or(0.0);
            }
        }
        let (z1, z2) = (self.z1, self.z2);
        let (u_a, u) = self.law(z1, z2, actuator);
        self.rhs1 = z2 + p.b * u + p.beta1 * (y - z1);
        self.rhs2 = p.beta2 * (y - z1);
        if self.uses_gl {
            x[1] = z1;
            x[2] = z2;
        }
        LawOutput {
            u: u_a,
            z1,
            z2,
            q_hat: 0.0,
        }
    }

    fn step_ifeso(
        &mut self,
        y: f64,
        past: &[f64],
        x: &mut [f64],
        actuator: &mut dyn FnMut(f64) -> f64,
    ) -> LawOutput {
        let (p, dt) = (self.p, self.dt);
        let (z1, z2) = (self.z1, self.z2);
        let dmu_z1 = if self.uses_gl {
            (z1 + past[1]) / self.tmu
        } else {
            self.dmu.as_mut().map(|f| f.step(z1)).unwrap_or(0.0)
        };
        let u0 = p.k * (self.v - z1);
        let z1dot = u0 + p.beta1 * (y - z1);
        let q_hat = z1dot - dmu_z1;
        let u_c = (u0 - z2 - q_hat) / p.b;
        let u_a = actuator(u_c);
        // z1' = z2 + b u_fed + q_hat + beta1 (y - z1) = z1dot + b (u_fed - u_c), its -D^mu z1
        // taken implicitly in the current sample while limited (see `limited_step`).
        let u = self.fed(u_c, u_a);
        let z1dot = if u == u_c {
            z1dot
        } else {
            (z1dot + p.b * (u - u_c)) * self.limited
        };
        if self.uses_gl {
            x[1] = z1;
        }
        let d2 = p.beta2 * (y - z1);
        self.z1 += dt * z1dot;
        self.z2 += dt * d2;
        LawOutput {
            u: u_a,
            z1,
            z2,
            q_hat,
        }
    }
}
