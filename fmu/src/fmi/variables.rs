//! The vocabulary of an FMU's variable table: one row per scalar variable, from which the
//! getters and setters, both modelDescription.xml files and the documentation are derived.

/// FMI causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Causality {
    /// The independent variable (time).
    Independent,
    /// Set by the user before initialization.
    Parameter,
    /// Computed from the parameters during initialization.
    CalculatedParameter,
    Input,
    Output,
    /// Computed and exposed, not part of the interface's connections (the state derivatives
    /// `der(...)` of model exchange).
    Local,
}

/// FMI variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variability {
    /// Cannot change after initialization.
    Fixed,
    /// Changes only at discrete instants (Boolean and Integer outputs).
    Discrete,
    Continuous,
}

/// FMI `initial` attribute (omitted from the XML where the standard's default applies).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Initial {
    Exact,
    Calculated,
}

/// The scalar type of a variable and its value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// FMI 2 Real, FMI 3 Float64.
    Real(f64),
    /// FMI 2 Integer, FMI 3 Int32.
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// The type of a variable, without a value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    String,
}

impl Value {
    pub fn kind(&self) -> Kind {
        match self {
            Value::Real(_) => Kind::Real,
            Value::Integer(_) => Kind::Integer,
            Value::Boolean(_) => Kind::Boolean,
            Value::String(_) => Kind::String,
        }
    }
}

/// One scalar variable of the FMU interface.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Structured name, e.g. `base.a.x` or `strut[3].force`.
    pub name: String,
    pub value_reference: u32,
    pub description: String,
    pub causality: Causality,
    pub variability: Variability,
    /// `initial` where it must be stated (calculated parameters and outputs: calculated).
    pub initial: Option<Initial>,
    /// Type and start value (the start value is taken from the model's defaults, so there is
    /// no second copy of it here).
    pub start: Value,
    /// Whether `start` is written to the XML (parameters and inputs: yes; outputs: no).
    pub has_start: bool,
    /// Unit name from [`UNITS`] (Real variables).
    pub unit: Option<&'static str>,
    /// Preferred display unit of `unit`, one of its [`DisplayUnit`]s.
    pub display_unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The value reference of the continuous state this variable is the time derivative of
    /// (FMI 2 `derivative`, FMI 3 `derivative`).
    pub derivative: Option<u32>,
    /// For outputs and state derivatives: the knowns (inputs and continuous states) the value
    /// depends on at the current instant, with how (FMI 2 §2.2.8 `dependencies` /
    /// `dependenciesKind`, FMI 3 §2.4.8). `None`: not stated, every known counts.
    pub dependencies: Option<Vec<(u32, DependencyKind)>>,
    /// An event indicator of model exchange (FMI 3 `ModelStructure/EventIndicator`, in table
    /// order, which is the order of fmi2/fmi3GetEventIndicators).
    pub event_indicator: bool,
}

/// How an unknown depends on a known (FMI 2 dependenciesKind, FMI 3 dependenciesKind).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DependencyKind {
    /// Linear, with a factor that never changes (a literal coefficient such as 1).
    Constant,
    /// Linear, with a factor that changes only with fixed parameters.
    Fixed,
    /// Any other dependency (nonlinear).
    Dependent,
}

