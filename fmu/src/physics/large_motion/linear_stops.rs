//! The paper's linear model (eq. 31) with end stops: the strut elongations stay Δl = J_q q, and
//! the stop forces enter as generalised forces J_qᵀ f_stop, so that
//! M q̈_u + C q̇_u + K q_u + J_qᵀ f_stop(J_q q_u, J_q q̇_u) = −M ü.

use super::settings::EndStops;
use super::stops;
use crate::physics::model::{BumperModel, State};
use crate::physics::solver::{FirstOrderSystem, Mode};
use nalgebra::{Matrix6, Vector6};

/// The linear model with its struts' end stops.
#[derive(Clone, Debug)]
pub struct LinearWithStops {
    pub model: BumperModel,
    pub stops: EndStops,
    /// M⁻¹ J_qᵀ: load acceleration per unit stop force.
    stop_map: Matrix6<f64>,
}

impl LinearWithStops {
    pub fn new(model: BumperModel, stops: EndStops) -> Self {
        let mass_inv = model
            .mass
            .try_inverse()
            .expect("M is symmetric positive definite after validation");
        let stop_map = mass_inv * model.jacobian.transpose();
        LinearWithStops {
            model,
            stops,
            stop_map,
        }
    }

    /// M⁻¹ J_qᵀ, the load acceleration per unit stop force.
    pub fn stop_map(&self) -> &Matrix6<f64> {
        &self.stop_map
    }

    /// f_stop of each strut in state x and `mode` [N].
    pub fn stop_force(&self, mode: Mode, x: &State) -> Vector6<f64> {
        if mode == 0 {
            return Vector6::zeros();
        }
        let dl = self.model.jacobian * x.fixed_rows::<6>(0);
        let rate = self.model.jacobian * x.fixed_rows::<6>(6);
        Vector6::from_fn(|i, _| stops::force(&self.stops, mode, i, dl[i], rate[i]))
    }

    /// Absolute load acceleration at C: −M⁻¹ (K q + C q̇ + J_qᵀ f_stop).
    pub fn load_acceleration(&self, mode: Mode, x: &State) -> Vector6<f64> {
        self.model.load_acceleration(x) - self.stop_map * self.stop_force(mode, x)
    }
}

impl FirstOrderSystem<12> for LinearWithStops {
    const ERROR_GROUPS: &'static [(usize, usize)] = &[(0, 6), (6, 12)];

    fn has_events(&self) -> bool {
        self.stops.enable
    }

    fn mode(&self, x: &State) -> Mode {
        if !self.stops.enable {
            return 0;
        }
        let dl = self.model.strut_elongation(x);
        stops::mode_of(&self.stops, &dl.into())
    }

    #[inline]
    fn derivative(&self, mode: Mode, x: &State, u: &Vector6<f64>) -> State {
        let mut dx = self.model.derivative(x, u);
        if mode != 0 {
            let extra = self.stop_map * self.stop_force(mode, x);
            for i in 0..6 {
                dx[6 + i] -= extra[i];
            }
        }
        dx
    }
}
