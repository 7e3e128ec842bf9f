//! Robustness figures of the loop broken at the plant input: gain, phase and delay margins at
//! every crossing, peak sensitivities `Ms`, `Mt`, closed-loop bandwidth and the feedback's
//! high-frequency (noise) gain.
//!
//! **The loop.** With `u = -H y + (terms in v)` the loop gain is `L = G H`, and the
//! characteristic function is `P_0 (1 + L)`: `L(j omega) = e^{-j omega tau} P_1(w) / P_0(w)` on
//! the ray `w = omega^(1/q) e^{j pi/(2q)}` (principal branch), with `P_0` the terms of the plant's
//! denominator and `P_1` those of its numerator in the characteristic function
//! ([`CharPoly::with_plant_split`]). `S = 1/(1 + L)`, `T = L/(1 + L)`.
//!
//! **Crossings.** Gain crossovers (`|L| = 1`) are the positive roots of the real polynomial
//! `|P_0|^2 - |P_1|^2` in `t = omega^(1/q)` (the delay does not change `|L|`), found as certified
//! companion roots and refined by bisection ([`super::delay::delay_crossings`]). Phase crossovers
//! (`L` real and negative) without delay are the positive roots of `Im(P_1 conj P_0)`, a real
//! polynomial in `t`, found the same way; with a delay, `g(t) = Im(e^{-j tau t^q} P_1 conj P_0)` is
//! scanned by certified steps (`analysis::phase_scan`: monotone phase, Taylor model, Lipschitz
//! bounds), each root refined to rounding.
//! Phase crossovers where `|L| < 1e-3` (gain margins above 60 dB) are not listed: with a delay
//! they repeat every `2 pi / tau` rad/s for ever.
//!
//! **Conventions** (python-control's `stability_margins`): phase margin `PM = 180 + arg L` in
//! degrees, wrapped to `(-180, 180]`; gain margin `GM = 1/|L|` at a phase crossover (dB:
//! `-20 log10 |L|`); the summary values are those nearest to instability (smallest `|PM|`,
//! `|log GM|`); `sm = 1/Ms`. The delay margin of a crossover is `PM'/omega_c` with `PM'` the phase
//! margin taken in `(0, 2 pi]`: the extra input delay that puts a root on the axis there; the
//! loop's delay margin is the smallest over its crossovers (for a stable loop).
//!
//! **Peaks** `Ms = sup |S|`, `Mt = sup |T|` on a logarithmic grid (100 points per decade over the
//! band two decades beyond every crossing and characteristic frequency), each local maximum refined
//! by golden section to `1e-10` relative in `omega`; the limits at `omega -> 0` and `omega -> inf`
//! are included and said so (`omega_ms = null`). This part is a refined scan, not a proof.

use super::delay::{delay_crossings, delay_verdict, real_positive_roots};
use super::frequency::{
    characteristic_frequencies, transfer_function, transfer_function_on, CompiledTf, Object,
};
use super::phase_scan::{delayed_phase_roots, Ray, ScanCut};
use super::stability::{analyze_with, Verdict};
use crate::error::{Error, Result};
use crate::math::branch::quarter_turn_polar;
use crate::math::grid::{log_space, sign_change, Midpoint};
use crate::math::roots::Method;
use crate::math::wpoly::SparsePoly;
use crate::model::{CharPoly, Controller, Params, Plant, TransferFunction};
use num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::PI;

type C = Complex64;

pub use super::phase_scan::{
    MAX_DELAYED_PHASE_CROSSOVERS, MAX_SCAN_STEPS, MIN_PHASE_CROSSOVER_GAIN,
};
/// Grid density of the peak scan (points per decade).
pub const PEAK_POINTS_PER_DECADE: usize = 100;

/// A frequency where `|L(j omega)| = 1`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GainCrossover {
    /// Frequency (rad/s).
    pub omega: f64,
    /// `180 + arg L` in `(-180, 180]` degrees.
    pub phase_margin_deg: f64,
    /// Extra input delay that puts a root at `j omega` (s), `PM' / omega` with `PM'` in `(0, 2 pi]`:
    /// a margin only of a stable loop, `None` when the closed loop is not stable.
    pub delay_margin: Option<f64>,
}

