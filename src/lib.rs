//! # foadrc
//!
//! Stability and frequency analysis of fractional-order active disturbance rejection control
//! (ADRC), after Li & Zhu, *A new active disturbance controller based on an improved
//! fraction-order extended state observer*.
//!
//! ## Conventions (stated once)
//! - The plant is `G(s) = b0 / (s^mu + a0)` with an external disturbance `w` entering as
//!   `y^(mu) + a0 y = b0 u + w` (eq. 2).
//! - `s^mu` is the principal branch: `(j omega)^mu = omega^mu e^{j pi mu / 2}`; omega in rad/s.
//! - `mu = p/q` exactly (integers, see [`Order`]); `w = s^(1/q)`, so `s = w^q`, `s^mu = w^p`.
//! - A loop is BIBO stable iff every root of its characteristic polynomial in `w` satisfies
//!   `|arg w| > pi / (2q)` (Matignon); roots at `w = 0` are poles at `s = 0`.
//! - Observer gains default to the bandwidth parametrisation `beta1 = 2 omega_o`,
//!   `beta2 = omega_o^2`, and `b = b0` unless set.
//!
//! - Errors: bad input is an [`Error::InvalidParameter`] naming the parameter and the accepted
//!   range (never a panic, a NaN or a silent clamp).
//!
//! ## Layers (folders; each imports only from the layers above it in this list)
//! 1. [`math`]: exact orders, symbolic and sparse polynomials, certified roots, the principal
//!    branch, grids and bisection, convolution, fractional operators, Laplace inversion.
//! 2. [`model`]: loops as data: block equations, the paper's plant, observers and laws,
//!    [`Params`] with the paper's values ([`PAPER`], written once), a user's plant and delay
//!    ([`model::Plant`]), characteristic polynomials.
//! 3. [`analysis`]: stability (verdict, margin), delayed loops (argument principle, critical
//!    delay), frequency (Bode, mismatch), simulation.
//! 4. [`sweep`]: grids of loops in parallel (spec, engine, chunk store), boundaries, tuning.
//! 5. [`paper`]: the paper's printed formulas (audit) and the cases behind its figures.
//! 6. [`output`]: plots and CSV, drawing figures and maps from computed data.
//! 7. [`report`]: the main job, `foadrc report`.
//!
//! [`error`], [`format`](mod@format) (how numbers are written) and [`io`] (atomic file
//! writes) are shared by all. The command line is [`cli`] (`src/cli/`), on top of every layer,
//! in the library so that the Python package runs the same commands
//! ([`cli::document`]); `src/main.rs` is a thin wrapper over it. `tests/layers.rs` checks the
//! import direction, `tests/house.rs` the rooms' sizes and that no two files of a folder import
//! each other.
//!
//! ## Worked example: check a design end to end
//! The paper's Section V loop (IFADRC, `1/(s^0.8 + 10)`, `K = 150`, `omega_o = 400`): derive
//! the characteristic polynomial and compare it with eq. 15, decide stability with a margin,
//! see how far the controller's gain estimate `b` may be off, check the frequency-domain claim of
//! Fig. 4, and simulate the sampled loop at 8 kHz.
//! ```
//! use foadrc::analysis::frequency::{mismatch, Target};
//! use foadrc::analysis::simulate::{simulate, SimConfig};
//! use foadrc::analysis::stability::{analyze, Verdict};
//! use foadrc::math::symbolic::SymPoly;
//! use foadrc::sweep::{boundaries, Base, Param};
//! use foadrc::{CharPoly, Controller, Order, Params};
//!
//! # fn main() -> Result<(), foadrc::Error> {
//! let order = Order::parse("0.8")?; // exactly 4/5: q = 5, w = s^(1/5)
//! let params = Params::paper(); // a0 = 10, b0 = b = 1, K = 150, beta1 = 800, beta2 = 160000
//!
//! // 1. eq. 15: highest term b w^(2q+p), constant term b0 beta2 K.
//! let cp = CharPoly::derive(Controller::Ifadrc, order);
//! assert_eq!(cp.nominal_degree(), 14);
//! assert_eq!(cp.terms[0].coefficient.exact(), Some(&SymPoly::parse("b0*beta2*K")?));
//!
//! // 2. Matignon: every root outside |arg w| <= pi/(2q), with a margin in radians.
//! let report = analyze(Controller::Ifadrc, order, &params)?;
//! assert_eq!(report.verdict, Verdict::Stable);
//! assert!(report.certified && (report.margin.unwrap() - 0.302845).abs() < 1e-6);
//! // The argument principle on the sector rays counts the same roots as the eigenvalues.
//! assert_eq!(report.unstable_count_winding, Some(report.unstable_count_eig));
//!
//! // 3. An unstable plant 1/(s^0.8 - 10) with omega_o = 20: the loop is lost when b > ~4.05.
//! let base = Base { a0: -10.0, omega_o: 20.0, ..Base::default() };
//! let crossings = boundaries(Controller::Ifadrc, &base, Param::B, 0.1, 100.0, 200)?;
//! assert!((crossings[0].critical - 4.0502).abs() < 1e-3);
//!
//! // 4. Fig. 4: the IFESO matches 1/s far better than the IESO at 100 rad/s.
//! let p4 = Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 1600.0);
//! let e_ifo = mismatch(Controller::Ifadrc, 0.6, &p4, &[100.0], Target::Integrator)?.mse[0];
//! let e_io = mismatch(Controller::Iadrc, 0.6, &p4, &[100.0], Target::Integrator)?.mse[0];
//! assert!(e_io > 50.0 * e_ifo);
//!
//! // 5. The sampled loop at 8 kHz (exact plant, Grünwald–Letnikov controller) settles in < 30 ms.
//! let mut cfg = SimConfig::paper(Controller::Ifadrc);
//! cfg.t_end = 0.05;
//! let settling = simulate(&cfg)?.metrics.settling_time.unwrap();
//! assert!(settling < 0.03);
//!
//! // 6. Your plant: the same IFADRC (designed for mu = 0.8, b = 1) on a two-term plant with a
//! //    0.2 ms input delay: a certified verdict by the argument principle, and the critical delay.
//! use foadrc::analysis::delay::analyze_delayed;
//! use foadrc::model::Plant;
//! let plant = Plant::parse("1/(s^0.9 + 10)")?.with_delay(2e-4)?;
//! let cp = CharPoly::with_plant(Controller::Ifadrc, order, &plant, 100)?; // w = s^(1/10)
//! let delayed = analyze_delayed(&cp, &params)?;
//! assert_eq!(delayed.verdict, Verdict::Stable);
//! assert!((delayed.critical_delay.unwrap() - 2.783016e-3).abs() < 1e-8);
//! # Ok(())
//! # }
//! ```
//!
//! ## Example: derive the IFADRC characteristic polynomial and compare with the paper
//! ```
//! use foadrc::{CharPoly, Controller, Order};
//! use foadrc::math::symbolic::SymPoly;
//! let cp = CharPoly::derive(Controller::Ifadrc, Order::parse("0.8").unwrap());
//! // eq. 15 of the paper, highest power: b w^(2q+p)
//! let top = cp.terms.last().unwrap();
//! assert_eq!(top.power, 14);
//! assert_eq!(top.coefficient.exact(), Some(&SymPoly::parse("b").unwrap()));
//! ```
#![warn(missing_docs)]

pub mod error;

pub mod format;

pub mod io;

pub mod math;

pub mod model;

pub mod analysis;

pub mod sweep;

pub mod paper;

pub mod output;

pub mod report;

pub mod cli;

// The command-line modules name the library by its crate name, as the binary did.
extern crate self as foadrc;

pub use error::{Error, Result};
pub use math::order::Order;
pub use math::wpoly::SparsePoly;
pub use model::{BlockSystem, CharPoly, Controller, Params, Signal, TransferFunction, PAPER};
