//! Loops as data: linear block equations in the Laplace domain, and what follows from them.
//!
//! A [`BlockSystem`] is a list of equations `sum_i c_i(s, r, params) * signal_i = 0` plus the
//! signals that are external inputs. The interconnection matrix `M` (unknown signals as columns)
//! gives the closed-loop characteristic function as `det M` (hidden modes stay visible), and every
//! transfer function by Cramer's rule: `X/U = det(M with column X replaced by -B_U) / det M`.
//! Determinants are exact ([`SymPoly`] arithmetic, Laplace expansion over column subsets).

use crate::error::{Error, Result};
use crate::math::branch::principal_pow;
use crate::math::symbolic::{ParamValues, SymPoly};
use num_complex::Complex64;
use std::collections::BTreeMap;
use std::fmt;
use std::ops::{Add, Mul, Neg, Sub};

/// A named signal of a loop (`y`, `u`, `z1` ...). New observers may define their own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Signal(pub &'static str);

impl Signal {
    /// Plant output `y`.
    pub const Y: Signal = Signal("y");
    /// Plant input `u`.
    pub const U: Signal = Signal("u");
    /// Virtual control `u0` (input of the compensated object).
    pub const U0: Signal = Signal("u0");
    /// Reference `v`.
    pub const V: Signal = Signal("v");
    /// External disturbance `d` entering the plant as in eq. 2, `y^(mu) + a0 y = b0 u + d`
    /// (the paper writes it `w`; here `w` is only `s^(1/q)`).
    pub const D: Signal = Signal("d");
    /// Observer state `z1` (estimate of y).
    pub const Z1: Signal = Signal("z1");
    /// Observer state `z2` (estimate of the total disturbance).
    pub const Z2: Signal = Signal("z2");
    /// The IFESO's extra output `q_hat = z1' - z1^(mu)`.
    pub const QHAT: Signal = Signal("q_hat");

    /// The signal's name.
    pub fn name(&self) -> &'static str {
        self.0
    }
}

impl fmt::Display for Signal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }
}

/// A linear combination of signals with [`SymPoly`] coefficients.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Lin {
    terms: BTreeMap<Signal, SymPoly>,
}

impl Lin {
    fn add_term(&mut self, sig: Signal, c: SymPoly) {
        let entry = self.terms.entry(sig).or_default();
        *entry = &*entry + &c;
        if entry.is_zero() {
            self.terms.remove(&sig);
        }
    }

    fn scaled(&self, k: &SymPoly) -> Lin {
        let mut out = Lin::default();
        for (s, c) in &self.terms {
            out.add_term(*s, c * k);
        }
        out
    }

    /// The coefficient of `sig` (zero if absent).
    pub fn coefficient(&self, sig: Signal) -> SymPoly {
        self.terms.get(&sig).cloned().unwrap_or_default()
    }
}

impl From<Signal> for Lin {
    fn from(s: Signal) -> Lin {
        let mut l = Lin::default();
        l.add_term(s, SymPoly::constant(1));
        l
    }
}

impl<T: Into<Lin>> Add<T> for Lin {
    type Output = Lin;
    fn add(mut self, rhs: T) -> Lin {
        for (s, c) in rhs.into().terms {
            self.add_term(s, c);
        }
        self
    }
}

impl<T: Into<Lin>> Sub<T> for Lin {
    type Output = Lin;
    fn sub(self, rhs: T) -> Lin {
        self + (-rhs.into())
    }
}

impl Neg for Lin {
    type Output = Lin;
    fn neg(self) -> Lin {
        self.scaled(&SymPoly::constant(-1))
    }
}

impl<T: Into<Lin>> Add<T> for Signal {
    type Output = Lin;
    fn add(self, rhs: T) -> Lin {
        Lin::from(self) + rhs
    }
}

impl<T: Into<Lin>> Sub<T> for Signal {
    type Output = Lin;
    fn sub(self, rhs: T) -> Lin {
        Lin::from(self) - rhs
    }
}

impl Mul<Signal> for SymPoly {
    type Output = Lin;
    fn mul(self, rhs: Signal) -> Lin {
        Lin::from(rhs).scaled(&self)
    }
}

impl Mul<Lin> for SymPoly {
    type Output = Lin;
    fn mul(self, rhs: Lin) -> Lin {
        rhs.scaled(&self)
    }
}

