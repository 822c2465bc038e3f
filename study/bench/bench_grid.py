"""Benchmark: the 4,800-case default grid of `cargo xtask sweep` as a study (examples/kc_grid.toml).

    python study/bench/bench_grid.py [--serial-cases 480] [--skip-one]

Measures, on this machine:

1. in one process, on one FMU instance (`CaseRunner`), `--serial-cases` cases spread over the
   grid: each case's wall time and the part of it spent inside fmi2DoStep (the FMU's own
   computing: the integration at solver.step and its running peaks); the rest is the per-case
   overhead of the tool (fmi2Reset, parameters, initialization, the Python loop over the pulse's
   communication points, the outputs);
2. the whole study on a LocalCluster of 1 worker, then of 2 workers (one thread each): wall time
   of run_study (cluster start, FMU shipping, all cases, Parquet; no report), the run phase alone
   (first task submitted to last row written), cases per second, and the parallel efficiency
   rate(2) / (2 rate(1)); plus the per-case overhead of Dask: run-phase wall x workers / cases
   minus the cases' own mean wall time.

Prints a Markdown table for BENCHMARKS.md. The load average is printed too: on a shared machine
the figures are only as quiet as the machine was.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from bumper_study import load_study, make_cases, make_plan, run_study  # noqa: E402
from bumper_study.runner import CaseRunner, extract_fmu  # noqa: E402

STUDY = HERE.parent / "examples" / "kc_grid.toml"


def serial_profile(study, n: int) -> dict:
    cases = make_cases(study)
    ids = np.linspace(0, cases.total - 1, n).astype(int)
    with tempfile.TemporaryDirectory() as tmp:
        runner = CaseRunner(extract_fmu(str(study.fmu), tmp), make_plan(study))
        inner = runner._f["fmi2DoStep"]
        spent = [0.0]

        def timed(*args):
            t = time.perf_counter()
            status = inner(*args)
            spent[0] += time.perf_counter() - t
            return status

        runner._f["fmi2DoStep"] = timed
        walls, fmu = [], []
        for i in ids:
            spent[0] = 0.0
            row = runner.run(*cases.case(i))
            walls.append(row["wall_s"])
            fmu.append(spent[0])
        runner.close()
    walls, fmu = np.array(walls), np.array(fmu)
    return {"cases": n, "wall_ms": 1e3 * walls.mean(), "fmu_ms": 1e3 * fmu.mean(),
            "overhead_ms": 1e3 * (walls - fmu).mean()}


def _cpu_seconds() -> float:
    import psutil

    t = psutil.Process().cpu_times()
    return t.user + t.system


def cluster_run(study, workers: int) -> dict:
    """The study on a LocalCluster of `workers` processes. The cluster is started here (as
    run_study would) so that the workers' CPU time can be read before and after."""
    from distributed import Client, LocalCluster

    out = Path(tempfile.mkdtemp(prefix=f"bench-{workers}w-"))
    marks = {}

    def log(text: str) -> None:
        if "tasks of up to" in text:
            marks["submit"] = time.perf_counter()

    started = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=":0", silence_logs=40)
    client = Client(cluster)
    cpu_before = sum(client.run(_cpu_seconds).values())
    run_study(study, out, scheduler=cluster.scheduler_address, progress=False, report=False, log=log)
    ended = time.perf_counter()
    cpu = sum(client.run(_cpu_seconds).values()) - cpu_before
    client.close()
    cluster.close()
    from bumper_study import read_results

    table = read_results(out)
    case_wall = float(np.mean(table.column("wall_s").to_numpy()))
    shutil.rmtree(out, ignore_errors=True)
    run_phase = ended - marks["submit"]
    n = table.num_rows
    return {"workers": workers, "cases": n, "wall_s": ended - started, "run_s": run_phase,
            "rate": n / run_phase, "case_ms": 1e3 * case_wall, "cpu_ms": 1e3 * cpu / n,
            "dask_overhead_ms": 1e3 * (run_phase * workers / n - case_wall)}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--serial-cases", type=int, default=480)
    parser.add_argument("--skip-one", action="store_true", help="only the 2-worker cluster")
    args = parser.parse_args()
    study = load_study(STUDY)
    print(f"{STUDY.name}: {make_cases(study).total} cases, FMU {study.fmu}; "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    s = serial_profile(study, args.serial_cases)
    print(f"serial, one FMU instance, {s['cases']} cases: {s['wall_ms']:.2f} ms per case, of which "
          f"{s['fmu_ms']:.2f} ms in fmi2DoStep and {s['overhead_ms']:.2f} ms tool overhead")
    runs = [] if args.skip_one else [cluster_run(study, 1)]
    runs.append(cluster_run(study, 2))
    print(f"load average after: {os.getloadavg()[0]:.1f}")
    print()
    print("| LocalCluster | cases | wall, cluster start to last row | run phase | cases/s | "
          "case's own wall | Dask overhead per case | workers' CPU per case |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in runs:
        print(f"| {r['workers']} worker{'s' if r['workers'] > 1 else ''} | {r['cases']} | "
              f"{r['wall_s']:.1f} s | {r['run_s']:.1f} s | {r['rate']:.0f} | {r['case_ms']:.2f} ms | "
              f"{r['dask_overhead_ms']:.2f} ms | {r['cpu_ms']:.2f} ms |")
    if len(runs) == 2:
        one, two = runs
        print(f"\nparallel efficiency rate(2) / (2 rate(1)) = {two['rate'] / (2 * one['rate']):.2f}; "
              f"by CPU time per case (what idle cores would give) {one['cpu_ms'] / two['cpu_ms']:.2f}")


if __name__ == "__main__":
    main()

