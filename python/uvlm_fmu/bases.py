"""The two kinds of base a campaign varies, and how one run of each is set up and read back.

- :class:`FlutterCase`: a case file (JSON) for ``uvlm-fmu flutter``. A parameter is the dotted
  path of a value in the file, list items by index: ``aero.density_kg_m3``,
  ``aero.surfaces.0.chordwise_panels``, ``structure.beam.m_kg_per_m``. The figures of a run come
  from ``uvlm-fmu flutter --json``: the boundary, critical speed and frequency, final bracket.
- :class:`SsdSystem`: an SSP system (``.ssd``) for ``uvlm-fmu simulate``. A parameter is
  ``component.variable``: a value bound inline in the ``.ssd``, or any parameter the component's
  FMU declares in its modelDescription. The figures of a run come from its ``summary.json``
  (steps, coupling iterations, residual) and ``results.csv`` (the peak magnitude of every
  recorded variable, ``max_abs(component.variable)``).

Each run gets its own copy of the base with the run's values written in (``case.json`` or
``system.ssd`` in the run's folder), with the base's relative file references made absolute.
"""

from __future__ import annotations

import copy
import csv
import hashlib
import json
import math
import re
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET


class BaseError(Exception):
    """A base file or parameter that cannot be used; the message is one line."""


def load_base(table: dict, folder: Path) -> "Base":
    """The base named by a campaign file's ``[base]`` table (paths relative to ``folder``)."""
    kinds = [k for k in ("flutter", "simulate") if k in table]
    unknown = sorted(set(table) - {"flutter", "simulate", "args"})
    if unknown:
        raise BaseError(f"unknown key '{unknown[0]}' (known: flutter, simulate, args)")
    if len(kinds) != 1:
        raise BaseError("give exactly one of flutter = CASE.json and simulate = SYSTEM.ssd")
    args = table.get("args", [])
    if not isinstance(args, list) or not all(isinstance(a, str) for a in args):
        raise BaseError("args must be a list of strings (options of the command)")
    path = Path(table[kinds[0]])
    path = (folder / path).resolve() if not path.is_absolute() else path
    if not path.is_file():
        raise BaseError(f"{kinds[0]} base {path} does not exist")
    cls = FlutterCase if kinds[0] == "flutter" else SsdSystem
    for arg in args:
        if arg.split("=")[0] in cls.RESERVED:
            raise BaseError(f"args may not hold {arg.split('=')[0]}: the campaign sets it for every run")
    return cls(path, args)


class Base:
    """What both kinds share: the base file, the command's extra arguments, the figures."""

    command: str
    headline: str
    RESERVED: frozenset = frozenset()

    def __init__(self, path: Path, args: list[str]):
        self.path = path
        self.args = list(args)
        self.text = path.read_text()

    def fingerprint(self) -> str:
        """The command, base content and extra arguments: what a run's identity depends on."""
        digest = hashlib.sha256(self.text.encode())
        return json.dumps([self.command, digest.hexdigest(), self.args])

    def figures(self) -> list[str]:
        """Names of the figures a run's summary row carries (besides parameters and status)."""
        raise NotImplementedError

    def check_parameter(self, name: str) -> None:
        """Raise :class:`BaseError` unless ``name`` is a value this base can take per run."""
        raise NotImplementedError

    def coerce(self, name: str, value):
        """``value`` converted to the parameter's type, or :class:`BaseError`."""
        raise NotImplementedError

    def write_variant(self, parameters: dict, folder: Path) -> Path:
        """Write the base with ``parameters`` set into ``folder``; return the file's path."""
        raise NotImplementedError

    def argv(self, binary: str, variant: Path, out: Path) -> list[str]:
        """The command line of one run on ``variant`` writing into ``out``."""
        raise NotImplementedError

    def summarize(self, out: Path, stdout: str) -> dict:
        """The figures of a finished run from its output folder and standard output."""
        raise NotImplementedError


def _coerce(name: str, kind: str, value, where: str):
    """``value`` as a parameter of type ``kind`` (real, integer, boolean, string)."""
    ok = {
        "real": isinstance(value, (int, float)) and not isinstance(value, bool),
        "integer": isinstance(value, int) and not isinstance(value, bool),
        "boolean": isinstance(value, bool),
        "string": isinstance(value, str),
    }[kind]
    if not ok:
        article = "an" if kind == "integer" else "a"
        raise BaseError(f"parameter '{name}' takes {article} {kind} ({where}), not {value!r}")
    if kind == "real":
        if not math.isfinite(value):
            raise BaseError(f"parameter '{name}' takes a finite real, not {value!r}")
        return float(value)
    return value


