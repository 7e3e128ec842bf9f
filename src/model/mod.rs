//! Models (layer 2): loops as data. Block equations ([`blocks`]), the paper's plant, observers and
//! laws ([`loops`]), numeric parameters with the paper's defaults ([`params`]), the true plant a
//! user writes, with its delay ([`plant`]), and the derived characteristic polynomials in
//! `w = s^(1/q)` ([`charpoly`]).

pub mod actuator;
pub mod blocks;
pub mod charpoly;
pub mod loops;
pub mod params;
pub mod plant;

pub use actuator::{Actuator, LimitActivity, ObserverInput};
pub use blocks::{BlockSystem, Equation, Lin, Signal, TransferFunction};
pub use charpoly::{CharPoly, Coefficient, SymTerm};
pub use loops::{
    closed_loop, closed_loop_with, compensated_object, compensated_object_with, controller_alone,
    observer_alone, plant_equation, Controller, Feso, Ieso, Ifeso, ObserverModel,
};
pub use params::{validate_omega_o, Params, PAPER};
pub use plant::{Plant, PlantParameter, PlantTerm, Power, DEFAULT_PLANT};
