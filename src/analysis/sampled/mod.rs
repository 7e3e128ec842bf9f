//! The sampled loop's certified verdict: the discrete controller (as simulated, or as exported
//! with its memory and precision) against the exactly held plant, by the discrete Nyquist
//! criterion, with gain, phase and delay margins and `Ms` of the sampled loop.
//!
//! **Characteristic function.** With the plant's unstable poles `rho_i = e^{p_i T}` taken out by
//! `Pi(z) = prod (1 - rho_i z^-1)`, the closed loop's characteristic function is
//! `f(z) = Pi M44 + (Pi P) M43` ([`controller`] for the minors, [`plant`] for `P` and its
//! bound). `f` is analytic for `|z| > 1` except at the poles of the controller's filters that lie
//! there (counted from their coefficients), tends to `b != 0` as `z -> inf` and is continuous on
//! the circle (at `z = 1` too: the integrator's zero of `M44` meets the plant's `P(1) = G(0)`).
//! So the closed-loop poles in `|z| >= 1` number `Z = -wind(f) + (filter poles outside)`, with the
//! winding over the full circle equal to `arg`-change over `theta in [0, pi]` divided by `pi`
//! (real coefficients: the lower half is the mirror image).
//!
//! **Certificate.** `f` is sampled on `theta in [0, pi]` (0, then a log grid from `1e-6`) and
//! every interval is halved until the chord `f(theta_i) -> f(theta_(i+1))` is shorter than a
//! quarter of `min |f|` at its ends, so the argument turns by less than 0.26 rad per step and
//! the chord stays away from 0. At every sample `|f| > bound`, the bound being the plant's
//! proven error (tail and rounding of the aliasing sum) times `|Pi M43|` plus the rounding of
//! the evaluation. A sample where `|f| <= bound` is a closed-loop pole that cannot be separated
//! from the circle: the verdict is *marginal*, as it is with undamped plant poles or filter
//! poles on the circle. The sampling itself is a refined scan, not an interval proof: a loop
//! whose `f` turns around 0 between two samples whose chord is short would be missed (the halving
//! rule makes that require a feature narrower than the local step).
//!
//! **Margins** of `L = P M43 / M44` (the loop broken at the plant input), the conventions of
//! [`crate::analysis::margins`]: `PM = 180 + arg L` at `|L| = 1`, `GM = -20 log10 |L|` where `L`
//! is real and negative, the delay margin `PM'/omega` (`PM'` in `(0, 2 pi]`), also in samples
//! (exact for whole-sample delays, which multiply `L` by `z^-d`), and `Ms = max |1/(1 + L)|`;
//! crossings bisected to `1e-12` in `theta`, the peak refined by golden section.

pub mod controller;
pub mod noise;
pub mod plant;

pub use controller::DiscreteController;
pub use plant::{ZohPlant, ZohValue};

use crate::analysis::discrete::{Coefficients, Precision};
use crate::analysis::simulate::SimConfig;
use crate::analysis::stability::Verdict;
use crate::error::{Error, Result};
use crate::math::grid::{false_position, golden_max, log_space};
use crate::model::Params;
use num_complex::Complex64 as C;
use serde::Serialize;
use std::f64::consts::PI;

/// Which controller the verdict is about.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Implementation {
    /// What [`crate::analysis::simulate::simulate`] runs: double precision, Grünwald–Letnikov
    /// with the full memory.
    Simulated,
    /// What `crate::output::export` writes: the GL memory (default
    /// [`crate::analysis::discrete::DEFAULT_MEMORY`]) and the precision of the coefficients.
    Exported {
        /// GL memory in samples (`None`: the default).
        memory: Option<usize>,
        /// Precision of the coefficients.
        precision: Precision,
    },
}

/// Most evaluations of `f` in one verdict before it gives up (uncertified).
pub const MAX_EVALUATIONS: usize = 200_000;
/// Chord rule: an interval is halved while `|f_b - f_a| > CHORD min(|f_a|, |f_b|)`.
pub const CHORD: f64 = 0.25;
/// Initial grid: `theta = 0` and this many log-spaced points on `[1e-6, pi]`.
const INITIAL_POINTS: usize = 48;

