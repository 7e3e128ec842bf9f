//! Numeric loop parameters and the paper's Section V values, written once.

use crate::error::{require_finite, Error, Result};
use crate::math::symbolic::ParamValues;
use serde::Serialize;

/// The values of the paper's Section V loop, the default of every command and spec.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperValues {
    /// Plant order `mu`, as the text a user would type (read exactly: 4/5).
    pub mu: &'static str,
    /// Plant order as a number.
    pub mu_value: f64,
    /// `a0` in `b0 / (s^mu + a0)`.
    pub a0: f64,
    /// Plant gain `b0` (the controller's estimate `b` defaults to it).
    pub b0: f64,
    /// Proportional gain `K`.
    pub k: f64,
    /// Observer bandwidth `omega_o` (rad/s).
    pub omega_o: f64,
}

/// Section V of the paper: `mu = 0.8`, `a0 = 10`, `b0 = b = 1`, `K = 150`, `omega_o = 400`.
pub const PAPER: PaperValues = PaperValues {
    mu: "0.8",
    mu_value: 0.8,
    a0: 10.0,
    b0: 1.0,
    k: 150.0,
    omega_o: 400.0,
};

/// Numeric loop parameters, named as in the paper (`b` is the controller's estimate of `b0`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Params {
    /// Plant pole parameter `a0` in `b0 / (s^mu + a0)`; `a0 < 0` is an unstable plant.
    pub a0: f64,
    /// Plant gain `b0`.
    pub b0: f64,
    /// Controller's gain estimate `b` (nonzero: the law divides by it).
    pub b: f64,
    /// Proportional gain `K`.
    #[serde(rename = "K")]
    pub k: f64,
    /// Observer gain `beta1`.
    pub beta1: f64,
    /// Observer gain `beta2`.
    pub beta2: f64,
}

impl Params {
    /// Section V of the paper: `a0 = 10`, `b0 = b = 1`, `K = 150`, `omega_o = 400`.
    pub fn paper() -> Params {
        let p = PAPER;
        Params::with_omega_o(p.a0, p.b0, p.b0, p.k, p.omega_o)
    }

    /// Bandwidth parametrisation `beta1 = 2 omega_o`, `beta2 = omega_o^2`.
    pub fn with_omega_o(a0: f64, b0: f64, b: f64, k: f64, omega_o: f64) -> Params {
        Params {
            a0,
            b0,
            b,
            k,
            beta1: 2.0 * omega_o,
            beta2: omega_o * omega_o,
        }
    }

    /// The parameters a user gives: `b` defaults to `b0`; `beta1`, `beta2` default to the
    /// bandwidth parametrisation of `omega_o` (which is then checked; it is unused when both
    /// gains are given). Every value is validated.
    ///
    /// ```
    /// use foadrc::Params;
    /// let p = Params::from_gains(10.0, 1.0, None, 150.0, 400.0, None, None).unwrap();
    /// assert_eq!(p, Params::paper());
    /// assert!(Params::from_gains(10.0, 1.0, Some(0.0), 150.0, 400.0, None, None).is_err());
    /// ```
    pub fn from_gains(
        a0: f64,
        b0: f64,
        b: Option<f64>,
        k: f64,
        omega_o: f64,
        beta1: Option<f64>,
        beta2: Option<f64>,
    ) -> Result<Params> {
        let omega_o = if beta1.is_some() && beta2.is_some() {
            omega_o
        } else {
            validate_omega_o(omega_o)?
        };
        let mut params = Params::with_omega_o(a0, b0, b.unwrap_or(b0), k, omega_o);
        params.beta1 = beta1.unwrap_or(params.beta1);
        params.beta2 = beta2.unwrap_or(params.beta2);
        params.validate()?;
        Ok(params)
    }

    /// Check every parameter; the error names the parameter and the accepted range.
    pub fn validate(&self) -> Result<()> {
        require_finite("a0", self.a0)?;
        require_finite("b0", self.b0)?;
        require_finite("K", self.k)?;
        require_finite("beta1", self.beta1)?;
        require_finite("beta2", self.beta2)?;
        if !self.b.is_finite() || self.b == 0.0 {
            return Err(Error::invalid(
                "b",
                self.b,
                "a finite nonzero number (the law divides by b)",
            ));
        }
        Ok(())
    }

    /// As the values of the symbolic parameters.
    pub fn values(&self) -> ParamValues {
        ParamValues {
            a0: self.a0,
            b0: self.b0,
            b: self.b,
            k: self.k,
            beta1: self.beta1,
            beta2: self.beta2,
        }
    }
}

/// Check `omega_o` for the bandwidth parametrisation.
pub fn validate_omega_o(omega_o: f64) -> Result<f64> {
    if !omega_o.is_finite() || omega_o <= 0.0 || !(omega_o * omega_o).is_finite() {
        return Err(Error::invalid(
            "omega_o",
            omega_o,
            "a number > 0 (rad/s) whose square beta2 = omega_o^2 is finite",
        ));
    }
    Ok(omega_o)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_params_name_the_parameter() {
        let mut p = Params::paper();
        p.b = 0.0;
        assert!(p.validate().unwrap_err().to_string().contains("b = 0"));
        p = Params::paper();
        p.a0 = f64::NAN;
        assert!(p.validate().unwrap_err().to_string().contains("a0"));
        assert!(validate_omega_o(-1.0)
            .unwrap_err()
            .to_string()
            .contains("omega_o"));
    }
}
