//! The step response's derivatives in a model's parameters, by the same Talbot sum as the
//! response itself ([`super::response`]): the exact derivative of the discrete formula
//!
//! `S(t) = sum_p Re R_p e^{p t} + 2 Re sum_k W_k [G(z_k / t) / z_k - sum_p R_p / (z_k - p t)]`
//!
//! in a direction `theta` that moves the terms `c s^e` of `N` and `D` by
//! `d(c s^e) = (a + b ln s) s^e` (`a = dc/dtheta`, `b = c de/dtheta`):
//!
//! `dS = sum_p Re (R'_p + R_p p' t) e^{p t} + 2 Re sum_k W_k [dG / z_k - sum_p (R'_p / (z_k - p t) + R_p p' t / (z_k - p t)^2)]`
//!
//! with `dG = (dN D - N dD) / D^2`, the poles' motion `p' = -dD(p) / D'(p)` and the residues'
//! `R'_p = d[N(p) / (p D'(p))]`. The delay's direction is minus the impulse response, the same
//! sum of `G` (residues `p R_p`). Every direction shares the nodes, `t^-e`, `N` and `D` of a
//! sample: a column costs a fraction of a model evaluation (a forward difference costs one),
//! and it is the derivative a forward difference approximates, without its truncation error.

use super::data::TimeData;
use super::model::{Kind, Model, TimePlan};
use super::response::{contour, principal_pole_set, Exponents, Fraction, BLOCK};
use crate::error::{Error, Result};
use crate::math::branch::principal_pow;
use crate::model::plant::TemplatePower;
use num_complex::Complex64 as C;

/// One direction of differentiation: per side, the terms' `(a, b, exponent)` (see the module
/// documentation), or the delay (minus the impulse response).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Direction {
    /// `(a, b, exponent)` of the numerator's moving terms.
    pub numerator: Vec<(f64, f64, f64)>,
    /// `(a, b, exponent)` of the denominator's moving terms.
    pub denominator: Vec<(f64, f64, f64)>,
    /// The delay's direction: `-dS/dt` (the other fields empty).
    pub delay: bool,
}

/// `(a, b, exponent index)` of one side's moving terms.
type Moves = Vec<(f64, f64, usize)>;

/// A removed pole `p`, its residue `R`, and per direction the motions `(p', R')`.
type Pole = (C, C, Vec<(C, C)>);

/// The step response and its derivatives of one [`Fraction`] in given directions.
pub struct StepSensitivity {
    exponents: Vec<f64>,
    numerator: Vec<(f64, usize)>,
    denominator: Vec<(f64, usize)>,
    node_powers: Vec<C>,
    directions: Vec<(Moves, Moves, bool)>,
    /// Per removed pole: `p`, `R`, and per direction `(p', R')`.
    poles: Vec<Pole>,
    /// A direction is the delay's (the impulse response is needed).
    has_delay: bool,
}

fn sum_at(terms: &[(f64, usize)], exponents: &[f64], s: C) -> C {
    terms
        .iter()
        .map(|&(c, e)| c * principal_pow(s, exponents[e]))
        .sum()
}

/// `sum c e s^(e-1)` and `sum c e (e-1) s^(e-2)` of one side.
fn slopes(terms: &[(f64, usize)], exponents: &[f64], s: C) -> (C, C) {
    let mut first = C::new(0.0, 0.0);
    let mut second = C::new(0.0, 0.0);
    for &(c, i) in terms {
        let e = exponents[i];
        if e != 0.0 {
            first += c * e * principal_pow(s, e - 1.0);
            second += c * e * (e - 1.0) * principal_pow(s, e - 2.0);
        }
    }
    (first, second)
}

/// A side's motion `sum (a + b ln s) s^e` and its slope in `s` at `s`.
fn moved_at(moves: &Moves, exponents: &[f64], s: C) -> (C, C) {
    let ln_s = s.ln();
    let mut value = C::new(0.0, 0.0);
    let mut slope = C::new(0.0, 0.0);
    for &(a, b, i) in moves {
        let e = exponents[i];
        let pe = principal_pow(s, e);
        value += (a + b * ln_s) * pe;
        let pe1 = if e == 0.0 {
            C::new(0.0, 0.0)
        } else {
            principal_pow(s, e - 1.0)
        };
        // d/ds [(a + b ln s) s^e] = (a e + b) s^(e-1) + b e ln s s^(e-1).
        let base = if e == 0.0 { s.inv() } else { pe1 };
        slope += if e == 0.0 {
            b * base
        } else {
            (a * e + b + b * e * ln_s) * base
        };
    }
    (value, slope)
}