/// One block equation `lhs = rhs`, stored as `lhs - rhs = 0`, with a label for messages.
#[derive(Debug, Clone, PartialEq)]
pub struct Equation {
    /// Where it comes from (`"plant (eq. 2)"`, `"IESO z1 (eq. 8)"` ...).
    pub label: &'static str,
    /// `sum coefficient * signal = 0`.
    pub lin: Lin,
}

impl Equation {
    /// `lhs = rhs`.
    pub fn new(label: &'static str, lhs: impl Into<Lin>, rhs: impl Into<Lin>) -> Equation {
        Equation {
            label,
            lin: lhs.into() - rhs,
        }
    }

    /// The signals this equation mentions.
    pub fn signals(&self) -> impl Iterator<Item = Signal> + '_ {
        self.lin.terms.keys().copied()
    }
}

/// A square system of block equations with designated external inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockSystem {
    equations: Vec<Equation>,
    inputs: Vec<Signal>,
    unknowns: Vec<Signal>,
}

/// A transfer function `num / den`, both exact polynomials in `s`, `r` and the parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    /// Numerator.
    pub num: SymPoly,
    /// Denominator (the characteristic function of the system it came from).
    pub den: SymPoly,
}

impl TransferFunction {
    /// Evaluate at complex `s` with `r = s^mu` on the principal branch.
    pub fn eval(&self, s: Complex64, mu: f64, params: &ParamValues) -> Complex64 {
        let r = principal_pow(s, mu);
        self.num.eval(s, r, params) / self.den.eval(s, r, params)
    }
}

impl BlockSystem {
    /// Build a system; the unknowns are all signals that appear and are not inputs.
    ///
    /// Errors if the number of equations differs from the number of unknowns.
    pub fn new(equations: Vec<Equation>, inputs: &[Signal]) -> Result<BlockSystem> {
        let mut unknowns: Vec<Signal> = Vec::new();
        for eq in &equations {
            for sig in eq.signals() {
                if !inputs.contains(&sig) && !unknowns.contains(&sig) {
                    unknowns.push(sig);
                }
            }
        }
        if unknowns.len() != equations.len() {
            let names: Vec<&str> = unknowns.iter().map(|s| s.0).collect();
            return Err(Error::System(format!(
                "{} equations for {} unknowns ({})",
                equations.len(),
                unknowns.len(),
                names.join(", ")
            )));
        }
        Ok(BlockSystem {
            equations,
            inputs: inputs.to_vec(),
            unknowns,
        })
    }

    /// The equations.
    pub fn equations(&self) -> &[Equation] {
        &self.equations
    }

    /// The unknown signals, in column order of the interconnection matrix.
    pub fn unknowns(&self) -> &[Signal] {
        &self.unknowns
    }

    /// The interconnection matrix: `M[i][j]` = coefficient of unknown `j` in equation `i`.
    pub fn matrix(&self) -> Vec<Vec<SymPoly>> {
        self.equations
            .iter()
            .map(|eq| {
                self.unknowns
                    .iter()
                    .map(|&u| eq.lin.coefficient(u))
                    .collect()
            })
            .collect()
    }

    /// `det M`, normalised so the integer content is 1 and the highest monomial is positive.
    ///
    /// This is the closed-loop characteristic function in `s` and `r = s^mu`.
    pub fn characteristic(&self) -> SymPoly {
        let det = determinant(&self.matrix());
        normalise(&det)
    }

    /// The transfer function from input `from` to unknown `to`, by Cramer's rule.
    ///
    /// Numerator and denominator share the normalisation of [`Self::characteristic`], so the
    /// denominator *is* the characteristic function (common factors are not cancelled).
    pub fn transfer(&self, from: Signal, to: Signal) -> Result<TransferFunction> {
        if !self.inputs.contains(&from) {
            return Err(Error::System(format!(
                "{from} is not an input of this system"
            )));
        }
        let col = self
            .unknowns
            .iter()
            .position(|&u| u == to)
            .ok_or_else(|| Error::System(format!("{to} is not a signal of this system")))?;
        let mut m = self.matrix();
        let den_raw = determinant(&m);
        if den_raw.is_zero() {
            return Err(Error::System(
                "the interconnection matrix is singular".into(),
            ));
        }
        // M x + B u = 0  =>  M x = -B u
        for (row, eq) in m.iter_mut().zip(&self.equations) {
            row[col] = -eq.lin.coefficient(from);
        }
        let num_raw = determinant(&m);
        // Divide both by the denominator's content when that is exact for the numerator too;
        // otherwise keep both as they are (the ratio is what matters, and it stays exact).
        let content = den_raw.content();
        let divisible = num_raw.terms().all(|(_, &c)| c % content == 0);
        Ok(if divisible {
            TransferFunction {
                num: num_raw.div_exact(content),
                den: den_raw.div_exact(content),
            }
        } else {
            TransferFunction {
                num: num_raw,
                den: den_raw,
            }
        })
    }
}

