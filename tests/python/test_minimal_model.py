"""A model of another crate on the library's framework: the first-order lag
of tests/minimal-fmu, built, packaged, validated by `fmpy validate` and
simulated by fmpy against its exact solution.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fmu_support import REPO

CRATE = "minimal-fmu"
X0, TAU = 3.0, 0.25
# u steps from 0 to U at T_STEP, a communication point.
U, T_STEP = 2.0, 1.0


def exact_x(t: np.ndarray) -> np.ndarray:
    """x of dx/dt = (u - x) / TAU, x(0) = X0, for the step in u."""
    x_step = X0 * np.exp(-T_STEP / TAU)
    after = U + (x_step - U) * np.exp(-(t - T_STEP) / TAU)
    return np.where(t < T_STEP, X0 * np.exp(-t / TAU), after)


@pytest.fixture(scope="module")
def lag_fmu(tmp_path_factory) -> Path:
    """The crate built (debug profile, sharing target/) and packaged."""
    subprocess.run(["cargo", "build", "--locked", "--quiet", "-p", CRATE], cwd=REPO, check=True)
    target = Path(os.environ.get("CARGO_TARGET_DIR") or "target")
    debug = (target if target.is_absolute() else REPO / target) / "debug"
    suffix = {"darwin": ".dylib", "win32": ".dll"}.get(sys.platform, ".so")
    prefix = "" if sys.platform == "win32" else "lib"
    fmu = tmp_path_factory.mktemp("lag") / "Lag.fmu"
    package = [str(debug / "package-lag"), str(debug / f"{prefix}minimal_fmu{suffix}"), str(fmu)]
    subprocess.run(package, check=True)
    return fmu


def test_fmpy_validate_reports_no_problems(lag_fmu):
    result = subprocess.run(
        [sys.executable, "-m", "fmpy", "validate", str(lag_fmu)], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "No problems found" in result.stdout, result.stdout


def test_fmpy_simulation_follows_the_exact_solution(lag_fmu):
    from fmpy import simulate_fmu

    signal = np.array(
        [(0.0, 0.0), (T_STEP, 0.0), (T_STEP, U), (3.0, U)],
        dtype=[("time", np.float64), ("u", np.float64)],
    )
    result = simulate_fmu(
        str(lag_fmu),
        start_time=0.0,
        stop_time=3.0,
        output_interval=0.1,
        start_values={"x0": X0, "tau": TAU},
        input=signal,
        output=["x"],
    )
    t = result["time"]
    assert t[-1] == pytest.approx(3.0)
    np.testing.assert_allclose(result["x"], exact_x(t), rtol=0, atol=1e-12)


def test_output_derivatives_are_the_exact_ones(lag_fmu):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    description = read_model_description(str(lag_fmu))
    vr = {v.name: v.valueReference for v in description.modelVariables}
    unzipped = extract(str(lag_fmu))
    fmu = FMU2Slave(
        guid=description.guid,
        unzipDirectory=unzipped,
        modelIdentifier=description.coSimulation.modelIdentifier,
        instanceName="lag",
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["x0"], vr["tau"]], [X0, TAU])
    fmu.exitInitializationMode()
    fmu.setReal([vr["u"]], [U])
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5)
    (x,) = fmu.getReal([vr["x"]])
    rates = fmu.getRealOutputDerivatives([vr["x"], vr["x"]], [1, 2])
    fmu.terminate()
    fmu.freeInstance()
    expected_x = U + (X0 - U) * np.exp(-0.5 / TAU)
    assert x == pytest.approx(expected_x, rel=1e-14)
    rate = (U - expected_x) / TAU
    np.testing.assert_allclose(rates, [rate, -rate / TAU], rtol=1e-13)
