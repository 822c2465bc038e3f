"""The study file: TOML read, checked against the FMU's modelDescription.xml, made a `Study`.

Every problem is found before anything runs and reported with the file and line that holds it
(`StudyError`, all problems at once). The variable names are never listed here: they are read
from the FMU's modelDescription.xml each time a study is loaded.

Layout (see study/examples/ and docs/studies.md):

    [study]        name, fmu, stop_time, step, input ("linear" | "hold"), batch
    [parameters]   fixed parameter values, by FMU variable name
    [grid]         varied parameters, a list or { linspace | logspace = [start, stop, n] } each
    [monte_carlo]  n, seed, and [monte_carlo.vary]: { normal | uniform | lognormal |
                   truncated_normal = {...} } per varied parameter
    [[scenario]]   name and one of table3 = "x|y|z" (with kappa), half_sine = {...}, record = "f.csv"
    [outputs]      keep = ["peak.load.a.z", "final.sar.z", ...]
    [report]       limits = { "peak.stroke" = 0.15, ... } (exceedance probabilities)
    [optimize]     algorithm, evaluations, seed, objective, constraints, batch, population and
                   [optimize.variables]: { low, high, scale = "linear" | "log" } per FMU parameter
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import os
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import vibration
from .toml_lines import LineIndex

#: The FMU used when the study file names none (written by `cargo xtask fmu`).
DEFAULT_FMU = Path("target") / "fmu" / "StewartBumper-fmi2.fmu"

#: The tool's own varied quantity (not an FMU variable): a factor on the scenario's input.
SCALE = "scenario.scale"

#: What a kept output may say it keeps (see `Output`).
KINDS = ("final", "peak", "transmissibility")


def unit_of(study: "Study", column: str) -> str:
    """The unit of a parameter or kept-output column, from the modelDescription ("" if none;
    "1" for a dimensionless one)."""
    if column in study.variables:
        return study.variables[column].unit or ""
    for o in study.outputs:
        if o.column == column:
            return "1" if o.kind == "transmissibility" else (study.variables[o.source].unit or "")
    return ""


def with_unit(study: "Study", column: str) -> str:
    """`column [unit]`, or the column alone when it has no unit or a dimensionless one."""
    unit = unit_of(study, column)
    return f"{column} [{unit}]" if unit and unit != "1" else column


class StudyError(ValueError):
    """A study file that cannot run; `problems` lists each as "FILE:LINE: what is wrong"."""

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


@dataclass(frozen=True)
class Variable:
    """One FMU variable as modelDescription.xml declares it."""

    name: str
    value_reference: int
    type: str  # Real | Integer | Boolean | String | Enumeration
    causality: str
    variability: str
    start: object
    min: float | None
    max: float | None
    unit: str | None = None


@dataclass(frozen=True)
class Distribution:
    """A Monte Carlo draw: kind in normal | uniform | lognormal | truncated_normal."""

    kind: str
    args: dict

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        a = self.args
        if self.kind == "normal":
            return rng.normal(a["mean"], a["std"], n)
        if self.kind == "uniform":
            return rng.uniform(a["low"], a["high"], n)
        if self.kind == "lognormal":
            # X = median * exp(sigma Z), Z standard normal.
            return a["median"] * np.exp(a["sigma"] * rng.standard_normal(n))
        # truncated_normal: rejection from the normal, in draw order (deterministic per seed).
        out = np.empty(0)
        while out.size < n:
            batch = rng.normal(a["mean"], a["std"], 2 * (n - out.size) + 16)
            out = np.concatenate([out, batch[(batch >= a["low"]) & (batch <= a["high"])]])
        return out[:n]


@dataclass(frozen=True)
class Scenario:
    """One excitation: its name, kind (table3 | half_sine | record) and settings."""

    name: str
    kind: str
    settings: dict
    #: for records: the CSV's input names and samples (time first), read at load time
    record: tuple | None = None


@dataclass(frozen=True)
class Output:
    """A kept output. `column` is as written in the study file, `<kind>.<variable>`:

    * `final.V`: V at the stop time;
    * `peak.V`: the largest |V| over the run. When the FMU has an output named `peak.V` (its
      own running peak, taken at every internal solver step), that output's value at the stop
      time is kept (`source` = that name, `tracked` False); otherwise the tool takes max |V|
      over the communication points itself (`tracked` True);
    * `transmissibility.<axis>@<f>`: |T| of steady vibration at f Hz from the base to the load
      along the axis (x, y, z, rx, ry, rz, imu.x, imu.y, imu.z), from the FMU's linearization at
      the case's parameters (`vibration.py`, docs/vibration.md); `variable` is `<axis>@<f>`,
      `source` the output it ends at. The same in every scenario of a design.
    """

    column: str
    kind: str
    variable: str
    source: str
    tracked: bool


@dataclass
class Study:
    path: Path
    name: str
    fmu: Path
    stop_time: float
    step: float
    input: str
    batch: int | None
    fixed: dict
    design: str  # grid | monte_carlo | optimize | single
    grid: dict = field(default_factory=dict)
    n: int = 1
    seed: int | None = None
    vary: dict = field(default_factory=dict)
    scenarios: list = field(default_factory=list)
    outputs: list = field(default_factory=list)
    limits: dict = field(default_factory=dict)
    #: the [optimize] table (an optimization study), else None
    optimize: "Optimization | None" = None
    variables: dict = field(default_factory=dict)
    guid: str = ""
    model_identifier: str = ""
    fmi_version: str = "2.0"
    fingerprint: str = ""

    @property
    def varied(self) -> list[str]:
        if self.design == "optimize":
            return list(self.optimize.variables)
        return list(self.grid) if self.design == "grid" else list(self.vary)

    @property
    def parameters(self) -> list[str]:
        """Parameter columns: fixed first, then varied, each in file order."""
        return list(self.fixed) + self.varied


def find_default_fmu(study_dir: Path) -> Path | None:
    """`$CARGO_TARGET_DIR/fmu/...`, else target/fmu/... in the working folder or the study
    file's folder or any of their parents."""
    target = os.environ.get("CARGO_TARGET_DIR")
    if target:
        candidate = Path(target) / "fmu" / DEFAULT_FMU.name
        if candidate.is_file():
            return candidate.resolve()
    for start in (Path.cwd(), study_dir):
        for folder in (start.resolve(), *start.resolve().parents):
            if (folder / DEFAULT_FMU).is_file():
                return folder / DEFAULT_FMU
    return None


#: FMI 3 variable types as the study sees them (FMI 2's names): Float64 is Real, Int32 Integer
_FMI3_TYPES = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "String": "String"}