/// Lanes of a block of samples.
type Lanes = [f64; BLOCK];

/// Per removed pole, the nodes' sums of `W u` and `W t u^2` (`u = 1/(z - p t)`), lane by lane.
struct PoleSums {
    wu_r: Vec<Lanes>,
    wu_i: Vec<Lanes>,
    wv_r: Vec<Lanes>,
    wv_i: Vec<Lanes>,
}

// Lane loops index several arrays at once: the form the compiler vectorises.
#[allow(clippy::needless_range_loop)]
impl PoleSums {
    fn new(poles: usize) -> PoleSums {
        let zero = [0.0; BLOCK];
        PoleSums {
            wu_r: vec![zero; poles],
            wu_i: vec![zero; poles],
            wv_r: vec![zero; poles],
            wv_i: vec![zero; poles],
        }
    }

    /// Node `z` of weight `w`.
    #[inline(always)]
    fn add(&mut self, poles: &[Pole], z: C, w: C, t: &Lanes) {
        for (at, (p, _, _)) in poles.iter().enumerate() {
            for m in 0..BLOCK {
                let (a, b) = (z.re - p.re * t[m], z.im - p.im * t[m]);
                let inverse = 1.0 / (a * a + b * b);
                let (ur, ui) = (a * inverse, -b * inverse);
                let (vr, vi) = (t[m] * (ur * ur - ui * ui), t[m] * 2.0 * ur * ui);
                self.wu_r[at][m] += w.re * ur - w.im * ui;
                self.wu_i[at][m] += w.re * ui + w.im * ur;
                self.wv_r[at][m] += w.re * vr - w.im * vi;
                self.wv_i[at][m] += w.re * vi + w.im * vr;
            }
        }
    }

    /// `- sum_p Re(R' sum W u + R p' sum W t u^2)` from each direction's total, and the
    /// delay's `+ sum_p Re(p R sum W u)`.
    #[inline(always)]
    fn subtract(&self, poles: &[Pole], directions: &[(Moves, Moves, bool)], totals: &mut [Lanes]) {
        for (d, (_, _, delay)) in directions.iter().enumerate() {
            for (at, (p, r, motions)) in poles.iter().enumerate() {
                let (a, b) = if *delay {
                    (-(p * r), C::new(0.0, 0.0))
                } else {
                    let (dp, dres) = motions[d];
                    (dres, r * dp)
                };
                for m in 0..BLOCK {
                    totals[d][m] -= a.re * self.wu_r[at][m] - a.im * self.wu_i[at][m]
                        + b.re * self.wv_r[at][m]
                        - b.im * self.wv_i[at][m];
                }
            }
        }
    }
}

impl StepSensitivity {
    /// Ready to evaluate `g`'s step response and its derivatives in `directions`.
    pub fn new(g: &Fraction, directions: &[Direction]) -> Result<StepSensitivity> {
        let mut table = Exponents::default();
        let numerator = table.side(&g.numerator);
        let denominator = table.side(&g.denominator);
        let directions: Vec<(Moves, Moves, bool)> = directions
            .iter()
            .map(|d| {
                let mut moves = |side: &[(f64, f64, f64)]| -> Moves {
                    side.iter()
                        .map(|&(a, b, e)| (a, b, table.index(e)))
                        .collect()
                };
                (moves(&d.numerator), moves(&d.denominator), d.delay)
            })
            .collect();
        let node_powers = table.node_powers();
        let exponents = table.values;
        let mut poles = vec![];
        for p in principal_pole_set(&g.denominator)? {
            let n = sum_at(&numerator, &exponents, p);
            let (d1, d2) = slopes(&denominator, &exponents, p);
            let (n1, _) = slopes(&numerator, &exponents, p);
            let q = p * d1;
            let r = n / q;
            let motions: Vec<(C, C)> = directions
                .iter()
                .map(|(dn, dd, delay)| {
                    if *delay {
                        return (C::new(0.0, 0.0), C::new(0.0, 0.0));
                    }
                    let (dn_p, _) = moved_at(dn, &exponents, p);
                    let (dd_p, dd1_p) = moved_at(dd, &exponents, p);
                    let dp = -dd_p / d1;
                    let dq = dp * d1 + p * (dd1_p + d2 * dp);
                    let dr = (dn_p + n1 * dp) / q - n * dq / (q * q);
                    (dp, dr)
                })
                .collect();
            poles.push((p, r, motions));
        }
        if poles.iter().any(|(p, r, m)| {
            !(p.is_finite() && r.is_finite())
                || m.iter().any(|(dp, dr)| !(dp.is_finite() && dr.is_finite()))
        }) {
            return Err(Error::Numerical(
                "the model's denominator has a multiple pole on the principal sheet".into(),
            ));
        }
        Ok(StepSensitivity {
            exponents,
            numerator,
            denominator,
            node_powers,
            has_delay: directions.iter().any(|d| d.2),
            directions,
            poles,
        })
    }

