"""Running a study (`wind-emulator sweep`, docs/studies.md): its cases on Dask (dask.distributed:
a local cluster, one single-threaded worker process per core, or a running cluster given by its
scheduler's address) or one after the other in this process; the rows in one table.

Every finished case is appended at once to OUT/cases.jsonl (one JSON line: the case's key,
number, values and columns), after a first line naming the study's digest. A study stopped
(Ctrl-C, a killed client) and run again with the same OUT reruns only the cases not in it; OUT
holding another study's (or an edited study's) lines is refused, unless `restart`. The cases go
to the cluster in batches of consecutive cases (`batches`: about TASKS_PER_WORKER tasks per worker),
each kept when it finishes. A worker that dies is replaced by its nanny, and the scheduler runs
its batches again elsewhere: no case is lost. The table (OUT/<name>.csv and OUT/<name>.parquet,
pyarrow) is written from the journal when every case is done, rows in case order; then the plots.
"""
import csv
import dataclasses
import functools
import json
import os
import pathlib
import sys
import tempfile
import time

from grid_bus.schema import ConfigError
from wind_emulator.simulator import simulate
from wind_emulator.studies.metrics import case_row
from wind_emulator.studies.study import Study, study_digest

JOURNAL = "cases.jsonl"
#: times a batch is run again after an unexpected error in it (a dead worker's batches are run again
#: by the scheduler itself, up to distributed's allowed-failures, 3 by default)
CASE_RETRIES = 3
#: Dask tasks per worker a study is cut into (batches of consecutive cases), and the largest batch:
#: 200 example-1 cases of 20 ms each took 3.1 s one case a task on 2 workers
TASKS_PER_WORKER, MAX_BATCH = 8, 16


@dataclasses.dataclass
class SweepResult:
    columns: list                    # column names, in table order
    rows: list                       # one dict per case, in case order
    table_csv: pathlib.Path
    table_parquet: pathlib.Path
    plots: list                      # PNG paths
    ran: int                         # cases run now (the others came from the journal)
    cases_s: float                   # wall time from the first case sent to the last row [s] (a cluster's start apart)


def run_case(scenario, compute, signals, cct, band) -> dict:
    """One case's row (wind_emulator.studies.metrics.case_row); what a worker runs. An error of the
    case itself (a run that cannot be solved) is its row's status 'error', not the study's end.
    Its BLAS calls run on one thread (threadpoolctl), so that a row is the same bit for bit in any
    process: the last bits of a fitted mode (the matrix pencil's SVD) depend on the BLAS thread
    count, which differs between a worker (one thread) and a client process (one per core)."""
    try:
        with _blas_controller().limit(limits=1, user_api="blas"):
            return case_row(scenario, compute, signals, cct, band)
    except (RuntimeError, ValueError, ArithmeticError) as err:
        return {"status": "error", "cause": f"{type(err).__name__}: {err}"}


@functools.cache
def _blas_controller():
    """This process's threadpoolctl controller, made once: making one scans the process's loaded
    libraries (1.3 ms, as much as a short case's run)."""
    from threadpoolctl import ThreadpoolController
    return ThreadpoolController()


def _journal(out: pathlib.Path, digest: str, restart: bool) -> dict:
    """The rows already in out's journal, by case key; a journal of another digest is refused."""
    path = out / JOURNAL
    if restart or not path.exists():
        path.write_text(json.dumps({"study_digest": digest}) + "\n")
        return {}
    lines = path.read_text().splitlines()
    head = json.loads(lines[0]) if lines else {}
    if head.get("study_digest") != digest:
        raise ConfigError(f"{out}: holds the results of another study, or of this one before an edit (digest "
                          f"{head.get('study_digest')} here, {digest} now): give another --out, or --restart to "
                          "discard them")
    done = {}
    for line in lines[1:]:
        try:
            item = json.loads(line)
        except json.JSONDecodeError:         # a line cut short by a killed client: that case runs again
            continue
        done[item["key"]] = item
    return done


