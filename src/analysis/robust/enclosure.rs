//! The characteristic function `f(j omega; theta) = D A + e^{-j omega tau} N B` of a loop whose
//! plant has uncertain parameters, compiled once and evaluated two ways: as a rigorous complex
//! interval over a cell (an interval of `omega` times a box of `theta`), and as a point value.
//!
//! `det M` of the loop with the formal plant row is linear in the plant's `D` and `N`
//! (`det M = D A + N B`, [`crate::model::charpoly`]); `A` and `B` are polynomials in `s` and
//! `r = s^mu` (the observer's order, as the point verdict's `p/q`) with coefficients in the
//! controller's `b, K, beta1, beta2`. `D` and `N` are the plant template's sums
//! `c * [a0|b0] * prod(named) * s^e` with `e` fixed, `mu` or a named (uncertain) exponent.
//!
//! On `s = j omega`, `s^e = omega^e e^{j pi e/2}` (principal branch): the magnitude is monotone
//! in `omega` and in `e`, the angle is `pi e / 2`, so the enclosure of each power is the
//! magnitude interval times the angle's cosine and sine intervals
//! ([`crate::math::interval`]); everything else is interval `+` and `*`.

use crate::math::interval::{down, up, CInterval, Interval};
use crate::math::symbolic::Var;
use crate::model::plant::{PlantParameter, PlantTemplate, TemplatePower};
use crate::model::{Controller, Params, Plant};
use num_complex::Complex64;

/// Where a value comes from: a fixed number or an uncertain dimension of the box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Source {
    Fixed(f64),
    Dim(usize),
}

impl Source {
    fn interval(self, theta: &[Interval]) -> Interval {
        match self {
            Source::Fixed(x) => Interval::point(x),
            Source::Dim(i) => theta[i],
        }
    }

    fn value(self, theta: &[f64]) -> f64 {
        match self {
            Source::Fixed(x) => x,
            Source::Dim(i) => theta[i],
        }
    }
}

/// An exponent of `s`: fixed (its enclosure and the enclosures of its angle's cosine and sine
/// precomputed) or an uncertain dimension.
#[derive(Debug, Clone, Copy)]
pub(super) enum Exponent {
    Fixed {
        value: f64,
        enclosure: Interval,
        cos: Interval,
        sin: Interval,
    },
    Dim(usize),
}

impl Exponent {
    /// `num / den` enclosed: the division is correctly rounded, so the exact value lies
    /// within one ulp of the double.
    fn rational(num: f64, den: f64) -> Exponent {
        let value = num / den;
        let enclosure = if num == 0.0 {
            Interval::point(0.0)
        } else {
            Interval::new(down(value), up(value))
        };
        let angle = enclosure * half_pi();
        Exponent::Fixed {
            value,
            enclosure,
            cos: angle.cos(),
            sin: angle.sin(),
        }
    }

    fn value(self, theta: &[f64]) -> f64 {
        match self {
            Exponent::Fixed { value, .. } => value,
            Exponent::Dim(i) => theta[i],
        }
    }

    fn hi(self, theta: &[Interval]) -> f64 {
        match self {
            Exponent::Fixed { enclosure, .. } => enclosure.hi,
            Exponent::Dim(i) => theta[i].hi,
        }
    }

    fn lo(self, theta: &[Interval]) -> f64 {
        match self {
            Exponent::Fixed { enclosure, .. } => enclosure.lo,
            Exponent::Dim(i) => theta[i].lo,
        }
    }

    /// `(j omega)^e` over `omega` (non-negative) and the box.
    fn jw_pow(self, omega: Interval, theta: &[Interval]) -> CInterval {
        match self {
            Exponent::Fixed {
                enclosure,
                cos,
                sin,
                ..
            } => {
                if enclosure.hi == 0.0 {
                    return CInterval::real(Interval::point(1.0));
                }
                let m = enclosure.pow_of(omega);
                CInterval::new(m * cos, m * sin)
            }
            Exponent::Dim(i) => {
                let e = theta[i];
                CInterval::polar(e.pow_of(omega), e * half_pi())
            }
        }
    }
}

fn half_pi() -> Interval {
    let h = std::f64::consts::FRAC_PI_2;
    Interval::new(down(h), up(h))
}

/// `(j omega)^e` at a point (principal branch; `0^0 = 1`).
fn jw_pow_point(omega: f64, e: f64) -> Complex64 {
    if e == 0.0 {
        return Complex64::new(1.0, 0.0);
    }
    Complex64::from_polar(omega.powf(e), std::f64::consts::FRAC_PI_2 * e)
}

/// One plant term.
#[derive(Debug, Clone)]
pub(super) struct PlantPart {
    coefficient: f64,
    factors: Vec<Source>,
    pub(super) exponent: Exponent,
}