    /// The derivatives at every time of `times` (0 where `t <= 0`): one vector per direction.
    pub fn at_times(&self, times: &[f64]) -> Vec<Vec<f64>> {
        let nd = self.directions.len();
        let mut out: Vec<Vec<f64>> = (0..nd).map(|_| Vec::with_capacity(times.len())).collect();
        let mut totals = vec![[0.0f64; BLOCK]; nd];
        for chunk in times.chunks(BLOCK) {
            let mut t = [1.0f64; BLOCK];
            for (tm, &v) in t.iter_mut().zip(chunk) {
                if v > 0.0 {
                    *tm = v;
                }
            }
            self.block(&t, &mut totals);
            for (m, &v) in chunk.iter().enumerate() {
                let e: Vec<C> = self
                    .poles
                    .iter()
                    .map(|(p, _, _)| (p * t[m]).exp())
                    .collect();
                for (d, column) in out.iter_mut().enumerate() {
                    column.push(if v > 0.0 {
                        totals[d][m] + self.modes(d, t[m], &e)
                    } else {
                        0.0
                    });
                }
            }
        }
        out
    }

    /// The poles' share of direction `d` at `t` (`exp` holds `e^{p t}` of every pole).
    fn modes(&self, d: usize, t: f64, exp: &[C]) -> f64 {
        let delay = self.directions[d].2;
        self.poles
            .iter()
            .zip(exp)
            .map(|((p, r, motions), &e)| {
                if delay {
                    -(p * r * e).re
                } else {
                    let (dp, dr) = motions[d];
                    ((dr + r * dp * t) * e).re
                }
            })
            .sum()
    }

