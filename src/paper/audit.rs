//! An audit of the paper's printed closed forms against the transfer functions the toolkit derives.
//!
//! Each printed formula is implemented *as written* ([`printed`]) and compared with the derived
//! transfer function over a wide frequency range and several parameter sets. Where they differ,
//! the corrected closed form ([`corrected`]) is given; it is itself checked against the
//! derivation. Neither side is assumed right: the derivation has tests of its own
//! (`tests/derivation.rs`), the printed form is only a claim.

use crate::analysis::frequency::{transfer_function, CompiledTf, Object};
use crate::math::branch::jw_pow;
use crate::math::order::Order;
use crate::math::symbolic::SymPoly;
use crate::model::{observer_alone, Controller, Signal};
use crate::model::{CharPoly, Params};
use num_complex::Complex64;
use serde::Serialize;

type C = Complex64;

/// The printed forms, literally. `omega_o` is the observer bandwidth (`beta1 = 2 omega_o`,
/// `beta2 = omega_o^2`), `omega` the frequency in rad/s.
pub mod printed {
    use super::*;

    /// eq. 17: `G_io = (b0 s + omega_o^2) / (s (b0 omega_o^2 + a0 b (s + 2 omega_o) + b s^mu (s + 2 omega_o)))`.
    pub fn eq17_g_io(omega: f64, mu: f64, a0: f64, b0: f64, b: f64, omega_o: f64) -> C {
        let s = C::new(0.0, omega);
        let r = jw_pow(omega, mu);
        (b0 * s + omega_o * omega_o)
            / (s * (b0 * omega_o * omega_o
                + a0 * b * (s + 2.0 * omega_o)
                + b * r * (s + 2.0 * omega_o)))
    }

    /// eq. 19: `G_ifo = b0 (s^(1+mu) + 2 omega_o s + omega_o^2) / (s (b0 omega_o (2 s - 2 s^mu + omega_o)
    /// + a0 b (s + 2 omega_o) + b s^mu (s + 2 omega_o)))`.
    pub fn eq19_g_ifo(omega: f64, mu: f64, a0: f64, b0: f64, b: f64, omega_o: f64) -> C {
        let s = C::new(0.0, omega);
        let r = jw_pow(omega, mu);
        b0 * (s * r + 2.0 * omega_o * s + omega_o * omega_o)
            / (s * (b0 * omega_o * (2.0 * s - 2.0 * r + omega_o)
                + a0 * b * (s + 2.0 * omega_o)
                + b * r * (s + 2.0 * omega_o)))
    }

    /// eq. 22-23 (b = b0): `e_io = N1 / D1`.
    pub fn eq22_e_io(omega: f64, mu: f64, a0: f64, omega_o: f64) -> f64 {
        let (b1, b2) = (2.0 * omega_o, omega_o * omega_o);
        let (c, s) = (
            (std::f64::consts::PI * mu / 2.0).cos(),
            (std::f64::consts::PI * mu / 2.0).sin(),
        );
        let wm = omega.powf(mu);
        let n1 = (b1 * b1 + omega * omega)
            * (a0 * a0 + omega * omega + omega.powf(2.0 * mu) - 2.0 * wm * (omega * c - a0 * s));
        let d1 = (a0 * b1 + b2 + wm * (omega * c + a0 * s)).powi(2)
            + (2.0 * b1 * omega + wm * (a0 * c - omega * s)).powi(2);
        n1 / d1
    }

    /// eq. 24-25 (b = b0): `e_ifo = N2 / D2`.
    pub fn eq24_e_ifo(omega: f64, mu: f64, a0: f64, omega_o: f64) -> f64 {
        let (b1, b2) = (2.0 * omega_o, omega_o * omega_o);
        let (c, s) = (
            (std::f64::consts::PI * mu / 2.0).cos(),
            (std::f64::consts::PI * mu / 2.0).sin(),
        );
        let n2 = a0 * a0 * (b1 * b1 + omega * omega);
        let d2 = (a0 * b1 + b2 + omega.powf(1.0 + mu) * c).powi(2)
            + omega * omega * (a0 + 2.0 * b1 - omega.powf(mu) * s).powi(2);
        n2 / d2
    }
}

