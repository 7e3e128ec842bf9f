//! Math core (layer 1): nothing here knows about controllers or the paper.
//!
//! Exact orders ([`order`]), exact multivariate polynomials ([`symbolic`]), sparse polynomials in
//! `w` ([`wpoly`]) and on the ray of `j omega` ([`ray_poly`]), certified roots ([`roots`]), positive real roots by a proven scan at any degree ([`positive_roots`]), the principal branch ([`branch`]), grids and
//! bisection ([`grid`]), interval arithmetic with outward rounding ([`interval`]), the Hurwitz zeta function ([`zeta`]) and the Lerch sum ([`lerch`]) and the numerics the time domain needs: online convolution
//! ([`convolution`]), fractional-operator approximations ([`fractional`]) and Laplace inversion
//! ([`laplace`]); a small memo of values shared between computations (`memo`).
//!
//! Naming: a function `f_into(.., out)` does what `f(..)` does but writes into caller-owned
//! buffers (`out` is cleared first), so hot loops allocate nothing.

pub mod branch;
pub mod convolution;
pub mod fractional;
pub mod grid;
pub mod interval;
pub mod laplace;
pub mod lerch;
pub(crate) mod memo;
pub mod order;
pub mod positive_roots;
pub mod ray_count;
pub mod ray_poly;
mod root_starts;
pub mod roots;
pub mod symbolic;
pub mod wpoly;
pub mod zeta;
