"""Campaign files: what to run, read from TOML and checked before anything starts.

A campaign file names one base (a case file for ``uvlm-fmu flutter`` or an ``.ssd`` system for
``uvlm-fmu simulate``) and the parameters to vary::

    name = "Goland flutter speed against density"

    [base]
    flutter = "../cases/goland.json"      # or: simulate = "../rigid_wing_flutter.ssd"
    args = ["--chordwise", "2"]           # extra options of the command, the same for every run

    [parameters]                          # full factorial over these
    "aero.density_kg_m3" = [0.6, 0.8, 1.02]
    "aero.freestream_m_s" = { from = 100.0, to = 200.0, count = 5 }   # or step = 25.0

    [[combinations]]                      # explicit combinations, each crossed with the above
    label = "nominal"
    "structure.beam.m_kg_per_m" = 35.71
    # or: combinations = "mass_cases.csv" (a header of parameter names and label, a row each)

    [run]
    threads = 1                           # RAYON_NUM_THREADS of each run
    timeout_s = 600                       # a run taking longer fails

    [plot]
    x = "aero.density_kg_m3"              # default: the first varied parameter
    y = "critical_speed_m_s"              # default: the base's headline figure

Every problem found here is a :class:`CampaignError` with a one-line message.
"""

from __future__ import annotations

import csv
import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .bases import Base, BaseError, load_base


class CampaignError(Exception):
    """A campaign file that cannot be run; the message is one line naming the problem."""


@dataclass(frozen=True)
class Run:
    """One run of a campaign: its parameter values and a stable identity.

    ``run_id`` is a hash of the base file's content, the command's extra arguments and the
    parameter values, so a rerun of the same campaign finds the folders of the runs it already
    did, and a changed base or value is a new run.
    """

    index: int
    run_id: str
    parameters: dict
    label: str | None = None


@dataclass
class Campaign:
    """A checked campaign: the base, the runs in campaign order, and the run and plot settings."""

    name: str
    path: Path
    base: Base
    varied: list[str]
    runs: list[Run]
    threads: int = 1
    timeout_s: float | None = None
    plot_x: str | None = None
    plot_y: str | None = None


_TOP_KEYS = {"name", "base", "parameters", "combinations", "run", "plot"}
_RUN_KEYS = {"threads", "timeout_s"}
_PLOT_KEYS = {"x", "y"}


def load_campaign(path: str | Path) -> Campaign:
    """Read and check the campaign file at ``path``: the base exists, every parameter names a
    value of the base, every list and range has values, the settings have the right types."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise CampaignError(f"campaign file {path} does not exist") from None
    except (OSError, UnicodeDecodeError) as e:
        raise CampaignError(f"cannot read campaign file {path}: {e}") from None
    except tomllib.TOMLDecodeError as e:
        raise CampaignError(f"{path}: not valid TOML: {e}") from None
    where = path.name
    _check_keys(raw, _TOP_KEYS, where)

    base_table = raw.get("base")
    if not isinstance(base_table, dict):
        raise CampaignError(f"{where}: no [base] table (give flutter = CASE.json or simulate = SYSTEM.ssd)")
    try:
        base = load_base(base_table, path.parent)
    except BaseError as e:
        raise CampaignError(f"{where}: [base]: {e}") from None

    factorial = raw.get("parameters", {})
    if not isinstance(factorial, dict):
        raise CampaignError(f"{where}: [parameters] must be a table of name = values")
    axes = {name: _values(name, spec, where) for name, spec in factorial.items()}

    combos = raw.get("combinations", [{}])
    if isinstance(combos, str):
        combos = _read_combinations(path.parent / combos, where)
    if not isinstance(combos, list) or not all(isinstance(c, dict) for c in combos):
        raise CampaignError(f"{where}: combinations must be an array of tables ([[combinations]]) or a CSV file")
    if not combos:
        raise CampaignError(f"{where}: combinations is empty")
    for i, combo in enumerate(combos):
        label = combo.get("label")
        if label is not None and not isinstance(label, str):
            raise CampaignError(f"{where}: combinations[{i}].label must be a string")
        for name in combo:
            if name in axes:
                raise CampaignError(f"{where}: parameter '{name}' is both in [parameters] and in combinations[{i}]")

    varied = list(dict.fromkeys([n for c in combos for n in c if n != "label"] + list(axes)))
    if not varied:
        raise CampaignError(f"{where}: nothing to vary: give [parameters] or [[combinations]]")
    try:
        for name in varied:
            base.check_parameter(name)
    except BaseError as e:
        raise CampaignError(f"{where}: {e}") from None

    runs = []
    for combo in combos:
        fixed = {k: v for k, v in combo.items() if k != "label"}
        for values in itertools.product(*axes.values()):
            parameters = {**fixed, **dict(zip(axes, values))}
            try:
                parameters = {n: base.coerce(n, v) for n, v in parameters.items()}
            except BaseError as e:
                raise CampaignError(f"{where}: {e}") from None
            runs.append(
                Run(
                    index=len(runs),
                    run_id=_run_id(base, parameters),
                    parameters=parameters,
                    label=combo.get("label"),
                )
            )
    seen = {}
    for run in runs:
        if run.run_id in seen:
            raise CampaignError(
                f"{where}: runs {seen[run.run_id]} and {run.index} have the same parameters {run.parameters}"
            )
        seen[run.run_id] = run.index

    run_table = raw.get("run", {})
    _check_keys(run_table, _RUN_KEYS, f"{where} [run]")
    threads = run_table.get("threads", 1)
    if not isinstance(threads, int) or isinstance(threads, bool) or threads < 1:
        raise CampaignError(f"{where}: [run] threads must be a positive integer, not {threads!r}")
    timeout = run_table.get("timeout_s")
    if timeout is not None and (not _is_number(timeout) or timeout <= 0):
        raise CampaignError(f"{where}: [run] timeout_s must be a positive number, not {timeout!r}")

    plot = raw.get("plot", {})
    _check_keys(plot, _PLOT_KEYS, f"{where} [plot]")
    swept = [name for name, values in axes.items() if len(values) > 1]
    plot_x = plot.get("x", swept[0] if swept else varied[0])
    if plot_x not in varied:
        raise CampaignError(f"{where}: [plot] x = '{plot_x}' is not a varied parameter ({', '.join(varied)})")
    plot_y = plot.get("y", base.headline)
    if plot_y not in base.figures():
        raise CampaignError(
            f"{where}: [plot] y = '{plot_y}' is not a figure of a {base.command} run ({', '.join(base.figures())})"
        )
    return Campaign(
        name=raw.get("name", path.stem),
        path=path,
        base=base,
        varied=varied,
        runs=runs,
        threads=threads,
        timeout_s=timeout,
        plot_x=plot_x,
        plot_y=plot_y,
    )


def _read_combinations(path: Path, where: str) -> list[dict]:
    """Explicit combinations from a CSV file: a header of parameter names (and optionally
    ``label``), one combination per row; numbers become numbers, true/false booleans."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise CampaignError(f"{where}: cannot read combinations file {path}: {e.strerror}") from None
    for i, row in enumerate(rows):
        if None in row or None in row.values():
            raise CampaignError(f"{where}: {path.name} row {i + 2} does not have one value per column")
    return [{name: text if name == "label" else _csv_value(text.strip()) for name, text in row.items()} for row in rows]


