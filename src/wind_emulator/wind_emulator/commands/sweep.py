"""`wind-emulator sweep STUDY.yaml --out DIR [--workers N | --scheduler ADDRESS | --serial]
[--restart] [--no-progress]`: every case of a study (docs/studies.md), offline, on Dask; one table
(DIR/<name>.csv, DIR/<name>.parquet) and its plots; a stopped study resumes from DIR."""
import pathlib
import sys

from grid_bus.schema import ConfigError

PROG = "wind-emulator sweep"


def add_arguments(p):
    p.add_argument("study", type=pathlib.Path, help="study YAML file (config/studies/*.yaml)")
    p.add_argument("--out", type=pathlib.Path, required=True,
                   help="directory of the results (cases.jsonl, the table, the plots); run again with the same "
                        "directory to resume a stopped study")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="worker processes of the local Dask cluster (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="a running Dask scheduler (tcp://HOST:8786) whose workers run the cases (docs/studies.md)")
    where.add_argument("--serial", action="store_true", help="run the cases one after the other in this process")
    p.add_argument("--restart", action="store_true", help="discard the results already in --out and run every case")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args) -> int:
    from wind_emulator.studies.study import load_study
    from wind_emulator.studies.sweep import run_study
    if args.workers is not None and args.workers < 1:
        print(f"{PROG}: error: --workers {args.workers}: must be at least 1", file=sys.stderr)
        return 2
    try:
        study = load_study(args.study)
        n = len(study.points())
        where = ("in this process" if args.serial else f"on the Dask scheduler {args.scheduler}" if args.scheduler
                 else f"on a local Dask cluster of {args.workers or 'one worker per core'}"
                      f"{' workers' if args.workers else ''}")
        print(f"sweep {study.data.name}: {n} case(s) of {study.base.data.name} ({', '.join(study.data.compute)}), "
              f"{where} -> {args.out}", flush=True)
        result = run_study(study, args.out, scheduler=args.scheduler, workers=args.workers, serial=args.serial,
                           progress=not args.no_progress, restart=args.restart)
    except ConfigError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 1
    statuses = {}
    for r in result.rows:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    print(f"{len(result.rows)} case(s), {result.ran} run now: "
          + ", ".join(f"{k} {v}" for k, v in sorted(statuses.items())))
    print(f"table: {result.table_csv}, {result.table_parquet}")
    for png in result.plots:
        print(f"plot: {png}")
    return 1 if statuses.get("error") else 0
