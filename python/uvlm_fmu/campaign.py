"""``python -m uvlm_fmu.campaign FILE --out DIR [--scheduler ADDRESS | --local N]``.

Runs every run of a campaign file (see :mod:`uvlm_fmu.spec`) as one Dask task, each calling the
project's ``uvlm-fmu`` binary on a worker in its own folder ``DIR/runs/<run_id>/`` (see
:mod:`uvlm_fmu.runner`), and collects the summary rows into ``DIR/results.parquet``,
``DIR/results.csv`` and a plot ``DIR/plot.png`` of the headline figure against the varied
parameters.

- ``--local N`` (default 2) starts a LocalCluster of N single-threaded worker processes;
  ``--scheduler ADDRESS`` connects to a running Dask scheduler whose workers share DIR's
  filesystem and have this package and the binary installed.
- A rerun with the same file and DIR skips the runs whose row says ``ok``.
- A task whose worker dies is rescheduled by Dask (up to the scheduler's
  ``distributed.scheduler.allowed-failures``); an exception in the task itself is retried twice.

Exit status: 0 when every run is ok, else the number of failed runs (at most 124); 125 for a
campaign that cannot start (one line on stderr, before any run); 130 when interrupted.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import shutil
import signal
import sys
import threading
import time
import warnings
from pathlib import Path

from .runner import RunTask, execute, read_row
from .spec import Campaign, CampaignError, load_campaign

EXIT_BAD_INPUT = 125
EXIT_INTERRUPTED = 130
MAX_FAILED_EXIT = 124
TASK_RETRIES = 2
ALLOWED_WORKER_DEATHS = 3


class SetupError(Exception):
    """Something other than the campaign file that stops the campaign before any run."""


def find_binary(explicit: str | None = None) -> str:
    """The ``uvlm-fmu`` binary: ``explicit``, else ``$UVLM_FMU_BINARY``, else this repository's
    ``target/release/uvlm-fmu``, else ``uvlm-fmu`` on the PATH; as an absolute path."""
    candidates = [explicit, os.environ.get("UVLM_FMU_BINARY")]
    repo_binary = Path(__file__).resolve().parents[2] / "target" / "release" / "uvlm-fmu"
    for candidate in candidates:
        if candidate:
            path = Path(candidate).resolve()
            if not (path.is_file() and os.access(path, os.X_OK)):
                raise SetupError(f"uvlm-fmu binary {path} does not exist or is not executable")
            return str(path)
    if repo_binary.is_file():
        return str(repo_binary)
    found = shutil.which("uvlm-fmu")
    if found is None:
        raise SetupError("no uvlm-fmu binary: build it (cargo build --release), give --binary or set UVLM_FMU_BINARY")
    return str(Path(found).resolve())


def plan(campaign: Campaign, out: Path, binary: str) -> tuple[list[RunTask], list[dict]]:
    """The tasks still to run and the rows of the runs already done (status ok) in ``out``."""
    todo, done = [], []
    for run in campaign.runs:
        folder = (out / "runs" / run.run_id).resolve()
        row = read_row(folder)
        if row is not None and row.get("status") == "ok":
            done.append(row)
            continue
        todo.append(
            RunTask(
                run_id=run.run_id,
                index=run.index,
                parameters=run.parameters,
                label=run.label,
                base=campaign.base,
                binary=binary,
                folder=folder,
                threads=campaign.threads,
                timeout_s=campaign.timeout_s,
            )
        )
    return todo, done


def _check_workers(client, binary: str) -> int:
    """Every worker can import this package and execute the binary; the number of workers."""

    def probe(path=binary):
        import uvlm_fmu  # noqa: F401  (the tasks need it on the worker)

        return os.access(path, os.X_OK)

    if not client.scheduler_info()["workers"]:
        # A batch system's workers start when their jobs do.
        print("waiting for the first Dask worker to join the scheduler", flush=True)
        client.wait_for_workers(1)
    try:
        answers = client.run(probe)
    except Exception as e:  # noqa: BLE001  (whatever the worker raised, as one line)
        raise SetupError(f"the Dask workers cannot run campaign tasks: {type(e).__name__}: {e}") from None
    missing = [w for w, ok in answers.items() if not ok]
    if missing:
        raise SetupError(f"worker {missing[0]} cannot execute {binary} (is the filesystem shared?)")
    return len(answers)


def _failed_row(task: RunTask, error: BaseException) -> dict:
    """The row of a task Dask gave up on (its worker kept dying, or it raised every retry)."""
    from distributed import KilledWorker

    if isinstance(error, KilledWorker):
        message = f"its worker died every time it ran, too often for the scheduler (KilledWorker: {error})"
    else:
        message = f"{type(error).__name__}: {error}"
    return {
        "run_id": task.run_id,
        "index": task.index,
        **task.parameters,
        "label": task.label,
        "status": "failed",
        "error": message,
        **{f: None for f in task.base.figures()},
    }


def _describe(row: dict, figure: str | None) -> str:
    if row["status"] != "ok":
        return f"failed: {row['error']}"
    value = row.get(figure)
    shown = f"{value:.6g}" if isinstance(value, float) else str(value)
    return f"ok, {figure} = {shown} ({row.get('wall_s', math.nan):.1f} s)"


def execute_all(campaign: Campaign, tasks: list[RunTask], client, progress_bar: bool) -> list[dict]:
    """Submit ``tasks`` to ``client`` and return their rows as they complete.

    On KeyboardInterrupt the remaining tasks are cancelled and the interrupt is re-raised; the
    rows already returned stay in their run folders.
    """
    from distributed import as_completed, progress

    futures = {
        client.submit(execute, task, key=f"uvlm-run-{task.run_id}", retries=TASK_RETRIES, pure=False): task
        for task in tasks
    }
    bar = None
    if progress_bar:
        bar = threading.Thread(target=progress, args=(list(futures),), kwargs={"multi": False}, daemon=True)
        bar.start()
    rows = []
    try:
        for future in as_completed(futures):
            task = futures[future]
            if future.status == "finished":
                row = future.result()
            else:
                row = _failed_row(task, future.exception())
            # Once its row is here, the result need not outlive its worker: released, a lost
            # result is not recomputed.
            future.release()
            rows.append(row)
            if not progress_bar:
                print(f"[{len(rows):>{len(str(len(tasks)))}}/{len(tasks)}] {task.run_id} {_describe(row, campaign.plot_y)}", flush=True)
    except KeyboardInterrupt:
        client.cancel(list(futures), force=True)
        raise
    if bar is not None:
        bar.join(timeout=10)  # it ends with the last task; then the client may close
        for row in rows:
            if row["status"] != "ok":
                print(f"{row['run_id']} {_describe(row, campaign.plot_y)}")
    return rows


def collect(campaign: Campaign, out: Path, rows: list[dict]):
    """The campaign's table (one row per run, campaign order) from ``rows`` and the run folders.

    A run's row is the one this session's task returned (a Dask failure's included), else the
    one in its folder (an earlier session's); a run with neither is left out. Index and label
    are the campaign file's.
    """
    import pandas as pd

    given = {r["run_id"]: r for r in rows}
    table = []
    for run in campaign.runs:
        row = given.get(run.run_id) or read_row(out / "runs" / run.run_id)
        if row is not None:
            # The campaign file names the run now: its label and place may have changed since.
            table.append({**row, "index": run.index, "label": run.label})
    frame = pd.DataFrame(table)
    if not frame.empty:
        frame = frame.sort_values("index", kind="stable").reset_index(drop=True)
    return frame


def write_results(campaign: Campaign, out: Path, frame) -> list[Path]:
    """Write the table as Parquet and CSV and the plot; return the paths written."""
    parquet, table_csv = out / "results.parquet", out / "results.csv"
    frame.to_parquet(parquet, index=False)
    frame.to_csv(table_csv, index=False)
    written = [parquet, table_csv]
    plot = plot_headline(campaign, frame, out / "plot.png")
    if plot is not None:
        written.append(plot)
    return written


def plot_headline(campaign: Campaign, frame, path: Path) -> Path | None:
    """Plot the headline figure against the plot's x parameter, one line per combination of the
    other varied parameters (named by its label where the campaign gives one); None if no run
    has a finite value to plot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    x, y = campaign.plot_x, campaign.plot_y
    if frame.empty or y not in frame:
        return None
    ok = frame[(frame["status"] == "ok")].copy()
    ok[y] = pd.to_numeric(ok[y], errors="coerce")
    ok = ok[ok[y].notna()]
    if ok.empty:
        return None
    others = [p for p in campaign.varied if p != x and frame[p].nunique(dropna=False) > 1]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    groups = ok.groupby(others, sort=False, dropna=False) if others else [((), ok)]
    for key, group in groups:
        key = key if isinstance(key, tuple) else (key,)
        labels = group["label"].dropna().unique() if "label" in group else []
        name = labels[0] if len(labels) == 1 else ", ".join(f"{p} = {v:g}" if isinstance(v, float) else f"{p} = {v}" for p, v in zip(others, key))
        group = group.sort_values(x)
        ax.plot(group[x], group[y], marker="o", label=name or None)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(campaign.name)
    ax.grid(True, alpha=0.3)
    if others:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _connect(args):
    """A Client on the given scheduler or on a new LocalCluster; (client, cluster or None)."""
    import dask
    from distributed import Client, LocalCluster

    dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_WORKER_DEATHS})
    if args.scheduler:
        try:
            return Client(args.scheduler, timeout=f"{args.connect_timeout}s"), None
        except (OSError, TimeoutError, ValueError) as e:
            raise SetupError(f"cannot reach the Dask scheduler at {args.scheduler}: {e}".splitlines()[0]) from None
    # Two LocalClusters on one machine both ask for the scheduler's HTTP port; the second takes
    # another one, which is worth no warning here.
    warnings.filterwarnings("ignore", message="Port .* is already in use")
    # Ctrl-C in a terminal signals the whole process group: the workers start with SIGINT
    # ignored, so that only this process stops them (cancelling their runs, closing the cluster).
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(
            n_workers=args.local,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
    finally:
        signal.signal(signal.SIGINT, previous)
    return Client(cluster), cluster


def _interrupt(signum, frame):
    """The handler of SIGINT and SIGTERM: stop the campaign by KeyboardInterrupt, with logging
    off first. The interrupt may land inside Dask's own waiting, whose clean-up callbacks can then
    fail in its event-loop thread; their tracebacks, logged by Tornado, would bury the one line
    that says how to resume."""
    logging.disable(logging.CRITICAL)
    raise KeyboardInterrupt


class _ArgumentParser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _ArgumentParser(
        prog="python -m uvlm_fmu.campaign",
        description="Run a campaign of uvlm-fmu runs on a Dask cluster and collect their summary rows.",
    )
    parser.add_argument("file", type=Path, help="campaign file (TOML)")
    parser.add_argument("--out", type=Path, required=True, help="output folder (one folder per run, the table, the plot)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="address of a running Dask scheduler (tcp://host:8786)")
    where.add_argument("--local", type=int, metavar="N", default=2, help="start a LocalCluster of N worker processes (default 2)")
    parser.add_argument("--binary", help="the uvlm-fmu binary (default: $UVLM_FMU_BINARY, this repository's release build, PATH)")
    parser.add_argument("--connect-timeout", type=float, default=10.0, metavar="S", help="seconds to wait for --scheduler (default 10)")
    return parser


def main(argv: list[str] | None = None) -> int:
    """The command; returns its exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    prog = parser.prog
    if args.local < 1:
        parser.error(f"--local must be at least 1, not {args.local}")
    try:
        campaign = load_campaign(args.file)
        binary = find_binary(args.binary)
        if args.out.exists() and not args.out.is_dir():
            raise SetupError(f"--out {args.out} exists and is not a folder")
        todo, done = plan(campaign, args.out, binary)
        client, cluster = _connect(args) if todo else (None, None)
    except (CampaignError, SetupError) as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    args.out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(campaign.path, args.out / "campaign.toml")

    # Ctrl-C, the SLURM time limit and `kill` (SIGTERM) all stop the same way.
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
    interrupted = False
    rows = []
    start = time.perf_counter()
    try:
        if todo:
            workers = _check_workers(client, binary)
            print(
                f"{campaign.name}: {len(campaign.runs)} runs, {len(done)} already done, "
                f"running {len(todo)} on {workers} worker{'s' if workers != 1 else ''} ({client.scheduler.address})",
                flush=True,
            )
            rows = execute_all(campaign, todo, client, progress_bar=sys.stdout.isatty())
        else:
            print(f"{campaign.name}: all {len(campaign.runs)} runs already done", flush=True)
    except SetupError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    wall = time.perf_counter() - start

    frame = collect(campaign, args.out, rows)
    paths = write_results(campaign, args.out, frame)
    ok = int((frame["status"] == "ok").sum()) if not frame.empty else 0
    failed = int((frame["status"] == "failed").sum()) if not frame.empty else 0
    print(f"{ok} ok, {failed} failed, {len(campaign.runs) - ok - failed} not run, {wall:.1f} s; wrote {', '.join(map(str, paths))}")
    if interrupted:
        print(f"{prog}: interrupted: rerun the same command to finish the remaining runs", file=sys.stderr)
        return EXIT_INTERRUPTED
    if failed:
        print(f"{prog}: {failed} of {len(campaign.runs)} runs failed", file=sys.stderr)
    return min(failed, MAX_FAILED_EXIT)


if __name__ == "__main__":
    sys.exit(main())
