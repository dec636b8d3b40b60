"""The crowd FMU of a deck file (``<name>Crowd.fmu``, docs/bridge-fmu.md)
through fmpy.

The paper's beam written as a deck file (test_bridge_fmu.py's writer, 401
stations) is packaged as ``PaperBeamCrowd.fmu`` with ``package-fmu --deck``
from the library inside the built HsiWalker.fmu. Checked: ``fmpy validate``
finds no problem; the interface is HsiCrowd's with the file's modes and
sensors; with the same traffic class, seed and duration it draws the same
walker list as HsiCrowd.fmu (the same log lines) and reproduces its
``eta[1..3]``, ``sensor.acceleration.z``, ``crowd.walkers_on_deck`` and
``crowd.vertical_load``, with interaction on and off; invalid input is
refused at ``fmi2ExitInitializationMode`` naming the parameter; a 20-mode
deck's crowd FMU runs.
"""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from fmu_support import FMU_PATH
from hsi_walker.decks import write
from test_bridge_fmu import half_sine_deck, package_fmu, paper_beam_deck
from test_crowd_fmu import Crowd

HSI_CROWD = FMU_PATH.parent / "HsiCrowd.fmu"
COMPARED = ["eta[1]", "eta[2]", "eta[3]", "sensor.acceleration.z", "crowd.vertical_load",
            "sensor.peak_acceleration.z", "sensor.max_running_rms_acceleration.y"]


def package(deck, d: Path, model: str, lib: Path) -> Path:
    out = d / f"{model}.fmu"
    subprocess.run([str(package_fmu()), "--deck", str(deck), "--model", model,
                    "--lib", str(lib), "--out", str(out)],
                   check=True, capture_output=True, text=True)
    return out


@pytest.fixture(scope="module")
def library(tmp_path_factory, fmu_path) -> Path:
    if not package_fmu().is_file():
        pytest.fail(f"{package_fmu()} does not exist: build it with ./build-fmu", pytrace=False)
    lib = tmp_path_factory.mktemp("crowd-lib") / "libhsi_walker.so"
    with zipfile.ZipFile(fmu_path) as z:
        lib.write_bytes(z.read("binaries/linux64/HsiWalker.so"))
    return lib


@pytest.fixture(scope="module")
def paper_crowd(tmp_path_factory, library) -> Path:
    """PaperBeamCrowd.fmu from the paper's beam as a deck file."""
    d = tmp_path_factory.mktemp("paper-crowd")
    deck = d / "paper beam.toml"
    write(paper_beam_deck(), deck)
    return package(deck, d, "PaperBeamCrowd", library)


@pytest.fixture(scope="module")
def unpacked(paper_crowd, tmp_path_factory):
    from fmpy import extract, read_model_description

    mine = (extract(str(paper_crowd), unzipdir=str(tmp_path_factory.mktemp("mine"))),
            read_model_description(str(paper_crowd)))
    theirs = (extract(str(HSI_CROWD), unzipdir=str(tmp_path_factory.mktemp("theirs"))),
              read_model_description(str(HSI_CROWD)))
    return mine, theirs


def test_package_fmu_writes_the_crowd_beside_the_two_others(tmp_path, library):
    deck = tmp_path / "bridge.toml"
    write(paper_beam_deck(), deck)
    out = subprocess.run([str(package_fmu()), "--deck", str(deck), "--lib", str(library)],
                         check=True, capture_output=True, text=True,
                         env={"CARGO_TARGET_DIR": str(tmp_path)}).stdout.split()
    assert [Path(p).name for p in out] == ["PaperBeam.fmu", "PaperBeamDeck.fmu",
                                           "PaperBeamCrowd.fmu"], out
    with zipfile.ZipFile(out[2]) as z:
        assert z.read("resources/deck.toml") == deck.read_bytes()
        assert "binaries/linux64/PaperBeamCrowd.so" in z.namelist()


def test_fmpy_validate_finds_no_problem(paper_crowd):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(paper_crowd)) == []


def test_the_interface_is_hsi_crowds_on_the_files_deck(unpacked):
    (_, md), (_, hsi) = unpacked
    mine = {v.name: v for v in md.modelVariables}
    assert md.coSimulation.modelIdentifier == "PaperBeamCrowd"
    for v in hsi.modelVariables:
        if v.name in ("deck.length", "deck.width", "deck.mass_per_area"):
            assert v.name not in mine, v.name
            continue
        assert v.name in mine, v.name
        m = mine[v.name]
        assert (m.type, m.causality, m.variability, m.start) == (
            v.type, v.causality, v.variability, v.start), v.name
        if not v.name.startswith(("deck.", "eta", "sensor.x", "sensor.y")):
            assert (m.unit, m.description) == (v.unit, v.description), v.name
    assert float(mine["sensor.x"].start) == 25.0 and float(mine["sensor.y"].start) == 0.0
    assert float(mine["deck.frequency[1]"].start) == 0.7
    assert float(mine["deck.damping_ratio[2]"].start) == 0.005
    assert sum(n.startswith("eta[") for n in mine) == 3
    for part in ("displacement", "velocity", "acceleration"):
        for c in "xyz":
            assert mine[f"sensor.quarter_edge.{part}.{c}"].causality == "output"


