"""The crowd FMU's response metrics (``sensor.peak_acceleration.*``,
``sensor.running_rms_acceleration.*``, ``sensor.max_running_rms_acceleration.*``,
``sensor.mtvv.*``) against the same metrics computed by
``hsi_walker.comfort.metrics`` and ``hsi_walker.comfort.weighting`` from the
sensor acceleration recorded at every sample instant, and their
independence from the communication step.

The FMU samples the deck acceleration at ``t_i = i * dt`` from the
integrator's dense output; the recorded signal is the exact acceleration the
FMU reports at communication points on the same instants. Both are taken as
linear between samples and zero before ``t = 0``.
"""

from __future__ import annotations

import numpy as np
import pytest

from hsi_walker.comfort import metrics as recorded
from hsi_walker.comfort import weighting
from test_crowd_fmu import Crowd, crowd_dir, crowd_fmu, crowd_md  # noqa: F401 (fixtures)

AXES = "yz"
KINDS = ("peak_acceleration", "running_rms_acceleration", "max_running_rms_acceleration",
         "mtvv")
WEIGHTINGS = {"y": "Wd", "z": "Wk"}
NAMES = [f"sensor.{kind}.{c}" for kind in KINDS for c in AXES]
STOP, DT = 6.0, 1e-3
# TC2 on a deck tuned near the walkers' pacing, so that both axes respond.
REALS = {"deck.frequency[1]": 1.9, "deck.frequency[2]": 0.9, "traffic.duration": STOP}
INTEGERS = {"traffic.class": 2, "traffic.seed": 4}


def run(crowd_dir, crowd_md, h, reals=()):
    """The metric outputs (and the sensor acceleration) at every ``h``."""
    crowd = Crowd(crowd_dir, crowd_md, {**REALS, **dict(reals)}, INTEGERS)
    crowd.start()
    times, metric_rows, accelerations = [0.0], [crowd.real(NAMES)], [
        crowd.real([f"sensor.acceleration.{c}" for c in AXES])]
    for _ in range(int(round(STOP / h))):
        crowd.step(h)
        times.append(crowd.t)
        metric_rows.append(crowd.real(NAMES))
        accelerations.append(crowd.real([f"sensor.acceleration.{c}" for c in AXES]))
    crowd.close()
    return np.array(times), np.array(metric_rows), np.array(accelerations)


@pytest.fixture(scope="module")
def fine(crowd_dir, crowd_md):  # noqa: F811 (fixture)
    return run(crowd_dir, crowd_md, DT)


def padded(times, values):
    """The record with zero before t = 0 (one window back, then a jump)."""
    return (np.concatenate(([-1.0, 0.0], times)), np.concatenate(([0.0, 0.0], values)))


def test_the_metrics_are_those_of_the_recorded_acceleration(fine):
    check_against_the_record(*fine, DT)


def test_a_window_of_a_fractional_number_of_samples(crowd_dir, crowd_md):  # noqa: F811
    # 1 s / 3 ms = 333 1/3 intervals: the window takes a third of one more.
    dt = 3e-3
    check_against_the_record(*run(crowd_dir, crowd_md, dt, {"metrics.sample_interval": dt}), dt)


def check_against_the_record(times, rows, acceleration, dt):
    grid = np.arange(times.size) * dt
    for j, c in enumerate(AXES):
        a = acceleration[:, j]
        scale = np.abs(a).max()
        assert scale > 0.0, c
        t, signal = padded(grid, a)
        peak = np.maximum.accumulate(np.abs(a))
        _, running = recorded.running_rms(t, signal, at=grid)
        largest = np.maximum.accumulate(running)
        weighted = weighting.weigh(t, signal, WEIGHTINGS[c])
        _, weighted_running = recorded.running_rms(t, weighted, at=grid)
        mtvv = np.maximum.accumulate(weighted_running)
        for kind, expected in zip(KINDS, (peak, running, largest, mtvv)):
            got = rows[:, KINDS.index(kind) * 2 + j]
            deviation = np.abs(got - expected).max() / scale
            print(f"{kind}.{c}: within {deviation:.1e} of the peak |a| = {scale:.3g} m/s2")
            assert deviation < 1e-6, (kind, c, deviation)
        # The maximum at the samples and the exact maximum of the running RMS
        # of the piecewise-linear record differ by the curvature of the mean
        # square ms between samples: |ms''| <= 4 |a| |a'| / T with |a'| <=
        # omega |a| (the deck's modes are below 2 Hz), over (dt / 2)^2 / 2,
        # and d rms = d ms / (2 rms).
        exact_max, _ = recorded.max_running_rms(t, signal)
        omega = 2 * np.pi * 2.0
        bound = omega * scale**2 * dt**2 / (4 * recorded.DEFAULT_WINDOW * exact_max)
        gap = exact_max - rows[-1, 4 + j]
        assert -1e-9 * scale <= gap <= bound, (exact_max, rows[-1, 4 + j], bound)


def test_the_metrics_do_not_depend_on_the_communication_step(crowd_dir, crowd_md, fine):  # noqa: F811
    _, fine_rows, _ = fine
    for h in (0.1, 0.75):
        times, rows, _ = run(crowd_dir, crowd_md, h)
        stride = int(round(h / DT))
        assert np.array_equal(rows, fine_rows[::stride][: len(rows)]), h


def test_metric_settings_out_of_range_are_refused_naming_them(crowd_dir, crowd_md):  # noqa: F811
    from fmpy.fmi1 import FMICallException

    for reals, name in [
        ({"metrics.sample_interval": 2.0}, "metrics.sample_interval"),
        ({"metrics.sample_interval": 0.0}, "metrics.sample_interval"),
        ({"metrics.window": -1.0}, "metrics.window"),
    ]:
        crowd = Crowd(crowd_dir, crowd_md, reals)
        with pytest.raises(FMICallException):
            crowd.start()
        errors = [text for status, _, text in crowd.messages if status >= 3]
        assert any(name in text and "valid is" in text for text in errors), crowd.messages
        crowd.fmu.freeInstance()


def test_a_restored_state_continues_the_metrics_bit_for_bit(crowd_dir, crowd_md):  # noqa: F811
    crowd = Crowd(crowd_dir, crowd_md, REALS, INTEGERS)
    crowd.start()
    for _ in range(20):
        crowd.step(0.1)
    state = crowd.fmu.getFMUstate()
    t = crowd.t
    for _ in range(15):
        crowd.step(0.1)
    first = crowd.real(NAMES)
    crowd.fmu.setFMUstate(state)
    crowd.t = t
    for _ in range(15):
        crowd.step(0.1)
    assert np.array_equal(crowd.real(NAMES), first)
    crowd.fmu.freeFMUstate(state)
    crowd.close()
