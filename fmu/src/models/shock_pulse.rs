//! `ShockPulse`: a source FMU that produces the base acceleration of a shock test, to drive the
//! bumper in a co-simulation system (an SSP, a libcosim configuration). Either the paper's
//! double half-sine (eq. 21–22, Table 3) along a direction, or a measured record replayed from
//! a CSV file shipped in the FMU's `resources/` or named by the `table.file` parameter.
//!
//! The output at a communication point t is the excitation's value at t, so a master that
//! copies it to the bumper's input before each step reproduces the bumper driven directly by
//! the same samples, held over each step.

use crate::excitation::{Excitation, HalfSinePulse, Interpolation, SampledRecord};
use crate::instance::{FmuModel, ModelFailure, Reader, StepOutcome};
use crate::variables::{self, spec, Causality, ModelInfo, Spec, Value, Variable};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// Model metadata of the ShockPulse FMU.
pub const INFO: ModelInfo = ModelInfo {
    model_name: "ShockPulse",
    model_identifier: "ShockPulse",
    description: "Base-acceleration source for shock tests of the StewartBumper: the double \
                  half-sine of Tu et al. 2025 (eq. 21-22, Table 3) along a direction, or a \
                  recorded shock replayed from a CSV table",
    version: env!("CARGO_PKG_VERSION"),
    default_start_time: 0.0,
    default_stop_time: 0.3,
    default_step: 1e-5,
    default_tolerance: 1e-6,
};

/// The record shipped in `resources/` and used when `table.file` is not changed.
pub const DEFAULT_TABLE: &str = "record.csv";

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    Time,
    Output(usize),
    Source,
    P1,
    P2,
    T0,
    T1,
    T2,
    Kappa,
    Direction(usize),
    TableFile,
    TableScale,
}

fn specs() -> Vec<Spec<Slot>> {
    use Causality::*;
    vec![
        spec("time", "Simulation time", Independent, Slot::Time).unit("s", None),
        spec("a.x", "Base linear acceleration along x (connect to StewartBumper base.a.x)", Output, Slot::Output(0)).unit("m/s2", Some("g")),
        spec("a.y", "Base linear acceleration along y (connect to StewartBumper base.a.y)", Output, Slot::Output(1)).unit("m/s2", Some("g")),
        spec("a.z", "Base linear acceleration along z (connect to StewartBumper base.a.z)", Output, Slot::Output(2)).unit("m/s2", Some("g")),
        spec("source", "1 = double half-sine pulse (eq. 21-22) from p1, p2, t0, t1, t2, kappa, direction; 2 = table: the record in table.file, linearly interpolated, zero outside it", Parameter, Slot::Source).range(Some(1.0), Some(2.0)),
        spec("p1", "Peak of the first triangle of the measured curve (Table 3: 2015 g vertical, 1573 g horizontal)", Parameter, Slot::P1).unit("g", None),
        spec("p2", "Peak of the second triangle (Table 3: -1119 g vertical, -344 g horizontal)", Parameter, Slot::P2).unit("g", None),
        spec("t0", "Start of the first half-sine (Table 3: 1 ms)", Parameter, Slot::T0).unit("s", Some("ms")),
        spec("t1", "End of the first, start of the second half-sine (Table 3: 5 ms)", Parameter, Slot::T1).unit("s", Some("ms")),
        spec("t2", "End of the second half-sine (Table 3: 13 ms vertical, 16 ms horizontal)", Parameter, Slot::T2).unit("s", Some("ms")),
        spec("kappa", "Half-sine amplitude over triangle peak: pi/4 = same velocity change (the paper's equivalence, default), 1 = same peak", Parameter, Slot::Kappa).unit("1", None).range(Some(0.0), None),
        spec("direction.x", "Direction of the pulse, x component (normalised at initialization)", Parameter, Slot::Direction(0)).unit("1", None),
        spec("direction.y", "Direction of the pulse, y component", Parameter, Slot::Direction(1)).unit("1", None),
        spec("direction.z", "Direction of the pulse, z component", Parameter, Slot::Direction(2)).unit("1", None),
        spec("table.file", "source = 2: CSV file (time [s], a_x, a_y, a_z) relative to the FMU's resources/ folder, or an absolute path; the FMU ships resources/record.csv (a synthetic vertical shock in the shape of the paper's Figure 6)", Parameter, Slot::TableFile),
        spec("table.scale", "source = 2: factor from the table's unit to m/s2 (1 for m/s2, 9.80665 for g)", Parameter, Slot::TableScale).unit("1", None),
    ]
}

