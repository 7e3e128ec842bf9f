//! Frequency responses of derived transfer functions on the imaginary axis.
//!
//! `s = j omega` with the principal branch `(j omega)^mu = omega^mu e^{j pi mu / 2}`; omega in
//! rad/s. The order used is the `mu` given (no rational approximation is needed here).

use crate::error::{Error, Result};
use crate::math::branch::{jw_pow, principal_pow};
use crate::math::grid::log_space;
use crate::math::symbolic::{ParamValues, SymPoly};
use crate::model::Params;
use crate::model::TransferFunction;
use crate::model::{
    closed_loop_with, compensated_object_with, controller_alone, observer_alone, BlockSystem,
    Controller, Equation, Plant, Signal,
};
use num_complex::Complex64;
use serde::Serialize;

type C = Complex64;

/// A frequency grid in rad/s.
#[derive(Debug, Clone, PartialEq)]
pub enum Grid {
    /// `n` points logarithmically spaced from `lo` to `hi` (both included).
    Log {
        /// Lowest frequency.
        lo: f64,
        /// Highest frequency.
        hi: f64,
        /// Number of points (>= 2).
        n: usize,
    },
    /// Exactly these frequencies.
    List(Vec<f64>),
}

const GRID_FORMAT: &str = "lo:hi:n (logarithmic, 0 < lo < hi, 2 <= n <= 10000000) or a comma-separated list of positive frequencies";

impl Grid {
    /// Parse `"1e-1:1e5:400"` (logarithmic) or `"1,10,100"` (explicit).
    pub fn parse(text: &str) -> Result<Grid> {
        let bad = |reason: &str| Error::Parse {
            name: "omega",
            input: text.to_string(),
            reason: format!("{reason}; expected {GRID_FORMAT}"),
        };
        let num = |t: &str| -> Result<f64> {
            t.trim()
                .parse::<f64>()
                .map_err(|_| bad(&format!("{t:?} is not a number")))
        };
        let grid = if text.contains(':') {
            let parts: Vec<&str> = text.split(':').collect();
            if parts.len() != 3 {
                return Err(bad("a logarithmic grid has three fields"));
            }
            let n: usize = parts[2]
                .trim()
                .parse()
                .map_err(|_| bad("n must be an integer"))?;
            Grid::Log {
                lo: num(parts[0])?,
                hi: num(parts[1])?,
                n,
            }
        } else {
            Grid::List(text.split(',').map(num).collect::<Result<Vec<f64>>>()?)
        };
        grid.validate()?;
        Ok(grid)
    }

