"""Campaigns on Dask (python/uvlm_fmu): parallel equals serial, a killed worker's run is redone
once, an interrupted campaign resumes with the missing runs only, failed runs become rows, bad
input stops before any run.

The runs are the rigid wing on its elastic support (examples/rigid_wing_flutter.ssd) on a 2 x 4
lattice for a fraction of a second of simulated time, under a second of wall time each.
"""

import csv
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from uvlm_fmu.campaign import EXIT_BAD_INPUT, EXIT_INTERRUPTED, find_binary, plan
from uvlm_fmu.runner import execute
from uvlm_fmu.spec import CampaignError, load_campaign

# Columns that say where and how fast a run went, not what it computed.
CIRCUMSTANCES = {"wall_s", "worker", "attempts"}


def campaign_file(folder: Path, repo: Path, *, stop=0.3, speeds="[18.0, 22.0, 26.0, 30.0]", extra="") -> Path:
    """A campaign on the rigid wing: speeds x two cubic pitch springs (plus ``extra`` lines)."""
    path = folder / "campaign.toml"
    path.write_text(
        f"""
name = "rigid wing test"
[base]
simulate = "{repo / 'examples' / 'rigid_wing_flutter.ssd'}"
args = ["--stop", "{stop}"]
[parameters]
"aero.chordwise_panels" = [2]
"aero.spanwise_panels" = [4]
"aero.U" = {speeds}
"structure.k_alpha3" = [0.0, 2000.0]
{extra}
"""
    )
    return path