/// A frequency where `|L| = 1` in the sampled loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampledGainCrossover {
    /// `omega = theta fs` (rad/s).
    pub omega: f64,
    /// `180 + arg L` in `(-180, 180]` degrees.
    pub phase_margin_deg: f64,
    /// `PM' / omega` (s): a margin only of a stable loop, `None` when the sampled loop is not
    /// stable.
    pub delay_margin: Option<f64>,
    /// The same in samples, `PM' / theta`.
    pub delay_margin_samples: Option<f64>,
}

/// A frequency where `L` is real and negative in the sampled loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampledPhaseCrossover {
    /// `omega = theta fs` (rad/s).
    pub omega: f64,
    /// `-20 log10 |L|` (dB).
    pub gain_margin_db: f64,
}

/// The verdict on the sampled loop and its margins.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledVerdict {
    /// Stable, unstable, or marginal (a closed-loop pole within the error bound of the circle,
    /// or no certificate).
    pub verdict: Verdict,
    /// Closed-loop poles in `|z| >= 1` (`None` when not certified).
    pub unstable_count: Option<u32>,
    /// The count is proven to the stated bounds and sampling rule.
    pub certified: bool,
    /// Sampling rate (Hz).
    pub fs: f64,
    /// The controller analysed.
    pub implementation: Implementation,
    /// Winding of `f` around 0 over the circle (counter-clockwise).
    pub winding: i64,
    /// Unstable plant poles `e^{pT}` (outside the circle).
    pub plant_unstable_poles: usize,
    /// Poles of the controller's filters outside the circle.
    pub controller_unstable_poles: usize,
    /// `min |f| / bound` over the samples (how far the certificate is from failing).
    pub certificate_ratio: f64,
    /// Largest error bound of the plant's response, relative to `|P|`, over the samples.
    pub plant_relative_bound: f64,
    /// Samples of `f` taken.
    pub evaluations: usize,
    /// Every crossing of `|L| = 1`.
    pub gain_crossovers: Vec<SampledGainCrossover>,
    /// Every crossing of the negative real axis.
    pub phase_crossovers: Vec<SampledPhaseCrossover>,
    /// Phase margin nearest to instability (degrees).
    pub phase_margin_deg: Option<f64>,
    /// Gain margin nearest to instability (dB).
    pub gain_margin_db: Option<f64>,
    /// Smallest delay margin over the gain crossovers (s).
    pub delay_margin: Option<f64>,
    /// The same in samples.
    pub delay_margin_samples: Option<f64>,
    /// `max |1/(1 + L)|` on the circle.
    pub ms: f64,
    /// Where (rad/s).
    pub omega_ms: f64,
    /// Remarks.
    pub notes: Vec<String>,
}

/// One sample of the characteristic function.
#[derive(Debug, Clone, Copy)]
struct Sample {
    theta: f64,
    f: C,
    bound: f64,
    /// `L = P M43 / M44` (infinite at an integrator's `theta = 0`).
    loop_gain: C,
    plant_relative: f64,
}

/// Held plants by the plant (its `Debug` text: terms, values, delay) and `(mu, a0, b0, fs)`
/// bits: a held plant depends on nothing else, and its clones share the responses computed.
#[allow(clippy::type_complexity)]
static HELD_PLANTS: crate::math::memo::Memo<(String, [u64; 4]), ZohPlant> =
    crate::math::memo::Memo::new();

/// The sampled loop: a held plant and a discrete controller.
#[derive(Debug, Clone)]
pub struct SampledLoop {
    plant: ZohPlant,
    controller: DiscreteController,
    fs: f64,
    implementation: Implementation,
}

impl SampledLoop {
    /// The loop of `cfg` (plant, `mu`, parameters, `fs`, method) with the controller `imp`.
    ///
    /// ```
    /// use foadrc::analysis::sampled::{Implementation, SampledLoop};
    /// use foadrc::analysis::simulate::SimConfig;
    /// use foadrc::analysis::stability::Verdict;
    /// use foadrc::Controller;
    /// // The paper's IFADRC at 8 kHz, as simulated: stable, with its sampled margins.
    /// let cfg = SimConfig::paper(Controller::Ifadrc);
    /// let v = SampledLoop::new(&cfg, Implementation::Simulated).unwrap().verdict();
    /// assert_eq!(v.verdict, Verdict::Stable);
    /// assert!(v.certified && v.ms > 1.0 && v.phase_margin_deg.unwrap() > 30.0);
    /// ```
    pub fn new(cfg: &SimConfig, imp: Implementation) -> Result<SampledLoop> {
        let p = cfg.params;
        let key = (
            format!("{:?}", cfg.plant),
            [cfg.mu, p.a0, p.b0, cfg.fs].map(f64::to_bits),
        );
        let plant = HELD_PLANTS
            .get_or_build(key, 1, || ZohPlant::new(&cfg.plant, cfg.mu, &p, cfg.fs))?
            .as_ref()
            .clone();
        Self::with_plant(plant, cfg, imp)
    }