class FlutterCase(Base):
    """A case file for ``uvlm-fmu flutter``; parameters are dotted paths of its values."""

    command = "flutter"
    headline = "critical_speed_m_s"
    RESERVED = frozenset({"--case", "--out", "--json", "--history-at", "--mode-set"})
    FIGURES = [
        "boundary",
        "critical_speed_m_s",
        "critical_frequency_rad_s",
        "bracket_low_m_s",
        "bracket_high_m_s",
        "points",
    ]

    # The command's options that override a value of the case file: the value's path, as a
    # regular expression.
    OVERRIDES = {
        "--chordwise": r"aero\.surfaces\.\d+\.chordwise_panels",
        "--spanwise": r"aero\.surfaces\.\d+\.spanwise_panels",
        "--wake-rows": r"aero\.max_wake_rows",
        "--density": r"aero\.density_kg_m3",
        "--free-wake": r"aero\.wake",
        "--from": r"speeds\.from_m_s",
        "--to": r"speeds\.to_m_s",
        "--count": r"speeds\.count",
        "--tolerance": r"speed_tolerance_m_s",
        "--duration": r"run\.duration_s",
        "--time-step-factor": r"run\.time_step_factor",
    }

    def __init__(self, path: Path, args: list[str]):
        super().__init__(path, args)
        try:
            self.case = json.loads(self.text)
        except json.JSONDecodeError as e:
            raise BaseError(f"{path.name} is not valid JSON: {e}") from None

    def figures(self) -> list[str]:
        return list(self.FIGURES)

    def _locate(self, case, name: str):
        """The container holding ``name``'s value in ``case`` and the key or index in it."""
        parts = name.split(".")
        node, walked = case, []
        for i, part in enumerate(parts):
            here = ".".join(walked) or "the top level"
            if isinstance(node, dict):
                if part not in node:
                    known = ", ".join(node)
                    raise BaseError(
                        f"unknown parameter '{name}': {self.path.name} has no '{part}' in {here} (it has {known})"
                    )
                key = part
            elif isinstance(node, list):
                if not (part.isdigit() and int(part) < len(node)):
                    raise BaseError(
                        f"unknown parameter '{name}': {here} in {self.path.name} is a list of "
                        f"{len(node)}, index it by 0..{len(node) - 1}"
                    )
                key = int(part)
            else:
                raise BaseError(f"unknown parameter '{name}': {here} in {self.path.name} is a value, not a table")
            if i == len(parts) - 1:
                return node, key
            node, walked = node[key], walked + [part]

    def _kind(self, name: str) -> str:
        node, key = self._locate(self.case, name)
        value = node[key]
        if isinstance(value, bool):
            return "boolean"
        if isinstance(value, int):
            return "integer"
        if isinstance(value, float):
            return "real"
        if isinstance(value, str):
            return "string"
        raise BaseError(f"parameter '{name}' is a {type(value).__name__} in {self.path.name}, not a single value")

    def check_parameter(self, name: str) -> None:
        self._kind(name)
        for option, pattern in self.OVERRIDES.items():
            if re.fullmatch(pattern, name) and any(a.split("=")[0] == option for a in self.args):
                raise BaseError(f"parameter '{name}' is also set by {option} in args, which would override it in every run")

    def coerce(self, name: str, value):
        node, key = self._locate(self.case, name)
        return _coerce(name, self._kind(name), value, f"it is {node[key]!r} in {self.path.name}")

    def write_variant(self, parameters: dict, folder: Path) -> Path:
        case = copy.deepcopy(self.case)
        for name, value in parameters.items():
            node, key = self._locate(case, name)
            node[key] = value
        structure = case.get("structure", {})
        if isinstance(structure, dict) and structure.get("kind") == "mode_set":
            structure["path"] = str((self.path.parent / structure["path"]).resolve())
        variant = folder / "case.json"
        variant.write_text(json.dumps(case, indent=2))
        return variant

    def argv(self, binary: str, variant: Path, out: Path) -> list[str]:
        return [binary, "flutter", "--case", str(variant), "--out", str(out), "--json", *self.args]

    def summarize(self, out: Path, stdout: str) -> dict:
        try:
            result = json.loads(stdout)
        except json.JSONDecodeError as e:
            raise BaseError(f"uvlm-fmu flutter --json printed no JSON ({e})") from None
        bracket = result.get("bracket_m_s") or [None, None]
        return {
            "boundary": result["boundary"],
            "critical_speed_m_s": _number(result.get("critical_speed_m_s")),
            "critical_frequency_rad_s": _number(result.get("critical_frequency_rad_s")),
            "bracket_low_m_s": _number(bracket[0]),
            "bracket_high_m_s": _number(bracket[1]),
            "points": len(result.get("points", [])),
        }


_NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
for _prefix, _uri in _NS.items():
    ET.register_namespace(_prefix, _uri)
_SSV_TYPES = {"Real": "real", "Integer": "integer", "Boolean": "boolean", "String": "string"}
_MAX_ABS = re.compile(r"^max_abs\((.+)\)$")


class SsdSystem(Base):
    """An SSP system for ``uvlm-fmu simulate``; parameters are ``component.variable``."""

    command = "simulate"
    RESERVED = frozenset({"--out"})
    FIGURES = ["steps", "mean_iterations_per_step", "max_iterations_per_step", "max_accepted_residual"]

    def __init__(self, path: Path, args: list[str]):
        super().__init__(path, args)
        try:
            self.tree = ET.ElementTree(ET.fromstring(self.text.encode()))
        except ET.ParseError as e:
            raise BaseError(f"{path.name} is not valid XML: {e}") from None
        self.components = {
            c.get("name"): c for c in self.tree.getroot().iter(f"{{{_NS['ssd']}}}Component")
        }
        if not self.components:
            raise BaseError(f"{path.name} has no ssd:Component")
        self._declared = {}
        first = self.tree.getroot().find(".//ssd:Connections/ssd:Connection", _NS)
        self.headline = (
            f"max_abs({first.get('startElement')}.{first.get('startConnector')})"
            if first is not None
            else self.FIGURES[0]
        )

    def figures(self) -> list[str]:
        """The static figures, and the peak of every variable results.csv records: the
        connections' sources and the ``--record`` arguments."""
        coupled = [
            f"{c.get('startElement')}.{c.get('startConnector')}"
            for c in self.tree.getroot().iterfind(".//ssd:Connections/ssd:Connection", _NS)
        ]
        recorded = [self.args[i + 1] for i, a in enumerate(self.args[:-1]) if a == "--record"]
        recorded += [a.split("=", 1)[1] for a in self.args if a.startswith("--record=")]
        return self.FIGURES + [f"max_abs({v})" for v in dict.fromkeys(coupled + recorded)]

    def _inline(self, component: ET.Element, variable: str):
        """The value element (ssv:Real, ...) binding ``variable`` inline, or None."""
        for p in component.iterfind(".//ssv:Parameter", _NS):
            if p.get("name") == variable:
                return next(iter(p), None)
        return None

    def _fmu_parameters(self, name: str) -> dict:
        """Parameters declared by the modelDescription of component ``name``'s FMU: name -> type."""
        if name not in self._declared:
            source = self.path.parent / self.components[name].get("source", "")
            declared = {}
            try:
                with zipfile.ZipFile(source) as fmu:
                    root = ET.fromstring(fmu.read("modelDescription.xml"))
            except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError):
                root = None  # no FMU to read: only the .ssd's own bindings are known
            if root is not None:
                for v in root.iter("ScalarVariable"):
                    if v.get("causality") == "parameter":
                        kind = next((_SSV_TYPES[c.tag] for c in v if c.tag in _SSV_TYPES), None)
                        if kind:
                            declared[v.get("name")] = kind
            self._declared[name] = declared
        return self._declared[name]

    def _kind(self, name: str) -> str:
        component, _, variable = name.partition(".")
        if component not in self.components or not variable:
            raise BaseError(
                f"unknown parameter '{name}': give component.variable with a component of "
                f"{self.path.name} ({', '.join(self.components)})"
            )
        bound = self._inline(self.components[component], variable)
        if bound is not None:
            return _SSV_TYPES[bound.tag.split("}")[1]]
        if self.components[component].find("ssd:ParameterBindings/ssd:ParameterBinding[@source]", _NS) is not None:
            raise BaseError(
                f"parameter '{name}' is not bound inline in {self.path.name}, and component "
                f"'{component}' reads an .ssv file, whose values a campaign does not override"
            )
        declared = self._fmu_parameters(component)
        if variable in declared:
            return declared[variable]
        raise BaseError(
            f"unknown parameter '{name}': component '{component}' binds no '{variable}' in "
            f"{self.path.name} and its FMU declares no such parameter"
        )

    def check_parameter(self, name: str) -> None:
        self._kind(name)

    def coerce(self, name: str, value):
        return _coerce(name, self._kind(name), value, f"in {self.path.name}")

    def write_variant(self, parameters: dict, folder: Path) -> Path:
        tree = copy.deepcopy(self.tree)
        root = tree.getroot()
        components = {c.get("name"): c for c in root.iter(f"{{{_NS['ssd']}}}Component")}
        for name, value in parameters.items():
            component, _, variable = name.partition(".")
            kind = self._kind(name)
            element = self._inline(components[component], variable)
            if element is None:
                element = self._new_binding(components[component], variable, kind)
            element.set("value", _ssv_text(value))
        # After the values: a String value naming a file next to the base is one too.
        base_dir = self.path.parent.resolve()
        for element in root.iter():
            source = element.get("source")
            if source is not None and element.tag in (
                f"{{{_NS['ssd']}}}Component",
                f"{{{_NS['ssd']}}}ParameterBinding",
            ):
                element.set("source", str((base_dir / source).resolve()))
        for value in root.iter(f"{{{_NS['ssv']}}}String"):
            text = value.get("value", "")
            if text and not Path(text).is_absolute() and (base_dir / text).is_file():
                value.set("value", str((base_dir / text).resolve()))
        variant = folder / "system.ssd"
        tree.write(variant, encoding="UTF-8", xml_declaration=True)
        return variant

    @staticmethod
    def _new_binding(component: ET.Element, variable: str, kind: str) -> ET.Element:
        """A new inline ssv:Parameter for ``variable`` in ``component``; its value element."""
        parameters = component.find(".//ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters", _NS)
        if parameters is None:
            bindings = component.find("ssd:ParameterBindings", _NS)
            if bindings is None:
                bindings = ET.SubElement(component, f"{{{_NS['ssd']}}}ParameterBindings")
            values = ET.SubElement(
                ET.SubElement(bindings, f"{{{_NS['ssd']}}}ParameterBinding"),
                f"{{{_NS['ssd']}}}ParameterValues",
            )
            pset = ET.SubElement(values, f"{{{_NS['ssv']}}}ParameterSet", version="1.0", name=component.get("name"))
            parameters = ET.SubElement(pset, f"{{{_NS['ssv']}}}Parameters")
        parameter = ET.SubElement(parameters, f"{{{_NS['ssv']}}}Parameter", name=variable)
        tag = {v: k for k, v in _SSV_TYPES.items()}[kind]
        return ET.SubElement(parameter, f"{{{_NS['ssv']}}}{tag}")

    def argv(self, binary: str, variant: Path, out: Path) -> list[str]:
        return [binary, "simulate", str(variant), "--out", str(out), *self.args]

    def summarize(self, out: Path, stdout: str) -> dict:
        summary = json.loads((out / "summary.json").read_text())
        row = {k: summary[k] for k in self.FIGURES}
        row["steps"] = int(row["steps"])
        row["max_iterations_per_step"] = int(row["max_iterations_per_step"])
        row["mean_iterations_per_step"] = _number(row["mean_iterations_per_step"])
        row["max_accepted_residual"] = _number(row["max_accepted_residual"])
        with open(out / "results.csv", newline="") as f:
            reader = csv.reader(f)
            header = next(reader)
            peaks = [0.0] * len(header)
            for line in reader:
                peaks = [max(p, abs(float(v))) for p, v in zip(peaks, line)]
        row.update({f"max_abs({h})": p for h, p in zip(header, peaks) if h != "time"})
        return row


def _number(value) -> float:
    """A JSON number as a float; null (a figure the run did not produce) as NaN."""
    return math.nan if value is None else float(value)


def _ssv_text(value) -> str:
    """An SSV value attribute: shortest round-trip text for reals, lower-case booleans."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)