/// A frequency where `L(j omega)` is real and negative.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PhaseCrossover {
    /// Frequency (rad/s).
    pub omega: f64,
    /// `-20 log10 |L|` (dB): the gain factor `1/|L|` that puts a root at `j omega`.
    pub gain_margin_db: f64,
}

/// Every robustness figure of one loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Margins {
    /// The closed loop's verdict (with its delay).
    pub verdict: Verdict,
    /// Every gain crossover, by frequency.
    pub gain_crossovers: Vec<GainCrossover>,
    /// Every phase crossover with `|L| >= 1e-3` (gain margin up to 60 dB), by frequency.
    pub phase_crossovers: Vec<PhaseCrossover>,
    /// Gain margin nearest to instability (linear factor, `1/|L|`), `None` without phase crossover
    /// or when withheld (see [`Margins::gain_margin_withheld`]).
    pub gm: Option<f64>,
    /// The same in dB.
    pub gain_margin_db: Option<f64>,
    /// Its phase crossover frequency (rad/s).
    pub wpc: Option<f64>,
    /// Phase margin nearest to instability (degrees), `None` without gain crossover.
    pub phase_margin_deg: Option<f64>,
    /// Its gain crossover frequency (rad/s).
    pub wgc: Option<f64>,
    /// The loop's delay margin (s): the smallest over its crossovers; `None` when the loop is not
    /// stable or `|L| < 1` everywhere (any delay is tolerated).
    pub delay_margin: Option<f64>,
    /// Peak sensitivity `sup |1/(1 + L)|`.
    pub ms: f64,
    /// Where it is reached (`None`: approached as omega -> 0 or infinity).
    pub omega_ms: Option<f64>,
    /// Stability margin `1/Ms`, the distance of `L` from -1.
    pub sm: f64,
    /// Peak complementary sensitivity `sup |L/(1 + L)|`.
    pub mt: f64,
    /// Where it is reached (`None`: at a limit).
    pub omega_mt: Option<f64>,
    /// Closed-loop bandwidth of `V -> Y`: the lowest frequency where `|Y/V|` falls `3 dB` below
    /// its low-frequency value (rad/s), `None` if it never does on the scanned band.
    pub bandwidth: Option<f64>,
    /// `|U/Y|` of the feedback as omega -> infinity (how much sensor noise reaches `u`).
    pub noise_gain_hf: f64,
    /// `|U/Y|` at the Nyquist frequency `pi fs` of a given sampling rate.
    pub noise_gain_nyquist: Option<f64>,
    /// Why `gm`, `gain_margin_db` and `wpc` are `None` although the loop may have phase
    /// crossovers: a delayed scan stopped (crossover or step budget) below a frequency where a
    /// nearer crossover could still be. `None` (and absent from JSON) when the figures are whole.
    /// A withheld gain margin is unknown, not infinite: limits on it are not met.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gain_margin_withheld: Option<String>,
    /// Remarks.
    pub notes: Vec<String>,
}

/// The margins of `controller` at `order`, `params` on `plant`, with `fs` for the Nyquist noise
/// gain.
///
/// ```
/// use foadrc::analysis::margins::margins;
/// use foadrc::model::Plant;
/// use foadrc::{Controller, Order, Params};
/// let m = margins(Controller::Ifadrc, Order::parse("0.8").unwrap(), &Params::paper(), &Plant::paper(), Some(8000.0)).unwrap();
/// assert!(m.phase_margin_deg.unwrap() > 30.0 && m.ms < 2.0);
/// let dm = m.delay_margin.unwrap(); // about 0.7 ms, the critical delay of `stability --delay`
/// assert!((dm - 6.997026804820851e-4).abs() < 1e-12);
/// ```
pub fn margins(
    controller: Controller,
    order: crate::math::order::Order,
    params: &Params,
    plant: &Plant,
    fs: Option<f64>,
) -> Result<Margins> {
    MarginSolver::new(controller, order, plant)?.margins(params, fs)
}

