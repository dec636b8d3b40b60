"""The FMUs of a deck file (docs/bridge-fmu.md) through fmpy.

The paper's beam (eq. 15) is written here as a deck file with the project's
deck-file writer, from the analytic half-sines at 401 stations (0.125 m), and
packaged with ``package-fmu --deck`` from the library inside the built
HsiWalker.fmu. Checked: ``fmpy validate`` finds no problem in either FMU;
the bridge FMU reproduces HsiWalker.fmu's ``eta[1..3]`` and contact force,
also with ``deck.frequency[1]`` changed in both; the sensors are the
analytic shapes at their points times the modal accelerations; an edited
deck table in the resources is refused at instantiation with the reason.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from fmu_support import FMU_PATH, REPO

from hsi_walker.decks import Deck, Mode, Sensor, write

L, W, RHO = 50.0, 4.0, 200.0
STATIONS = 401
SENSORS = [Sensor("mid", 25.0, 0.0), Sensor("quarter_edge", 12.5, 1.5)]


def paper_beam_deck() -> Deck:
    x = [L * i / (STATIONS - 1) for i in range(STATIONS)]
    s = [math.sin(math.pi * xi / L) for xi in x]
    s[0] = s[-1] = 0.0
    half = RHO * W * L / 2
    modes = [
        Mode(0.7, 0.005, half, {"uz": s}, label="vertical"),
        Mode(1.4, 0.005, half, {"uy": s}, label="lateral"),
        Mode(1.4, 0.005, RHO * L * W**3 / 24, {"rx": s}, label="torsion"),
    ]
    return Deck("PaperBeam", L, W, x, modes, sensors=SENSORS)


def package_fmu() -> Path:
    target = Path(os.environ.get("CARGO_TARGET_DIR") or REPO / "target")
    if not target.is_absolute():
        target = REPO / target
    return target / "release" / "package-fmu"


@pytest.fixture(scope="module")
def bridge(tmp_path_factory, fmu_path) -> dict[str, Path]:
    """PaperBeam.fmu and PaperBeamDeck.fmu, packaged from the deck file with
    the library inside HsiWalker.fmu."""
    tool = package_fmu()
    if not tool.is_file():
        pytest.fail(f"{tool} does not exist: build it with ./build-fmu", pytrace=False)
    d = tmp_path_factory.mktemp("bridge")
    deck = d / "paper beam.toml"
    write(paper_beam_deck(), deck)
    with zipfile.ZipFile(fmu_path) as z:
        (d / "libhsi_walker.so").write_bytes(z.read("binaries/linux64/HsiWalker.so"))
    fmus = {}
    for name in ("PaperBeam", "PaperBeamDeck"):
        out = d / f"{name}.fmu"
        subprocess.run(
            [str(tool), "--deck", str(deck), "--model", name,
             "--lib", str(d / "libhsi_walker.so"), "--out", str(out)],
            check=True, capture_output=True, text=True,
        )
        fmus[name] = out
    return fmus


def test_fmpy_validate_finds_no_problem(bridge):
    from fmpy.validation import validate_fmu

    for name, path in bridge.items():
        assert validate_fmu(str(path)) == [], name


def test_the_table_is_in_the_resources_and_the_interface_is_hsi_walkers(bridge, model_description):
    from fmpy import read_model_description

    with zipfile.ZipFile(bridge["PaperBeam"]) as z:
        assert "resources/deck.toml" in z.namelist()
        assert "binaries/linux64/PaperBeam.so" in z.namelist()
    md = read_model_description(str(bridge["PaperBeam"]))
    mine = {v.name: v for v in md.modelVariables}
    assert md.coSimulation.modelIdentifier == "PaperBeam"
    for v in model_description.modelVariables:
        if v.name.startswith(("deck.", "eta")):
            # The deck's own: the file's modes replace the beam's parameters.
            assert v.name in mine or v.name.startswith(("deck.length", "deck.width", "deck.mass")), v.name
            continue
        assert v.name in mine, v.name
        assert (mine[v.name].causality, mine[v.name].unit, mine[v.name].description) == (
            v.causality, v.unit, v.description), v.name
    assert float(mine["deck.frequency[2]"].start) == 1.4
    assert float(mine["deck.damping_ratio[3]"].start) == 0.005
    for part in ("displacement", "velocity", "acceleration"):
        for c in "xyz":
            assert f"sensor.quarter_edge.{part}.{c}" in mine


ETA_AND_FORCE = ["eta[1]", "eta[2]", "eta[3]", "contact.force.z"]


def simulate(path, start_values, stop=42.0, extra=()):
    from fmpy import simulate_fmu

    return simulate_fmu(str(path), stop_time=stop, output_interval=0.01,
                        start_values=start_values, output=ETA_AND_FORCE + list(extra))


def relative_deviation(a, b) -> list[float]:
    return [float(np.max(np.abs(a[n] - b[n])) / np.max(np.abs(b[n]))) for n in ETA_AND_FORCE]


# The splines through 0.125 m stations interpolate the half-sines to about
# 1e-10 of the peaks (h^4; docs/deck-file.md, "Accuracy"). Both FMUs run the
# same engine at the default tolerance and land on the same breaks, so the
# difference is the interpolation's: measured 1.2e-10 of the peak of eta[1]
# and below 1e-11 for the others; 1e-9 bounds it.
TOLERANCE = 1e-9


def test_the_bridge_fmu_reproduces_hsi_walker(bridge, fmu_path):
    mine = simulate(bridge["PaperBeam"], {})
    theirs = simulate(fmu_path, {})
    deviation = relative_deviation(mine, theirs)
    print("eta[1..3], contact.force.z relative deviation:", deviation)
    assert max(deviation) < TOLERANCE, deviation


def test_a_changed_frequency_acts_as_in_hsi_walker(bridge, fmu_path):
    changed = {"deck.frequency[1]": 1.9, "deck.damping_ratio[1]": 0.02}
    mine = simulate(bridge["PaperBeam"], changed, stop=20.0)
    theirs = simulate(fmu_path, changed, stop=20.0)
    deviation = relative_deviation(mine, theirs)
    print("with deck.frequency[1] = 1.9 Hz:", deviation)
    assert max(deviation) < TOLERANCE, deviation
    untouched = simulate(bridge["PaperBeam"], {}, stop=20.0)
    change = np.max(np.abs(mine["eta[1]"] - untouched["eta[1]"])) / np.max(np.abs(untouched["eta[1]"]))
    assert change > 0.05, change


def test_sensors_are_the_shapes_at_their_points_times_the_modal_state(bridge):
    names = [f"sensor.{s.name}.acceleration.{c}" for s in SENSORS for c in "yz"]
    res = simulate(bridge["PaperBeam"], {}, stop=15.0,
                   extra=names + ["eta_ddot[1]", "eta_ddot[2]", "eta_ddot[3]"])
    a1, a2, a3 = res["eta_ddot[1]"], res["eta_ddot[2]"], res["eta_ddot[3]"]
    scale = np.max(np.abs(a1))
    for sensor in SENSORS:
        s = math.sin(math.pi * sensor.x / L)
        z = s * a1 + sensor.y * s * a3
        y = s * a2
        # Both points lie on stations, where the splines take the table's
        # values: exact up to rounding.
        assert np.max(np.abs(res[f"sensor.{sensor.name}.acceleration.z"] - z)) <= 1e-13 * scale
        assert np.max(np.abs(res[f"sensor.{sensor.name}.acceleration.y"] - y)) <= 1e-13 * scale


def test_each_sensor_has_the_response_metrics_of_its_acceleration(bridge):
    # The walker crossing the deck file's beam; the metrics sample the
    # acceleration every 1 ms from the dense output, the record below is the
    # exact acceleration the FMU reports at 1 ms communication points: the
    # same instants (hsi_walker.comfort.metrics, zero before t = 0).
    from hsi_walker.comfort import metrics as recorded

    from hsi_walker.comfort import weighting

    kinds = ("peak_acceleration", "running_rms_acceleration", "max_running_rms_acceleration",
             "mtvv")
    names = [f"sensor.{s.name}.{k}.{c}" for s in SENSORS for k in kinds for c in "yz"]
    motion = [f"sensor.{s.name}.acceleration.{c}" for s in SENSORS for c in "yz"]
    from fmpy import simulate_fmu

    def run(h):
        return simulate_fmu(str(bridge["PaperBeam"]), stop_time=12.0, output_interval=h,
                            output=names + motion)

    fine, coarse = run(1e-3), run(0.1)
    grid = np.arange(fine["time"].size) * 1e-3
    assert np.allclose(fine["time"], grid, rtol=0, atol=1e-9)
    for sensor in SENSORS:
        for c in "yz":
            a = fine[f"sensor.{sensor.name}.acceleration.{c}"]
            scale = np.max(np.abs(a))
            t = np.concatenate(([-1.0, 0.0], grid))
            signal = np.concatenate(([0.0, 0.0], a))
            _, running = recorded.running_rms(t, signal, at=grid)
            weighted = weighting.weigh(t, signal, {"y": "Wd", "z": "Wk"}[c])
            _, weighted_running = recorded.running_rms(t, weighted, at=grid)
            expected = {"peak_acceleration": np.maximum.accumulate(np.abs(a)),
                        "running_rms_acceleration": running,
                        "max_running_rms_acceleration": np.maximum.accumulate(running),
                        "mtvv": np.maximum.accumulate(weighted_running)}
            for kind, values in expected.items():
                got = fine[f"sensor.{sensor.name}.{kind}.{c}"]
                assert np.max(np.abs(got - values)) < 1e-7 * scale, (sensor.name, kind, c)
    # The same values on a 0.1 s grid, bit for bit.
    stride = 100
    for n in names:
        assert np.array_equal(coarse[n], fine[n][::stride][: coarse[n].size]), n


REFUSAL = r"""
import sys
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.logging import addLoggerProxy
from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, calloc, free
from ctypes import byref
def log(env, instance, status, category, message):
    print(message.decode())
