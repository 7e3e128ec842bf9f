//! The paper's loops as block equations: the plant (eq. 2), the three observers (eq. 5, 8, 10),
//! the disturbance-compensating law (eq. 6) and the proportional law, assembled into the systems
//! the analyses use (closed loop, compensated object, controller alone, observer alone).

use super::blocks::{BlockSystem, Equation, Lin, Signal};
use crate::error::{Error, Result};
use crate::math::symbolic::vars::*;
use std::fmt;

/// An extended state observer variant: its equations and what the control law subtracts.
///
/// Implement this to add a new observer; the characteristic polynomial and every transfer
/// function then follow from [`closed_loop`] / [`compensated_object`] without hand derivation.
pub trait ObserverModel {
    /// Short name (`"IESO"`).
    fn name(&self) -> &'static str;
    /// The observer's block equations, driven by `y` and `u`.
    fn equations(&self) -> Vec<Equation>;
    /// The estimate the control law removes: `u = (u0 - compensation) / b`.
    fn compensation(&self) -> Lin;
}

/// The three controllers of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Controller {
    /// Integer-order ESO (eq. 8) + proportional law.
    Iadrc,
    /// Fractional-order ESO (eq. 10) + proportional law.
    Fadrc,
    /// Improved fractional-order ESO with `q_hat` (eq. 5-6) + proportional law.
    Ifadrc,
}

impl Controller {
    /// All three, in the paper's order of comparison.
    pub const ALL: [Controller; 3] = [Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc];

    /// Lower-case name as used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Controller::Iadrc => "iadrc",
            Controller::Fadrc => "fadrc",
            Controller::Ifadrc => "ifadrc",
        }
    }

    /// The observer this controller uses.
    pub fn observer(self) -> Box<dyn ObserverModel> {
        match self {
            Controller::Iadrc => Box::new(Ieso),
            Controller::Fadrc => Box::new(Feso),
            Controller::Ifadrc => Box::new(Ifeso),
        }
    }
}

impl std::str::FromStr for Controller {
    type Err = Error;
    fn from_str(s: &str) -> Result<Controller> {
        match s.to_ascii_lowercase().as_str() {
            "iadrc" => Ok(Controller::Iadrc),
            "fadrc" => Ok(Controller::Fadrc),
            "ifadrc" => Ok(Controller::Ifadrc),
            _ => Err(Error::invalid(
                "controller",
                s,
                "one of iadrc, fadrc, ifadrc",
            )),
        }
    }
}

impl fmt::Display for Controller {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

use Signal as Sig;

/// IESO, eq. 8: `z1' = z2 + b u + beta1 (y - z1)`, `z2' = beta2 (y - z1)`.
pub struct Ieso;
impl ObserverModel for Ieso {
    fn name(&self) -> &'static str {
        "IESO"
    }
    fn equations(&self) -> Vec<Equation> {
        vec![
            Equation::new(
                "IESO z1 (eq. 8)",
                s() * Sig::Z1,
                Sig::Z2 + b() * Sig::U + beta1() * (Sig::Y - Sig::Z1),
            ),
            Equation::new(
                "IESO z2 (eq. 8)",
                s() * Sig::Z2,
                beta2() * (Sig::Y - Sig::Z1),
            ),
        ]
    }
    fn compensation(&self) -> Lin {
        Sig::Z2.into()
    }
}

/// FESO, eq. 10: `z1^(mu) = z2 + b u + beta1 (y - z1)`, `z2^(mu) = beta2 (y - z1)`.
pub struct Feso;
impl ObserverModel for Feso {
    fn name(&self) -> &'static str {
        "FESO"
    }
    fn equations(&self) -> Vec<Equation> {
        vec![
            Equation::new(
                "FESO z1 (eq. 10)",
                r() * Sig::Z1,
                Sig::Z2 + b() * Sig::U + beta1() * (Sig::Y - Sig::Z1),
            ),
            Equation::new(
                "FESO z2 (eq. 10)",
                r() * Sig::Z2,
                beta2() * (Sig::Y - Sig::Z1),
            ),
        ]
    }
    fn compensation(&self) -> Lin {
        Sig::Z2.into()
    }
}

