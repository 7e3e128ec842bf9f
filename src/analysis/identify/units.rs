//! Identifiability that does not depend on the time unit of the log.
//!
//! A coefficient in front of `s^alpha` carries the time unit to the power `alpha`: the same
//! plant logged in milliseconds has `T_ms = T_s 1000^alpha`. Changing the unit is a smooth
//! reparametrisation, so the fit, the standard errors of the exponents and the rank of the
//! Jacobian do not change, but the correlation between `T` and `alpha` does: with time in units
//! of `tau`, `d T / d alpha` at fixed `T_tau` is `T ln tau`, and the covariance becomes
//! `(I - ln(tau) C) Cov (I - ln(tau) C)^T` with `C[T, alpha] = T d(dim T)/d alpha`.
//!
//! The correlations reported, and the verdict drawn from them, are taken in the time unit that
//! separates the parameters best (the largest determinant of the correlation matrix over
//! `ln tau`, searched over a range set by the data's own time scales): the same for every unit
//! the log is written in. The dimension of each coefficient comes from the template itself: every term's named
//! factors must carry `tau^(-exponent)` times one common factor of the fraction.

use super::model::{Kind, Model};
use super::{stats, Data};
use crate::model::plant::TemplatePower;
use nalgebra::{DMatrix, DVector};

/// How each free parameter moves with the log of the time unit: `C[f, a] = theta_f d dim_f /
/// d theta_a` for a free coefficient `f` and a free exponent `a`; `None` when no coefficient's
/// unit depends on a free exponent (then correlations do not depend on the unit), or when the
/// template cannot follow a change of unit (a fixed number in front of a power of `s` other
/// than the fraction's common one: the model in other units is another model).
pub fn generator(model: &Model, values: &[f64]) -> Option<DMatrix<f64>> {
    let free = model.free();
    let (coefficients, exponents) = (
        free_of(model, Kind::Coefficient),
        free_of(model, Kind::Exponent),
    );
    if coefficients.is_empty() || exponents.is_empty() {
        return None;
    }
    let system = Dimensions::new(model, &coefficients)?;
    system.at(values)?;
    let mut c = DMatrix::<f64>::zeros(free.len(), free.len());
    for &a in &exponents {
        // d dims / d theta_a: the right side's derivative is 1 on the terms with s^theta_a.
        let db = DVector::from_iterator(
            system.powers.len(),
            system.powers.iter().map(|p| {
                if *p == TemplatePower::Named(a) {
                    1.0
                } else {
                    0.0
                }
            }),
        );
        let ddims = system.svd.solve(&db, 1e-12).ok()?;
        let col = free.iter().position(|&i| i == a)?;
        for (k, &f) in coefficients.iter().enumerate() {
            let row = free.iter().position(|&i| i == f)?;
            c[(row, col)] = values[f] * ddims[k];
        }
    }
    (c.iter().all(|v| v.is_finite()) && c.iter().any(|v| *v != 0.0)).then_some(c)
}

/// The free named parameters of the template of this kind.
fn free_of(model: &Model, kind: Kind) -> Vec<usize> {
    (0..model.template.names().len())
        .filter(|&i| model.parameters[i].fixed.is_none() && model.parameters[i].kind == kind)
        .collect()
}

/// The data's finest and coarsest time scales: the sample step and the span of a log, the
/// inverses of the highest and lowest frequency of a response (they move with the unit the
/// data are written in).
fn time_scales(data: &Data) -> (f64, f64) {
    match data {
        Data::Time(d) => (d.mean_step(), d.span()),
        Data::Frequency(d) => {
            let top = d.omega.iter().cloned().fold(0.0, f64::max);
            let bottom = d.omega.iter().cloned().fold(f64::INFINITY, f64::min);
            (1.0 / top, 1.0 / bottom)
        }
    }
}

/// A time scale of the data: the span of a log, `1/sqrt(omega_min omega_max)` of a frequency
/// response.
pub fn time_scale(data: &Data) -> f64 {
    let (fine, coarse) = time_scales(data);
    match data {
        Data::Time(_) => coarse,
        Data::Frequency(_) => (fine * coarse).sqrt(),
    }
}

