//! The bumper FMU's large-motion part (issue 11, item 4): its variables (`kinematics`, the end
//! stops `stop.*`, `gravity`, and the outputs `strut[i].inStop`, `stop.contacts`,
//! `peak.stopForce`) and the co-simulation step of the plants other than the paper's linear
//! model without stops, which keeps its own fast path in [`BumperFmu::do_step`].

use super::BumperFmu;
use crate::enumeration;
use crate::field;
use crate::instance::{ModelFailure, StepOutcome};
use crate::large_motion::{stops, Kinematics, Outputs, Plant, PlantState};
use crate::solver::Input;
use crate::variables::{Causality, DependencyKind, Field, TableBuilder};
use nalgebra::{Vector3, Vector6};

enumeration!(Kinematics, "kinematics", {
    1 => Kinematics::Linear = "linear",
    2 => Kinematics::Nonlinear = "nonlinear",
});

/// A strut lengthened by more than this many times its nominal length means the state has run
/// away (the hexapod has come apart): the step is discarded rather than reported.
pub const RUNAWAY_ELONGATION: f64 = 10.0;

impl BumperFmu {
    /// The large-motion rows, after every other row (their value references follow).
    pub(super) fn large_motion_rows(t: &mut TableBuilder<BumperFmu>) {
        use Causality::*;
        t.stored(
            "kinematics",
            Parameter,
            "Strut kinematics: 1 = linear (the paper: constant Jacobian at the static pose, eq. \
             8-10), 2 = nonlinear (rigid load on six two-force struts, l_i = |A_i - B_i| in the \
             current pose, finite rotations; needs massModel = 2 and solver.method 1 or 2)",
            field!(large.kinematics),
        );
        t.stored(
            "stop.enable",
            Parameter,
            "End stops on every strut: a strut shortened by more than stop.compression or \
             lengthened by more than stop.extension from its nominal length meets a stop",
            field!(large.stops.enable),
        );
        t.stored(
            "stop.compression",
            Parameter,
            "Free shortening of a strut before its compression stop, s_c",
            field!(large.stops.compression),
        )
        .unit("m", Some("mm"))
        .range(Some(0.0), None);
        t.stored(
            "stop.extension",
            Parameter,
            "Free lengthening of a strut before its extension stop, s_e",
            field!(large.stops.extension),
        )
        .unit("m", Some("mm"))
        .range(Some(0.0), None);
        t.stored(
            "stop.k",
            Parameter,
            "Contact stiffness of a stop, k_s: f_stop = k_s (dl + s_c) + c_s l' in compression, \
             k_s (dl - s_e) + c_s l' in extension, a stop only pushing",
            field!(large.stops.k),
        )
        .unit("N/m", None)
        .range(Some(0.0), None);
        t.stored(
            "stop.c",
            Parameter,
            "Contact damping of a stop, c_s",
            field!(large.stops.c),
        )
        .unit("N.s/m", None)
        .range(Some(0.0), None);
        t.stored(
            "gravity",
            Parameter,
            "Gravity along -z of the base: the struts are preloaded so that the nominal pose is \
             the static equilibrium and the run starts at rest there (load.a.* stays the \
             kinematic acceleration, zero at rest); changes nothing with kinematics = 1",
            field!(large.gravity),
        )
        .unit("m/s2", None)
        .range(Some(0.0), None);
        for i in 0..6 {
            t.derived(
                format!("strut[{}].inStop", i + 1),
                Output,
                &format!(
                    "Strut {} is past one of its stops (dl < -stop.compression or dl > \
                     stop.extension); false without end stops",
                    i + 1
                ),
                move |m: &Self| {
                    m.outputs
                        .as_ref()
                        .is_some_and(|o| stops::in_stop(o.in_stop)[i])
                },
            )
            .depends_on(Vec::<(&str, DependencyKind)>::new());
        }
        t.stored(
            "stop.contacts",
            Output,
            "Entries into an end stop so far, counted per strut and per entry (two struts \
             touching at once count two)",
            Field::new(
                |m: &Self| i32::try_from(m.peaks.stop_contacts).unwrap_or(i32::MAX),
                |m: &mut Self, v: i32| m.peaks.stop_contacts = u64::try_from(v).unwrap_or(0),
            ),
        )
        .depends_on(Vec::<(&str, DependencyKind)>::new());
        t.stored(
            "peak.stopForce",
            Output,
            "Largest |stop force| of any one strut so far",
            field!(peaks.stop_force),
        )
        .unit("N", None)
        .depends_on(Vec::<(&str, DependencyKind)>::new());
    }

    /// Builds the plant for the large-motion settings at initialization (after the paper's
    /// parameters and the solver settings passed): `None` for the paper's linear model
    /// without stops, which steps on the fast path.
    pub(super) fn build_large_plant(&self) -> Result<Option<Plant>, ModelFailure> {
        let invalid = |e: crate::params::ModelError| ModelFailure::Invalid(e.to_string());
        self.large.validate(&self.parameters).map_err(invalid)?;
        self.large.check_method(self.method).map_err(invalid)?;
        match Plant::new(self.parameters, self.large).map_err(invalid)? {
            Plant::Linear(_) => Ok(None),
            plant => Ok(Some(plant)),
        }
    }

    /// The pose and velocity a large-motion state shows in `load.pose.*`, `load.v.*` and
    /// `load.omega.*` (the rotation vector with nonlinear kinematics).
    pub(super) fn mirror_state(&mut self, o: &Outputs) {
        for i in 0..6 {
            self.state[i] = o.pose[i];
            self.state[6 + i] = o.velocity[i];
        }
    }