/// IFESO, eq. 5: `z1' = z2 + b u + q_hat + beta1 (y - z1)`, `z2' = beta2 (y - z1)`,
/// `q_hat = z1' - z1^(mu)`; the law (eq. 6) also removes `q_hat`.
pub struct Ifeso;
impl ObserverModel for Ifeso {
    fn name(&self) -> &'static str {
        "IFESO"
    }
    fn equations(&self) -> Vec<Equation> {
        vec![
            Equation::new(
                "IFESO z1 (eq. 5)",
                s() * Sig::Z1,
                Sig::Z2 + b() * Sig::U + Sig::QHAT + beta1() * (Sig::Y - Sig::Z1),
            ),
            Equation::new(
                "IFESO z2 (eq. 5)",
                s() * Sig::Z2,
                beta2() * (Sig::Y - Sig::Z1),
            ),
            Equation::new("IFESO q_hat (eq. 5)", Sig::QHAT, (s() - r()) * Sig::Z1),
        ]
    }
    fn compensation(&self) -> Lin {
        Sig::Z2 + Sig::QHAT
    }
}

/// The plant, eq. 2: `y^(mu) + a0 y = b0 u + d`.
pub fn plant_equation() -> Equation {
    Equation::new(
        "plant (eq. 2)",
        (r() + a0()) * Sig::Y,
        b0() * Sig::U + Sig::D,
    )
}

/// The disturbance-compensating law, eq. 6: `b u = u0 - compensation`.
fn compensation_law(observer: &dyn ObserverModel) -> Equation {
    Equation::new(
        "control law (eq. 6)",
        b() * Sig::U,
        Lin::from(Sig::U0) - observer.compensation(),
    )
}

fn proportional_law() -> Equation {
    Equation::new("proportional law", Sig::U0, k() * (Sig::V - Sig::Z1))
}

/// The compensated object (plant + observer + eq. 6), inputs `u0` and `d`: `G_o = Y/U0`.
pub fn compensated_object(controller: Controller) -> BlockSystem {
    compensated_object_with(controller, plant_equation())
}

/// [`compensated_object`] on another plant equation (see [`crate::model::Plant::symbolic`]).
pub fn compensated_object_with(controller: Controller, plant: Equation) -> BlockSystem {
    let obs = controller.observer();
    let mut eqs = vec![plant, compensation_law(obs.as_ref())];
    eqs.extend(obs.equations());
    BlockSystem::new(eqs, &[Sig::U0, Sig::D]).expect("built-in compensated object is square")
}

/// The closed loop: compensated object + `u0 = K (v - z1)`, inputs `v` and `d`.
pub fn closed_loop(controller: Controller) -> BlockSystem {
    closed_loop_with(controller, plant_equation())
}

/// [`closed_loop`] on another plant equation (see [`crate::model::Plant::symbolic`]).
pub fn closed_loop_with(controller: Controller, plant: Equation) -> BlockSystem {
    let obs = controller.observer();
    let mut eqs = vec![plant, compensation_law(obs.as_ref()), proportional_law()];
    eqs.extend(obs.equations());
    BlockSystem::new(eqs, &[Sig::V, Sig::D]).expect("built-in closed loop is square")
}

/// The controller alone (observer + eq. 6 + `u0 = K (v - z1)`), driven by the measured `y` and
/// the reference `v`: `U/Y` is the feedback the plant sees (with the sign of `u = (U/Y) y`).
pub fn controller_alone(controller: Controller) -> BlockSystem {
    let obs = controller.observer();
    let mut eqs = vec![compensation_law(obs.as_ref()), proportional_law()];
    eqs.extend(obs.equations());
    BlockSystem::new(eqs, &[Sig::Y, Sig::V]).expect("built-in controller is square")
}

/// The observer alone, driven by the measured `y` and the applied `u` (eq. 16, 18).
pub fn observer_alone(controller: Controller) -> BlockSystem {
    BlockSystem::new(controller.observer().equations(), &[Sig::Y, Sig::U])
        .expect("built-in observer is square")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_square_systems_are_rejected() {
        let e = BlockSystem::new(vec![plant_equation()], &[Sig::D]).unwrap_err();
        assert!(e.to_string().contains("1 equations for 2 unknowns"), "{e}");
    }

    #[test]
    fn controller_names_parse() {
        for c in Controller::ALL {
            assert_eq!(c.name().parse::<Controller>().unwrap(), c);
        }
        assert!("pid"
            .parse::<Controller>()
            .unwrap_err()
            .to_string()
            .contains("controller"));
    }
}