def read_variables(fmu: Path, with_version: bool = False):
    """(variables by name, guid, modelIdentifier, canInterpolateInputs[, fmiVersion]) of an FMI 2.0
    or FMI 3.0 co-simulation FMU. FMI 3 types are named as in FMI 2 (Float64 Real, Int32
    Integer); an FMI 3 variable of another type (Float32, Int64, enumerations, ...) is kept with
    its own type name, which the study refuses to set or keep."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    if md.fmiVersion not in ("2.0", "3.0") or md.coSimulation is None:
        raise ValueError(f"{fmu}: bumper-study runs FMI 2.0 and FMI 3.0 co-simulation FMUs "
                         f"(this one is FMI {md.fmiVersion}"
                         + ("" if md.coSimulation is not None else ", without co-simulation") + ")")
    fmi3 = md.fmiVersion == "3.0"

    def kind(v) -> str:
        return _FMI3_TYPES.get(v.type, v.type) if fmi3 else v.type

    def start(v):
        if fmi3 and v.type == "Boolean" and isinstance(v.start, str):
            return v.start == "true"
        return v.start

    variables = {
        v.name: Variable(v.name, v.valueReference, kind(v), v.causality, v.variability, start(v),
                         None if v.min is None else float(v.min),
                         None if v.max is None else float(v.max),
                         v.unit or (v.declaredType.unit if v.declaredType is not None else None))
        for v in md.modelVariables
    }
    # FMI 3 co-simulation has no input derivatives: its inputs are held over a step.
    interpolates = False if fmi3 else bool(md.coSimulation.canInterpolateInputs)
    out = (variables, md.guid, md.coSimulation.modelIdentifier, interpolates)
    return out + (md.fmiVersion,) if with_version else out


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


class _Checker:
    """Collects problems, each with its line."""

    def __init__(self, path: Path, index: LineIndex):
        self.path, self.index, self.problems = path, index, []

    def error(self, where: tuple, message: str) -> None:
        """`where` is a key path, or a 1-tuple holding a line number (from `item_line`)."""
        if len(where) == 1 and isinstance(where[0], int):
            line = where[0]
        else:
            line = self.index.line_of(where)
        self.problems.append(f"{self.path}:{line if line else '?'}: {message}")

    def item_line(self, where: tuple, item: str) -> int | None:
        """The line of a string item of the list at `where` (a list may span lines): the first
        line from the key's own that holds the item quoted, else the key's line."""
        start = self.index.line_of(where)
        if start is None:
            return None
        for number in range(start, min(start + 200, len(self.index.text_lines)) + 1):
            text = self.index.text_lines[number - 1]
            if f'"{item}"' in text or f"'{item}'" in text:
                return number
        return start

    def keys(self, where: tuple, table: dict, allowed: set, required: tuple = ()) -> None:
        label = ".".join(str(p) for p in where) or "top level"
        for key in table:
            if key not in allowed:
                hint = difflib.get_close_matches(key, sorted(allowed), n=1)
                self.error(where + (key,), f"unknown key {key!r} in [{label}]"
                           + (f" (did you mean {hint[0]!r}?)" if hint else "")
                           + f"; allowed: {', '.join(sorted(allowed))}")
        for key in required:
            if key not in table:
                self.error(where, f"[{label}] needs {key!r}")

    def positive(self, where: tuple, value, what: str) -> bool:
        if not _number(value) or value <= 0:
            self.error(where, f"{what} must be a positive number, got {value!r}")
            return False
        return True


def _variable(check: _Checker, where: tuple, name: str, variables: dict, fmu: Path,
              causality: tuple) -> Variable | None:
    v = variables.get(name)
    if v is None:
        hint = difflib.get_close_matches(name, list(variables), n=1)
        check.error(where, f"{name!r} is not a variable of {fmu.name} (its modelDescription.xml)"
                    + (f"; did you mean {hint[0]!r}?" if hint else ""))
        return None
    if v.causality not in causality:
        check.error(where, f"{name!r} is an {v.causality} of {fmu.name}, not "
                    + " or ".join(f"a{'n' if c[0] in 'aeiou' else ''} {c}" for c in causality))
        return None
    return v


def _in_range(check: _Checker, where: tuple, v: Variable, value: float, what: str = "") -> None:
    if v.min is not None and value < v.min:
        check.error(where, f"{v.name} = {value!r}{what} is below its minimum {v.min!r} "
                    "(modelDescription.xml)")
    if v.max is not None and value > v.max:
        check.error(where, f"{v.name} = {value!r}{what} is above its maximum {v.max!r} "
                    "(modelDescription.xml)")


def _parameter_value(check, where, v: Variable, value):
    """A fixed value of the right type, or None (problem recorded)."""
    if v.type == "Real":
        if not _number(value):
            check.error(where, f"{v.name} is Real: expected a number, got {value!r}")
            return None
        _in_range(check, where, v, float(value))
        return float(value)
    if v.type in ("Integer", "Enumeration"):
        if isinstance(value, bool) or not isinstance(value, int):
            check.error(where, f"{v.name} is {v.type}: expected an integer, got {value!r}")
            return None
        _in_range(check, where, v, value)
        return int(value)
    if v.type == "Boolean":
        if not isinstance(value, bool):
            check.error(where, f"{v.name} is Boolean: expected true or false, got {value!r}")
            return None
        return value
    check.error(where, f"{v.name} is a {v.type} parameter: bumper-study sets numbers and booleans only")
    return None


def _grid_values(check, where, v: Variable | None, spec) -> np.ndarray | None:
    name = where[-1]
    if isinstance(spec, list):
        if not spec:
            check.error(where, f"{name}: the list of values is empty")
            return None
        values = [_parameter_value(check, where, v, x) if v else (float(x) if _number(x) else None)
                  for x in spec]
        if any(x is None for x in values):
            if v is None:
                check.error(where, f"{name}: expected numbers, got {spec!r}")
            return None
        if len(set(values)) != len(values):
            check.error(where, f"{name}: a value is repeated in the list")
        return np.asarray(values)
    if isinstance(spec, dict) and len(spec) == 1 and next(iter(spec)) in ("linspace", "logspace"):
        kind, args = next(iter(spec.items()))
        if not (isinstance(args, list) and len(args) == 3 and _number(args[0]) and _number(args[1])
                and isinstance(args[2], int) and not isinstance(args[2], bool)):
            check.error(where, f"{name}: {kind} = [start, stop, n] with numbers start, stop and an "
                        f"integer n, got {args!r}")
            return None
        start, stop, n = args
        if n < 1:
            check.error(where, f"{name}: {kind} needs n >= 1 points, got {n}")
            return None
        if v is not None and v.type != "Real":
            check.error(where, f"{name} is {v.type}: give its values as a list, not {kind}")
            return None
        if kind == "logspace" and (start <= 0 or stop <= 0):
            check.error(where, f"{name}: logspace needs positive start and stop, got {start!r}, {stop!r}")
            return None
        if n > 1 and start == stop:
            check.error(where, f"{name}: {kind} from {start!r} to the same value with {n} points")
            return None
        values = np.linspace(start, stop, n) if kind == "linspace" else np.geomspace(start, stop, n)
        if v is not None:
            for x in (min(start, stop), max(start, stop)):
                _in_range(check, where, v, float(x))
        return values
    check.error(where, f"{name}: expected a list of values or {{ linspace = [start, stop, n] }} or "
                f"{{ logspace = [start, stop, n] }}, got {spec!r}")
    return None


_DISTRIBUTIONS = {
    "normal": ("mean", "std"),
    "uniform": ("low", "high"),
    "lognormal": ("median", "sigma"),
    "truncated_normal": ("mean", "std", "low", "high"),
}


def _normal_cdf(x: float) -> float:
    return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0)))


def _distribution(check, where, v: Variable | None, spec) -> Distribution | None:
    name = where[-1]
    if not (isinstance(spec, dict) and len(spec) == 1 and next(iter(spec)) in _DISTRIBUTIONS):
        check.error(where, f"{name}: expected one of {{ normal = {{ mean, std }} }}, {{ uniform = "
                    f"{{ low, high }} }}, {{ lognormal = {{ median, sigma }} }}, {{ truncated_normal = "
                    f"{{ mean, std, low, high }} }}, got {spec!r}")
        return None
    kind, args = next(iter(spec.items()))
    wanted = _DISTRIBUTIONS[kind]
    if not isinstance(args, dict) or set(args) != set(wanted) or not all(_number(args[k]) for k in wanted):
        check.error(where, f"{name}: {kind} takes exactly the numbers {', '.join(wanted)}, got {args!r}")
        return None
    if v is not None and v.type != "Real":
        check.error(where, f"{name} is {v.type}: Monte Carlo draws are for Real parameters")
        return None
    a = {k: float(args[k]) for k in wanted}
    ok = True
    for k in ("std", "sigma", "median"):
        if k in a and a[k] <= 0:
            check.error(where, f"{name}: {kind} needs {k} > 0, got {a[k]!r}")
            ok = False
    if "low" in a and a["low"] >= a["high"]:
        check.error(where, f"{name}: {kind} needs low < high, got low = {a['low']!r}, high = {a['high']!r}")
        ok = False
    if not ok:
        return None
    if kind == "truncated_normal":
        mass = _normal_cdf((a["high"] - a["mean"]) / a["std"]) - _normal_cdf((a["low"] - a["mean"]) / a["std"])
        if mass < 1e-3:
            check.error(where, f"{name}: truncated_normal keeps only {mass:.2e} of the normal's "
                        f"probability between low and high: an impossible range")
            return None
    if v is not None:
        if kind in ("uniform", "truncated_normal"):
            _in_range(check, where, v, a["low"], " (low)")
            _in_range(check, where, v, a["high"], " (high)")
        elif kind == "normal":
            _in_range(check, where, v, a["mean"], " (mean)")
        else:
            _in_range(check, where, v, a["median"], " (median)")
    return Distribution(kind, a)


#: Table 3 impacts are along a body axis; half-sines too.
AXES = ("x", "y", "z")


def _scenario(check, where, spec, study_dir: Path, variables: dict, fmu: Path,
              step_and_stop: tuple | None = None) -> Scenario | None:
    if not isinstance(spec, dict):
        check.error(where, "a [[scenario]] must be a table")
        return None
    kinds = [k for k in ("table3", "half_sine", "record", "dva") if k in spec]
    check.keys(where, spec, {"name", "table3", "kappa", "half_sine", "record", "scale", "dva",
                             "direction"}, ("name",))
    name = spec.get("name")
    if "name" in spec and (not isinstance(name, str) or not name):
        check.error(where + ("name",), f"a scenario's name must be a non-empty string, got {name!r}")
        return None
    if len(kinds) != 1:
        check.error(where, f"scenario {name!r} needs exactly one of table3, half_sine, record, dva "
                    f"(has {', '.join(kinds) or 'none'})")
        return None
    kind = kinds[0]
    settings: dict = {}
    if "kappa" in spec and kind != "table3":
        check.error(where + ("kappa",), f"scenario {name!r}: kappa belongs to a table3 scenario")
    if "scale" in spec and kind != "record":
        check.error(where + ("scale",), f"scenario {name!r}: scale belongs to a record scenario")

    def needs_input(axis: str, at: tuple) -> None:
        _variable(check, at, f"base.a.{axis}", variables, fmu, ("input",))

    direction = None
    if "direction" in spec:
        raw = spec["direction"]
        if kind == "record":
            check.error(where + ("direction",), f"scenario {name!r}: a record's columns give its "
                        "directions; direction belongs to table3, half_sine and dva scenarios")
            return None
        if not (isinstance(raw, list) and len(raw) == 3 and all(_number(x) for x in raw)) \
                or math.hypot(*raw) == 0.0:
            check.error(where + ("direction",), f"scenario {name!r}: direction = [x, y, z] (base "
                        f"axes), three numbers not all zero, got {raw!r}")
            return None
        norm = math.hypot(*raw)
        direction = tuple(float(x) / norm for x in raw)
        for axis, component in zip(AXES, direction):
            if component != 0.0:
                needs_input(axis, where + ("direction",))

    if kind == "table3":
        axis = spec["table3"]
        if axis not in AXES:
            check.error(where + ("table3",), f"scenario {name!r}: table3 is the impact's axis, "
                        f"\"x\", \"y\" or \"z\", got {axis!r}")
            return None
        kappa = spec.get("kappa", math.pi / 4)
        if not check.positive(where + ("kappa",), kappa, f"scenario {name!r}: kappa"):
            return None
        if direction is None:
            needs_input(axis, where + ("table3",))
        settings = {"axis": axis, "kappa": float(kappa), "direction": direction}
    elif kind == "half_sine":
        hs = spec["half_sine"]
        at = where + ("half_sine",)
        if not isinstance(hs, dict):
            check.error(at, f"scenario {name!r}: half_sine = {{ peak, duration, axis, start }}")
            return None
        check.keys(at, hs, {"peak", "duration", "start", "axis"},
                   ("peak", "duration") + (() if direction else ("axis",)))
        if "peak" in hs and not _number(hs["peak"]):
            check.error(at, f"scenario {name!r}: half_sine peak [m/s2] must be a number, got {hs['peak']!r}")
            return None
        if "duration" in hs and not check.positive(at, hs["duration"], f"scenario {name!r}: half_sine duration"):
            return None
        start = hs.get("start", 0.0)
        if not _number(start) or start < 0:
            check.error(at, f"scenario {name!r}: half_sine start must be >= 0 s, got {start!r}")
            return None
        if direction is not None and "axis" in hs:
            check.error(at, f"scenario {name!r}: half_sine has an axis and the scenario a direction: "
                        "give one")
            return None
        if direction is None and hs.get("axis") not in AXES:
            check.error(at, f"scenario {name!r}: half_sine axis must be \"x\", \"y\" or \"z\", got {hs.get('axis')!r}")
            return None
        if not {"peak", "duration"} <= set(hs):
            return None
        if direction is None:
            needs_input(hs["axis"], at)
        settings = {"axis": hs.get("axis"), "peak": float(hs["peak"]), "duration": float(hs["duration"]),
                    "start": float(start), "direction": direction}
    elif kind == "dva":
        return _dva_scenario(check, where, name, spec["dva"], direction, fmu, step_and_stop)
    else:
        at = where + ("record",)
        file = spec["record"]
        if not isinstance(file, str):
            check.error(at, f"scenario {name!r}: record is the path of a CSV file, got {file!r}")
            return None
        path = Path(file) if Path(file).is_absolute() else study_dir / file
        scale = spec.get("scale", 1.0)
        if not _number(scale):
            check.error(where + ("scale",), f"scenario {name!r}: scale must be a number, got {scale!r}")
            return None
        record = _read_record(check, at, path, name, variables, fmu)
        if record is None:
            return None
        settings = {"file": str(path), "scale": float(scale)}
        return Scenario(name, kind, settings, record)
    return Scenario(name, kind, settings)


#: the keys of a dva scenario: ShockPulse's dva.* parameters (docs/spectra.md)
_DVA = {"D": "m", "V": "m/s", "A": "m/s2", "fmin": "Hz", "fmax": "Hz", "duration": "s", "seed": ""}


def shock_pulse_fmu(fmu: Path) -> Path:
    """The ShockPulse source FMU beside the bumper's (`cargo xtask fmu` writes both)."""
    return fmu.parent / "ShockPulse-fmi2.fmu"


