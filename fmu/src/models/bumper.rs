//! The bumper as an FMU model (co-simulation and model exchange): its variable table (the one
//! source of every name, value reference, unit and start value) and the mapping between the
//! table and the core.
//!
//! In co-simulation the base acceleration is an input that the master sets before each
//! communication step; the relative equation (eq. 31) is integrated throughout (the FMU cannot
//! know when an impact ends, so it does not switch to the paper's stage III). In model exchange
//! the importer integrates the same equations: the 15 states of
//! [`exchange`](crate::large_motion::exchange) (the load's pose and rate, the base's angular
//! velocity) for every plant, their derivatives and the end stops' event indicators from the
//! plant's generic evaluation, and the directional derivatives from that evaluation on dual
//! numbers ([`super::linearization`] names the unknowns).

mod large;

use super::linearization;
use crate::instance::{
    DiscreteUpdate, FmuModel, IntegratorStep, Interface, ModelFailure, Reader, StepOutcome,
};
use crate::large_motion::{
    Evaluation, LargeMotion, Plant, PlantState, Scalar, EVENT_INDICATOR_DIM, EXCHANGE_STATE_DIM,
};
use crate::model::{BumperModel, State};
use crate::models::bumper_srs::BumperSrs;
use crate::params::{MassModel, Parameters};
use crate::simulation::{Peaks, Sample};
use crate::solver::{Input, InputInterpolation, Method, Mode, Solver, SolverSettings};
use crate::variables::{
    Causality, DependencyKind, Field, Kind, ModelInfo, Table, TableBuilder, Value, Variable,
};
use crate::{enumeration, field};
use nalgebra::Vector6;
use std::cell::Cell;
use std::sync::OnceLock;

/// Model metadata shared by both modelDescriptions.
pub const INFO: ModelInfo = ModelInfo {
    model_name: "StewartBumper",
    model_identifier: "StewartBumper",
    description: "Shipborne Stewart-platform shock isolator (bumper) carrying a strap-down \
                  inertial navigation unit: six spring-damper struts, linear 6-DOF model of \
                  Tu et al., J. Mar. Sci. Eng. 2025, 13, 1007",
    version: env!("CARGO_PKG_VERSION"),
    default_start_time: 0.0,
    default_stop_time: 0.3,
    default_step: 1e-5,
    default_tolerance: 1e-6,
};

const AXES: [&str; 3] = ["x", "y", "z"];
const ROTATIONS: [&str; 3] = ["rx", "ry", "rz"];

/// The continuous states (model exchange), in the order of
/// [`exchange`](crate::large_motion::exchange): the relative pose (x, y, z, rx, ry, rz), its
/// rate, and the base's angular velocity (which the nonlinear kinematics needs).
pub const STATE_NAMES: [&str; EXCHANGE_STATE_DIM] = [
    "load.pose.x",
    "load.pose.y",
    "load.pose.z",
    "load.pose.rx",
    "load.pose.ry",
    "load.pose.rz",
    "load.v.x",
    "load.v.y",
    "load.v.z",
    "load.omega.x",
    "load.omega.y",
    "load.omega.z",
    "base.omega.x",
    "base.omega.y",
    "base.omega.z",
];

/// The inputs, in the order of the base acceleration vector (linear; angular) at O.
pub const INPUT_NAMES: [&str; 6] = [
    "base.a.x",
    "base.a.y",
    "base.a.z",
    "base.alpha.x",
    "base.alpha.y",
    "base.alpha.z",
];

/// `der(<state>)`, the name of a state's derivative variable.
pub fn derivative_name(state: &str) -> String {
    format!("der({state})")
}

/// Every state, each with `kind`.
fn all_states(kind: DependencyKind) -> Vec<(&'static str, DependencyKind)> {
    STATE_NAMES.iter().map(|&n| (n, kind)).collect()
}

/// The load's twelve states (pose and rate), each with `kind`.
fn load_states(kind: DependencyKind) -> Vec<(&'static str, DependencyKind)> {
    STATE_NAMES[..12].iter().map(|&n| (n, kind)).collect()
}

/// The pose states, each with `kind`.
fn pose_states(kind: DependencyKind) -> Vec<(&'static str, DependencyKind)> {
    STATE_NAMES[..6].iter().map(|&n| (n, kind)).collect()
}

/// No known at all: the running peaks depend on the run's history, not on the current
/// inputs and states.
fn history() -> Vec<(&'static str, DependencyKind)> {
    Vec::new()
}

/// The inputs the relative acceleration's component `i` depends on: a_i itself (coefficient
/// −1) and, on a linear component, the angular components through ε × p (SPEC §4,
/// ü = [a_O + ε × p ; ε]); p is the pose-dependent r = p + d with nonlinear kinematics, so
/// those are `dependent`.
fn carried_inputs(i: usize) -> Vec<(&'static str, DependencyKind)> {
    let mut inputs = vec![(INPUT_NAMES[i], DependencyKind::Constant)];
    if i < 3 {
        for j in 0..3 {
            if j != i {
                inputs.push((INPUT_NAMES[3 + j], DependencyKind::Dependent));
            }
        }
    }
    inputs
}

/// The knowns of `der(state i)` (i < 12) in every configuration: linear kinematics gives
/// constant or fixed factors, nonlinear kinematics and end stops make them `dependent`
/// (the modelDescription is one for every parameter value, so it states the wider kind).
fn derivative_knowns(i: usize) -> Vec<(&'static str, DependencyKind)> {
    use DependencyKind::*;
    match i {
        // ḋ = v.
        0..=2 => vec![(STATE_NAMES[6 + i], Constant)],
        // θ̇ = J_l(θ)⁻¹ ω_r (linear: q̇ itself).
        3..=5 => STATE_NAMES[3..6]
            .iter()
            .chain(&STATE_NAMES[9..12])
            .map(|&n| (n, Dependent))
            .collect(),
        _ => {
            let mut knowns = all_states(Dependent);
            knowns.extend(carried_inputs(i - 6));
            knowns
        }
    }
}

