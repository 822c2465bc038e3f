"""`bumper-study optimize`: the designs an optimizer asks for, each run over every scenario on Dask.

A study file with an `[optimize]` table (see docs/studies.md) names design variables (FMU
parameters with bounds), one or two objectives and constraints, each an aggregate (max, mean,
min over the scenarios) of a kept output. The loop is a batched ask/tell:

1. the optimizer asks for a round of designs (`batch` of them for TPE, a generation of
   `population` for NSGA-II);
2. every (design, scenario) case of the round is one Dask task, all in flight together, on the
   same worker plugin and FMU instances as `run` (`cluster.StudyPlugin`, `cluster.run_batch`);
3. each case is a Parquet row as in `run` (plus its `design` number) as soon as it ends;
4. the round's objectives and constraint violations are told to the optimizer.

Design d's scenario s is case d * S + s. The paper's design (the FMU's start values of the
design variables) runs too, as design -1 (cases -S .. -1), for the report's comparison; it is
not told to the optimizer.

Resume (no flag): the optimizers are seeded and told in ask order, so running the same file
again asks the same designs in the same order; a case already in OUT is taken from there
(its design values checked equal bit for bit), not computed again. Ctrl-C keeps every finished
row. Raising `evaluations` continues a finished optimization on the same rows.

Algorithms: "tpe", optuna's TPESampler (multivariate, constant liar for the batch; constraints
set on each trial with Trial.set_constraint: a design is feasible when every violation is <= 0); "nsga2",
pymoo's NSGA-II (constraints as g <= 0), over the variables scaled to [0, 1] (log10 for a log
scale), integer variables rounded.
"""

from __future__ import annotations

import json
import math
import os
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .progress import Progress
from .results import ResultStore, read_results
from .runner import failed_row, make_plan
from .spec import Study

#: What a failed design (a scenario that did not run to its end) is told, and its violation.
FAILED = 1e30


@dataclass
class Design:
    number: int
    values: dict  # name -> value (int for an integer variable)
    objectives: list | None = None  # None: failed
    violations: list | None = None
    handle: object = None  # the optimizer's own (an optuna trial, an index into pymoo's population)

    @property
    def failed(self) -> bool:
        return self.objectives is None

    @property
    def feasible(self) -> bool:
        return not self.failed and all(v <= 0 for v in self.violations)


# --- the optimizers ---------------------------------------------------------------------------


class _TPE:
    """optuna's TPE sampler, one objective, ask/tell."""

    def __init__(self, study: Study):
        import optuna
        from optuna.distributions import FloatDistribution, IntDistribution

        opt = study.optimize
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
        # Constraints: each trial's violations set with Trial.set_constraint before its tell
        # (optuna 5's way; feasible when all are <= 0).
        self.sampler = optuna.samplers.TPESampler(seed=opt.seed, multivariate=True, constant_liar=True)
        self.study = optuna.create_study(direction="minimize", sampler=self.sampler)
        self.distributions = {
            d.name: (IntDistribution(int(d.low), int(d.high), log=d.log) if d.integer
                     else FloatDistribution(d.low, d.high, log=d.log))
            for d in opt.variables.values()}
        self.names = list(opt.variables)
        self.round = opt.batch
        self.constraints = [c.text for c in opt.constraints]

    def ask(self, n: int) -> list[tuple[dict, object]]:
        out = []
        for _ in range(n):
            trial = self.study.ask(self.distributions)
            out.append(({k: trial.params[k] for k in self.names}, trial))
        return out

    def tell(self, designs: list[Design]) -> None:
        from optuna.trial import TrialState

        for d in designs:
            violations = [FAILED] * len(self.constraints) if d.failed else d.violations
            for key, value in zip(self.constraints, violations):
                d.handle.set_constraint(key, float(value))
            if d.failed:
                self.study.tell(d.handle, state=TrialState.FAIL)
            else:
                self.study.tell(d.handle, d.objectives[0])


