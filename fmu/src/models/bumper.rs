//! The bumper as a co-simulation model: its variable table (the one source of every name,
//! value reference, unit and start value) and the mapping between the table and the core.
//!
//! In co-simulation the base acceleration is an input that the master sets before each
//! communication step; the relative equation (eq. 31) is integrated throughout (the FMU cannot
//! know when an impact ends, so it does not switch to the paper's stage III).

use crate::instance::{FmuModel, ModelFailure, StepOutcome};
use crate::model::{BumperModel, State};
use crate::params::{MassModel, Parameters};
use crate::simulation::{Peaks, Sample};
use crate::solver::{Input, InputInterpolation, Method, Solver, SolverSettings};
use crate::variables::{self, spec, Causality, Kind, ModelInfo, Value, Variable};
use nalgebra::Vector6;
use std::sync::OnceLock;

/// Where a variable's value lives in [`BumperFmu`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    Time,
    /// Base acceleration at O, component 0..6 (linear x, y, z; angular x, y, z).
    Base(usize),
    /// Absolute load acceleration at C, 0..6.
    LoadAcceleration(usize),
    /// Relative pose, 0..6.
    Pose(usize),
    /// Relative pose rate, 0..6.
    Velocity(usize),
    StrutElongation(usize),
    StrutForce(usize),
    Sar(usize),
    PeakLoad(usize),
    PeakBase(usize),
    PeakStroke,
    ValidityExceeded,
    H,
    Ra,
    Rb,
    AlphaM,
    BetaS,
    K,
    C,
    Mass,
    Inertia(usize, usize),
    Com(usize),
    MassModel,
    SolverMethod,
    SolverStep,
    SolverTolerance,
    StrokeLimit,
    ModeFrequency(usize),
    ModeDamping(usize),
}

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

