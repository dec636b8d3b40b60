"""Rows of a comfort assessment: per traffic class and method, the figures the
comfort classes are read from.

A row gives, per direction (vertical, lateral), the peak acceleration, the
maximum 1-s running RMS (``metrics``), the same of the ISO 2631-1-weighted
acceleration (the MTVV, ``weighting``; Wk vertical, Wd lateral), and the
comfort class the peak reaches (``guides.comfort_class``; HiVoSS 4.3.2 classifies the maximum
acceleration). For the simulation these are the ``percentile`` of the
figures over the realisations (linear between order statistics, numpy's
default); for the hand method they are the steady resonant response of the
governing mode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import guides, hivoss, weighting
from .metrics import DEFAULT_WINDOW
from .simulation import SENSOR_OUTPUTS, WEIGHTINGS, Realisation

DIRECTIONS = tuple(SENSOR_OUTPUTS)
#: The row's figures per direction, as JSON keys ``<direction>_<figure>``.
FIGURES = ("peak_acceleration", "max_running_rms", "weighted_mtvv")


def harmonic_max_running_rms(amplitude: float, frequency: float, window: float) -> float:
    """Max over ``t`` of the running RMS of ``A cos(2 pi f t)`` over ``window`` seconds.

    The mean square over ``[t - T, t]`` is
    ``A^2/2 (1 + cos(2 w t - w T) sin(w T) / (w T))``, ``w = 2 pi f``: its
    maximum is ``A^2/2 (1 + |sin(w T)| / (w T))``.
    """
    wt = 2.0 * math.pi * frequency * window
    return amplitude * math.sqrt(0.5 * (1.0 + abs(math.sin(wt)) / wt))


@dataclass(frozen=True)
class Row:
    traffic_class: str
    method: str  # "simulation" or "hivoss"
    interaction: bool | None  # None for the hand method
    figures: dict[str, float]  # "<direction>_<figure>"
    classes: dict[str, str]  # direction -> comfort class
    comfort_class: str  # the worse of the directions
    details: list[dict]  # per realisation (simulation) or per mode (hand method)

    def basis(self, percentile: float) -> str:
        """What the figures are: ``p95/5`` (95th percentile of 5 realisations) or the hand
        method's resonance."""
        if self.method == "hivoss":
            return "resonant"
        return f"p{percentile:g}/{len(self.details)}"

    @property
    def label(self) -> str:
        if self.method == "hivoss":
            return "hivoss"
        return "sim. interaction" if self.interaction else "sim. moving force"

    def as_json(self) -> dict:
        out = {
            "traffic_class": self.traffic_class,
            "method": self.method,
            "interaction": self.interaction,
            **self.figures,
            **{f"{d}_comfort_class": c for d, c in self.classes.items()},
            "comfort_class": self.comfort_class,
        }
        out["realisations" if self.method == "simulation" else "modes"] = self.details
        return out


def _classes(guide: str, figures: dict[str, float]) -> tuple[dict[str, str], str]:
    scale = guides.comfort_scale(guide)
    classes = {
        d: guides.comfort_class(guide, figures[f"{d}_peak_acceleration"], d) for d in DIRECTIONS
    }
    worst = max(classes.values(), key=scale.classes.index)
    return classes, worst


def simulation_row(
    traffic_class: str,
    interaction: bool,
    runs: list[Realisation],
    percentile: float,
    guide: str = "hivoss",
    window: float = DEFAULT_WINDOW,
    settle: float = 0.0,
) -> Row:
    summaries = [r.summary(window, settle) for r in runs]
    figures = {}
    for d in DIRECTIONS:
        for f in FIGURES:
            key = f"{d}_{f}"
            figures[key] = float(np.percentile([s[key] for s in summaries], percentile))
    classes, worst = _classes(guide, figures)
    return Row(traffic_class, "simulation", interaction, figures, classes, worst, summaries)