    /// Check the grid: finite positive frequencies, `lo < hi`, sensible `n`.
    pub fn validate(&self) -> Result<()> {
        match self {
            Grid::Log { lo, hi, n } => {
                if !(lo.is_finite() && hi.is_finite() && *lo > 0.0 && lo < hi) {
                    return Err(Error::invalid(
                        "omega",
                        format!("{lo}:{hi}"),
                        "0 < lo < hi, both finite (rad/s)",
                    ));
                }
                if !(2..=10_000_000).contains(n) {
                    return Err(Error::invalid(
                        "omega",
                        n,
                        "a point count n in [2, 10000000]",
                    ));
                }
            }
            Grid::List(v) => {
                if v.is_empty() {
                    return Err(Error::invalid(
                        "omega",
                        "empty list",
                        "at least one frequency",
                    ));
                }
                if let Some(bad) = v.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
                    return Err(Error::invalid(
                        "omega",
                        bad,
                        "finite frequencies > 0 (rad/s)",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The frequencies.
    pub fn points(&self) -> Vec<f64> {
        match self {
            Grid::Log { lo, hi, n } => log_space(*lo, *hi, *n),
            Grid::List(v) => v.clone(),
        }
    }

    /// A grid two decades beyond the loop's characteristic frequencies on each side:
    /// `|a0|^(1/mu)`, `K`, `beta1`, `sqrt(beta2)` (ignoring zeros), 50 points per decade.
    pub fn default_for(params: &Params, mu: f64) -> Grid {
        let freqs = characteristic_frequencies(params, mu);
        let (lo, hi) = freqs
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), &f| (l.min(f), h.max(f)));
        let (lo, hi) = if freqs.is_empty() {
            (1.0, 1.0)
        } else {
            (lo, hi)
        };
        let lo = 10f64.powf(lo.log10().floor() - 2.0);
        let hi = 10f64.powf(hi.log10().ceil() + 2.0);
        let decades = (hi / lo).log10().round() as usize;
        Grid::Log {
            lo,
            hi,
            n: 50 * decades + 1,
        }
    }
}

/// The loop's characteristic frequencies (rad/s): `|a0|^(1/mu)`, `K`, `beta1`, `sqrt(beta2)`,
/// those that are finite and nonzero.
pub fn characteristic_frequencies(params: &Params, mu: f64) -> Vec<f64> {
    let mut freqs = vec![
        params.a0.abs().powf(1.0 / mu),
        params.k.abs(),
        params.beta1.abs(),
        params.beta2.abs().sqrt(),
    ];
    freqs.retain(|f| f.is_finite() && *f > 0.0);
    freqs
}

/// Which transfer function of a loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Object {
    /// The plant `Y/U = b0 / (s^mu + a0)`.
    Plant,
    /// The compensated object `G_o = Y/U0` (plant + observer + eq. 6).
    Compensated,
    /// The closed loop `Y/V`.
    ClosedLoop,
    /// Disturbance rejection `Y/W` in the closed loop.
    Disturbance,
    /// The feedback controller `U/Y` (observer + eq. 6 + proportional law, `v = 0`): what the
    /// plant sees; its high-frequency gain sets the sensitivity to measurement noise and sampling.
    /// `--object controller` on the command line.
    Feedback,
    /// An observer transfer function `to / from` with `from` in `{y, u}` (eq. 16, 18).
    Observer {
        /// Observer input: `y` or `u`.
        from: Signal,
        /// Observer output: `z1`, `z2` or `q_hat`.
        to: Signal,
    },
}

impl Object {
    /// What it is, in words (`"closed loop Y/V"`).
    pub fn description(&self) -> String {
        match self {
            Object::Plant => "plant Y/U".into(),
            Object::Compensated => "compensated object Y/U0".into(),
            Object::ClosedLoop => "closed loop Y/V".into(),
            Object::Disturbance => "disturbance response Y/W".into(),
            Object::Feedback => "feedback controller U/Y".into(),
            Object::Observer { from, to } => format!("observer {to}/{from}"),
        }
    }
}

impl std::str::FromStr for Object {
    type Err = Error;
    fn from_str(s: &str) -> Result<Object> {
        const EXPECTED: &str =
            "plant, compensated, closed-loop, disturbance, controller or observer-<z1|z2|qhat>-<y|u>";
        Ok(match s {
            "plant" => Object::Plant,
            "compensated" => Object::Compensated,
            "closed-loop" => Object::ClosedLoop,
            "disturbance" => Object::Disturbance,
            "controller" => Object::Feedback,
            _ => {
                let parts: Vec<&str> = s.split('-').collect();
                let sig = |t: &str| match t {
                    "z1" => Some(Signal::Z1),
                    "z2" => Some(Signal::Z2),
                    "qhat" | "q_hat" => Some(Signal::QHAT),
                    "y" => Some(Signal::Y),
                    "u" => Some(Signal::U),
                    _ => None,
                };
                match parts.as_slice() {
                    ["observer", to, from] => match (sig(to), sig(from)) {
                        (Some(to), Some(from))
                            if [Signal::Y, Signal::U].contains(&from) && to != from =>
                        {
                            Object::Observer { from, to }
                        }
                        _ => return Err(Error::invalid("object", s, EXPECTED)),
                    },
                    _ => return Err(Error::invalid("object", s, EXPECTED)),
                }
            }
        })
    }
}

/// The derived transfer function of `object` for `controller` on the paper's plant.
pub fn transfer_function(controller: Controller, object: Object) -> Result<TransferFunction> {
    transfer_function_on(controller, object, &Plant::paper())
}

/// The derived transfer function of `object` for `controller` on `plant`: exact for a plant the
/// symbolic engine holds, otherwise in the formal `D`, `N` of the plant row (evaluate it with
/// [`CompiledTf::with_plant`]).
pub fn transfer_function_on(
    controller: Controller,
    object: Object,
    plant: &Plant,
) -> Result<TransferFunction> {
    let equation = plant.equation();
    match object {
        Object::Plant => plant_system(equation).transfer(Signal::U, Signal::Y),
        Object::Compensated => {
            compensated_object_with(controller, equation).transfer(Signal::U0, Signal::Y)
        }
        Object::ClosedLoop => closed_loop_with(controller, equation).transfer(Signal::V, Signal::Y),
        Object::Disturbance => {
            closed_loop_with(controller, equation).transfer(Signal::D, Signal::Y)
        }
        Object::Feedback => controller_alone(controller).transfer(Signal::Y, Signal::U),
        Object::Observer { from, to } => {
            let sys = observer_alone(controller);
            if !sys.unknowns().contains(&to) {
                return Err(Error::invalid(
                    "object",
                    format!("observer-{to}-{from}"),
                    "an output the observer has (q_hat only for ifadrc)",
                ));
            }
            sys.transfer(from, to)
        }
    }
}

fn plant_system(equation: Equation) -> BlockSystem {
    BlockSystem::new(vec![equation], &[Signal::U, Signal::D]).expect("plant is square")
}

/// One compiled term `c s^i r^j D^kd N^kn`.
type CompiledTerm = (i32, i32, [u8; 2], f64);

/// A transfer function compiled at fixed parameters: `sum c_ij s^i r^j` for numerator and
/// denominator (times the formal plant `D`, `N` for a user plant), so evaluating at many
/// frequencies costs a few complex products each.
#[derive(Debug, Clone)]
pub struct CompiledTf {
    num: Vec<CompiledTerm>,
    den: Vec<CompiledTerm>,
    mu: f64,
    /// The plant behind `D`, `N` with its `a0`, `b0` (`None`: no formal symbols).
    plant: Option<(Plant, f64, f64)>,
}

fn compile(p: &SymPoly, v: &ParamValues) -> Vec<CompiledTerm> {
    p.by_operator_and_plant()
        .into_iter()
        .map(|([i, j, kd, kn], c)| (i as i32, j as i32, [kd, kn], c.eval_params(v)))
        .filter(|t| t.3 != 0.0)
        .collect()
}

impl CompiledTf {
    /// Compile `tf` at `params` for the order `mu` (a transfer function of the paper's plant or
    /// of a plant the symbolic engine holds).
    pub fn new(tf: &TransferFunction, mu: f64, params: &Params) -> CompiledTf {
        let v = params.values();
        CompiledTf {
            num: compile(&tf.num, &v),
            den: compile(&tf.den, &v),
            mu,
            plant: None,
        }
    }

    /// Compile a transfer function of [`transfer_function_on`] for `plant`.
    pub fn with_plant(
        tf: &TransferFunction,
        mu: f64,
        params: &Params,
        plant: &Plant,
    ) -> CompiledTf {
        let mut c = CompiledTf::new(tf, mu, params);
        let formal = c.num.iter().chain(&c.den).any(|t| t.2 != [0, 0]);
        if formal {
            c.plant = Some((plant.clone(), params.a0, params.b0));
        }
        c
    }

    /// `lim |G(j omega)|` as omega -> infinity from the leading terms (`s^i r^j` has exponent
    /// `i + j mu`): `0`, a finite ratio, or infinity. Only for transfer functions without the
    /// formal plant (the plant's own degree is not in the terms).
    pub fn high_frequency_gain(&self) -> f64 {
        let mu = self.mu;
        let leading = |terms: &[CompiledTerm]| -> (f64, f64) {
            let top = terms
                .iter()
                .map(|&(i, j, _, _)| i as f64 + j as f64 * mu)
                .fold(f64::NEG_INFINITY, f64::max);
            let sum: f64 = terms
                .iter()
                .filter(|&&(i, j, _, _)| (i as f64 + j as f64 * mu - top).abs() <= 1e-12)
                .map(|t| t.3)
                .sum();
            (top, sum)
        };
        let (en, cn) = leading(&self.num);
        let (ed, cd) = leading(&self.den);
        if en > ed + 1e-12 {
            f64::INFINITY
        } else if en < ed - 1e-12 {
            0.0
        } else {
            (cn / cd).abs()
        }
    }

    /// The value at `s = j omega`.
    pub fn at(&self, omega: f64) -> C {
        let s = C::new(0.0, omega);
        let r = jw_pow(omega, self.mu);
        self.ratio(s, r)
    }

    /// The value at any complex `s` (principal branch of `s^mu`).
    pub fn at_complex(&self, s: C) -> C {
        self.ratio(s, principal_pow(s, self.mu))
    }

    fn ratio(&self, s: C, r: C) -> C {
        let (den, num) = match &self.plant {
            Some((plant, a0, b0)) => {
                let (n, d) = plant.eval(s, self.mu, *a0, *b0);
                (d, n)
            }
            None => (C::new(f64::NAN, 0.0), C::new(f64::NAN, 0.0)),
        };
        let eval = |terms: &[CompiledTerm]| -> C {
            terms
                .iter()
                .map(|&(i, j, [kd, kn], c)| {
                    let t = s.powi(i) * r.powi(j) * c;
                    match (kd, kn) {
                        (0, 0) => t,
                        _ => t * den.powi(kd as i32) * num.powi(kn as i32),
                    }
                })
                .sum()
        };
        eval(&self.num) / eval(&self.den)
    }
}

/// A frequency response: values, magnitude and unwrapped phase.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrequencyResponse {
    /// Frequencies in rad/s.
    pub omega: Vec<f64>,
    /// Real parts.
    pub re: Vec<f64>,
    /// Imaginary parts.
    pub im: Vec<f64>,
    /// `|G(j omega)|`.
    pub magnitude: Vec<f64>,
    /// `20 log10 |G(j omega)|`.
    pub magnitude_db: Vec<f64>,
    /// Phase in degrees, unwrapped along the grid (starting in (-180, 180]).
    pub phase_deg: Vec<f64>,
}

impl FrequencyResponse {
    /// From complex values on a grid.
    pub fn from_values(omega: Vec<f64>, values: &[C]) -> FrequencyResponse {
        let magnitude: Vec<f64> = values.iter().map(|z| z.norm()).collect();
        let magnitude_db = magnitude.iter().map(|m| 20.0 * m.log10()).collect();
        FrequencyResponse {
            re: values.iter().map(|z| z.re).collect(),
            im: values.iter().map(|z| z.im).collect(),
            magnitude,
            magnitude_db,
            phase_deg: unwrap_degrees(values.iter().map(|z| z.arg().to_degrees())),
            omega,
        }
    }
}

/// Unwrap a phase sequence in degrees: add multiples of 360 so consecutive jumps are < 180.
pub fn unwrap_degrees(phases: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    let mut offset = 0.0;
    let mut prev: Option<f64> = None;
    for p in phases {
        if let Some(q) = prev {
            let d = p + offset - q;
            offset -= 360.0 * (d / 360.0).round();
        }
        let v = p + offset;
        out.push(v);
        prev = Some(v);
    }
    out
}

/// The frequency response of `object` at `omega` (rad/s).
///
/// ```
/// use foadrc::analysis::frequency::{response, Object};
/// use foadrc::{Controller, Params};
/// let r = response(Controller::Ifadrc, Object::Plant, 0.8, &Params::paper(), &[1e-6]).unwrap();
/// assert!((r.magnitude[0] - 0.1).abs() < 1e-4); // b0 / a0 at low frequency
/// ```
pub fn response(
    controller: Controller,
    object: Object,
    mu: f64,
    params: &Params,
    omega: &[f64],
) -> Result<FrequencyResponse> {
    response_on(controller, object, mu, params, &Plant::paper(), omega)
}

/// [`response`] on a user plant (with its delay; `mu` is the order the observer assumes).
///
/// ```
/// use foadrc::analysis::frequency::{response_on, Object};
/// use foadrc::model::Plant;
/// use foadrc::{Controller, Params};
/// let g = Plant::parse("1/(s^1.5 + 3*s^0.5 + 4)").unwrap().with_delay(0.1).unwrap();
/// let r = response_on(Controller::Ifadrc, Object::Plant, 0.8, &Params::paper(), &g, &[1e-6]).unwrap();
/// assert!((r.magnitude[0] - 0.25).abs() < 1e-3); // 1/4 at low frequency
/// ```
pub fn response_on(
    controller: Controller,
    object: Object,
    mu: f64,
    params: &Params,
    plant: &Plant,
    omega: &[f64],
) -> Result<FrequencyResponse> {
    check_mu(mu)?;
    params.validate()?;
    let tf = transfer_function_on(controller, object, plant)?;
    let tf = CompiledTf::with_plant(&tf, mu, params, plant);
    let values: Vec<C> = omega.iter().map(|&w| tf.at(w)).collect();
    Ok(FrequencyResponse::from_values(omega.to_vec(), &values))
}

fn check_mu(mu: f64) -> Result<()> {
    if !(mu.is_finite() && mu > 0.0 && mu < 2.0) {
        return Err(Error::invalid(
            "mu",
            mu,
            "a number in the open interval (0, 2)",
        ));
    }
    Ok(())
}

/// The ideal the compensated object is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Target {
    /// `1/s`: `Delta = 1 - j omega G_o(j omega)` (eq. 20).
    Integrator,
    /// `1/s^mu` (FADRC's own target): `Delta = 1 - (j omega)^mu G_o(j omega)`.
    FractionalIntegrator,
}

