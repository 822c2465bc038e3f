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
}

impl Variable {
    pub fn kind(&self) -> Kind {
        self.start.kind()
    }
}

/// One row of a model's variable table as the model writes it: what the variable is and where
/// its value lives (`slot`). The value reference (the row's position), the start value (read
/// from the model's defaults) and the FMI attributes that follow from the causality are added by
/// [`build_table`], so that every model applies the same rules.
pub struct Spec<S> {
    pub name: String,
    pub description: String,
    pub causality: Causality,
    pub unit: Option<&'static str>,
    pub display_unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub slot: S,
}

/// A row without unit or range.
pub fn spec<S>(
    name: impl Into<String>,
    description: impl Into<String>,
    causality: Causality,
    slot: S,
) -> Spec<S> {
    Spec {
        name: name.into(),
        description: description.into(),
        causality,
        unit: None,
        display_unit: None,
        min: None,
        max: None,
        slot,
    }
}

impl<S> Spec<S> {
    pub fn unit(mut self, unit: &'static str, display: Option<&'static str>) -> Self {
        self.unit = Some(unit);
        self.display_unit = display;
        self
    }

    pub fn range(mut self, min: Option<f64>, max: Option<f64>) -> Self {
        self.min = min;
        self.max = max;
        self
    }
}

/// The variable table of a model: value reference = position, start value = `start_of(slot)`,
/// and variability / initial / whether the start is written from the causality (FMI 2 §2.2.7,
/// FMI 3 §2.4.7): parameters fixed and exact, calculated parameters fixed and calculated,
/// inputs with a start, outputs calculated; non-real outputs are discrete.
pub fn build_table<S: Copy>(
    specs: Vec<Spec<S>>,
    start_of: impl Fn(S) -> Value,
) -> Vec<(Variable, S)> {
    specs
        .into_iter()
        .enumerate()
        .map(|(position, r)| {
            let (variability, initial, has_start) = match r.causality {
                Causality::Independent => (Variability::Continuous, None, false),
                Causality::Parameter => (Variability::Fixed, Some(Initial::Exact), true),
                Causality::CalculatedParameter => {
                    (Variability::Fixed, Some(Initial::Calculated), false)
                }
                Causality::Input => (Variability::Continuous, None, true),
                Causality::Output => (Variability::Continuous, Some(Initial::Calculated), false),
            };
            let start = start_of(r.slot);
            let variability = match start {
                Value::Real(_) => variability,
                _ if variability == Variability::Continuous => Variability::Discrete,
                _ => variability,
            };
            let variable = Variable {
                name: r.name,
                value_reference: position as u32,
                description: r.description,
                causality: r.causality,
                variability,
                initial,
                start,
                has_start,
                unit: r.unit,
                display_unit: r.display_unit,
                min: r.min,
                max: r.max,
            };
            (variable, r.slot)
        })
        .collect()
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

/// A display unit: displayed value = factor · value + offset.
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
            factor: 1.0 / crate::params::STANDARD_GRAVITY,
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
        factor: crate::params::STANDARD_GRAVITY,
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
            "{}|{}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
            v.name,
            v.value_reference,
            v.causality,
            v.variability,
            v.initial,
            v.start,
            v.unit,
            v.display_unit,
            v.min,
            v.max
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