class _NSGA2:
    """pymoo's NSGA-II, two objectives, ask/tell over x in [0, 1]^n."""

    def __init__(self, study: Study):
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.core.problem import Problem

        opt = study.optimize
        self.variables = list(opt.variables.values())
        n = len(self.variables)
        self.problem = Problem(n_var=n, n_obj=len(opt.objectives), n_ieq_constr=len(opt.constraints),
                               xl=np.zeros(n), xu=np.ones(n))
        self.algorithm = NSGA2(pop_size=opt.population)
        self.algorithm.setup(self.problem, termination=("n_gen", 10**9), seed=opt.seed, verbose=False)
        self.round = opt.population
        self.population = None

    def _decode(self, x: np.ndarray) -> dict:
        values = {}
        for d, u in zip(self.variables, x):
            u = min(max(float(u), 0.0), 1.0)
            if d.log:
                v = math.exp(math.log(d.low) + u * (math.log(d.high) - math.log(d.low)))
            else:
                v = d.low + u * (d.high - d.low)
            values[d.name] = int(min(max(round(v), d.low), d.high)) if d.integer else v
        return values

    def ask(self, n: int) -> list[tuple[dict, object]]:
        self.population = self.algorithm.ask()
        x = self.population.get("X")
        return [(self._decode(x[i]), i) for i in range(min(n, len(x)))]

    def tell(self, designs: list[Design]) -> None:
        from pymoo.core.evaluator import Evaluator
        from pymoo.problems.static import StaticProblem

        if len(designs) < len(self.population):
            return  # the budget ended inside this generation: nothing more to ask
        f = np.array([[FAILED] * self.problem.n_obj if d.failed else d.objectives for d in designs])
        kw = {"F": f}
        if self.problem.n_ieq_constr:
            kw["G"] = np.array([[FAILED] * self.problem.n_ieq_constr if d.failed else d.violations
                                for d in designs])
        Evaluator().eval(StaticProblem(self.problem, **kw), self.population)
        self.algorithm.tell(infills=self.population)


def make_optimizer(study: Study):
    return {"tpe": _TPE, "nsga2": _NSGA2}[study.optimize.algorithm](study)


# --- evaluation -------------------------------------------------------------------------------


def paper_design(study: Study) -> dict:
    """The FMU's start values of the design variables: the paper's struts."""
    out = {}
    for name, d in study.optimize.variables.items():
        start = study.variables[name].start
        out[name] = int(start) if d.integer else float(start)
    return out


def score(study: Study, rows: list[dict]) -> tuple[list | None, list | None]:
    """(objectives, constraint violations) of one design from its rows, one per scenario;
    (None, None) when a scenario did not run to its end."""
    if any(r["status"] not in ("OK", "Warning") for r in rows):
        return None, None
    opt = study.optimize

    def column(name):
        return [float(r[name]) for r in rows]

    objectives = [a.of(column(a.column)) for a in opt.objectives]
    violations = [c.violation(c.aggregate.of(column(c.aggregate.column))) for c in opt.constraints]
    return objectives, violations


class _Evaluator:
    """Runs rounds of designs on the cluster, each (design, scenario) a task; reuses the rows
    already in the store."""

    def __init__(self, study, store, cached, client, plugin_name, plan, bar):
        self.study, self.store, self.cached = study, store, cached
        self.client, self.plugin_name, self.plan, self.bar = client, plugin_name, plan, bar
        self.n_scenarios = len(study.scenarios)
        self.futures = []
        self.reused = 0
        self.ran = 0

    def case(self, design: Design, scenario: int) -> tuple:
        return (design.number * self.n_scenarios + scenario, scenario,
                tuple(design.values[k] for k in self.study.varied))

    def rows(self, designs: list[Design]) -> dict:
        """{case_id: row} of every case of the designs."""
        from distributed import as_completed

        from .cluster import run_batch

        rows, todo = {}, []
        for d in designs:
            for s in range(self.n_scenarios):
                case = self.case(d, s)
                row = self.cached.get(case[0])
                if row is not None:
                    for name in self.study.varied:
                        if np.float64(row[name]).tobytes() != np.float64(d.values[name]).tobytes():
                            raise RuntimeError(
                                f"{self.store.out} holds case {case[0]} (design {d.number}) with "
                                f"{name} = {row[name]!r}, but the optimizer now asks {d.values[name]!r}: "
                                "these rows do not replay (another library version?); give another "
                                "--out, or remove that folder to start again")
                    rows[case[0]] = row
                    self.reused += 1
                else:
                    todo.append(case)
        if not todo:
            return rows
        keys = {}
        for case in todo:
            future = self.client.submit(run_batch, self.plugin_name, [case], pure=False,
                                        key=f"{self.plugin_name}-{case[0]}")
            keys[future.key] = case
            self.futures.append(future)
        for future in as_completed(list(self.futures)):
            case = keys[future.key]
            try:
                (row,) = future.result()
            except Exception as error:
                if future.status != "error":
                    raise  # cancelled or lost with the scheduler: stop, resume later
                row = failed_row(self.plan, case, f"the task running this case failed on the cluster: "
                                 f"{type(error).__name__}: {error}")
            row["design"] = case[0] // self.n_scenarios
            rows[case[0]] = row
            self.store.add([row])
            self.ran += 1
            self.futures.remove(future)
            future.release()
        return rows

    def evaluate(self, designs: list[Design]) -> None:
        rows = self.rows(designs)
        for d in designs:
            d.objectives, d.violations = score(
                self.study, [rows[self.case(d, s)[0]] for s in range(self.n_scenarios)])
        self.bar.update(sum(1 for d in designs if d.number >= 0))


