//! The paper's three-stage solution (4.2; SPEC §6) and the peaks it is judged by (eq. 33).

use crate::excitation::Excitation;
use crate::model::{BumperModel, State};
use crate::solver::{Input, Solver, SolverError, SolverSettings, SolverStats};
use nalgebra::Vector6;

/// What happens after the impact ends (stage III, t ≥ t₂).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StageThree {
    /// Eq. 32, 37: free vibration M q̈ + C q̇ + K q = 0 from q = q_u + u, q̇ = q̇_u + u̇, i.e. the
    /// base is taken to stop at its initial position when the impact ends (the paper's
    /// assumption).
    Paper,
    /// The relative equation goes on with ü = 0: the base coasts at the velocity the impact left
    /// (physically consistent).
    Continuous,
}

impl StageThree {
    pub const ALL: [StageThree; 2] = [StageThree::Paper, StageThree::Continuous];

    pub fn name(self) -> &'static str {
        match self {
            StageThree::Paper => "paper",
            StageThree::Continuous => "continuous",
        }
    }
}

/// Settings of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSettings {
    /// End time [s].
    pub duration: f64,
    pub stage_three: StageThree,
    pub solver: SolverSettings,
    /// Spacing of the recorded samples [s]; peaks use every internal step regardless.
    pub record_interval: f64,
}

impl Default for RunSettings {
    fn default() -> Self {
        RunSettings {
            duration: 0.3,
            stage_three: StageThree::Paper,
            solver: SolverSettings::default(),
            record_interval: 1e-4,
        }
    }
}

/// One recorded instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// Base acceleration applied at O (linear; angular).
    pub base_acceleration: Vector6<f64>,
    /// Absolute acceleration of the load at C (linear; angular).
    pub load_acceleration: Vector6<f64>,
    /// Pose of the load relative to the base (x, y, z, α, β, γ).
    pub pose: Vector6<f64>,
    /// Rate of the relative pose.
    pub velocity: Vector6<f64>,
    pub strut_elongation: Vector6<f64>,
    pub strut_force: Vector6<f64>,
}

/// Peaks over the whole run (all stages), each the largest absolute value.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Peaks {
    /// |q̈| per component at C.
    pub load_acceleration: Vector6<f64>,
    /// |base acceleration| per component at O, as applied (at every solver evaluation point
    /// that ends a step).
    pub base_acceleration: Vector6<f64>,
    /// Largest |Δl| of any strut [m].
    pub stroke: f64,
    /// Largest |f| of any strut [N].
    pub strut_force: f64,
}

impl Peaks {
    /// Takes an applied base acceleration into the running peaks.
    pub fn update_base(&mut self, base: &Vector6<f64>) {
        for i in 0..6 {
            self.base_acceleration[i] = self.base_acceleration[i].max(base[i].abs());
        }
    }

    /// The shock acceleration ratio (eq. 33) on component `i`: the peak |load acceleration|
    /// over the peak |base acceleration| as applied; 0 while the base has been at rest. (The
    /// paper's SAR over the Table 3 triangle peak is this ratio's numerator over `p1`.)
    pub fn sar(&self, i: usize) -> f64 {
        let base = self.base_acceleration[i];
        if base > 0.0 {
            self.load_acceleration[i] / base
        } else {
            0.0
        }
    }

    /// Takes the applied base acceleration and a sample into the running peaks.
    pub fn update(&mut self, base: &Vector6<f64>, sample: &Sample) {
        self.update_base(base);
        for i in 0..6 {
            self.load_acceleration[i] =
                self.load_acceleration[i].max(sample.load_acceleration[i].abs());
        }
        self.stroke = self.stroke.max(sample.strut_elongation.amax());
        self.strut_force = self.strut_force.max(sample.strut_force.amax());
    }
}

/// The result of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    pub samples: Vec<Sample>,
    pub peaks: Peaks,
    pub stats: SolverStats,
}

/// The excitation carried to C as the solver's input.
struct AtCom<'a> {
    model: &'a BumperModel,
    excitation: &'a dyn Excitation,
}

impl Input for AtCom<'_> {
    fn at(&self, t: f64) -> Vector6<f64> {
        self.model.carry_to_com(&self.excitation.acceleration(t))
    }

    fn before(&self, t: f64) -> Vector6<f64> {
        self.model
            .carry_to_com(&self.excitation.acceleration_before(t))
    }

    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.excitation.next_breakpoint(t)
    }
}

impl BumperModel {
    /// The sample of state x at time t under base acceleration `base` (at O).
    pub fn sample(&self, t: f64, x: &State, base: Vector6<f64>) -> Sample {
        Sample {
            t,
            base_acceleration: base,
            load_acceleration: self.load_acceleration(x),
            pose: x.fixed_rows::<6>(0).into(),
            velocity: x.fixed_rows::<6>(6).into(),
            strut_elongation: self.strut_elongation(x),
            strut_force: self.strut_force(x),
        }
    }
}

/// Runs the three stages from rest: stages I and II (t < t₂, the impact) with the relative
/// equation (eq. 31), stage III as `settings.stage_three` says (only if the run lasts until
/// t₂). Refuses solver settings beyond the stability limit of the method for the model.
pub fn simulate(
    model: &BumperModel,
    excitation: &dyn Excitation,
    settings: &RunSettings,
) -> Result<RunResult, SolverError> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(settings.duration) || !positive(settings.record_interval) {
        return Err(SolverError::Settings {
            reason: format!(
                "duration ({}) and record interval ({}) must be positive and finite",
                settings.duration, settings.record_interval
            ),
        });
    }
    let mut solver = Solver::for_model(settings.solver, model)?;
    let input = AtCom { model, excitation };
    let mut x = State::zeros();
    let mut peaks = Peaks::default();
    // Reserve for the expected samples, but not beyond a bound: a huge duration/interval ratio
    // must grow the vector as it goes, not abort on one giant allocation up front.
    let expected = (settings.duration / settings.record_interval).min(1e6) as usize + 2;
    let mut samples = Vec::with_capacity(expected);
    let mut next_record: u64 = 0;
    let mut observe = |t: f64, x: &State| {
        let base = excitation.acceleration(t);
        let sample = model.sample(t, x, base);
        peaks.update(&base, &sample);
        // Sample k is due at k · interval (a product, not a running sum, so that rounding
        // cannot drift past a step and drop a row).
        let interval = settings.record_interval;
        if t >= next_record as f64 * interval * (1.0 - 1e-9) {
            samples.push(sample);
            next_record = (t / interval * (1.0 + 1e-9)).floor() as u64 + 1;
        }
    };
    observe(0.0, &x);
    let impact_end = excitation.end_time().min(settings.duration);
    solver.advance(model, &mut x, 0.0, impact_end, &input, &mut observe)?;
    // A run that ends before the impact does (duration < t₂) has no stage III: the paper's
    // jump to the absolute state belongs to the end of the impact, not to the end of the run.
    let stage_three_reached = excitation.end_time() <= settings.duration;
    if settings.stage_three == StageThree::Paper && stage_three_reached {
        // Eq. 37: stage III starts from the absolute state q = q_u + u, q̇ = q̇_u + u̇.
        let (v, d) = excitation.motion(impact_end);
        let (v, d) = (model.carry_to_com(&v), model.carry_to_com(&d));
        for i in 0..6 {
            x[i] += d[i];
            x[6 + i] += v[i];
        }
        observe(impact_end, &x);
    }
    solver.advance(
        model,
        &mut x,
        impact_end,
        settings.duration,
        &input,
        &mut observe,
    )?;
    Ok(RunResult {
        samples,
        peaks,
        stats: solver.stats,
    })
}
