//! Classical fourth-order Runge–Kutta (the paper's method, 4.2).

use super::Input;
use crate::model::{BumperModel, State};

/// One RK4 step of size h from (t, x).
#[inline]
pub fn step(model: &BumperModel, x: &State, t: f64, h: f64, input: &dyn Input) -> State {
    let half = 0.5 * h;
    let u_mid = input.at(t + half);
    let k1 = model.derivative(x, &input.at(t));
    let k2 = model.derivative(&(x + k1 * half), &u_mid);
    let k3 = model.derivative(&(x + k2 * half), &u_mid);
    let k4 = model.derivative(&(x + k3 * h), &input.before(t + h));
    x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

/// The Butcher tableau of [`step`] (a strictly lower triangular, b the weights), for its
/// stability polynomial.
pub fn tableau() -> (Vec<&'static [f64]>, Vec<f64>) {
    const A: [&[f64]; 4] = [&[], &[0.5], &[0.0, 0.5], &[0.0, 0.0, 1.0]];
    (A.to_vec(), vec![1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0])
}