    /// [`Self::new`] with the held plant built already (it depends on the plant, `mu`, `a0`,
    /// `b0` and `fs` only, so a sweep over controller parameters builds it once).
    pub fn with_plant(
        plant: ZohPlant,
        cfg: &SimConfig,
        imp: Implementation,
    ) -> Result<SampledLoop> {
        if !(cfg.fs.is_finite() && cfg.fs > 0.0) {
            return Err(Error::invalid("fs", cfg.fs, "a sampling rate > 0 (Hz)"));
        }
        let controller = match imp {
            Implementation::Simulated => DiscreteController::simulated(cfg)?,
            Implementation::Exported { memory, precision } => {
                DiscreteController::exported(&Coefficients::new(cfg, memory, precision)?)
            }
        };
        Ok(SampledLoop {
            plant,
            controller,
            fs: cfg.fs,
            implementation: imp,
        })
    }

    /// The held plant (to reuse with [`Self::with_plant`]).
    pub fn plant(&self) -> &ZohPlant {
        &self.plant
    }

    /// The loop gain `L(e^{j theta}) = P M43 / M44` broken at the plant input (`theta = omega T`
    /// in `(0, pi]`), as the verdict's margins use it: `|1 + L|` is `1 / |S|`.
    pub fn loop_gain(&self, theta: f64) -> C {
        self.sample(theta).loop_gain
    }

    fn sample(&self, theta: f64) -> Sample {
        let p = self.plant.response(theta);
        let (m44, m43) = self.controller.minors(theta);
        let pi = p.unstable_factor;
        let (a, b) = (pi * m44, p.value * pi * m43);
        let f = a + b;
        let rounding = 64.0 * f64::EPSILON * (a.norm() + b.norm());
        Sample {
            theta,
            f,
            bound: (pi * m43).norm() * p.bound + rounding,
            loop_gain: p.value * m43 / m44,
            plant_relative: if p.value.norm() > 0.0 {
                p.bound / p.value.norm()
            } else {
                0.0
            },
        }
    }

    /// The certified samples of `f` on `[0, pi]`, or why there are none.
    fn samples(&self) -> (Vec<Sample>, bool, Vec<String>) {
        let mut notes = Vec::new();
        let mut pts: Vec<Sample> = std::iter::once(0.0)
            .chain(log_space(1e-6, PI, INITIAL_POINTS))
            .map(|t| self.sample(t))
            .collect();
        let mut complete = true;
        let mut i = 0;
        while i + 1 < pts.len() {
            let (a, b) = (pts[i], pts[i + 1]);
            let chord = (b.f - a.f).norm();
            if chord > CHORD * a.f.norm().min(b.f.norm()) {
                let mid = if a.theta == 0.0 {
                    b.theta / 16.0
                } else {
                    0.5 * (a.theta + b.theta)
                };
                if pts.len() >= MAX_EVALUATIONS || mid <= a.theta || mid >= b.theta {
                    complete = false;
                    i += 1;
                    continue;
                }
                pts.insert(i + 1, self.sample(mid));
            } else {
                i += 1;
            }
        }
        if !complete {
            notes.push(format!(
                "the characteristic function could not be resolved everywhere ({} samples): not certified",
                pts.len()
            ));
        }
        (pts, complete, notes)
    }