/// One power of `s` in the controller's `A` or `B`, its coefficient a polynomial in
/// `b, K, beta1, beta2`.
#[derive(Debug, Clone)]
pub(super) struct ControllerPart {
    pub(super) exponent: Exponent,
    /// `(coefficient, exponents of b, K, beta1, beta2)`.
    monomials: Vec<(f64, [u8; 4])>,
}

/// The compiled characteristic function.
#[derive(Debug, Clone)]
pub(super) struct Compiled {
    pub(super) den: Vec<PlantPart>,
    pub(super) num: Vec<PlantPart>,
    pub(super) a: Vec<ControllerPart>,
    pub(super) b: Vec<ControllerPart>,
    b_source: Source,
    k: f64,
    beta1: f64,
    beta2: f64,
    delay: Source,
    /// A rotation `e^{j phi}` of the loop (the phase-margin proof's extra dimension; fixed 0
    /// otherwise).
    rotation: Source,
}

/// The parts of `f` on a cell: `f = d a + e n b`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Parts {
    pub(super) d: CInterval,
    pub(super) a: CInterval,
    pub(super) n: CInterval,
    pub(super) b: CInterval,
    pub(super) e: CInterval,
}

impl Parts {
    /// The enclosure of `f`.
    pub(super) fn f(&self) -> CInterval {
        self.d * self.a + self.e * (self.n * self.b)
    }

    /// The enclosure of `D A`, the numerator of the sensitivity `S = D A / f`.
    pub(super) fn da(&self) -> CInterval {
        self.d * self.a
    }
}

/// What feeds the compilation: which dimension each uncertain quantity is.
#[derive(Debug, Clone, Default)]
pub(super) struct DimMap {
    pub(super) a0: Option<usize>,
    pub(super) b0: Option<usize>,
    pub(super) b: Option<usize>,
    pub(super) delay: Option<usize>,
    /// The rotation `phi` of the loop, `f = D A + e^{j phi} e^{-s tau} N B` (phase-margin
    /// proofs only).
    pub(super) rotation: Option<usize>,
    /// Per named parameter of the template (its index there).
    pub(super) named: Vec<Option<usize>>,
}

impl Compiled {
    /// Compile for `controller` with observer order `p/q`, the plant template with nominal
    /// `values` (named parameters not in the box), nominal `params` and `delay`.
    pub(super) fn new(
        controller: Controller,
        (p, q): (u32, u32),
        template: &PlantTemplate,
        named_values: &[f64],
        params: &Params,
        delay: f64,
        dims: &DimMap,
    ) -> Compiled {
        let fixed_or =
            |dim: Option<usize>, v: f64| dim.map(Source::Dim).unwrap_or(Source::Fixed(v));
        let mu = Exponent::rational(p as f64, q as f64);
        let plant_side = |terms: &[crate::model::plant::TemplateTerm]| -> Vec<PlantPart> {
            terms
                .iter()
                .map(|t| {
                    let mut factors: Vec<Source> = t
                        .factors
                        .iter()
                        .map(|&i| fixed_or(dims.named[i], named_values[i]))
                        .collect();
                    match t.parameter {
                        Some(PlantParameter::A0) => factors.push(fixed_or(dims.a0, params.a0)),
                        Some(PlantParameter::B0) => factors.push(fixed_or(dims.b0, params.b0)),
                        None => {}
                    }
                    let exponent = match t.power {
                        TemplatePower::Fixed(crate::model::Power::Mu) => mu,
                        TemplatePower::Fixed(crate::model::Power::Rational { num, den }) => {
                            Exponent::rational(num as f64, den as f64)
                        }
                        TemplatePower::Named(i) => match dims.named[i] {
                            Some(d) => Exponent::Dim(d),
                            None => {
                                let power = crate::model::plant::exponent_value(named_values[i])
                                    .expect("the nominal plant instantiated");
                                match power {
                                    crate::model::Power::Rational { num, den } => {
                                        Exponent::rational(num as f64, den as f64)
                                    }
                                    crate::model::Power::Mu => mu,
                                }
                            }
                        },
                    };
                    PlantPart {
                        coefficient: t.coefficient,
                        factors,
                        exponent,
                    }
                })
                .collect()
        };
        // det M with the formal plant row, grouped by (s, r, D, N) powers; the coefficient
        // polynomials hold only b, K, beta1, beta2.
        let in_s = crate::model::loops::closed_loop_with(controller, Plant::formal_equation())
            .characteristic();
        let mut a: std::collections::BTreeMap<u64, Vec<(f64, [u8; 4])>> = Default::default();
        let mut b = a.clone();
        for (key, poly) in in_s.by_operator_and_plant() {
            let [es, er, ed, en] = key;
            let slot = match (ed, en) {
                (1, 0) => &mut a,
                (0, 1) => &mut b,
                _ => unreachable!("det M is linear in the plant row"),
            };
            // Exponent i + j p / q as the exact rational (i q + j p) / q.
            let exp_num = es as u64 * q as u64 + er as u64 * p as u64;
            for (m, &c) in poly.terms() {
                let e = [
                    m[Var::B as usize],
                    m[Var::K as usize],
                    m[Var::Beta1 as usize],
                    m[Var::Beta2 as usize],
                ];
                debug_assert!(m[Var::A0 as usize] == 0 && m[Var::B0 as usize] == 0);
                slot.entry(exp_num).or_default().push((c as f64, e));
            }
        }
        let parts = |map: std::collections::BTreeMap<u64, Vec<(f64, [u8; 4])>>| {
            map.into_iter()
                .map(|(num, monomials)| ControllerPart {
                    exponent: Exponent::rational(num as f64, q as f64),
                    monomials,
                })
                .collect::<Vec<_>>()
        };
        Compiled {
            den: plant_side(&template.denominator),
            num: plant_side(&template.numerator),
            a: parts(a),
            b: parts(b),
            b_source: fixed_or(dims.b, params.b),
            k: params.k,
            beta1: params.beta1,
            beta2: params.beta2,
            delay: fixed_or(dims.delay, delay),
            rotation: fixed_or(dims.rotation, 0.0),
        }
    }