fn build_table() -> Vec<(Variable, Slot)> {
    use Causality::*;
    let mut t = Vec::new();
    t.push(spec("time", "Simulation time", Independent, Slot::Time).unit("s", None));
    for (i, a) in AXES.iter().enumerate() {
        t.push(
            spec(
                format!("base.a.{a}"),
                format!("Base linear acceleration at O along {a} (hull side, absolute)"),
                Input,
                Slot::Base(i),
            )
            .unit("m/s2", Some("g")),
        );
    }
    for (i, a) in AXES.iter().enumerate() {
        t.push(
            spec(
                format!("base.alpha.{a}"),
                format!("Base angular acceleration about {a} (small rotation)"),
                Input,
                Slot::Base(3 + i),
            )
            .unit("rad/s2", None),
        );
    }
    for (i, a) in AXES.iter().enumerate() {
        t.push(
            spec(
                format!("load.a.{a}"),
                format!(
                    "Absolute linear acceleration of the load at its centre of mass C along {a}"
                ),
                Output,
                Slot::LoadAcceleration(i),
            )
            .unit("m/s2", Some("g")),
        );
    }
    for (i, a) in AXES.iter().enumerate() {
        t.push(
            spec(
                format!("load.alpha.{a}"),
                format!("Absolute angular acceleration of the load about {a}"),
                Output,
                Slot::LoadAcceleration(3 + i),
            )
            .unit("rad/s2", None),
        );
    }
    for (i, a) in AXES.iter().enumerate() {
        t.push(
            spec(
                format!("load.pose.{a}"),
                format!("Displacement of C relative to the base along {a}"),
                Output,
                Slot::Pose(i),
            )
            .unit("m", Some("mm")),
        );
    }
    for (i, a) in ROTATIONS.iter().enumerate() {
        t.push(
            spec(
                format!("load.pose.{a}"),
                format!(
                    "Small rotation of the load relative to the base about {}",
                    AXES[i]
                ),
                Output,
                Slot::Pose(3 + i),
            )
            .unit("rad", Some("deg")),
        );
    }
    for (i, a) in AXES.iter().enumerate() {
        t.push(
            spec(
                format!("load.v.{a}"),
                format!("Velocity of C relative to the base along {a}"),
                Output,
                Slot::Velocity(i),
            )
            .unit("m/s", None),
        );
    }
    for (i, a) in AXES.iter().enumerate() {
        t.push(
            spec(
                format!("load.omega.{a}"),
                format!("Angular velocity of the load relative to the base about {a}"),
                Output,
                Slot::Velocity(3 + i),
            )
            .unit("rad/s", None),
        );
    }
    for i in 0..6 {
        t.push(
            spec(
                format!("strut[{}].elongation", i + 1),
                format!(
                    "Elongation of strut {} from its static length (positive = extension)",
                    i + 1
                ),
                Output,
                Slot::StrutElongation(i),
            )
            .unit("m", Some("mm")),
        );
    }
    for i in 0..6 {
        t.push(
            spec(
                format!("strut[{}].force", i + 1),
                format!(
                    "Axial force of strut {}, k·Δl + c·Δl' (positive = tension)",
                    i + 1
                ),
                Output,
                Slot::StrutForce(i),
            )
            .unit("N", None),
        );
    }
    for (i, a) in AXES.iter().enumerate() {
        t.push(spec(format!("sar.{a}"), format!("Shock acceleration ratio on {a} (eq. 33): running peak of |load.a.{a}| over running peak of |base.a.{a}|; 0 while base.a.{a} has been 0"), Output, Slot::Sar(i)).unit("1", Some("%")));
    }
    for (i, a) in AXES.iter().enumerate() {
        t.push(
            spec(
                format!("peak.load.a.{a}"),
                format!("Running peak of |load.a.{a}|"),
                Output,
                Slot::PeakLoad(i),
            )
            .unit("m/s2", Some("g")),
        );
    }
    for (i, a) in AXES.iter().enumerate() {
        t.push(
            spec(
                format!("peak.base.a.{a}"),
                format!("Running peak of |base.a.{a}| as applied"),
                Output,
                Slot::PeakBase(i),
            )
            .unit("m/s2", Some("g")),
        );
    }
    t.push(
        spec(
            "peak.stroke",
            "Largest |strut elongation| of any strut so far (rattle space used)",
            Output,
            Slot::PeakStroke,
        )
        .unit("m", Some("mm")),
    );
    t.push(spec("validity.exceeded", "True once any strut's |elongation| has exceeded validity.strokeLimit times its static length: the small-motion (constant Jacobian) assumption no longer holds", Output, Slot::ValidityExceeded));
    t.push(
        spec(
            "geometry.h",
            "Height between the lower and upper hinge planes (Table 1)",
            Parameter,
            Slot::H,
        )
        .unit("m", Some("mm"))
        .range(Some(0.0), None),
    );
    t.push(
        spec(
            "geometry.Ra",
            "Radius of the mobile (top) hinge circle (Table 1)",
            Parameter,
            Slot::Ra,
        )
        .unit("m", Some("mm"))
        .range(Some(0.0), None),
    );
    t.push(
        spec(
            "geometry.Rb",
            "Radius of the static (base) hinge circle (Table 1)",
            Parameter,
            Slot::Rb,
        )
        .unit("m", Some("mm"))
        .range(Some(0.0), None),
    );
    t.push(
        spec(
            "geometry.alpha_m",
            "Half-flare angle of the hinge pairs on the mobile platform (Table 1)",
            Parameter,
            Slot::AlphaM,
        )
        .unit("rad", Some("deg")),
    );
    t.push(
        spec(
            "geometry.beta_s",
            "Half-flare angle of the hinge pairs on the base (Table 1)",
            Parameter,
            Slot::BetaS,
        )
        .unit("rad", Some("deg")),
    );
    t.push(
        spec(
            "strut.k",
            "Axial stiffness of one buffer bar (Table 2)",
            Parameter,
            Slot::K,
        )
        .unit("N/m", None)
        .range(Some(0.0), None),
    );
    t.push(
        spec(
            "strut.c",
            "Axial damping of one buffer bar (Table 2)",
            Parameter,
            Slot::C,
        )
        .unit("N.s/m", None)
        .range(Some(0.0), None),
    );
    t.push(
        spec(
            "load.m",
            "Mass of the load: navigation unit plus mobile platform (Table 2)",
            Parameter,
            Slot::Mass,
        )
        .unit("kg", None)
        .range(Some(0.0), None),
    );
    for (name, i, j) in [
        ("xx", 0, 0),
        ("yy", 1, 1),
        ("zz", 2, 2),
        ("xy", 0, 1),
        ("xz", 0, 2),
        ("yz", 1, 2),
    ] {
        t.push(spec(format!("load.I.{name}"), format!("Element ({}, {}) of the load's inertia tensor about C in Cxyz, as printed in Table 2 (not a product of inertia to negate)", AXES[i], AXES[j]), Parameter, Slot::Inertia(i, j)).unit("kg.m2", None));
    }
    for (i, a) in AXES.iter().enumerate() {
        t.push(
            spec(
                format!("load.p.{a}"),
                format!(
                    "Position of the load's centre of mass C in the base frame OXYZ, {a} (Table 2)"
                ),
                Parameter,
                Slot::Com(i),
            )
            .unit("m", Some("mm")),
        );
    }
    t.push(spec("massModel", "Mass matrix: 1 = paper (eq. 18-20, I_O with the parallel-axis term), 2 = rigidBody (I_C, consistent with coordinates about C)", Parameter, Slot::MassModel).range(Some(1.0), Some(2.0)));
    t.push(spec("solver.method", "Integrator: 1 = rk4 (classical Runge-Kutta, fixed step solver.step, the paper's method), 2 = dopri45 (Dormand-Prince 5(4), error control to solver.tolerance, steps <= solver.step), 3 = exact (matrix exponential; exact for the input held or linear over a step)", Parameter, Slot::SolverMethod).range(Some(1.0), Some(3.0)));
    t.push(
        spec(
            "solver.step",
            "Largest internal step (the fixed step of rk4)",
            Parameter,
            Slot::SolverStep,
        )
        .unit("s", Some("ms"))
        .range(Some(MIN_SOLVER_STEP), None),
    );
    t.push(
        spec(
            "solver.tolerance",
            "dopri45: bound on the local error relative to the size of the motion so far",
            Parameter,
            Slot::SolverTolerance,
        )
        .unit("1", None)
        .range(Some(0.0), Some(1.0)),
    );
    t.push(spec("validity.strokeLimit", "Fraction of a strut's static length beyond which the small-motion assumption is taken as violated (SPEC 7.7): logStatusWarning once and validity.exceeded", Parameter, Slot::StrokeLimit).unit("1", Some("%")).range(Some(0.0), None));
    for i in 0..6 {
        t.push(
            spec(
                format!("mode[{}].frequency", i + 1),
                format!(
                    "Natural frequency of mode {} (K phi = w^2 M phi, ascending)",
                    i + 1
                ),
                CalculatedParameter,
                Slot::ModeFrequency(i),
            )
            .unit("Hz", None),
        );
    }
    for i in 0..6 {
        t.push(
            spec(
                format!("mode[{}].damping", i + 1),
                format!("Modal damping ratio of mode {}, (c/k) w / 2", i + 1),
                CalculatedParameter,
                Slot::ModeDamping(i),
            )
            .unit("1", None),
        );
    }
    let defaults = BumperFmu::new();
    variables::build_table(t, |slot| defaults.read(slot))
}