def _dva_scenario(check, where, name, dva, direction, fmu: Path, step_and_stop) -> Scenario | None:
    """A shock synthesized to a D-V-A spectrum by the ShockPulse FMU (source = 3), run once here,
    on the client, and sampled at the communication points: then fed as a record is."""
    at = where + ("dva",)
    if not isinstance(dva, dict):
        check.error(at, f"scenario {name!r}: dva = {{ D, V, A, fmin, fmax, duration, seed }}")
        return None
    check.keys(at, dva, set(_DVA), ("D", "V", "A", "fmin", "fmax"))
    for key, value in dva.items():
        if key in _DVA and (not _number(value) or (key == "seed" and (not isinstance(value, int) or value < 0))):
            check.error(at, f"scenario {name!r}: dva {key} must be a "
                        + ("non-negative integer" if key == "seed" else "number") + f", got {value!r}")
            return None
    if not {"D", "V", "A", "fmin", "fmax"} <= set(dva) or step_and_stop is None:
        return None
    source = shock_pulse_fmu(fmu)
    if not source.is_file():
        check.error(at, f"scenario {name!r}: a dva scenario needs the ShockPulse FMU {str(source)!r} "
                    "beside the bumper's (cargo xtask fmu writes it)")
        return None
    step, stop_time = step_and_stop
    direction = direction or (0.0, 0.0, 1.0)
    start = {f"dva.{k}": v for k, v in dva.items()}
    start.update({"source": 3, "direction.x": direction[0], "direction.y": direction[1],
                  "direction.z": direction[2]})
    messages = []
    try:
        from fmpy import simulate_fmu

        result = simulate_fmu(str(source), stop_time=stop_time, output_interval=step, start_values=start,
                              output=["a.x", "a.y", "a.z"], fmi_type="CoSimulation",
                              logger=lambda *args: messages.append(args[-1].decode(errors="replace")
                                                                   if isinstance(args[-1], bytes) else str(args[-1])))
    except Exception as e:
        _restore_fmpy_logger()
        detail = " | ".join(m for m in messages if m) or str(e)
        check.error(at, f"scenario {name!r}: the ShockPulse FMU refused the D-V-A shock: {detail}")
        return None
    _restore_fmpy_logger()
    data = np.stack([result["time"], result["a.x"], result["a.y"], result["a.z"]], axis=1)
    settings = {"dva": {k: float(v) for k, v in dva.items()}, "direction": direction, "scale": 1.0}
    return Scenario(name, "dva", settings, (("base.a.x", "base.a.y", "base.a.z"), data))