    fn controller_coefficient(&self, part: &ControllerPart, b: Interval) -> Interval {
        let mut sum = Interval::point(0.0);
        for &(c, [eb, ek, e1, e2]) in &part.monomials {
            let mut t = Interval::point(c);
            if eb > 0 {
                t = t * b.powi(eb as u32);
            }
            for (v, e) in [(self.k, ek), (self.beta1, e1), (self.beta2, e2)] {
                if e > 0 {
                    t = t * Interval::point(v).powi(e as u32);
                }
            }
            sum = sum + t;
        }
        sum
    }

    fn controller_coefficient_point(&self, part: &ControllerPart, b: f64) -> f64 {
        part.monomials
            .iter()
            .map(|&(c, [eb, ek, e1, e2])| {
                c * b.powi(eb as i32)
                    * self.k.powi(ek as i32)
                    * self.beta1.powi(e1 as i32)
                    * self.beta2.powi(e2 as i32)
            })
            .sum()
    }

    fn plant_coefficient(part: &PlantPart, theta: &[Interval]) -> Interval {
        let mut c = Interval::point(part.coefficient);
        for f in &part.factors {
            c = c * f.interval(theta);
        }
        c
    }

    fn plant_coefficient_point(part: &PlantPart, theta: &[f64]) -> f64 {
        part.factors
            .iter()
            .fold(part.coefficient, |c, f| c * f.value(theta))
    }

    /// The enclosure of the parts over `omega` (non-negative) and the box `theta`.
    pub(super) fn enclose(&self, omega: Interval, theta: &[Interval]) -> Parts {
        let plant = |side: &[PlantPart]| {
            side.iter().fold(CInterval::ZERO, |acc, t| {
                acc + t
                    .exponent
                    .jw_pow(omega, theta)
                    .scale(Self::plant_coefficient(t, theta))
            })
        };
        let b = self.b_source.interval(theta);
        let controller = |side: &[ControllerPart]| {
            side.iter().fold(CInterval::ZERO, |acc, t| {
                acc + t
                    .exponent
                    .jw_pow(omega, theta)
                    .scale(self.controller_coefficient(t, b))
            })
        };
        let tau = self.delay.interval(theta);
        let phi = self.rotation.interval(theta);
        let e = if tau.hi == 0.0 && phi == Interval::point(0.0) {
            CInterval::real(Interval::point(1.0))
        } else {
            let angle = phi - omega * tau;
            CInterval::new(angle.cos(), angle.sin())
        };
        Parts {
            d: plant(&self.den),
            a: controller(&self.a),
            n: plant(&self.num),
            b: controller(&self.b),
            e,
        }
    }

    /// `(f, D A)` at one frequency and point of the box (double precision).
    pub(super) fn point(&self, omega: f64, theta: &[f64]) -> (Complex64, Complex64) {
        let plant = |side: &[PlantPart]| -> Complex64 {
            side.iter()
                .map(|t| {
                    Self::plant_coefficient_point(t, theta)
                        * jw_pow_point(omega, t.exponent.value(theta))
                })
                .sum()
        };
        let b = self.b_source.value(theta);
        let controller = |side: &[ControllerPart]| -> Complex64 {
            side.iter()
                .map(|t| {
                    self.controller_coefficient_point(t, b)
                        * jw_pow_point(omega, t.exponent.value(theta))
                })
                .sum()
        };
        let tau = self.delay.value(theta);
        let e = Complex64::from_polar(1.0, self.rotation.value(theta) - omega * tau);
        let da = plant(&self.den) * controller(&self.a);
        (da + e * plant(&self.num) * controller(&self.b), da)
    }

