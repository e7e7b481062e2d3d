"""The plots of `uavgeo study` (SPEC §16), drawn from DIR/study.csv alone.

One figure per factor: each key metric of the final epoch against the
factor's levels, with its 95 % interval, one series per combination of the
other factors' levels, one row of panels per phase; and the paired
difference of final squared error against the phase's best point (rank 1 of
rank_final_sq_error_m2; common random numbers make it sharp). A numeric
factor is a numeric axis whose series are lines; variants are categories in
the study's order, drawn as points with error bars and not joined, since
nothing lies between two categories.

A metric's y axis is logarithmic (uses_log_axis) when every value is
positive and either they span a decade (max >= 10 min), or the closest two
distinct values are less than 2 % of the linear axis apart and at least
twice as far apart on the logarithmic one: 4.5 cm and 4.7 cm beside 2.4 m
are one point on a linear axis and two on a logarithmic one. Differences
(which may be negative or zero) stay linear.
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
PAIRED = ("paired_diff_final_sq_error_m2", "paired d final sq. error (m$^2$)\nvs the best point")
RANK = "rank_final_sq_error_m2"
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


def uses_log_axis(values):
    values = sorted({v for v in values if math.isfinite(v)})
    if len(values) < 2 or values[0] <= 0.0:
        return False
    if values[-1] >= 10.0 * values[0]:
        return True
    linear = min(b - a for a, b in zip(values, values[1:])) / (values[-1] - values[0])
    logs = [math.log(v) for v in values]
    logarithmic = min(b - a for a, b in zip(logs, logs[1:])) / (logs[-1] - logs[0])
    return linear < 0.02 and logarithmic >= 2.0 * linear


def best_points(table):
    """Per phase, the point ranked first by final squared error."""
    best = {}
    for r in table:
        if r["metric"] == RANK and r["value"] == 1.0 and r["phase"] not in best:
            best[r["phase"]] = r["point"]
    return best


def differences_from_best(table, phase, best):
    """Per point of `phase`, (its difference from `best`, low, high): each pair
    is stored once, point - versus, so the other direction is negated."""
    differences = {best: (0.0, math.nan, math.nan)}
    for r in table:
        if r["phase"] != phase or r["metric"] != PAIRED[0]:
            continue
        if r["versus"] == best:
            differences[r["point"]] = (r["value"], r["low"], r["high"])
        elif r["point"] == best:
            differences[r["versus"]] = (-r["value"], -r["high"], -r["low"])
    return differences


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
    best = best_points(table)
    for row, phase in enumerate(phases):
        for column, (metric, label) in enumerate(panels):
            ax = axes[row][column]
            if metric == PAIRED[0]:
                if phase not in best:
                    continue
                cells = [(point, points[point], *value)
                         for point, value in differences_from_best(table, phase, best[phase]).items()]
            else:
                cells = [(r["point"], r["levels"], r["value"], r["low"], r["high"]) for r in table
                         if r["phase"] == phase and r["metric"] == metric and r["versus"] == ""]
            series = {}
            order = {}  # a series' place: its levels' places in the study
            for point, point_levels, value, low, high in cells:
                if math.isnan(value):
                    continue  # e.g. an accuracy the phase never reaches
                key = ", ".join(f"{f}={point_levels[f]}" for f in others)
                order[key] = tuple(levels[f].index(point_levels[f]) for f in others)
                series.setdefault(key, []).append((position[point_levels[factor]], value, low, high,
                                                   point == best.get(phase)))
            for index, (key, values) in enumerate(sorted(series.items(), key=lambda item: order[item[0]])):
                values.sort()
                # A small offset per series keeps overlapping intervals apart on a category axis.
                shift = 0.0 if is_numeric else 0.08 * (index - (len(series) - 1) / 2)
                x = [v[0] + shift for v in values]
                y = [v[1] for v in values]
                below = [v[1] - v[2] if not math.isnan(v[2]) else 0.0 for v in values]
                above = [v[3] - v[1] if not math.isnan(v[3]) else 0.0 for v in values]
                colour = COLOURS[index % len(COLOURS)]
                ax.errorbar(x, y, yerr=[below, above], marker="o", markersize=3, capsize=3, linewidth=1.0,
                            linestyle="-" if is_numeric else "none", color=colour, label=key or None)
                for v, xv in zip(values, x):
                    if v[4]:
                        ax.plot([xv], [v[1]], marker="*", markersize=10, color=colour, linestyle="none")
            if not series:
                ax.text(0.5, 0.5, "no point has a value", ha="center", va="center", transform=ax.transAxes,
                        fontsize=8)
            if metric == PAIRED[0]:
                ax.axhline(0.0, color="black", linewidth=0.6)
            elif uses_log_axis([v[1] for values in series.values() for v in values]):
                ax.set_yscale("log")
                ax.yaxis.set_major_locator(ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
                ax.yaxis.set_major_formatter(ticker.FormatStrFormatter("%g"))
                ax.yaxis.set_minor_formatter(ticker.NullFormatter())
            if not is_numeric:
                ax.set_xticks(range(len(levels[factor])))
                ax.set_xticklabels(levels[factor], rotation=20, fontsize=7)
                ax.set_xlim(-0.5, len(levels[factor]) - 0.5)
            elif logarithmic:
                ax.set_xscale("log")
                ax.set_xticks(xs)
                ax.set_xticklabels(levels[factor], fontsize=7)
                ax.xaxis.set_minor_formatter(ticker.NullFormatter())
            ax.set_xlabel(factor)
            ax.set_ylabel(label, fontsize=8)
            title = f"phase {phase}" if len(phases) > 1 else ""
            if metric == PAIRED[0] and phase in best:
                title = (title + ": " if title else "") + "* best: " + best[phase]
            if title:
                ax.set_title(title, fontsize=7)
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