/// The symbolic part of [`margins`] done once: the split characteristic function and the
/// closed-loop and feedback transfer functions of one controller, order and plant. Sweeps and
/// `tune` keep one per thread and call [`MarginSolver::margins`] for every parameter point.
///
/// ```
/// use foadrc::analysis::margins::MarginSolver;
/// use foadrc::model::Plant;
/// use foadrc::{Controller, Order, Params};
/// let solver = MarginSolver::new(Controller::Iadrc, Order::parse("0.8").unwrap(), &Plant::paper()).unwrap();
/// for k in [50.0, 150.0, 300.0] {
///     let m = solver.margins(&Params::with_omega_o(10.0, 1.0, 1.0, k, 400.0), None).unwrap();
///     assert!(m.ms > 1.0);
/// }
/// ```
#[derive(Debug, Clone)]
pub struct MarginSolver {
    order: crate::math::order::Order,
    plant: Plant,
    charpoly: CharPoly,
    closed_loop: TransferFunction,
    feedback: TransferFunction,
}

impl MarginSolver {
    /// Derive the loop of `controller` at `order` on `plant` (and its delay).
    pub fn new(
        controller: Controller,
        order: crate::math::order::Order,
        plant: &Plant,
    ) -> Result<MarginSolver> {
        Ok(MarginSolver {
            order,
            plant: plant.clone(),
            charpoly: CharPoly::with_plant_split(controller, order, plant, u32::MAX)?,
            closed_loop: transfer_function_on(controller, Object::ClosedLoop, plant)?,
            feedback: transfer_function(controller, Object::Feedback)?,
        })
    }

    /// Every figure at `params`, with `fs` for the Nyquist noise gain (see [`Margins`]).
    pub fn margins(&self, params: &Params, fs: Option<f64>) -> Result<Margins> {
        params.validate()?;
        if let Some(f) = fs {
            if !(f.is_finite() && f > 0.0) {
                return Err(Error::invalid("fs", f, "a sampling rate > 0 (Hz)"));
            }
        }
        let (order, plant, cp) = (self.order, &self.plant, &self.charpoly);
        let (p0, p1) = cp
            .numeric_parts(params)
            .ok_or_else(|| Error::System("a split characteristic function without parts".into()))?;
        if p1.is_empty() {
            return Err(Error::Numerical(
                "the loop gain vanishes identically (no feedback through the plant)".into(),
            ));
        }
        let q = cp.q;
        let tau = plant.delay;
        let mut notes = Vec::new();
        let ray = Ray::new(&p0, &p1, q, tau);
        let verdict = if tau > 0.0 {
            let mut v = delay_verdict(&p0, &p1, q, tau)?;
            v.withdraw_if(cp.precision_loss(params));
            if v.verdict == Verdict::Marginal {
                notes.extend(v.notes);
            }
            v.verdict
        } else {
            // The split polynomial's delay-free form is P_0 + P_1: no second derivation; the
            // route in s where the roots in w are refused or of high degree.
            let method = super::s_route::auto_method(cp, Method::Sparse);
            analyze_with(cp, params, method)?.verdict
        };
        // Gain crossovers: |L| = 1 (the delay only rotates L).
        let mut gain_crossovers = Vec::new();
        for c in delay_crossings(&p0, &p1, q)? {
            let l = ray.loop_gain(c.omega);
            let pm = wrap_deg(180.0 + l.arg().to_degrees());
            let mut pm_positive = (PI + l.arg()).rem_euclid(2.0 * PI);
            if pm_positive == 0.0 {
                pm_positive = 2.0 * PI;
            }
            gain_crossovers.push(GainCrossover {
                omega: c.omega,
                phase_margin_deg: pm,
                delay_margin: (verdict == Verdict::Stable).then_some(pm_positive / c.omega),
            });
        }
        let mut cut = None;
        let phase_crossovers = phase_crossovers(&ray, &mut notes, &mut cut)?;
        let nearest_pm = gain_crossovers.iter().min_by(|a, b| {
            a.phase_margin_deg
                .abs()
                .total_cmp(&b.phase_margin_deg.abs())
        });
        let (nearest_gm, gain_margin_withheld) = nearest_gain_margin(&phase_crossovers, cut);
        notes.extend(gain_margin_withheld.clone());
        let delay_margin = if verdict == Verdict::Stable {
            gain_crossovers
                .iter()
                .filter_map(|c| c.delay_margin)
                .min_by(f64::total_cmp)
        } else {
            notes.push(format!(
                "the closed loop is {verdict}: no delay margin, and Ms is not a robustness figure of an unstable loop"
            ));
            None
        };
        if verdict == Verdict::Stable && gain_crossovers.is_empty() {
            notes.push("|L(j omega)| < 1 at every frequency: any input delay is tolerated".into());
        }
        let band = band(
            &ray,
            params,
            &gain_crossovers,
            &phase_crossovers,
            order.value(),
        );
        let closed = CompiledTf::with_plant(&self.closed_loop, order.value(), params, plant);
        let (s_inf, t_inf) = limits_at_infinity(&p0, &p1, tau)?;
        // The band in t = omega^(1/q) is geometric too: one power, then products.
        let ratio = (band[1] / band[0]).powf(1.0 / q as f64);
        let mut t = band[0].powf(1.0 / q as f64);
        let gains: Vec<C> = band
            .iter()
            .map(|&w| {
                let l = ray.loop_gain_at(t, w);
                t *= ratio;
                l
            })
            .collect();
        let (ms, omega_ms) = peak(&ray, &band, &gains, s_inf, sensitivity_squared);
        let (mt, omega_mt) = peak(&ray, &band, &gains, t_inf, complementary_squared);
        let feedback = CompiledTf::new(&self.feedback, order.value(), params);
        let noise_gain_hf = feedback.high_frequency_gain();
        let noise_gain_nyquist = fs.map(|f| feedback.at(PI * f).norm());
        Ok(Margins {
            verdict,
            gm: nearest_gm.map(|c| 10f64.powf(c.gain_margin_db / 20.0)),
            gain_margin_db: nearest_gm.map(|c| c.gain_margin_db),
            wpc: nearest_gm.map(|c| c.omega),
            phase_margin_deg: nearest_pm.map(|c| c.phase_margin_deg),
            wgc: nearest_pm.map(|c| c.omega),
            delay_margin,
            ms,
            omega_ms,
            sm: 1.0 / ms,
            mt,
            omega_mt,
            bandwidth: bandwidth(|w| closed.at(w).norm(), &band),
            noise_gain_hf,
            noise_gain_nyquist,
            gain_crossovers,
            phase_crossovers,
            gain_margin_withheld,
            notes,
        })
    }
}