callbacks = fmi2CallbackFunctions()
callbacks.logger = fmi2CallbackLoggerTYPE(log)
callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
addLoggerProxy(byref(callbacks))
md = read_model_description(sys.argv[1])
fmu = FMU2Slave(guid=md.guid, unzipDirectory=sys.argv[1], modelIdentifier="PaperBeam", instanceName="x")
try:
    fmu.instantiate(callbacks=callbacks)
except Exception as e:
    print("refused:", e)
else:
    print("instantiated")
"""


def test_an_edited_deck_table_is_refused_at_instantiation(bridge, tmp_path):
    from fmpy import extract

    unpacked = Path(extract(str(bridge["PaperBeam"]), unzipdir=str(tmp_path / "fmu")))
    run = lambda: subprocess.run([sys.executable, "-c", REFUSAL, str(unpacked)],
                                 capture_output=True, text=True, timeout=120).stdout
    assert "instantiated" in run()
    table = unpacked / "resources" / "deck.toml"
    table.write_text(table.read_text().replace("frequency = 0.7", "frequency = 0.75", 1))
    out = run()
    assert "refused" in out and "does not match" in out and "resources" in out, out
    table.unlink()
    out = run()
    assert "refused" in out and "cannot read the deck table" in out, out
    shutil.rmtree(unpacked, ignore_errors=True)


def half_sine_deck(name: str, modes: int, stations: int = 201) -> Deck:
    """`modes` half-sines over the paper's beam: mode k (from 0) vertical,
    lateral or torsional (k % 3) of order k // 3 + 1, at 0.7 (k + 1) Hz."""
    x = [L * i / (stations - 1) for i in range(stations)]
    out = []
    for k in range(modes):
        order = k // 3 + 1
        s = [math.sin(order * math.pi * xi / L) for xi in x]
        s[0] = s[-1] = 0.0
        column = ("uz", "uy", "rx")[k % 3]
        mass = RHO * L * W**3 / 24 if k % 3 == 2 else RHO * W * L / 2
        out.append(Mode(0.7 * (k + 1), 0.01, mass, {column: s}))
    return Deck(name, L, W, x, out, sensors=[Sensor("mid", 25.0, 1.0)])