impl Causality {
    /// The attribute value, as FMI 2 and FMI 3 spell it (the one spelling the modelDescription
    /// and the documentation share).
    pub fn fmi_name(self) -> &'static str {
        match self {
            Causality::Independent => "independent",
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

impl Variability {
    /// The attribute value, as FMI 2 and FMI 3 spell it.
    pub fn fmi_name(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

impl Initial {
    /// The attribute value, as FMI 2 and FMI 3 spell it.
    pub fn fmi_name(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        }
    }
}

impl DependencyKind {
    /// The `dependenciesKind` entry, as FMI 2 and FMI 3 spell it.
    pub fn fmi_name(self) -> &'static str {
        match self {
            DependencyKind::Constant => "constant",
            DependencyKind::Fixed => "fixed",
            DependencyKind::Dependent => "dependent",
        }
    }
}

impl Variable {
    pub fn kind(&self) -> Kind {
        self.start.kind()
    }
}

/// A Rust type a variable holds, with the FMI type it is exchanged as.
pub trait Scalar: Sized + 'static {
    const KIND: Kind;
    fn to_value(&self) -> Value;
    /// The value as this type, from a value of kind [`Self::KIND`]; an error names what is
    /// wrong (an integer that is not one of an enumeration's codes).
    fn from_value(value: &Value) -> Result<Self, String>;
    /// The declared range (enumerations: their smallest and largest code).
    fn range() -> (Option<f64>, Option<f64>) {
        (None, None)
    }
}

fn wrong_kind(value: &Value, kind: Kind) -> String {
    format!("{value:?} is not {kind:?}")
}

impl Scalar for f64 {
    const KIND: Kind = Kind::Real;
    fn to_value(&self) -> Value {
        Value::Real(*self)
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        match value {
            Value::Real(v) => Ok(*v),
            other => Err(wrong_kind(other, Self::KIND)),
        }
    }
}

impl Scalar for i32 {
    const KIND: Kind = Kind::Integer;
    fn to_value(&self) -> Value {
        Value::Integer(*self)
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        match value {
            Value::Integer(v) => Ok(*v),
            other => Err(wrong_kind(other, Self::KIND)),
        }
    }
}

impl Scalar for bool {
    const KIND: Kind = Kind::Boolean;
    fn to_value(&self) -> Value {
        Value::Boolean(*self)
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        match value {
            Value::Boolean(v) => Ok(*v),
            other => Err(wrong_kind(other, Self::KIND)),
        }
    }
}

impl Scalar for String {
    const KIND: Kind = Kind::String;
    fn to_value(&self) -> Value {
        Value::String(self.clone())
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        match value {
            Value::String(v) => Ok(v.clone()),
            other => Err(wrong_kind(other, Self::KIND)),
        }
    }
}

/// Makes an enum an Integer variable with the given codes and their names: the setter refuses
/// any other integer, naming the codes, and the declared range is the codes' span.
///
/// ```ignore
/// enumeration!(MassModel, "massModel", {
///     1 => MassModel::Paper = "paper",
///     2 => MassModel::RigidBody = "rigidBody",
/// });
/// ```
macro_rules! enumeration {
    ($ty:ty, $name:literal, { $($code:literal => $variant:path = $label:literal),+ $(,)? }) => {
        impl $crate::fmi::variables::Scalar for $ty {
            const KIND: $crate::fmi::variables::Kind = $crate::fmi::variables::Kind::Integer;
            fn to_value(&self) -> $crate::fmi::variables::Value {
                $crate::fmi::variables::Value::Integer(match self { $($variant => $code),+ })
            }
            fn from_value(value: &$crate::fmi::variables::Value) -> Result<Self, String> {
                match value {
                    $($crate::fmi::variables::Value::Integer($code) => Ok($variant),)+
                    $crate::fmi::variables::Value::Integer(other) => Err(format!(
                        "{} must be {}, got {other}",
                        $name,
                        $crate::fmi::variables::list_codes(&[$(($code, $label)),+])
                    )),
                    other => Err(format!("{} must be an Integer, got {other:?}", $name)),
                }
            }
            fn range() -> (Option<f64>, Option<f64>) {
                let codes = [$($code),+];
                (
                    codes.iter().min().map(|&c| c as f64),
                    codes.iter().max().map(|&c| c as f64),
                )
            }
        }
    };
}
pub(crate) use enumeration;

/// "1 (rk4), 2 (dopri45) or 3 (exact)".
pub fn list_codes(codes: &[(i32, &str)]) -> String {
    let items: Vec<String> = codes.iter().map(|(c, l)| format!("{c} ({l})")).collect();
    match items.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        _ => items.join(""),
    }
}

type Getter<M> = Box<dyn Fn(&M) -> Value + Send + Sync>;
type Putter<M> = Box<dyn Fn(&mut M, &Value) + Send + Sync>;

/// Where a variable's value lives in model `M`: read and written through one place.
pub struct Field<M> {
    kind: Kind,
    range: (Option<f64>, Option<f64>),
    get: Getter<M>,
    check: fn(&Value) -> Result<(), String>,
    put: Putter<M>,
}