    /// A bound for `|s| >= rho` (`rho >= 1`) anywhere in the closed right half-plane, over the
    /// whole box: `Some(ratio)` with `|N B e^{-s tau}| <= ratio |D A|` there and `ratio < 1`
    /// (so `f != 0` and `|S| <= 1/(1 - ratio)`), or `None` when the leading terms do not
    /// dominate at this `rho` (or never: a leading coefficient that may vanish on the box, a
    /// leading exponent not strictly above the others, a loop that is not strictly proper).
    pub(super) fn tail_ratio(&self, rho: f64, theta: &[Interval]) -> Option<f64> {
        debug_assert!(rho >= 1.0);
        // |sum c_k s^e_k| >= |s|^{e_lead} (|c_lead| - sum_k |c_k| rho^{e_k - e_lead}) for
        // |s| >= rho >= 1, with e_k - e_lead at its largest over the box (negative).
        let lower = |exps: &[Exponent], coefs: &[Interval]| -> Option<(f64, f64)> {
            let lead = (0..exps.len()).max_by(|&i, &j| {
                exps[i]
                    .lo(theta)
                    .partial_cmp(&exps[j].lo(theta))
                    .unwrap_or(std::cmp::Ordering::Equal)
            })?;
            let e_lead = exps[lead].lo(theta);
            let mut rest = 0.0;
            for (k, (e, c)) in exps.iter().zip(coefs).enumerate() {
                if k != lead {
                    let gap = up(e.hi(theta) - e_lead);
                    if gap >= 0.0 {
                        return None;
                    }
                    rest = up(rest + up(c.mag_hi() * pow_hi(rho, gap)));
                }
            }
            let low = down(coefs[lead].mag_lo() - rest);
            (low > 0.0).then_some((low, e_lead))
        };
        // |sum c_k s^e_k| <= |s|^{e_top} sum_k |c_k| rho^{e_k - e_top}.
        let upper = |exps: &[Exponent], coefs: &[Interval]| -> (f64, f64) {
            let e_top = exps.iter().map(|e| e.hi(theta)).fold(0.0, f64::max);
            let mut sum = 0.0;
            for (e, c) in exps.iter().zip(coefs) {
                let gap = up(e.hi(theta) - e_top).min(0.0);
                sum = up(sum + up(c.mag_hi() * pow_hi(rho, gap)));
            }
            (sum, e_top)
        };
        let b = self.b_source.interval(theta);
        let plant = |parts: &[PlantPart]| -> (Vec<Exponent>, Vec<Interval>) {
            (
                parts.iter().map(|p| p.exponent).collect(),
                parts
                    .iter()
                    .map(|p| Self::plant_coefficient(p, theta))
                    .collect(),
            )
        };
        let ctrl = |parts: &[ControllerPart]| -> (Vec<Exponent>, Vec<Interval>) {
            (
                parts.iter().map(|p| p.exponent).collect(),
                parts
                    .iter()
                    .map(|p| self.controller_coefficient(p, b))
                    .collect(),
            )
        };
        let (de, dc) = plant(&self.den);
        let (ae, ac) = ctrl(&self.a);
        let (ne, nc) = plant(&self.num);
        let (be, bc) = ctrl(&self.b);
        let (d_low, d_exp) = lower(&de, &dc)?;
        let (a_low, a_exp) = lower(&ae, &ac)?;
        let (n_high, n_exp) = upper(&ne, &nc);
        let (b_high, b_exp) = upper(&be, &bc);
        // |N B| / |D A| <= n_high b_high / (d_low a_low) rho^{-gap} on |s| >= rho.
        let gap = down(down(d_exp + a_exp) - up(n_exp + b_exp));
        if gap <= 0.0 {
            return None;
        }
        // A lower bound of |D A| that underflowed to 0 (rounded down: negative) bounds nothing:
        // the ratio would be negative and "accepted". Every bound must be finite and positive.
        let den = down(d_low * a_low);
        let num = up(up(n_high * b_high) * pow_hi(rho, -gap));
        if !(den > 0.0 && num.is_finite() && num >= 0.0) {
            return None;
        }
        let ratio = up(num / den);
        (0.0..1.0).contains(&ratio).then_some(ratio)
    }
}

/// An upper bound of `rho^x` (libm's `powf` widened as in [`crate::math::interval`]).
fn pow_hi(rho: f64, x: f64) -> f64 {
    let mut v = rho.powf(x);
    for _ in 0..crate::math::interval::LIBM_ULPS {
        v = up(v);
    }
    v
}