@pytest.mark.parametrize("modes", [1, 3, 20, 100])
def test_decks_of_1_to_100_modes_package_validate_and_run(tmp_path, fmu_path, modes):
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    name = f"Modes{modes}"
    deck = tmp_path / f"{name}.toml"
    write(half_sine_deck(name, modes), deck)
    with zipfile.ZipFile(fmu_path) as z:
        (tmp_path / "lib.so").write_bytes(z.read("binaries/linux64/HsiWalker.so"))
    out = tmp_path / f"{name}.fmu"
    subprocess.run([str(package_fmu()), "--deck", str(deck), "--model", name,
                    "--lib", str(tmp_path / "lib.so"), "--out", str(out)],
                   check=True, capture_output=True, text=True)
    assert validate_fmu(str(out)) == []
    names = [f"eta[{k}]" for k in range(1, modes + 1)] + ["sensor.mid.acceleration.z"]
    # The last mode's frequency set through its parameter.
    res = simulate_fmu(str(out), stop_time=4.0, output_interval=0.01,
                       start_values={f"deck.frequency[{modes}]": 0.7 * modes + 0.05},
                       output=names)
    eta = np.array([res[n] for n in names[:-1]])
    assert eta.shape == (modes, len(res["time"]))
    assert np.all(np.isfinite(eta)) and np.max(np.abs(eta[0])) > 0
    assert np.all(np.isfinite(res["sensor.mid.acceleration.z"]))


def test_the_deck_with_ports_reproduces_hsi_deck(bridge, fmu_path):
    from fmpy import simulate_fmu

    hsi_deck = Path(fmu_path).with_name("HsiDeck.fmu")
    load = {"walker[1].force.z": -800.0, "walker[1].force.y": 25.0, "walker[1].mass": 70.0,
            "walker[1].point.x": 18.06, "walker[1].point.y": 0.4,
            "walker[1].footprint.x": 18.06, "walker[1].footprint.y": 0.4}
    names = ["eta[1]", "eta[2]", "eta[3]", "walker[1].load.z"]
    runs = [simulate_fmu(str(p), stop_time=10.0, output_interval=0.01, start_values=load,
                         output=names) for p in (bridge["PaperBeamDeck"], hsi_deck)]
    deviation = [float(np.max(np.abs(runs[0][n] - runs[1][n])) / np.max(np.abs(runs[1][n])))
                 for n in names]
    print("eta[1..3], walker[1].load.z relative deviation:", deviation)
    # A force between two stations: the splines' interpolation error.
    assert max(deviation) < TOLERANCE, deviation