def campaign(*args, timeout=240):
    """Run ``python -m uvlm_fmu.campaign ARGS``; the finished process."""
    return subprocess.run(
        [sys.executable, "-m", "uvlm_fmu.campaign", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def start_campaign(*args):
    """Start ``python -m uvlm_fmu.campaign ARGS`` in the background, in its own process group
    (as a terminal's foreground job)."""
    return subprocess.Popen(
        [sys.executable, "-m", "uvlm_fmu.campaign", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        process_group=0,
    )


def rows_by_id(out: Path) -> dict:
    """The Parquet table of a campaign as {run_id: row}, checked to hold each run once."""
    table = pd.read_parquet(out / "results.parquet")
    assert table["run_id"].is_unique, table["run_id"].tolist()
    return {r["run_id"]: r for r in table.to_dict("records")}


def missing(value) -> bool:
    """A figure a run did not produce: None or NaN."""
    return value is None or (isinstance(value, float) and math.isnan(value))


def same(a, b) -> bool:
    """Equal to the last digit (a missing figure equals a missing figure)."""
    return (missing(a) and missing(b)) or a == b


def wait_for(condition, timeout, what):
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f"timed out waiting for {what}")
        time.sleep(0.05)


def test_parallel_equals_serial(tmp_path, repo, fmu_dir):
    """8 runs on a LocalCluster of 2 workers give the rows, to the last digit, of running each
    run alone in series; the CSV holds the same digits as the Parquet table."""
    path = campaign_file(tmp_path, repo)
    done = campaign(path, "--out", tmp_path / "parallel", "--local", 2)
    assert done.returncode == 0, done.stderr
    parallel = rows_by_id(tmp_path / "parallel")
    assert len(parallel) == 8
    workers = {r["worker"] for r in parallel.values()}
    assert len(workers) == 2, f"the runs did not spread over both workers: {workers}"

    spec = load_campaign(path)
    tasks, _ = plan(spec, tmp_path / "serial", find_binary())
    serial = {t.run_id: execute(t) for t in tasks}
    assert set(serial) == set(parallel)
    for run_id, row in serial.items():
        assert row["status"] == "ok", row["error"]
        for column in set(row) - CIRCUMSTANCES:
            assert same(row[column], parallel[run_id][column]), (run_id, column, row[column], parallel[run_id][column])
    peaks = [r["max_abs(structure.q[1])"] for r in serial.values()]
    assert len(set(peaks)) == 8, "the varied parameters did not change the runs"

    with open(tmp_path / "parallel" / "results.csv", newline="") as f:
        for row in csv.DictReader(f):
            for column in ("aero.U", "max_abs(structure.q[1])", "max_abs(aero.Q[2])", "max_accepted_residual"):
                assert float(row[column]) == parallel[row["run_id"]][column]


def attempt_in_progress(folder: Path, worker_pids: set[int]) -> int | None:
    """The worker pid of the run in ``folder`` if its only attempt started on one of
    ``worker_pids`` and has not written its row, else None."""
    # The line is written after the file is made: an empty or partial one is not there yet.
    lines = (folder / "attempts.log").read_text().splitlines()
    fields = lines[0].split() if len(lines) == 1 else []
    if len(fields) >= 3 and fields[2].isdigit() and int(fields[2]) in worker_pids:
        if not (folder / "row.json").exists():
            return int(fields[2])
    return None


def stopped(pid: int) -> bool:
    """Every thread of process ``pid`` is stopped (state T, Linux /proc)."""
    for stat in Path(f"/proc/{pid}/task").glob("*/stat"):
        # The state follows the parenthesized command name, which may hold spaces.
        if stat.read_text().rpartition(")")[2].split()[0] not in ("T", "t"):
            return False
    return True


def stop_a_worker_mid_run(out: Path, worker_pids: set[int], timeout: float) -> tuple[Path, int]:
    """Freeze (SIGSTOP) the worker of a run in progress and return (run folder, worker pid) once
    the run is seen unfinished while its worker cannot move: however slow the machine, a kill
    then lands in the middle of that run, not after it finished nor in the next one. A run that
    finished before its worker stopped lets the worker go on (SIGCONT), and the search goes on."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for log in (out / "runs").glob("*/attempts.log"):
            pid = attempt_in_progress(log.parent, worker_pids)
            if pid is None:
                continue
            os.kill(pid, signal.SIGSTOP)
            wait_for(lambda: stopped(pid), 30, f"worker {pid} to stop")
            if attempt_in_progress(log.parent, worker_pids) == pid:
                return log.parent, pid
            os.kill(pid, signal.SIGCONT)
        time.sleep(0.05)
    pytest.fail("timed out waiting for a run in progress")


def test_killed_worker_is_retried_once(tmp_path, repo, fmu_dir):
    """SIGKILL of a worker process in the middle of a run: Dask reruns the lost run on a worker
    (the nanny restarts the dead one), every run completes, and each appears once."""
    from distributed import Client, LocalCluster

    path = campaign_file(tmp_path, repo, stop=0.8)
    out = tmp_path / "out"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            worker_pids = set(client.run(os.getpid).values())
        proc = start_campaign(path, "--out", out, "--scheduler", cluster.scheduler_address)
        wait_for(lambda: (out / "runs").is_dir() and len(list((out / "runs").glob("*/row.json"))) >= 2, 120, "two finished runs")
        victim_folder, victim = stop_a_worker_mid_run(out, worker_pids, 60)
        os.kill(victim, signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=240)
    assert proc.returncode == 0, stderr
    rows = rows_by_id(out)
    assert len(rows) == 8 and all(r["status"] == "ok" for r in rows.values())
    attempts = (victim_folder / "attempts.log").read_text().splitlines()
    assert len(attempts) == 2 and attempts[0].split()[2] == str(victim), attempts
    assert rows[victim_folder.name]["attempts"] == 2
    assert sum(r["attempts"] for r in rows.values()) == 9, "a run other than the killed one ran twice"


def without_dask_heartbeat_race(stderr):
    """stderr without the records a Dask worker logs when Ctrl-C closes the scheduler before
    the worker's last heartbeat (a race inside distributed at shutdown, not the campaign's)."""
    records = re.split(r"(?m)^(?=\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d+ - )", stderr)
    race = "distributed.worker - ERROR - Failed to communicate with scheduler during heartbeat"
    return "".join(r for r in records if race not in r)


@pytest.mark.parametrize("interrupt", ["ctrl-c", "sigterm"])
def test_interrupted_campaign_resumes_with_the_missing_runs(tmp_path, repo, fmu_dir, interrupt):
    """Ctrl-C (SIGINT to the whole process group: campaign, workers, runs) or SIGTERM to the
    campaign (a batch system's time limit) in the middle leaves the finished rows, none failed;
    the same command again runs only the others and leaves the finished ones untouched."""
    path = campaign_file(tmp_path, repo, stop=0.6)
    out = tmp_path / "out"
    proc = start_campaign(path, "--out", out, "--local", 2)
    wait_for(lambda: len(list(out.glob("runs/*/row.json"))) >= 3, 120, "three finished runs")
    if interrupt == "ctrl-c":
        os.killpg(proc.pid, signal.SIGINT)
    else:
        proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == EXIT_INTERRUPTED, stderr
    assert "Traceback" not in without_dask_heartbeat_race(stderr), stderr
    first = rows_by_id(out)
    assert 3 <= len(first) < 8 and all(r["status"] == "ok" for r in first.values()), first
    stamps = {i: (out / "runs" / i / "row.json").stat().st_mtime_ns for i in first}

    again = campaign(path, "--out", out, "--local", 2)
    assert again.returncode == 0, again.stderr
    assert f"{len(first)} already done, running {8 - len(first)}" in again.stdout
    rows = rows_by_id(out)
    assert len(rows) == 8 and all(r["status"] == "ok" for r in rows.values())
    for run_id, stamp in stamps.items():
        assert (out / "runs" / run_id / "row.json").stat().st_mtime_ns == stamp
        assert rows[run_id]["attempts"] == 1

    third = campaign(path, "--out", out, "--local", 2)
    assert third.returncode == 0 and "all 8 runs already done" in third.stdout


def test_failed_runs_become_rows_and_count_in_the_exit_status(tmp_path, repo, fmu_dir):
    """Two runs whose FMU rejects its mass fail with the FMU's message; the others complete."""
    path = tmp_path / "failing.toml"
    path.write_text(
        f"""
[base]
simulate = "{repo / 'examples' / 'rigid_wing_flutter.ssd'}"
args = ["--stop", "0.2"]
[parameters]
"aero.chordwise_panels" = [2]
"aero.spanwise_panels" = [4]
"structure.m" = [154.0, -1.0, 0.0, 200.0]
"""
    )
    done = campaign(path, "--out", tmp_path / "out", "--local", 2)
    assert done.returncode == 2, done.stderr
    assert "2 of 4 runs failed" in done.stderr
    table = pd.read_csv(tmp_path / "out" / "results.csv")
    by_mass = {r["structure.m"]: r for r in table.to_dict("records")}
    for m in (-1.0, 0.0):
        assert by_mass[m]["status"] == "failed"
        assert f"parameter m = {m:g}: must be positive" in by_mass[m]["error"]
        assert math.isnan(by_mass[m]["max_abs(structure.q[2])"])
    for m in (154.0, 200.0):
        assert by_mass[m]["status"] == "ok" and by_mass[m]["max_abs(structure.q[2])"] > 0
    assert (tmp_path / "out" / "plot.png").stat().st_size > 0


def test_flutter_campaign_matches_the_command(tmp_path, repo, release_binary):
    """A flutter campaign's row is what `uvlm-fmu flutter --json` gives for the same overrides:
    the parameter written into the run's copy of the case equals the command's --density."""
    path = tmp_path / "flutter.toml"
    # Three chordwise rings at least: on two the lattice's moment is too coarse for this bracket.
    lattice = ["--method", "time-marching", "--chordwise", "3", "--spanwise", "6", "--wake-rows", "30", "--from", "120", "--to", "220", "--count", "3", "--tolerance", "4"]
    path.write_text(
        f"""
[base]
flutter = "{repo / 'examples' / 'cases' / 'goland.json'}"
args = {json.dumps(lattice)}
[parameters]
"aero.density_kg_m3" = [0.9, 1.2]
"""
    )
    done = campaign(path, "--out", tmp_path / "out", "--local", 2)
    assert done.returncode == 0, done.stderr
    table = pd.read_parquet(tmp_path / "out" / "results.parquet")
    for row in table.to_dict("records"):
        direct = subprocess.run(
            [str(release_binary), "flutter", "--case", str(repo / "examples" / "cases" / "goland.json"), "--density", repr(row["aero.density_kg_m3"]), "--json", "--out", str(tmp_path / "direct"), *lattice],
            capture_output=True,
            text=True,
            check=True,
            env=dict(os.environ, RAYON_NUM_THREADS="1"),
        )
        result = json.loads(direct.stdout)
        assert row["boundary"] == result["boundary"] == "found"
        assert row["critical_speed_m_s"] == result["critical_speed_m_s"]
        assert row["critical_frequency_rad_s"] == result["critical_frequency_rad_s"]
        assert row["points"] == len(result["points"])
    low, high = table.sort_values("aero.density_kg_m3")["critical_speed_m_s"]
    assert low > high, "flutter speed should fall as the density rises"


@pytest.mark.parametrize(
    "parameters, message",
    [
        ('"aero.U" = [20.0]\n"aero.no_such" = [1.0]', "unknown parameter 'aero.no_such': component 'aero' binds no 'no_such'"),
        ('"wing.U" = [20.0]', "unknown parameter 'wing.U'"),
        ('"aero.U" = []', "parameter 'aero.U' has an empty list of values"),
        ('"aero.U" = { from = 20.0, to = 10.0, step = 1.0 }', "range of 'aero.U' is empty"),
        ('"aero.U" = { from = 10.0, to = 20.0, count = 0 }', "range of 'aero.U' is empty (count = 0)"),
        ('"aero.chordwise_panels" = [2.5]', "parameter 'aero.chordwise_panels' takes an integer"),
    ],
)
def test_bad_campaign_files_stop_before_any_run(tmp_path, repo, parameters, message):
    """Each mistake is one line on stderr naming it, exit status 125, no run folder."""
    path = tmp_path / "bad.toml"
    path.write_text(f'[base]\nsimulate = "{repo / "examples" / "rigid_wing_flutter.ssd"}"\n[parameters]\n{parameters}\n')
    with pytest.raises(CampaignError) as caught:
        load_campaign(path)
    assert message in str(caught.value)
    done = campaign(path, "--out", tmp_path / "out", timeout=60)
    assert done.returncode == EXIT_BAD_INPUT
    assert done.stderr.count("\n") == 1 and message in done.stderr, done.stderr
    assert not (tmp_path / "out").exists()


def test_unknown_case_key_and_unreachable_scheduler(tmp_path, repo):
    """A case file path that is not in the file, and a scheduler nobody listens on."""
    path = tmp_path / "case.toml"
    path.write_text(f'[base]\nflutter = "{repo / "examples" / "cases" / "goland.json"}"\n[parameters]\n"aero.density" = [1.0]\n')
    done = campaign(path, "--out", tmp_path / "out", timeout=60)
    assert done.returncode == EXIT_BAD_INPUT
    assert "unknown parameter 'aero.density': goland.json has no 'density' in aero" in done.stderr
    assert done.stderr.count("\n") == 1

    path.write_text(
        f'[base]\nflutter = "{repo / "examples" / "cases" / "goland.json"}"\nargs = ["--chordwise", "2"]\n'
        '[parameters]\n"aero.surfaces.0.chordwise_panels" = [3, 4]\n'
    )
    with pytest.raises(CampaignError, match="also set by --chordwise in args"):
        load_campaign(path)

    ssd = (repo / "examples" / "rigid_wing_flutter.ssd").read_text()
    (tmp_path / "ssv.ssd").write_text(
        ssd.replace("<ssd:ParameterBindings>", '<ssd:ParameterBindings><ssd:ParameterBinding source="values.ssv"/>', 1)
    )
    path.write_text('[base]\nsimulate = "ssv.ssd"\n[parameters]\n"structure.k_alpha3" = [1.0]\n')
    with pytest.raises(CampaignError, match="component 'structure' reads an .ssv file"):
        load_campaign(path)

    path = campaign_file(tmp_path, repo)
    done = campaign(path, "--out", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "2", timeout=60)
    assert done.returncode == EXIT_BAD_INPUT
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in done.stderr
    assert done.stderr.count("\n") == 1, done.stderr
    assert not (tmp_path / "out").exists()


def test_ranges_and_combinations(tmp_path, repo):
    """Ranges end exactly at `to`; combinations cross the factorial parameters, in file order."""
    path = campaign_file(
        tmp_path,
        repo,
        speeds="{ from = 10.0, to = 11.0, step = 0.1 }",
        extra='[[combinations]]\nlabel = "light"\n"structure.m" = 100.0\n[[combinations]]\nlabel = "heavy"\n"structure.m" = 200\n',
    )
    spec = load_campaign(path)
    speeds = sorted({r.parameters["aero.U"] for r in spec.runs})
    assert len(speeds) == 11 and speeds[0] == 10.0 and speeds[-1] == 11.0
    assert len(spec.runs) == 2 * 11 * 2
    assert [r.label for r in spec.runs[:22]] == ["light"] * 22
    assert spec.runs[22].parameters["structure.m"] == 200.0 and isinstance(spec.runs[22].parameters["structure.m"], float)
    assert len({r.run_id for r in spec.runs}) == len(spec.runs)
    assert spec.plot_x == "aero.U" and spec.plot_y == "max_abs(structure.q[1])"


def test_variants_carry_the_values_and_absolute_references(tmp_path, repo, fmu_dir):
    """A run's copy of the base holds its values with the base's relative files made absolute:
    the FMUs and the mode-set file of an .ssd, the mode set of a case file; a parameter only the
    FMU declares is added to the component's bindings."""
    from xml.etree import ElementTree as ET

    from uvlm_fmu.bases import FlutterCase, SsdSystem

    system = SsdSystem(repo / "examples" / "elastic_wing.ssd", [])
    variant = system.write_variant({"aero.U": 120.0, "structure.modeset_file": "goland_modes.json"}, tmp_path)
    root = ET.parse(variant).getroot()
    sources = [c.get("source") for c in root.iter("{http://ssp-standard.org/SSP1/SystemStructureDescription}Component")]
    assert sources and all(Path(s).is_absolute() and Path(s).is_file() for s in sources)
    values = {p.get("name"): next(iter(p)).get("value") for p in root.iter("{http://ssp-standard.org/SSP1/SystemStructureParameterValues}Parameter")}
    assert values["U"] == "120.0"
    assert values["modeset_file"] == str(repo / "examples" / "goland_modes.json")

    case = json.loads((repo / "examples" / "cases" / "goland.json").read_text())
    case["structure"] = {"kind": "mode_set", "path": "../goland_modes.json"}
    (tmp_path / "cases").mkdir()
    (tmp_path / "cases" / "modal.json").write_text(json.dumps(case))
    (tmp_path / "goland_modes.json").write_text((repo / "examples" / "goland_modes.json").read_text())
    flutter = FlutterCase(tmp_path / "cases" / "modal.json", [])
    written = json.loads(flutter.write_variant({"aero.density_kg_m3": 0.5}, tmp_path).read_text())
    assert written["aero"]["density_kg_m3"] == 0.5
    assert written["structure"]["path"] == str((tmp_path / "goland_modes.json").resolve())


@pytest.mark.parametrize("name", sorted(p.name for p in (Path(__file__).resolve().parents[2] / "examples" / "campaigns").glob("*.toml")))
def test_example_campaigns_are_valid(repo, name):
    """The shipped campaigns name existing parameters of their bases (running them is the
    user's two minutes, docs/campaigns.md)."""
    spec = load_campaign(repo / "examples" / "campaigns" / name)
    assert len(spec.runs) >= 12 and spec.plot_y in spec.base.figures()


def test_combinations_from_a_csv_file(tmp_path, repo):
    """`combinations = "FILE.csv"`: one combination a row, typed like the base's values."""
    (tmp_path / "cases.csv").write_text("label,structure.m,aero.chordwise_panels\nlight,120,2\nheavy,180.5,3\n")
    path = tmp_path / "csv.toml"
    path.write_text(f'combinations = "cases.csv"\n[base]\nsimulate = "{repo / "examples" / "rigid_wing_flutter.ssd"}"\n[parameters]\n"aero.U" = [20.0, 24.0]\n')
    spec = load_campaign(path)
    assert [(r.label, r.parameters) for r in spec.runs[::2]] == [
        ("light", {"structure.m": 120.0, "aero.chordwise_panels": 2, "aero.U": 20.0}),
        ("heavy", {"structure.m": 180.5, "aero.chordwise_panels": 3, "aero.U": 20.0}),
    ]
    (tmp_path / "cases.csv").write_text("label,structure.m\nlight,120,7\n")
    with pytest.raises(CampaignError, match="cases.csv row 2 does not have one value per column"):
        load_campaign(path)