#: fmpy's printing logger as a ctypes callback and the callbacks it sits in, created once and
#: kept for the whole process (see `_restore_fmpy_logger`)
_FMPY_LOGGER: dict = {}


def _restore_fmpy_logger() -> None:
    """Points fmpy's logger proxy back at a logger that lives as long as the process.

    fmpy 0.3.32's `simulate_fmu(logger=...)` wraps the logger in a ctypes callback that lives only
    during the call and registers it with its C logger proxy, which keeps the last logger
    registered in one process-wide variable: every later fmpy instance with the default callbacks
    would call the dead callback as soon as its FMU logs (a crash). Registering fmpy's own
    printing logger again, held here, closes that.
    """
    import ctypes

    from fmpy.fmi1 import printLogMessage
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
    from fmpy.logging import addLoggerProxy

    if not _FMPY_LOGGER:
        _FMPY_LOGGER["function"] = fmi2CallbackLoggerTYPE(printLogMessage)
        _FMPY_LOGGER["callbacks"] = fmi2CallbackFunctions()
    callbacks = _FMPY_LOGGER["callbacks"]
    callbacks.logger = _FMPY_LOGGER["function"]  # the proxy takes it and puts itself there
    addLoggerProxy(ctypes.byref(callbacks))


def _read_record(check, at, path: Path, name, variables, fmu):
    """(input names, samples (n, 1 + k) with time first) of a record CSV with a header line."""
    if not path.is_file():
        check.error(at, f"scenario {name!r}: record file {str(path)!r} does not exist")
        return None
    with open(path) as f:
        header = [h.strip() for h in f.readline().strip().split(",")]
    if not header or header[0] != "time" or len(header) < 2:
        check.error(at, f"scenario {name!r}: {path.name} must start with a header line "
                    f"'time,<FMU input>,...', got {','.join(header)!r}")
        return None
    for column in header[1:]:
        v = variables.get(column)
        if v is None or v.causality != "input" or v.type != "Real":
            check.error(at, f"scenario {name!r}: column {column!r} of {path.name} is not a Real input "
                        f"of {fmu.name}")
            return None
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as e:
        check.error(at, f"scenario {name!r}: {path.name} is not a numeric CSV: {e}")
        return None
    if data.shape[0] < 2 or data.shape[1] != len(header):
        check.error(at, f"scenario {name!r}: {path.name} needs at least 2 rows of {len(header)} numbers")
        return None
    if not np.all(np.isfinite(data)):
        check.error(at, f"scenario {name!r}: {path.name} holds a value that is not finite")
        return None
    if not np.all(np.diff(data[:, 0]) > 0):
        check.error(at, f"scenario {name!r}: the times of {path.name} must increase strictly")
        return None
    return tuple(header[1:]), data


