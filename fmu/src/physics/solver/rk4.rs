//! Classical fourth-order Runge–Kutta (the paper's method, 4.2).

use super::{FirstOrderSystem, Input, Mode};
use nalgebra::SVector;

/// One RK4 step of size h from (t, x), the right-hand side held in `mode`.
#[inline(always)]
pub fn step<S: FirstOrderSystem<N>, const N: usize>(
    system: &S,
    mode: Mode,
    x: &SVector<f64, N>,
    t: f64,
    h: f64,
    input: &dyn Input,
) -> SVector<f64, N> {
    let half = 0.5 * h;
    let u_mid = input.at(t + half);
    let k1 = system.derivative(mode, x, &input.at(t));
    let k2 = system.derivative(mode, &(x + k1 * half), &u_mid);
    let k3 = system.derivative(mode, &(x + k2 * half), &u_mid);
    let k4 = system.derivative(mode, &(x + k3 * h), &input.before(t + h));
    x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

/// The Butcher tableau of [`step`] (a strictly lower triangular, b the weights), for its
/// stability polynomial.
pub fn tableau() -> (Vec<&'static [f64]>, Vec<f64>) {
    const A: [&[f64]; 4] = [&[], &[0.5], &[0.0, 0.5], &[0.0, 0.0, 1.0]];
    (A.to_vec(), vec![1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0])
}