impl<M> Field<M> {
    /// A field read by `get` and written by `put` (which cannot fail: every value that
    /// [`Scalar::from_value`] accepts is stored).
    pub fn new<T: Scalar>(
        get: impl Fn(&M) -> T + Send + Sync + 'static,
        put: impl Fn(&mut M, T) + Send + Sync + 'static,
    ) -> Self {
        Field {
            kind: T::KIND,
            range: T::range(),
            get: Box::new(move |m| get(m).to_value()),
            check: |v| T::from_value(v).map(drop),
            put: Box::new(move |m, v| {
                if let Ok(x) = T::from_value(v) {
                    put(m, x)
                }
            }),
        }
    }
}

/// A field of the model (`self.<path>`) as a [`Field`], written once for reading and writing.
/// Used where `Self` is the model.
///
/// ```ignore
/// field!(parameters.strut.k)   // reads and writes self.parameters.strut.k
/// ```
macro_rules! field {
    ($($path:tt)+) => {
        $crate::fmi::variables::Field::new(
            move |m: &Self| m.$($path)+.clone(),
            move |m: &mut Self, v| m.$($path)+ = v,
        )
    };
}
pub(crate) use field;

/// How a row reaches its value.
enum Access<M> {
    /// Stored in the model: read, written by setters where the causality allows, and saved in
    /// FMU states (outputs that are state, such as the pose and the running peaks, too).
    Stored(Field<M>),
    /// Computed from what is stored: read only, not saved.
    Derived(Getter<M>),
}

/// One row of a model's table: the variable (name, value reference, FMI attributes, start
/// value) and where its value lives.
pub struct Row<M> {
    pub variable: Variable,
    access: Access<M>,
    /// Names of the variables in [`Row::derivative_of`] / [`Row::depends_on`], resolved to
    /// value references when the table is built.
    derivative_of: Option<String>,
    depends_on: Option<Vec<(String, DependencyKind)>>,
}

/// The variable table of a model: the one description from which the getters, the setters
/// with their checks, the FMU-state encoding, both modelDescription.xml files and the
/// documentation follow. A variable's value reference is its position.
pub struct Table<M> {
    rows: Vec<Row<M>>,
    variables: Vec<Variable>,
}

/// Builds a [`Table`]: one call per variable, in value-reference order.
pub struct TableBuilder<M> {
    rows: Vec<Row<M>>,
    defaults: M,
}

/// The FMI attributes that follow from the causality (FMI 2 §2.2.7, FMI 3 §2.4.7): parameters
/// fixed and exact, calculated parameters fixed and calculated, inputs with a start, outputs
/// calculated; non-real outputs discrete.
fn attributes(causality: Causality, kind: Kind) -> (Variability, Option<Initial>, bool) {
    let (variability, initial, has_start) = match causality {
        Causality::Independent => (Variability::Continuous, None, false),
        Causality::Parameter => (Variability::Fixed, Some(Initial::Exact), true),
        Causality::CalculatedParameter => (Variability::Fixed, Some(Initial::Calculated), false),
        Causality::Input => (Variability::Continuous, None, true),
        Causality::Output | Causality::Local => {
            (Variability::Continuous, Some(Initial::Calculated), false)
        }
    };
    let variability = match (kind, variability) {
        (Kind::Real, v) => v,
        (_, Variability::Continuous) => Variability::Discrete,
        (_, v) => v,
    };
    (variability, initial, has_start)
}

impl<M> TableBuilder<M> {
    /// A builder whose start values are those of `defaults` (the model as `new` makes it),
    /// with the independent variable `time` [s], stored at `time`, as value reference 0 (every
    /// model has it, first).
    pub fn new(defaults: M, time: Field<M>) -> Self {
        let mut builder = TableBuilder {
            rows: Vec::new(),
            defaults,
        };
        builder
            .stored("time", Causality::Independent, "Simulation time", time)
            .unit("s", None);
        builder
    }

    fn push(
        &mut self,
        name: String,
        causality: Causality,
        description: &str,
        kind: Kind,
        access: Access<M>,
    ) -> &mut Row<M> {
        let start = match &access {
            Access::Stored(f) => (f.get)(&self.defaults),
            Access::Derived(get) => get(&self.defaults),
        };
        let range = match &access {
            Access::Stored(f) => f.range,
            Access::Derived(_) => (None, None),
        };
        let (variability, initial, has_start) = attributes(causality, kind);
        self.rows.push(Row {
            variable: Variable {
                name,
                value_reference: self.rows.len() as u32,
                description: description.split_whitespace().collect::<Vec<_>>().join(" "),
                causality,
                variability,
                initial,
                start,
                has_start,
                unit: None,
                display_unit: None,
                min: range.0,
                max: range.1,
                derivative: None,
                event_indicator: false,
                dependencies: None,
            },
            access,
            derivative_of: None,
            depends_on: None,
        });
        self.rows.last_mut().expect("just pushed")
    }