/// Corrected closed forms, derived by hand from the block equations and checked against them.
pub mod corrected {
    use super::*;

    /// `G_io = Y/U0 = b0 (s^2 + beta1 s + beta2) / (s [b (s^mu + a0)(s + beta1) + b0 beta2])`;
    /// with the bandwidth parametrisation the numerator is `b0 (s + omega_o)^2`.
    pub fn g_io(omega: f64, mu: f64, a0: f64, b0: f64, b: f64, beta1: f64, beta2: f64) -> C {
        let s = C::new(0.0, omega);
        let r = jw_pow(omega, mu);
        b0 * (s * s + beta1 * s + beta2) / (s * (b * (r + a0) * (s + beta1) + b0 * beta2))
    }

    /// `e_io = (beta1^2 + w^2) [a0^2 + w^2 + w^(2mu) + 2 w^mu (a0 cos(pi mu/2) - w sin(pi mu/2))]
    /// / ([a0 beta1 + beta2 + w^mu (beta1 cos - w sin)]^2 + [a0 w + w^mu (beta1 sin + w cos)]^2)`, b = b0.
    pub fn e_io(omega: f64, mu: f64, a0: f64, beta1: f64, beta2: f64) -> f64 {
        let (c, s) = (
            (std::f64::consts::PI * mu / 2.0).cos(),
            (std::f64::consts::PI * mu / 2.0).sin(),
        );
        let wm = omega.powf(mu);
        let n = (beta1 * beta1 + omega * omega)
            * (a0 * a0 + omega * omega + wm * wm + 2.0 * wm * (a0 * c - omega * s));
        let d = (a0 * beta1 + beta2 + wm * (beta1 * c - omega * s)).powi(2)
            + (a0 * omega + wm * (beta1 * s + omega * c)).powi(2);
        n / d
    }

    /// `e_ifo = a0^2 (beta1^2 + w^2) / ((a0 beta1 + beta2 - w^(1+mu) sin(pi mu/2))^2
    /// + w^2 (a0 + beta1 + w^mu cos(pi mu/2))^2)`, b = b0.
    pub fn e_ifo(omega: f64, mu: f64, a0: f64, beta1: f64, beta2: f64) -> f64 {
        let (c, s) = (
            (std::f64::consts::PI * mu / 2.0).cos(),
            (std::f64::consts::PI * mu / 2.0).sin(),
        );
        let n = a0 * a0 * (beta1 * beta1 + omega * omega);
        let d = (a0 * beta1 + beta2 - omega.powf(1.0 + mu) * s).powi(2)
            + omega * omega * (a0 + beta1 + omega.powf(mu) * c).powi(2);
        n / d
    }
}

/// One line of the audit table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AuditRow {
    /// Equation label (`"eq. 17"`).
    pub equation: String,
    /// What the printed equation claims.
    pub claim: String,
    /// True when the printed form matches the derivation to `AGREE_TOL` everywhere tested.
    pub agrees: bool,
    /// Largest relative difference `|printed - derived| / |derived|` over all tested points.
    pub max_rel_diff: f64,
    /// Frequency (rad/s) and parameter set of the largest difference.
    pub worst_at: String,
    /// The corrected form the toolkit derives, when the printed one disagrees.
    pub corrected: Option<String>,
    /// Further remarks.
    pub note: String,
}

impl AuditRow {
    /// A row from a numeric comparison: `worst` is the largest relative difference and where;
    /// the correction is shown only when the printed form disagrees.
    fn numeric(
        equation: &str,
        claim: &str,
        worst: (f64, String),
        correction: Option<&str>,
        note: String,
    ) -> AuditRow {
        let agrees = worst.0 < AGREE_TOL;
        AuditRow {
            equation: equation.into(),
            claim: claim.into(),
            agrees,
            max_rel_diff: worst.0,
            worst_at: worst.1,
            corrected: if agrees {
                None
            } else {
                correction.map(String::from)
            },
            note,
        }
    }
}

/// Relative difference under which a printed form counts as agreeing (rounding of two
/// independent double-precision evaluations of rational functions with moderate conditioning).
pub const AGREE_TOL: f64 = 1e-9;

