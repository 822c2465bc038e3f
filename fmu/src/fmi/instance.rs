//! The instance life cycle shared by the FMI 2 and FMI 3 glue: one state machine, every call
//! checked against it, every refusal logged, FMU states and their serialization.
//!
//! The glue modules translate C calls into these methods and [`Status`] into the C enums;
//! everything that decides lives here or in the model.

use crate::fmi::variables::{
    fnv1a, instantiation_token, Causality, Kind, ModelInfo, Table, Value, Variable, LOG_CATEGORIES,
};

/// An FMU model: its variable table, how to initialize and advance it (co-simulation) and,
/// if it offers model exchange, its continuous states, derivatives and events.
pub trait FmuModel: Clone + Send + Sized + 'static {
    fn info() -> &'static ModelInfo;
    /// The variable table; a variable's value reference is its position.
    fn table() -> &'static Table<Self>;
    /// The variables, in value-reference order.
    fn variables() -> &'static [Variable] {
        Self::table().variables()
    }
    /// A model holding its start values.
    fn new() -> Self;
    /// Sets the `order`-th time derivative of real input `index` for the next step.
    fn set_input_derivative(&mut self, index: usize, order: i32, value: f64) -> Result<(), String>;
    /// Leaves initialization mode: validates the parameters and builds what stepping needs.
    fn initialize(&mut self, start_time: f64) -> Result<(), ModelFailure>;
    /// Advances from `time` by `step`. On failure the model keeps its last good state.
    fn do_step(&mut self, time: f64, step: f64) -> Result<StepOutcome, ModelFailure>;
    /// The model's current time.
    fn time(&self) -> f64;
    /// Appends the state that the table's stored variables do not hold (the FMU state is the
    /// table's [`encode`](Table::encode) followed by this).
    fn encode_hidden(&self, out: &mut Vec<u8>);
    /// Reads what [`encode_hidden`](Self::encode_hidden) wrote, into a model whose stored
    /// variables have just been decoded, and rebuilds what stepping needs.
    fn decode_hidden(&mut self, r: &mut Reader) -> Result<(), String>;
    /// The FMU's `resources/` directory, if the host gave a readable one (at instantiation,
    /// after every reset and into every deserialized state). Models that ship no data ignore it.
    fn set_resources(&mut self, _dir: Option<&std::path::Path>) {}

    // --- Model exchange (FMI 2 §3, FMI 3 §3) ----------------------------------------------
    // A model that offers it sets MODEL_EXCHANGE and implements the methods below; the
    // defaults describe a co-simulation-only model. The counts are constants of the model
    // (the modelDescription states them); the vectors are slices of those lengths, so a model
    // with another state vector or with event indicators fits without a change here.

    /// Whether the model offers model exchange.
    const MODEL_EXCHANGE: bool = false;
    /// The number of continuous states (the length of [`continuous_states`](Self::continuous_states)).
    const CONTINUOUS_STATES: usize = 0;
    /// The number of event indicators.
    const EVENT_INDICATORS: usize = 0;
    /// Whether [`directional_derivative`](Self::directional_derivative) is implemented.
    const DIRECTIONAL_DERIVATIVES: bool = false;

    /// The continuous states into `out`, [`CONTINUOUS_STATES`](Self::CONTINUOUS_STATES) of
    /// them.
    fn continuous_states(&self, _out: &mut [f64]) {}
    /// Sets the continuous states from a slice of the right length with finite values (both
    /// checked by the instance).
    fn set_continuous_states(&mut self, _x: &[f64]) -> Result<(), String> {
        Err("this model has no continuous states".into())
    }
    /// The time derivatives of the continuous states at the current time, states and inputs;
    /// an error (never made-up values) when the model cannot give them (not built).
    fn derivatives(&self, _dx: &mut [f64]) -> Result<(), String> {
        Err("this model has no continuous states".into())
    }
    /// Typical magnitudes of the continuous states, for the importer's error control.
    fn nominals_of_continuous_states(&self, nominals: &mut [f64]) {
        nominals.fill(1.0);
    }
    /// The event indicators, [`EVENT_INDICATORS`](Self::EVENT_INDICATORS) of them: a state
    /// event happens where one changes sign; an error when the model cannot give them.
    fn event_indicators(&self, _z: &mut [f64]) -> Result<(), String> {
        Ok(())
    }
    /// The interface the instance was instantiated for, told once after `new` (and after a
    /// reset), so that initialization can refuse what one interface cannot serve.
    fn set_interface(&mut self, _interface: Interface) {}
    /// Sets the model time (model exchange: the importer's solver owns time).
    fn set_time(&mut self, _time: f64) {}
    /// The importer accepted a step: the model may take the current point into what depends
    /// on the run's history, and ask for an event.
    fn completed_integrator_step(&mut self) -> IntegratorStep {
        IntegratorStep::default()
    }
    /// Event mode: the discrete states are updated at the current point.
    fn update_discrete_states(&mut self) -> DiscreteUpdate {
        DiscreteUpdate::default()
    }
    /// The directional derivative `sensitivity = J seed` of the unknowns (outputs, state
    /// derivatives; by value reference) with respect to the knowns (inputs, continuous
    /// states), exact at the current point. The slices have the lengths of their references.
    fn directional_derivative(
        &self,
        _unknowns: &[u32],
        _knowns: &[u32],
        _seed: &[f64],
        _sensitivity: &mut [f64],
    ) -> Result<(), String> {
        Err("directional derivatives are not provided by this model".into())
    }
}