fn table() -> &'static [(Variable, Slot)] {
    static TABLE: OnceLock<Vec<(Variable, Slot)>> = OnceLock::new();
    TABLE.get_or_init(build_table)
}

/// The variables of the bumper FMU, in value-reference order.
pub fn variables() -> &'static [Variable] {
    static VARIABLES: OnceLock<Vec<Variable>> = OnceLock::new();
    VARIABLES.get_or_init(|| table().iter().map(|(v, _)| v.clone()).collect())
}

/// The co-simulation model of the bumper.
#[derive(Clone, Debug)]
pub struct BumperFmu {
    parameters: Parameters,
    method: i32,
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

fn method_of(code: i32) -> Option<Method> {
    match code {
        1 => Some(Method::Rk4),
        2 => Some(Method::DormandPrince45),
        3 => Some(Method::Exact),
        _ => None,
    }
}

impl BumperFmu {
    fn read(&self, slot: Slot) -> Value {
        let p = &self.parameters;
        let real = Value::Real;
        let modes = || self.model.as_ref().map(|m| &m.modes);
        match slot {
            Slot::Time => real(self.time),
            Slot::Base(i) => real(self.input[i]),
            Slot::LoadAcceleration(i) => real(
                self.outputs
                    .as_ref()
                    .map_or(0.0, |o| o.load_acceleration[i]),
            ),
            Slot::Pose(i) => real(self.state[i]),
            Slot::Velocity(i) => real(self.state[6 + i]),
            Slot::StrutElongation(i) => {
                real(self.outputs.as_ref().map_or(0.0, |o| o.strut_elongation[i]))
            }
            Slot::StrutForce(i) => real(self.outputs.as_ref().map_or(0.0, |o| o.strut_force[i])),
            Slot::Sar(i) => {
                let base = self.peaks.base_acceleration[i];
                real(if base > 0.0 {
                    self.peaks.load_acceleration[i] / base
                } else {
                    0.0
                })
            }
            Slot::PeakLoad(i) => real(self.peaks.load_acceleration[i]),
            Slot::PeakBase(i) => real(self.peaks.base_acceleration[i]),
            Slot::PeakStroke => real(self.peaks.stroke),
            Slot::ValidityExceeded => Value::Boolean(self.exceeded),
            Slot::H => real(p.geometry.h),
            Slot::Ra => real(p.geometry.ra),
            Slot::Rb => real(p.geometry.rb),
            Slot::AlphaM => real(p.geometry.alpha_m),
            Slot::BetaS => real(p.geometry.beta_s),
            Slot::K => real(p.strut.k),
            Slot::C => real(p.strut.c),
            Slot::Mass => real(p.load.mass),
            Slot::Inertia(i, j) => real(p.load.inertia[(i, j)]),
            Slot::Com(i) => real(p.load.com[i]),
            Slot::MassModel => Value::Integer(match p.mass_model {
                MassModel::Paper => 1,
                MassModel::RigidBody => 2,
            }),
            Slot::SolverMethod => Value::Integer(self.method),
            Slot::SolverStep => real(self.max_step),
            Slot::SolverTolerance => real(self.tolerance),
            Slot::StrokeLimit => real(self.stroke_limit),
            Slot::ModeFrequency(i) => real(modes().map_or(0.0, |m| m.frequencies_hz()[i])),
            Slot::ModeDamping(i) => real(modes().map_or(0.0, |m| m.damping_ratio[i])),
        }
    }