def run_study(study: Study, out_dir, scheduler: str | None = None, workers: int | None = None, serial=False,
              progress=True, restart=False, on_row=None) -> SweepResult:
    """Run every case of `study` not yet in out_dir's journal (module docstring); scheduler: a
    Dask scheduler's address (else a local cluster of `workers` processes, default one per
    core); serial: in this process, no Dask. on_row(done, total) after each case."""
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    done = _journal(out, study_digest(study), restart)
    with tempfile.TemporaryDirectory(prefix="sweep_") as tmp:
        cases = study.cases(tmp)
    todo = [c for c in cases if c.key not in done]
    d = study.data
    cct = dataclasses.asdict(d.cct)
    args = lambda c: (c.scenario, d.compute, d.signals, cct, d.settling_band)
    bar = _progress(len(cases), len(cases) - len(todo), d.name, progress)
    not_stable = [sum(i["row"].get("status") != "finished" for i in done.values())]   # counted once, then kept up
    with (out / JOURNAL).open("a") as journal:
        def keep(case, row):
            item = dict(key=case.key, case=case.index, values=case.values, row=row)
            journal.write(json.dumps(item, default=str) + "\n")
            journal.flush()
            done[case.key] = item
            bar.update(1)
            if row.get("status") != "finished":
                not_stable[0] += 1
                bar.set_postfix_str(f"{not_stable[0]} not stable")
            if on_row:
                on_row(len(done), len(cases))
        try:
            if serial or not todo:
                t0 = time.perf_counter()
                for c in todo:
                    keep(c, run_case(*args(c)))
                cases_s = time.perf_counter() - t0
            else:
                cases_s = _on_dask(todo, args, keep, scheduler, workers)
        finally:
            bar.close()
    rows = [dict(case=c.index, **c.values, **done[c.key]["row"]) for c in cases]
    columns = list(dict.fromkeys(k for r in rows for k in r))
    csv_path, parquet_path = write_table(out / d.name, columns, rows)
    from wind_emulator.studies.plots import study_plots
    plots = study_plots(study, columns, rows, out)
    return SweepResult(columns, rows, csv_path, parquet_path, plots, len(todo), cases_s)


def _progress(total, initial, name, enabled):
    from tqdm import tqdm
    return tqdm(total=total, initial=initial, unit="case", desc=name, file=sys.stderr, disable=not enabled,
                dynamic_ncols=True)


def _warm(scenario):
    """Load the compiled kernels in this worker: a run of a few steps of the study's scenario."""
    simulate(scenario, duration_s=0.05)


def run_cases(batch) -> list:
    """The rows of a batch of cases (each the arguments of run_case): one Dask task, so that a case
    of a few milliseconds does not pay a task's overhead alone."""
    return [run_case(*a) for a in batch]


def batches(todo: list, n_workers: int) -> list:
    """todo in consecutive batches, about TASKS_PER_WORKER per worker and at most MAX_BATCH cases each."""
    size = max(1, min(MAX_BATCH, len(todo) // max(1, TASKS_PER_WORKER * n_workers)))
    return [todo[i:i + size] for i in range(0, len(todo), size)]


def _on_dask(todo, args, keep, scheduler, workers) -> float:
    """The cases on a Dask cluster (a running one at `scheduler`, else a local one), in batches
    (`batches`), kept as each batch finishes; the wall time from the first case sent to the last
    kept [s]."""
    import logging
    from dask.distributed import Client, LocalCluster, as_completed
    if scheduler:
        cluster, client = None, Client(scheduler, timeout="30s")
    else:
        cluster = LocalCluster(n_workers=workers or len(os.sched_getaffinity(0)), threads_per_worker=1,
                               processes=True, dashboard_address=None, silence_logs=logging.ERROR,
                               env={"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"})
        client = Client(cluster)
    try:
        client.wait_for_workers(1, timeout=60)
        n_workers = len(client.scheduler_info()["workers"])
        client.run(_warm, todo[0].scenario)       # each worker loads the compiled kernels (about 0.4 s) first
        t0 = time.perf_counter()
        by_future = {}
        for batch in batches(todo, n_workers):
            key = f"cases-{batch[0].index}-{batch[-1].index}-{batch[0].key}"
            by_future[client.submit(run_cases, [args(c) for c in batch], key=key, retries=CASE_RETRIES,
                                    pure=False)] = batch
        for future in as_completed(list(by_future)):
            for case, row in zip(by_future[future], future.result()):
                keep(case, row)
        return time.perf_counter() - t0
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def write_table(stem: pathlib.Path, columns: list, rows: list):
    """The rows as STEM.csv and STEM.parquet (one row per case, the columns in order); their paths."""
    csv_path, parquet_path = stem.with_suffix(".csv"), stem.with_suffix(".parquet")
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, restval="")
        w.writeheader()
        w.writerows(rows)
    import pyarrow as pa
    import pyarrow.parquet as pq
    table = {}
    for col in columns:
        values = [r.get(col) for r in rows]
        numbers = [v for v in values if v is not None]
        if numbers and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in numbers):
            kind = pa.int64() if all(isinstance(v, int) for v in numbers) and None not in values else pa.float64()
            table[col] = pa.array([float("nan") if v is None and kind == pa.float64() else v for v in values], kind)
        else:
            table[col] = pa.array([None if v is None else str(v) for v in values], pa.string())
    pq.write_table(pa.table(table), parquet_path)
    return csv_path, parquet_path