def _outputs(check, where, keep, variables, fmu) -> list[Output]:
    if not isinstance(keep, list) or not keep or not all(isinstance(k, str) for k in keep):
        check.error(where, "keep must be a non-empty list of names like \"peak.load.a.z\", \"final.sar.z\"")
        return []
    outputs = []
    for column in keep:
        if column in [o.column for o in outputs]:
            check.error(where, f"kept output {column!r} is listed twice")
            continue
        o = _output(check, where, column, variables, fmu)
        if o is not None:
            outputs.append(o)
    return outputs


def _output(check, where, column: str, variables, fmu, what: str = "kept output") -> Output | None:
    """One kept output `final.V` | `peak.V` (V an output, or for final a calculated parameter) |
    `transmissibility.<axis>@<f>`."""
    kind, _, variable = column.partition(".")
    if kind not in KINDS or not variable:
        check.error(where, f"{what} {column!r} must be final.<FMU output>, peak.<FMU output> or "
                    "transmissibility.<axis>@<frequency in Hz>")
        return None
    if kind == "transmissibility":
        return _transmissibility(check, where, column, variables, what)
    if kind == "peak" and f"peak.{variable}" in variables \
            and variables[f"peak.{variable}"].causality == "output":
        return Output(column, kind, variable, f"peak.{variable}", False)
    v = _variable(check, where, variable, variables, fmu,
                  ("output", "calculatedParameter") if kind == "final" else ("output",))
    if v is None:
        return None
    if kind == "peak" and v.type != "Real":
        check.error(where, f"{what} {column!r}: {variable} is {v.type}; a peak needs a Real output")
        return None
    if v.type not in ("Real", "Integer", "Enumeration", "Boolean"):
        check.error(where, f"{what} {column!r}: {variable} is {v.type}; bumper-study keeps numbers")
        return None
    return Output(column, kind, variable, variable, kind == "peak")


def _transmissibility(check, where, column: str, variables, what: str) -> Output | None:
    try:
        request = vibration.parse(column)
    except ValueError as e:
        check.error(where, f"{what} {e}")
        return None
    if request is None:
        check.error(where, f"{what} {column!r} must be transmissibility.<axis>@<frequency in Hz>, "
                    f"axis one of {', '.join(vibration.PATHS)}, e.g. \"transmissibility.z@25\"")
        return None
    missing = [n for n in vibration.PATHS[request.axis] if n not in variables]
    if missing:
        check.error(where, f"{what} {column!r}: the FMU has no {' or '.join(missing)}")
        return None
    source = vibration.PATHS[request.axis][1]
    return Output(column, "transmissibility", column.partition(".")[2], source, False)


# --- [optimize] ---------------------------------------------------------------------------

#: How an objective or a constraint reduces an output over the scenarios of one design.
AGGREGATES = ("max", "mean", "min")
#: algorithm -> (library, number of objectives it takes)
ALGORITHMS = {"tpe": ("optuna", 1), "nsga2": ("pymoo", 2)}


@dataclass(frozen=True)
class DesignVariable:
    """An FMU parameter the optimizer chooses, in [low, high], sampled on a linear or a log
    scale; integer for an Integer (or Enumeration) parameter."""

    name: str
    low: float
    high: float
    log: bool
    integer: bool


@dataclass(frozen=True)
class Aggregate:
    """`how:column`: the max, mean or min over the design's scenarios of a kept output."""

    text: str
    how: str
    column: str

    def of(self, values) -> float:
        v = np.asarray(values, dtype=float)
        return float({"max": np.max, "mean": np.mean, "min": np.min}[self.how](v))


@dataclass(frozen=True)
class Constraint:
    """`how:column <= bound` or `>= bound`; `violation` <= 0 when it holds."""

    text: str
    aggregate: Aggregate
    op: str
    bound: float
    line: int | None = None

    def violation(self, value: float) -> float:
        return value - self.bound if self.op == "<=" else self.bound - value


@dataclass(frozen=True)
class Optimization:
    algorithm: str
    evaluations: int
    seed: int
    objectives: tuple
    constraints: tuple
    variables: dict
    #: designs asked at once (each its scenarios, all in parallel), told together
    batch: int
    #: NSGA-II's population
    population: int


def _aggregate(check, where, text, outputs: dict, variables, fmu, what: str) -> Aggregate | None:
    how, sep, column = text.partition(":")
    if not sep and text.strip().startswith("transmissibility."):
        how, sep, column = "max", ":", text  # the same in every scenario: any aggregate is it
    if not sep or how not in AGGREGATES:
        check.error(where, f"{what} {text!r} must be aggregate:output with aggregate one of "
                    f"{', '.join(AGGREGATES)} (over the scenarios), e.g. \"max:peak.stroke\"")
        return None
    column = column.strip()
    kind = column.partition(".")[0]
    if kind not in KINDS and column in variables:
        column = f"final.{column}"  # an FMU output or calculated parameter by its own name: its final value
    if column not in outputs:
        o = _output(check, where, column, variables, fmu, what=f"{what} {text!r}:")
        if o is None:
            return None
        outputs[column] = o
    return Aggregate(f"{how}:{column}", how, column)


#: a constraint: aggregate:output <= number | >= number
_CONSTRAINT = re.compile(r"^\s*([^<>=\s]+)\s*(<=|>=)\s*(\S+)\s*$")