/// What the model says after an accepted integrator step (model exchange).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IntegratorStep {
    /// The model needs event mode at this point (a discrete variable is to change).
    pub enter_event_mode: bool,
    /// A warning to log once.
    pub warning: Option<String>,
}

/// What an update of the discrete states in event mode reports (model exchange).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DiscreteUpdate {
    /// The continuous states were changed by the event (the importer must read them again).
    pub states_changed: bool,
    /// The next time event, if any.
    pub next_event_time: Option<f64>,
}

/// Which FMI interface an instance was instantiated for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Interface {
    fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "co-simulation",
            Interface::ModelExchange => "model exchange",
        }
    }
}

/// Why the model refused.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelFailure {
    /// The parameters or settings are invalid: an error, the instance must be reset.
    Invalid(String),
    /// This step could not be taken (e.g. it diverged); the state is that before the step.
    Discard(String),
}

impl std::fmt::Display for ModelFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelFailure::Invalid(m) | ModelFailure::Discard(m) => f.write_str(m),
        }
    }
}

/// What a successful step has to report.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepOutcome {
    /// A warning to log once (e.g. the small-motion assumption was just violated).
    pub warning: Option<String>,
}

/// Status of a call, common to both APIs (the glue maps it to fmi2Status / fmi3Status).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// The phases of the state machines of co-simulation (FMI 2 §4.2.4, FMI 3 §4.2) and model
/// exchange (FMI 2 §3.2.3, FMI 3 §3.2): Instantiated → InitializationMode → StepMode (CS) or
/// EventMode ⇄ ContinuousTimeMode (ME) → Terminated. The numbers are those of serialized states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated = 0,
    InitializationMode = 1,
    /// Co-simulation after initialization.
    StepMode = 2,
    Terminated = 3,
    /// Model exchange: discrete states are updated here (after initialization, at events).
    EventMode = 4,
    /// Model exchange: the importer integrates the continuous states.
    ContinuousTimeMode = 5,
    /// A model error happened: only getters, reset and free are allowed.
    Error = 6,
}

impl Phase {
    /// Whether an instance of `interface` can be in this phase.
    fn belongs_to(self, interface: Interface) -> bool {
        match self {
            Phase::StepMode => interface == Interface::CoSimulation,
            Phase::EventMode | Phase::ContinuousTimeMode => interface == Interface::ModelExchange,
            _ => true,
        }
    }
}

/// The host's logger: (status, category, message).
pub type LogFn = Box<dyn Fn(Status, &str, &str) + Send>;

/// An FMU instance.
pub struct Instance<M: FmuModel> {
    name: String,
    interface: Interface,
    phase: Phase,
    model: M,
    start_time: f64,
    stop_time: Option<f64>,
    logger: LogFn,
    resources: Option<std::path::PathBuf>,
    /// Per entry of [`LOG_CATEGORIES`]: whether messages of that category reach the logger.
    enabled: Vec<bool>,
}

