"""UvlmAero.fmu behaves exactly like the Rust library behind it.

References come from `examples/uvlm_reference.rs`, which drives `uvlm_fmu::vlm` directly.
"""

import importlib.util

import numpy as np
from fmpy import simulate_fmu

COLUMNS = ["CL", "CDi", "CM", "Q[1]", "Q[2]"]


def relative_error(computed, reference):
    """Largest |computed - reference| relative to the largest |reference| of the column (at least 1)."""
    scale = max(1.0, float(np.max(np.abs(reference))))
    return float(np.max(np.abs(np.asarray(computed) - np.asarray(reference)))) / scale


def test_simulate_fmu_with_harmonic_pitch_equals_the_library_to_1e_10(uvlm_aero_fmu, rust_reference):
    ref = rust_reference("prescribed-pitch")
    rows = np.array(ref["rows"])
    col = {name: i for i, name in enumerate(ref["columns"])}
    dt = ref["dt"]
    n = len(rows) - 1
    # The contract places the wing at the motion set before the step for the END of the step, so
    # the input held over [t_k, t_k + dt] is the prescribed motion at t_k + dt.
    signal = np.zeros(n + 1, dtype=[("time", np.float64), ("q[2]", np.float64), ("qdot[2]", np.float64)])
    signal["time"] = np.arange(n + 1) * dt
    signal["q[2]"][:n] = rows[1:, col["q[2]"]]
    signal["qdot[2]"][:n] = rows[1:, col["qdot[2]"]]
    signal["q[2]"][n] = rows[n, col["q[2]"]]
    signal["qdot[2]"][n] = rows[n, col["qdot[2]"]]
    result = simulate_fmu(uvlm_aero_fmu, start_time=0.0, stop_time=n * dt, output_interval=dt,
                          start_values=ref["aero"], input=signal, output=COLUMNS)
    assert len(result) == n + 1
    assert np.allclose(result["time"], rows[:, col["time"]], rtol=0, atol=1e-12)
    for name in COLUMNS:
        error = relative_error(result[name], rows[:, col[name]])
        print(f"{name}: max |fmpy - library| / scale = {error:.3e}")
        assert error <= 1e-10, name
    # The case is not trivial: the lift oscillates with the pitch.
    assert np.ptp(result["CL"][n // 2:]) > 0.02


def load_example(repo):
    spec = importlib.util.spec_from_file_location("fmpy_cosim", repo / "examples" / "fmpy_cosim.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_fmpy_cosim_example_matches_the_library_coupled_answer(repo, uvlm_aero_fmu, rust_reference):
    ref = rust_reference("coupled-pitch-plunge")
    rows = np.array(ref["rows"])
    example = load_example(repo)
    result = example.simulate(uvlm_aero_fmu, aero=ref["aero"], section=ref["section"],
                              initial_state=ref["initial_state"], dt=ref["dt"], steps=len(rows) - 1)
    assert result.shape == rows.shape
    for i, name in enumerate(ref["columns"]):
        error = relative_error(result[:, i], rows[:, i])
        print(f"{name}: max |fmpy loop - library| / scale = {error:.3e}")
        assert error <= 1e-9, name
    # The coupled wing really moves: the pitch disturbance oscillates and decays or grows visibly.
    alpha = rows[:, 7]
    assert np.ptp(alpha) > 0.01


def test_fmpy_cosim_converges_to_the_library_strongly_coupled_answer(repo, uvlm_aero_fmu, rust_reference):
    """The loose fmpy loop lags the loads by one step, so it differs from the library's strongly
    coupled answer (UvlmAero and PitchPlunge in the in-process master) by O(dt): the difference in
    the motion must be small and halve with the step."""
    example = load_example(repo)
    errors = {}
    for dt in (0.0125, 0.00625):
        strong = np.array(rust_reference("master-pitch-plunge", dt)["rows"])
        loose_ref = rust_reference("coupled-pitch-plunge", dt)
        loose = example.simulate(uvlm_aero_fmu, aero=loose_ref["aero"], section=loose_ref["section"],
                                 initial_state=loose_ref["initial_state"], dt=dt, steps=len(strong) - 1)
        assert loose.shape == strong.shape
        for i, name in ((6, "h"), (7, "alpha")):
            errors[dt, name] = float(np.max(np.abs(loose[:, i] - strong[:, i])) / np.max(np.abs(strong[:, i])))
        print(f"dt = {dt} s: max |loose - strong| / peak: h {errors[dt, 'h']:.4f}, alpha {errors[dt, 'alpha']:.4f}")
    # Measured on the converged loads of issue 10: h 0.027 -> 0.015, alpha 0.116 -> 0.062.
    for name in ("h", "alpha"):
        assert errors[0.00625, name] < 0.08, name
        assert errors[0.0125, name] / errors[0.00625, name] > 1.6, name
