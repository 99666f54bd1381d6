"""One run of a campaign, as a Dask task executes it on a worker.

The run's folder ``DIR/runs/<run_id>/`` holds:

- ``system.ssd`` or ``case.json``: the base with the run's values written in;
- ``output/``: what the command wrote (histories, tables, plots), emptied at each attempt;
- ``stdout.txt``, ``stderr.txt``: the command's output streams;
- ``attempts.log``: one line per attempt (host, process, start time), kept across attempts, so a
  run restarted after its worker died shows two lines;
- ``row.json``: the summary row, written last and atomically. A run counts as done when this file
  says ``"status": "ok"``; a rerun of the campaign skips it.

The command runs in its own process and session, which the kernel kills if the worker process
dies (``PR_SET_PDEATHSIG``), so the retry of a lost run never races a leftover of its first
attempt, and a Ctrl-C meant for the campaign does not fail the runs in flight.
"""

from __future__ import annotations

import ctypes
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from .bases import Base, BaseError

ROW_FILE = "row.json"
ERROR_PREFIX = "uvlm-fmu: error:"


@dataclass(frozen=True)
class RunTask:
    """Everything a worker needs for one run (picklable, paths absolute)."""

    run_id: str
    index: int
    parameters: dict
    label: str | None
    base: Base
    binary: str
    folder: Path
    threads: int
    timeout_s: float | None


def read_row(folder: Path) -> dict | None:
    """The summary row stored in a run folder, or None if the run has not finished."""
    try:
        return json.loads((folder / ROW_FILE).read_text())
    except (OSError, json.JSONDecodeError):
        return None


if sys.platform.startswith("linux"):
    _PRCTL = ctypes.CDLL(None, use_errno=True).prctl  # looked up here: the child only calls it
    _PR_SET_PDEATHSIG = 1

    def _die_with_parent() -> None:
        """In the child before exec: be killed when the worker that started us dies."""
        _PRCTL(_PR_SET_PDEATHSIG, int(signal.SIGKILL))

else:
    _die_with_parent = None


def _error_line(stderr: str, returncode: int) -> str:
    """The command's error message: its ``uvlm-fmu: error:`` line (the chain of causes on one
    line), else its last line of stderr, else how it ended."""
    lines = [line.strip() for line in stderr.splitlines() if line.strip()]
    for line in reversed(lines):
        if line.startswith(ERROR_PREFIX):
            return line[len(ERROR_PREFIX) :].strip()
    if returncode < 0:
        return f"killed by signal {signal.Signals(-returncode).name}"
    return lines[-1] if lines else f"exit status {returncode}"


def execute(task: RunTask) -> dict:
    """Run ``task``'s command in its folder and return (and store) its summary row.

    A command that fails, times out or prints output that cannot be read gives a row with
    ``status = "failed"`` and the error message; the row is returned, not raised, since running
    the same command again would fail the same way.

    A run whose folder already holds an ok row is not run again: its row is returned. That is
    what happens when Dask recomputes a finished task whose result was lost with its worker.
    """
    folder = task.folder
    stored = read_row(folder)
    if stored is not None and stored.get("status") == "ok":
        return stored
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / "output"
    shutil.rmtree(out, ignore_errors=True)
    (folder / ROW_FILE).unlink(missing_ok=True)
    out.mkdir()
    with open(folder / "attempts.log", "a") as log:
        log.write(f"{socket.gethostname()} pid {os.getpid()} {time.strftime('%Y-%m-%dT%H:%M:%S%z')}\n")

    row = {
        "run_id": task.run_id,
        "index": task.index,
        **task.parameters,
        "label": task.label,
        "status": "failed",
        "error": "",
        **{f: None for f in task.base.figures()},
    }
    env = dict(os.environ, RAYON_NUM_THREADS=str(task.threads))
    start = time.perf_counter()
    try:
        variant = task.base.write_variant(task.parameters, folder)
        argv = task.base.argv(task.binary, variant, out)
        (folder / "command.txt").write_text(" ".join(argv) + "\n")
        done = subprocess.run(
            argv,
            cwd=folder,
            env=env,
            capture_output=True,
            text=True,
            timeout=task.timeout_s,
            preexec_fn=_die_with_parent,
            start_new_session=True,  # a terminal's Ctrl-C is for the campaign, not each run
        )
        (folder / "stdout.txt").write_text(done.stdout)
        (folder / "stderr.txt").write_text(done.stderr)
        if done.returncode == 0:
            row.update(task.base.summarize(out, done.stdout))
            row["status"] = "ok"
        else:
            row["error"] = _error_line(done.stderr, done.returncode)
    except subprocess.TimeoutExpired:
        row["error"] = f"timed out after {task.timeout_s} s"
    except (BaseError, OSError, ValueError, KeyError) as e:
        row["error"] = f"{type(e).__name__}: {e}"
    row["wall_s"] = time.perf_counter() - start
    with open(folder / "attempts.log") as log:
        row["attempts"] = sum(1 for _ in log)
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    tmp = folder / (ROW_FILE + ".tmp")
    tmp.write_text(json.dumps(row, indent=1))
    os.replace(tmp, folder / ROW_FILE)
    return row