/// A saved FMU state (fmi2GetFMUstate / fmi3GetFMUState).
#[derive(Clone)]
pub struct Snapshot<M: FmuModel> {
    phase: Phase,
    model: M,
    start_time: f64,
    stop_time: Option<f64>,
}

const MAGIC: &[u8; 8] = b"SBFMUST1";

fn category_index(name: &str) -> Option<usize> {
    LOG_CATEGORIES.iter().position(|(c, _)| *c == name)
}

fn status_category(status: Status) -> &'static str {
    match status {
        Status::Ok => "logEvents",
        Status::Warning => "logStatusWarning",
        Status::Discard => "logStatusDiscard",
        Status::Error => "logStatusError",
        Status::Fatal => "logStatusFatal",
    }
}

impl<M: FmuModel> Instance<M> {
    /// The instantiation token (FMI 3) / GUID (FMI 2) of this build.
    pub fn token() -> String {
        instantiation_token(M::info(), M::variables())
    }

    /// Creates an instance after checking the token against this build's. Warnings and
    /// discards are logged by default; events too if `logging_on`. Errors always are.
    pub fn new(
        name: &str,
        interface: Interface,
        token: &str,
        logging_on: bool,
        resources: Option<std::path::PathBuf>,
        logger: LogFn,
    ) -> Result<Self, String> {
        let expected = Self::token();
        if token != expected {
            let message = format!(
                "instantiation token / GUID {token:?} does not match this binary's {expected:?}: the \
                 modelDescription.xml and the binary come from different builds"
            );
            logger(Status::Error, "logStatusError", &message);
            return Err(message);
        }
        if interface == Interface::ModelExchange && !M::MODEL_EXCHANGE {
            let message = format!(
                "{} implements co-simulation only: model exchange cannot be instantiated",
                M::info().model_name
            );
            logger(Status::Error, "logStatusError", &message);
            return Err(message);
        }
        let enabled = LOG_CATEGORIES
            .iter()
            .map(|(c, _)| logging_on || matches!(*c, "logStatusWarning" | "logStatusDiscard"))
            .collect();
        let mut model = M::new();
        model.set_resources(resources.as_deref());
        model.set_interface(interface);
        Ok(Instance {
            name: name.to_owned(),
            interface,
            phase: Phase::Instantiated,
            model,
            start_time: 0.0,
            stop_time: None,
            logger,
            resources,
            enabled,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn interface(&self) -> Interface {
        self.interface
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    /// Logs through the host's logger: errors always, other messages if their category is on.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        let on = status >= Status::Error
            || category_index(category).is_some_and(|i| self.enabled[i])
            || self.enabled[category_index("logAll").expect("declared")];
        if on {
            (self.logger)(status, category, message);
        }
    }

    /// Logs `message` under the category of `status` and returns `status`.
    pub fn fail(&self, status: Status, message: &str) -> Status {
        self.log(status, status_category(status), message);
        status
    }

    /// An internal failure (a caught panic): the instance goes to the error state.
    pub fn mark_failed(&mut self, message: &str) {
        self.phase = Phase::Error;
        self.log(Status::Fatal, "logStatusFatal", message);
    }

    /// Logs a warning under logStatusWarning.
    pub fn warn(&self, message: &str) {
        self.log(Status::Warning, "logStatusWarning", message);
    }

    fn event(&self, message: &str) {
        self.log(Status::Ok, "logEvents", message);
    }

    /// fmi2SetDebugLogging / fmi3SetDebugLogging. An empty list with `on` enables every
    /// category; an unknown category is an error and changes nothing.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let mut indices = Vec::with_capacity(categories.len());
        for c in categories {
            match category_index(c) {
                Some(i) => indices.push(i),
                None => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(c, _)| *c).collect();
                    return self.fail(
                        Status::Error,
                        &format!("unknown log category {c:?}; the declared ones are {known:?}"),
                    );
                }
            }
        }
        if categories.is_empty() {
            self.enabled.iter_mut().for_each(|e| *e = on);
        } else {
            for i in indices {
                self.enabled[i] = on;
            }
        }
        Status::Ok
    }