def _output_range(o: Output, variables) -> tuple[float, float]:
    """The values an output can take by construction: its variable's declared min / max;
    a peak (a largest |V|) is >= 0; a Boolean is 0 or 1."""
    if o.kind == "transmissibility":
        return 0.0, math.inf
    v = variables[o.source]
    if v.type == "Boolean":
        return 0.0, 1.0
    low = -math.inf if v.min is None else v.min
    high = math.inf if v.max is None else v.max
    if o.kind == "peak" and o.tracked:  # the tool's own max |V|
        high = max(abs(low), abs(high))
        low = 0.0
    if o.kind == "peak" and not o.tracked:
        low = max(low, 0.0)
    return low, high


def _infeasible(check, where, constraints: list[Constraint], outputs: dict, variables) -> None:
    """Constraints that no design can meet, whatever the FMU computes: outside what the output
    can take, or contradicting each other (min <= mean <= max over the scenarios)."""
    order = {"min": 0, "mean": 1, "max": 2}
    by_column: dict = {}
    for c in constraints:
        by_column.setdefault(c.aggregate.column, []).append(c)
    for column, group in by_column.items():
        low, high = _output_range(outputs[column], variables)
        bounds = {how: [low, high, [], []] for how in AGGREGATES}  # low, high, their constraints
        for c in group:
            b = bounds[c.aggregate.how]
            if c.op == "<=" and c.bound < b[1]:
                b[1] = c.bound
                b[3] = [c]
            elif c.op == ">=" and c.bound > b[0]:
                b[0] = c.bound
                b[2] = [c]
        # min <= mean <= max: a lower bound holds for every larger aggregate, an upper bound for
        # every smaller one.
        for how in AGGREGATES:
            lo = max((bounds[a][0], bounds[a][2]) for a in AGGREGATES if order[a] <= order[how])
            hi = min((bounds[a][1], bounds[a][3]) for a in AGGREGATES if order[a] >= order[how])
            if lo[0] > hi[0]:
                culprits = lo[1] + hi[1]
                lines = ", ".join(f"line {c.line}" for c in culprits if c.line)
                text = " and ".join(repr(c.text) for c in culprits)
                if len(culprits) > 1:
                    reason = f"{text} cannot both hold ({how}:{column} >= {lo[0]:g} and <= {hi[0]:g})"
                else:
                    reason = (f"{text} cannot hold: {column} lies in [{low:g}, {high:g}] by construction "
                              "(its declared range; a peak is a largest |value|, >= 0)")
                line = culprits[-1].line if culprits else None
                prefix = f"{check.path}:{line}" if line else f"{check.path}:?"
                check.problems.append(f"{prefix}: infeasible by construction: {reason}"
                                      + (f" ({lines})" if len(culprits) > 1 and lines else ""))
                break


def _optimize(check, opt, variables, fmu, fixed: dict, outputs: dict) -> Optimization | None:
    at = ("optimize",)
    if not isinstance(opt, dict):
        check.error(at, "[optimize] must be a table")
        return None
    check.keys(at, opt, {"algorithm", "evaluations", "seed", "objective", "constraints", "variables",
                         "batch", "population"}, ("algorithm", "evaluations", "objective", "variables"))
    ok = True
    algorithm = opt.get("algorithm", "tpe")
    if algorithm not in ALGORITHMS:
        check.error(at + ("algorithm",), f"algorithm must be one of "
                    + ", ".join(f"{a!r} ({lib}, {n} objective{'s' if n > 1 else ''})"
                                for a, (lib, n) in ALGORITHMS.items()) + f", got {algorithm!r}")
        ok = False
    evaluations = opt.get("evaluations", 1)
    if isinstance(evaluations, bool) or not isinstance(evaluations, int) or evaluations < 1:
        check.error(at + ("evaluations",), f"evaluations (designs to run) must be a positive integer, "
                    f"got {evaluations!r}")
        ok = False
    seed = opt.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        check.error(at + ("seed",), f"seed must be a non-negative integer, got {seed!r}")
        ok = False
    batch = opt.get("batch", 4)
    if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
        check.error(at + ("batch",), f"batch (designs asked at once) must be a positive integer, got {batch!r}")
        ok = False
    population = opt.get("population", 20)
    if isinstance(population, bool) or not isinstance(population, int) or population < 4:
        check.error(at + ("population",), f"population (NSGA-II) must be an integer >= 4, got {population!r}")
        ok = False

    objectives = []
    raw = opt.get("objective", [])
    if isinstance(raw, str):
        raw = [raw]
    if not isinstance(raw, list) or not raw or not all(isinstance(x, str) for x in raw) or len(raw) > 2:
        check.error(at + ("objective",), "objective must be one or two \"aggregate:output\" strings "
                    f"(minimized), e.g. [\"max:peak.load.a.z\"], got {raw!r}")
        ok = False
        raw = []
    for text in raw:
        a = _aggregate(check, (check.item_line(at + ("objective",), text),), text, outputs, variables,
                       fmu, "objective")
        if a is None:
            ok = False
        elif a.text in [o.text for o in objectives]:
            check.error((check.item_line(at + ("objective",), text),), f"objective {text!r} is given twice")
            ok = False
        else:
            objectives.append(a)
    if algorithm in ALGORITHMS and raw and len(raw) != ALGORITHMS[algorithm][1]:
        lib, n = ALGORITHMS[algorithm]
        check.error(at + ("objective",), f"algorithm {algorithm!r} ({lib}) takes {n} objective"
                    f"{'s' if n > 1 else ''}, got {len(raw)}: use "
                    + ("\"nsga2\" for two (a Pareto front)" if n == 1 else "\"tpe\" for one"))
        ok = False

    constraints = []
    raw = opt.get("constraints", [])
    if not isinstance(raw, list) or not all(isinstance(x, str) for x in raw):
        check.error(at + ("constraints",), "constraints must be a list of \"aggregate:output <= number\" "
                    f"or \">= number\" strings, got {raw!r}")
        ok = False
        raw = []
    for text in raw:
        line = check.item_line(at + ("constraints",), text)
        m = _CONSTRAINT.match(text)
        bound = None
        if m:
            try:
                bound = float(m.group(3))
            except ValueError:
                bound = None
        if not m or bound is None or not math.isfinite(bound):
            check.error((line,), f"constraint {text!r} must be \"aggregate:output <= number\" or "
                        "\"aggregate:output >= number\", e.g. \"max:peak.stroke <= 0.02\"")
            ok = False
            continue
        a = _aggregate(check, (line,), m.group(1), outputs, variables, fmu, "constraint")
        if a is None:
            ok = False
            continue
        constraints.append(Constraint(f"{a.text} {m.group(2)} {m.group(3)}", a, m.group(2), bound, line))
    if ok:
        _infeasible(check, at, constraints, outputs, variables)

    design = {}
    table = opt.get("variables", {})
    if not isinstance(table, dict) or ("variables" in opt and not table):
        check.error(at + ("variables",), "[optimize.variables] needs at least one design variable: "
                    "\"strut.k\" = { low = 1e4, high = 3e5, scale = \"log\" }")
        table = {}
        ok = False
    for name, spec in table.items():
        where = at + ("variables", name)
        if name in fixed:
            check.error(where, f"{name} is both fixed in [parameters] and a design variable")
            ok = False
            continue
        v = _variable(check, where, name, variables, fmu, ("parameter",))
        if v is None:
            ok = False
            continue
        d = _design_variable(check, where, v, spec)
        if d is None:
            ok = False
            continue
        design[name] = d
    if not ok:
        return None
    return Optimization(algorithm, evaluations, seed, tuple(objectives), tuple(constraints), design,
                        batch, population)


