//! The paper (layer 5): its printed formulas and their audit ([`audit`]), and the cases behind
//! its figures, computed as data that the report and `foadrc figures` share.

pub mod audit;
pub mod cases;
pub mod figures;
pub mod verification;
