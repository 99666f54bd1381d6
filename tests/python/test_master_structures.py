"""One UvlmAero.fmu, the same file byte for byte, coupled by `uvlm-fmu simulate` with
PitchPlunge.fmu, with ModalWing.fmu and with a structural FMU built here by pythonfmu."""

import csv
import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def read_results(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {name: data[:, i] for i, name in enumerate(header)}


def system(repo, example, tmp_path, replacements):
    text = (repo / "examples" / example).read_text()
    for old, new in replacements:
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / example
    path.write_text(text)
    return path


def simulate(binary, ssd, out, *extra):
    result = subprocess.run(
        [str(binary), "simulate", str(ssd), "--out", str(out), *extra],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    return read_results(out / "results.csv")


def build_python_fmu(tmp_path):
    """pythonfmu build of tests/python/models/PyPitchPlunge.py, with FMU-state support."""
    subprocess.run(
        [sys.executable, "-m", "pythonfmu", "build", "-f", str(HERE / "models" / "PyPitchPlunge.py"),
         "-d", str(tmp_path), "--handle-state"],
        check=True,
    )
    fmu = tmp_path / "PyPitchPlunge.fmu"
    assert fmu.exists()
    return fmu


def test_one_aero_fmu_with_three_structures(repo, release_binary, fmu_dir, tmp_path):
    aero = fmu_dir / "UvlmAero.fmu"
    digest = sha256(aero)
    python_fmu = build_python_fmu(tmp_path)
    shutil.copy(repo / "examples" / "goland_modes.json", tmp_path / "goland_modes.json")
    common = [("../fmu/UvlmAero.fmu", str(aero))]
    # Below the flutter speed, where the response is not dominated by an exponential growth
    # whose rate the held (not ramped) loads of the Python structure would shift.
    subcritical = [('name="U"><ssv:Real value="28"/>', 'name="U"><ssv:Real value="15"/>')]

    rigid = system(repo, "rigid_wing_flutter.ssd", tmp_path,
                   common + subcritical + [("../fmu/PitchPlunge.fmu", str(fmu_dir / "PitchPlunge.fmu"))])
    ours = simulate(release_binary, rigid, tmp_path / "pitch_plunge", "--step", "0.005", "--stop", "1")

    py_dir = tmp_path / "py"
    py_dir.mkdir()
    python_system = system(repo, "rigid_wing_flutter.ssd", py_dir,
                           common + subcritical + [("../fmu/PitchPlunge.fmu", str(python_fmu))])
    # PitchPlunge's phi has no counterpart in the linear Python model (0 in the example).
    python_system.write_text(python_system.read_text().replace(
        '<ssv:Parameter name="phi"><ssv:Real value="0"/></ssv:Parameter>', ""))
    theirs = simulate(release_binary, python_system, tmp_path / "python", "--step", "0.005", "--stop", "1")

    elastic = system(repo, "elastic_wing.ssd", tmp_path,
                     common + [("../fmu/ModalWing.fmu", str(fmu_dir / "ModalWing.fmu"))])
    modal = simulate(release_binary, elastic, tmp_path / "modal", "--step", "0.005", "--stop", "0.25")

    assert sha256(aero) == digest, "UvlmAero.fmu unchanged: the same file served all three"
    # The Python structure is PitchPlunge linearized (alpha stays below 0.01 rad here) with held
    # instead of ramped loads: the pitch histories agree to a few per cent of their amplitude.
    scale = np.max(np.abs(ours["structure.q[2]"]))
    difference = np.max(np.abs(ours["structure.q[2]"] - theirs["structure.q[2]"]))
    print(f"pythonfmu structure vs PitchPlunge.fmu: max |alpha difference| {difference:.3e} rad, "
          f"{difference / scale:.2%} of the amplitude {scale:.3e} rad")
    assert scale > 5e-3
    assert difference < 0.1 * scale
    assert np.all(np.isfinite(modal["structure.q[1]"])) and np.ptp(modal["structure.q[2]"]) > 0