    /// The contour's sums of every direction for a block of times: on x86-64 compiled a second
    /// time for AVX and chosen at run time.
    fn block(&self, t: &[f64; BLOCK], totals: &mut [[f64; BLOCK]]) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx") {
            // SAFETY: the processor has AVX (detected just above).
            return unsafe { self.block_avx(t, totals) };
        }
        self.block_portable(t, totals)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn block_avx(&self, t: &[f64; BLOCK], totals: &mut [[f64; BLOCK]]) {
        self.block_portable(t, totals)
    }

    /// Per node the quantities every direction shares (`s^e` of every exponent, `1/(D^2 z)`,
    /// `N/(D^2 z)`, `G/t`), then per direction a few products of them; the poles' terms, whose
    /// coefficients are the same at every node, through the nodes' sums of `W u` and `W t u^2`
    /// (`u = 1/(z - p t)`), once per pole and not per direction.
    #[inline(always)]
    fn block_portable(&self, t: &[f64; BLOCK], totals: &mut [[f64; BLOCK]]) {
        let c = contour();
        let ne = self.exponents.len();
        let np = self.poles.len();
        let mut ln_t = [0.0f64; BLOCK];
        for (l, &tm) in ln_t.iter_mut().zip(t) {
            *l = tm.ln();
        }
        let mut scale = vec![[0.0f64; BLOCK]; ne];
        for (row, &e) in scale.iter_mut().zip(&self.exponents) {
            for (sm, &l) in row.iter_mut().zip(&ln_t) {
                *sm = if e == 0.0 { 1.0 } else { (-e * l).exp() };
            }
        }
        for total in totals.iter_mut() {
            *total = [0.0; BLOCK];
        }
        let zero: Lanes = [0.0; BLOCK];
        let mut se_r = vec![zero; ne];
        let mut se_i = vec![zero; ne];
        let mut sums = PoleSums::new(np);
        for (k, (&z, &w)) in c.z.iter().zip(&c.weight).enumerate() {
            let powers = &self.node_powers[k * ne..(k + 1) * ne];
            for e in 0..ne {
                let (p, row) = (powers[e], &scale[e]);
                for m in 0..BLOCK {
                    se_r[e][m] = p.re * row[m];
                    se_i[e][m] = p.im * row[m];
                }
            }
            let (mut nr, mut ni, mut dr, mut di) = (zero, zero, zero, zero);
            for &(a, e) in &self.numerator {
                for m in 0..BLOCK {
                    nr[m] += a * se_r[e][m];
                    ni[m] += a * se_i[e][m];
                }
            }
            for &(a, e) in &self.denominator {
                for m in 0..BLOCK {
                    dr[m] += a * se_r[e][m];
                    di[m] += a * se_i[e][m];
                }
            }
            let (mut ir, mut ii, mut qr, mut qi, mut gr, mut gi) =
                (zero, zero, zero, zero, zero, zero);
            for m in 0..BLOCK {
                let (d2r, d2i) = (dr[m] * dr[m] - di[m] * di[m], 2.0 * dr[m] * di[m]);
                let (a, b) = (d2r * z.re - d2i * z.im, d2r * z.im + d2i * z.re);
                let inverse = 1.0 / (a * a + b * b);
                ir[m] = a * inverse;
                ii[m] = -b * inverse;
                qr[m] = nr[m] * ir[m] - ni[m] * ii[m];
                qi[m] = nr[m] * ii[m] + ni[m] * ir[m];
            }
            if self.has_delay {
                for m in 0..BLOCK {
                    let inverse = 1.0 / ((dr[m] * dr[m] + di[m] * di[m]) * t[m]);
                    gr[m] = (nr[m] * dr[m] + ni[m] * di[m]) * inverse;
                    gi[m] = (ni[m] * dr[m] - nr[m] * di[m]) * inverse;
                }
            }
            // The poles' terms: their coefficients do not depend on the node, so only the
            // sums over the nodes of W u and W t u^2 are formed (per pole), not per direction.
            sums.add(&self.poles, z, w, t);
            let (ln_z_re, ln_z_im) = (c.ln_z[k].re, c.ln_z[k].im);
            for (d, (dn, dd, delay)) in self.directions.iter().enumerate() {
                let total = &mut totals[d];
                if *delay {
                    for m in 0..BLOCK {
                        total[m] -= w.re * gr[m] - w.im * gi[m];
                    }
                    continue;
                }
                // dG / z = dN / (D z) - N dD / (D^2 z) = (dN D) ir - dD q.
                let (mut vr, mut vi) = (zero, zero);
                for &(a, b, e) in dn {
                    for m in 0..BLOCK {
                        let (lr, li) = (a + b * (ln_z_re - ln_t[m]), b * ln_z_im);
                        let (xr, xi) = (
                            lr * se_r[e][m] - li * se_i[e][m],
                            lr * se_i[e][m] + li * se_r[e][m],
                        );
                        let (yr, yi) = (xr * dr[m] - xi * di[m], xr * di[m] + xi * dr[m]);
                        vr[m] += yr * ir[m] - yi * ii[m];
                        vi[m] += yr * ii[m] + yi * ir[m];
                    }
                }
                for &(a, b, e) in dd {
                    for m in 0..BLOCK {
                        let (lr, li) = (a + b * (ln_z_re - ln_t[m]), b * ln_z_im);
                        let (xr, xi) = (
                            lr * se_r[e][m] - li * se_i[e][m],
                            lr * se_i[e][m] + li * se_r[e][m],
                        );
                        vr[m] -= xr * qr[m] - xi * qi[m];
                        vi[m] -= xr * qi[m] + xi * qr[m];
                    }
                }
                for m in 0..BLOCK {
                    total[m] += w.re * vr[m] - w.im * vi[m];
                }
            }
        }
        sums.subtract(&self.poles, &self.directions, totals);
    }
}

