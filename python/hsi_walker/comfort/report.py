"""The comfort report: one self-contained HTML page (figures inline as SVG).

Sections: the classes table, the deck's modes against the guide's critical
ranges, the acceleration time histories with the comfort bands, the
distribution of the realisations' peaks, and the assumptions. Figures are
drawn with matplotlib (text as paths, so the page needs no fonts and no
network).
"""

from __future__ import annotations

import html
import io
import re
from pathlib import Path

import numpy as np

from . import guides, hivoss
from .assessment import DIRECTIONS, FIGURES, Assessment, Row

#: Points per plotted line: longer records are drawn as their min/max envelope.
MAX_POINTS = 3000
BAND_COLOURS = ("#d9f0d3", "#fff2b3", "#fdd0a2", "#f4a6a6", "#e08080")
METHOD_COLOURS = {True: "#1f5fa8", False: "#d9731a", None: "#444444"}


def _figure(*args, **kwargs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"svg.fonttype": "path", "svg.hashsalt": "hsi-comfort",
                         "font.size": 9})
    return plt.subplots(*args, **kwargs)


def _svg(fig) -> str:
    import matplotlib.pyplot as plt

    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)
    text = buf.getvalue()
    start = text.index("<svg")
    svg = text[start:]
    # Fit the page: the viewBox keeps the drawing, CSS sets the size.
    return re.sub(r'<svg([^>]*?) width="[^"]*" height="[^"]*"', r'<svg\1', svg, count=1)