enumeration!(MassModel, "massModel", {
    1 => MassModel::Paper = "paper",
    2 => MassModel::RigidBody = "rigidBody",
});
enumeration!(Method, "solver.method", {
    1 => Method::Rk4 = "rk4",
    2 => Method::DormandPrince45 = "dopri45",
    3 => Method::Exact = "exact",
});

impl BumperFmu {
    /// The variable table: one row per variable, in value-reference order.
    fn build_table() -> Table<BumperFmu> {
        use Causality::*;
        let mut t = TableBuilder::new(BumperFmu::new(), field!(time));
        for (i, a) in AXES.iter().enumerate() {
            t.stored(
                format!("base.a.{a}"),
                Input,
                &format!("Base linear acceleration at O along {a} (hull side, absolute)"),
                Self::base_input(i),
            )
            .unit("m/s2", Some("g"));
        }
        for (i, a) in AXES.iter().enumerate() {
            t.stored(
                format!("base.alpha.{a}"),
                Input,
                &format!("Base angular acceleration about {a} (small rotation)"),
                Self::base_input(3 + i),
            )
            .unit("rad/s2", None);
        }
        for (i, a) in AXES.iter().enumerate() {
            t.derived(
                format!("load.a.{a}"),
                Output,
                &format!(
                    "Absolute linear acceleration of the load at its centre of mass C along {a}"
                ),
                move |m: &Self| m.outputs.as_ref().map_or(0.0, |o| o.load_acceleration[i]),
            )
            .unit("m/s2", Some("g"))
            .depends_on(all_states(DependencyKind::Dependent));
        }
        for (i, a) in AXES.iter().enumerate() {
            t.derived(
                format!("load.alpha.{a}"),
                Output,
                &format!("Absolute angular acceleration of the load about {a}"),
                move |m: &Self| {
                    m.outputs
                        .as_ref()
                        .map_or(0.0, |o| o.load_acceleration[3 + i])
                },
            )
            .unit("rad/s2", None)
            .depends_on(all_states(DependencyKind::Dependent));
        }
        for (i, a) in AXES.iter().enumerate() {
            t.stored(
                format!("load.pose.{a}"),
                Output,
                &format!("Displacement of C relative to the base along {a}"),
                field!(state[i]),
            )
            .unit("m", Some("mm"))
            .depends_on([(STATE_NAMES[i], DependencyKind::Constant)]);
        }
        for (i, a) in ROTATIONS.iter().enumerate() {
            t.stored(
                format!("load.pose.{a}"),
                Output,
                &format!(
                    "Rotation of the load relative to the base about {}: the small angle \
                     (kinematics = 1), the rotation vector's component (kinematics = 2)",
                    AXES[i]
                ),
                field!(state[3 + i]),
            )
            .unit("rad", Some("deg"))
            .depends_on([(STATE_NAMES[3 + i], DependencyKind::Constant)]);
        }
        for (i, a) in AXES.iter().enumerate() {
            t.stored(
                format!("load.v.{a}"),
                Output,
                &format!("Velocity of C relative to the base along {a}"),
                field!(state[6 + i]),
            )
            .unit("m/s", None)
            .depends_on([(STATE_NAMES[6 + i], DependencyKind::Constant)]);
        }
        for (i, a) in AXES.iter().enumerate() {
            t.stored(
                format!("load.omega.{a}"),
                Output,
                &format!("Angular velocity of the load relative to the base about {a}"),
                field!(state[9 + i]),
            )
            .unit("rad/s", None)
            .depends_on([(STATE_NAMES[9 + i], DependencyKind::Constant)]);
        }
        for i in 0..6 {
            t.derived(
                format!("strut[{}].elongation", i + 1),
                Output,
                &format!(
                    "Elongation of strut {} from its static length (positive = extension)",
                    i + 1
                ),
                move |m: &Self| m.outputs.as_ref().map_or(0.0, |o| o.strut_elongation[i]),
            )
            .unit("m", Some("mm"))
            .depends_on(pose_states(DependencyKind::Dependent));
        }
        for i in 0..6 {
            t.derived(
                format!("strut[{}].force", i + 1),
                Output,
                &format!(
                    "Axial force of strut {}, k·Δl + c·Δl' (positive = tension)",
                    i + 1
                ),
                move |m: &Self| m.outputs.as_ref().map_or(0.0, |o| o.strut_force[i]),
            )
            .unit("N", None)
            .depends_on(load_states(DependencyKind::Dependent));
        }
        for (i, a) in AXES.iter().enumerate() {
            t.derived(
                format!("sar.{a}"),
                Output,
                &format!(
                    "Shock acceleration ratio on {a} (eq. 33): running peak of |load.a.{a}| over \
                     running peak of |base.a.{a}|; 0 while base.a.{a} has been 0"
                ),
                move |m: &Self| m.peaks.sar(i),
            )
            .unit("1", Some("%"))
            .depends_on(history());
        }
        for (i, a) in AXES.iter().enumerate() {
            t.stored(
                format!("peak.load.a.{a}"),
                Output,
                &format!("Running peak of |load.a.{a}|"),
                field!(peaks.load_acceleration[i]),
            )
            .unit("m/s2", Some("g"))
            .depends_on(history());
        }
        for (i, a) in AXES.iter().enumerate() {
            t.stored(
                format!("peak.base.a.{a}"),
                Output,
                &format!("Running peak of |base.a.{a}| as applied"),
                field!(peaks.base_acceleration[i]),
            )
            .unit("m/s2", Some("g"))
            .depends_on(history());
        }
        t.stored(
            "peak.stroke",
            Output,
            "Largest |strut elongation| of any strut so far (rattle space used)",
            field!(peaks.stroke),
        )
        .unit("m", Some("mm"))
        .depends_on(history());
        t.stored(
            "validity.exceeded",
            Output,
            "True once any strut's |elongation| has exceeded validity.strokeLimit times its static \
             length: the small-motion (constant Jacobian) assumption no longer holds",
            field!(exceeded),
        )
        .depends_on(history());
        t.stored(
            "geometry.h",
            Parameter,
            "Height between the lower and upper hinge planes (Table 1)",
            field!(parameters.geometry.h),
        )
        .unit("m", Some("mm"))
        .range(Some(0.0), None);
        t.stored(
            "geometry.Ra",
            Parameter,
            "Radius of the mobile (top) hinge circle (Table 1)",
            field!(parameters.geometry.ra),
        )
        .unit("m", Some("mm"))
        .range(Some(0.0), None);
        t.stored(
            "geometry.Rb",
            Parameter,
            "Radius of the static (base) hinge circle (Table 1)",
            field!(parameters.geometry.rb),
        )
        .unit("m", Some("mm"))
        .range(Some(0.0), None);
        t.stored(
            "geometry.alpha_m",
            Parameter,
            "Half-flare angle of the hinge pairs on the mobile platform (Table 1)",
            field!(parameters.geometry.alpha_m),
        )
        .unit("rad", Some("deg"));
        t.stored(
            "geometry.beta_s",
            Parameter,
            "Half-flare angle of the hinge pairs on the base (Table 1)",
            field!(parameters.geometry.beta_s),
        )
        .unit("rad", Some("deg"));
        t.stored(
            "strut.k",
            Parameter,
            "Axial stiffness of one buffer bar (Table 2)",
            field!(parameters.strut.k),
        )
        .unit("N/m", None)
        .range(Some(0.0), None);
        t.stored(
            "strut.c",
            Parameter,
            "Axial damping of one buffer bar (Table 2)",
            field!(parameters.strut.c),
        )
        .unit("N.s/m", None)
        .range(Some(0.0), None);
        t.stored(
            "load.m",
            Parameter,
            "Mass of the load: navigation unit plus mobile platform (Table 2)",
            field!(parameters.load.mass),
        )
        .unit("kg", None)
        .range(Some(0.0), None);
        for (name, i, j) in [
            ("xx", 0, 0),
            ("yy", 1, 1),
            ("zz", 2, 2),
            ("xy", 0, 1),
            ("xz", 0, 2),
            ("yz", 1, 2),
        ] {
            t.stored(
                format!("load.I.{name}"),
                Parameter,
                &format!(
                    "Element ({}, {}) of the load's inertia tensor about C in Cxyz, as printed in \
                     Table 2 (not a product of inertia to negate)",
                    AXES[i], AXES[j]
                ),
                // The tensor is symmetric: one parameter sets both elements.
                Field::new(
                    move |m: &Self| m.parameters.load.inertia[(i, j)],
                    move |m: &mut Self, v| {
                        m.parameters.load.inertia[(i, j)] = v;
                        m.parameters.load.inertia[(j, i)] = v;
                    },
                ),
            )
            .unit("kg.m2", None);
        }
        for (i, a) in AXES.iter().enumerate() {
            t.stored(
                format!("load.p.{a}"),
                Parameter,
                &format!(
                    "Position of the load's centre of mass C in the base frame OXYZ, {a} (Table 2)"
                ),
                field!(parameters.load.com[i]),
            )
            .unit("m", Some("mm"));
        }
        t.stored(
            "massModel",
            Parameter,
            "Mass matrix: 1 = paper (eq. 18-20, I_O with the parallel-axis term), 2 = rigidBody \
             (I_C, consistent with coordinates about C)",
            field!(parameters.mass_model),
        );
        t.stored(
            "solver.method",
            Parameter,
            "Integrator: 1 = rk4 (classical Runge-Kutta, fixed step solver.step, the paper's \
             method), 2 = dopri45 (Dormand-Prince 5(4), error control to solver.tolerance, steps \
             <= solver.step), 3 = exact (matrix exponential; exact for the input held or linear \
             over a step)",
            field!(method),
        );
        t.stored(
            "solver.step",
            Parameter,
            "Largest internal step (the fixed step of rk4)",
            field!(max_step),
        )
        .unit("s", Some("ms"))
        .range(Some(MIN_SOLVER_STEP), None);
        t.stored(
            "solver.tolerance",
            Parameter,
            "dopri45: bound on the local error relative to the size of the motion so far",
            field!(tolerance),
        )
        .unit("1", None)
        .range(Some(0.0), Some(1.0));
        t.stored(
            "validity.strokeLimit",
            Parameter,
            "Fraction of a strut's static length beyond which the small-motion assumption is \
             taken as violated (SPEC 7.7): logStatusWarning once and validity.exceeded",
            field!(stroke_limit),
        )
        .unit("1", Some("%"))
        .range(Some(0.0), None);
        for i in 0..6 {
            t.derived(
                format!("mode[{}].frequency", i + 1),
                CalculatedParameter,
                &format!(
                    "Natural frequency of mode {} (K phi = w^2 M phi, ascending)",
                    i + 1
                ),
                move |m: &Self| {
                    m.model
                        .as_ref()
                        .map_or(0.0, |model| model.modes.frequencies_hz()[i])
                },
            )
            .unit("Hz", None);
        }
        for i in 0..6 {
            t.derived(
                format!("mode[{}].damping", i + 1),
                CalculatedParameter,
                &format!("Modal damping ratio of mode {}, (c/k) w / 2", i + 1),
                move |m: &Self| {
                    m.model
                        .as_ref()
                        .map_or(0.0, |model| model.modes.damping_ratio[i])
                },
            )
            .unit("1", None);
        }
        // Model exchange: the time derivatives of the load's twelve continuous states (eq. 31),
        // in state order (FMI 2 lists ModelStructure/Derivatives in this order); the base's
        // angular velocity and its derivative follow every other row.
        for (i, state) in STATE_NAMES[..12].iter().enumerate() {
            let (unit, description) = match i {
                0..=2 => ("m/s", "Rate of"),
                3..=5 => ("rad/s", "Rate of"),
                6..=8 => ("m/s2", "Relative acceleration (eq. 31), rate of"),
                _ => ("rad/s2", "Relative angular acceleration (eq. 31), rate of"),
            };
            let row = t
                .derived(
                    derivative_name(state),
                    Local,
                    &format!("{description} the continuous state {state}"),
                    move |m: &Self| m.exchange_rate()[i],
                )
                .unit(unit, None)
                .derivative_of(state);
            row.depends_on(derivative_knowns(i));
        }
        Self::large_motion_rows(&mut t);
        Self::srs_rows(&mut t);
        Self::base_rotation_rows(&mut t);
        Self::stop_gap_rows(&mut t);
        t.build()
    }

