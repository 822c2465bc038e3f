//! Stiffness, damping and mass matrices (paper 3.1.3–3.1.4, eq. 16–20; docs/model.md §3).

use crate::physics::params::{Load, MassModel, Strut};
use nalgebra::{Matrix3, Matrix6};

/// K = k J_qᵀ J_q (eq. 16): six identical struts, each a spring along its axis.
pub fn stiffness(jacobian: &Matrix6<f64>, strut: &Strut) -> Matrix6<f64> {
    jacobian.transpose() * jacobian * strut.k
}

/// C = c J_qᵀ J_q (eq. 17): the dampers act along the same axes, so C = (c/k) K.
pub fn damping(jacobian: &Matrix6<f64>, strut: &Strut) -> Matrix6<f64> {
    jacobian.transpose() * jacobian * strut.c
}

/// Rotational inertia used in the mass matrix for the chosen mass model.
///
/// `Paper` (eq. 18–20) adds the parallel-axis term m(|p|² I₃ − p pᵀ) for the offset of C from O,
/// although q is taken about C; `RigidBody` keeps I_C, the form consistent with q about C.
pub fn rotational_inertia(load: &Load, model: MassModel) -> Matrix3<f64> {
    match model {
        MassModel::Paper => {
            let p = load.com;
            load.inertia + (Matrix3::identity() * p.norm_squared() - p * p.transpose()) * load.mass
        }
        MassModel::RigidBody => load.inertia,
    }
}

/// M = diag(m I₃, I) with I from [`rotational_inertia`].
pub fn mass(load: &Load, model: MassModel) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * load.mass));
    m.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&rotational_inertia(load, model));
    m
}