    fn write(&mut self, slot: Slot, value: Value) -> Result<(), String> {
        let p = &mut self.parameters;
        match (slot, value) {
            (Slot::Base(i), Value::Real(v)) => self.input[i] = v,
            (Slot::H, Value::Real(v)) => p.geometry.h = v,
            (Slot::Ra, Value::Real(v)) => p.geometry.ra = v,
            (Slot::Rb, Value::Real(v)) => p.geometry.rb = v,
            (Slot::AlphaM, Value::Real(v)) => p.geometry.alpha_m = v,
            (Slot::BetaS, Value::Real(v)) => p.geometry.beta_s = v,
            (Slot::K, Value::Real(v)) => p.strut.k = v,
            (Slot::C, Value::Real(v)) => p.strut.c = v,
            (Slot::Mass, Value::Real(v)) => p.load.mass = v,
            (Slot::Inertia(i, j), Value::Real(v)) => {
                // The tensor is symmetric: one parameter sets both elements.
                p.load.inertia[(i, j)] = v;
                p.load.inertia[(j, i)] = v;
            }
            (Slot::Com(i), Value::Real(v)) => p.load.com[i] = v,
            (Slot::MassModel, Value::Integer(v)) => {
                p.mass_model = match v {
                    1 => MassModel::Paper,
                    2 => MassModel::RigidBody,
                    _ => {
                        return Err(format!(
                            "massModel must be 1 (paper) or 2 (rigidBody), got {v}"
                        ))
                    }
                }
            }
            (Slot::SolverMethod, Value::Integer(v)) => {
                if method_of(v).is_none() {
                    return Err(format!(
                        "solver.method must be 1 (rk4), 2 (dopri45) or 3 (exact), got {v}"
                    ));
                }
                self.method = v;
            }
            (Slot::SolverStep, Value::Real(v)) => self.max_step = v,
            (Slot::SolverTolerance, Value::Real(v)) => self.tolerance = v,
            (Slot::StrokeLimit, Value::Real(v)) => self.stroke_limit = v,
            (slot, value) => return Err(format!("{slot:?} cannot be set to {value:?}")),
        }
        Ok(())
    }

