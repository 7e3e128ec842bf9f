//! The stability verdict, shared by every route (roots in `w`, counts in `s`, delays).

use serde::Serialize;

/// The stability verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Every root certified outside the sector.
    Stable,
    /// Some root certified inside the sector.
    Unstable,
    /// A root at `w = 0`, or a root that cannot be separated from the sector boundary.
    Marginal,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Stable => "stable",
            Verdict::Unstable => "unstable",
            Verdict::Marginal => "marginal",
        })
    }
}