/// The phase crossover whose gain margin is nearest to instability (smallest `|GM dB|`). After a
/// cut scan it is given only when no crossover beyond the cut can be nearer: `|L| <= U < 1` there
/// means `|GM dB| >= -20 log10 U`; otherwise it is withheld, with the reason.
fn nearest_gain_margin(
    crossovers: &[PhaseCrossover],
    cut: Option<ScanCut>,
) -> (Option<&PhaseCrossover>, Option<String>) {
    let nearest = crossovers
        .iter()
        .min_by(|a, b| a.gain_margin_db.abs().total_cmp(&b.gain_margin_db.abs()));
    let Some(cut) = cut else {
        return (nearest, None);
    };
    let beyond_db = -20.0 * cut.gain_beyond.log10();
    match nearest {
        Some(c) if cut.gain_beyond < 1.0 && c.gain_margin_db.abs() <= beyond_db => (Some(c), None),
        _ => (
            None,
            Some(format!(
                "gain margin withheld: the phase-crossover scan stopped at omega = {:.6e} rad/s, and a crossover beyond it could be nearer to instability (|L| <= {:.4e} there)",
                cut.omega, cut.gain_beyond
            )),
        ),
    }
}

/// `lim |S|` and `lim |T|` as omega -> infinity. A strictly proper loop has `L -> 0` (1 and 0);
/// a biproper one `L -> b_n / a_n` (the leading coefficients; real on the ray), and with a delay
/// that limit keeps turning, so the suprema are `1/(1 - |L|)` and `|L|/(1 - |L|)`.
fn limits_at_infinity(p0: &SparsePoly, p1: &SparsePoly, tau: f64) -> Result<(f64, f64)> {
    let (n0, n1) = (p0.degree(), p1.degree());
    if n1 < n0 {
        return Ok((1.0, 0.0));
    }
    if n1 > n0 {
        return Err(Error::Numerical(format!(
            "the loop gain grows without bound (degree {n1} over {n0} in w): an improper plant has no margins"
        )));
    }
    let l = p1.coefficient(n1) / p0.coefficient(n0);
    if tau > 0.0 {
        let m = l.abs();
        if m >= 1.0 {
            return Ok((f64::INFINITY, f64::INFINITY));
        }
        return Ok((1.0 / (1.0 - m), m / (1.0 - m)));
    }
    Ok((1.0 / (1.0 + l).abs(), (l / (1.0 + l)).abs()))
}

