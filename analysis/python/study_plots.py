"""The plots of `uavgeo study` (SPEC §16), drawn from DIR/study.csv alone.

One figure per factor: each key metric of the final epoch against the
factor's levels, with its 95 % interval, one line per combination of the
other factors' levels, one row of panels per phase; and the paired
difference of final squared error against the factor's first level (common
random numbers make it sharp). A numeric factor is a numeric axis; variants
are categories in the study's order.
"""

import csv
import math
import os
import re

import matplotlib.pyplot as plt
from matplotlib import ticker

METRICS = [
    ("final_rmse_m", "final RMSE (m)"),
    ("efficiency", "efficiency CRLB/MSE"),
    ("waypoints_to_rmse_100m", "waypoints to RMSE < 100 m"),
    # The mission metrics (safety_confidence.hpp); threat 0's clearance stands for the threats.
    ("min_threat_clearance_m_threat0", "min clearance to threat 0 (m)"),
    ("min_uav_separation_m", "min UAV separation (m)"),
    ("waypoints_to_min_range", "waypoints to the d_min circle"),
]
PAIRED = ("paired_diff_final_sq_error_m2", "paired d final sq. error (m$^2$)\nvs first level")
COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:grey"]


class BadStudyTable(Exception):
    pass


def number(text):
    return float(text) if text != "" else math.nan


def read_study(path):
    with open(path, newline="", encoding="utf-8") as handle:
        rows = list(csv.reader(handle))
    if not rows:
        raise BadStudyTable(f"{path}: empty, not a study.csv")
    header = rows[0]
    if header[0] != "point" or "versus" not in header or header[-6:] != [
            "phase", "metric", "value", "standard_error", "ci95_low", "ci95_high"]:
        raise BadStudyTable(f"{path}: not a study.csv (header {','.join(header)})")
    versus = header.index("versus")
    factors = header[1:versus]
    levels = {f: [] for f in factors}  # in the order the study lists them
    table = []
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise BadStudyTable(f"{path}:{line}: {len(row)} fields, the header has {len(header)}")
        record = {"point": row[0], "levels": dict(zip(factors, row[1:versus])), "versus": row[versus],
                  "phase": int(row[versus + 1]), "metric": row[versus + 2],
                  "value": number(row[versus + 3]), "low": number(row[versus + 5]), "high": number(row[versus + 6])}
        for f in factors:
            if record["levels"][f] not in levels[f]:
                levels[f].append(record["levels"][f])
        table.append(record)
    return factors, levels, table


def numeric(values):
    try:
        [float(v) for v in values]
        return True
    except ValueError:
        return False


def file_stem(name):
    return re.sub(r"[^A-Za-z0-9._=,+-]", "_", name)


def draw_factor(factor, factors, levels, table, phases, out_dir, formats, dpi):
    others = [f for f in factors if f != factor]
    is_numeric = numeric(levels[factor])
    position = {level: (float(level) if is_numeric else i) for i, level in enumerate(levels[factor])}
    xs = list(position.values())
    logarithmic = is_numeric and min(xs) > 0 and max(xs) >= 10 * min(xs)
    panels = METRICS + [PAIRED]
    fig, axes = plt.subplots(len(phases), len(panels), figsize=(3.4 * len(panels), 2.9 * len(phases)),
                             constrained_layout=True, squeeze=False)
    points = {r["point"]: r["levels"] for r in table if r["versus"] == ""}
    for row, phase in enumerate(phases):
        for column, (metric, label) in enumerate(panels):
            ax = axes[row][column]
            series = {}
            order = {}  # a line's place: its levels' places in the study
            for r in table:
                if r["phase"] != phase or r["metric"] != metric:
                    continue
                if metric == PAIRED[0]:
                    # Only the differences along this factor: the baseline differs in it alone.
                    base = points.get(r["versus"])
                    if base is None or any(base[f] != r["levels"][f] for f in others):
                        continue
                elif r["versus"] != "":
                    continue
                if math.isnan(r["value"]):
                    continue  # e.g. an accuracy the phase never reaches
                key = ", ".join(f"{f}={r['levels'][f]}" for f in others)
                order[key] = tuple(levels[f].index(r["levels"][f]) for f in others)
                series.setdefault(key, []).append((position[r["levels"][factor]], r["value"], r["low"], r["high"]))
            for index, (key, values) in enumerate(sorted(series.items(), key=lambda item: order[item[0]])):
                values.sort()
                # A small offset per line keeps overlapping intervals apart on a category axis.
                shift = 0.0 if is_numeric else 0.08 * (index - (len(series) - 1) / 2)
                x = [v[0] + shift for v in values]
                y = [v[1] for v in values]
                below = [v[1] - v[2] if not math.isnan(v[2]) else 0.0 for v in values]
                above = [v[3] - v[1] if not math.isnan(v[3]) else 0.0 for v in values]
                ax.errorbar(x, y, yerr=[below, above], marker="o", markersize=3, capsize=3, linewidth=1.0,
                            color=COLOURS[index % len(COLOURS)], label=key or None)
            if not series:
                ax.text(0.5, 0.5, "no point has a value", ha="center", va="center", transform=ax.transAxes,
                        fontsize=8)
            if metric == PAIRED[0]:
                ax.axhline(0.0, color="black", linewidth=0.6)
            if not is_numeric:
                ax.set_xticks(range(len(levels[factor])))
                ax.set_xticklabels(levels[factor], rotation=20, fontsize=7)
            elif logarithmic:
                ax.set_xscale("log")
                ax.set_xticks(xs)
                ax.set_xticklabels(levels[factor], fontsize=7)
                ax.xaxis.set_minor_formatter(ticker.NullFormatter())
                if metric == "final_rmse_m":
                    ax.set_yscale("log")  # a power law is a straight line
                    ax.yaxis.set_major_locator(ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
                    ax.yaxis.set_major_formatter(ticker.FormatStrFormatter("%g"))
                    ax.yaxis.set_minor_formatter(ticker.NullFormatter())
            ax.set_xlabel(factor)
            ax.set_ylabel(label, fontsize=8)
            if len(phases) > 1:
                ax.set_title(f"phase {phase}", fontsize=8)
            ax.grid(True, linewidth=0.3)
            if row == 0 and column == 0 and others:
                ax.legend(fontsize=6)
    for extension in formats:
        fig.savefig(os.path.join(out_dir, f"{file_stem(factor)}.{extension}"), dpi=dpi)
    plt.close(fig)


def plot_study(csv_path, out_dir, formats, dpi):
    factors, levels, table = read_study(csv_path)
    phases = sorted({r["phase"] for r in table})
    os.makedirs(out_dir, exist_ok=True)
    for factor in factors:
        draw_factor(factor, factors, levels, table, phases, out_dir, formats, dpi)