    /// The end stops' event indicators (model exchange), strut by strut: the distance to the
    /// compression stop, then to the extension stop; after every other row.
    fn stop_gap_rows(t: &mut TableBuilder<BumperFmu>) {
        for i in 0..6 {
            for (k, (stop, formula)) in [
                ("compression", "dl + stop.compression"),
                ("extension", "stop.extension - dl"),
            ]
            .into_iter()
            .enumerate()
            {
                t.derived(
                    format!("strut[{}].stopGap.{stop}", i + 1),
                    Causality::Local,
                    &format!(
                        "Distance of strut {} to its {stop} stop, {formula} (negative: past it); \
                         an event indicator of model exchange; 1 m while stop.enable = false \
                         (no event)",
                        i + 1
                    ),
                    move |m: &Self| m.stop_gaps()[2 * i + k],
                )
                .unit("m", Some("mm"))
                .event_indicator();
            }
        }
    }

    /// The base's angular velocity Ω, a continuous state (Ω̇ = base.alpha) that the nonlinear
    /// kinematics needs for its frame terms; after every other row, so that the value
    /// references before it stay.
    fn base_rotation_rows(t: &mut TableBuilder<BumperFmu>) {
        for (i, a) in AXES.iter().enumerate() {
            t.stored(
                format!("base.omega.{a}"),
                Causality::Local,
                &format!(
                    "Angular velocity of the base about {a}, the integral of base.alpha.{a} \
                     from rest at the start (enters the nonlinear kinematics only)"
                ),
                field!(base_omega[i]),
            )
            .unit("rad/s", None);
        }
        for (i, a) in AXES.iter().enumerate() {
            let state = STATE_NAMES[12 + i];
            t.derived(
                derivative_name(state),
                Causality::Local,
                &format!("Rate of the continuous state {state}: base.alpha.{a}"),
                move |m: &Self| m.input[3 + i],
            )
            .unit("rad/s2", None)
            .derivative_of(state)
            .depends_on([(INPUT_NAMES[3 + i], DependencyKind::Constant)]);
        }
    }

