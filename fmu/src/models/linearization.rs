//! The exact Jacobian of the linear bumper for fmi2/fmi3GetDirectionalDerivative: the rows of
//! ẋ = A x + B u (eq. 31 with the input carried to C, SPEC §4) and y = C x + D u (the output
//! equations of [`BumperModel`]) over the knowns (x, u) = (12 states, 6 inputs). The model is
//! linear, so these are its matrices, not an approximation.

use super::bumper::{derivative_name, variables, INPUT_NAMES, STATE_NAMES};
use crate::model::BumperModel;
use nalgebra::{Matrix6, Vector6};
use std::sync::OnceLock;

/// The number of knowns: the continuous states, then the inputs.
pub const KNOWNS: usize = 18;

/// One row of the Jacobian over (x, u).
pub type Row = [f64; KNOWNS];

/// What a Real unknown is, for its row.
#[derive(Clone, Copy, Debug)]
enum Unknown {
    /// der(x_i).
    Derivative(usize),
    /// The absolute acceleration of the load at C, component i (linear; angular).
    Acceleration(usize),
    /// A state that is an output itself.
    State(usize),
    Elongation(usize),
    Force(usize),
    /// Running peaks and ratios: functions of the run's history, not of the current knowns.
    History,
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn classify(name: &str) -> Option<Unknown> {
    if let Some(i) = STATE_NAMES.iter().position(|s| derivative_name(s) == name) {
        return Some(Unknown::Derivative(i));
    }
    if let Some(i) = STATE_NAMES.iter().position(|&s| s == name) {
        return Some(Unknown::State(i));
    }
    for (i, a) in AXES.iter().enumerate() {
        if name == format!("load.a.{a}") {
            return Some(Unknown::Acceleration(i));
        }
        if name == format!("load.alpha.{a}") {
            return Some(Unknown::Acceleration(3 + i));
        }
    }
    for i in 0..6 {
        if name == format!("strut[{}].elongation", i + 1) {
            return Some(Unknown::Elongation(i));
        }
        if name == format!("strut[{}].force", i + 1) {
            return Some(Unknown::Force(i));
        }
    }
    (name.starts_with("peak.") || name.starts_with("sar.")).then_some(Unknown::History)
}

/// Per value reference: the unknown it is (None: not a Real output or derivative).
fn unknowns() -> &'static [Option<Unknown>] {
    static UNKNOWNS: OnceLock<Vec<Option<Unknown>>> = OnceLock::new();
    UNKNOWNS.get_or_init(|| variables().iter().map(|v| classify(&v.name)).collect())
}

/// Per value reference: its position among the knowns (None: not a state or input).
fn knowns() -> &'static [Option<usize>] {
    static KNOWN: OnceLock<Vec<Option<usize>>> = OnceLock::new();
    KNOWN.get_or_init(|| {
        variables()
            .iter()
            .map(|v| {
                STATE_NAMES
                    .iter()
                    .chain(INPUT_NAMES.iter())
                    .position(|&n| n == v.name)
            })
            .collect()
    })
}

fn name_of(vr: u32) -> String {
    variables()
        .get(vr as usize)
        .map_or_else(|| "no variable".to_string(), |v| v.name.clone())
}

/// The position of known `vr` among (x, u), or an error naming it.
pub fn known_index(vr: u32) -> Result<usize, String> {
    knowns().get(vr as usize).copied().flatten().ok_or_else(|| {
        format!(
            "known value reference {vr} ({}) is not a continuous state or an input",
            name_of(vr)
        )
    })
}

/// The matrix of the linear map that carries a base acceleration from O to C
/// ([`BumperModel::carry_to_com`]), column by column (each column is the image of a unit
/// vector, so the entries are exactly 0, ±1 or ±p).
pub fn carry_matrix(model: &BumperModel) -> Matrix6<f64> {
    Matrix6::from_fn(|i, j| model.carry_to_com(&Vector6::ith(j, 1.0))[i])
}

/// `out = factor · matrix[i, ..]`.
fn copy_row<C: nalgebra::Dim, S: nalgebra::RawStorage<f64, nalgebra::U6, C>>(
    matrix: &nalgebra::Matrix<f64, nalgebra::U6, C, S>,
    i: usize,
    factor: f64,
    out: &mut [f64],
) {
    for (o, m) in out.iter_mut().zip(matrix.row(i).iter()) {
        *o = m * factor;
    }
}

/// The row of the Jacobian of unknown `vr` over (x, u), or an error naming it.
pub fn jacobian_row(model: &BumperModel, vr: u32) -> Result<Row, String> {
    let unknown = unknowns()
        .get(vr as usize)
        .copied()
        .flatten()
        .ok_or_else(|| {
            format!(
                "unknown value reference {vr} ({}) is not a Real output or a state derivative",
                name_of(vr)
            )
        })?;
    let mut row = [0.0; KNOWNS];
    let strut = &model.parameters.strut;
    let (states, inputs) = row.split_at_mut(12);
    let (pose, rates) = states.split_at_mut(6);
    match unknown {
        Unknown::Derivative(i) if i < 6 => rates[i] = 1.0,
        Unknown::Derivative(i) => {
            copy_row(&model.acceleration_map, i - 6, 1.0, states);
            copy_row(&carry_matrix(model), i - 6, -1.0, inputs);
        }
        Unknown::Acceleration(i) => copy_row(&model.acceleration_map, i, 1.0, states),
        Unknown::State(i) => states[i] = 1.0,
        Unknown::Elongation(i) => copy_row(&model.jacobian, i, 1.0, pose),
        Unknown::Force(i) => {
            copy_row(&model.jacobian, i, strut.k, pose);
            copy_row(&model.jacobian, i, strut.c, rates);
        }
        Unknown::History => {}
    }
    Ok(row)
}