    /// The verdict and margins (see the module documentation).
    pub fn verdict(&self) -> SampledVerdict {
        let (pts, complete, mut notes) = self.samples();
        let c = self.count(&pts, complete);
        if pts.iter().any(|s| s.loop_gain.is_nan()) {
            notes.push(
                "the loop gain is not a number at some frequencies (a product of the parameters beyond double precision): nothing here is certified; rescale the problem (another time or gain unit)"
                    .into(),
            );
        }
        if c.ratio <= 1.0 {
            notes.push(format!(
                "|f| reaches its error bound on the circle (ratio {:.3}): a closed-loop pole within the bound of |z| = 1",
                c.ratio
            ));
        }
        if c.filter_on > 0 {
            notes.push(format!(
                "{} controller filter pole(s) on |z| = 1",
                c.filter_on
            ));
        }
        if c.undamped > 0 {
            notes.push(format!(
                "{} plant pole(s) on the imaginary axis",
                c.undamped
            ));
        }
        if c.filter_out > 0 {
            notes.push(format!(
                "{} controller filter pole(s) outside |z| = 1 (counted)",
                c.filter_out
            ));
        }
        let (verdict, certified, count, winding, ratio, filter_out) = (
            c.verdict,
            c.certified,
            c.count,
            c.winding,
            c.ratio,
            c.filter_out,
        );
        let mut margins = self.margins(&pts);
        if verdict != Verdict::Stable {
            // A delay margin is a figure of a stable loop only.
            for g in &mut margins.gain {
                g.delay_margin = None;
                g.delay_margin_samples = None;
            }
            margins.delay_margin = None;
            margins.delay_margin_samples = None;
            notes.push(format!(
                "the sampled loop is {verdict}: no delay margin, and Ms is not a robustness figure of an unstable loop"
            ));
        }
        SampledVerdict {
            verdict,
            unstable_count: certified.then_some(count as u32),
            certified,
            fs: self.fs,
            implementation: self.implementation,
            winding,
            plant_unstable_poles: self.plant.unstable_poles().len(),
            controller_unstable_poles: filter_out,
            certificate_ratio: ratio,
            plant_relative_bound: pts.iter().map(|s| s.plant_relative).fold(0.0, f64::max),
            evaluations: pts.len() + margins.evaluations,
            gain_crossovers: margins.gain,
            phase_crossovers: margins.phase,
            phase_margin_deg: margins.phase_margin_deg,
            gain_margin_db: margins.gain_margin_db,
            delay_margin: margins.delay_margin,
            delay_margin_samples: margins.delay_margin_samples,
            ms: margins.ms,
            omega_ms: margins.omega_ms,
            notes,
        }
    }

    /// The verdict alone (no margins): for bisections.
    pub fn verdict_only(&self) -> Verdict {
        let (pts, complete, _) = self.samples();
        self.count(&pts, complete).verdict
    }

    /// The argument principle on the samples: winding, count, certificate.
    fn count(&self, pts: &[Sample], complete: bool) -> Count {
        let turn: f64 = pts.windows(2).map(|w| (w[1].f / w[0].f).arg()).sum();
        let winding_real = turn / PI;
        let winding = winding_real.round() as i64;
        let ratio = pts
            .iter()
            .map(|s| s.f.norm() / s.bound.max(f64::MIN_POSITIVE))
            .fold(f64::INFINITY, f64::min);
        let (filter_out, filter_on) = self.controller.filter_poles_outside();
        let undamped = self.plant.undamped_poles().len();
        let count = filter_out as i64 - winding;
        let certified = complete
            && ratio > 1.0
            && (winding_real - winding as f64).abs() < 0.05
            && count >= 0
            && filter_on == 0
            && undamped == 0;
        let verdict = match (certified, count) {
            (true, 0) => Verdict::Stable,
            (true, _) => Verdict::Unstable,
            (false, _) => Verdict::Marginal,
        };
        Count {
            verdict,
            certified,
            count,
            winding,
            ratio,
            filter_out,
            filter_on,
            undamped,
        }
    }

