//! The largest proven box: [`RobustLoop::grow`] scales the box about its nominal point and
//! bisects on the proof.

use super::{RobustLoop, RobustOptions, RobustReport, RobustVerdict, Uncertain};
use crate::error::Result;
use serde::Serialize;

/// Largest scaling [`RobustLoop::grow`] tries.
pub const MAX_GROWTH: f64 = 64.0;

/// The result of [`RobustLoop::grow`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Growth {
    /// The largest proven scaling (`None`: not even the nominal point is proven stable).
    pub r: Option<f64>,
    /// Proofs run.
    pub proofs: usize,
    /// The verdict of the smallest box tried beyond `r` (its counterexample, if any).
    pub beyond: Option<RobustReport>,
    /// `r` reached [`MAX_GROWTH`] without failing.
    pub capped: bool,
}

impl RobustLoop {
    /// The same loop with every range scaled by `r` about the nominal point:
    /// `[nom - r (nom - lo), nom + r (hi - nom)]`.
    pub fn scaled(&self, r: f64) -> RobustLoop {
        let nominal = self.nominal();
        let mut out = self.clone();
        for (range, &nom) in out.ranges.iter_mut().zip(&nominal) {
            range.lo = nom - r * (nom - range.lo);
            range.hi = nom + r * (range.hi - nom);
            if range.param == Uncertain::Delay {
                range.lo = range.lo.max(0.0);
            }
        }
        out.set_nominal(&nominal);
        out
    }

    /// Pin the nominal values (so a scaled box keeps its centre of scaling).
    fn set_nominal(&mut self, nominal: &[f64]) {
        for (r, &v) in self.ranges.clone().iter().zip(nominal) {
            match &r.param {
                Uncertain::A0 => self.params.a0 = v,
                Uncertain::B0 => self.params.b0 = v,
                Uncertain::B => self.params.b = v,
                Uncertain::Delay => self.delay = v,
                Uncertain::Named(n) => {
                    self.values.insert(n.clone(), v);
                }
            }
        }
    }

    /// The largest scaling `r` of the box about its nominal point that is still proven
    /// (bisected to `1e-3` relative; searched up to `r = 64`), with the verdict just beyond.
    pub fn grow(&self, opts: &RobustOptions) -> Result<Growth> {
        self.validate()?;
        let proven = |r: f64| -> (bool, Option<RobustReport>) {
            match self.scaled(r).prove(opts) {
                Ok(rep) => (rep.verdict == RobustVerdict::RobustlyStable, Some(rep)),
                Err(_) => (false, None),
            }
        };
        let (ok0, rep0) = proven(0.0);
        if !ok0 {
            return Ok(Growth {
                r: None,
                proofs: 1,
                beyond: rep0,
                capped: false,
            });
        }
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let mut proofs = 1;
        let mut beyond;
        loop {
            proofs += 1;
            let (ok, rep) = proven(hi);
            if !ok {
                beyond = rep;
                break;
            }
            lo = hi;
            if hi >= MAX_GROWTH {
                return Ok(Growth {
                    r: Some(hi),
                    proofs,
                    beyond: None,
                    capped: true,
                });
            }
            hi *= 2.0;
        }
        while hi - lo > 1e-3 * hi {
            let mid = 0.5 * (lo + hi);
            proofs += 1;
            let (ok, rep) = proven(mid);
            if ok {
                lo = mid;
            } else {
                hi = mid;
                beyond = rep;
            }
        }
        Ok(Growth {
            r: Some(lo),
            proofs,
            beyond,
            capped: false,
        })
    }
}