    /// Base input component `i`: setting its value ends any derivative given for it before
    /// (a value set without a new derivative is held, never ramped with an old slope).
    fn base_input(i: usize) -> Field<BumperFmu> {
        Field::new(
            move |m: &Self| m.input[i],
            move |m: &mut Self, v| {
                m.input[i] = v;
                m.input_derivative[i] = 0.0;
            },
        )
    }
}

fn table() -> &'static Table<BumperFmu> {
    static TABLE: OnceLock<Table<BumperFmu>> = OnceLock::new();
    TABLE.get_or_init(BumperFmu::build_table)
}

/// Why model exchange refuses the running SRS.
const SRS_IN_MODEL_EXCHANGE: &str = "srs.enable = true: the running SRS follows the \
     co-simulation solver's internal steps and is not computed in model exchange; set \
     srs.enable = false or use co-simulation";

/// The variables of the bumper FMU, in value-reference order.
pub fn variables() -> &'static [Variable] {
    table().variables()
}

/// The bumper as an FMU model (co-simulation and model exchange).
#[derive(Clone, Debug)]
pub struct BumperFmu {
    parameters: Parameters,
    method: Method,
    max_step: f64,
    tolerance: f64,
    stroke_limit: f64,
    time: f64,
    /// Base acceleration at O set by the master for the current step, and its time derivative.
    input: Vector6<f64>,
    input_derivative: Vector6<f64>,
    state: State,
    peaks: Peaks,
    exceeded: bool,
    /// Built at initialization.
    model: Option<BumperModel>,
    solver: Option<Solver>,
    /// The outputs at `time`, computed once per step (getters only read them).
    outputs: Option<Sample>,
    /// Model exchange: an accepted step exceeded the stroke limit; validity.exceeded (a
    /// discrete variable) is set at the event this asked for.
    exceeded_pending: bool,
    /// Kinematics, end stops and gravity (issue 11).
    large: LargeMotion,
    /// Built at initialization for any plant but the paper's linear model without stops
    /// (which steps on the fast path with `model` and `state`).
    large_plant: Option<Plant>,
    /// The state of `large_plant` (12 or 16 components); `state` mirrors its pose and velocity.
    large_state: PlantState,
    /// Ω, the base's angular velocity (integrated from base.alpha; the nonlinear state's own).
    base_omega: [f64; 3],
    /// The end stops in contact as of the last event (model exchange) or step: the right-hand
    /// side holds them between events, so that it stays smooth for the importer's solver.
    mode: Mode,
    /// The optional running SRS (`srs.*`).
    pub(crate) srs: BumperSrs,
    /// Co-simulation or model exchange (the running SRS serves only the first).
    interface: Interface,
}