/// Parameter sets of the audit: `(mu, a0, b0, b, omega_o)`.
pub const AUDIT_SETS: [(f64, f64, f64, f64, f64); 6] = [
    (0.6, 10.0, 1.0, 1.0, 1600.0),
    (0.8, 10.0, 1.0, 1.0, 400.0),
    (0.3, 100.0, 1.0, 1.0, 50.0),
    (0.9, -5.0, 2.0, 2.0, 3000.0),
    (0.5, 1.0, 0.5, 0.5, 10.0),
    (0.75, 20.0, 1.0, 1.0, 1600.0),
];

/// Frequencies of the audit: 1e-3 to 1e7 rad/s, 20 per decade.
pub fn audit_frequencies() -> Vec<f64> {
    (0..=200)
        .map(|k| 10f64.powf(-3.0 + k as f64 / 20.0))
        .collect()
}

fn compare(pairs: impl Iterator<Item = (f64, String, C, C)>) -> (f64, String) {
    let mut worst = (0.0, String::new());
    for (w, set, printed, derived) in pairs {
        let d = (printed - derived).norm() / derived.norm();
        let d = if d.is_nan() { f64::INFINITY } else { d };
        if d > worst.0 || worst.1.is_empty() {
            worst = (d, format!("omega = {w:.3e} rad/s, {set}"));
        }
    }
    worst
}

fn controller_of(eq: &str) -> Controller {
    if eq == "eq. 17" {
        Controller::Iadrc
    } else {
        Controller::Ifadrc
    }
}

fn set_label(mu: f64, a0: f64, b0: f64, b: f64, omega_o: f64) -> String {
    format!("mu = {mu}, a0 = {a0}, b0 = {b0}, b = {b}, omega_o = {omega_o}")
}

/// The printed eq. 15 by power of `w` for `mu = p/q = 4/5` (powers 2q+p, 2q, q+p, q, 0).
pub const PRINTED_EQ15: [(u32, &str); 5] = [
    (14, "b"),
    (10, "b0*beta1 + a0*b"),
    (9, "b*K + beta1*b - beta1*b0"),
    (5, "a0*b*beta1 + a0*b*K + K*b0*beta1 + b0*beta2"),
    (0, "b0*beta2*K"),
];

/// Run the audit: one row per printed equation.
pub fn run() -> Vec<AuditRow> {
    let omega = audit_frequencies();
    let mut rows = Vec::new();
    eq15(&mut rows);
    observers(&omega, &mut rows);
    compensated_objects(&omega, &mut rows);
    mse_closed_forms(&omega, &mut rows);
    rows
}

/// eq. 15: symbolic, term by term.
fn eq15(rows: &mut Vec<AuditRow>) {
    let cp = CharPoly::derive(Controller::Ifadrc, Order::from_fraction(4, 5).expect("4/5"));
    let agrees15 = cp.terms.len() == PRINTED_EQ15.len()
        && PRINTED_EQ15.iter().all(|(p, e)| {
            cp.terms.iter().any(|t| {
                t.power == *p
                    && t.coefficient.exact()
                        == Some(&SymPoly::parse(e).expect("printed eq. 15 parses"))
            })
        });
    rows.push(AuditRow {
        equation: "eq. 15".into(),
        claim: "IFADRC characteristic polynomial in w = s^(1/q)".into(),
        agrees: agrees15,
        max_rel_diff: if agrees15 { 0.0 } else { f64::INFINITY },
        worst_at:
            "symbolic comparison (mu = 4/5; the exponents 2q+p, 2q, q+p, q, 0 hold for every p/q)"
                .into(),
        corrected: None,
        note: "compared term by term as exact polynomials in a0 b0 b K beta1 beta2".into(),
    });
}