/// The fit's own parameters: time in units of `tau` (a scale of the data, so the same in
/// every unit the log is written in). A free coefficient is `theta = theta_tau tau^dim`, its
/// dimension a function of the exponents; the delay is `delay_tau tau`; exponents and the
/// offset are unit-free. The local fits and their seeded starts run in these parameters, so
/// that they take the same path whatever the log's unit (and converge to the same optimum).
pub struct UnitFree {
    tau: f64,
    /// `(position in the free vector, index among the dimensions' unknowns)` of each free
    /// coefficient.
    coefficients: Vec<(usize, usize)>,
    /// Position of the free delay.
    delay: Option<usize>,
    system: Dimensions,
}

/// The linear system of the coefficients' dimensions (see [`generator`]).
struct Dimensions {
    svd: nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>,
    matrix: DMatrix<f64>,
    /// Each term's exponent: fixed, or the index of its parameter.
    powers: Vec<TemplatePower>,
}

impl Dimensions {
    fn new(model: &Model, coefficients: &[usize]) -> Option<Dimensions> {
        let terms: Vec<_> = model.template.terms().collect();
        let unknowns = coefficients.len() + 1;
        let mut matrix = DMatrix::<f64>::zeros(terms.len(), unknowns);
        for (j, term) in terms.iter().enumerate() {
            for &f in &term.factors {
                if let Some(c) = coefficients.iter().position(|&i| i == f) {
                    matrix[(j, c)] += 1.0;
                } else if model.parameters[f].kind == Kind::Exponent {
                    return None;
                }
            }
            matrix[(j, unknowns - 1)] = -1.0;
        }
        Some(Dimensions {
            svd: matrix.clone().svd(true, true),
            matrix,
            powers: terms.iter().map(|t| t.power).collect(),
        })
    }

    /// The dimensions at these (all) values, or `None` when no change of unit is a change of
    /// these coefficients.
    fn at(&self, values: &[f64]) -> Option<DVector<f64>> {
        let rhs = DVector::from_iterator(
            self.powers.len(),
            self.powers.iter().map(|p| match *p {
                TemplatePower::Fixed(p) => p.value(f64::NAN),
                TemplatePower::Named(i) => values[i],
            }),
        );
        if !rhs.iter().all(|v| v.is_finite()) {
            return None;
        }
        let dims = self.svd.solve(&rhs, 1e-12).ok()?;
        let residual = (&self.matrix * &dims - &rhs).norm();
        (residual <= 1e-9 * (1.0 + rhs.norm())).then_some(dims)
    }
}

impl UnitFree {
    /// For `model` with time in units of `tau`; `None` when the template cannot follow a
    /// change of unit, or a free coefficient has bounds (which would then move with the
    /// exponents): the fit then runs in the data's unit.
    pub fn new(model: &Model, tau: f64) -> Option<UnitFree> {
        if !(tau.is_finite() && tau > 0.0) {
            return None;
        }
        let free = model.free();
        let coefficients = free_of(model, Kind::Coefficient);
        if coefficients.iter().any(|&i| {
            let (lo, hi) = model.parameters[i].bounds;
            lo.is_finite() || hi.is_finite()
        }) {
            return None;
        }
        let system = Dimensions::new(model, &coefficients)?;
        // The template must follow a change of unit at its own values (any exponents).
        let probe: Vec<f64> = model
            .parameters
            .iter()
            .map(|p| p.fixed.unwrap_or(0.75))
            .collect();
        system.at(&probe)?;
        let position = |i: usize| free.iter().position(|&f| f == i);
        Some(UnitFree {
            tau,
            coefficients: coefficients
                .iter()
                .enumerate()
                .map(|(k, &i)| Some((position(i)?, k)))
                .collect::<Option<_>>()?,
            delay: (0..model.parameters.len())
                .find(|&i| {
                    model.parameters[i].kind == Kind::Delay && model.parameters[i].fixed.is_none()
                })
                .and_then(position),
            system,
        })
    }