    fn margins(&self, pts: &[Sample]) -> MarginScan {
        let mut scan = MarginScan::default();
        let fs = self.fs;
        let lg = |t: f64| self.sample(t).loop_gain;
        // Illinois false position on a sign change of g(L(theta)), to 1e-12 relative in theta.
        let bisect = |lo: f64, hi: f64, g: &dyn Fn(C) -> f64, evals: &mut usize| {
            let (t, n) = false_position(|t| g(lg(t)), lo, hi, 1e-12, 100);
            *evals += n;
            t
        };
        let mut evals = 0;
        let usable: Vec<&Sample> = pts
            .iter()
            .filter(|s| s.theta > 0.0 && s.loop_gain.norm().is_finite())
            .collect();
        for w in usable.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (ga, gb) = (a.loop_gain.norm() - 1.0, b.loop_gain.norm() - 1.0);
            if (ga > 0.0) != (gb > 0.0) {
                let t = bisect(a.theta, b.theta, &|l: C| l.norm() - 1.0, &mut evals);
                let l = lg(t);
                let pm = 180.0 + l.arg().to_degrees();
                let pm = if pm > 180.0 { pm - 360.0 } else { pm };
                let mut wrapped = (PI + l.arg()).rem_euclid(2.0 * PI);
                if wrapped == 0.0 {
                    wrapped = 2.0 * PI;
                }
                scan.gain.push(SampledGainCrossover {
                    omega: t * fs,
                    phase_margin_deg: pm,
                    delay_margin: Some(wrapped / (t * fs)),
                    delay_margin_samples: Some(wrapped / t),
                });
            }
            let (ia, ib) = (a.loop_gain.im, b.loop_gain.im);
            // At theta = pi, L is real: that crossing is taken exactly below, not bisected.
            if b.theta < PI
                && (ia > 0.0) != (ib > 0.0)
                && (a.loop_gain.re < 0.0 || b.loop_gain.re < 0.0)
            {
                let t = bisect(a.theta, b.theta, &|l: C| l.im, &mut evals);
                let l = lg(t);
                if l.re < 0.0 {
                    scan.phase.push(SampledPhaseCrossover {
                        omega: t * fs,
                        gain_margin_db: -20.0 * l.norm().log10(),
                    });
                }
            }
        }
        // The loop reaches the negative real axis at theta = pi exactly when L(-1) < 0.
        if let Some(last) = usable.last() {
            if last.theta == PI
                && last.loop_gain.re < 0.0
                && last.loop_gain.im.abs() <= 1e-12 * last.loop_gain.norm()
            {
                scan.phase.push(SampledPhaseCrossover {
                    omega: PI * fs,
                    gain_margin_db: -20.0 * last.loop_gain.norm().log10(),
                });
            }
        }
        scan.phase_margin_deg = scan
            .gain
            .iter()
            .map(|g| g.phase_margin_deg)
            .min_by(|a, b| a.abs().total_cmp(&b.abs()));
        scan.gain_margin_db = scan
            .phase
            .iter()
            .map(|p| p.gain_margin_db)
            .min_by(|a, b| a.abs().total_cmp(&b.abs()));
        let dm = scan
            .gain
            .iter()
            .filter(|g| g.delay_margin.is_some())
            .min_by(|a, b| {
                a.delay_margin
                    .unwrap_or(0.0)
                    .total_cmp(&b.delay_margin.unwrap_or(0.0))
            });
        scan.delay_margin = dm.and_then(|g| g.delay_margin);
        scan.delay_margin_samples = dm.and_then(|g| g.delay_margin_samples);
        // Ms: the largest |1/(1+L)| on the samples, refined by golden section around it.
        let s_of = |s: &Sample| 1.0 / (1.0 + s.loop_gain).norm();
        let (mut best, mut at) = (0.0, 0.0);
        let mut idx = 0;
        for (i, s) in usable.iter().enumerate() {
            let v = s_of(s);
            if v > best {
                best = v;
                at = s.theta;
                idx = i;
            }
        }
        if !usable.is_empty() {
            let lo = usable[idx.saturating_sub(1)].theta;
            let hi = usable[(idx + 1).min(usable.len() - 1)].theta;
            let s_at = |t: f64| 1.0 / (1.0 + lg(t)).norm();
            // Golden section, one new point per step, to 1e-9 relative in theta (the peak's
            // value is then exact to ~1e-18 relative: it is flat there).
            let (t, n) = golden_max(s_at, lo, hi, |a, b| b - a > 1e-9 * b);
            evals += n;
            let v = s_at(t);
            if v > best {
                best = v;
                at = t;
            }
        }
        // No usable sample, or a loop gain that is not a number (parameters beyond double
        // precision): Ms is unknown (NaN, null in JSON), never the 0 of an empty maximum.
        if usable.is_empty() || usable.iter().any(|s| s_of(s).is_nan()) {
            (best, at) = (f64::NAN, f64::NAN);
        }
        scan.ms = best;
        scan.omega_ms = at * fs;
        scan.evaluations = evals;
        scan
    }
}

