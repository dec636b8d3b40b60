"""examples/comfort/run: usage errors (exit 2, nothing run), the JSON keys, and the
simulation path's plumbing on a scripted stand-in of the crowd FMU.

The stand-in (other_tool/scripted_crowd.py) has the crowd FMU's variables and
reads, for traffic class k and seed s,

    a_z = A sin(2 pi 1.25 t),  a_y = A/4 sin(2 pi 0.625 t),
    A = 0.05 k (1 + (s mod 10) / 10) (0.8 with interaction, 1 without),

so peak = A (the sine's crests fall on the 0.01 s grid) and the maximum 1-s
running RMS of A sin(w t) is A sqrt((1 + |sin w T| / (w T)) / 2): with
w T = 2.5 pi (vertical) and 1.25 pi (lateral).
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
DRIVER = REPO / "examples" / "comfort" / "comfort.py"


def comfort(*args, cwd=None):
    environment = {**os.environ, "PYTHONPATH": str(REPO / "python")}
    environment.pop("HSI_CROWD_FMU", None)
    return subprocess.run([sys.executable, str(DRIVER), *map(str, args)], capture_output=True,
                          text=True, env=environment, cwd=cwd or REPO)


@pytest.fixture(scope="session")
def scripted_crowd(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("scripted_crowd")
    script = Path(__file__).parent / "other_tool" / "scripted_crowd.py"
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(script),
                    "--dest", str(out)], check=True, capture_output=True)
    return out / "ScriptedCrowd.fmu"


def expected_seed(seed, k, r):
    # SeedSequence(seed, spawn_key=(k, r)), first 32-bit word, into 1..2^31 - 1.
    word = np.random.SeedSequence(seed, spawn_key=(k, r)).generate_state(1, np.uint32)[0]
    return int(word) % (2**31 - 1) + 1


def scripted_amplitude(k, s, interaction):
    return 0.05 * k * (1 + (s % 10) / 10) * (0.8 if interaction else 1.0)


def harmonic_rms(a, w_t):
    return a * math.sqrt((1 + abs(math.sin(w_t)) / w_t) / 2)


def percentile(values, q):
    # Linear between order statistics: rank q/100 (n - 1).
    v = sorted(values)
    rank = q / 100 * (len(v) - 1)
    lo = math.floor(rank)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (rank - lo)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--traffic", "TC6"], "--traffic 'TC6': unknown traffic class"),
        (["--traffic", "TC1,tc2"], "--traffic 'tc2': unknown traffic class"),
        (["--method", "fast"], "--method 'fast': expected one of both, simulation, hivoss"),
        (["--method", "hivoss", "deck.lenght=40"], "unknown parameter 'deck.lenght'"),
        (["--method", "hivoss", "deck.length=0"], r"deck.length = 0: out of range, expected a finite number > 0"),
        (["--method", "hivoss", "deck.damping_ratio[2]=1"], r"deck.damping_ratio\[2\] = 1: out of range"),
        (["--method", "hivoss", "deck.damping_ratio[1]=0"], r"deck.damping_ratio\[1\] = 0: the hand method needs"),
        (["--method", "hivoss", "deck.width=wide"], "deck.width = 'wide': expected a number"),
        (["--method", "hivoss", "deck.length"], "'deck.length': expected NAME=VALUE"),
        (["--method", "hivoss", "deck.length=4", "deck.length=5"], "deck.length is given twice"),
        (["--method", "hivoss", "traffic.seed=3"], "traffic.seed cannot be set: it is set by --seed"),
        (["--method", "hivoss", "sensor.y=1"], "sensor.y: the hand method takes only the deck"),
        (["--duration", "1"], "--duration 1: expected more than the 1 s running-RMS window"),
        (["--step", "0"], "--step 0: expected a step > 0"),
        (["--duration", "10", "--settle", "9.5"], "--settle 9.5: expected a time >= 0 that leaves"),
        (["--realisations", "0"], "--realisations 0: expected at least 1"),
        (["--jobs", "0"], "--jobs 0: expected at least 1"),
        (["--percentile", "101"], "--percentile 101: expected a value in"),
        (["--guide", "iso"], "--guide 'iso': expected one of"),
        (["--deck", "x.toml"], "--deck x.toml: "),
        (["--deck", "x.toml", "--method", "simulation"], "--deck x.toml: "),
        (["--deck", "x.toml", "--method", "hivoss", "deck.length=3"], "cannot be combined with --deck"),
        (["--deck", "missing.toml", "--method", "hivoss"], "--deck missing.toml: "),
        (["--fmu", "no/such.fmu"], "the crowd FMU no/such.fmu does not exist"),
        (["--frobnicate"], "unrecognized arguments: --frobnicate"),
        (["--method", "hivoss", "--no-report", "--screenshot", "x.png"], "--screenshot needs the report"),
    ],
)
def test_usage_errors_exit_2_and_run_nothing(tmp_path, args, message):
    report = tmp_path / "report.html"
    r = comfort(*args, "--report", report, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert re.search(message, r.stderr), r.stderr
    assert r.stdout == "" and not report.exists()


@pytest.mark.parametrize(
    "parameter, message",
    [
        ("population.height=2", "unknown parameter 'population.height': the crowd FMU's parameters are"),
        ("standing.count=1.5", "standing.count = '1.5': expected an integer"),
        ("walker.mass=80", "unknown parameter 'walker.mass'"),
        ("deck.length=-1", "deck.length = -1: out of range"),
        ("traffic.density=-1", "the crowd FMU refused the parameters"),
    ],
)
def test_parameters_the_crowd_fmu_refuses_exit_2(tmp_path, scripted_crowd, parameter, message):
    report = tmp_path / "report.html"
    r = comfort("--fmu", scripted_crowd, "--traffic", "TC1", parameter, "--report", report)
    assert r.returncode == 2, r.stderr
    assert re.search(re.escape(message), r.stderr), r.stderr
    assert r.stdout == "" and not report.exists()


@pytest.mark.parametrize(
    "args, message",
    [
        (["--method", "hivoss", "--traffic", "TC0"],
         "--traffic 'TC0': unknown traffic class, expected one of TC1, TC2, TC3, TC4, TC5"),
        # Refused before the FMUs are built.
        (["--deck", "x.toml"], "--deck x.toml: "),
        (["deck.width=0"], "deck.width = 0: out of range"),
    ],
)
def test_the_run_script_refuses_before_anything_is_built_or_run(tmp_path, args, message):
    env = {**os.environ, "HSI_VENV": sys.prefix}
    env.pop("HSI_CROWD_FMU", None)
    r = subprocess.run([str(REPO / "examples" / "comfort" / "run"), *args,
                        "--report", str(tmp_path / "r.html")],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 2, r.stderr
    assert message in r.stderr
    assert "building" not in r.stderr
    assert r.stdout == "" and not (tmp_path / "r.html").exists()


def test_traffic_ranges_and_lists():
    r = comfort("--method", "hivoss", "--json", "--no-report", "--traffic", "TC2..TC4",
                "--traffic", "TC1,TC3")
    assert r.returncode == 0, r.stderr
    classes = [x["traffic_class"] for x in json.loads(r.stdout)["results"]]
    assert classes == ["TC2", "TC3", "TC4", "TC1"]


ROW_KEYS = {
    "traffic_class", "method", "interaction",
    "vertical_peak_acceleration", "vertical_max_running_rms",
    "lateral_peak_acceleration", "lateral_max_running_rms",
    "vertical_weighted_mtvv", "lateral_weighted_mtvv",
    "vertical_comfort_class", "lateral_comfort_class", "comfort_class",
}


def test_hand_method_json_for_the_paper_beam():
    """The paper's beam (L 50, W 4, rho 200, zeta 0.5 %): modes 1 (0.7 Hz) and 2
    (lateral 1.4 Hz) are outside their ranges; torsion at 1.4 Hz has psi = 1/3 and
    a = 3 p / (pi zeta rho), p = 280 n' / 3 (test_hivoss.py). With deck.frequency[1]
    = 1.9 Hz (psi 1): a = 2 280 n' / (pi zeta rho). TC2: n' = 10.8 sqrt(0.005 40) / 200."""
    r = comfort("--method", "hivoss", "--json", "--no-report", "--traffic", "TC2,TC4",
                "deck.frequency[1]=1.9")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert set(out) == {"deck", "settings", "results", "report"}
    assert out["report"] is None
    assert [m["in_critical_range"] for m in out["deck"]["modes"]] == [True, False, True]
    assert out["deck"]["parameters"]["deck.frequency[1]"] == 1.9
    tc2, tc4 = out["results"]
    assert set(tc2) == ROW_KEYS | {"modes"}
    assert (tc2["traffic_class"], tc2["method"], tc2["interaction"]) == ("TC2", "hivoss", None)
    n_eq = 10.8 * math.sqrt(0.005 * 40) / 200
    bending = 2 * 280 * n_eq / math.pi
    assert tc2["vertical_peak_acceleration"] == pytest.approx(bending, rel=1e-8)
    assert tc2["modes"][2]["peak_acceleration"] == pytest.approx(280 * n_eq / math.pi, rel=1e-8)
    assert tc2["lateral_peak_acceleration"] == 0.0
    # The steady harmonic's MTVV: its maximum 1-s running RMS
    # A sqrt((1 + |sin wT| / wT) / 2) times the Wk gain at 1.9 Hz.
    from hsi_walker.comfort.weighting import weighting

    wt = 2 * math.pi * 1.9
    rms = bending * math.sqrt((1 + abs(math.sin(wt)) / wt) / 2)
    assert tc2["vertical_max_running_rms"] == pytest.approx(rms, rel=1e-12)
    gain = float(weighting("Wk").response(1.9))
    # Wk rises through this band: between its gains at 1.6 Hz and 2 Hz.
    assert weighting("Wk").response(1.6) < gain < weighting("Wk").response(2.0)
    assert tc2["vertical_weighted_mtvv"] == pytest.approx(gain * rms, rel=1e-12)
    assert tc2["lateral_weighted_mtvv"] == 0.0
    # a = 560 0.0241495 / pi = 4.30487 m/s^2 >= 2.5: CL4 (HiVoSS 4.3.2).
    assert (tc2["vertical_comfort_class"], tc2["lateral_comfort_class"]) == ("CL4", "CL1")
    n_eq4 = 1.85 * math.sqrt(200) / 200  # d = 1: the dense-crowd formula
    assert tc4["vertical_peak_acceleration"] == pytest.approx(2 * 280 * n_eq4 / math.pi, rel=1e-8)
    assert tc4["comfort_class"] == "CL4"


def test_simulation_json_on_the_scripted_crowd(tmp_path, scripted_crowd):
    r = comfort("--fmu", scripted_crowd, "--json", "--traffic", "TC1", "--traffic", "TC3",
                "--realisations", 2, "--duration", 4, "--seed", 7, "--percentile", 90,
                "--report", tmp_path / "report.html", "deck.length=40")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["report"] == str(tmp_path / "report.html")
    assert out["settings"]["fmu"] == str(scripted_crowd)
    rows = out["results"]
    assert [(x["traffic_class"], x["method"], x["interaction"]) for x in rows] == [
        ("TC1", "hivoss", None), ("TC1", "simulation", True), ("TC1", "simulation", False),
        ("TC3", "hivoss", None), ("TC3", "simulation", True), ("TC3", "simulation", False),
    ]
    for row in rows:
        if row["method"] != "simulation":
            continue
        assert set(row) == ROW_KEYS | {"realisations"}
        k = int(row["traffic_class"][2])
        seeds = [expected_seed(7, k, i) for i in range(2)]
        per = row["realisations"]
        assert [x["seed"] for x in per] == seeds
        assert [x["walkers"] for x in per] == [10 * k, 10 * k]
        amplitudes = [scripted_amplitude(k, s, row["interaction"]) for s in seeds]
        for x, a in zip(per, amplitudes):
            assert x["vertical_peak_acceleration"] == pytest.approx(a, rel=1e-12)
            assert x["lateral_peak_acceleration"] == pytest.approx(a / 4, rel=1e-12)
            assert x["vertical_max_running_rms"] == pytest.approx(
                harmonic_rms(a, 2.5 * math.pi), rel=2e-3)
            assert x["lateral_max_running_rms"] == pytest.approx(
                harmonic_rms(a / 4, 1.25 * math.pi), rel=2e-3)
            assert 0 < x["vertical_weighted_mtvv"] < x["vertical_max_running_rms"]
        peak = percentile(amplitudes, 90)
        assert row["vertical_peak_acceleration"] == pytest.approx(peak, rel=1e-12)
        assert row["lateral_peak_acceleration"] == pytest.approx(peak / 4, rel=1e-12)
        expected_class = "CL" + str(1 + sum(peak >= b for b in (0.5, 1.0, 2.5)))
        assert row["vertical_comfort_class"] == expected_class
    # The deck parameter reaches both methods: the hand method's deck is 40 m long.
    assert out["deck"]["length"] == 40.0


def test_the_table_lists_every_class_and_method(tmp_path, scripted_crowd):
    r = comfort("--fmu", scripted_crowd, "--traffic", "TC2", "--realisations", 1,
                "--duration", 2, "--report", tmp_path / "report.html")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].split()[:2] == ["class", "method"]
    methods = [line[6:25].strip() for line in lines[2:5]]
    assert methods == ["hivoss", "sim. interaction", "sim. moving force"]
    assert [line[25:35].strip() for line in lines[2:5]] == ["resonant", "p95/1", "p95/1"]
    assert all(line.startswith("TC2") for line in lines[2:5])
    assert (tmp_path / "report.html").is_file()



def test_a_deck_file_through_the_command(tmp_path):
    """A 30 m x 2 m simply supported deck file, uz = sin(pi x / L) at 301 stations,
    f = 2.0 Hz (psi 1), zeta 1 %, M = rho W L / 2 with rho = 300: TC3 (d = 0.5,
    n = 30), n' = 10.8 sqrt(0.3) / 60 = 0.0985901, a = 2 280 n' / (pi 0.01 300) = 5.85825."""
    stations = np.linspace(0.0, 30.0, 301)
    uz = np.sin(np.pi * stations / 30.0)
    path = tmp_path / "span.toml"
    path.write_text("\n".join([
        'format = "hsi-deck"', "version = 1", 'name = "Span"', "length = 30.0", "width = 2.0",
        "stations = [" + ", ".join(f"{x:.10g}" for x in stations) + "]", "", "[[mode]]",
        "frequency = 2.0", "damping_ratio = 0.01", "modal_mass = 9000.0",
        "uz = [" + ", ".join(f"{v:.12g}" for v in uz) + "]", ""]))
    r = comfort("--method", "hivoss", "--deck", path, "--traffic", "TC3", "--json",
                "--no-report")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["deck"]["source"] == str(path)
    (row,) = out["results"]
    n_eq = 10.8 * math.sqrt(0.01 * 30) / 60
    assert row["vertical_peak_acceleration"] == pytest.approx(
        2 * 280 * n_eq / (math.pi * 0.01 * 300), rel=1e-4)
    assert row["comfort_class"] == "CL4"


def span_deck(path: Path, comment: str = "") -> Path:
    """A 30 m x 2 m simply supported deck file, uz = sin(pi x / L) at 301 stations,
    f = 2.0 Hz, zeta 1 %, M = 9000 kg."""
    stations = np.linspace(0.0, 30.0, 301)
    uz = np.sin(np.pi * stations / 30.0)
    uz[0] = uz[-1] = 0.0
    path.write_text("\n".join([
        comment, 'format = "hsi-deck"', "version = 1", 'name = "Span"', "length = 30.0",
        "width = 2.0", "stations = [" + ", ".join(f"{x:.10g}" for x in stations) + "]", "",
        "[[mode]]", "frequency = 2.0", "damping_ratio = 0.01", "modal_mass = 9000.0",
        "uz = [" + ", ".join(f"{v:.12g}" for v in uz) + "]", ""]))
    return path


@pytest.fixture(scope="module")
def span_crowd(tmp_path_factory) -> tuple[Path, Path]:
    """The span's deck file and its crowd FMU, SpanCrowd.fmu, packaged with the
    library inside the built HsiWalker.fmu."""
    import zipfile

    from fmu_support import FMU_PATH
    from test_bridge_fmu import package_fmu

    if not package_fmu().is_file() or not FMU_PATH.is_file():
        pytest.fail("build the FMUs and the packaging tool with ./build-fmu", pytrace=False)
    d = tmp_path_factory.mktemp("span")
    deck = span_deck(d / "span.toml")
    with zipfile.ZipFile(FMU_PATH) as z:
        (d / "lib.so").write_bytes(z.read("binaries/linux64/HsiWalker.so"))
    out = d / "SpanCrowd.fmu"
    subprocess.run([str(package_fmu()), "--deck", str(deck), "--model", "SpanCrowd",
                    "--lib", str(d / "lib.so"), "--out", str(out)],
                   check=True, capture_output=True, text=True)
    return deck, out


def test_a_deck_file_simulates_through_its_crowd_fmu(tmp_path, span_crowd):
    deck, fmu = span_crowd
    r = comfort("--deck", deck, "--fmu", fmu, "--traffic", "TC1", "--realisations", 1,
                "--duration", 4, "--json", "--no-report")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["settings"]["fmu"] == str(fmu) and out["deck"]["source"] == str(deck)
    rows = out["results"]
    assert [row["method"] for row in rows][:1] == ["hivoss"] and len(rows) == 3, rows
    simulated = [row for row in rows if row["method"] != "hivoss"]
    assert all(row["vertical_peak_acceleration"] > 0 for row in simulated), simulated


def test_a_crowd_fmu_of_another_deck_is_refused_with_exit_2(tmp_path, span_crowd):
    from fmu_support import FMU_PATH

    deck, fmu = span_crowd
    edited = span_deck(tmp_path / "edited.toml", comment="# the same deck, other text")
    report = tmp_path / "report.html"
    for args, message in [
        (["--deck", edited, "--fmu", fmu], "was built for another deck (its resources/deck.toml "
                                           "differs from the file)"),
        (["--deck", deck, "--fmu", FMU_PATH.parent / "HsiCrowd.fmu"], "has no deck table"),
        (["--deck", deck, "--fmu", tmp_path / "none.fmu"], "does not exist: build it with "
                                                           "./build-fmu --deck"),
    ]:
        r = comfort(*args, "--traffic", "TC1", "--report", report)
        assert r.returncode == 2, r.stderr
        assert message in r.stderr, r.stderr
        assert r.stdout == "" and not report.exists()


def test_the_results_do_not_depend_on_the_number_of_processes(tmp_path, scripted_crowd):
    def results(jobs):
        r = comfort("--fmu", scripted_crowd, "--json", "--no-report", "--traffic", "TC1,TC2",
                    "--realisations", 2, "--duration", 2, "--jobs", jobs)
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout)["results"]

    assert results(1) == results(2)


def test_a_run_the_fmu_fails_midway_exits_1_and_writes_nothing(tmp_path, scripted_crowd):
    report = tmp_path / "report.html"
    r = comfort("--fmu", scripted_crowd, "--traffic", "TC1", "--realisations", 1,
                "--duration", 3, "standing.count=13", "--report", report)
    assert r.returncode == 1, r.stderr
    assert "the crowd FMU failed (seed" in r.stderr
    assert r.stdout == "" and not report.exists()