def optimize_study(study: Study, out: str | os.PathLike, scheduler: str | None = None,
                   workers: int | None = None, progress: bool = True, report: bool = True,
                   log=None) -> dict:
    """Runs the optimization of `study` into `out`; returns {"designs", "reused", "ran", "best",
    "out"} ("best": best.json's or pareto.json's content). Raises KeyboardInterrupt after keeping
    every finished row when interrupted (Ctrl-C)."""
    from .cluster import StudyPlugin, _shutdown, _start_client

    log = log or (lambda text: print(text, file=sys.stderr, flush=True))
    opt = study.optimize
    n_scenarios = len(study.scenarios)
    store = ResultStore(out, study, opt.evaluations * n_scenarios)
    cached = {}
    if store.done:
        cached = {r["case_id"]: r for r in read_results(out).to_pylist()}
    log(f"bumper-study: {study.name}: optimize ({opt.algorithm}), {opt.evaluations} designs x "
        f"{n_scenarios} scenarios, {len(cached)} cases already in {out}")
    client, cluster = _start_client(scheduler, workers, log)
    plugin_name = f"bumper-study-{study.fingerprint[:16]}"
    evaluator = None
    designs: list[Design] = []
    try:
        log(f"bumper-study: Dask scheduler {client.scheduler.address}, dashboard {client.dashboard_link}")
        client.wait_for_workers(1, timeout=60)
        plan = make_plan(study)
        client.register_plugin(StudyPlugin(plugin_name, study.fmu.name, study.fmu.read_bytes(), plan),
                               name=plugin_name)
        bar = Progress(opt.evaluations, enabled=progress)
        evaluator = _Evaluator(study, store, cached, client, plugin_name, plan, bar)
        optimizer = make_optimizer(study)
        reference = Design(-1, paper_design(study))
        first = True
        while len(designs) < opt.evaluations:
            n = min(optimizer.round, opt.evaluations - len(designs))
            asked = [Design(len(designs) + i, values, handle=handle)
                     for i, (values, handle) in enumerate(optimizer.ask(n))]
            evaluator.evaluate(asked + ([reference] if first else []))
            first = False
            optimizer.tell(asked)
            designs.extend(asked)
        store.flush()
        bar.close()
    except BaseException:
        store.flush()
        log(f"\nbumper-study: stopped; {len(store.done)} cases kept in {store.out} "
            "(run the same command again to continue: finished cases are not run again)")
        raise
    finally:
        _shutdown(client, cluster, evaluator.futures if evaluator else [], plugin_name)
    best = write_best(out, study, designs)
    log(f"bumper-study: {len(designs)} designs, {evaluator.ran} cases run, {evaluator.reused} reused "
        f"from {out}")
    if report:
        from .optimize_report import write_optimize_report

        path = write_optimize_report(out, study, designs, reference)
        log(f"bumper-study: wrote {path}")
    return {"designs": len(designs), "reused": evaluator.reused, "ran": evaluator.ran, "best": best,
            "out": str(out), "history": designs, "reference": reference}


def _entry(d: Design) -> dict:
    return {"variables": dict(d.values), "objective": None if d.failed else list(d.objectives),
            "feasible": d.feasible, "design": d.number}


def best_design(designs: list[Design]) -> Design | None:
    """The feasible design of lowest objective; with none feasible, the one that ran of least
    total violation."""
    feasible = [d for d in designs if d.feasible]
    if feasible:
        return min(feasible, key=lambda d: (d.objectives[0], d.number))
    ran = [d for d in designs if not d.failed]
    if ran:
        return min(ran, key=lambda d: (sum(max(v, 0.0) for v in d.violations), d.number))
    return None


def pareto_front(designs: list[Design]) -> list[Design]:
    """The feasible designs no other feasible design dominates (all objectives <=, one <),
    by objective 1; with none feasible, empty."""
    pool = [d for d in designs if d.feasible]
    front = []
    for d in pool:
        f = np.asarray(d.objectives)
        if not any(np.all(np.asarray(e.objectives) <= f) and np.any(np.asarray(e.objectives) < f)
                   for e in pool):
            front.append(d)
    # one entry per distinct point (an optimizer may ask the same design twice)
    unique, seen = [], set()
    for d in sorted(front, key=lambda d: (d.objectives, d.number)):
        key = tuple(d.objectives)
        if key not in seen:
            seen.add(key)
            unique.append(d)
    return unique


def write_best(out, study: Study, designs: list[Design]):
    out = Path(out)
    if len(study.optimize.objectives) == 1:
        best = best_design(designs)
        content = _entry(best) if best else {"variables": {}, "objective": [], "feasible": False}
        (out / "best.json").write_text(json.dumps(content, indent=2) + "\n")
    else:
        content = [_entry(d) for d in pareto_front(designs)]
        (out / "pareto.json").write_text(json.dumps(content, indent=2) + "\n")
    return content
