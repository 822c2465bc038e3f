"""Running a study on Dask: a LocalCluster by default, or the scheduler at an address.

The client sends each worker the FMU's bytes and the study's plan (value references, scenario
inputs: records included as numbers) in a worker plugin, so a worker needs no file of the
client's: it writes the FMU into its own local directory, unzips it, and keeps one
instantiated FMU per worker thread for the whole study (`CaseRunner`). A worker that joins
later, or one the nanny restarts, gets the plugin too.

Cases go out in batches (one Dask task runs `batch` cases one after the other), at most a few
batches per worker thread in flight; rows are appended to the Parquet store as batches finish.
Dask reruns the batch of a lost worker elsewhere; the client takes each batch's result once
and the store keeps each case_id once, so every case appears exactly once.
"""

from __future__ import annotations

import math
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

from .cases import make_cases
from .progress import Progress
from .results import ResultStore
from .runner import CaseRunner, extract_fmu, failed_row, make_plan
from .spec import Study

try:
    from distributed import WorkerPlugin
except ImportError:  # pragma: no cover - distributed is a dependency
    WorkerPlugin = object


class StudyPlugin(WorkerPlugin):
    """Carries the FMU and the plan to every worker; one CaseRunner per worker thread."""

    def __init__(self, name: str, fmu_name: str, fmu_bytes: bytes, plan):
        self.name = name
        self.fmu_name = fmu_name
        self.fmu_bytes = fmu_bytes
        self.plan = plan

    def setup(self, worker=None):
        base = getattr(worker, "local_directory", None) or tempfile.gettempdir()
        self.folder = Path(tempfile.mkdtemp(prefix=f"{self.name}-", dir=base))
        fmu = self.folder / self.fmu_name
        fmu.write_bytes(self.fmu_bytes)
        self.unzip_dir = extract_fmu(str(fmu), str(self.folder / "unzipped"))
        self.local = threading.local()
        self.runners = []

    def runner(self) -> tuple[CaseRunner, threading.Lock]:
        """This thread's FMU and the lock held while it runs a batch."""
        entry = getattr(self.local, "entry", None)
        if entry is None:
            runner = CaseRunner(self.unzip_dir, self.plan,
                                instance_name=f"{self.name}-{threading.get_ident()}")
            entry = (runner, threading.Lock())
            self.local.entry = entry
            self.runners.append(entry)
        return entry

    def teardown(self, worker=None):
        """Frees the FMUs once their batches end (a cancelled task still runs to its end);
        one still busy after a few seconds is left to the process's exit, never freed under
        a running case."""
        for runner, lock in getattr(self, "runners", []):
            if lock.acquire(timeout=5):
                runner.close()
                runner.closed = True
                lock.release()


def run_batch(plugin_name: str, cases: list) -> list[dict]:
    """A Dask task: runs (case_id, scenario, varied values) cases on this worker's FMU."""
    from distributed import get_worker

    runner, lock = get_worker().plugins[plugin_name].runner()
    with lock:
        if getattr(runner, "closed", False):
            raise RuntimeError("the study's plugin was removed from this worker")
        return [runner.run(*case) for case in cases]


def _batch_size(study: Study, missing: int, threads: int) -> int:
    if study.batch:
        return study.batch
    # About 8 batches per thread over the study (load balance, frequent rows), at most 64
    # cases per task (a task's few ms of Dask overhead stays small against its cases).
    return max(1, min(64, math.ceil(missing / (8 * max(threads, 1)))))


def run_study(study: Study, out: str | os.PathLike, scheduler: str | None = None,
              workers: int | None = None, progress: bool = True, report: bool = True,
              log=None) -> dict:
    """Runs the study's missing cases into `out` and writes the report when all are there.

    Returns {"total", "before", "ran", "interrupted", "out"}. Raises KeyboardInterrupt after
    keeping every finished row when interrupted (Ctrl-C)."""
    if study.design == "optimize":
        raise ValueError(f"{study.path} has an [optimize] table: run it with optimize_study "
                         "(bumper-study optimize)")
    log = log or (lambda text: print(text, file=sys.stderr, flush=True))
    cases = make_cases(study)
    total = cases.total
    store = ResultStore(out, study, total)
    missing = store.missing(total)
    before = total - len(missing)
    log(f"bumper-study: {study.name}: {total} cases ({len(study.scenarios)} scenarios), "
        f"{before} already in {out}, {len(missing)} to run")
    result = {"total": total, "before": before, "ran": 0, "interrupted": False, "out": str(out)}
    if missing:
        result["ran"] = _run_on_dask(study, cases, store, missing, scheduler, workers, progress, log)
    if report and len(store.done) == total:
        from .report import write_report

        path = write_report(out, study)
        log(f"bumper-study: wrote {path}")
    return result