fn wrap_deg(a: f64) -> f64 {
    let mut a = a.rem_euclid(360.0);
    if a > 180.0 {
        a -= 360.0;
    }
    a
}

/// `P_1(w) conj(P_0(w))` on the ray as a polynomial in `t`: complex coefficients by power.
fn cross_product(ray: &Ray) -> Vec<(u32, C, f64)> {
    let mut out: std::collections::BTreeMap<u32, (C, f64)> = Default::default();
    for ((j, b), mb) in ray.p1.terms().zip(ray.p1.magnitudes()) {
        for ((k, a), ma) in ray.p0.terms().zip(ray.p0.magnitudes()) {
            let e = out.entry(j + k).or_insert((C::new(0.0, 0.0), 0.0));
            e.0 += quarter_turn_polar(j as i64 - k as i64, ray.q) * (b * a);
            e.1 += mb * ma;
        }
    }
    out.into_iter().map(|(e, (c, m))| (e, c, m)).collect()
}

/// Every phase crossover with `|L| >= MIN_PHASE_CROSSOVER_GAIN`; `cut` says where a delayed
/// scan stopped early.
fn phase_crossovers(
    ray: &Ray,
    notes: &mut Vec<String>,
    cut: &mut Option<ScanCut>,
) -> Result<Vec<PhaseCrossover>> {
    let candidates: Vec<f64> = if ray.tau == 0.0 {
        // Im(P_1 conj P_0) is a real polynomial in t: its positive roots, refined on the direct
        // evaluation (the expanded coefficients cancel at large t).
        let f = cross_product(ray);
        let g = SparsePoly::with_magnitudes(
            f.iter()
                .filter(|(_, c, _)| c.im != 0.0)
                .map(|&(e, c, m)| (e, c.im, m)),
        );
        if g.is_empty() {
            vec![]
        } else {
            real_positive_roots(&g, |t| ray.rotated_cross(t).im)
        }
    } else {
        let (roots, stopped) = delayed_phase_roots(ray)?;
        if let Some(c) = stopped {
            notes.push(format!(
                "phase crossovers listed up to omega = {:.6e} rad/s only (with the delay they repeat every 2 pi / tau; the scan stops after {MAX_DELAYED_PHASE_CROSSOVERS} crossovers or {MAX_SCAN_STEPS} steps); beyond it |L| <= {:.4e}",
                c.omega, c.gain_beyond
            ));
        }
        *cut = stopped;
        roots
    };
    let mut out: Vec<PhaseCrossover> = candidates
        .into_iter()
        .map(|t| t.powi(ray.q as i32))
        .filter_map(|omega| {
            let l = ray.loop_gain(omega);
            (l.re < 0.0 && l.norm() >= MIN_PHASE_CROSSOVER_GAIN).then(|| PhaseCrossover {
                omega,
                gain_margin_db: -20.0 * l.norm().log10(),
            })
        })
        .collect();
    out.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    out.dedup_by(|a, b| (a.omega - b.omega).abs() <= 1e-9 * b.omega);
    Ok(out)
}

