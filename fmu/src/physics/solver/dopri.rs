//! Dormand–Prince 5(4): embedded explicit Runge–Kutta pair with step-size control
//! (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Solving ODEs I, II.5). The solution is
//! advanced with the fifth-order weights; the difference to the fourth-order ones estimates the
//! local error.

use super::{Input, SolverError};
use crate::model::{BumperModel, State};

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order weights minus fourth-order weights: the local error estimate.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// The tableau of the fifth-order solution that [`Control::step`] advances with (stages 1–6,
/// weights A[6]), for its stability polynomial.
pub fn tableau() -> (Vec<&'static [f64]>, Vec<f64>) {
    (
        A[..6].iter().map(|row| &row[..]).collect(),
        A[6][..6].to_vec(),
    )
}

/// Step-size controller state carried from step to step.
#[derive(Clone, Debug)]
pub struct Control {
    /// Proposed size of the next step.
    h: f64,
    /// Largest |x_i| seen so far: the scale of each component in the error norm.
    peak: State,
}

impl Control {
    pub fn new(max_step: f64) -> Self {
        Control {
            h: max_step,
            peak: State::zeros(),
        }
    }

    pub fn to_f64s(&self) -> Vec<f64> {
        std::iter::once(self.h)
            .chain(self.peak.iter().copied())
            .collect()
    }

    pub fn from_f64s(values: &[f64]) -> Result<Self, String> {
        if values.len() != 13 {
            return Err(format!(
                "solver state has {} values, expected 13",
                values.len()
            ));
        }
        // Values from outside (a deserialized FMU state): a step that is not positive and
        // finite would make no progress (h = 0 loops for ever) or run backwards, a scale that
        // is not a finite magnitude would void the error control.
        let h = values[0];
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "solver state: the next dopri45 step must be positive and finite, got {h}"
            ));
        }
        if let Some(bad) = values[1..].iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(format!(
                "solver state: a dopri45 error scale must be finite and non-negative, got {bad}"
            ));
        }
        Ok(Control {
            h,
            peak: State::from_column_slice(&values[1..]),
        })
    }

    pub fn proposal(&self) -> f64 {
        self.h
    }

    /// Takes one accepted step of at most `h` (retrying smaller after a rejection).
    /// Returns the new state, the step taken and the number of rejected attempts.
    pub fn step(
        &mut self,
        model: &BumperModel,
        x: &State,
        t: f64,
        h: f64,
        input: &dyn Input,
        tolerance: f64,
    ) -> Result<(State, f64, u64), SolverError> {
        let clipped = h < self.h;
        let mut h = h;
        let mut rejected = 0;
        loop {
            let mut k = [State::zeros(); 7];
            for s in 0..7 {
                let mut xs = *x;
                for (j, kj) in k.iter().enumerate().take(s) {
                    if A[s][j] != 0.0 {
                        xs += kj * (A[s][j] * h);
                    }
                }
                // Stages 6 and 7 sit at the step's end (C = 1): they see the input from below.
                let u = if C[s] == 1.0 {
                    input.before(t + h)
                } else {
                    input.at(t + C[s] * h)
                };
                k[s] = model.derivative(&xs, &u);
            }
            // Stage 7 is evaluated at the fifth-order solution (A[6] are its weights).
            let mut next = *x;
            for (j, kj) in k.iter().enumerate().take(6) {
                next += kj * (A[6][j] * h);
            }
            // Scale of each group (pose, velocity): the largest magnitude any of its components
            // has reached, so the error is relative to the size of the motion, not of one
            // component that happens to pass through zero.
            let mut scale = [0.0f64; 2];
            for i in 0..12 {
                let g = i / 6;
                scale[g] = scale[g]
                    .max(x[i].abs())
                    .max(next[i].abs())
                    .max(self.peak[i]);
            }
            let mut err: f64 = 0.0;
            for i in 0..12 {
                let e: f64 = (0..7).map(|s| E[s] * k[s][i]).sum::<f64>() * h;
                let sc = tolerance * scale[i / 6];
                // A group still exactly at rest has no scale; its estimate is zero then too.
                if sc > 0.0 {
                    err = err.max(e.abs() / sc);
                }
            }
            if next.iter().any(|v| !v.is_finite()) {
                // A non-finite input is not cured by a smaller step: report it as such (like the
                // other methods) instead of shrinking the step down to StepTooSmall.
                if let Some(time) = (0..7)
                    .map(|s| t + C[s] * h)
                    .find(|&ts| input.at(ts).iter().any(|v| !v.is_finite()))
                {
                    return Err(SolverError::NonFinite { time });
                }
                err = f64::INFINITY;
            }
            let fac = if err == 0.0 {
                5.0
            } else if !err.is_finite() {
                0.2
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                for i in 0..12 {
                    self.peak[i] = self.peak[i].max(next[i].abs());
                }
                let grown = h * fac;
                self.h = if clipped && fac >= 1.0 {
                    self.h.max(grown)
                } else {
                    grown
                };
                return Ok((next, h, rejected));
            }
            rejected += 1;
            h *= fac.min(0.9);
            if h < 1e-14 * t.abs().max(1e-3) || !h.is_finite() {
                return Err(SolverError::StepTooSmall { time: t, step: h });
            }
        }
    }
}
