//! The rows of the struts' force laws and per-strut scales (docs/model.md §15).

use super::*;

impl BumperFmu {
    /// The struts' force law and the per-strut scales (docs/model.md §15), after every other
    /// row.
    pub(super) fn strut_law_rows(t: &mut TableBuilder<BumperFmu>) {
        use Causality::*;
        t.stored(
            "strut.law",
            Parameter,
            "Force law of the struts: 1 = linear (the paper, f = k dl + c l'), 2 = powerDamper \
             (f = k dl + c |l'|^alpha sgn(l'), smoothed below 1 mm/s), 3 = boucWen (f = a k dl + \
             (1 - a) k z + c l', z' = [A - |z|^n (gamma + beta sgn(l' z))] l', z the states \
             strut[i].z); the linear model's matrices and modes stay the linear law's; the exact \
             method serves law 1 only",
            field!(parameters.strut.law),
        );
        t.stored(
            "strut.alpha",
            Parameter,
            "Exponent of the power damper (strut.law = 2), 0.1 to 2 (1 = linear)",
            field!(parameters.strut.alpha),
        )
        .unit("1", None)
        .range(Some(0.1), Some(2.0));
        t.stored(
            "strut.bw.a",
            Parameter,
            "Bouc-Wen (strut.law = 3): share a of the elastic stiffness a k, 0 to 1",
            field!(parameters.strut.bouc_wen.a),
        )
        .unit("1", None)
        .range(Some(0.0), Some(1.0));
        t.stored(
            "strut.bw.n",
            Parameter,
            "Bouc-Wen: exponent n > 0, the sharpness of yield",
            field!(parameters.strut.bouc_wen.n),
        )
        .unit("1", None)
        .range(Some(0.0), None);
        t.stored(
            "strut.bw.gamma",
            Parameter,
            "Bouc-Wen: gamma, in 1/m^n (declared 1: the unit depends on strut.bw.n); beta + gamma > 0 (or both 0: the linear spring)",
            field!(parameters.strut.bouc_wen.gamma),
        )
        // Its unit is 1/m^n, which depends on strut.bw.n: declared as a number.
        .unit("1", None);
        t.stored(
            "strut.bw.beta",
            Parameter,
            "Bouc-Wen: beta, in 1/m^n (declared 1); the yield elongation is (A / (beta + gamma))^(1/n)",
            field!(parameters.strut.bouc_wen.beta),
        )
        // Its unit is 1/m^n, which depends on strut.bw.n: declared as a number.
        .unit("1", None);
        t.stored(
            "strut.bw.A",
            Parameter,
            "Bouc-Wen: A > 0, the initial slope dz/dl",
            field!(parameters.strut.bouc_wen.amplitude),
        )
        .unit("1", None)
        .range(Some(0.0), None);
        for i in 0..6 {
            t.stored(
                format!("strut[{}].kScale", i + 1),
                Parameter,
                &format!(
                    "Factor on strut {}'s stiffness, k_{0} = strut.k * kScale (>= 0; 0 = a \
                     broken strut: its freed mode reported as 0 Hz, a warning logged)",
                    i + 1
                ),
                field!(parameters.strut.k_scale[i]),
            )
            .unit("1", None)
            .range(Some(0.0), None);
        }
        for i in 0..6 {
            t.stored(
                format!("strut[{}].cScale", i + 1),
                Parameter,
                &format!(
                    "Factor on strut {}'s damping, c_{0} = strut.c * cScale (>= 0)",
                    i + 1
                ),
                field!(parameters.strut.c_scale[i]),
            )
            .unit("1", None)
            .range(Some(0.0), None);
        }
        // The Bouc–Wen states, continuous states of model exchange (the last six), and their
        // derivatives.
        for i in 0..6 {
            t.stored(
                STATE_NAMES[15 + i],
                Local,
                &format!(
                    "Hysteretic displacement z of strut {} (strut.law = 3; zero and constant \
                     for the other laws), a continuous state",
                    i + 1
                ),
                field!(hysteresis[i]),
            )
            .unit("m", Some("mm"));
        }
        for i in 0..6 {
            let state = STATE_NAMES[15 + i];
            let mut knowns = load_states(DependencyKind::Dependent);
            knowns.push((state, DependencyKind::Dependent));
            t.derived(
                derivative_name(state),
                Local,
                &format!(
                    "Rate of the continuous state {state}: [A - |z|^n (gamma + beta sgn(l' z))] \
                     l' of strut {} (zero for strut.law 1 and 2)",
                    i + 1
                ),
                move |m: &Self| m.exchange_rate()[15 + i],
            )
            .unit("m/s", None)
            .derivative_of(state)
            .depends_on(knowns);
        }
    }
}