impl Model {
    /// The derivatives of [`Model::time_output`] in the free parameters (one column per free
    /// parameter, in [`Model::free`]'s order), analytically: the step response's derivatives
    /// ([`super::sensitivity`]) convolved with the input's changes as the output is, the delay's
    /// column minus the impulse response's, a level's column 1 on its log's rows.
    pub fn time_jacobian(
        &self,
        values: &[f64],
        data: &TimeData,
        plan: &TimePlan,
    ) -> Result<Vec<Vec<f64>>> {
        let fraction = self.fraction(values)?;
        let free = self.free();
        let mut directions = vec![];
        let mut column_of = vec![];
        for &i in &free {
            match self.parameters[i].kind {
                Kind::Offset => column_of.push(None),
                Kind::Delay => {
                    column_of.push(Some(directions.len()));
                    directions.push(Direction {
                        delay: true,
                        ..Direction::default()
                    });
                }
                _ => {
                    column_of.push(Some(directions.len()));
                    directions.push(self.direction(i, values));
                }
            }
        }
        let sensitivity = StepSensitivity::new(&fraction, &directions)?;
        let delay = self.delay(values);
        let n = data.t.len();
        let mut columns = vec![vec![0.0; n]; free.len()];
        let whole = [(data.clone(), plan.clone())];
        let parts: &[(TimeData, TimePlan)] = if plan.parts.is_empty() {
            &whole
        } else {
            &plan.parts
        };
        let mut start = 0;
        for (part, (part_data, part_plan)) in parts.iter().enumerate() {
            let rows = start..start + part_data.t.len();
            start = rows.end;
            let series = convolved(&sensitivity, delay, part_data, part_plan);
            for (c, &i) in free.iter().enumerate() {
                match column_of[c] {
                    Some(d) => columns[c][rows.clone()].copy_from_slice(&series[d]),
                    None => {
                        let own = if plan.parts.is_empty() {
                            self.offset_index() == Some(i)
                        } else {
                            self.level_index(part) == Some(i)
                        };
                        if own {
                            columns[c][rows.clone()].iter_mut().for_each(|v| *v = 1.0);
                        }
                    }
                }
            }
        }
        if columns.iter().flatten().any(|v| !v.is_finite()) {
            return Err(Error::Numerical(format!(
                "the model's derivatives are not finite at {}",
                self.describe(values)
            )));
        }
        Ok(columns)
    }

    /// The terms' motion along a coefficient or an exponent `i` (see [`Direction`]).
    fn direction(&self, i: usize, values: &[f64]) -> Direction {
        let moves = |terms: &[crate::model::plant::TemplateTerm]| -> Vec<(f64, f64, f64)> {
            let mut out = vec![];
            for t in terms {
                let exponent = match t.power {
                    TemplatePower::Fixed(p) => p.value(f64::NAN),
                    TemplatePower::Named(e) => values[e],
                };
                // d/d theta_i of coefficient * prod values[f]: each occurrence of i in turn.
                let mut a = 0.0;
                for (at, &f) in t.factors.iter().enumerate() {
                    if f == i {
                        a += t
                            .factors
                            .iter()
                            .enumerate()
                            .filter(|&(other, _)| other != at)
                            .fold(t.coefficient, |c, (_, &g)| c * values[g]);
                    }
                }
                let b = if t.power == TemplatePower::Named(i) {
                    t.factors.iter().fold(t.coefficient, |c, &f| c * values[f])
                } else {
                    0.0
                };
                if a != 0.0 || b != 0.0 {
                    out.push((a, b, exponent));
                }
            }
            out
        };
        Direction {
            numerator: moves(&self.template.numerator),
            denominator: moves(&self.template.denominator),
            delay: false,
        }
    }
}