/// eq. 16 and 18: the observers.
fn observers(omega: &[f64], rows: &mut Vec<AuditRow>) {
    for (eq, controller, lines) in [
        ("eq. 16", Controller::Iadrc, "IESO: Z1, Z2 in terms of Y, U"),
        (
            "eq. 18",
            Controller::Ifadrc,
            "IFESO: Z1, Z2, Q in terms of Y, U (s^alpha read as s^mu)",
        ),
    ] {
        let sys = observer_alone(controller);
        let mut worst = (0.0f64, String::new());
        for &(mu, a0, b0, b, omega_o) in &AUDIT_SETS {
            let p = Params::with_omega_o(a0, b0, b, 1.0, omega_o);
            let (w1, w2) = (2.0 * omega_o, omega_o * omega_o);
            let mut outputs = vec![
                (Signal::Y, Signal::Z1),
                (Signal::U, Signal::Z1),
                (Signal::Y, Signal::Z2),
                (Signal::U, Signal::Z2),
            ];
            if controller == Controller::Ifadrc {
                outputs.push((Signal::Y, Signal::QHAT));
            }
            for (from, to) in outputs {
                let tf =
                    CompiledTf::new(&sys.transfer(from, to).expect("observer transfer"), mu, &p);
                let (c, d) = compare(omega.iter().map(|&w| {
                    let s = C::new(0.0, w);
                    let r = jw_pow(w, mu);
                    let den = if controller == Controller::Iadrc {
                        s * s + w1 * s + w2
                    } else {
                        s * r + w1 * s + w2
                    };
                    let z1y = (w1 * s + w2) / den;
                    let printed = match (from, to) {
                        (Signal::Y, Signal::Z1) => z1y,
                        (Signal::U, Signal::Z1) => b * s / den,
                        (Signal::Y, Signal::Z2) if controller == Controller::Iadrc => w2 * s / den,
                        (Signal::Y, Signal::Z2) => w2 * r / den,
                        (Signal::U, Signal::Z2) => -w2 * b / den,
                        _ => (s - r) * z1y,
                    };
                    (w, set_label(mu, a0, b0, b, omega_o), printed, tf.at(w))
                }));
                if c > worst.0 || worst.1.is_empty() {
                    worst = (c, d);
                }
            }
        }
        let note = if controller == Controller::Ifadrc {
            "the printed Z2/Y numerator omega_o^2 s^alpha has an undefined alpha; it agrees with alpha = mu".into()
        } else {
            String::new()
        };
        rows.push(AuditRow::numeric(eq, lines, worst, None, note));
    }
}

/// eq. 17 and 19: the compensated objects (any b).
fn compensated_objects(omega: &[f64], rows: &mut Vec<AuditRow>) {
    let g_io = transfer_function(Controller::Iadrc, Object::Compensated).expect("G_io");
    let g_ifo = transfer_function(Controller::Ifadrc, Object::Compensated).expect("G_ifo");
    type Printed = fn(f64, f64, f64, f64, f64, f64) -> C;
    let objects: [(&str, &str, &crate::model::TransferFunction, Printed, Option<&str>); 2] = [
        (
            "eq. 17",
            "compensated object G_io = Y/U0 of the IADRC",
            &g_io,
            printed::eq17_g_io,
            Some("G_io = b0 (s^2 + 2 omega_o s + omega_o^2) / (s [b0 omega_o^2 + a0 b (s + 2 omega_o) + b s^mu (s + 2 omega_o)]): the numerator is b0 (s + omega_o)^2, not b0 s + omega_o^2"),
        ),
        ("eq. 19", "compensated object G_ifo = Y/U0 of the IFADRC", &g_ifo, printed::eq19_g_ifo, None),
    ];
    for (eq, claim, tf, printed_fn, correction) in objects {
        let mut worst = (0.0f64, String::new());
        let mut corrected_worst = 0.0f64;
        for &(mu, a0, b0, b, omega_o) in &AUDIT_SETS {
            for b_ratio in [1.0, 0.5, 3.0] {
                let bb = b * b_ratio;
                let p = Params::with_omega_o(a0, b0, bb, 1.0, omega_o);
                let ctf = CompiledTf::new(tf, mu, &p);
                let (c, d) = compare(omega.iter().map(|&w| {
                    (
                        w,
                        set_label(mu, a0, b0, bb, omega_o),
                        printed_fn(w, mu, a0, b0, bb, omega_o),
                        ctf.at(w),
                    )
                }));
                if c > worst.0 || worst.1.is_empty() {
                    worst = (c, d);
                }
                if controller_of(eq) == Controller::Iadrc {
                    for &w in omega {
                        let derived = ctf.at(w);
                        let fixed = corrected::g_io(w, mu, a0, b0, bb, p.beta1, p.beta2);
                        corrected_worst =
                            corrected_worst.max((fixed - derived).norm() / derived.norm());
                    }
                }
            }
        }
        let mut note = String::from(
            "the paper writes U_o(s)/Y(s) for what is Y(s)/U_o(s), the map from u0 to y",
        );
        if controller_of(eq) == Controller::Iadrc {
            note.push_str(&format!(
                "; the corrected form matches the derivation to {corrected_worst:.1e} (relative)"
            ));
        }
        rows.push(AuditRow::numeric(eq, claim, worst, correction, note));
    }
}

