//! Natural frequencies, mode shapes and modal damping (paper 3.1.4; docs/model.md §3).

use nalgebra::{Matrix6, Vector6};

/// The six vibration modes of the undamped system K φ = ω² M φ, ascending in frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct Modes {
    /// Angular natural frequencies ω_i [rad/s], ascending.
    pub omega: Vector6<f64>,
    /// Mass-normalised mode shapes φ_i (columns): φᵀ M φ = I, φᵀ K φ = diag(ω²).
    pub shapes: Matrix6<f64>,
    /// Modal damping ratios ζ_i = (c/k) ω_i / 2, exact because C = (c/k) K.
    pub damping_ratio: Vector6<f64>,
}

impl Modes {
    /// Natural frequencies in Hz.
    pub fn frequencies_hz(&self) -> Vector6<f64> {
        self.omega / (2.0 * std::f64::consts::PI)
    }
}

/// Solves the generalised symmetric eigenproblem by Cholesky reduction M = L Lᵀ:
/// (L⁻¹ K L⁻ᵀ) v = ω² v, φ = L⁻ᵀ v. `c_over_k` gives the modal damping ratios.
/// Returns `None` when M is not positive definite, K has a non-positive eigenvalue, or the
/// values are not finite in floating point.
pub fn solve(stiffness: &Matrix6<f64>, mass: &Matrix6<f64>, c_over_k: f64) -> Option<Modes> {
    let l = mass.cholesky()?.unpack();
    let l_inv = l.try_inverse()?;
    let reduced = l_inv * stiffness * l_inv.transpose();
    let reduced = (reduced + reduced.transpose()) * 0.5;
    if !reduced.iter().all(|v| v.is_finite()) {
        return None;
    }
    let eigen = nalgebra::SymmetricEigen::try_new(
        reduced,
        f64::EPSILON,
        crate::physics::numerics::MAX_ITERATIONS,
    )?;
    // nalgebra's SymmetricEigen can pair eigenvalues with the wrong eigenvectors
    // (dimforge/nalgebra#1109); the vectors themselves are right, so each eigenvalue is taken as
    // the Rayleigh quotient vᵀ A v of its own (unit) vector.
    let lambdas: [f64; 6] = std::array::from_fn(|i| {
        let v = eigen.eigenvectors.column(i);
        (v.transpose() * reduced * v)[0]
    });
    let mut order: Vec<usize> = (0..6).collect();
    order.sort_by(|&a, &b| lambdas[a].total_cmp(&lambdas[b]));
    let mut omega = Vector6::zeros();
    let mut shapes = Matrix6::zeros();
    for (slot, &i) in order.iter().enumerate() {
        let lambda = lambdas[i];
        if lambda <= 0.0 || !lambda.is_finite() {
            return None;
        }
        omega[slot] = lambda.sqrt();
        let phi = l_inv.transpose() * eigen.eigenvectors.column(i);
        shapes.set_column(slot, &phi);
    }
    let damping_ratio = omega * (c_over_k / 2.0);
    Some(Modes {
        omega,
        shapes,
        damping_ratio,
    })
}