fn build_table() -> Vec<(Variable, Slot)> {
    let defaults = ShockPulseFmu::new();
    variables::build_table(specs(), |slot| defaults.read(slot))
}

fn table() -> &'static [(Variable, Slot)] {
    static TABLE: OnceLock<Vec<(Variable, Slot)>> = OnceLock::new();
    TABLE.get_or_init(build_table)
}

/// The variables of the ShockPulse FMU, in value-reference order.
pub fn variables() -> &'static [Variable] {
    static VARIABLES: OnceLock<Vec<Variable>> = OnceLock::new();
    VARIABLES.get_or_init(|| table().iter().map(|(v, _)| v.clone()).collect())
}

/// The co-simulation model of the shock source.
#[derive(Clone)]
pub struct ShockPulseFmu {
    source: i32,
    pulse: HalfSinePulse,
    table_file: String,
    table_scale: f64,
    resources: Option<PathBuf>,
    time: f64,
    /// Built at initialization (shared by FMU states: it never changes after that).
    excitation: Option<Arc<dyn Excitation>>,
    /// The file the table was read from, so that a deserialized state can read it again.
    table_path: Option<PathBuf>,
}

impl ShockPulseFmu {
    fn read(&self, slot: Slot) -> Value {
        let p = &self.pulse;
        let real = Value::Real;
        match slot {
            Slot::Time => real(self.time),
            Slot::Output(i) => real(
                self.excitation
                    .as_ref()
                    .map_or(0.0, |e| e.acceleration(self.time)[i]),
            ),
            Slot::Source => Value::Integer(self.source),
            Slot::P1 => real(p.p1),
            Slot::P2 => real(p.p2),
            Slot::T0 => real(p.t0),
            Slot::T1 => real(p.t1),
            Slot::T2 => real(p.t2),
            Slot::Kappa => real(p.kappa),
            Slot::Direction(i) => real(p.direction[i]),
            Slot::TableFile => Value::String(self.table_file.clone()),
            Slot::TableScale => real(self.table_scale),
        }
    }

    fn write(&mut self, slot: Slot, value: Value) -> Result<(), String> {
        let p = &mut self.pulse;
        match (slot, value) {
            (Slot::Source, Value::Integer(v)) if v == 1 || v == 2 => self.source = v,
            (Slot::Source, Value::Integer(v)) => {
                return Err(format!("source must be 1 (pulse) or 2 (table), got {v}"))
            }
            (Slot::P1, Value::Real(v)) => p.p1 = v,
            (Slot::P2, Value::Real(v)) => p.p2 = v,
            (Slot::T0, Value::Real(v)) => p.t0 = v,
            (Slot::T1, Value::Real(v)) => p.t1 = v,
            (Slot::T2, Value::Real(v)) => p.t2 = v,
            (Slot::Kappa, Value::Real(v)) => p.kappa = v,
            (Slot::Direction(i), Value::Real(v)) => p.direction[i] = v,
            (Slot::TableFile, Value::String(v)) => self.table_file = v,
            (Slot::TableScale, Value::Real(v)) => self.table_scale = v,
            (slot, value) => return Err(format!("{slot:?} cannot be set to {value:?}")),
        }
        Ok(())
    }

    /// Where `table.file` points: absolute as given, otherwise inside `resources/`.
    fn table_location(&self) -> Result<PathBuf, String> {
        let file = Path::new(&self.table_file);
        if file.is_absolute() {
            return Ok(file.to_path_buf());
        }
        match &self.resources {
            Some(dir) => Ok(dir.join(file)),
            None => Err(format!(
                "parameter table.file = {:?} is relative, but the host gave no readable resources \
                 directory; give an absolute path",
                self.table_file
            )),
        }
    }