    /// One co-simulation step of a large-motion plant: the same input, peaks and validity
    /// check as the fast path, through [`Plant::advance`]; a non-finite or runaway state
    /// discards the step and keeps the last good one.
    pub(super) fn do_step_large(
        &mut self,
        time: f64,
        step: f64,
    ) -> Result<StepOutcome, ModelFailure> {
        let (Some(plant), Some(solver), Some(model)) = (
            self.large_plant.as_ref(),
            self.solver.as_mut(),
            self.model.as_ref(),
        ) else {
            return Err(ModelFailure::Invalid("not initialized".into()));
        };
        let (value, slope) = (self.input, self.input_derivative);
        let input = CarriedInput {
            com: plant.parameters().load.com,
            start: time,
            value,
            slope,
        };
        let lengths = model.hexapod.lengths;
        let limit = self.stroke_limit;
        // validity.exceeded is the linear model's flag: nonlinear runs leave it false.
        let linear = plant.kinematics() == Kinematics::Linear;
        let mut x = self.large_state;
        let mut peaks = self.peaks;
        let mut exceeded = self.exceeded;
        let mut runaway = None;
        let mut last = None;
        peaks.update_base(&value);
        let mut observe = |t: f64, o: &Outputs| {
            if runaway.is_none() {
                runaway = runaway_cause(o, &lengths).map(|cause| format!("t = {t} s: {cause}"));
            }
            let base = value + slope * (t - time);
            let sample = crate::simulation::sample_of(t, o, base);
            peaks.update(&base, &sample);
            last = Some(sample);
            if linear && !exceeded {
                exceeded = (0..6).any(|i| o.strut_elongation[i].abs() > limit * lengths[i]);
            }
        };
        plant
            .advance(solver, &mut x, time, time + step, &input, &mut observe)
            .map_err(|e| ModelFailure::Discard(e.to_string()))?;
        if let Some(cause) = runaway {
            return Err(ModelFailure::Discard(format!(
                "{cause}; the step is not taken (the state before it is kept)"
            )));
        }
        let end = plant.outputs(&x).ok_or_else(|| {
            ModelFailure::Invalid("the large-motion state does not fit the plant".into())
        })?;
        let newly_exceeded = exceeded && !self.exceeded;
        self.outputs = last.or(self.outputs);
        self.large_state = x;
        self.mirror_state(&end);
        self.peaks = peaks;
        self.exceeded = exceeded;
        match &self.large_state {
            PlantState::Nonlinear(x) => self.base_omega = [x[13], x[14], x[15]],
            PlantState::Linear(_) => self.integrate_base_omega(step),
        }
        self.mode = end.mode;
        self.time = time + step;
        self.input_derivative = Vector6::zeros();
        Ok(StepOutcome {
            warning: newly_exceeded.then(|| self.exceedance_warning()),
        })
    }

    /// The large-motion state restored from an FMU state (its components, as
    /// [`PlantState::as_slice`] gave them), with the outputs it shows.
    pub(super) fn restore_large_state(&mut self, values: &[f64]) -> Result<(), String> {
        let Some(plant) = &self.large_plant else {
            return if values.is_empty() {
                Ok(())
            } else {
                Err(format!(
                    "the state holds {} large-motion components, but this instance runs the \
                     linear model without stops",
                    values.len()
                ))
            };
        };
        let x: PlantState = plant.state_from(values)?;
        let o = plant
            .outputs(&x)
            .ok_or("the large-motion state does not fit the plant")?;
        self.large_state = x;
        self.outputs = Some(crate::simulation::sample_of(self.time, &o, self.input));
        self.mirror_state(&o);
        Ok(())
    }
}

/// Why outputs `o` show a state that has run away, if they do: a non-finite value, or a strut
/// lengthened by more than [`RUNAWAY_ELONGATION`] times its nominal length.
fn runaway_cause(o: &Outputs, lengths: &[f64; 6]) -> Option<String> {
    let all = o
        .pose
        .iter()
        .chain(o.velocity.iter())
        .chain(o.load_acceleration.iter())
        .chain(o.strut_force.iter());
    if let Some(v) = all.into_iter().find(|v| !v.is_finite()) {
        return Some(format!(
            "the state is not finite ({v} in the pose, velocity, acceleration or strut forces): \
             the integration diverged (solver.step too large for the contact stiffness?)"
        ));
    }
    (0..6)
        .find(|&i| o.strut_elongation[i] > RUNAWAY_ELONGATION * lengths[i])
        .map(|i| {
            format!(
                "strut {} lengthened by {:.3} m, more than {RUNAWAY_ELONGATION} times its \
                 nominal length ({:.3} m): the state ran away",
                i + 1,
                o.strut_elongation[i],
                lengths[i]
            )
        })
}

/// The input over one communication step (as the fast path's `HeldInput`), carried from O to
/// the plant's C.
struct CarriedInput {
    com: Vector3<f64>,
    start: f64,
    value: Vector6<f64>,
    slope: Vector6<f64>,
}

impl Input for CarriedInput {
    fn at(&self, t: f64) -> Vector6<f64> {
        crate::simulation::carry(&self.com, &(self.value + self.slope * (t - self.start)))
    }

    fn next_breakpoint(&self, _t: f64) -> Option<f64> {
        None
    }
}
