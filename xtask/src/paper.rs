//! `cargo xtask paper`: the project's main job.
//!
//! Runs the three impacts of the paper's Table 3 (x, y, z) for every reading of the paper the
//! model offers — mass model {paper, rigid-body} × κ {π/4, 1} × stage III {paper, continuous},
//! 24 runs — with the paper's integrator (classical RK4, h = 1e-5 s), prints the results beside
//! the paper's Table 4 and writes, under `target/paper/`:
//!
//! - `table4.json`: every figure of the printed table, the paper's reference figures, the
//!   natural frequencies and damping ratios of both mass models, and the SPEC §7 checks;
//! - `<case>.csv`: one time history per case (time, base acceleration at O, absolute load
//!   acceleration at C, relative pose, strut forces);
//! - `figure9_x.png`, `figure10_y.png`, `figure11_z.png`: input pulse and load acceleration in g
//!   over time in ms, in the manner of the paper's Figures 9–11;
//! - `validation.md`: the README's validation section, generated from `table4.json`.
//!
//! In the stage III `paper` reading the base is taken to stop at its initial position when the
//! impact ends (eq. 37), so after t₂ the "relative pose" of the CSV is the pose relative to that
//! resting base, i.e. the absolute pose.

use crate::{paths, plot, readme, reject_unknown, Result};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::fs;
use std::io::{BufWriter, Write as _};
use std::path::Path;
use std::time::Instant;
use stewart_bumper::excitation::{KAPPA_EQUAL_PEAK, KAPPA_EQUAL_VELOCITY};
use stewart_bumper::{
    simulate, Axis, BumperModel, Excitation, HalfSinePulse, MassModel, Method, Parameters,
    RunResult, RunSettings, SolverSettings, StageThree, STANDARD_GRAVITY,
};

/// One row of the paper's Table 4.
pub struct PaperRow {
    pub direction: Axis,
    /// Theoretical results: ü_max [g], p̈_max [g], SAR [%].
    pub theory_peak_g: f64,
    pub theory_input_peak_g: f64,
    pub theory_sar_percent: f64,
    /// Experimental results: ü_max [g], p̈_max [g], SAR [%] (as printed).
    pub experiment_peak_g: f64,
    pub experiment_input_peak_g: f64,
    pub experiment_sar_percent: f64,
    pub note: &'static str,
}

/// The paper's Table 4 ("Theoretical and experimental SARs of the bumper", Tu et al. 2025,
/// decoded in SPEC §1), exactly as printed. The y-direction experimental SAR is printed as
/// 2.21 %, but 31.84 g / 1573 g = 2.02 %: a slip in the paper. We keep the printed 2.21 % (it is
/// what the paper compares against) and report the recomputed ratio beside it.
pub const TABLE4: [PaperRow; 3] = [
    PaperRow {
        direction: Axis::X,
        theory_peak_g: 30.85,
        theory_input_peak_g: 1573.0,
        theory_sar_percent: 1.96,
        experiment_peak_g: 34.78,
        experiment_input_peak_g: 1573.0,
        experiment_sar_percent: 2.21,
        note: "",
    },
    PaperRow {
        direction: Axis::Y,
        theory_peak_g: 30.90,
        theory_input_peak_g: 1573.0,
        theory_sar_percent: 1.96,
        experiment_peak_g: 31.84,
        experiment_input_peak_g: 1573.0,
        experiment_sar_percent: 2.21,
        note: "experimental SAR printed as 2.21 %; 31.84/1573 is 2.02 % (a slip in the paper)",
    },
    PaperRow {
        direction: Axis::Z,
        theory_peak_g: 191.7,
        theory_input_peak_g: 2015.0,
        theory_sar_percent: 9.51,
        experiment_peak_g: 166.0,
        experiment_input_peak_g: 2015.0,
        experiment_sar_percent: 8.23,
        note: "",
    },
];

/// The paper's stated bound on |theory − experiment| of SAR [percentage points] (section 5),
/// used by SPEC §7 item 2 for the model's defaults.
pub const EXPERIMENT_TOLERANCE_PP: f64 = 1.28;
/// SPEC §7 item 1: the z theory peak with κ = 1 and the paper mass model, relative tolerance.
pub const Z_THEORY_TOLERANCE: f64 = 0.01;