    /// `tau^dim` of each free coefficient at the free values `p` (exponents unit-free, so
    /// either parametrisation's exponents serve).
    fn factors(&self, model: &Model, p: &[f64]) -> Option<Vec<f64>> {
        let dims = self.system.at(&model.expand(p))?;
        Some(
            self.coefficients
                .iter()
                .map(|&(_, k)| self.tau.powf(dims[k]))
                .collect(),
        )
    }

    fn map(&self, model: &Model, p: &[f64], forward: bool) -> Option<Vec<f64>> {
        let factors = self.factors(model, p)?;
        let mut out = p.to_vec();
        for (&(at, _), f) in self.coefficients.iter().zip(factors) {
            out[at] = if forward { p[at] * f } else { p[at] / f };
        }
        if let Some(at) = self.delay {
            out[at] = if forward {
                p[at] * self.tau
            } else {
                p[at] / self.tau
            };
        }
        out.iter().all(|v| v.is_finite()).then_some(out)
    }

    /// The data's free parameters from the fit's.
    pub fn to_data(&self, model: &Model, p: &[f64]) -> Option<Vec<f64>> {
        self.map(model, p, true)
    }

    /// The fit's free parameters from the data's.
    pub fn in_fit_units(&self, model: &Model, p: &[f64]) -> Option<Vec<f64>> {
        self.map(model, p, false)
    }

    /// A bound of the free parameter at `at` in the fit's units (only the delay's moves).
    pub fn bound(&self, at: usize, bound: f64) -> f64 {
        if self.delay == Some(at) {
            bound / self.tau
        } else {
            bound
        }
    }
}

/// Take `u`'s correlations and conditioning in the time unit that separates the parameters
/// best, searched from a hundredth of the data's finest time scale to a hundred times its
/// longest (sample step and span; the inverse of the highest and lowest frequency): a range
/// that moves with the unit, so the result is the same in every unit. Returns that unit in
/// the data's (None when no correlation depends on it).
pub fn unit_free(
    u: &mut stats::Uncertainty,
    j: &DMatrix<f64>,
    ssr: f64,
    model: &Model,
    values: &[f64],
    data: &Data,
) -> Option<f64> {
    let c = generator(model, values)?;
    let (fine, coarse) = time_scales(data);
    let range = ((fine / 100.0).ln(), (coarse * 100.0).ln());
    if !(range.0.is_finite() && range.1.is_finite() && range.0 < range.1) {
        return None;
    }
    let resolved: Vec<bool> = u.standard_errors.iter().map(|s| s.is_finite()).collect();
    let ell = best_unit(&u.covariance, &c, &resolved, range);
    let n = c.nrows();
    let scaled = stats::uncertainty(&(j * (DMatrix::<f64>::identity(n, n) + &c * ell)), ssr);
    u.correlation = correlations(&in_unit(&u.covariance, &c, ell), &resolved);
    u.conditioning = scaled.conditioning;
    Some(ell.exp())
}

/// Correlations of `covariance` (NaN where a standard error is not finite and positive).
pub fn correlations(covariance: &DMatrix<f64>, resolved: &[bool]) -> DMatrix<f64> {
    let n = covariance.nrows();
    let se: Vec<f64> = (0..n).map(|c| covariance[(c, c)].max(0.0).sqrt()).collect();
    DMatrix::from_fn(n, n, |a, b| {
        if a == b {
            1.0
        } else if resolved[a] && resolved[b] && se[a] > 0.0 && se[b] > 0.0 {
            (covariance[(a, b)] / (se[a] * se[b])).clamp(-1.0, 1.0)
        } else {
            f64::NAN
        }
    })
}

/// The covariance with time in units of `e^ell` (times the data's unit).
pub fn in_unit(covariance: &DMatrix<f64>, generator: &DMatrix<f64>, ell: f64) -> DMatrix<f64> {
    let n = covariance.nrows();
    let a = DMatrix::<f64>::identity(n, n) - generator * ell;
    &a * covariance * a.transpose()
}