/// The input over one communication step: the value set by the master, extrapolated with the
/// derivative it gave (zero unless fmi2SetRealInputDerivatives was called).
struct HeldInput<'a> {
    model: &'a BumperModel,
    start: f64,
    value: Vector6<f64>,
    slope: Vector6<f64>,
}

impl Input for HeldInput<'_> {
    fn at(&self, t: f64) -> Vector6<f64> {
        self.model
            .carry_to_com(&(self.value + self.slope * (t - self.start)))
    }

    fn next_breakpoint(&self, _t: f64) -> Option<f64> {
        None
    }
}

/// The smallest solver.step accepted at initialization [s].
pub const MIN_SOLVER_STEP: f64 = 1e-9;

impl BumperFmu {
    /// Sets a parameter or input by its FMU name, as an importer would (for tools and tests
    /// that must configure the core exactly like the FMU).
    pub fn set_by_name(&mut self, name: &str, value: f64) -> Result<(), String> {
        let index = table()
            .find(name)
            .ok_or_else(|| format!("no variable named {name:?}"))?;
        let variable = &variables()[index];
        if !matches!(variable.causality, Causality::Parameter | Causality::Input) {
            return Err(format!(
                "{name} is {:?}, not a parameter or input",
                variable.causality
            ));
        }
        let value = match variable.kind() {
            Kind::Real => Value::Real(value),
            Kind::Integer if value.fract() == 0.0 && value.abs() <= i32::MAX as f64 => {
                Value::Integer(value as i32)
            }
            Kind::Integer => return Err(format!("{name} is an integer, got {value}")),
            Kind::Boolean => Value::Boolean(value != 0.0),
            Kind::String => return Err(format!("{name} is a string")),
        };
        table().set(self, index, &value)
    }

    /// The continuous states of model exchange (module [`exchange`](crate::large_motion::exchange)):
    /// the load's pose and rate, which `state` mirrors for every plant, and Ω.
    fn exchange_state(&self) -> [f64; EXCHANGE_STATE_DIM] {
        let mut y = [0.0; EXCHANGE_STATE_DIM];
        y[..12].copy_from_slice(self.state.as_slice());
        y[12..].copy_from_slice(&self.base_omega);
        y
    }

    /// Derivatives and outputs at exchange state y and base input (at O), the stops held in
    /// `mode`, from the plant's own code (generic, so that dual numbers differentiate it);
    /// `None` before initialization.
    fn evaluate<T: Scalar>(
        &self,
        y: &[T; EXCHANGE_STATE_DIM],
        base: &[T; 6],
    ) -> Option<Evaluation<T>> {
        match (&self.large_plant, &self.model) {
            (Some(plant), _) => Some(plant.evaluate(self.mode, y, base)),
            (None, Some(model)) => Some(model.evaluate(y, base)),
            (None, None) => None,
        }
    }

    /// An error unless initialization built the model.
    fn require_built(&self) -> Result<(), String> {
        match self.model {
            Some(_) => Ok(()),
            None => Err(
                "the model is not initialized (initialization did not complete), so \
                         it has no derivatives or event indicators to give"
                    .into(),
            ),
        }
    }

    /// [`evaluate`](Self::evaluate) at the current states and inputs.
    fn evaluation(&self) -> Option<Evaluation<f64>> {
        self.evaluate(&self.exchange_state(), &self.input.into())
    }

    /// The time derivative of the continuous states (eq. 31 for linear kinematics); zero
    /// before initialization.
    fn exchange_rate(&self) -> [f64; EXCHANGE_STATE_DIM] {
        self.evaluation()
            .map_or([0.0; EXCHANGE_STATE_DIM], |e| e.rate)
    }

    /// Per strut, Δl + s_c and s_e − Δl, the event indicators of the end stops; 1 without
    /// them (or before initialization).
    fn stop_gaps(&self) -> [f64; EVENT_INDICATOR_DIM] {
        let mut gaps = [1.0; EVENT_INDICATOR_DIM];
        if let (Some(plant), Some(e)) = (&self.large_plant, self.evaluation()) {
            plant.event_indicators(&e, &mut gaps);
        }
        gaps
    }

    /// Recomputes the outputs after the importer set the states (model exchange).
    fn refresh_outputs(&mut self) {
        if let Some(e) = self.evaluation() {
            let o = e.outputs(&self.exchange_state(), self.mode);
            self.outputs = Some(crate::simulation::sample_of(self.time, &o, self.input));
        }
    }

    /// Takes the current point into the running peaks (and the stop entries) and checks the
    /// stroke limit of the linear kinematics; true when it is exceeded for the first time
    /// (model exchange).
    fn observe_point(&mut self) -> bool {
        self.refresh_outputs();
        let (Some(model), Some(sample)) = (&self.model, self.outputs) else {
            return false;
        };
        self.peaks.update(&self.input, &sample);
        if self
            .large_plant
            .as_ref()
            .is_some_and(|p| p.kinematics() != crate::large_motion::Kinematics::Linear)
        {
            return false;
        }
        let lengths = model.hexapod.lengths;
        let over =
            (0..6).any(|i| sample.strut_elongation[i].abs() > self.stroke_limit * lengths[i]);
        let newly = over && !self.exceeded && !self.exceeded_pending;
        self.exceeded_pending |= newly;
        newly
    }

    /// Ω over a communication step of the linear kinematics, exactly: base.alpha is linear
    /// over the step (its value and derivative as set).
    fn integrate_base_omega(&mut self, step: f64) {
        let alpha = self.input.fixed_rows::<3>(3);
        let rate = self.input_derivative.fixed_rows::<3>(3);
        for ((omega, a), r) in self
            .base_omega
            .iter_mut()
            .zip(alpha.iter())
            .zip(rate.iter())
        {
            *omega += step * (a + 0.5 * r * step);
        }
    }