    /// A variable stored in the model at `field`. Descriptions may be wrapped in the source:
    /// runs of white space become one space.
    pub fn stored(
        &mut self,
        name: impl Into<String>,
        causality: Causality,
        description: &str,
        field: Field<M>,
    ) -> &mut Row<M> {
        let kind = field.kind;
        self.push(
            name.into(),
            causality,
            description,
            kind,
            Access::Stored(field),
        )
    }

    /// A variable computed from the model by `get`: never set, not saved in FMU states.
    pub fn derived<T: Scalar>(
        &mut self,
        name: impl Into<String>,
        causality: Causality,
        description: &str,
        get: impl Fn(&M) -> T + Send + Sync + 'static,
    ) -> &mut Row<M> {
        let get: Getter<M> = Box::new(move |m| get(m).to_value());
        self.push(
            name.into(),
            causality,
            description,
            T::KIND,
            Access::Derived(get),
        )
    }

    /// The table, with the names given to [`Row::derivative_of`] and [`Row::depends_on`]
    /// resolved. Panics on a name no row has: a table is a constant of the program, checked
    /// by its tests.
    pub fn build(mut self) -> Table<M> {
        let names: Vec<String> = self.rows.iter().map(|r| r.variable.name.clone()).collect();
        let resolve = |name: &str| -> u32 {
            names
                .iter()
                .position(|n| n == name)
                .unwrap_or_else(|| panic!("the variable table has no variable named {name:?}"))
                as u32
        };
        for row in &mut self.rows {
            if let Some(state) = &row.derivative_of {
                row.variable.derivative = Some(resolve(state));
            }
            if let Some(knowns) = &row.depends_on {
                row.variable.dependencies =
                    Some(knowns.iter().map(|(n, k)| (resolve(n), *k)).collect());
            }
        }
        let variables = self.rows.iter().map(|r| r.variable.clone()).collect();
        Table {
            rows: self.rows,
            variables,
        }
    }
}

impl<M> Row<M> {
    /// The unit (one of [`UNITS`]) and its preferred display unit.
    pub fn unit(&mut self, unit: &'static str, display: Option<&'static str>) -> &mut Self {
        self.variable.unit = Some(unit);
        self.variable.display_unit = display;
        self
    }

    /// Declares this variable the time derivative of the continuous state named `state`.
    pub fn derivative_of(&mut self, state: &str) -> &mut Self {
        self.derivative_of = Some(state.to_owned());
        self
    }

    /// Marks this variable an event indicator (model exchange): its value is the one
    /// fmi*GetEventIndicators returns at its position among the indicators.
    pub fn event_indicator(&mut self) -> &mut Self {
        self.variable.event_indicator = true;
        self
    }

    /// Declares the knowns (inputs, continuous states) this output or derivative depends on
    /// at the current instant; an empty list: on none of them.
    pub fn depends_on<S: AsRef<str>>(
        &mut self,
        knowns: impl IntoIterator<Item = (S, DependencyKind)>,
    ) -> &mut Self {
        self.depends_on = Some(
            knowns
                .into_iter()
                .map(|(n, k)| (n.as_ref().to_owned(), k))
                .collect(),
        );
        self
    }

    /// The declared range (written to the XML; the model checks it at initialization).
    pub fn range(&mut self, min: Option<f64>, max: Option<f64>) -> &mut Self {
        self.variable.min = min;
        self.variable.max = max;
        self
    }
}

impl<M> Table<M> {
    /// The variables, in value-reference order.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// The value reference of the variable named `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }

    /// The current value of variable `index`.
    pub fn get(&self, model: &M, index: usize) -> Value {
        match &self.rows[index].access {
            Access::Stored(f) => (f.get)(model),
            Access::Derived(get) => get(model),
        }
    }

    /// Whether `value` can be stored in variable `index` (its kind and, for enumerations, its
    /// codes); nothing is stored. Derived variables cannot be set.
    pub fn check(&self, index: usize, value: &Value) -> Result<(), String> {
        let row = &self.rows[index];
        match &row.access {
            Access::Stored(f) => (f.check)(value),
            Access::Derived(_) => Err(format!(
                "{} is computed and cannot be set",
                row.variable.name
            )),
        }
    }