fn normalise(p: &SymPoly) -> SymPoly {
    let c = p.content();
    if c == 0 {
        p.clone()
    } else {
        p.div_exact(c)
    }
}

/// Exact determinant by Laplace expansion over column subsets (`O(2^n n)` products).
pub fn determinant(m: &[Vec<SymPoly>]) -> SymPoly {
    let n = m.len();
    if n == 0 {
        return SymPoly::constant(1);
    }
    assert!(
        n <= 16,
        "determinant: matrix too large for subset expansion"
    );
    // dp[mask] = det of rows 0..popcount(mask) restricted to the columns in mask.
    let mut dp: Vec<SymPoly> = vec![SymPoly::zero(); 1 << n];
    dp[0] = SymPoly::constant(1);
    for mask in 1usize..(1 << n) {
        let k = mask.count_ones() as usize;
        let row = &m[k - 1];
        let mut acc = SymPoly::zero();
        let mut idx = 0; // position of column c among the columns of mask
        for (c, entry) in row.iter().enumerate() {
            if mask & (1 << c) == 0 {
                continue;
            }
            let rest = mask & !(1 << c);
            if !entry.is_zero() && !dp[rest].is_zero() {
                let term = entry * &dp[rest];
                // Expansion along the last row (k-1) of the k x k minor, column position idx.
                if (k - 1 + idx) % 2 == 0 {
                    acc = acc + term;
                } else {
                    acc = acc - term;
                }
            }
            idx += 1;
        }
        dp[mask] = acc;
    }
    dp[(1 << n) - 1].clone()
}

// ---------------------------------------------------------------------------------------------
// The paper's plant, observers and control law.
// ---------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::symbolic::vars::*;
    use Signal as Sig;

    #[test]
    fn determinant_of_small_matrices() {
        let m = vec![vec![a0(), b()], vec![k(), beta1()]];
        assert_eq!(determinant(&m), a0() * beta1() - b() * k());
        let id3: Vec<Vec<SymPoly>> = (0..3)
            .map(|i| (0..3).map(|j| c((i == j) as i128)).collect())
            .collect();
        assert_eq!(determinant(&id3), c(1));
        // A permutation matrix (one transposition) has determinant -1.
        let p = vec![
            vec![c(0), c(1), c(0)],
            vec![c(1), c(0), c(0)],
            vec![c(0), c(0), c(1)],
        ];
        assert_eq!(determinant(&p), c(-1));
    }

    #[test]
    fn transfer_keeps_the_ratio_when_the_content_does_not_divide() {
        // 2 y = u: det = 2 (content 2), numerator 1: Y/U = 1/2 either way.
        let sys = BlockSystem::new(
            vec![Equation::new("half", c(2) * Sig::Y, Sig::U)],
            &[Sig::U],
        )
        .unwrap();
        let tf = sys.transfer(Sig::U, Sig::Y).unwrap();
        let v = ParamValues {
            a0: 0.0,
            b0: 0.0,
            b: 1.0,
            k: 0.0,
            beta1: 0.0,
            beta2: 0.0,
        };
        let one = Complex64::new(1.0, 0.0);
        assert_eq!(
            tf.num.eval(one, one, &v) / tf.den.eval(one, one, &v),
            Complex64::new(0.5, 0.0)
        );
        // 2 y = 4 u: content 2 divides both: normalised to 2 / 1.
        let sys = BlockSystem::new(
            vec![Equation::new("two", c(2) * Sig::Y, c(4) * Sig::U)],
            &[Sig::U],
        )
        .unwrap();
        let tf = sys.transfer(Sig::U, Sig::Y).unwrap();
        assert_eq!((tf.num.clone(), tf.den.clone()), (c(2), c(1)));
    }
}