/// The band of the peak and bandwidth scans: two decades beyond every crossing and the loop's
/// characteristic frequencies.
fn band(
    ray: &Ray,
    params: &Params,
    gc: &[GainCrossover],
    pc: &[PhaseCrossover],
    mu: f64,
) -> Vec<f64> {
    let mut freqs: Vec<f64> = gc
        .iter()
        .map(|c| c.omega)
        .chain(pc.iter().map(|c| c.omega))
        .collect();
    freqs.extend(characteristic_frequencies(params, mu));
    if ray.tau > 0.0 {
        freqs.push(1.0 / ray.tau);
    }
    freqs.retain(|f| f.is_finite() && *f > 0.0);
    let lo = freqs
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min)
        .max(1e-12);
    let hi = freqs.iter().cloned().fold(0.0, f64::max).max(lo * 10.0);
    let (lo, hi) = (lo / 100.0, hi * 100.0);
    let n = ((hi / lo).log10() * PEAK_POINTS_PER_DECADE as f64).ceil() as usize + 1;
    log_space(lo, hi, n.max(2))
}

/// `sup sqrt(f(L(j omega)))` (`f` a squared magnitude) over the band, refined around each local maximum; the value at the
/// band's low end and `at_infinity` (the limit or supremum as omega -> infinity, see
/// [`limits_at_infinity`]) included, with no frequency.
fn peak(
    ray: &Ray,
    band: &[f64],
    gains: &[C],
    at_infinity: f64,
    f: impl Fn(C) -> f64,
) -> (f64, Option<f64>) {
    let values: Vec<f64> = gains.iter().map(|&l| f(l)).collect();
    let mut best = (values[0].max(at_infinity * at_infinity), None);
    for i in 1..values.len() - 1 {
        if values[i] >= values[i - 1] && values[i] >= values[i + 1] {
            let (w, v) = golden_max(|w| f(ray.loop_gain(w)), band[i - 1], band[i + 1]);
            if v > best.0 {
                best = (v, Some(w));
            }
        }
    }
    (best.0.sqrt(), best.1)
}

/// `|1/(1 + L)|^2` (squares: no `hypot` in the scans).
fn sensitivity_squared(l: C) -> f64 {
    1.0 / (C::new(1.0, 0.0) + l).norm_sqr()
}

/// `|L/(1 + L)|^2`.
fn complementary_squared(l: C) -> f64 {
    l.norm_sqr() / (C::new(1.0, 0.0) + l).norm_sqr()
}

/// Golden-section search for the maximum of a unimodal `f` on `[a, b]` (log scale), to `1e-10`.
fn golden_max(f: impl Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let (m, _) =
        crate::math::grid::golden_max(|x| f(x.exp()), a.ln(), b.ln(), |a, b| (b - a).abs() > 1e-10);
    let w = m.exp();
    (w, f(w))
}

/// The lowest frequency where `|Y/V|` is 3 dB below its value at the band's low end.
fn bandwidth(gain: impl Fn(f64) -> f64, band: &[f64]) -> Option<f64> {
    let level = gain(band[0]) / 2f64.sqrt();
    let below = |w: f64| gain(w) - level;
    (1..band.len())
        .find(|&k| below(band[k]) < 0.0)
        .map(|k| sign_change(below, band[k - 1], band[k], Midpoint::Geometric))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crossover(omega: f64, gain_margin_db: f64) -> PhaseCrossover {
        PhaseCrossover {
            omega,
            gain_margin_db,
        }
    }

    #[test]
    fn a_cut_scan_gives_its_gain_margin_only_when_nothing_beyond_can_be_nearer() {
        let found = [crossover(3.9, 23.0), crossover(21.5, 30.4)];
        let (best, why) = nearest_gain_margin(&found, None);
        assert_eq!((best.unwrap().omega, why), (3.9, None));
        // |L| <= 1e-2 beyond the cut: every crossover there has GM >= 40 dB > 23 dB.
        let cut = |gain_beyond| ScanCut {
            omega: 1500.0,
            gain_beyond,
        };
        let (best, why) = nearest_gain_margin(&found, Some(cut(1e-2)));
        assert_eq!((best.unwrap().omega, why), (3.9, None));
        // |L| <= 0.1 beyond: a crossover at 20 dB could be there.
        for beyond in [0.1, 1.0, f64::INFINITY] {
            let (best, why) = nearest_gain_margin(&found, Some(cut(beyond)));
            assert!(best.is_none());
            assert!(why.unwrap().contains("withheld"));
        }
        let (best, why) = nearest_gain_margin(&[], Some(cut(1e-2)));
        assert!(best.is_none() && why.is_some());
    }
}