def _design_variable(check, where, v: Variable, spec) -> DesignVariable | None:
    name = v.name
    if not isinstance(spec, dict):
        check.error(where, f"{name}: expected {{ low = ..., high = ..., scale = \"linear\" | \"log\" }}, "
                    f"got {spec!r}")
        return None
    check.keys(where, spec, {"low", "high", "scale"}, ("low", "high"))
    if not {"low", "high"} <= set(spec):
        return None
    low, high, scale = spec["low"], spec["high"], spec.get("scale", "linear")
    integer = v.type in ("Integer", "Enumeration")
    if v.type not in ("Real", "Integer", "Enumeration"):
        check.error(where, f"{name} is {v.type}: a design variable is a Real or an Integer parameter")
        return None
    if not (_number(low) and _number(high)):
        check.error(where, f"{name}: low and high must be numbers, got {low!r}, {high!r}")
        return None
    if integer and not (isinstance(low, int) and isinstance(high, int)):
        check.error(where, f"{name} is {v.type}: low and high must be integers, got {low!r}, {high!r}")
        return None
    if scale not in ("linear", "log"):
        check.error(where, f"{name}: scale must be \"linear\" or \"log\", got {scale!r}")
        return None
    if not low < high:
        check.error(where, f"{name}: empty bounds: low = {low!r} must be below high = {high!r}")
        return None
    if scale == "log" and low <= 0:
        check.error(where, f"{name}: a log scale needs low > 0, got {low!r}")
        return None
    before = len(check.problems)
    _in_range(check, where, v, float(low), " (low)")
    _in_range(check, where, v, float(high), " (high)")
    if len(check.problems) > before:
        return None
    return DesignVariable(name, float(low), float(high), scale == "log", integer)