def _csv_value(text: str):
    """A CSV cell as the TOML value it would be: integer, real, boolean or string."""
    for parse in (int, float):
        try:
            return parse(text)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(text, text)


def _check_keys(table, allowed, where):
    if not isinstance(table, dict):
        raise CampaignError(f"{where} must be a table")
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise CampaignError(f"{where}: unknown key '{unknown[0]}' (known: {', '.join(sorted(allowed))})")


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _values(name: str, spec, where: str) -> list:
    """The values of one factorial parameter: a list, or a range table {from, to, count|step}."""
    if isinstance(spec, list):
        if not spec:
            raise CampaignError(f"{where}: parameter '{name}' has an empty list of values")
        return spec
    if not isinstance(spec, dict):
        return [spec]
    _check_keys(spec, {"from", "to", "count", "step"}, f"{where}: range of '{name}'")
    lo, hi = spec.get("from"), spec.get("to")
    if not (_is_number(lo) and _is_number(hi)):
        raise CampaignError(f"{where}: range of '{name}' needs numbers from and to")
    if ("count" in spec) == ("step" in spec):
        raise CampaignError(f"{where}: range of '{name}' needs exactly one of count and step")
    if "count" in spec:
        count = spec["count"]
        if not isinstance(count, int) or isinstance(count, bool) or count < 1:
            raise CampaignError(f"{where}: range of '{name}' is empty (count = {count!r})")
        if count == 1:
            if lo != hi:
                raise CampaignError(f"{where}: range of '{name}' with count = 1 needs from = to")
            return [lo]
        if lo == hi:
            raise CampaignError(f"{where}: range of '{name}' has from = to with count = {count}")
        values = [lo + (hi - lo) * i / (count - 1) for i in range(count - 1)] + [hi]
        return [int(v) for v in values] if all(isinstance(v, int) for v in (lo, hi)) and _integral(values) else values
    step = spec["step"]
    if not _is_number(step) or step == 0 or (hi - lo) * step < 0:
        raise CampaignError(f"{where}: range of '{name}' is empty (from {lo} to {hi} by step {step})")
    count = math.floor((hi - lo) / step * (1 + 1e-12)) + 1
    values = [lo + i * step for i in range(count)]
    if abs(values[-1] - hi) <= 1e-9 * abs(step):
        values[-1] = hi  # the end point itself, not the sum's rounding of it
    return values


def _integral(values) -> bool:
    return all(float(v).is_integer() for v in values)


def _run_id(base: Base, parameters: dict) -> str:
    digest = hashlib.sha256()
    digest.update(base.fingerprint().encode())
    digest.update(json.dumps(sorted(parameters.items()), sort_keys=True).encode())
    return digest.hexdigest()[:12]