/// What [`SampledLoop::count`] finds.
struct Count {
    verdict: Verdict,
    certified: bool,
    count: i64,
    winding: i64,
    ratio: f64,
    filter_out: usize,
    filter_on: usize,
    undamped: usize,
}

#[derive(Debug, Default)]
struct MarginScan {
    gain: Vec<SampledGainCrossover>,
    phase: Vec<SampledPhaseCrossover>,
    phase_margin_deg: Option<f64>,
    gain_margin_db: Option<f64>,
    delay_margin: Option<f64>,
    delay_margin_samples: Option<f64>,
    ms: f64,
    omega_ms: f64,
    evaluations: usize,
}

/// The parameter a sampled limit is searched along.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitParameter {
    /// The observer bandwidth (`beta1 = 2 omega_o`, `beta2 = omega_o^2`).
    OmegaO,
    /// The proportional gain `K`.
    K,
}

impl LimitParameter {
    /// The printed name.
    pub fn name(self) -> &'static str {
        match self {
            LimitParameter::OmegaO => "omega_o",
            LimitParameter::K => "K",
        }
    }

    fn apply(self, p: &Params, omega_o: f64, value: f64) -> Params {
        match self {
            LimitParameter::OmegaO => Params::with_omega_o(p.a0, p.b0, p.b, p.k, value),
            LimitParameter::K => Params::with_omega_o(p.a0, p.b0, p.b, value, omega_o),
        }
    }
}

/// Where the certified sampled verdict stops being stable along one parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CertifiedLimit {
    /// The parameter.
    pub parameter: LimitParameter,
    /// Sampling rate (Hz).
    pub fs: f64,
    /// The controller analysed.
    pub implementation: Implementation,
    /// Largest value found stable (`None`: the first scanned value was not).
    pub last_stable: Option<f64>,
    /// Smallest value found not stable after it (`None`: stable over the whole range).
    pub first_unstable: Option<f64>,
    /// The verdict at `first_unstable`.
    pub verdict_beyond: Option<Verdict>,
    /// Verdicts evaluated.
    pub evaluations: usize,
}

/// Scan `parameter` over `points` log-spaced values in `[lo, hi]` (the other parameters from
/// `base`; `omega_o` is taken from `base.params.beta1 / 2` when `K` is searched), find the first
/// value whose sampled verdict is not stable, and bisect geometrically to `rel_tol`.
pub fn certified_limit(
    base: &SimConfig,
    imp: Implementation,
    parameter: LimitParameter,
    (lo, hi): (f64, f64),
    points: usize,
    rel_tol: f64,
) -> Result<CertifiedLimit> {
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
        return Err(Error::invalid("range", format!("{lo}:{hi}"), "0 < lo < hi"));
    }
    if points < 2 {
        return Err(Error::invalid("points", points, "at least 2"));
    }
    if !(rel_tol > 0.0 && rel_tol < 1.0) {
        return Err(Error::invalid("rel_tol", rel_tol, "0 < rel_tol < 1"));
    }
    let plant = ZohPlant::new(&base.plant, base.mu, &base.params, base.fs)?;
    let omega_o = base.params.beta1 / 2.0;
    let mut evaluations = 0;
    let mut at = |value: f64| -> Result<Verdict> {
        let mut cfg = base.clone();
        cfg.params = parameter.apply(&base.params, omega_o, value);
        evaluations += 1;
        Ok(SampledLoop::with_plant(plant.clone(), &cfg, imp)?.verdict_only())
    };
    let mut last_stable = None;
    let mut first_unstable = None;
    let mut verdict_beyond = None;
    for v in log_space(lo, hi, points) {
        let verdict = at(v)?;
        if verdict != Verdict::Stable {
            first_unstable = Some(v);
            verdict_beyond = Some(verdict);
            break;
        }
        last_stable = Some(v);
    }
    if let (Some(mut a), Some(mut b)) = (last_stable, first_unstable) {
        while b / a > 1.0 + rel_tol {
            let mid = (a * b).sqrt();
            let verdict = at(mid)?;
            if verdict == Verdict::Stable {
                a = mid;
            } else {
                b = mid;
                verdict_beyond = Some(verdict);
            }
        }
        last_stable = Some(a);
        first_unstable = Some(b);
    }
    Ok(CertifiedLimit {
        parameter,
        fs: base.fs,
        implementation: imp,
        last_stable,
        first_unstable,
        verdict_beyond,
        evaluations,
    })
}
