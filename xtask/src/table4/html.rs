//! The validation part of the FMU documentation (`documentation/index.html`, written by
//! `cargo xtask fmu`): the paper's Table 4 beside every case, the modes and the checks.

use super::{PaperReference, Table4Json};
use model_description::{escape, real};
use std::fmt::Write as _;

/// HTML-escaped text.
fn esc(text: &str) -> String {
    escape(text).into_owned()
}

/// Appends the validation tables to `html`.
pub fn validation(html: &mut String, t: &Table4Json) {
    let _ = writeln!(html, "<p>{}</p>", esc(&t.description));
    let _ = writeln!(
        html,
        "<p>Core solver: {} with step {} s, {} s simulated per impact.</p>",
        esc(&t.settings.method),
        real(t.settings.step_s),
        real(t.settings.duration_s),
    );
    cases(html, t);
    modes(html, t);
    checks(html, t);
}

fn cases(html: &mut String, t: &Table4Json) {
    html.push_str("<h3>Table 4 of the paper beside this model</h3>\n");
    html.push_str(
        "<p>SAR(p₁) = peak |load acceleration| over the triangle peak p₁ of Table 3 (eq. 33), as Table 4 \
         divides; SAR(in) = the same over the peak of the half-sine actually applied (κ p₁). The rows in \
         bold are the defaults (κ = π/4, paper mass model, paper stage III). Δ: difference in \
         percentage points from the paper's theoretical and experimental SAR.</p>\n",
    );
    html.push_str(
        "<table>\n<thead><tr><th>impact</th><th>mass model</th><th>κ</th><th>stage III</th>\
         <th>ü<sub>max</sub> [g]</th><th>p̈<sub>max</sub> [g]</th><th>SAR(p₁) [%]</th><th>SAR(in) [%]</th>\
         <th>paper theory SAR [%]</th><th>paper experiment SAR [%]</th><th>Δ theory [pp]</th>\
         <th>Δ experiment [pp]</th><th>peak stroke [mm]</th><th>stroke / length [%]</th></tr></thead>\n<tbody>\n",
    );
    for case in &t.cases {
        let paper = t.paper_row(case.direction);
        let paper_sar = |sar: fn(&PaperReference) -> f64| {
            paper.map_or_else(|| "–".to_string(), |p| format!("{:.2}", sar(p)))
        };
        let _ = writeln!(
            html,
            "<tr{}><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.2}</td><td>{:.0}</td><td>{:.3}</td>\
             <td>{:.3}</td><td>{}</td><td>{}</td><td>{:.2}</td><td>{:.2}</td><td>{:.1}</td><td>{:.1}</td></tr>",
            if case.is_default { " class=\"default\"" } else { "" },
            esc(case.direction.name()),
            esc(case.mass_model.name()),
            esc(&case.kappa_label),
            esc(case.stage_three.name()),
            case.peak_load_acceleration_g,
            case.triangle_peak_g,
            case.sar_triangle_percent,
            case.sar_applied_percent,
            paper_sar(|p| p.theory_sar_percent),
            paper_sar(|p| p.experiment_sar_percent),
            case.diff_theory_pp,
            case.diff_experiment_pp,
            case.peak_stroke_mm,
            case.peak_stroke_percent_of_length,
        );
    }
    html.push_str("</tbody>\n</table>\n");
    html.push_str(
        "<p>The peak strokes are those of the Table 3 accelerations read literally in g; at such \
         strokes the constant-Jacobian (small-motion) assumption does not hold, which the FMU \
         reports through <code>validity.exceeded</code> and a logStatusWarning (docs/model.md §7 item 7). \
         Being linear, the model gives the same SAR for any scale of the impact.</p>\n",
    );
}

fn modes(html: &mut String, t: &Table4Json) {
    if t.models.is_empty() {
        return;
    }
    html.push_str(
        "<h3>Natural frequencies and modal damping</h3>\n<table>\n<thead><tr><th>mass model</th>",
    );
    for i in 1..=6 {
        let _ = write!(html, "<th>f<sub>{i}</sub> [Hz] (ζ<sub>{i}</sub>)</th>");
    }
    html.push_str("</tr></thead>\n<tbody>\n");
    for model in &t.models {
        let _ = write!(html, "<tr><td>{}</td>", esc(model.mass_model.name()));
        for i in 0..6 {
            match (model.frequencies_hz.get(i), model.damping_ratios.get(i)) {
                (Some(f), Some(z)) => {
                    let _ = write!(html, "<td>{f:.3} ({z:.4})</td>");
                }
                _ => html.push_str("<td>–</td>"),
            }
        }
        html.push_str("</tr>\n");
    }
    html.push_str("</tbody>\n</table>\n");
}

fn checks(html: &mut String, t: &Table4Json) {
    if t.checks.is_empty() {
        return;
    }
    html.push_str(
        "<h3>Checks of the specification (docs/model.md §7)</h3>\n<table>\n<thead><tr><th>item</th>\
         <th>check</th><th>value</th><th>target</th><th>deviation</th><th>tolerance</th>\
         <th>result</th></tr></thead>\n<tbody>\n",
    );
    for check in &t.checks {
        let unit = esc(&check.deviation_unit);
        let _ = writeln!(
            html,
            "<tr><td>{}</td><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{:.3} {unit}</td><td>{:.3} {unit}</td><td class=\"{}\">{}</td></tr>",
            esc(check.spec.label()),
            esc(&check.description),
            check.value,
            check.target,
            check.deviation,
            check.tolerance,
            if check.passed { "pass" } else { "fail" },
            if check.passed { "passed" } else { "FAILED" },
        );
    }
    html.push_str("</tbody>\n</table>\n");
}