/// The step response's derivatives convolved with one log's input changes (as [`output_of`]
/// forms the output): one series per direction of `sensitivity`.
fn convolved(
    sensitivity: &StepSensitivity,
    delay: f64,
    data: &TimeData,
    plan: &TimePlan,
) -> Vec<Vec<f64>> {
    let n = data.t.len();
    match plan.uniform {
        Some(dt) => {
            let times: Vec<f64> = (0..n).map(|m| m as f64 * dt - delay).collect();
            let series = sensitivity.at_times(&times);
            series
                .iter()
                .map(|s| match &plan.convolution {
                    Some(convolution) => convolution.apply(s),
                    None => {
                        let mut y = vec![0.0; n];
                        for &(j, d) in &plan.changes {
                            for (yi, sv) in y[j..].iter_mut().zip(s) {
                                *yi += d * sv;
                            }
                        }
                        y
                    }
                })
                .collect()
        }
        None => {
            let mut out: Vec<Vec<f64>> = Vec::new();
            for &(j, d) in &plan.changes {
                let times: Vec<f64> = data.t[j..]
                    .iter()
                    .map(|ti| ti - data.t[j] - delay)
                    .collect();
                let series = sensitivity.at_times(&times);
                out.resize(series.len(), vec![0.0; n]);
                for (column, s) in out.iter_mut().zip(&series) {
                    for (yi, sv) in column[j..].iter_mut().zip(s) {
                        *yi += d * sv;
                    }
                }
            }
            out
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::identify::response::{StepResponse, Term};

    fn fraction(numerator: &[(f64, f64)], denominator: &[(f64, f64)]) -> Fraction {
        let terms = |side: &[(f64, f64)]| {
            side.iter()
                .map(|&(coefficient, exponent)| Term {
                    coefficient,
                    exponent,
                })
                .collect()
        };
        Fraction {
            numerator: terms(numerator),
            denominator: terms(denominator),
        }
    }

    /// A direction and the model moved along it by `h` (`None`: the delay).
    type Case = (Direction, Option<Box<dyn Fn(f64) -> Fraction>>);

    /// Every coefficient and exponent of both sides, and the delay.
    fn cases(g: &Fraction) -> Vec<Case> {
        let mut out: Vec<Case> = vec![];
        for side in 0..2 {
            let terms = if side == 0 {
                &g.numerator
            } else {
                &g.denominator
            };
            for (j, term) in terms.iter().enumerate() {
                let (c, e) = (term.coefficient, term.exponent);
                let moved = move |g: &Fraction, h: f64, exponent: bool| {
                    let mut g = g.clone();
                    let t = if side == 0 {
                        &mut g.numerator[j]
                    } else {
                        &mut g.denominator[j]
                    };
                    if exponent {
                        t.exponent += h;
                    } else {
                        t.coefficient += h;
                    }
                    g
                };
                let mut moves = vec![((1.0, 0.0, e), false)];
                if e != 0.0 {
                    moves.push(((0.0, c, e), true));
                }
                for (m, exponent) in moves {
                    let mut d = Direction::default();
                    if side == 0 {
                        d.numerator.push(m);
                    } else {
                        d.denominator.push(m);
                    }
                    let g = g.clone();
                    out.push((d, Some(Box::new(move |h| moved(&g, h, exponent)))));
                }
            }
        }
        out.push((
            Direction {
                delay: true,
                ..Direction::default()
            },
            None,
        ));
        out
    }

    /// Every direction against a central difference of the step response itself (step 1e-5:
    /// measured agreement 2e-9 of the response's scale, 1e-7 allowed), on models
    /// with and without removed poles, with a numerator term, at times before and after 0.
    #[test]
    fn derivatives_equal_central_differences_of_the_response() {
        let models = [
            fraction(&[(2.0, 0.0)], &[(3.0, 0.8), (1.0, 0.0)]),
            fraction(&[(3.2, 0.0)], &[(0.05, 1.6), (0.9, 0.7), (1.0, 0.0)]),
            fraction(&[(1.5, 0.45), (2.0, 0.0)], &[(0.4, 1.9), (1.0, 0.0)]),
        ];
        let times: Vec<f64> = (0..70).map(|i| -0.05 + 0.0371 * i as f64).collect();
        let step = |g: &Fraction, t: &[f64]| StepResponse::new(g).unwrap().at_times(t);
        let h = 1e-5;
        for g in &models {
            let cases = cases(g);
            let directions: Vec<Direction> = cases.iter().map(|c| c.0.clone()).collect();
            let columns = StepSensitivity::new(g, &directions)
                .unwrap()
                .at_times(&times);
            let scale = step(g, &times).iter().fold(1.0f64, |a, v| a.max(v.abs()));
            for ((_, moved), column) in cases.iter().zip(&columns) {
                let fd: Vec<f64> = match moved {
                    Some(moved) => {
                        let (up, down) = (step(&moved(h), &times), step(&moved(-h), &times));
                        up.iter()
                            .zip(&down)
                            .map(|(a, b)| (a - b) / (2.0 * h))
                            .collect()
                    }
                    None => {
                        let up: Vec<f64> = times.iter().map(|t| t - h).collect();
                        let down: Vec<f64> = times.iter().map(|t| t + h).collect();
                        let (up, down) = (step(g, &up), step(g, &down));
                        up.iter()
                            .zip(&down)
                            .map(|(a, b)| (a - b) / (2.0 * h))
                            .collect()
                    }
                };
                for ((a, f), t) in column.iter().zip(&fd).zip(&times) {
                    if t.abs() < 2.0 * h {
                        continue; // the delay's difference straddles t = 0
                    }
                    assert!((a - f).abs() <= 1e-7 * scale, "{g:?} t = {t}: {a} vs {f}");
                }
            }
        }
    }
}