def load_study(path: str | os.PathLike) -> Study:
    """Reads and checks a study file; raises StudyError listing every problem with its line."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise StudyError([f"{path}: cannot read the study file: {e.strerror}"]) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise StudyError([f"{path}: not valid TOML: {e}"]) from None
    check = _Checker(path, LineIndex(text))
    check.keys((), data, {"study", "parameters", "grid", "monte_carlo", "scenario", "outputs", "report",
                          "optimize"},
               ("study", "scenario", "outputs"))
    study_dir = path.resolve().parent
    head = data.get("study", {})
    if not isinstance(head, dict):
        raise StudyError([f"{path}: [study] must be a table"])
    check.keys(("study",), head, {"name", "fmu", "stop_time", "step", "input", "batch"}, ("stop_time", "step"))

    # The FMU first: every name is checked against it.
    if "fmu" in head:
        fmu = Path(head["fmu"]) if isinstance(head["fmu"], str) else None
        if fmu is None:
            check.error(("study", "fmu"), f"fmu must be a path, got {head['fmu']!r}")
            raise StudyError(check.problems)
        fmu = fmu if fmu.is_absolute() else study_dir / fmu
        if not fmu.is_file():
            check.error(("study", "fmu"), f"FMU {str(fmu)!r} does not exist")
            raise StudyError(check.problems)
    else:
        fmu = find_default_fmu(study_dir)
        if fmu is None:
            check.error(("study",), f"no fmu given and no {DEFAULT_FMU} found from here or the study's "
                        "folder upwards (build it with `cargo xtask fmu`, or set [study] fmu)")
            raise StudyError(check.problems)
    try:
        variables, guid, identifier, interpolates, fmi_version = read_variables(fmu, with_version=True)
    except Exception as e:  # a broken FMU is a study problem, reported as such
        check.error(("study",), f"cannot read {fmu}: {e}")
        raise StudyError(check.problems)

    stop_time, step = head.get("stop_time"), head.get("step")
    times_ok = check.positive(("study", "stop_time"), stop_time, "stop_time [s]") if "stop_time" in head else False
    times_ok = (check.positive(("study", "step"), step, "step (the communication step) [s]")
                if "step" in head else False) and times_ok
    if times_ok:
        steps = stop_time / step
        if step > stop_time:
            check.error(("study", "step"), f"step = {step!r} s is longer than stop_time = {stop_time!r} s")
        elif abs(steps - round(steps)) > 1e-9 * steps:
            check.error(("study", "step"), f"stop_time = {stop_time!r} s is not a whole number of steps "
                        f"of {step!r} s ({steps:.6g})")
    interpolation = head.get("input", "linear")
    if interpolation not in ("linear", "hold"):
        check.error(("study", "input"), f"input must be \"linear\" (straight lines between the "
                    f"communication points, as input derivatives) or \"hold\", got {interpolation!r}")
    elif interpolation == "linear" and not interpolates:
        check.error(("study", "input") if "input" in head else ("study",),
                    f"input = \"linear\" (the default) needs an FMU that can interpolate inputs; "
                    + (f"{fmu.name} is FMI 3.0, whose co-simulation has no input derivatives"
                       if fmi_version == "3.0" else f"{fmu.name} cannot (canInterpolateInputs=false)")
                    + ": set [study] input = \"hold\"")
    batch = head.get("batch")
    if batch is not None and (isinstance(batch, bool) or not isinstance(batch, int) or batch < 1):
        check.error(("study", "batch"), f"batch (cases per Dask task) must be a positive integer, got {batch!r}")
    name = head.get("name", path.stem)
    if not isinstance(name, str):
        check.error(("study", "name"), f"name must be a string, got {name!r}")

    fixed = {}
    params = data.get("parameters", {})
    if not isinstance(params, dict):
        check.error(("parameters",), "[parameters] must be a table of FMU parameter = value")
        params = {}
    for key, value in params.items():
        v = _variable(check, ("parameters", key), key, variables, fmu, ("parameter",))
        if v is not None:
            value = _parameter_value(check, ("parameters", key), v, value)
            if value is not None:
                fixed[key] = value

    def varied_variable(where, key):
        if key == SCALE:
            return None
        if key in fixed:
            check.error(where, f"{key} is both fixed in [parameters] and varied")
        return _variable(check, where, key, variables, fmu, ("parameter",))

    design, grid, vary, n, seed = "single", {}, {}, 1, None
    if "grid" in data and "monte_carlo" in data:
        check.error(("monte_carlo",), "a study is a [grid] or a [monte_carlo], not both")
    elif "grid" in data:
        design = "grid"
        if not isinstance(data["grid"], dict) or not data["grid"]:
            check.error(("grid",), "[grid] needs at least one varied parameter")
        else:
            for key, spec in data["grid"].items():
                v = varied_variable(("grid", key), key)
                if v is None and key != SCALE:
                    continue
                values = _grid_values(check, ("grid", key), v, spec)
                if values is not None:
                    grid[key] = values
    elif "monte_carlo" in data:
        design = "monte_carlo"
        mc = data["monte_carlo"]
        check.keys(("monte_carlo",), mc, {"n", "seed", "vary"}, ("n", "seed", "vary"))
        n, seed = mc.get("n", 1), mc.get("seed", 0)
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            check.error(("monte_carlo", "n"), f"n (the number of draws) must be a positive integer, got {n!r}")
            n = 1
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            check.error(("monte_carlo", "seed"), f"seed must be a non-negative integer, got {seed!r}")
            seed = 0
        table = mc.get("vary", {})
        if not isinstance(table, dict) or ("vary" in mc and not table):
            check.error(("monte_carlo", "vary"), "[monte_carlo.vary] needs at least one varied parameter")
            table = {}
        for key, spec in table.items():
            v = varied_variable(("monte_carlo", "vary", key), key)
            if v is None and key != SCALE:
                continue
            d = _distribution(check, ("monte_carlo", "vary", key), v, spec)
            if d is not None:
                vary[key] = d

    scenarios = []
    raw = data.get("scenario", [])
    if not isinstance(raw, list) or not raw:
        check.error(("scenario",), "the study needs at least one [[scenario]]")
        raw = []
    for i, spec in enumerate(raw):
        s = _scenario(check, ("scenario", i), spec, study_dir, variables, fmu,
                      (float(step), float(stop_time)) if times_ok else None)
        if s is None:
            continue
        if s.name in [t.name for t in scenarios]:
            check.error(("scenario", i, "name"), f"scenario name {s.name!r} is used twice")
        scenarios.append(s)

    out = data.get("outputs", {})
    outputs = []
    if isinstance(out, dict):
        check.keys(("outputs",), out, {"keep"}, ("keep",))
        if "keep" in out:
            outputs = _outputs(check, ("outputs", "keep"), out["keep"], variables, fmu)
    else:
        check.error(("outputs",), "[outputs] must be a table with keep = [...]")

    optimize = None
    if "optimize" in data:
        if design != "single":
            check.error(("optimize",), f"[optimize] chooses its own designs: a study with it has no "
                        f"[{'grid' if design == 'grid' else 'monte_carlo'}]")
        else:
            kept = {o.column: o for o in outputs}
            optimize = _optimize(check, data["optimize"], variables, fmu, fixed, kept)
            if optimize is not None:
                design = "optimize"
                outputs = list(kept.values())  # the kept ones, then those the objectives name

    limits = {}
    rep = data.get("report", {})
    if isinstance(rep, dict):
        check.keys(("report",), rep, {"limits"})
        for column, limit in (rep.get("limits") or {}).items():
            if column not in [o.column for o in outputs]:
                check.error(("report", "limits", column), f"limit on {column!r}, which is not a kept output")
            elif not _number(limit):
                check.error(("report", "limits", column), f"limit on {column!r} must be a number, got {limit!r}")
            else:
                limits[column] = float(limit)

    if fmi_version == "3.0":
        for o in outputs:
            if o.kind == "transmissibility":
                check.error(("outputs",), f"{o.column}: the transmissibility is read from an FMI 2 "
                            "FMU's model exchange; give the FMI 2 FMU")
    if check.problems:
        raise StudyError(check.problems)
    study = Study(path=path, name=name, fmu=fmu, stop_time=float(stop_time), step=float(step),
                  input=interpolation, batch=batch, fixed=fixed, design=design, grid=grid, n=n,
                  seed=seed, vary=vary, scenarios=scenarios, outputs=outputs, limits=limits,
                  optimize=optimize, variables=variables, guid=guid, model_identifier=identifier,
                  fmi_version=fmi_version)
    study.fingerprint = fingerprint(study)
    return study


def fingerprint(study: Study) -> str:
    """SHA-256 over what decides the cases and their results: the FMU's bytes, the settings,
    the parameters, the design, the scenarios (records by content) and the outputs."""
    h = hashlib.sha256()
    h.update(study.fmu.read_bytes())
    content = {
        "stop_time": study.stop_time, "step": study.step, "input": study.input,
        "fixed": study.fixed, "design": study.design,
        "grid": {k: [float(x) for x in v] for k, v in study.grid.items()},
        "n": study.n, "seed": study.seed,
        "vary": {k: [d.kind, d.args] for k, d in study.vary.items()},
        "scenarios": [[s.name, s.kind, {k: v for k, v in s.settings.items() if k != "file"}]
                      for s in study.scenarios],
        "outputs": [o.column for o in study.outputs],
    }
    if study.optimize is not None:
        # Not the evaluations: a finished optimization continues on the same rows when given more.
        o = study.optimize
        content["optimize"] = {
            "algorithm": o.algorithm, "seed": o.seed, "batch": o.batch, "population": o.population,
            "objectives": [a.text for a in o.objectives], "constraints": [c.text for c in o.constraints],
            "variables": {k: [d.low, d.high, d.log, d.integer] for k, d in o.variables.items()},
        }
    h.update(json.dumps(content, sort_keys=True, default=float).encode())
    for s in study.scenarios:
        if s.record is not None:
            h.update(json.dumps(s.record[0]).encode())
            h.update(np.ascontiguousarray(s.record[1]).tobytes())
    return h.hexdigest()
