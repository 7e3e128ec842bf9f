//! Analyses (layer 3): each takes a loop and returns a plain, serialisable result; drawing is
//! elsewhere ([`crate::output`]).
//!
//! - [`stability`]: certified roots in `w`, Matignon verdict and margin, argument-principle count.
//! - [`discrete`]: the discrete controller's coefficients, memory and precision, the target's arithmetic.
//! - [`delay`]: loops with an input delay: argument-principle verdict and critical delay.
//! - [`margins`]: gain, phase and delay margins, Ms, Mt, bandwidth, noise gain (the loop gain
//!   on the ray and the delayed phase scan in `phase_scan`).
//! - [`robust`]: stability and `Ms` proven over a box of plant parameters (zero exclusion).
//! - [`frequency`]: transfer functions of a loop on `s = j omega`, Bode data, the mismatch `Delta`.
//! - [`sampled`]: the sampled loop's certified verdict (discrete Nyquist) and margins.
//! - [`simulate`]: the sampled loop (exact ZOH plant, discrete controller) and its metrics.
//! - [`identify`]: a plant and its uncertainty from logged or frequency data.

pub mod delay;
pub mod discrete;
pub mod frequency;
pub mod identify;
pub mod margins;
mod phase_scan;
pub mod robust;
pub mod s_route;
pub mod sampled;
pub mod simulate;
pub mod stability;
pub mod verdict;
