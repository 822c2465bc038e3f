//! Large-motion dynamics (issue 11): nonlinear kinematics, strut end stops and gravity
//! preload, beside the paper's linear model and with the same parameters.
//!
//! - [`settings`]: `kinematics`, the end stops (`stop.*`) and `gravity`, and their validation;
//! - [`stops`]: the end-stop force law and contact modes, shared by both kinematics;
//! - [`rigid`]: the nonlinear model (rigid load on six two-force struts, finite rotations);
//! - [`linear_stops`]: the linear model with end stops;
//! - [`Plant`]: whichever of the three a set of settings asks for, behind one interface.

mod algebra;
pub mod linear_stops;
pub mod rigid;
pub mod settings;
pub mod stops;

pub use algebra::{from_rotation_vector, rotation_vector};
pub use linear_stops::LinearWithStops;
pub use rigid::{NonlinearModel, NonlinearState, StrutMotion, Wrench, NONLINEAR_STATE_DIM};
pub use settings::{EndStops, Kinematics, LargeMotion};

use crate::model::{BumperModel, State};
use crate::params::{ModelError, Parameters};
use crate::solver::Mode;
use nalgebra::Vector6;

/// The scalar the nonlinear right-hand side is generic over: f64, or a dual number of
/// `num-dual` for exact derivatives by forward-mode AD.
pub trait Scalar: num_dual::DualNum<Primitive = f64> + Copy {}
impl<T: num_dual::DualNum<Primitive = f64> + Copy> Scalar for T {}

/// What a state shows outside, the same for every plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    /// Absolute acceleration of the load at C, base axes (linear: kinematic, zero at rest under
    /// gravity; angular).
    pub load_acceleration: Vector6<f64>,
    /// Pose relative to the base: C's displacement and the rotation vector (the small angles
    /// of the linear model).
    pub pose: Vector6<f64>,
    /// C's relative velocity and the relative angular velocity, base axes.
    pub velocity: Vector6<f64>,
    /// l − l_s [m].
    pub strut_elongation: Vector6<f64>,
    /// Total axial force of each strut (spring, damper, stop) [N, tension positive].
    pub strut_force: Vector6<f64>,
    /// The stop's part of it [N].
    pub stop_force: Vector6<f64>,
    /// The stops in contact ([`stops::in_stop`] gives the per-strut flags).
    pub mode: Mode,
}

/// The model a [`LargeMotion`] setting asks for.
// Built once per run or instance and borrowed by every step: the variants' sizes differing
// costs nothing, while a box would add an indirection to the linear fast path.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum Plant {
    /// The paper's model, no stops: the fast path, and the only one with the exact method.
    Linear(BumperModel),
    /// The paper's model with end stops.
    LinearWithStops(LinearWithStops),
    /// Nonlinear kinematics (with or without stops, with or without gravity).
    Nonlinear(NonlinearModel),
}

impl Plant {
    /// Validates parameters and settings and builds the plant. With linear kinematics gravity
    /// changes nothing (the preload balances it at the nominal pose, and the linear model
    /// leaves out the preload's geometric stiffness).
    pub fn new(parameters: Parameters, settings: LargeMotion) -> Result<Self, ModelError> {
        settings.validate(&parameters)?;
        match settings.kinematics {
            Kinematics::Nonlinear => {
                Ok(Plant::Nonlinear(NonlinearModel::new(parameters, settings)?))
            }
            Kinematics::Linear => {
                let model = BumperModel::new(parameters)?;
                Ok(if settings.stops.enable {
                    Plant::LinearWithStops(LinearWithStops::new(model, settings.stops))
                } else {
                    Plant::Linear(model)
                })
            }
        }
    }

    /// The paper's parameters behind the plant.
    pub fn parameters(&self) -> &Parameters {
        match self {
            Plant::Linear(m) => &m.parameters,
            Plant::LinearWithStops(m) => &m.model.parameters,
            Plant::Nonlinear(m) => &m.parameters,
        }
    }
}

impl BumperModel {
    /// Outputs of the linear model without stops.
    pub fn outputs(&self, x: &State) -> Outputs {
        Outputs {
            load_acceleration: self.load_acceleration(x),
            pose: x.fixed_rows::<6>(0).into(),
            velocity: x.fixed_rows::<6>(6).into(),
            strut_elongation: self.strut_elongation(x),
            strut_force: self.strut_force(x),
            stop_force: Vector6::zeros(),
            mode: 0,
        }
    }
}

impl LinearWithStops {
    /// Outputs of the linear model with stops.
    pub fn outputs(&self, x: &State) -> Outputs {
        use crate::solver::FirstOrderSystem;
        let mode = self.mode(x);
        let stop_force = self.stop_force(mode, x);
        Outputs {
            load_acceleration: self.load_acceleration(mode, x),
            pose: x.fixed_rows::<6>(0).into(),
            velocity: x.fixed_rows::<6>(6).into(),
            strut_elongation: self.model.strut_elongation(x),
            strut_force: self.model.strut_force(x) + stop_force,
            stop_force,
            mode,
        }
    }
}