    /// Sets a parameter or input by its FMU name, as an importer would (for tools and tests
    /// that must configure the core exactly like the FMU).
    pub fn set_by_name(&mut self, name: &str, value: f64) -> Result<(), String> {
        let index = variables()
            .iter()
            .position(|v| v.name == name)
            .ok_or_else(|| format!("no variable named {name:?}"))?;
        let value = match variables()[index].start {
            Value::Real(_) => Value::Real(value),
            Value::Integer(_) if value.fract() == 0.0 && value.abs() <= i32::MAX as f64 => {
                Value::Integer(value as i32)
            }
            Value::Integer(_) => return Err(format!("{name} is an integer, got {value}")),
            Value::Boolean(_) => Value::Boolean(value != 0.0),
            Value::String(_) => return Err(format!("{name} is a string")),
        };
        self.write(table()[index].1, value)
    }

    /// The model parameters as currently set.
    pub fn parameters(&self) -> &Parameters {
        &self.parameters
    }

    /// The solver settings as currently set (`solver.method`, `solver.step`,
    /// `solver.tolerance`), with the input linear over each step as the FMU reads it.
    pub fn solver_settings(&self) -> Result<SolverSettings, String> {
        Ok(SolverSettings {
            method: method_of(self.method)
                .ok_or_else(|| format!("solver.method = {} is not 1, 2 or 3", self.method))?,
            max_step: self.max_step,
            tolerance: self.tolerance,
            interpolation: InputInterpolation::Linear,
        })
    }

    /// The internal state that the variable table does not hold, as f64 words in their
    /// serialization order (one list, for writing and for reading).
    fn words_mut(&mut self) -> impl Iterator<Item = &mut f64> {
        std::iter::once(&mut self.time)
            .chain(self.input.iter_mut())
            .chain(self.input_derivative.iter_mut())
            .chain(self.state.iter_mut())
            .chain(self.peaks.load_acceleration.iter_mut())
            .chain(self.peaks.base_acceleration.iter_mut())
            .chain([&mut self.peaks.stroke, &mut self.peaks.strut_force])
    }
}

/// Positions of the Real parameters in the table: serialized by value.
fn real_parameters() -> impl Iterator<Item = usize> {
    variables()
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Parameter && v.kind() == Kind::Real)
        .map(|(i, _)| i)
}