    /// Stores a value that [`check`](Self::check) accepted.
    pub fn put(&self, model: &mut M, index: usize, value: &Value) {
        if let Access::Stored(f) = &self.rows[index].access {
            (f.put)(model, value)
        }
    }

    /// Checks and stores one value (for tools that configure the model by name).
    pub fn set(&self, model: &mut M, index: usize, value: &Value) -> Result<(), String> {
        self.check(index, value)?;
        self.put(model, index, value);
        Ok(())
    }

    fn stored(&self) -> impl Iterator<Item = (&Variable, &Field<M>)> {
        self.rows.iter().filter_map(|r| match &r.access {
            Access::Stored(f) => Some((&r.variable, f)),
            Access::Derived(_) => None,
        })
    }

    /// Appends every stored variable's value, in value-reference order (the FMU state's
    /// variable part: one list for writing and reading).
    pub fn encode(&self, model: &M, out: &mut Vec<u8>) {
        for (_, f) in self.stored() {
            match (f.get)(model) {
                Value::Real(v) => out.extend_from_slice(&v.to_le_bytes()),
                Value::Integer(v) => out.extend_from_slice(&v.to_le_bytes()),
                Value::Boolean(v) => out.push(v as u8),
                Value::String(v) => {
                    out.extend_from_slice(&(v.len() as u32).to_le_bytes());
                    out.extend_from_slice(v.as_bytes());
                }
            }
        }
    }

    /// Reads what [`encode`](Self::encode) wrote into `model`, checking every value as a setter
    /// would; an error names the variable.
    pub fn decode(&self, model: &mut M, r: &mut crate::fmi::reader::Reader) -> Result<(), String> {
        for (variable, f) in self.stored() {
            let value = match f.kind {
                Kind::Real => Value::Real(r.f64()?),
                Kind::Integer => Value::Integer(r.i32()?),
                Kind::Boolean => match r.u8()? {
                    0 => Value::Boolean(false),
                    1 => Value::Boolean(true),
                    other => return Err(format!("{}: {other} is not a Boolean", variable.name)),
                },
                Kind::String => {
                    let n = r.u32()? as usize;
                    let bytes = r.take(n)?.to_vec();
                    Value::String(
                        String::from_utf8(bytes)
                            .map_err(|_| format!("{}: the text is not UTF-8", variable.name))?,
                    )
                }
            };
            (f.check)(&value).map_err(|e| format!("{}: {e}", variable.name))?;
            (f.put)(model, &value);
        }
        Ok(())
    }
}

/// A unit with its SI base-unit exponents and display units (FMI UnitDefinitions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    /// Exponents of kg, m, s, rad.
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub rad: i32,
    /// value in SI base units = factor · value in this unit (FMI BaseUnit factor).
    pub factor: f64,
    pub display_units: &'static [DisplayUnit],
}