def _envelope(t: np.ndarray, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """At most MAX_POINTS points keeping every bin's minimum and maximum."""
    if t.size <= MAX_POINTS:
        return t, a
    bins = MAX_POINTS // 2
    edges = np.linspace(0, t.size, bins + 1).astype(int)
    ts, vs = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        seg = a[lo:hi]
        i, j = lo + int(np.argmin(seg)), lo + int(np.argmax(seg))
        for k in sorted((i, j)):
            ts.append(t[k])
            vs.append(a[k])
    return np.asarray(ts), np.asarray(vs)


def _bands(ax, guide: str, direction: str, top: float, symmetric: bool) -> None:
    scale = guides.comfort_scale(guide)
    bounds = (0.0,) + scale.bounds(direction) + (max(top, scale.bounds(direction)[-1]) * 1.05,)
    for k, name in enumerate(scale.classes):
        lo, hi = bounds[k], bounds[k + 1]
        if lo >= top:
            break
        hi = min(hi, top)
        colour = BAND_COLOURS[k % len(BAND_COLOURS)]
        ax.axhspan(lo, hi, color=colour, zorder=0, lw=0)
        if symmetric:
            ax.axhspan(-hi, -lo, color=colour, zorder=0, lw=0)
        ax.text(1.005, (lo + hi) / 2, name, transform=ax.get_yaxis_transform(),
                fontsize=7, va="center")


def modes_figure(result: Assessment) -> str:
    guide = result.settings["guide"]
    ranges = guides.critical_ranges(guide)
    fig, axes = _figure(len(DIRECTIONS), 1, figsize=(7.5, 3.6), sharex=True)
    f_max = max([5.0] + [1.1 * m.frequency for m in result.deck.modes])
    f = np.linspace(0.0, f_max, 801)
    for ax, d in zip(axes, DIRECTIONS):
        for r in ranges[d]:
            ax.axvspan(r.low, min(r.high, f_max), color="#f4c7c3", alpha=0.6, lw=0)
        ax.plot(f, hivoss.reduction_factor(f, d), color="#8a1c1c", lw=1.2, label="HiVoSS psi(f)")
        for m in result.deck.modes:
            if m.direction == d:
                ax.axvline(m.frequency, color="#1f5fa8", lw=1.5)
                ax.text(m.frequency, 1.3, f"{m.name} {m.frequency:g} Hz ", fontsize=7,
                        color="#1f5fa8", rotation=90, ha="right", va="top")
        ax.set_ylim(0.0, 1.35)
        ax.set_ylabel(f"{d}\npsi")
    axes[-1].set_xlabel("frequency (Hz)")
    axes[0].legend(loc="upper right", fontsize=7)
    fig.suptitle(f"the deck's modes (blue) and the critical ranges of {guide} (shaded)",
                 fontsize=9)
    return _svg(fig)


def _scale(simulated: float, hand: float) -> tuple[float, bool]:
    """The plot's top and whether the hand method's level is drawn: within three
    times the simulated peak it is, otherwise it would flatten the records."""
    shown = hand <= 3.0 * simulated
    top = 1.15 * (max(simulated, hand) if shown else simulated)
    return (top if top > 0 else 0.1), shown


def _hand(result: Assessment, tc: str) -> Row | None:
    return next((r for r in result.rows if r.method == "hivoss" and r.traffic_class == tc), None)


def history_figure(result: Assessment, tc: str) -> str:
    """The realisation with the largest vertical peak (with interaction) and the
    same crowd without interaction."""
    guide = result.settings["guide"]
    with_hsi = result.runs[(tc, True)]
    settle = result.settings["settle"]
    k = int(np.argmax([r.peak("vertical", settle) for r in with_hsi]))
    pair = {True: with_hsi[k], False: result.runs[(tc, False)][k]}
    fig, axes = _figure(len(DIRECTIONS), 1, figsize=(7.5, 4.2), sharex=True)
    hand = _hand(result, tc)
    for ax, d in zip(axes, DIRECTIONS):
        simulated = max(float(np.max(np.abs(r.acceleration[d]))) for r in pair.values())
        level = 0.0 if hand is None else hand.figures[f"{d}_peak_acceleration"]
        top, shown = _scale(simulated, level)
        _bands(ax, guide, d, top, symmetric=True)
        for interaction, r in pair.items():
            t, a = _envelope(r.time, r.acceleration[d])
            label = "with interaction" if interaction else "moving force"
            ax.plot(t, a, lw=0.6, color=METHOD_COLOURS[interaction], label=label)
        if level > 0 and shown:
            ax.axhline(level, ls="--", lw=0.9, color="#444444", label="hivoss peak")
            ax.axhline(-level, ls="--", lw=0.9, color="#444444")
        elif level > 0:
            ax.text(0.99, 0.97, f"hivoss peak {level:.3g} m/s² (off the scale)",
                    transform=ax.transAxes, ha="right", va="top", fontsize=7)
        if settle > 0:
            ax.axvspan(0.0, settle, color="#bbbbbb", alpha=0.5, lw=0, zorder=1,
                       label="left out (--settle)")
        ax.set_ylim(-top, top)
        ax.set_ylabel(f"{d} (m/s²)")
    axes[0].legend(loc="upper left", fontsize=7, ncol=4)
    axes[-1].set_xlabel("time (s)")
    walkers = pair[True].walkers
    crowd = f", {walkers} walkers" if walkers is not None else ""
    fig.suptitle(f"{tc}: sensor acceleration, realisation {k + 1} (seed {pair[True].seed}"
                 f"{crowd})", fontsize=9)
    return _svg(fig)


def distribution_figure(result: Assessment) -> str:
    guide = result.settings["guide"]
    q = result.settings["percentile"]
    classes = [tc for tc in result.settings["traffic_classes"] if (tc, True) in result.runs]
    fig, axes = _figure(1, len(DIRECTIONS), figsize=(7.5, 3.2))
    for ax, d in zip(axes, DIRECTIONS):
        top, hands = 0.0, []
        for i, tc in enumerate(classes):
            for interaction, dx in ((True, -0.15), (False, 0.15)):
                peaks = np.array([r.peak(d, result.settings["settle"])
                                  for r in result.runs[(tc, interaction)]])
                top = max(top, float(peaks.max()))
                x = np.full(peaks.size, i + dx)
                label = ("with interaction" if interaction else "moving force") if i == 0 else None
                ax.plot(x, peaks, "o", ms=3.5, color=METHOD_COLOURS[interaction], alpha=0.8,
                        label=label)
                ax.plot([i + dx - 0.1, i + dx + 0.1], [np.percentile(peaks, q)] * 2,
                        color=METHOD_COLOURS[interaction], lw=1.5)
            hand = _hand(result, tc)
            hands.append(0.0 if hand is None else hand.figures[f"{d}_peak_acceleration"])
        top, _ = _scale(top, max(hands, default=0.0))
        shown = [i for i, a in enumerate(hands) if 0 < a <= top]
        for i, a in enumerate(hands):
            if 0 < a <= top:
                ax.plot([i], [a], "D", ms=4, color="#444444",
                        label="hivoss" if i == shown[0] else None)
            elif a > top:
                ax.annotate(f"hivoss\n{a:.3g}", (i, top), xytext=(0, -2), textcoords="offset points",
                            ha="center", va="top", fontsize=6.5)
        _bands(ax, guide, d, top, symmetric=False)
        ax.set_ylim(0.0, top)
        ax.set_xticks(range(len(classes)), classes)
        ax.set_xlim(-0.6, len(classes) - 0.4)
        ax.set_ylabel(f"{d} peak (m/s²)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=7,
               bbox_to_anchor=(0.5, -0.06))
    fig.suptitle(f"peak sensor acceleration per realisation (bars: {q:g}th percentile)",
                 fontsize=9)
    fig.subplots_adjust(wspace=0.35)
    return _svg(fig)


def _classes_table(result: Assessment) -> str:
    q = result.settings["percentile"]
    head = ("<tr><th>class</th><th>method</th><th>basis</th><th>vertical peak</th><th>vertical max RMS</th>"
            "<th>vertical MTVV</th><th>lateral peak</th><th>lateral max RMS</th>"
            "<th>lateral MTVV</th><th>vertical</th><th>lateral</th><th>comfort class</th></tr>")
    body = []
    for r in result.rows:
        f = r.figures
        cells = [r.traffic_class, r.label, r.basis(q)] + [
            f"{f[f'{d}_{k}']:.4f}" for d in DIRECTIONS for k in FIGURES
        ] + [r.classes["vertical"], r.classes["lateral"], r.comfort_class]
        body.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>")
    note = "Accelerations in m/s². "
    if result.runs:
        note += (f"Simulation (basis p{q:g}/N): the {q:g}th percentile over N realisations at "
                 "the sensor. ")
    note += ("hivoss (basis resonant): the resonant peak of the governing mode. RMS: the "
             "maximum 1-s running RMS. MTVV: the same of the ISO 2631-1-weighted acceleration "
             "(Wk vertical, Wd lateral). Comfort classes from the peak.")
    return f"<table>{head}{''.join(body)}</table><p class='note'>{html.escape(note)}</p>"


def _modes_table(result: Assessment) -> str:
    rows = []
    for m in result.modes_json(result.settings["guide"]):
        cells = [m["name"], m["direction"], f"{m['frequency']:g}", f"{m['damping_ratio']:g}",
                 f"{m['modal_mass']:.6g}", "yes" if m["in_critical_range"] else "no"]
        rows.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    head = ("<tr><th>mode</th><th>direction</th><th>frequency (Hz)</th><th>damping ratio</th>"
            "<th>modal mass (kg; kg m² for a rotation)</th><th>in a critical range</th></tr>")
    return f"<table>{head}{''.join(rows)}</table>"


def assumptions(result: Assessment) -> list[str]:
    s = result.settings
    items = [
        f"Deck: {result.deck_source}, {result.deck.length:g} m x {result.deck.width:g} m, "
        f"{len(result.deck.modes)} modes.",
        "Hand method: the HiVoSS / EN 1991-2:2023 Annex G equivalent crowd (docs/comfort.md): "
        "each mode alone at resonance under its own load, the peak at the mode's largest "
        "displacement over the deck, the running RMS that of the steady harmonic response; "
        "the crowd's mass is not added to the deck.",
        f"Comfort classes of {s['guide']} on the peak acceleration; the bounds are the commonly "
        "quoted ones (their status is listed in docs/comfort.md).",
    ]
    if s["fmu"]:
        params = result.parameters
        sensor = (f"({params.get('sensor.x', 'mid-span')}, {params.get('sensor.y', 0)})"
                  if "sensor.x" in params or "sensor.y" in params
                  else "at mid-span on the centre line (the FMU's default)")
        items += [
            f"Simulation: the crowd FMU {Path(s['fmu']).name}, {s['realisations']} crowd "
            f"realisations per class, each run with and without interaction on the same crowd; "
            f"{s['duration']:g} s simulated, the deck already populated at the class's "
            "density at t = 0; the traffic model and the population are the FMU's "
            "(see its documentation).",
            "Start-up: the crowd FMU starts the deck at rest in static equilibrium under the "
            "crowd already on it, so the crowd's weight is not a step at t = 0; the deck "
            "starts from rest rather than in the steady vibration under the crowd's dynamic "
            f"loads. The metrics leave out the first {s['settle']:g} s (--settle).",
            f"Sensor {sensor}: the simulation's accelerations are at that point only (on the "
            "centre line the torsional mode has no vertical motion), the hand method's at "
            "each mode's antinode.",
            f"Metrics: unweighted peak and maximum {s['running_rms_window']:g}-s running RMS "
            f"(ISO 2631-1 eq. 4) of the sensor record sampled every {s['step']:g} s, linear "
            f"between samples; the table shows the {s['percentile']:g}th percentile over the "
            "realisations. The ISO 2631-1-weighted MTVV (Wk vertical, Wd lateral) of each "
            "realisation is in the JSON output.",
            f"Seeds: realisation r of class TCk has traffic.seed from "
            f"SeedSequence({s['seed']}, spawn_key=(k, r)).",
        ]
    return items


STYLE = """
body { font-family: sans-serif; max-width: 60em; margin: 1.5em auto; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.85em; }
td, th { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }
td { white-space: nowrap; }
td:nth-child(-n+3), th { text-align: left; }
td:nth-last-child(-n+3) { text-align: center; }
figure { margin: 1em 0; } figure svg { width: 100%; height: auto; display: block; }
.note { font-size: 0.85em; color: #555; }
"""


def render(result: Assessment) -> str:
    s = result.settings
    parts = [
        "<!DOCTYPE html>",
        "<html lang='en'><head><meta charset='utf-8'>",
        "<title>Comfort assessment</title>",
        f"<style>{STYLE}</style></head><body>",
        "<h1>Comfort assessment</h1>",
        f"<p>{html.escape(result.deck_source)}; traffic classes "
        f"{', '.join(s['traffic_classes'])}; method {html.escape(s['method'])}.</p>",
        "<h2>Comfort classes</h2>",
        _classes_table(result),
        "<h2>The deck's modes and the critical ranges</h2>",
        _modes_table(result),
        f"<figure>{modes_figure(result)}</figure>",
    ]
    simulated = [tc for tc in s["traffic_classes"] if (tc, True) in result.runs]
    if simulated:
        parts.append("<h2>Acceleration time histories</h2>")
        parts.append("<p class='note'>Per class, the realisation with the largest vertical "
                     "peak (with interaction) and the same crowd without; the comfort classes "
                     "shaded, the hand method's peak dashed.</p>")
        for tc in simulated:
            parts.append(f"<figure>{history_figure(result, tc)}</figure>")
        parts.append("<h2>Distribution over the realisations</h2>")
        parts.append(f"<figure>{distribution_figure(result)}</figure>")
    parts.append("<h2>Assumptions</h2><ul>")
    parts += [f"<li>{html.escape(a)}</li>" for a in assumptions(result)]
    parts.append("</ul></body></html>")
    return "\n".join(parts) + "\n"


def write_report(path, result: Assessment) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render(result), encoding="utf-8")
    return path


def screenshot(page, png, width: int = 1000, height: int = 1250, scale: float = 0.8) -> Path:
    """A PNG of the page's top as headless Chromium renders it, scaled by ``scale``
    and reduced to 128 colours (small enough for the README)."""
    import os
    import shutil
    import subprocess
    import tempfile

    from PIL import Image

    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        raise RuntimeError("chromium is not installed (scripts/system-deps test installs it)")
    sandbox = ["--no-sandbox"] if os.geteuid() == 0 else []  # its sandbox refuses root
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "page.png"
        subprocess.run([exe, "--headless", "--disable-gpu", "--hide-scrollbars", *sandbox,
                        f"--window-size={width},{height}", f"--screenshot={raw}",
                        Path(page).resolve().as_uri()], capture_output=True, check=True,
                       timeout=120)
        with Image.open(raw) as im:
            size = (round(width * scale), round(height * scale))
            small = im.convert("RGB").resize(size, Image.LANCZOS)
            small.quantize(colors=128, method=Image.Quantize.MEDIANCUT).save(png, optimize=True)
    return png
