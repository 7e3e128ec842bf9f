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
//! ## Layers
//! - core: [`order`], [`symbolic`], [`wpoly`], [`model`] (block equations), [`charpoly`],
//!   [`roots`] (certified roots), [`stability`] (Matignon verdict, margin, winding cross-check);
//! - analyses: [`frequency`], [`audit`], [`sweep`], [`simulate`] (with [`convolution`],
//!   [`fractional`], [`laplace`]);
//! - edges: [`plot`], [`figures`], [`cli`] (a thin layer over the library).
//!
//! ## Example: derive the IFADRC characteristic polynomial and compare with the paper
//! ```
//! use foadrc::{CharPoly, Controller, Order};
//! use foadrc::symbolic::SymPoly;
//! let cp = CharPoly::derive(Controller::Ifadrc, Order::parse("0.8").unwrap());
//! // eq. 15 of the paper, highest power: b w^(2q+p)
//! let top = cp.terms.last().unwrap();
//! assert_eq!(top.power, 14);
//! assert_eq!(top.coefficient, SymPoly::parse("b").unwrap());
//! ```
#![warn(missing_docs)]

pub mod audit;
pub mod charpoly;
pub mod cli;
pub mod convolution;
pub mod error;
pub mod figures;
pub mod fractional;
pub mod frequency;
pub mod laplace;
pub mod model;
pub mod order;
pub mod plot;
pub mod report;
pub mod roots;
pub mod simulate;
pub mod stability;
pub mod sweep;
pub mod symbolic;
pub mod wpoly;

pub use charpoly::{CharPoly, Params};
pub use error::{Error, Result};
pub use model::{BlockSystem, Controller, Signal, TransferFunction};
pub use order::Order;
pub use wpoly::SparsePoly;