/// A display unit: displayed value = factor · value (no offset: none of the units needs one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Every unit the FMUs use.
pub const UNITS: &[Unit] = &[
    Unit {
        name: "m",
        kg: 0,
        m: 1,
        s: 0,
        rad: 0,
        factor: 1.0,
        display_units: &[DisplayUnit {
            name: "mm",
            factor: 1000.0,
        }],
    },
    Unit {
        name: "m/s",
        kg: 0,
        m: 1,
        s: -1,
        rad: 0,
        factor: 1.0,
        display_units: &[DisplayUnit {
            name: "mm/s",
            factor: 1000.0,
        }],
    },
    Unit {
        name: "m/s2",
        kg: 0,
        m: 1,
        s: -2,
        rad: 0,
        factor: 1.0,
        display_units: &[DisplayUnit {
            name: "g",
            factor: 1.0 / crate::units::STANDARD_GRAVITY,
        }],
    },
    Unit {
        name: "rad",
        kg: 0,
        m: 0,
        s: 0,
        rad: 1,
        factor: 1.0,
        display_units: &[DisplayUnit {
            name: "deg",
            factor: DEG,
        }],
    },
    Unit {
        name: "rad/s",
        kg: 0,
        m: 0,
        s: -1,
        rad: 1,
        factor: 1.0,
        display_units: &[DisplayUnit {
            name: "deg/s",
            factor: DEG,
        }],
    },
    Unit {
        name: "rad/s2",
        kg: 0,
        m: 0,
        s: -2,
        rad: 1,
        factor: 1.0,
        display_units: &[DisplayUnit {
            name: "deg/s2",
            factor: DEG,
        }],
    },
    Unit {
        name: "s",
        kg: 0,
        m: 0,
        s: 1,
        rad: 0,
        factor: 1.0,
        display_units: &[DisplayUnit {
            name: "ms",
            factor: 1000.0,
        }],
    },
    Unit {
        name: "N",
        kg: 1,
        m: 1,
        s: -2,
        rad: 0,
        factor: 1.0,
        display_units: &[DisplayUnit {
            name: "kN",
            factor: 1e-3,
        }],
    },
    Unit {
        name: "N/m",
        kg: 1,
        m: 0,
        s: -2,
        rad: 0,
        factor: 1.0,
        display_units: &[],
    },
    Unit {
        name: "N.s/m",
        kg: 1,
        m: 0,
        s: -1,
        rad: 0,
        factor: 1.0,
        display_units: &[],
    },
    Unit {
        name: "kg",
        kg: 1,
        m: 0,
        s: 0,
        rad: 0,
        factor: 1.0,
        display_units: &[],
    },
    Unit {
        name: "kg.m2",
        kg: 1,
        m: 2,
        s: 0,
        rad: 0,
        factor: 1.0,
        display_units: &[],
    },
    Unit {
        name: "Hz",
        kg: 0,
        m: 0,
        s: -1,
        rad: 0,
        factor: 1.0,
        display_units: &[],
    },
    Unit {
        name: "g",
        kg: 0,
        m: 1,
        s: -2,
        rad: 0,
        factor: crate::units::STANDARD_GRAVITY,
        display_units: &[],
    },
    Unit {
        name: "1",
        kg: 0,
        m: 0,
        s: 0,
        rad: 0,
        factor: 1.0,
        display_units: &[DisplayUnit {
            name: "%",
            factor: 100.0,
        }],
    },
];

/// Looks a unit up by name.
pub fn unit(name: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|u| u.name == name)
}

/// What the modelDescription needs to know about a model besides its variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelInfo {
    pub model_name: &'static str,
    /// Also the name of the shared library in `binaries/`.
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub default_start_time: f64,
    pub default_stop_time: f64,
    pub default_step: f64,
    pub default_tolerance: f64,
}

/// Log categories both APIs declare, in this order.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Lifecycle and notable events (initialization, validity warnings)",
    ),
    ("logStatusWarning", "Calls that return a warning"),
    (
        "logStatusDiscard",
        "Calls that return discard (e.g. a diverging step)",
    ),
    (
        "logStatusError",
        "Calls that return an error (misuse, invalid values or parameters)",
    ),
    ("logStatusFatal", "Fatal errors"),
    ("logAll", "Everything"),
];

/// A 64-bit FNV-1a hash, stable across platforms and Rust versions (used for the
/// instantiation token, derived from the variable table and the crate version).
pub fn fnv1a(bytes: &[u8], mut hash: u64) -> u64 {
    for b in bytes {
        hash ^= *b as u64;
        hash = hash.wrapping_mul(0x100000001b3);
    }
    hash
}

/// The instantiation token (FMI 3) / GUID (FMI 2): a hash of everything in the interface
/// (names, value references, types, causality, variability, units, start values) and the
/// model's version, written as a GUID.
pub fn instantiation_token(info: &ModelInfo, variables: &[Variable]) -> String {
    let mut h = fnv1a(info.model_identifier.as_bytes(), 0xcbf29ce484222325);
    h = fnv1a(info.version.as_bytes(), h);
    for v in variables {
        let row = format!(
            "{}|{}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
            v.name,
            v.value_reference,
            v.causality,
            v.variability,
            v.initial,
            v.start,
            v.unit,
            v.display_unit,
            v.min,
            v.max,
            v.derivative,
            v.dependencies
        );
        h = fnv1a(row.as_bytes(), h);
    }
    let h2 = fnv1a(&h.to_le_bytes(), 0x84222325cbf29ce4);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        (h >> 32) as u32,
        (h >> 16) as u16,
        h as u16,
        (h2 >> 48) as u16,
        h2 & 0xffff_ffff_ffff
    )
}