def _start_client(scheduler, workers, log):
    from distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler, timeout="30s")
        return client, None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=":0", silence_logs=40)
    return Client(cluster), cluster


def _run_on_dask(study, cases, store, missing, scheduler, workers, progress, log) -> int:
    from distributed import as_completed

    client, cluster = _start_client(scheduler, workers, log)
    ran = 0
    futures = []
    plugin_name = f"bumper-study-{study.fingerprint[:16]}"
    try:
        log(f"bumper-study: Dask scheduler {client.scheduler.address}, dashboard "
            f"{client.dashboard_link}")
        client.wait_for_workers(1, timeout=60)
        threads = sum(client.nthreads().values())
        plan = make_plan(study)
        client.register_plugin(StudyPlugin(plugin_name, study.fmu.name, study.fmu.read_bytes(), plan),
                               name=plugin_name)
        size = _batch_size(study, len(missing), threads)
        batches = [missing[i:i + size] for i in range(0, len(missing), size)]
        log(f"bumper-study: {len(client.nthreads())} workers, {threads} threads, "
            f"{len(batches)} tasks of up to {size} cases")
        bar = Progress(len(missing), enabled=progress)
        window = max(8, 4 * threads)
        pending = iter(batches)

        in_flight = {}

        def submit(batch):
            key = f"{plugin_name}-{batch[0]}-{len(batch)}"
            in_flight[key] = batch
            return client.submit(run_batch, plugin_name, [cases.case(i) for i in batch],
                                 key=key, pure=False)

        queue = as_completed()
        for batch in [b for _, b in zip(range(window), pending)]:
            future = submit(batch)
            futures.append(future)
            queue.add(future)
        for future in queue:
            batch = in_flight.pop(future.key)
            try:
                rows = future.result()
            except Exception as error:
                if future.status != "error":
                    raise  # cancelled or lost with the scheduler: stop, resume later
                if len(batch) > 1:
                    # A task that killed its workers (KilledWorker) or raised: its cases again,
                    # one per task, so that only the guilty one becomes an Error row.
                    for case_id in batch:
                        nxt = submit([case_id])
                        futures.append(nxt)
                        queue.add(nxt)
                    futures.remove(future)
                    continue
                rows = [failed_row(plan, cases.case(batch[0]),
                                   f"the task running this case failed on the cluster: "
                                   f"{type(error).__name__}: {error}")]
            store.add(rows)
            ran += len(rows)
            bar.update(len(rows))
            futures.remove(future)
            future.release()
            batch = next(pending, None)
            if batch is not None:
                nxt = submit(batch)
                futures.append(nxt)
                queue.add(nxt)
        store.flush()
        bar.close()
        return ran
    except BaseException:
        store.flush()
        log(f"\nbumper-study: stopped; {len(store.done)} cases kept in {store.out} "
            "(run the same command again to compute the rest)")
        raise
    finally:
        _shutdown(client, cluster, futures, plugin_name)


def _shutdown(client, cluster, futures, plugin_name=None) -> None:
    """Cancels what is in flight, takes the plugin off a shared cluster, and closes quickly
    (Ctrl-C must stop within seconds)."""
    try:
        if futures:
            client.cancel(futures, force=True)
    except Exception:
        pass
    if plugin_name is not None and cluster is None:
        try:
            client.unregister_worker_plugin(plugin_name)
        except Exception:
            pass
    try:
        client.close(timeout=5)
    except Exception:
        pass
    if cluster is not None:
        try:
            cluster.close(timeout=5)
        except Exception:
            pass