    fn exceedance_warning(&self) -> String {
        let length = self.model.as_ref().map_or(0.0, |m| m.hexapod.lengths[0]);
        format!(
            "t = {:.6} s: a strut's stroke ({:.1} mm) exceeded validity.strokeLimit = {} of its \
             static length ({:.1} mm); the small-motion (constant Jacobian) model is no longer valid",
            self.time,
            self.peaks.stroke * 1e3,
            self.stroke_limit,
            length * 1e3
        )
    }

    /// The model parameters as currently set.
    pub fn parameters(&self) -> &Parameters {
        &self.parameters
    }

    /// The solver settings as currently set (`solver.method`, `solver.step`,
    /// `solver.tolerance`), with the input linear over each step as the FMU reads it.
    pub fn solver_settings(&self) -> SolverSettings {
        SolverSettings {
            method: self.method,
            max_step: self.max_step,
            tolerance: self.tolerance,
            interpolation: InputInterpolation::Linear,
        }
    }
}

impl FmuModel for BumperFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn table() -> &'static Table<Self> {
        table()
    }

    fn new() -> Self {
        BumperFmu {
            parameters: Parameters::paper(),
            method: Method::Rk4,
            max_step: 1e-5,
            tolerance: 1e-6,
            stroke_limit: 0.1,
            time: 0.0,
            input: Vector6::zeros(),
            input_derivative: Vector6::zeros(),
            state: State::zeros(),
            peaks: Peaks::default(),
            exceeded: false,
            model: None,
            solver: None,
            outputs: None,
            exceeded_pending: false,
            large: LargeMotion::default(),
            large_plant: None,
            large_state: PlantState::Linear(State::zeros()),
            base_omega: [0.0; 3],
            mode: 0,
            srs: BumperSrs::default(),
            interface: Interface::CoSimulation,
        }
    }

    fn set_input_derivative(&mut self, index: usize, order: i32, value: f64) -> Result<(), String> {
        let variable = &variables()[index];
        if variable.causality != Causality::Input {
            return Err(format!("{} is not a real input", variable.name));
        }
        // The table lists the six base inputs in component order.
        let i = variables()[..index]
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .count();
        if order != 1 {
            return Err(format!(
                "only first-order input derivatives are supported, got order {order}"
            ));
        }
        self.input_derivative[i] = value;
        Ok(())
    }

    fn set_interface(&mut self, interface: Interface) {
        self.interface = interface;
    }

    fn initialize(&mut self, start_time: f64) -> Result<(), ModelFailure> {
        if self.srs.enable && self.interface == Interface::ModelExchange {
            return Err(ModelFailure::Invalid(SRS_IN_MODEL_EXCHANGE.into()));
        }
        let model =
            BumperModel::new(self.parameters).map_err(|e| ModelFailure::Invalid(e.to_string()))?;
        if !(self.stroke_limit.is_finite() && self.stroke_limit > 0.0) {
            return Err(ModelFailure::Invalid(format!(
                "parameter validity.strokeLimit = {} must be positive and finite",
                self.stroke_limit
            )));
        }
        let settings = self.solver_settings();
        // Below this an internal step takes the master's time, not the model's: 1e-9 s is
        // 1e4 times finer than the paper's step and still 1e6 steps per millisecond.
        if self.max_step.is_finite() && self.max_step > 0.0 && self.max_step < MIN_SOLVER_STEP {
            return Err(ModelFailure::Invalid(format!(
                "parameter solver.step = {:e} s is below the smallest supported internal step, \
                 {MIN_SOLVER_STEP:e} s",
                self.max_step
            )));
        }
        // The exact method, which the stability message offers, is the linear model's alone.
        let exact_refused = self.large.check_method(Method::Exact).is_err();
        let solver_failure = |e: crate::solver::SolverError| {
            let mut message = e
                .to_string()
                .replace("max_step", "parameter solver.step")
                .replace("tolerance", "parameter solver.tolerance");
            if exact_refused {
                message = message.replace(
                    " or solver.method = 3 (exact)",
                    " (the exact method serves only kinematics = 1 without end stops)",
                );
            }
            ModelFailure::Invalid(message)
        };
        let solver = Solver::for_model(settings, &model).map_err(solver_failure)?;
        // The stability limit above is that of the linearization at the static pose, which for
        // nonlinear kinematics (with the rigid-body mass model it requires) is the nonlinear
        // model's own linearization there (without gravity's geometric stiffness).
        let large_plant = self.build_large_plant()?;
        // In co-simulation, where the FMU's own solver steps, also the limit with every strut
        // on its end stop (the stops' stiffness adds to the struts').
        if self.interface == Interface::CoSimulation {
            let contact = self.large.stops.contact_model(&self.parameters);
            crate::simulation::check_contact_stability(&settings, contact)
                .map_err(solver_failure)?;
        }
        if large_plant.is_some() && self.srs.enable {
            return Err(ModelFailure::Invalid(
                "srs.enable = true is supported with kinematics = 1 and stop.enable = false only \
                 in this version (the large-motion step does not advance the running SRS)"
                    .into(),
            ));
        }
        let mut outputs = model.sample(start_time, &self.state, self.input);
        if let Some(plant) = &large_plant {
            let rest = plant.rest();
            let o = plant.outputs(&rest).expect("the rest state fits its plant");
            outputs = crate::simulation::sample_of(start_time, &o, self.input);
            self.large_state = rest;
            self.mirror_state(&o);
        }
        self.srs
            .initialize(&outputs.load_acceleration)
            .map_err(ModelFailure::Invalid)?;
        self.outputs = Some(outputs);
        self.large_plant = large_plant;
        self.model = Some(model);
        self.solver = Some(solver);
        self.time = start_time;
        self.mode = 0;
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<StepOutcome, ModelFailure> {
        if self.model.is_none() || self.solver.is_none() {
            return Err(ModelFailure::Invalid("not initialized".into()));
        }
        if self
            .input
            .iter()
            .chain(self.input_derivative.iter())
            .any(|v| !v.is_finite())
        {
            return Err(ModelFailure::Discard(format!(
                "a base input or its derivative is not finite ({:?}); the step is not taken",
                self.input.as_slice()
            )));
        }
        // An internal step that the time cannot resolve (t + solver.step == t: a tiny
        // solver.step or a huge time) would never end the solver's loop: refuse the step
        // instead of hanging the master. A communication step no longer than solver.step is
        // taken whole and always ends.
        // |t| is largest, and its resolution coarsest, at one of the two ends.
        let end = time + step;
        let unresolved = |t: f64| t + self.max_step == t;
        if self.max_step < step && (unresolved(time) || unresolved(end)) {
            return Err(ModelFailure::Discard(format!(
                "solver.step = {:e} s is below the resolution of the time over [{time}, {end}] s \
                 (t + solver.step == t); the step is not taken",
                self.max_step
            )));
        }
        if self.large_plant.is_some() {
            return self.do_step_large(time, step);
        }
        let (Some(model), Some(solver)) = (self.model.as_ref(), self.solver.as_mut()) else {
            return Err(ModelFailure::Invalid("not initialized".into()));
        };
        let input = HeldInput {
            model,
            start: time,
            value: self.input,
            slope: self.input_derivative,
        };
        let mut x = self.state;
        let mut peaks = self.peaks;
        let limit = self.stroke_limit;
        let lengths = model.hexapod.lengths;
        let mut exceeded = self.exceeded;
        let (value, slope) = (self.input, self.input_derivative);
        // The input applied from the step's start counts towards the running peaks; the state
        // there is the last step's end, already observed.
        peaks.update_base(&value);
        let last = Cell::new(None);
        let mut observe = |t: f64, x: &State| {
            let base = value + slope * (t - time);
            let sample = model.sample(t, x, base);
            peaks.update(&base, &sample);
            last.set(Some(sample));
            if !exceeded {
                exceeded = (0..6).any(|i| sample.strut_elongation[i].abs() > limit * lengths[i]);
            }
        };
        // With srs.enable, the internal steps also advance the running SRS (bumper_srs.rs).
        let base = |t: f64| value + slope * (t - time);
        let advanced = self
            .srs
            .observe_steps(time, base, &last, &mut observe, |observe| {
                solver.advance(model, &mut x, time, time + step, &input, observe)
            });
        if let Err(e) = advanced {
            return Err(ModelFailure::Discard(e.to_string()));
        }
        let newly_exceeded = exceeded && !self.exceeded;
        self.outputs = last.get().or(self.outputs);
        self.state = x;
        self.peaks = peaks;
        self.exceeded = exceeded;
        self.integrate_base_omega(step);
        self.time = time + step;
        // An input derivative is for the communication step that follows it (FMI 2 §4.2.1):
        // the next step holds the value last set unless the master gives a new derivative.
        self.input_derivative = Vector6::zeros();
        Ok(StepOutcome {
            warning: newly_exceeded.then(|| self.exceedance_warning()),
        })
    }

    fn time(&self) -> f64 {
        self.time
    }

    const MODEL_EXCHANGE: bool = true;
    const CONTINUOUS_STATES: usize = EXCHANGE_STATE_DIM;
    const EVENT_INDICATORS: usize = EVENT_INDICATOR_DIM;
    const DIRECTIONAL_DERIVATIVES: bool = true;

    fn continuous_states(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.exchange_state());
    }

    /// Every plant: the load's pose and rate and Ω ([`exchange`](crate::large_motion::exchange));
    /// a nonlinear rotation vector of π or more is refused, and so is any state while the
    /// running SRS is on.
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        // Refused at initialization already; a state restored from elsewhere is refused here.
        if self.srs.enable {
            return Err(SRS_IN_MODEL_EXCHANGE.into());
        }
        let y: [f64; EXCHANGE_STATE_DIM] = x
            .try_into()
            .map_err(|_| format!("{} states given, {EXCHANGE_STATE_DIM} needed", x.len()))?;
        if let Some(plant) = &self.large_plant {
            self.large_state = plant.plant_state(&y)?;
        }
        self.state.copy_from_slice(&y[..12]);
        self.base_omega.copy_from_slice(&y[12..]);
        self.refresh_outputs();
        Ok(())
    }

    /// Refused when the model was never built (terminated from initialization or after a
    /// failed one): no derivative of a model that does not exist.
    /// A state so far out that the derivatives overflow is refused too, naming the first
    /// non-finite one, instead of returning it with OK.
    fn derivatives(&self, dx: &mut [f64]) -> Result<(), String> {
        self.require_built()?;
        let rate = self.exchange_rate();
        if let Some(i) = rate.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "der({}) = {} at this state is not finite: the state has run away (the \
                 integration diverged?)",
                STATE_NAMES[i], rate[i]
            ));
        }
        dx.copy_from_slice(&rate);
        Ok(())
    }

    /// The end stops' indicators, the `strut[i].stopGap.*` variables (refused as the
    /// derivatives are).
    fn event_indicators(&self, z: &mut [f64]) -> Result<(), String> {
        self.require_built()?;
        z.copy_from_slice(&self.stop_gaps());
        Ok(())
    }

    /// The static deflection under 1 g of the softest mode, g / ω₁², for the pose (over the
    /// larger hinge radius for the rotations) and that times ω₁ for the rates (Ω's too): the
    /// scale of the motion the bumper makes, so that the importer's absolute tolerance
    /// (relative tolerance times nominal) is relative to it.
    fn nominals_of_continuous_states(&self, nominals: &mut [f64]) {
        let model = match &self.model {
            Some(model) => model.clone(),
            None => match BumperModel::new(self.parameters) {
                Ok(model) => model,
                Err(_) => return nominals.fill(1.0),
            },
        };
        let omega = model.modes.omega[0];
        let deflection = crate::params::STANDARD_GRAVITY / (omega * omega);
        let radius = model
            .parameters
            .geometry
            .ra
            .max(model.parameters.geometry.rb);
        for (i, n) in nominals.iter_mut().enumerate() {
            let pose = if i < 12 && i % 6 < 3 {
                deflection
            } else {
                deflection / radius
            };
            *n = if i < 6 { pose } else { pose * omega };
        }
    }

    fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    /// The running peaks take the accepted point (so in model exchange they are peaks over
    /// the importer's accepted steps and events, not over every right-hand side evaluation);
    /// a first exceedance of the stroke limit asks for an event, where validity.exceeded is
    /// set.
    fn completed_integrator_step(&mut self) -> IntegratorStep {
        let newly = self.observe_point();
        IntegratorStep {
            enter_event_mode: newly,
            warning: newly.then(|| self.exceedance_warning()),
        }
    }

    /// The stops in contact from here on (a strut on a stop's boundary counts as in contact
    /// when it moves into the stop), a new entry counted in stop.contacts; validity.exceeded.
    fn update_discrete_states(&mut self) -> DiscreteUpdate {
        if let (Some(plant), Some(e)) = (&self.large_plant, self.evaluation()) {
            self.mode = plant.mode_after_event(&e);
        }
        self.observe_point();
        if self.exceeded_pending {
            self.exceeded = true;
            self.exceeded_pending = false;
        }
        DiscreteUpdate::default()
    }

    /// Forward-mode AD: the states and inputs as dual numbers whose derivative parts are the
    /// seed, through the same evaluation as the derivatives and outputs; the derivative parts
    /// of the unknowns are J·seed, exact (for the linear model its matrices A, B, C, D).
    fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), String> {
        use num_dual::Dual64;
        let knowns = knowns
            .iter()
            .map(|&vr| linearization::known_index(vr))
            .collect::<Result<Vec<_>, _>>()?;
        let unknowns = unknowns
            .iter()
            .map(|&vr| linearization::unknown(vr))
            .collect::<Result<Vec<_>, _>>()?;
        let mut y = self.exchange_state().map(Dual64::from);
        let mut base: [Dual64; 6] = std::array::from_fn(|i| Dual64::from(self.input[i]));
        for (&j, &s) in knowns.iter().zip(seed) {
            match j.checked_sub(EXCHANGE_STATE_DIM) {
                None => y[j].eps += s,
                Some(k) => base[k].eps += s,
            }
        }
        let e = self
            .evaluate(&y, &base)
            .ok_or("the model is not initialized")?;
        for (out, unknown) in sensitivity.iter_mut().zip(&unknowns) {
            *out = linearization::value(unknown, &e, &y).eps;
        }
        Ok(())
    }

    fn encode_hidden(&self, out: &mut Vec<u8>) {
        for v in self
            .input_derivative
            .iter()
            .chain([&self.peaks.strut_force])
        {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.push(self.exceeded_pending as u8);
        // Large motion: the stops in contact at the last update (to count entries) and the
        // plant's own state (none for the fast path, whose state is in the table).
        out.extend_from_slice(&self.peaks.in_stop.to_le_bytes());
        out.extend_from_slice(&self.mode.to_le_bytes());
        let large = match self.large_plant {
            Some(_) => self.large_state.as_slice(),
            None => &[],
        };
        out.push(large.len() as u8);
        for v in large {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.push(self.model.is_some() as u8);
        if let Some(solver) = &self.solver {
            // Its length varies (the adaptive controller's groups): prefixed, so that what
            // follows can be read.
            let bytes = solver.encode();
            out.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
            out.extend_from_slice(&bytes);
        }
        self.srs.encode(out);
    }

    fn decode_hidden(&mut self, r: &mut Reader) -> Result<(), String> {
        for v in self.input_derivative.iter_mut() {
            *v = r.f64()?;
        }
        self.peaks.strut_force = r.f64()?;
        self.exceeded_pending = match r.u8()? {
            0 => false,
            1 => true,
            other => return Err(format!("pending-exceedance flag {other} is not 0 or 1")),
        };
        self.peaks.in_stop = u16::from_le_bytes([r.u8()?, r.u8()?]);
        let mode = u16::from_le_bytes([r.u8()?, r.u8()?]);
        if mode >> 12 != 0 || (mode != 0 && !self.large.stops.enable) {
            return Err(format!(
                "end-stop mode {mode:#x} in the state is not one of twelve stops, or the stops \
                 are off"
            ));
        }
        let count = r.u8()?;
        let large = (0..count).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
        let initialized = match r.u8()? {
            0 => false,
            1 => true,
            other => {
                return Err(format!(
                    "initialized flag {other} in the state is not 0 or 1"
                ))
            }
        };
        if initialized {
            let time = self.time;
            // The continuous states as the table stored them: in model exchange they, not the
            // plant state, are what the importer set (a rotation vector read back from the
            // quaternion may differ in its last bit), and in co-simulation they mirror it.
            let y = self.exchange_state();
            self.initialize(time).map_err(|e| e.to_string())?;
            self.restore_large_state(&large)?;
            self.state.copy_from_slice(&y[..12]);
            self.base_omega.copy_from_slice(&y[12..]);
            self.mode = mode;
            if let Some(solver) = self.solver.as_mut() {
                let n = r.u32()? as usize;
                solver.decode(r.take(n)?)?;
            }
        } else if !large.is_empty() {
            return Err("the state holds a large-motion state but no initialized model".into());
        }
        self.srs.decode(r)
    }
}
