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