    /// Refuses a call of the other interface (a model-exchange call in a co-simulation
    /// instance or the reverse), naming both.
    fn require_interface(&self, call: &str, interface: Interface) -> Result<(), Status> {
        if self.interface == interface {
            return Ok(());
        }
        Err(self.fail(
            Status::Error,
            &format!(
                "{call} is a {} function, but this instance was instantiated for {}",
                interface.name(),
                self.interface.name()
            ),
        ))
    }

    fn require(&self, call: &str, allowed: &[Phase]) -> Result<(), Status> {
        if allowed.contains(&self.phase) {
            Ok(())
        } else {
            Err(self.fail(
                Status::Error,
                &format!(
                    "{call} is not allowed in state {:?} (allowed in {allowed:?})",
                    self.phase
                ),
            ))
        }
    }

    fn lookup(
        &self,
        call: &str,
        vr: u32,
        kind: Kind,
    ) -> Result<(usize, &'static Variable), Status> {
        let vars = M::variables();
        let Some(var) = vars.get(vr as usize) else {
            return Err(self.fail(
                Status::Error,
                &format!(
                    "{call}: unknown value reference {vr} (valid: 0..={})",
                    vars.len() - 1
                ),
            ));
        };
        if var.kind() != kind {
            return Err(self.fail(
                Status::Error,
                &format!(
                    "{call}: {} (value reference {vr}) is {:?}, not {kind:?}",
                    var.name,
                    var.kind()
                ),
            ));
        }
        Ok((vr as usize, var))
    }

    /// Reads variables; `write(i, value)` stores the i-th result.
    pub fn get(
        &self,
        call: &str,
        vrs: &[u32],
        kind: Kind,
        mut write: impl FnMut(usize, Value),
    ) -> Status {
        for (i, &vr) in vrs.iter().enumerate() {
            let (index, var) = match self.lookup(call, vr, kind) {
                Ok(found) => found,
                Err(status) => return status,
            };
            let available = match self.phase {
                Phase::Instantiated => {
                    matches!(var.causality, Causality::Parameter | Causality::Input)
                }
                _ => true,
            };
            if !available {
                return self.fail(
                    Status::Error,
                    &format!(
                        "{call}: {} has no value before initialization mode",
                        var.name
                    ),
                );
            }
            write(i, M::table().get(&self.model, index));
        }
        Status::Ok
    }

    /// Sets variables. Every reference, type, causality and value of the call is checked
    /// before anything is stored, so a refused call changes nothing.
    pub fn set(
        &mut self,
        call: &str,
        vrs: &[u32],
        kind: Kind,
        value: impl Fn(usize) -> Value,
    ) -> Status {
        for (i, &vr) in vrs.iter().enumerate() {
            let var = match self.lookup(call, vr, kind) {
                Ok((_, var)) => var,
                Err(status) => return status,
            };
            let allowed: &[Phase] = match var.causality {
                Causality::Parameter => &[Phase::Instantiated, Phase::InitializationMode],
                Causality::Input => &[
                    Phase::Instantiated,
                    Phase::InitializationMode,
                    Phase::StepMode,
                    Phase::EventMode,
                    Phase::ContinuousTimeMode,
                ],
                _ => &[],
            };
            if !allowed.contains(&self.phase) {
                let why = if allowed.is_empty() {
                    format!("it is {:?} and can never be set", var.causality)
                } else {
                    format!(
                        "a {:?} can only be set in {allowed:?}, the instance is in {:?}",
                        var.causality, self.phase
                    )
                };
                return self.fail(
                    Status::Error,
                    &format!("{call}: cannot set {}: {why}", var.name),
                );
            }
            let value = value(i);
            if let Value::Real(v) = value {
                if !v.is_finite() {
                    return self.fail(
                        Status::Error,
                        &format!(
                            "{call}: value {v} for {} is not finite; nothing was set",
                            var.name
                        ),
                    );
                }
            }
            if let Err(message) = M::table().check(vr as usize, &value) {
                return self.fail(
                    Status::Error,
                    &format!("{call}: {message}; nothing was set"),
                );
            }
        }
        // Every value passed: only now is anything stored.
        for (i, &vr) in vrs.iter().enumerate() {
            M::table().put(&mut self.model, vr as usize, &value(i));
        }
        Status::Ok
    }

