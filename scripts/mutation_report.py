"""Helpers of scripts/mutation.sh over a cosmic-ray session (run with cosmic-ray's own Python).

    mutation_report.py keep SESSION REGEX    skip every pending mutant whose operator does not match
    mutation_report.py pending SESSION       print the number of mutants still to run
    mutation_report.py retry SESSION         make the survivors of SESSION pending again
    mutation_report.py report SESSION REPO   score per module and each survivor with its source line
"""
import collections
import re
import sys
from pathlib import Path

from cosmic_ray.work_db import WorkDB, use_db
from cosmic_ray.work_item import TestOutcome, WorkerOutcome, WorkResult


def keep(session, pattern):
    wanted = re.compile(pattern)
    with use_db(session, WorkDB.Mode.open) as db:
        skipped = [item.job_id for item in db.pending_work_items
                   if not all(wanted.match(m.operator_name) for m in item.mutations)]
        db.set_multiple_results(skipped, WorkResult(worker_outcome=WorkerOutcome.SKIPPED,
                                                    output="operator not in this run"))


def retry(session):
    """Forget the results of the mutants that survived, so that `cosmic-ray exec` runs them again."""
    from cosmic_ray.work_db import WorkResultStorage
    with use_db(session, WorkDB.Mode.open) as db:
        survived = [item.job_id for item, result in db.completed_work_items
                    if result.test_outcome == TestOutcome.SURVIVED]
        with db._session_maker.begin() as s:
            s.query(WorkResultStorage).filter(WorkResultStorage.job_id.in_(survived)).delete(synchronize_session=False)
    print(f"{len(survived)} survivors to run again")


def pending(session):
    with use_db(session, WorkDB.Mode.open) as db:
        print(len(db.pending_work_items))


def report(session, repo):
    """First line: 'mutation score S % (K killed of N run, M survived)'; then per module; then
    each survivor as 'path:line operator | source line'."""
    runs = collections.defaultdict(lambda: [0, 0])            # module -> [killed, survived]
    survivors = []
    with use_db(session, WorkDB.Mode.open) as db:
        done = db.completed_work_items
        not_run = len(db.pending_work_items)
    for item, result in done:
        if result.worker_outcome == WorkerOutcome.SKIPPED or not item.mutations:
            continue
        m = item.mutations[0]
        counts = runs[str(m.module_path)]
        if result.test_outcome == TestOutcome.SURVIVED:
            counts[1] += 1
            line = (Path(repo) / m.module_path).read_text().splitlines()[m.start_pos[0] - 1].strip()
            survivors.append((str(m.module_path), m.start_pos[0], m.start_pos[1], m.operator_name.split("/")[-1], line))
        else:
            counts[0] += 1
    killed = sum(k for k, _ in runs.values())
    survived = sum(s for _, s in runs.values())
    total = killed + survived
    score = 100.0 * killed / total if total else float("nan")
    print(f"mutation score {score:.1f} % ({killed} killed of {total} run, {survived} survived"
          + (f", {not_run} not run" if not_run else "") + ")")
    for module, (k, s) in sorted(runs.items()):
        print(f"  {module}: {k} killed, {s} survived")
    print("survivors (path:line:column operator | line):")
    for path, line, col, op, text in sorted(survivors):
        print(f"  {path}:{line}:{col} {op} | {text}")


if __name__ == "__main__":
    command, *args = sys.argv[1:]
    {"keep": keep, "pending": pending, "retry": retry, "report": report}[command](*args)