def hand_method_row(
    deck, traffic_class: str, guide: str = "hivoss", window: float = DEFAULT_WINDOW
) -> Row:
    """The hand method's row: per direction the governing (largest) mode's
    resonant peak over the deck and its steady running RMS."""
    result = hivoss.assess(deck, traffic_class)
    figures = {}
    for d in DIRECTIONS:
        modes = [m for m in result.modes if m.direction == d]
        top = max(modes, key=lambda m: m.peak_acceleration, default=None)
        a = 0.0 if top is None else top.peak_acceleration
        figures[f"{d}_peak_acceleration"] = a
        rms = 0.0 if a == 0.0 else harmonic_max_running_rms(a, top.frequency, window)
        figures[f"{d}_max_running_rms"] = rms
        # A steady harmonic passes the linear weighting scaled by |W(f)|.
        gain = 0.0 if a == 0.0 else float(weighting.weighting(WEIGHTINGS[d]).response(top.frequency))
        figures[f"{d}_weighted_mtvv"] = gain * rms
    classes, worst = _classes(guide, figures)
    modes = [
        {
            "mode": m.mode,
            "direction": m.direction,
            "frequency": m.frequency,
            "density": m.density,
            "pedestrians": m.pedestrians,
            "equivalent_pedestrians": m.equivalent_pedestrians,
            "psi": m.psi,
            "load_amplitude": m.load_amplitude,
            "generalised_force": m.generalised_force,
            "modal_acceleration": m.modal_acceleration,
            "peak_acceleration": m.peak_acceleration,
        }
        for m in result.modes
    ]
    return Row(traffic_class, "hivoss", None, figures, classes, worst, modes)


def format_table(rows: list[Row], percentile: float) -> str:
    """The rows as a fixed-width text table."""
    head = (
        f"{'class':<6}{'method':<19}{'basis':<10}{'a_v peak':>10}{'a_v rms':>10}{'a_v mtvv':>10}"
        f"{'a_l peak':>10}{'a_l rms':>10}{'a_l mtvv':>10}  {'vert.':<6}{'lat.':<6}{'class':<6}"
    )
    units = f"{'':<6}{'':<19}{'':<10}" + f"{'[m/s^2]':>10}" * 6
    lines = [head, units]
    for r in rows:
        f = r.figures
        lines.append(
            f"{r.traffic_class:<6}{r.label:<19}{r.basis(percentile):<10}"
            + "".join(f"{f[f'{d}_{figure}']:>10.4f}" for d in DIRECTIONS for figure in FIGURES)
            + f"  {r.classes['vertical']:<6}{r.classes['lateral']:<6}{r.comfort_class:<6}"
        )
    lines.append(
        f"basis: p{percentile:g}/N = the {percentile:g}th percentile of N realisations at the "
        "sensor; resonant = the hand method's governing mode; rms: max 1-s running RMS; "
        "mtvv: the same of the ISO 2631-1-weighted acceleration (Wk vertical, Wd lateral)"
    )
    return "\n".join(line.rstrip() for line in lines)


@dataclass
class Assessment:
    """A whole assessment: the deck, the settings, the rows and the simulated runs."""

    deck: object  # modal_deck.ModalDeck
    deck_source: str
    parameters: dict
    settings: dict
    rows: list[Row]
    runs: dict  # (traffic class, interaction) -> list[Realisation]

    def modes_json(self, guide: str) -> list[dict]:
        return [
            {
                "name": m.name,
                "direction": m.direction,
                "frequency": m.frequency,
                "damping_ratio": m.damping_ratio,
                "modal_mass": m.modal_mass,
                "in_critical_range": guides.in_critical_range(guide, m.frequency, m.direction),
            }
            for m in self.deck.modes
        ]

    def as_json(self) -> dict:
        return {
            "deck": {
                "source": self.deck_source,
                "length": self.deck.length,
                "width": self.deck.width,
                "parameters": self.parameters,
                "modes": self.modes_json(self.settings["guide"]),
            },
            "settings": self.settings,
            "results": [r.as_json() for r in self.rows],
        }