    fn build(&mut self, table_path: Option<PathBuf>) -> Result<(), String> {
        match self.source {
            1 => {
                let pulse = self.pulse.validated().map_err(|e| format!("pulse: {e}"))?;
                self.excitation = Some(Arc::new(pulse));
                self.table_path = None;
            }
            _ => {
                if !(self.table_scale.is_finite() && self.table_scale != 0.0) {
                    return Err(format!(
                        "parameter table.scale = {} must be finite and non-zero",
                        self.table_scale
                    ));
                }
                let path = match table_path {
                    Some(path) => path,
                    None => self.table_location()?,
                };
                let text = std::fs::read_to_string(&path).map_err(|e| {
                    format!("parameter table.file: cannot read {}: {e}", path.display())
                })?;
                let record =
                    SampledRecord::from_csv(&text, self.table_scale, Interpolation::Linear)
                        .map_err(|e| format!("parameter table.file ({}): {e}", path.display()))?;
                self.excitation = Some(Arc::new(record));
                self.table_path = Some(path);
            }
        }
        Ok(())
    }
}

impl FmuModel for ShockPulseFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn variables() -> &'static [Variable] {
        variables()
    }

    fn new() -> Self {
        let mut pulse = HalfSinePulse::table3(
            crate::excitation::Axis::Z,
            crate::excitation::KAPPA_EQUAL_VELOCITY,
        );
        pulse.direction = Vector3::z();
        ShockPulseFmu {
            source: 1,
            pulse,
            table_file: DEFAULT_TABLE.to_string(),
            table_scale: 1.0,
            resources: None,
            time: 0.0,
            excitation: None,
            table_path: None,
        }
    }

    fn get(&self, index: usize) -> Value {
        self.read(table()[index].1)
    }

    fn set(&mut self, index: usize, value: Value) -> Result<(), String> {
        self.write(table()[index].1, value)
    }

    fn set_input_derivative(
        &mut self,
        index: usize,
        _order: i32,
        _value: f64,
    ) -> Result<(), String> {
        Err(format!(
            "{} is not an input: ShockPulse has no inputs",
            table()[index].0.name
        ))
    }

    fn initialize(&mut self, start_time: f64) -> Result<(), ModelFailure> {
        self.build(None).map_err(ModelFailure::Invalid)?;
        self.time = start_time;
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<StepOutcome, ModelFailure> {
        self.time = time + step;
        Ok(StepOutcome::default())
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn encode_state(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.source.to_le_bytes());
        let p = &self.pulse;
        for v in [
            p.p1,
            p.p2,
            p.t0,
            p.t1,
            p.t2,
            p.kappa,
            p.direction.x,
            p.direction.y,
            p.direction.z,
            self.table_scale,
            self.time,
        ] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.push(self.excitation.is_some() as u8);
        let path = self
            .table_path
            .as_ref()
            .map(|p| p.to_string_lossy().into_owned())
            .unwrap_or_default();
        for text in [self.table_file.as_str(), path.as_str()] {
            out.extend_from_slice(&(text.len() as u32).to_le_bytes());
            out.extend_from_slice(text.as_bytes());
        }
    }

    fn decode_state(bytes: &[u8]) -> Result<Self, String> {
        let mut r = Reader::new(bytes);
        let mut m = ShockPulseFmu::new();
        m.source = r.i32()?;
        let mut f = [0.0; 11];
        for v in f.iter_mut() {
            *v = r.f64()?;
        }
        let [p1, p2, t0, t1, t2, kappa, dx, dy, dz, scale, time] = f;
        m.pulse = HalfSinePulse {
            p1,
            p2,
            t0,
            t1,
            t2,
            kappa,
            direction: Vector3::new(dx, dy, dz),
        };
        m.table_scale = scale;
        let initialized = r.u8()? != 0;
        let mut texts = Vec::new();
        for _ in 0..2 {
            let n = r.u32()? as usize;
            texts.push(
                String::from_utf8(r.take(n)?.to_vec())
                    .map_err(|_| "a text in the state is not UTF-8".to_string())?,
            );
        }
        m.table_file = texts[0].clone();
        if initialized {
            let path = (!texts[1].is_empty()).then(|| PathBuf::from(&texts[1]));
            m.build(path)?;
        }
        m.time = time;
        Ok(m)
    }

    fn set_resources(&mut self, dir: Option<&Path>) {
        self.resources = dir.map(Path::to_path_buf);
    }
}