    /// fmi2SetRealInputDerivatives.
    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Status {
        let call = "SetRealInputDerivatives";
        if let Err(s) = self
            .require_interface(call, Interface::CoSimulation)
            .and_then(|()| self.require(call, &[Phase::InitializationMode, Phase::StepMode]))
        {
            return s;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let index = match self.lookup(call, vr, Kind::Real) {
                Ok((index, _)) => index,
                Err(status) => return status,
            };
            if !values[i].is_finite() {
                return self.fail(
                    Status::Error,
                    &format!("{call}: derivative {} is not finite", values[i]),
                );
            }
            if let Err(message) = self.model.set_input_derivative(index, orders[i], values[i]) {
                return self.fail(Status::Error, &format!("{call}: {message}"));
            }
        }
        Status::Ok
    }

    /// fmi2SetupExperiment, and the time arguments of fmi3EnterInitializationMode.
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        if let Err(s) = self.require("SetupExperiment", &[Phase::Instantiated]) {
            return s;
        }
        if !start_time.is_finite() || stop_time.is_some_and(|t| !(t.is_finite() && t >= start_time))
        {
            return self.fail(
                Status::Error,
                &format!(
                    "start time {start_time} / stop time {stop_time:?} are not a valid interval"
                ),
            );
        }
        self.start_time = start_time;
        self.stop_time = stop_time;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.require("EnterInitializationMode", &[Phase::Instantiated]) {
            return s;
        }
        self.phase = Phase::InitializationMode;
        Status::Ok
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.require("ExitInitializationMode", &[Phase::InitializationMode]) {
            return s;
        }
        match self.model.initialize(self.start_time) {
            Ok(()) => {
                self.phase = match self.interface {
                    Interface::CoSimulation => Phase::StepMode,
                    Interface::ModelExchange => Phase::EventMode,
                };
                self.event(&format!(
                    "{}: initialized at t = {}",
                    self.name, self.start_time
                ));
                Status::Ok
            }
            Err(failure) => {
                self.phase = Phase::Error;
                self.fail(
                    Status::Error,
                    &format!("ExitInitializationMode: {failure}; reset the instance or free it"),
                )
            }
        }
    }

    /// Advances by `step` from `current`, which must be where the last step ended.
    pub fn do_step(&mut self, current: f64, step: f64) -> Status {
        if let Err(s) = self
            .require_interface("DoStep", Interface::CoSimulation)
            .and_then(|()| self.require("DoStep", &[Phase::StepMode]))
        {
            return s;
        }
        if !(step.is_finite() && step > 0.0) {
            return self.fail(
                Status::Error,
                &format!("DoStep: communication step size {step} must be positive and finite"),
            );
        }
        let time = self.model.time();
        let slack = 1e-9 * step + 8.0 * f64::EPSILON * time.abs();
        if !current.is_finite() || (current - time).abs() > slack {
            return self.fail(
                Status::Error,
                &format!("DoStep: current communication point {current} does not continue the last step, which ended at {time}"),
            );
        }
        if let Some(stop) = self.stop_time {
            if current + step > stop * (1.0 + 1e-12) + 1e-12 {
                return self.fail(
                    Status::Error,
                    &format!(
                        "DoStep: step to {} goes past the stop time {stop} given at initialization",
                        current + step
                    ),
                );
            }
        }
        match self.model.do_step(current, step) {
            Ok(StepOutcome { warning: None }) => Status::Ok,
            Ok(StepOutcome { warning: Some(w) }) => self.fail(Status::Warning, &w),
            Err(ModelFailure::Discard(m)) => self.fail(
                Status::Discard,
                &format!(
                    "DoStep from t = {current} by {step}: {m}; the state before the step is kept"
                ),
            ),
            Err(ModelFailure::Invalid(m)) => {
                self.phase = Phase::Error;
                self.fail(Status::Error, &format!("DoStep: {m}"))
            }
        }
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.require(
            "Terminate",
            &[
                Phase::InitializationMode,
                Phase::StepMode,
                Phase::EventMode,
                Phase::ContinuousTimeMode,
                Phase::Error,
            ],
        ) {
            return s;
        }
        self.phase = Phase::Terminated;
        self.event(&format!(
            "{}: terminated at t = {}",
            self.name,
            self.model.time()
        ));
        Status::Ok
    }

    /// Back to the state right after instantiation, start values included.
    pub fn reset(&mut self) -> Status {
        self.model = M::new();
        self.model.set_resources(self.resources.as_deref());
        self.model.set_interface(self.interface);
        self.phase = Phase::Instantiated;
        self.start_time = 0.0;
        self.stop_time = None;
        self.event(&format!("{}: reset", self.name));
        Status::Ok
    }

    pub fn time(&self) -> f64 {
        self.model.time()
    }

    // --- Model exchange ------------------------------------------------------------------

    /// The checks every model-exchange call starts with: the interface, then the phase.
    fn require_me(&self, call: &str, allowed: &[Phase]) -> Result<(), Status> {
        self.require_interface(call, Interface::ModelExchange)?;
        self.require(call, allowed)
    }

    /// A vector argument must have the model's length (nx or nz); a refusal names both.
    fn require_len(
        &self,
        call: &str,
        what: &str,
        given: usize,
        wanted: usize,
    ) -> Result<(), Status> {
        if given == wanted {
            return Ok(());
        }
        Err(self.fail(
            Status::Error,
            &format!("{call}: {what} = {given}, but this FMU has {wanted}; nothing was done"),
        ))
    }

    /// Phases in which the model is built and its continuous part can be read.
    const ME_READABLE: &'static [Phase] = &[
        Phase::EventMode,
        Phase::ContinuousTimeMode,
        Phase::Terminated,
    ];

    /// fmi2SetTime / fmi3SetTime.
    pub fn set_time(&mut self, call: &str, time: f64) -> Result<Status, Status> {
        self.require_me(call, &[Phase::EventMode, Phase::ContinuousTimeMode])?;
        if !time.is_finite() {
            return Err(self.fail(Status::Error, &format!("{call}: time {time} is not finite")));
        }
        self.model.set_time(time);
        Ok(Status::Ok)
    }

    /// fmi2SetContinuousStates / fmi3SetContinuousStates: every value is checked before any
    /// is stored.
    pub fn set_continuous_states(&mut self, call: &str, x: &[f64]) -> Result<Status, Status> {
        self.require_me(call, &[Phase::ContinuousTimeMode])?;
        self.require_len(call, "nx", x.len(), M::CONTINUOUS_STATES)?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(self.fail(
                Status::Error,
                &format!("{call}: x[{i}] = {} is not finite; nothing was set", x[i]),
            ));
        }
        self.model
            .set_continuous_states(x)
            .map(|()| Status::Ok)
            .map_err(|m| self.fail(Status::Error, &format!("{call}: {m}")))
    }

    /// fmi2GetContinuousStates / fmi3GetContinuousStates (also in initialization mode: the
    /// start values).
    pub fn get_continuous_states(&self, call: &str, out: &mut [f64]) -> Result<Status, Status> {
        self.require_me(
            call,
            &[
                Phase::InitializationMode,
                Phase::EventMode,
                Phase::ContinuousTimeMode,
                Phase::Terminated,
            ],
        )?;
        self.require_len(call, "nx", out.len(), M::CONTINUOUS_STATES)?;
        self.model.continuous_states(out);
        Ok(Status::Ok)
    }

    /// fmi2GetDerivatives / fmi3GetContinuousStateDerivatives.
    pub fn get_derivatives(&self, call: &str, out: &mut [f64]) -> Result<Status, Status> {
        self.require_me(call, Self::ME_READABLE)?;
        self.require_len(call, "nx", out.len(), M::CONTINUOUS_STATES)?;
        self.model
            .derivatives(out)
            .map(|()| Status::Ok)
            .map_err(|m| self.fail(Status::Error, &format!("{call}: {m}")))
    }

    /// fmi2GetNominalsOfContinuousStates / fmi3GetNominalsOfContinuousStates.
    pub fn get_nominals(&self, call: &str, out: &mut [f64]) -> Result<Status, Status> {
        self.require_me(
            call,
            &[
                Phase::Instantiated,
                Phase::InitializationMode,
                Phase::EventMode,
                Phase::ContinuousTimeMode,
                Phase::Terminated,
            ],
        )?;
        self.require_len(call, "nx", out.len(), M::CONTINUOUS_STATES)?;
        self.model.nominals_of_continuous_states(out);
        Ok(Status::Ok)
    }

    /// fmi2GetEventIndicators / fmi3GetEventIndicators.
    pub fn get_event_indicators(&self, call: &str, out: &mut [f64]) -> Result<Status, Status> {
        self.require_me(call, Self::ME_READABLE)?;
        self.require_len(call, "nz", out.len(), M::EVENT_INDICATORS)?;
        self.model
            .event_indicators(out)
            .map(|()| Status::Ok)
            .map_err(|m| self.fail(Status::Error, &format!("{call}: {m}")))
    }

    /// fmi2EnterEventMode / fmi3EnterEventMode.
    pub fn enter_event_mode(&mut self, call: &str) -> Result<Status, Status> {
        self.require_me(call, &[Phase::ContinuousTimeMode])?;
        self.phase = Phase::EventMode;
        Ok(Status::Ok)
    }

    /// fmi2NewDiscreteStates / fmi3UpdateDiscreteStates: the discrete states at this event;
    /// one call reaches the fixed point (the model never needs a second iteration).
    pub fn update_discrete_states(&mut self, call: &str) -> Result<DiscreteUpdate, Status> {
        self.require_me(call, &[Phase::EventMode])?;
        Ok(self.model.update_discrete_states())
    }

    /// fmi2EnterContinuousTimeMode / fmi3EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self, call: &str) -> Result<Status, Status> {
        self.require_me(call, &[Phase::EventMode])?;
        self.phase = Phase::ContinuousTimeMode;
        Ok(Status::Ok)
    }

    /// fmi2CompletedIntegratorStep / fmi3CompletedIntegratorStep: whether event mode is
    /// needed, and the status (a warning is logged).
    pub fn completed_integrator_step(&mut self, call: &str) -> Result<(bool, Status), Status> {
        self.require_me(call, &[Phase::ContinuousTimeMode])?;
        let step = self.model.completed_integrator_step();
        let status = match step.warning {
            Some(w) => self.fail(Status::Warning, &w),
            None => Status::Ok,
        };
        Ok((step.enter_event_mode, status))
    }

    /// fmi2GetDirectionalDerivative / fmi3GetDirectionalDerivative, in co-simulation and model
    /// exchange once the model is built.
    pub fn directional_derivative(
        &self,
        call: &str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<Status, Status> {
        if !M::DIRECTIONAL_DERIVATIVES {
            return Err(self.fail(
                Status::Error,
                &format!("{call}: directional derivatives are not provided by this FMU"),
            ));
        }
        self.require(
            call,
            &[
                Phase::StepMode,
                Phase::EventMode,
                Phase::ContinuousTimeMode,
                Phase::Terminated,
            ],
        )?;
        self.require_len(call, "the number of seeds", seed.len(), knowns.len())?;
        self.require_len(
            call,
            "the number of sensitivities",
            sensitivity.len(),
            unknowns.len(),
        )?;
        if let Some(i) = seed.iter().position(|v| !v.is_finite()) {
            return Err(self.fail(
                Status::Error,
                &format!("{call}: seed[{i}] = {} is not finite", seed[i]),
            ));
        }
        self.model
            .directional_derivative(unknowns, knowns, seed, sensitivity)
            .map(|()| Status::Ok)
            .map_err(|m| self.fail(Status::Error, &format!("{call}: {m}")))
    }

    const STATE_PHASES: &'static [Phase] = &[
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::StepMode,
        Phase::EventMode,
        Phase::ContinuousTimeMode,
        Phase::Terminated,
    ];

    pub fn get_state(&self) -> Result<Snapshot<M>, Status> {
        self.require("GetFMUState", Self::STATE_PHASES)?;
        Ok(Snapshot {
            phase: self.phase,
            model: self.model.clone(),
            start_time: self.start_time,
            stop_time: self.stop_time,
        })
    }

    pub fn set_state(&mut self, snapshot: &Snapshot<M>) -> Status {
        if let Err(s) = self.require("SetFMUState", Self::STATE_PHASES) {
            return s;
        }
        if !snapshot.phase.belongs_to(self.interface) {
            return self.fail(
                Status::Error,
                &format!(
                    "SetFMUState: the state was taken in {:?}, a phase of another interface than \
                     this {} instance's; nothing was changed",
                    snapshot.phase,
                    self.interface.name()
                ),
            );
        }
        self.phase = snapshot.phase;
        self.model = snapshot.model.clone();
        self.start_time = snapshot.start_time;
        self.stop_time = snapshot.stop_time;
        Status::Ok
    }

    /// The serialized form: magic, the build's token, the phase and times, the model's state,
    /// and an FNV-1a checksum of all that, so that a foreign, truncated or other-version blob
    /// is recognised and refused.
    pub fn serialize(snapshot: &Snapshot<M>) -> Vec<u8> {
        let mut out = Vec::with_capacity(1024);
        out.extend_from_slice(MAGIC);
        let token = Self::token();
        out.extend_from_slice(&(token.len() as u32).to_le_bytes());
        out.extend_from_slice(token.as_bytes());
        out.push(snapshot.phase as u8);
        out.extend_from_slice(&snapshot.start_time.to_le_bytes());
        out.extend_from_slice(&snapshot.stop_time.unwrap_or(f64::NAN).to_le_bytes());
        M::table().encode(&snapshot.model, &mut out);
        snapshot.model.encode_hidden(&mut out);
        let sum = fnv1a(&out, 0xcbf29ce484222325);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    pub fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        self.require("DeSerializeFMUState", Self::STATE_PHASES)?;
        let mut snapshot = Self::parse(bytes, self.resources.as_deref())
            .map_err(|m| self.fail(Status::Error, &format!("DeSerializeFMUState: {m}")))?;
        snapshot.model.set_interface(self.interface);
        if !snapshot.phase.belongs_to(self.interface) {
            return Err(self.fail(
                Status::Error,
                &format!(
                    "DeSerializeFMUState: the state was taken in {:?}, a phase of another \
                     interface than this {} instance's",
                    snapshot.phase,
                    self.interface.name()
                ),
            ));
        }
        Ok(snapshot)
    }

    fn parse(bytes: &[u8], resources: Option<&std::path::Path>) -> Result<Snapshot<M>, String> {
        if bytes.len() < MAGIC.len() + 8 || &bytes[..MAGIC.len()] != MAGIC {
            return Err("the data is not a serialized state of this FMU".into());
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        let mut r = Reader::new(&body[MAGIC.len()..]);
        let token_len = r.u32()? as usize;
        let token = String::from_utf8_lossy(r.take(token_len)?).into_owned();
        if token != Self::token() {
            return Err(format!(
                "the state comes from another build or version of the FMU (token {token})"
            ));
        }
        if fnv1a(body, 0xcbf29ce484222325).to_le_bytes() != sum {
            return Err("the data is truncated or corrupted (checksum mismatch)".into());
        }
        let phase = match r.u8()? {
            0 => Phase::Instantiated,
            1 => Phase::InitializationMode,
            2 => Phase::StepMode,
            3 => Phase::Terminated,
            4 => Phase::EventMode,
            5 => Phase::ContinuousTimeMode,
            other => return Err(format!("phase {other} in the state is not valid")),
        };
        let start_time = r.f64()?;
        let stop = r.f64()?;
        // The resources belong to the instance, not to the state: the restored model gets the
        // directory of the instance it is restored into.
        let mut model = M::new();
        model.set_resources(resources);
        M::table().decode(&mut model, &mut r)?;
        model.decode_hidden(&mut r)?;
        if !r.rest().is_empty() {
            return Err("the state has trailing bytes".into());
        }
        Ok(Snapshot {
            phase,
            model,
            start_time,
            stop_time: (!stop.is_nan()).then_some(stop),
        })
    }
}

/// Little-endian reader over a byte slice, for state deserialization.
pub struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes }
    }

    pub fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.bytes.len() < n {
            return Err("the state is truncated".into());
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Ok(head)
    }

    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }

    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }

    pub fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }

    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }

    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.bytes.len()
    }

    pub fn rest(&mut self) -> &'a [u8] {
        std::mem::take(&mut self.bytes)
    }
}