/// eq. 22-23 and 24-25: the MSE closed forms with b = b0.
fn mse_closed_forms(omega: &[f64], rows: &mut Vec<AuditRow>) {
    type PrintedE = fn(f64, f64, f64, f64) -> f64;
    type CorrectedE = fn(f64, f64, f64, f64, f64) -> f64;
    let mses: [(&str, &str, Controller, PrintedE, CorrectedE, &str); 2] = [
        (
            "eq. 22-23",
            "MSE e_io = |1 - j w G_io|^2 of the IADRC (b = b0)",
            Controller::Iadrc,
            printed::eq22_e_io,
            corrected::e_io,
            "e_io = (beta1^2 + w^2) [a0^2 + w^2 + w^(2 mu) + 2 w^mu (a0 cos(pi mu/2) - w sin(pi mu/2))] / ([a0 beta1 + beta2 + w^mu (beta1 cos(pi mu/2) - w sin(pi mu/2))]^2 + [a0 w + w^mu (beta1 sin(pi mu/2) + w cos(pi mu/2))]^2)",
        ),
        (
            "eq. 24-25",
            "MSE e_ifo = |1 - j w G_ifo|^2 of the IFADRC (b = b0)",
            Controller::Ifadrc,
            printed::eq24_e_ifo,
            corrected::e_ifo,
            "e_ifo = a0^2 (beta1^2 + w^2) / ([a0 beta1 + beta2 - w^(1+mu) sin(pi mu/2)]^2 + w^2 [a0 + beta1 + w^mu cos(pi mu/2)]^2)",
        ),
    ];
    for (eq, claim, controller, printed_fn, corrected_fn, correction) in mses {
        let tf = transfer_function(controller, Object::Compensated).expect("compensated");
        let mut worst = (0.0f64, String::new());
        let mut corrected_worst = 0.0f64;
        for &(mu, a0, b0, _, omega_o) in &AUDIT_SETS {
            let p = Params::with_omega_o(a0, b0, b0, 1.0, omega_o);
            let ctf = CompiledTf::new(&tf, mu, &p);
            let derived: Vec<f64> = omega
                .iter()
                .map(|&w| (C::new(1.0, 0.0) - C::new(0.0, w) * ctf.at(w)).norm_sqr())
                .collect();
            let (c, d) = compare(omega.iter().zip(&derived).map(|(&w, &e)| {
                (
                    w,
                    set_label(mu, a0, b0, b0, omega_o),
                    C::new(printed_fn(w, mu, a0, omega_o), 0.0),
                    C::new(e, 0.0),
                )
            }));
            if c > worst.0 || worst.1.is_empty() {
                worst = (c, d);
            }
            for (&w, &e) in omega.iter().zip(&derived) {
                let rel = (corrected_fn(w, mu, a0, p.beta1, p.beta2) - e).abs() / e;
                corrected_worst = corrected_worst.max(rel);
            }
        }
        let note = format!(
            "the corrected form matches the derivation to {corrected_worst:.1e} (relative)"
        );
        rows.push(AuditRow::numeric(eq, claim, worst, Some(correction), note));
    }
}

/// The audit as a Markdown table.
pub fn to_markdown(rows: &[AuditRow]) -> String {
    let mut out = String::from("| equation | claim | verdict | max relative difference | where | corrected form / note |\n|---|---|---|---|---|---|\n");
    for r in rows {
        let verdict = if r.agrees { "agrees" } else { "**disagrees**" };
        let fix = match &r.corrected {
            Some(c) => format!("`{c}`; {}", r.note),
            None => r.note.clone(),
        };
        out.push_str(&format!(
            "| {} | {} | {} | {:.2e} | {} | {} |\n",
            r.equation, r.claim, verdict, r.max_rel_diff, r.worst_at, fix
        ));
    }
    out
}
