//! Shared test helpers: the loops written out by hand from the paper, independently of the
//! library's block equations.
#![allow(dead_code)]

use foadrc::math::symbolic::ParamValues;
use foadrc::Controller;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

pub mod logs;

type C = Complex64;

/// Run the `foadrc` binary with `args`.
pub fn foadrc(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(args)
        .output()
        .expect("run foadrc")
}

/// Run `foadrc` with `args` (which must succeed) and parse its standard output as JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = foadrc(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// The closed loop written out by hand from the paper (not from the library's equations).
/// Unknowns: y, u, u0, z1, z2 [, q_hat]; inputs v, w. Returns (M, B_v, B_w) with M x = B_v v + B_w w.
pub fn hand_matrix(
    c: Controller,
    s: C,
    r: C,
    p: &ParamValues,
) -> (DMatrix<C>, DVector<C>, DVector<C>) {
    let n = if c == Controller::Ifadrc { 6 } else { 5 };
    let z = C::new(0.0, 0.0);
    let one = C::new(1.0, 0.0);
    let re = |x: f64| C::new(x, 0.0);
    let mut m = DMatrix::from_element(n, n, z);
    let mut bv = DVector::from_element(n, z);
    let mut bw = DVector::from_element(n, z);
    let (y, u, u0, z1, z2, qh) = (0, 1, 2, 3, 4, 5);
    // plant (eq. 2): (r + a0) y - b0 u = w
    m[(0, y)] = r + p.a0;
    m[(0, u)] = re(-p.b0);
    bw[0] = one;
    // proportional law: u0 + K z1 = K v
    m[(1, u0)] = one;
    m[(1, z1)] = re(p.k);
    bv[1] = re(p.k);
    // compensation (eq. 6): b u - u0 + z2 [+ q_hat] = 0
    m[(2, u)] = re(p.b);
    m[(2, u0)] = -one;
    m[(2, z2)] = one;
    // observer operator on z1 and z2
    let (d1, d2) = match c {
        Controller::Iadrc => (s, s),
        Controller::Fadrc => (r, r),
        Controller::Ifadrc => (s, s),
    };
    // d1 z1 - z2 - b u - beta1 (y - z1) [- q_hat] = 0
    m[(3, z1)] = d1 + p.beta1;
    m[(3, z2)] = -one;
    m[(3, u)] = re(-p.b);
    m[(3, y)] = re(-p.beta1);
    // d2 z2 - beta2 (y - z1) = 0
    m[(4, z2)] = d2;
    m[(4, y)] = re(-p.beta2);
    m[(4, z1)] = re(p.beta2);
    if c == Controller::Ifadrc {
        m[(2, qh)] = one;
        m[(3, qh)] = -one;
        // q_hat - (s - r) z1 = 0
        m[(5, qh)] = one;
        m[(5, z1)] = -(s - r);
    }
    (m, bv, bw)
}

/// The compensated object (loop open at u0) solved numerically: Y/U0 at (s, r).
pub fn hand_compensated(c: Controller, s: C, r: C, p: &ParamValues) -> C {
    // Replace the proportional law row by "u0 = 1" and solve for y.
    let (mut m, _, _) = hand_matrix(c, s, r, p);
    let n = m.nrows();
    let mut rhs = DVector::from_element(n, C::new(0.0, 0.0));
    for j in 0..n {
        m[(1, j)] = C::new(0.0, 0.0);
    }
    m[(1, 2)] = C::new(1.0, 0.0);
    rhs[1] = C::new(1.0, 0.0);
    m.lu().solve(&rhs).expect("nonsingular")[0]
}

/// The closed loop V -> Y solved numerically.
pub fn hand_closed_loop(c: Controller, s: C, r: C, p: &ParamValues) -> C {
    let (m, bv, _) = hand_matrix(c, s, r, p);
    let _: &DMatrix<C> = &m;
    m.lu().solve(&bv).expect("nonsingular")[0]
}

/// A small deterministic generator for random loops (no extra dependency, reproducible).
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    /// Log-uniform in [lo, hi).
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.next()).exp()
    }
}

/// The reference roots of a case: `[[re, im], ...]` as decimal strings.
pub fn reference_roots(case: &serde_json::Value) -> Vec<Complex64> {
    case["roots"]
        .as_array()
        .expect("roots")
        .iter()
        .map(|p| {
            Complex64::new(
                p[0].as_str().unwrap().parse().unwrap(),
                p[1].as_str().unwrap().parse().unwrap(),
            )
        })
        .collect()
}

/// The gains of a user-plant reference case (`b K beta1 beta2`), with the paper's `a0`, `b0`.
pub fn reference_gains(v: &serde_json::Value) -> foadrc::Params {
    let get = |k: &str| v[k].as_f64().unwrap();
    foadrc::Params {
        a0: 10.0,
        b0: 1.0,
        b: get("b"),
        k: get("K"),
        beta1: get("beta1"),
        beta2: get("beta2"),
    }
}
