"""The FMU through fmpy's low-level FMI 2.0 co-simulation API (FMU2Slave)."""

from __future__ import annotations

import itertools
from ctypes import byref

import numpy as np
import pytest
from fmpy import calloc, free
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Error,
)
from fmpy.logging import addLoggerProxy

import reference_model as rm
from fmu_support import REQUIRED_OUTPUTS, start_values

REAL_OUTPUTS = [n for n in REQUIRED_OUTPUTS if n not in ("step.index", "walker.on_deck")]


# fmpy formats the FMU's variadic log messages in a native proxy that keeps ONE
# process-wide pointer to the Python logger it forwards to. A logger that is
# garbage-collected while that pointer still refers to it crashes the next log
# call, so all instances here share one logger that lives as long as the
# process and routes each message to its instance by name.
_SINKS: dict[str, list] = {}


def _dispatch(env, instance, status, category, message):
    name = (instance or b"").decode(errors="replace")
    text = (message or b"").decode(errors="replace")
    cat = (category or b"").decode(errors="replace")
    sink = _SINKS.get(name)
    if sink is None:
        print(f"[{name}] {cat}: {text}")
    else:
        sink.append((status, cat, text))


_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)
_CALLBACKS = fmi2CallbackFunctions()
_CALLBACKS.logger = _LOGGER
_CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
_CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
addLoggerProxy(byref(_CALLBACKS))
_instances = itertools.count()


class Slave:
    """An FMU2Slave instance with name-based access and captured log messages."""

    def __init__(self, fmu_dir, md, name="walker"):
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages: list[tuple[int, str, str]] = []
        name = f"{name}-{next(_instances)}"
        _SINKS[name] = self.messages
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=fmu_dir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(callbacks=_CALLBACKS)
        self.t = 0.0

    def start(self, values: dict, t_start: float = 0.0):
        self.fmu.setupExperiment(startTime=t_start)
        self.fmu.enterInitializationMode()
        self.set(values)
        self.fmu.exitInitializationMode()
        self.t = t_start

    def set(self, values: dict):
        names = list(values)
        self.fmu.setReal([self.vr[n] for n in names], [float(values[n]) for n in names])

    def get(self, names) -> np.ndarray:
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def outputs(self) -> np.ndarray:
        """All real outputs plus step index and on-deck flag, as one row."""
        real = self.get(REAL_OUTPUTS)
        idx = self.fmu.getInteger([self.vr["step.index"]])[0]
        on = self.fmu.getBoolean([self.vr["walker.on_deck"]])[0]
        return np.concatenate([real, [idx, float(on)]])

    def steps(self, n: int, h: float) -> np.ndarray:
        rows = []
        for _ in range(n):
            self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
            self.t += h
            rows.append(self.outputs())
        return np.array(rows)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


@pytest.fixture
def slave(fmu_dir, model_description):
    made = []

    def make(name="walker"):
        s = Slave(fmu_dir, model_description, name)
        made.append(s)
        return s

    yield make
    for s in made:
        try:
            s.close()
        except Exception:
            pass


GAIT2 = start_values(rm.PAPER_GAITS[2])
H = 0.05


def test_do_step_loop_matches_reference(slave, references):
    s = slave()
    s.start(GAIT2)
    first = s.outputs()
    rows = s.steps(400, H)  # 20 s
    t = H * np.arange(1, 401)
    ref = references.paper(2).sample(t)
    eta = rows[:, :3]
    peak = np.abs(ref["eta"]).max(axis=0)
    assert np.all(np.abs(eta - ref["eta"]).max(axis=0) < 1e-6 * peak)
    # at t = 0 the deck is at rest and the walker stands on its first foot
    assert np.all(first[:6] == 0.0)
    assert first[REAL_OUTPUTS.index("contact.point.x")] == pytest.approx(0.35)


def test_fmu_state_get_set_continues_bit_identically(slave):
    s = slave()
    s.start(GAIT2)
    s.steps(97, H)
    state = s.fmu.getFMUstate()
    t_saved = s.t
    # a gait change pending at the saved instant must survive the round trip
    s.set(rm.PAPER_GAITS[1].start_values())
    pending = s.fmu.getFMUstate()
    first = s.steps(120, H)
    s.fmu.setFMUstate(pending)
    s.t = t_saved
    again = s.steps(120, H)
    np.testing.assert_array_equal(again, first)
    # and the state before the change gives the unchanged walk
    s.fmu.setFMUstate(state)
    s.t = t_saved
    unchanged = s.steps(120, H)
    assert not np.array_equal(unchanged, first)
    s.fmu.freeFMUstate(state)
    s.fmu.freeFMUstate(pending)

    plain = slave("plain")
    plain.start(GAIT2)
    plain.steps(97, H)
    np.testing.assert_array_equal(plain.steps(120, H), unchanged)