impl FmuModel for BumperFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn variables() -> &'static [Variable] {
        variables()
    }

    fn new() -> Self {
        BumperFmu {
            parameters: Parameters::paper(),
            method: 1,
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
        }
    }

    fn get(&self, index: usize) -> Value {
        self.read(table()[index].1)
    }

    fn set(&mut self, index: usize, value: Value) -> Result<(), String> {
        self.write(table()[index].1, value)
    }

    fn set_input_derivative(&mut self, index: usize, order: i32, value: f64) -> Result<(), String> {
        match (table()[index].1, order) {
            (Slot::Base(i), 1) => {
                self.input_derivative[i] = value;
                Ok(())
            }
            (Slot::Base(_), _) => Err(format!(
                "only first-order input derivatives are supported, got order {order}"
            )),
            _ => Err(format!("{} is not a real input", table()[index].0.name)),
        }
    }

    fn initialize(&mut self, start_time: f64) -> Result<(), ModelFailure> {
        let model =
            BumperModel::new(self.parameters).map_err(|e| ModelFailure::Invalid(e.to_string()))?;
        if !(self.stroke_limit.is_finite() && self.stroke_limit > 0.0) {
            return Err(ModelFailure::Invalid(format!(
                "parameter validity.strokeLimit = {} must be positive and finite",
                self.stroke_limit
            )));
        }
        let settings = self.solver_settings().map_err(ModelFailure::Invalid)?;
        // Below this an internal step takes the master's time, not the model's: 1e-9 s is
        // 1e4 times finer than the paper's step and still 1e6 steps per millisecond.
        if self.max_step.is_finite() && self.max_step > 0.0 && self.max_step < MIN_SOLVER_STEP {
            return Err(ModelFailure::Invalid(format!(
                "parameter solver.step = {:e} s is below the smallest supported internal step, \
                 {MIN_SOLVER_STEP:e} s",
                self.max_step
            )));
        }
        let solver = Solver::new(settings).map_err(|e| {
            ModelFailure::Invalid(
                e.to_string()
                    .replace("max_step", "parameter solver.step")
                    .replace("tolerance", "parameter solver.tolerance"),
            )
        })?;
        self.outputs = Some(model.sample(start_time, &self.state, self.input));
        self.model = Some(model);
        self.solver = Some(solver);
        self.time = start_time;
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<StepOutcome, ModelFailure> {
        let (Some(model), Some(solver)) = (self.model.as_ref(), self.solver.as_mut()) else {
            return Err(ModelFailure::Invalid("not initialized".into()));
        };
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
        let mut last = None;
        let mut observe = |t: f64, x: &State| {
            let base = value + slope * (t - time);
            let sample = model.sample(t, x, base);
            peaks.update(&base, &sample);
            last = Some(sample);
            if !exceeded {
                exceeded = (0..6).any(|i| sample.strut_elongation[i].abs() > limit * lengths[i]);
            }
        };
        if let Err(e) = solver.advance(model, &mut x, time, time + step, &input, &mut observe) {
            return Err(ModelFailure::Discard(e.to_string()));
        }
        let newly_exceeded = exceeded && !self.exceeded;
        self.outputs = last.or(self.outputs);
        self.state = x;
        self.peaks = peaks;
        self.exceeded = exceeded;
        self.time = time + step;
        Ok(StepOutcome {
            warning: newly_exceeded.then(|| {
                format!(
                    "t = {:.6} s: a strut's stroke ({:.1} mm) exceeded validity.strokeLimit = {} of its \
                     static length ({:.1} mm); the small-motion (constant Jacobian) model is no longer valid",
                    self.time,
                    self.peaks.stroke * 1e3,
                    limit,
                    lengths[0] * 1e3
                )
            }),
        })
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn encode_state(&self, out: &mut Vec<u8>) {
        for i in real_parameters() {
            if let Value::Real(v) = self.get(i) {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out.extend_from_slice(&(self.parameters.mass_model as i32).to_le_bytes());
        out.extend_from_slice(&self.method.to_le_bytes());
        out.push(self.exceeded as u8);
        out.push(self.model.is_some() as u8);
        for v in self.clone().words_mut() {
            out.extend_from_slice(&v.to_le_bytes());
        }
        let dopri = self.solver.as_ref().map(|s| s.encode()).unwrap_or_default();
        out.extend_from_slice(&dopri);
    }

    fn decode_state(bytes: &[u8]) -> Result<Self, String> {
        let mut r = crate::instance::Reader::new(bytes);
        let mut m = BumperFmu::new();
        for i in real_parameters() {
            m.set(i, Value::Real(r.f64()?))?;
        }
        m.parameters.mass_model = match r.i32()? {
            0 => MassModel::Paper,
            1 => MassModel::RigidBody,
            other => return Err(format!("mass model {other} in the state is not known")),
        };
        m.method = r.i32()?;
        m.exceeded = r.u8()? != 0;
        let initialized = r.u8()? != 0;
        for word in m.words_mut() {
            *word = r.f64()?;
        }
        if initialized {
            let time = m.time;
            m.initialize(time).map_err(|e| e.to_string())?;
            m.time = time;
            if let Some(s) = m.solver.as_mut() {
                s.decode(r.rest())?;
            }
        }
        Ok(m)
    }
}