/// `Delta` and `e = |Delta|^2` on a grid (eq. 20-21).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mismatch {
    /// Frequencies in rad/s.
    pub omega: Vec<f64>,
    /// `Re Delta`.
    pub delta_re: Vec<f64>,
    /// `Im Delta`.
    pub delta_im: Vec<f64>,
    /// `e = |Delta|^2`.
    pub mse: Vec<f64>,
}

/// The mismatch between the compensated object of `controller` and `target`.
///
/// ```
/// use foadrc::analysis::frequency::{mismatch, Target};
/// use foadrc::{Controller, Params};
/// let p = Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 1600.0);
/// let ifo = mismatch(Controller::Ifadrc, 0.6, &p, &[1e3], Target::Integrator).unwrap();
/// let io = mismatch(Controller::Iadrc, 0.6, &p, &[1e3], Target::Integrator).unwrap();
/// assert!(ifo.mse[0] < 1e-4 && io.mse[0] > 1.0); // Fig. 4: the IFESO matches 1/s far better
/// ```
pub fn mismatch(
    controller: Controller,
    mu: f64,
    params: &Params,
    omega: &[f64],
    target: Target,
) -> Result<Mismatch> {
    mismatch_on(controller, mu, params, &Plant::paper(), omega, target)
}

/// [`mismatch`] on a user plant: with a plant unlike the observer's model the compensated object
/// is no longer `1/s`, and `Delta` says how far.
pub fn mismatch_on(
    controller: Controller,
    mu: f64,
    params: &Params,
    plant: &Plant,
    omega: &[f64],
    target: Target,
) -> Result<Mismatch> {
    check_mu(mu)?;
    params.validate()?;
    let tf = transfer_function_on(controller, Object::Compensated, plant)?;
    let tf = CompiledTf::with_plant(&tf, mu, params, plant);
    let mut out = Mismatch {
        omega: omega.to_vec(),
        delta_re: vec![],
        delta_im: vec![],
        mse: vec![],
    };
    for &w in omega {
        let ideal_inverse = match target {
            Target::Integrator => C::new(0.0, w),
            Target::FractionalIntegrator => jw_pow(w, mu),
        };
        let delta = C::new(1.0, 0.0) - ideal_inverse * tf.at(w);
        out.delta_re.push(delta.re);
        out.delta_im.push(delta.im);
        out.mse.push(delta.norm_sqr());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_parse_and_validate() {
        let g = Grid::parse("1e-1:1e5:7").unwrap();
        let p = g.points();
        assert_eq!(p.len(), 7);
        assert!((p[0] - 0.1).abs() < 1e-15 && p[6] == 1e5);
        assert!((p[1] - 1.0).abs() < 1e-12);
        assert_eq!(
            Grid::parse("1, 10,100").unwrap().points(),
            vec![1.0, 10.0, 100.0]
        );
        for bad in [
            "0:10:5", "10:1:5", "1:10:1", "1:10", "a,b", "1,-2", "", "1:inf:3", "1:10:x",
        ] {
            let e = Grid::parse(bad).unwrap_err();
            assert!(e.to_string().contains("omega"), "{bad}: {e}");
        }
    }

    #[test]
    fn unwrap_removes_jumps() {
        let u = unwrap_degrees([170.0, -170.0, -150.0, 170.0]);
        assert_eq!(u, vec![170.0, 190.0, 210.0, 170.0]);
    }

    #[test]
    fn objects_parse() {
        assert_eq!(
            "observer-z1-y".parse::<Object>().unwrap(),
            Object::Observer {
                from: Signal::Y,
                to: Signal::Z1
            }
        );
        assert!("observer-y-z1".parse::<Object>().is_err());
        assert!("nyquist"
            .parse::<Object>()
            .unwrap_err()
            .to_string()
            .contains("object"));
        assert!(transfer_function(
            Controller::Iadrc,
            Object::Observer {
                from: Signal::Y,
                to: Signal::QHAT
            }
        )
        .is_err());
    }
}