/// Integration step: the paper's classical RK4 at 1e-5 s.
const STEP: f64 = 1e-5;
/// Run length. The slowest mode is ≈ 4.5 Hz (period ≈ 220 ms; 5.2 Hz with the rigid-body mass)
/// and the impact ends at 13–16 ms; every peak occurs within about the first 40 ms, well before
/// 0.3 s (more than one period of the slowest mode), after which the response only decays
/// (ζ ≥ 6.5 %). `run` warns if a peak ever falls into the second half of the run.
const DURATION: f64 = 0.3;
/// Spacing of the recorded samples (CSV and plots); peaks use every RK4 step.
const RECORD_INTERVAL: f64 = 1e-4;

/// One reading of the paper: a mass model, a half-sine equivalence κ and a stage III mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variant {
    pub mass_model: MassModel,
    pub kappa: f64,
    pub stage_three: StageThree,
}

impl Variant {
    /// The model's defaults: paper mass, κ = π/4 (the paper's stated equivalence), stage III
    /// as the paper writes it.
    pub const DEFAULT: Variant = Variant {
        mass_model: MassModel::Paper,
        kappa: KAPPA_EQUAL_VELOCITY,
        stage_three: StageThree::Paper,
    };

    /// All eight readings, the default first.
    pub fn all() -> Vec<Variant> {
        let mut all = Vec::new();
        for mass_model in MassModel::ALL {
            for kappa in [KAPPA_EQUAL_VELOCITY, KAPPA_EQUAL_PEAK] {
                for stage_three in StageThree::ALL {
                    all.push(Variant {
                        mass_model,
                        kappa,
                        stage_three,
                    });
                }
            }
        }
        all
    }

    pub fn is_default(&self) -> bool {
        *self == Variant::DEFAULT
    }

    fn kappa_slug(&self) -> &'static str {
        if self.kappa == KAPPA_EQUAL_VELOCITY {
            "pi4"
        } else {
            "1"
        }
    }

    pub fn kappa_label(&self) -> &'static str {
        if self.kappa == KAPPA_EQUAL_VELOCITY {
            "π/4"
        } else {
            "1"
        }
    }

    /// File-name part, e.g. `paper-mass_kappa-pi4_stage3-paper`.
    pub fn slug(&self) -> String {
        format!(
            "{}-mass_kappa-{}_stage3-{}",
            self.mass_model.name(),
            self.kappa_slug(),
            self.stage_three.name()
        )
    }
}