def run(unpacked_fmu, model, reals, integers, interaction, stop, h):
    """The walker list's log lines and, per communication point from t = h,
    the compared outputs and crowd.walkers_on_deck."""
    path, md = unpacked_fmu
    crowd = Crowd(path, md, reals, integers, interaction=interaction, model=model)
    crowd.start()
    lines = crowd.walker_lines()
    rows = []
    for _ in range(int(round(stop / h))):
        crowd.step(h)
        rows.append(np.concatenate([crowd.real(COMPARED),
                                    [crowd.integer("crowd.walkers_on_deck")]]))
    crowd.close()
    return lines, np.array(rows)


# The splines through 0.125 m stations interpolate the half-sines to about
# 1e-10 of the peaks (docs/deck-file.md, "Accuracy"); both FMUs run the same
# engine at the same tolerance (1e-10) over the same breaks, so what is
# left is the interpolation's. Measured with TC2 (40 walkers), seed 4, 3
# standing people, 20 s, relative to each peak: eta[1..3] 1.0e-11 to
# 2.2e-11, sensor.acceleration.z 4.8e-10, crowd.vertical_load 1.8e-11 with
# interaction; 6.6e-12 to 1.1e-11, 9.8e-11 and 2.7e-14 with moving forces.
# The response metrics sensor.peak_acceleration.z and
# sensor.max_running_rms_acceleration.y: 2.6e-10 and 5.5e-12 with
# interaction, 8.0e-11 and 5.7e-12 without.
# 5e-9 bounds it.
TOLERANCE = 5e-9


@pytest.mark.parametrize("interaction", [True, False])
def test_the_papers_beam_as_a_deck_file_reproduces_hsi_crowd(unpacked, interaction):
    mine, theirs = unpacked
    reals = {"traffic.duration": 20.0}
    integers = {"traffic.class": 2, "traffic.seed": 4, "standing.count": 3}
    stop, h = 20.0, 0.05
    a_lines, a = run(mine, "PaperBeamCrowd", reals, integers, interaction, stop, h)
    b_lines, b = run(theirs, "HsiCrowd", reals, integers, interaction, stop, h)
    assert len(b_lines) > 20 and a_lines == b_lines
    assert np.array_equal(a[:, -1], b[:, -1]), "crowd.walkers_on_deck"
    assert b[:, -1].max() >= 5
    peak = np.abs(b[:, :-1]).max(axis=0)
    deviation = np.abs(a[:, :-1] - b[:, :-1]).max(axis=0) / peak
    print(f"interaction {interaction}: relative deviation of {COMPARED}: {deviation.tolist()}")
    assert np.all(deviation < TOLERANCE), deviation


def test_each_sensor_of_the_file_has_the_sensor_points_metrics(unpacked):
    # quarter_edge (12.5 m, 1.5 m) sees what the sensor point sees there:
    # the same shapes, samples and arithmetic, so the same bits.
    mine, _ = unpacked
    path, md = mine
    names = [f"{kind}.{c}" for kind in ("peak_acceleration", "running_rms_acceleration",
                                        "max_running_rms_acceleration") for c in "yz"]
    crowd = Crowd(path, md, {"sensor.x": 12.5, "sensor.y": 1.5, "traffic.duration": 4.0},
                  {"traffic.class": 2}, model="PaperBeamCrowd")
    crowd.start()
    for _ in range(8):
        crowd.step(0.5)
    point = crowd.real([f"sensor.{n}" for n in names])
    named = crowd.real([f"sensor.quarter_edge.{n}" for n in names])
    crowd.close()
    assert np.all(point > 0.0), point
    assert np.array_equal(point, named), (point, named)


def test_invalid_input_is_refused_at_the_end_of_initialization(unpacked):
    from fmpy.fmi1 import FMICallException

    (path, md), _ = unpacked
    for reals, integers, name, valid in [
        ({"sensor.x": 50.5}, {}, "sensor.x", "length = 50"),
        ({"sensor.y": -2.5}, {}, "sensor.y", "width/2"),
        ({"traffic.density": -1.0}, {"traffic.class": 0}, "traffic.density", ""),
        ({}, {"standing.count": -2}, "standing.count", ""),
    ]:
        crowd = Crowd(path, md, reals, integers, model="PaperBeamCrowd")
        with pytest.raises(FMICallException):
            crowd.start()
        errors = [text for status, _, text in crowd.messages if status >= 3]
        assert any(name in text and valid in text for text in errors), crowd.messages
        crowd.fmu.freeInstance()


def test_a_20_mode_decks_crowd_validates_and_runs(tmp_path, library):
    from fmpy import read_model_description, simulate_fmu
    from fmpy.validation import validate_fmu

    deck = tmp_path / "twenty.toml"
    write(half_sine_deck("Twenty", 20), deck)
    out = package(deck, tmp_path, "TwentyCrowd", library)
    assert validate_fmu(str(out)) == []
    md = read_model_description(str(out))
    eta = [v.name for v in md.modelVariables if v.name.startswith("eta[")]
    assert eta == [f"eta[{k}]" for k in range(1, 21)]
    names = eta + ["sensor.mid.acceleration.z", "sensor.acceleration.z", "crowd.walkers_on_deck"]
    res = simulate_fmu(str(out), stop_time=3.0, output_interval=0.05,
                       start_values={"traffic.class": 1, "traffic.duration": 3.0}, output=names)
    values = np.array([res[n] for n in names[:-1]])
    assert np.all(np.isfinite(values)) and np.max(np.abs(values[0])) > 0
    assert res["crowd.walkers_on_deck"].max() > 0