def test_serialized_state_restores_in_another_instance(slave):
    a = slave("a")
    a.start(GAIT2)
    a.steps(61, 0.137)
    a.set({"walker.mass": 80.0})
    t_saved = a.t
    state = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(state)
    assert isinstance(blob, bytes) and len(blob) > 0
    a.fmu.freeFMUstate(state)
    expected = a.steps(150, 0.137)

    b = slave("b")
    b.start(start_values(rm.PAPER_GAITS[3], mass=55.0))
    b.steps(3, 0.137)
    restored = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(restored)
    b.fmu.freeFMUstate(restored)
    b.t = t_saved
    assert b.get(["walker.mass"])[0] == 80.0
    np.testing.assert_array_equal(b.steps(150, 0.137), expected)


def test_a_state_saved_just_after_a_mass_change_restores(slave):
    """With the interaction off, foot changes are jumps inside the
    integrator's steps; a mass set at a communication point moves the step
    back to it, and a state saved right then restores and continues."""

    def start(s):
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        s.set(GAIT2)
        s.fmu.setBoolean([s.vr["walker.interaction"]], [False])
        s.fmu.exitInitializationMode()
        s.t = 0.0

    a, b = slave("a"), slave("b")
    start(a)
    start(b)
    for k in range(150):
        a.steps(1, 0.0371)
        a.set({"walker.mass": 60.0 + k % 40})
        state = a.fmu.getFMUstate()
        blob = a.fmu.serializeFMUstate(state)
        a.fmu.setFMUstate(state)
        a.fmu.freeFMUstate(state)
        restored = b.fmu.deSerializeFMUstate(blob)
        b.fmu.setFMUstate(restored)
        b.fmu.freeFMUstate(restored)
        b.t = a.t
    np.testing.assert_array_equal(b.steps(100, 0.01), a.steps(100, 0.01))


def test_reset_then_rerun_is_identical(slave):
    s = slave()
    s.start(GAIT2)
    first = s.steps(300, H)
    s.fmu.reset()
    s.start(GAIT2)
    np.testing.assert_array_equal(s.steps(300, H), first)


def test_two_instances_side_by_side_are_independent(slave):
    alone = {}
    for n in (1, 3):
        s = slave(f"alone{n}")
        s.start(start_values(rm.PAPER_GAITS[n]))
        alone[n] = s.steps(200, H)
    a, b = slave("one"), slave("three")
    a.start(start_values(rm.PAPER_GAITS[1]))
    b.start(start_values(rm.PAPER_GAITS[3]))
    rows_a, rows_b = [], []
    for _ in range(200):
        rows_a.append(a.steps(1, H)[0])
        rows_b.append(b.steps(1, H)[0])
    np.testing.assert_array_equal(np.array(rows_a), alone[1])
    np.testing.assert_array_equal(np.array(rows_b), alone[3])


@pytest.mark.parametrize(
    "bad",
    [
        {"gait.speed_dip": 3.0},  # h_v > v0, and v0 pi < 2 h_v: no gait (eq. 2)
        {"gait.step_length": -0.7},
        {"gait.peak_speed": 0.1},  # now below the speed dip
        {"gait.step_length": float("nan")},
    ],
    ids=["speed_dip-too-large", "negative-step-length", "peak_speed-below-dip", "nan-step-length"],
)
def test_refused_gait_value_keeps_the_old_one(slave, bad):
    s = slave()
    s.start(GAIT2)
    s.steps(31, H)
    name, value = next(iter(bad.items()))
    old = s.get([name])[0]
    s.messages.clear()
    with pytest.raises(FMICallException) as exc:
        s.set(bad)
    assert exc.value.status == fmi2Error
    errors = [m for m in s.messages if m[0] == fmi2Error]
    assert errors, f"no error logged (log: {s.messages})"
    assert any(name in msg or name.split(".")[-1] in msg for _, _, msg in errors), errors
    assert s.get([name])[0] == old
    assert s.get([name])[0] == GAIT2[name]
    after = s.steps(100, H)

    clean = slave("clean")
    clean.start(GAIT2)
    clean.steps(31, H)
    np.testing.assert_array_equal(after, clean.steps(100, H))


def test_a_gait_set_in_one_call_is_checked_as_a_whole(slave):
    """Slowing to v0 = 0.3, h_v = 0.2 in one fmi2SetReal: setting v0 alone first
    would be refused (h_v = 0.4 > v0), the pair together is a gait."""
    slow = rm.Gait(b_x=0.4, b_y=0.2, h_y0=0.0, h_y=0.02, h_z0=1.0, h_z=0.01, v0=0.3, h_v=0.2)
    for order in (["gait.peak_speed", "gait.speed_dip"], ["gait.speed_dip", "gait.peak_speed"]):
        s = slave("order-" + order[0])
        s.start(GAIT2)
        s.steps(10, H)
        values = slow.start_values()
        s.set({n: values[n] for n in order})
        assert list(s.get(["gait.peak_speed", "gait.speed_dip"])) == [0.3, 0.2]
        assert not [m for m in s.messages if m[0] == fmi2Error]
        s.steps(10, H)