/// The log of the time unit (relative to the data's) in `[lo, hi]` at which the parameters are
/// most nearly independent: the largest determinant of the correlation matrix. As
/// `det(I - ell C) = 1` (`C` maps exponents to coefficients only, `C^2 = 0`), that is the
/// smallest product of the variances, `sum ln var_i(ell)`, each a quadratic in `ell`. A scan
/// of 801 points, then golden-section refinement around the best.
pub fn best_unit(
    covariance: &DMatrix<f64>,
    generator: &DMatrix<f64>,
    resolved: &[bool],
    (lo, hi): (f64, f64),
) -> f64 {
    let cost = |ell: f64| {
        let c = in_unit(covariance, generator, ell);
        (0..c.nrows())
            .filter(|&i| resolved[i] && c[(i, i)] > 0.0)
            .map(|i| c[(i, i)].ln())
            .sum::<f64>()
    };
    let n = 800;
    let h = (hi - lo) / n as f64;
    let (mut best, mut at) = (f64::INFINITY, 0.0);
    for k in 0..=n {
        let ell = lo + h * k as f64;
        let v = cost(ell);
        if v < best {
            (best, at) = (v, ell);
        }
    }
    let (mut a, mut b) = ((at - h).max(lo), (at + h).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if cost(x1) <= cost(x2) {
            b = x2;
        } else {
            a = x1;
        }
    }
    let refined = 0.5 * (a + b);
    if cost(refined) <= best {
        refined
    } else {
        at
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::identify::DelayMode;
    use crate::model::plant::PlantValues;

    fn model(text: &str, fix: &[(&str, f64)]) -> Model {
        let fix: PlantValues = fix.iter().map(|(k, v)| (k.to_string(), *v)).collect();
        Model::new(text, DelayMode::Free, false, &fix, &[], 10.0).unwrap()
    }

    /// `k/(T s^alpha + 1)`: dim T = alpha, so `C[T, alpha] = T`; the delay and k carry none.
    #[test]
    fn first_order_coefficient_carries_its_exponent() {
        let m = model("k/(T*s^alpha + 1)", &[]);
        let c = generator(&m, &[2.0, 3.0, 0.8, 0.1]).unwrap();
        let expected = DMatrix::from_row_slice(
            4,
            4,
            &[
                0., 0., 0., 0., 0., 0., 3.0, 0., 0., 0., 0., 0., 0., 0., 0., 0.,
            ],
        );
        assert!((c - expected).norm() < 1e-12);
    }

    /// A change of unit by hand: the covariance of (T, alpha) mapped with the exact Jacobian of
    /// `T_tau = T tau^-alpha` equals [`in_unit`]'s.
    #[test]
    fn in_unit_is_the_exact_change_of_variables() {
        let m = model("k/(a1*s^alpha + a2*s^beta + 1)", &[("k", 1.0)]);
        let values = [1.0, 0.05, 1.6, 0.9, 0.7, 0.015];
        let c = generator(&m, &values).unwrap();
        let cov = DMatrix::from_fn(5, 5, |a, b| {
            if a == b {
                1.0 + a as f64
            } else {
                0.3 / (1.0 + (a + b) as f64)
            }
        });
        let ell = 0.7f64;
        // theta_tau = (a1 tau^-alpha, alpha, a2 tau^-beta, beta, delay / tau).
        let tau = ell.exp();
        let mut jac = DMatrix::<f64>::identity(5, 5);
        jac[(0, 0)] = tau.powf(-values[2]);
        jac[(0, 1)] = -values[1] * tau.powf(-values[2]) * ell;
        jac[(2, 2)] = tau.powf(-values[4]);
        jac[(2, 3)] = -values[3] * tau.powf(-values[4]) * ell;
        jac[(4, 4)] = 1.0 / tau;
        let exact = correlations(&(&jac * &cov * jac.transpose()), &[true; 5]);
        let ours = correlations(&in_unit(&cov, &c, ell), &[true; 5]);
        assert!((exact - ours).norm() < 1e-12);
    }

    /// A fixed number in front of a power of `s` pins the unit: no reparametrisation.
    #[test]
    fn a_numeric_coefficient_pins_the_unit() {
        let m = model("k/(T*s^alpha + 2*s + 1)", &[]);
        assert!(generator(&m, &[2.0, 3.0, 0.8, 0.1]).is_none());
        let fixed = model("k/(T*s^alpha + 1)", &[("T", 3.0)]);
        assert!(generator(&fixed, &[2.0, 3.0, 0.8, 0.1]).is_none());
    }
}