// ---------------------------------------------------------------------------------------------
// table4.json

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Table4Json {
    pub description: String,
    pub settings: Settings,
    /// The paper's Table 4, as printed.
    pub paper: Vec<PaperReference>,
    /// Natural frequencies and modal damping ratios of both mass models.
    pub models: Vec<ModelFigures>,
    /// Static hinge-centre distance of a strut [mm] (all six are equal).
    pub hinge_distance_mm: f64,
    pub cases: Vec<Case>,
    pub checks: Vec<Check>,
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Settings {
    pub method: String,
    pub step_s: f64,
    pub duration_s: f64,
    pub record_interval_s: f64,
    pub standard_gravity_m_per_s2: f64,
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct PaperReference {
    pub direction: String,
    pub theory_peak_g: f64,
    pub theory_input_peak_g: f64,
    pub theory_sar_percent: f64,
    pub experiment_peak_g: f64,
    pub experiment_input_peak_g: f64,
    pub experiment_sar_percent: f64,
    /// experiment_peak_g / experiment_input_peak_g, in % (shows the y slip).
    pub experiment_sar_recomputed_percent: f64,
    pub note: String,
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ModelFigures {
    pub mass_model: String,
    pub frequencies_hz: Vec<f64>,
    pub damping_ratios: Vec<f64>,
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Case {
    /// `<direction>_<variant slug>`, also the CSV's stem.
    pub name: String,
    pub direction: String,
    pub mass_model: String,
    pub kappa: f64,
    pub kappa_label: String,
    pub stage_three: String,
    /// The model's defaults (paper mass, κ = π/4, stage III paper).
    pub is_default: bool,
    /// Peak |absolute load acceleration| at C in the impact direction [g].
    pub peak_load_acceleration_g: f64,
    /// Time of that peak (to the record interval) [ms].
    pub peak_time_ms: f64,
    /// Table 3 triangle peak p₁ [g] (Table 4's SAR denominator).
    pub triangle_peak_g: f64,
    /// Peak |base acceleration| actually applied in the impact direction [g] (κ p₁).
    pub applied_input_peak_g: f64,
    /// SAR against p₁ [%] (as Table 4).
    pub sar_triangle_percent: f64,
    /// SAR against the applied input peak [%].
    pub sar_applied_percent: f64,
    /// sar_triangle_percent − the paper's theoretical SAR [percentage points].
    pub diff_theory_pp: f64,
    /// sar_triangle_percent − the paper's experimental SAR as printed [percentage points].
    pub diff_experiment_pp: f64,
    /// Largest |Δl| of any strut [mm], the Table 3 impact read literally in g.
    pub peak_stroke_mm: f64,
    /// That stroke over the static hinge-centre distance [%].
    pub peak_stroke_percent_of_length: f64,
    /// Largest |f| of any strut [N].
    pub peak_strut_force_n: f64,
    /// RK4 steps taken.
    pub steps: u64,
    /// The CSV file, relative to target/paper/.
    pub csv: String,
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Check {
    /// Which item of SPEC §7.
    pub spec: String,
    pub description: String,
    pub value: f64,
    pub target: f64,
    /// |deviation| allowed, in `deviation_unit`.
    pub tolerance: f64,
    pub deviation: f64,
    pub deviation_unit: String,
    pub passed: bool,
}

// ---------------------------------------------------------------------------------------------

struct Run {
    axis: Axis,
    variant: Variant,
    pulse: HalfSinePulse,
    result: RunResult,
}

pub fn run(args: &[String]) -> Result<()> {
    reject_unknown(args, &[])?;
    let started = Instant::now();

    let models: Vec<BumperModel> = MassModel::ALL
        .iter()
        .map(|&mass_model| {
            BumperModel::new(Parameters {
                mass_model,
                ..Parameters::paper()
            })
        })
        .collect::<std::result::Result<_, _>>()?;
    let model_of = |m: MassModel| &models[MassModel::ALL.iter().position(|&x| x == m).unwrap()];

    let settings_of = |stage_three| RunSettings {
        duration: DURATION,
        stage_three,
        solver: SolverSettings {
            method: Method::Rk4,
            max_step: STEP,
            ..SolverSettings::default()
        },
        record_interval: RECORD_INTERVAL,
    };

    // 24 independent runs, one thread each.
    let jobs: Vec<(Axis, Variant)> = Axis::ALL
        .iter()
        .flat_map(|&axis| Variant::all().into_iter().map(move |v| (axis, v)))
        .collect();
    let runs: Vec<Run> = std::thread::scope(|scope| {
        let handles: Vec<_> = jobs
            .iter()
            .map(|&(axis, variant)| {
                let model = model_of(variant.mass_model);
                let settings = settings_of(variant.stage_three);
                scope.spawn(move || {
                    let pulse = HalfSinePulse::table3(axis, variant.kappa).validated()?;
                    let result = simulate(model, &pulse, &settings)?;
                    Ok::<_, Box<dyn std::error::Error + Send + Sync>>(Run {
                        axis,
                        variant,
                        pulse,
                        result,
                    })
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a run panicked"))
            .collect::<std::result::Result<Vec<_>, _>>()
    })
    .map_err(|e| e.to_string())?;
    let simulated = started.elapsed();

    let hinge_distance = models[0].hexapod.lengths[0];
    let table = assemble(&models, &runs, hinge_distance);

    // Outputs.
    let dir = paths::paper_dir();
    fs::create_dir_all(&dir)?;
    let mut written = Vec::new();
    let json_path = dir.join("table4.json");
    let json = serde_json::to_string_pretty(&table)? + "\n";
    fs::write(&json_path, &json)?;
    written.push(json_path);
    // validation.md from the JSON as written, exactly what `cargo xtask readme` will read.
    let from_json: Table4Json = serde_json::from_str(&json)?;
    for (run, case) in runs.iter().zip(&table.cases) {
        let path = dir.join(&case.csv);
        write_csv(&path, run)?;
        written.push(path);
    }
    for (axis, figure) in [(Axis::X, 9), (Axis::Y, 10), (Axis::Z, 11)] {
        let path = dir.join(format!("figure{figure}_{}.png", axis.name()));
        draw_figure(&path, axis, figure, &runs)?;
        written.push(path);
    }
    let validation_path = dir.join("validation.md");
    fs::write(&validation_path, readme::section(&from_json))?;
    written.push(validation_path);

    print!("{}", render(&table));
    // Issue 11: the same impacts with large-motion kinematics and end stops.
    let (large_table, large_files) = crate::large_motion::write(&dir)?;
    println!("\nlarge motion (rigid-body mass, stage III continuous):\n{large_table}");
    written.extend(large_files);
    let csv_count = table.cases.len();
    println!(
        "\nwrote {} files under {}:",
        written.len(),
        paths::display(&dir)
    );
    println!("  table4.json, validation.md, {csv_count} CSV (<direction>_<variant>.csv),");
    println!("  figure9_x.png, figure10_y.png, figure11_z.png");
    println!(
        "wall time: {:.2} s (simulation {:.2} s, {} RK4 runs)",
        started.elapsed().as_secs_f64(),
        simulated.as_secs_f64(),
        runs.len()
    );

    let late: Vec<&Case> = table
        .cases
        .iter()
        .filter(|c| c.peak_time_ms > 0.5e3 * DURATION)
        .collect();
    for case in &late {
        eprintln!(
            "warning: {} peaks at {:.1} ms, in the second half of the run: the duration may be too short",
            case.name, case.peak_time_ms
        );
    }
    let failed: Vec<&Check> = table.checks.iter().filter(|c| !c.passed).collect();
    if !failed.is_empty() {
        return Err(format!(
            "{} of {} SPEC §7 checks failed: {}",
            failed.len(),
            table.checks.len(),
            failed
                .iter()
                .map(|c| c.description.as_str())
                .collect::<Vec<_>>()
                .join("; ")
        )
        .into());
    }
    Ok(())
}

fn paper_row(axis: Axis) -> &'static PaperRow {
    TABLE4
        .iter()
        .find(|r| r.direction == axis)
        .expect("Table 4 has every direction")
}

fn to_g(a: f64) -> f64 {
    a / STANDARD_GRAVITY
}

/// Builds table4.json from the runs.
fn assemble(models: &[BumperModel], runs: &[Run], hinge_distance: f64) -> Table4Json {
    let cases: Vec<Case> = runs
        .iter()
        .map(|run| {
            let i = run.axis.index();
            let paper = paper_row(run.axis);
            let peak = run.result.peaks.load_acceleration[i];
            let applied = run.result.peaks.base_acceleration[i];
            let triangle = run.pulse.triangle_peak();
            let peak_time = run
                .result
                .samples
                .iter()
                .max_by(|a, b| {
                    a.load_acceleration[i]
                        .abs()
                        .total_cmp(&b.load_acceleration[i].abs())
                })
                .map_or(0.0, |s| s.t);
            let sar = 100.0 * peak / triangle;
            let name = format!("{}_{}", run.axis.name(), run.variant.slug());
            Case {
                csv: format!("{name}.csv"),
                name,
                direction: run.axis.name().into(),
                mass_model: run.variant.mass_model.name().into(),
                kappa: run.variant.kappa,
                kappa_label: run.variant.kappa_label().into(),
                stage_three: run.variant.stage_three.name().into(),
                is_default: run.variant.is_default(),
                peak_load_acceleration_g: to_g(peak),
                peak_time_ms: peak_time * 1e3,
                triangle_peak_g: to_g(triangle),
                applied_input_peak_g: to_g(applied),
                sar_triangle_percent: sar,
                sar_applied_percent: 100.0 * peak / applied,
                diff_theory_pp: sar - paper.theory_sar_percent,
                diff_experiment_pp: sar - paper.experiment_sar_percent,
                peak_stroke_mm: run.result.peaks.stroke * 1e3,
                peak_stroke_percent_of_length: 100.0 * run.result.peaks.stroke / hinge_distance,
                peak_strut_force_n: run.result.peaks.strut_force,
                steps: run.result.stats.steps,
            }
        })
        .collect();

    let mut checks = Vec::new();
    let find = |axis: Axis, v: Variant| {
        let name = format!("{}_{}", axis.name(), v.slug());
        cases
            .iter()
            .find(|c| c.name == name)
            .expect("every case is run")
    };
    {
        let v = Variant {
            kappa: KAPPA_EQUAL_PEAK,
            ..Variant::DEFAULT
        };
        let case = find(Axis::Z, v);
        let target = paper_row(Axis::Z).theory_peak_g;
        let deviation = 100.0 * (case.peak_load_acceleration_g / target - 1.0);
        checks.push(Check {
            spec: "§7 item 1".into(),
            description: format!(
                "z theory: ü_max with κ = 1, paper mass ({}) within 1 % of Table 4's 191.7 g",
                case.name
            ),
            value: case.peak_load_acceleration_g,
            target,
            tolerance: 100.0 * Z_THEORY_TOLERANCE,
            deviation,
            deviation_unit: "%".into(),
            passed: deviation.abs() <= 100.0 * Z_THEORY_TOLERANCE,
        });
    }
    for axis in Axis::ALL {
        let case = find(axis, Variant::DEFAULT);
        let target = paper_row(axis).experiment_sar_percent;
        checks.push(Check {
            spec: "§7 item 2".into(),
            description: format!(
                "{} experiment: SAR of the defaults within {EXPERIMENT_TOLERANCE_PP} pp of \
                 Table 4's {target:.2} %",
                axis.name()
            ),
            value: case.sar_triangle_percent,
            target,
            tolerance: EXPERIMENT_TOLERANCE_PP,
            deviation: case.diff_experiment_pp,
            deviation_unit: "pp".into(),
            passed: case.diff_experiment_pp.abs() <= EXPERIMENT_TOLERANCE_PP,
        });
    }

    Table4Json {
        description: "Tu et al. 2025 (J. Mar. Sci. Eng. 13, 1007), Table 3 impacts run through \
                      the linear model for every reading; compared with Table 4. Generated by \
                      `cargo xtask paper`."
            .into(),
        settings: Settings {
            method: Method::Rk4.name().into(),
            step_s: STEP,
            duration_s: DURATION,
            record_interval_s: RECORD_INTERVAL,
            standard_gravity_m_per_s2: STANDARD_GRAVITY,
        },
        paper: TABLE4
            .iter()
            .map(|r| PaperReference {
                direction: r.direction.name().into(),
                theory_peak_g: r.theory_peak_g,
                theory_input_peak_g: r.theory_input_peak_g,
                theory_sar_percent: r.theory_sar_percent,
                experiment_peak_g: r.experiment_peak_g,
                experiment_input_peak_g: r.experiment_input_peak_g,
                experiment_sar_percent: r.experiment_sar_percent,
                experiment_sar_recomputed_percent: 100.0 * r.experiment_peak_g
                    / r.experiment_input_peak_g,
                note: r.note.into(),
            })
            .collect(),
        models: models
            .iter()
            .map(|m| ModelFigures {
                mass_model: m.parameters.mass_model.name().into(),
                frequencies_hz: m.modes.frequencies_hz().iter().copied().collect(),
                damping_ratios: m.modes.damping_ratio.iter().copied().collect(),
            })
            .collect(),
        hinge_distance_mm: hinge_distance * 1e3,
        cases,
        checks,
    }
}

/// The console table: the paper's Table 4 beside every case.
fn render(t: &Table4Json) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Table 4 (Tu et al. 2025) beside the model: Table 3 impacts, RK4 h = {:.0e} s over {} s.",
        t.settings.step_s, t.settings.duration_s
    );
    let _ = writeln!(
        s,
        "SAR(p1) = ü_max / p1 (Table 3 triangle peak, as Table 4); SAR(in) = ü_max / peak of the \
         applied half-sine;"
    );
    let _ = writeln!(
        s,
        "Δth, Δexp = SAR(p1) − paper's theory / experiment SAR [percentage points]; stroke and \
         force: largest of any strut; * = default."
    );
    let rule = "-".repeat(132);
    let _ = writeln!(s, "{rule}");
    let _ = writeln!(
        s,
        "{:<3}   {:<10} {:<4} {:<10} | {:>6} {:>5} | {:>6} {:>5} | {:>6} {:>7} {:>7} {:>6} {:>6} {:>6} | {:>6} {:>5} {:>6}",
        "", "", "", "", "theory", "", "exper", "", "model", "", "", "", "", "", "stroke", "", "force"
    );
    let _ = writeln!(
        s,
        "{:<3}   {:<10} {:<4} {:<10} | {:>6} {:>5} | {:>6} {:>5} | {:>6} {:>7} {:>7} {:>6} {:>6} {:>6} | {:>6} {:>5} {:>6}",
        "dir", "mass", "κ", "stage III", "ü [g]", "SAR%", "ü [g]", "SAR%", "ü [g]", "SAR(p1)",
        "SAR(in)", "Δth", "Δexp", "t [ms]", "[mm]", "[% l]", "[N]"
    );
    for paper in &t.paper {
        let _ = writeln!(s, "{rule}");
        for (row, case) in t
            .cases
            .iter()
            .filter(|c| c.direction == paper.direction)
            .enumerate()
        {
            let (th, ex) = if row == 0 {
                (
                    format!(
                        "{:>6.2} {:>5.2}",
                        paper.theory_peak_g, paper.theory_sar_percent
                    ),
                    format!(
                        "{:>6.2} {:>5.2}",
                        paper.experiment_peak_g, paper.experiment_sar_percent
                    ),
                )
            } else {
                (" ".repeat(12), " ".repeat(12))
            };
            let _ = writeln!(
                s,
                "{:<3} {} {:<10} {:<4} {:<10} | {th} | {ex} | {:>6.2} {:>7.3} {:>7.3} {:>+6.2} {:>+6.2} {:>6.1} | {:>6.1} {:>5.1} {:>6.0}",
                case.direction,
                if case.is_default { "*" } else { " " },
                case.mass_model,
                case.kappa_label,
                case.stage_three,
                case.peak_load_acceleration_g,
                case.sar_triangle_percent,
                case.sar_applied_percent,
                case.diff_theory_pp,
                case.diff_experiment_pp,
                case.peak_time_ms,
                case.peak_stroke_mm,
                case.peak_stroke_percent_of_length,
                case.peak_strut_force_n,
            );
        }
    }
    let _ = writeln!(s, "{rule}");
    for p in t.paper.iter().filter(|p| !p.note.is_empty()) {
        let _ = writeln!(s, "note ({}): {}", p.direction, p.note);
    }
    let _ = writeln!(
        s,
        "strokes read the Table 3 impacts literally in g; l = {:.2} mm is the static hinge-centre \
         distance (SPEC §7 item 7).",
        t.hinge_distance_mm
    );
    let _ = writeln!(s, "\nmodes (K φ = ω² M φ; ζ = (c/k) ω / 2):");
    for m in &t.models {
        let f: Vec<String> = m
            .frequencies_hz
            .iter()
            .map(|f| format!("{f:6.3}"))
            .collect();
        let z: Vec<String> = m
            .damping_ratios
            .iter()
            .map(|z| format!("{z:6.4}"))
            .collect();
        let _ = writeln!(
            s,
            "  {:<10} f [Hz] = {}\n  {:<10} ζ      = {}",
            m.mass_model,
            f.join(" "),
            "",
            z.join(" ")
        );
    }
    let _ = writeln!(s, "\nchecks:");
    for c in &t.checks {
        let _ = writeln!(
            s,
            "  [{}] SPEC {}: {}: {:.3} (deviation {:+.2} {}, limit {} {})",
            if c.passed { "pass" } else { "FAIL" },
            c.spec,
            c.description,
            c.value,
            c.deviation,
            c.deviation_unit,
            c.tolerance,
            c.deviation_unit
        );
    }
    s
}

/// One time history per case. Columns: time; base acceleration at O (linear, angular); absolute
/// load acceleration at C (linear, angular); pose of the load relative to the base; strut forces.
fn write_csv(path: &Path, run: &Run) -> Result<()> {
    let mut out = BufWriter::new(fs::File::create(path)?);
    let mut header = vec!["time [s]".to_string()];
    let six = |prefix: &str, lin: &str, ang: &str| -> Vec<String> {
        let mut cols: Vec<String> = ["x", "y", "z"]
            .iter()
            .map(|c| format!("{prefix}_{c} [{lin}]"))
            .collect();
        cols.extend(
            ["x", "y", "z"]
                .iter()
                .map(|c| format!("{prefix}_ang_{c} [{ang}]")),
        );
        cols
    };
    header.extend(six("base_acc_O", "m/s^2", "rad/s^2"));
    header.extend(six("load_acc_C", "m/s^2", "rad/s^2"));
    header.extend(
        [
            "x [m]",
            "y [m]",
            "z [m]",
            "alpha [rad]",
            "beta [rad]",
            "gamma [rad]",
        ]
        .iter()
        .map(|c| format!("rel_pose_{c}")),
    );
    header.extend((1..=6).map(|i| format!("strut_force_{i} [N]")));
    writeln!(out, "{}", header.join(","))?;
    let mut line = String::new();
    for s in &run.result.samples {
        line.clear();
        let _ = write!(line, "{:.6}", s.t);
        for v in [
            &s.base_acceleration,
            &s.load_acceleration,
            &s.pose,
            &s.strut_force,
        ] {
            for x in v.iter() {
                let _ = write!(line, ",{x:.7e}");
            }
        }
        writeln!(out, "{line}")?;
    }
    out.flush()?;
    Ok(())
}

/// The paper's Figures 9–11: input pulse and load acceleration (impact direction, in g) over
/// time in ms, for the paper mass model: the default (κ = π/4) and κ = 1, each with both stage
/// III readings.
fn draw_figure(path: &Path, axis: Axis, figure: u32, runs: &[Run]) -> Result<()> {
    let i = axis.index();
    let shown: Vec<&Run> = runs
        .iter()
        .filter(|r| r.axis == axis && r.variant.mass_model == MassModel::Paper)
        .collect();
    let mut input = Vec::new();
    let mut load = Vec::new();
    for (colour, run) in shown.iter().enumerate() {
        let v = run.variant;
        let style = plot::Style {
            colour,
            dashed: v.stage_three == StageThree::Continuous,
        };
        load.push(plot::Series {
            label: format!(
                "κ={}, III {}{}",
                v.kappa_label(),
                v.stage_three.name(),
                if v.is_default() { " (default)" } else { "" }
            ),
            style,
            points: run
                .result
                .samples
                .iter()
                .map(|s| (s.t * 1e3, to_g(s.load_acceleration[i])))
                .collect(),
        });
    }
    // The input does not depend on the stage III mode: one curve per κ, plus the Table 3
    // triangles the half-sines stand for.
    for (colour, run) in shown.iter().enumerate() {
        if run.variant.stage_three != StageThree::Paper {
            continue;
        }
        input.push(plot::Series {
            label: format!("half-sine, κ={}", run.variant.kappa_label()),
            style: plot::Style {
                colour,
                dashed: false,
            },
            points: dense_pulse(&run.pulse, i),
        });
    }
    let p = &shown[0].pulse;
    input.push(plot::Series {
        label: "Table 3 triangles".into(),
        style: plot::Style {
            colour: plot::GREY,
            dashed: true,
        },
        points: vec![
            (0.0, 0.0),
            (p.t0 * 1e3, 0.0),
            (0.5 * (p.t0 + p.t1) * 1e3, p.p1),
            (p.t1 * 1e3, 0.0),
            (0.5 * (p.t1 + p.t2) * 1e3, p.p2),
            (p.t2 * 1e3, 0.0),
            (20.0, 0.0),
        ],
    });
    plot::two_panel(
        path,
        &format!(
            "Figure {figure} (model): {}-direction impact, paper mass model",
            axis.name()
        ),
        &plot::Panel {
            title: "input: base acceleration".into(),
            y_label: format!("a_O,{} [g]", axis.name()),
            x_range: (0.0, 20.0),
            series: input,
        },
        &plot::Panel {
            title: "load acceleration at C (absolute)".into(),
            y_label: format!("ü_{} [g]", axis.name()),
            x_range: (0.0, DURATION * 1e3),
            series: load,
        },
    )
}

/// The pulse sampled finely over 0–20 ms (the recorded samples are too coarse for a 4 ms sine).
fn dense_pulse(pulse: &HalfSinePulse, i: usize) -> Vec<(f64, f64)> {
    (0..=2000)
        .map(|k| {
            let t = k as f64 * 1e-5;
            (t * 1e3, to_g(pulse.acceleration(t)[i]))
        })
        .collect()
}
