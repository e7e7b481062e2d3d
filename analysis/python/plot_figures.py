#!/usr/bin/python3
"""Draws the paper's figures 4-7 from uavgeo campaign files (SPEC §11-12).

It only draws: every statistic it shows (MSE, its standard error, mean CRLB,
NEES and its 95 % band) was computed by uavgeo and stored in the files. A file that is not a uavgeo
campaign, or lacks a dataset a figure needs, stops it with a message naming
the file and the dataset, and a non-zero exit status.
"""

import argparse
import os
import signal
import sys

if __name__ == "__main__":
    # Ctrl-C ends the script as it ends any program, by the signal, without a
    # KeyboardInterrupt traceback (even during the imports below): uavgeo
    # sees status 128 + SIGINT and reports the interrupt itself.
    signal.signal(signal.SIGINT, signal.SIG_DFL)

import matplotlib

matplotlib.use("Agg")
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker as ticker  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

from study_plots import BadStudyTable, plot_study  # noqa: E402

PANELS = ["fig4a", "fig4b", "fig5a", "fig5b", "fig6a", "fig6b", "fig7a", "fig7b"]
TITLES = {
    "fig4a": "Scan only, $\\beta_{max}=0$",
    "fig4b": "Scan only, $\\beta_{max}=20$",
    "fig5a": "Scan only, $\\beta_{max}=10$, $\\kappa=1$ km",
    "fig5b": "Scan only, $\\beta_{max}=10$, $\\kappa=5$ km",
    "fig6a": "AOA only, $\\beta_{max}=10$, $\\kappa=1$ km",
    "fig6b": "AOA only, $\\beta_{max}=10$, $\\kappa=5$ km",
    "fig7a": "AOA + scan, $\\beta_{max}=10$, $\\kappa=1$ km",
    "fig7b": "AOA + scan, $\\beta_{max}=10$, $\\kappa=5$ km",
    "mix-tdoa": "TDOA, $\\beta_{max}=10$, $\\kappa=1$ km",
    "mix-aoa-tdoa": "AOA + TDOA, $\\beta_{max}=10$, $\\kappa=1$ km",
    "mix-aoa-fdoa": "AOA + FDOA, $\\beta_{max}=10$, $\\kappa=1$ km",
    "mix-all-four": "AOA + scan + TDOA + FDOA, $\\beta_{max}=10$, $\\kappa=1$ km",
}
# One per UAV in a trajectory panel, one per campaign in a path overlay; red marks the threats.
PATH_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink"]
# Faint paths of other trials: enough to show the spread, few enough to stay legible.
MAX_BACKGROUND_TRIALS = 30


class BadCampaignFile(Exception):
    pass


def dataset(h5, path, source):
    if path not in h5:
        raise BadCampaignFile(f"{source}: missing dataset {path}")
    return h5[path][()]


def read_campaign(path, trial=None, with_summary=True):
    """The datasets the figures draw. UAV paths: of `trial` alone when given, else
    of the first completed trial and up to MAX_BACKGROUND_TRIALS more; with a
    trial, its estimates and CRLBs too. /summary's curves unless with_summary
    is False (a partial file has none)."""
    try:
        h5 = h5py.File(path, "r")
    except OSError as error:
        raise BadCampaignFile(f"{path}: not a readable HDF5 file ({error})") from None
    with h5:
        if h5.attrs.get("format") not in ("uavgeo-campaign", b"uavgeo-campaign"):
            raise BadCampaignFile(f"{path}: not a uavgeo campaign file (attribute 'format' missing or wrong)")
        data = {
            "phase": dataset(h5, "/epochs/phase", path),
            "emitters": dataset(h5, "/truth/emitters", path),
            "threats": dataset(h5, "/truth/threats", path),
        }
        if with_summary:
            for name in ("mse", "mse_stderr", "crlb_trace"):
                data[name] = dataset(h5, f"/summary/{name}", path)
        # Campaign format 6 added the NEES (SPEC §16); older files draw without it.
        if with_summary and "/summary/nees" in h5:
            for name in ("nees", "nees_crlb", "nees_band", "nees_crlb_band"):
                data[name] = dataset(h5, f"/summary/{name}", path)
        config = dataset(h5, "/config", path)
        try:
            resolved = yaml.safe_load(config.decode() if isinstance(config, bytes) else str(config))
            data["min_range"] = float(resolved["planner"]["min_range"])
        except (yaml.YAMLError, KeyError, TypeError, ValueError):
            raise BadCampaignFile(f"{path}: /config is not a resolved uavgeo mission config") from None
        if "/trials/uav_positions" in h5:
            positions = h5["/trials/uav_positions"]
            completed = dataset(h5, "/trials/completed", path).astype(bool)
            if trial is None:
                trials = np.flatnonzero(completed)[: MAX_BACKGROUND_TRIALS + 1]
            elif 0 <= trial < len(completed) and completed[trial]:
                trials = [trial]
            else:
                raise BadCampaignFile(f"{path}: no completed trial {trial} (the file holds {len(completed)} trials)")
            data["paths"] = positions[trials, ...] if len(trials) else None
            if trial is not None:
                data["estimate"] = h5["/trials/estimate"][trial]  # [K, 2]
                data["crlb"] = h5["/trials/crlb"][trial]  # [K, 2, 2]
        else:
            data["paths"] = None
    k = len(data["phase"])
    shapes = {"mse": (k,), "mse_stderr": (k,), "crlb_trace": (k,), "nees": (k,), "nees_crlb": (k,),
              "nees_band": (k, 2), "nees_crlb_band": (k, 2)}
    for name, shape in shapes.items():
        if name in data and data[name].shape != shape:
            raise BadCampaignFile(f"{path}: /summary/{name} has shape {data[name].shape}, expected {shape}")
    if data["emitters"].ndim != 2 or data["emitters"].shape[1] != 2:
        raise BadCampaignFile(f"{path}: /truth/emitters must be [E,2]")
    return data


def draw_circle(ax, centre_km, radius_km, **style):
    t = np.linspace(0.0, 2.0 * np.pi, 361)
    ax.plot(centre_km[0] + radius_km * np.cos(t), centre_km[1] + radius_km * np.sin(t), **style)


def trajectory_panel(name, data, out_dir, formats):
    paths = data["paths"]
    if paths is None:
        raise BadCampaignFile(f"{name}: trajectory panels need /trials/uav_positions (run with --store full)")
    paths_km = paths / 1000.0  # [trials, K+1, U, 2]
    fig, ax = plt.subplots(figsize=(3.5, 3.5), constrained_layout=True)
    for trial in range(1, paths_km.shape[0]):
        for u in range(paths_km.shape[2]):
            ax.plot(paths_km[trial, :, u, 0], paths_km[trial, :, u, 1], color=PATH_COLOURS[u % len(PATH_COLOURS)],
                    alpha=0.08, linewidth=0.6)
    for u in range(paths_km.shape[2]):
        draw_path(ax, paths_km[0, :, u, :], PATH_COLOURS[u % len(PATH_COLOURS)], f"UAV {u + 1}", 1.1)
    draw_scene(ax, [data])
    ax.set_title(TITLES.get(name, name), fontsize=9)
    save(fig, out_dir, name, formats)


def draw_path(ax, path_km, colour, label, linewidth):
    """One UAV's path, [K+1, 2] in km, with its start marked."""
    ax.plot(path_km[:, 0], path_km[:, 1], color=colour, linewidth=linewidth, label=label)
    ax.plot(path_km[0, 0], path_km[0, 1], "o", color=colour, markersize=4)


def draw_scene(ax, campaigns):
    """The true emitters with their d_min circles and the threats with their kappa
    circles of `campaigns`, each drawn once where campaigns share it, on km axes."""
    emitters_km = [(x / 1000.0, y / 1000.0, data["min_range"] / 1000.0)
                   for data in campaigns for x, y in data["emitters"]]
    stars = np.array(list(dict.fromkeys((x, y) for x, y, _ in emitters_km)))
    ax.plot(stars[:, 0], stars[:, 1], "k*", markersize=9, label="emitter")
    for x, y, min_range in dict.fromkeys(emitters_km):
        draw_circle(ax, (x, y), min_range, color="k", linewidth=0.6, linestyle=":")
    threats = dict.fromkeys(tuple(threat) for data in campaigns for threat in data["threats"])
    for i, (x, y, kappa) in enumerate(threats):
        ax.plot(x / 1000.0, y / 1000.0, "rx", markersize=7, label="threat" if i == 0 else None)
        draw_circle(ax, (x / 1000.0, y / 1000.0), kappa / 1000.0, color="r", linewidth=0.6, linestyle="--")
        ax.annotate(f"$\\kappa$={kappa / 1000.0:g} km", (x / 1000.0, y / 1000.0), textcoords="offset points",
                    xytext=(4, -10), fontsize=7, color="r")
    ax.set_xlabel("x (km)")
    ax.set_ylabel("y (km)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize=7, loc="best")


def mark_phases(ax, phase):
    for k in np.flatnonzero(np.diff(phase)) + 1:
        ax.axvline(k, color="gray", linewidth=0.6, linestyle="--")


def mse_panel(name, data, out_dir, formats):
    """MSE and mean CRLB per waypoint and, below them where the file has it,
    the NEES panel of SPEC §16."""
    k = np.arange(len(data["phase"]))
    if "nees" in data:
        fig, (ax, nees_ax) = plt.subplots(2, 1, figsize=(3.5, 4.2), sharex=True, constrained_layout=True,
                                          gridspec_kw={"height_ratios": [2.6, 1.6]})
        nees_panel(nees_ax, k, data)
    else:
        fig, ax = plt.subplots(figsize=(3.5, 2.6), constrained_layout=True)
        ax.set_xlabel("waypoint")
    ax.semilogy(k, data["mse"], label="MSE", linewidth=1.0)
    # The curves set the foot of the axis; where MSE − 2 SE is not positive
    # (the first epochs of a phase), the band reaches down to it. A fixed
    # floor of 1e-12 had set the axis itself, squeezing the curves.
    values = np.concatenate([data["mse"], data["crlb_trace"]])
    positive = values[np.isfinite(values) & (values > 0)]
    foot = 0.5 * positive.min() if positive.size else 1e-12
    ax.fill_between(k, np.maximum(data["mse"] - 2 * data["mse_stderr"], foot), data["mse"] + 2 * data["mse_stderr"],
                    alpha=0.25, linewidth=0)
    ax.semilogy(k, data["crlb_trace"], label="mean trace CRLB", linewidth=1.0, linestyle="--")
    ax.set_ylim(bottom=foot)
    mark_phases(ax, data["phase"])
    ax.set_ylabel("MSE (m$^2$)")
    ax.set_title(TITLES.get(name, name), fontsize=9)
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(fontsize=7)
    save(fig, out_dir, f"{name}_mse", formats)


def nees_panel(ax, k, data):
    """Mean NEES against the estimator's own covariance and against the CRLB,
    over the 95 % band of a consistent estimator (that of the own covariance's
    trials; the CRLB's, where it differs, in thin lines)."""
    ax.fill_between(k, data["nees_band"][:, 0], data["nees_band"][:, 1], color="gray", alpha=0.3, linewidth=0,
                    label="95 % band")
    if not np.array_equal(data["nees_band"], data["nees_crlb_band"], equal_nan=True):
        ax.plot(k, data["nees_crlb_band"], color="gray", linewidth=0.4)
    ax.semilogy(k, data["nees"], label="NEES, own covariance", linewidth=1.0)
    ax.semilogy(k, data["nees_crlb"], label="NEES, CRLB", linewidth=1.0, linestyle="--")
    ax.axhline(2.0, color="k", linewidth=0.5, linestyle=":")
    # Plain numbers (2, not 2 x 10^0), between the decades too when the axis
    # spans less than two: late in a phase the values sit close to 2.
    ax.yaxis.set_major_formatter(ticker.LogFormatter())
    ax.yaxis.set_minor_formatter(ticker.LogFormatter(labelOnlyBase=False, minor_thresholds=(2, 0.5)))
    mark_phases(ax, data["phase"])
    ax.set_xlabel("waypoint")
    ax.set_ylabel("NEES")
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(fontsize=7)


def fig4c(beta0, beta20, out_dir, formats):
    fig, ax = plt.subplots(figsize=(3.5, 2.6), constrained_layout=True)
    for data, label, style in ((beta0, "$\\beta_{max}=0$", "-"), (beta20, "$\\beta_{max}=20$", "-")):
        first = data["phase"] == 0
        k = np.arange(np.count_nonzero(first))
        line, = ax.semilogy(k, data["mse"][first], style, linewidth=1.0, label=f"MSE, {label}")
        ax.semilogy(k, data["crlb_trace"][first], "--", color=line.get_color(), linewidth=0.8,
                    label=f"CRLB, {label}")
    ax.set_xlabel("waypoint")
    ax.set_ylabel("MSE (m$^2$)")
    ax.set_title("Scan only, first emitter", fontsize=9)
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(fontsize=7)
    save(fig, out_dir, "fig4c", formats)


# Raster resolution; --dpi changes it (the README gallery uses less).
SETTINGS = {"dpi": 200}


def save(fig, out_dir, stem, formats):
    for extension in formats:
        fig.savefig(os.path.join(out_dir, f"{stem}.{extension}"), dpi=SETTINGS["dpi"])
    plt.close(fig)


def overlay(paths, out_path):
    """Overlaid MSE and CRLB curves of several campaigns (uavgeo compare --plot)."""
    fig, ax = plt.subplots(figsize=(5.0, 3.2), constrained_layout=True)
    for path in paths:
        data = read_campaign(path)
        k = np.arange(len(data["phase"]))
        line, = ax.semilogy(k, data["mse"], linewidth=1.0, label=f"MSE, {os.path.basename(path)}")
        ax.semilogy(k, data["crlb_trace"], "--", color=line.get_color(), linewidth=0.8)
        mark_phases(ax, data["phase"])
    save_curves(fig, ax, "MSE (m$^2$); dashed: mean trace CRLB", out_path)


def save_curves(fig, ax, ylabel, out_path):
    """Labels, grid and legend of a panel of curves over the waypoints, then `fig` into out_path."""
    ax.set_xlabel("waypoint")
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(fontsize=7)
    fig.savefig(out_path, dpi=SETTINGS["dpi"])
    plt.close(fig)


def path_overlay(files, trial, out_path):
    """Trial `trial`'s UAV paths of several campaigns, one colour each, over their
    emitters and threats (uavgeo compare --paths)."""
    fig, ax = plt.subplots(figsize=(5.0, 5.0), constrained_layout=True)
    campaigns = []
    for index, path in enumerate(files):
        data = read_campaign(path, trial)
        if data["paths"] is None:
            raise BadCampaignFile(f"{path}: the path overlay needs /trials/uav_positions (run with --store full)")
        colour = PATH_COLOURS[index % len(PATH_COLOURS)]
        paths_km = data["paths"][0] / 1000.0  # [K+1, U, 2]
        for u in range(paths_km.shape[1]):
            draw_path(ax, paths_km[:, u, :], colour, os.path.basename(path) if u == 0 else None, 1.0)
        campaigns.append(data)
    draw_scene(ax, campaigns)
    fig.savefig(out_path, dpi=SETTINGS["dpi"])
    plt.close(fig)


def trial_figure(path, trial, out_path):
    """One trial of one campaign (uavgeo replay --plot): its UAV paths with the
    estimates over the scene, and below, its error |p̂(k) − p_e| against
    sqrt(trace CRLB(k)) per waypoint."""
    data = read_campaign(path, trial, with_summary=False)
    if data["paths"] is None:
        raise BadCampaignFile(f"{path}: the trial figure needs /trials/uav_positions (run with --store full)")
    fig, (ax, error_ax) = plt.subplots(2, 1, figsize=(5.0, 7.5), constrained_layout=True,
                                       gridspec_kw={"height_ratios": [5.0, 2.5]})
    paths_km = data["paths"][0] / 1000.0  # [K+1, U, 2]
    for u in range(paths_km.shape[1]):
        draw_path(ax, paths_km[:, u, :], PATH_COLOURS[u % len(PATH_COLOURS)], f"UAV {u + 1}", 1.0)
    estimate_km = data["estimate"] / 1000.0
    ax.plot(estimate_km[:, 0], estimate_km[:, 1], ".", color="k", markersize=2, alpha=0.5, label="estimate")
    draw_scene(ax, [data])
    ax.set_title(f"{os.path.basename(path)}, trial {trial}", fontsize=9)
    k = np.arange(len(data["phase"]))
    truth = data["emitters"][data["phase"]]
    error = np.sqrt(((data["estimate"] - truth) ** 2).sum(axis=-1))
    bound = np.sqrt(data["crlb"][:, 0, 0] + data["crlb"][:, 1, 1])
    error_ax.semilogy(k, error, linewidth=1.0, label="error")
    error_ax.semilogy(k, bound, linewidth=1.0, linestyle="--", label="sqrt trace CRLB")
    mark_phases(error_ax, data["phase"])
    save_curves(fig, error_ax, "m", out_path)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--campaigns", help="folder holding PANEL.h5 for every panel")
    parser.add_argument("--out", help="folder for the figures")
    parser.add_argument("--formats", default="png", help="comma-separated: png, pdf")
    parser.add_argument("--panels", default=",".join(PANELS), help="comma-separated subset of the panels")
    parser.add_argument("--overlay", metavar="FILE", help="draw the MSE curves of --files into FILE instead")
    parser.add_argument("--paths", metavar="FILE", help="draw one trial's UAV paths of --files into FILE instead")
    parser.add_argument("--trial-figure", metavar="FILE",
                        help="draw --trial of the one campaign in --files into FILE instead")
    parser.add_argument("--trial", type=int, default=0, help="the trial --paths and --trial-figure draw")
    parser.add_argument("--files", nargs="*", default=[], help="campaign files for --overlay and --paths")
    parser.add_argument("--study", metavar="CSV", help="draw a study's plots from its study.csv into --out instead")
    parser.add_argument("--dpi", type=int, default=SETTINGS["dpi"], help="resolution of raster figures")
    args = parser.parse_args(argv)
    SETTINGS["dpi"] = args.dpi
    try:
        if args.study:
            if not args.out:
                parser.error("--study needs --out")
            plot_study(args.study, args.out, [f for f in args.formats.split(",") if f], args.dpi)
            return 0
        if args.trial_figure:
            if len(args.files) != 1:
                parser.error("--trial-figure needs one campaign file in --files")
            trial_figure(args.files[0], args.trial, args.trial_figure)
            return 0
        if args.overlay or args.paths:
            if not args.files:
                parser.error("--overlay and --paths need --files")
            if args.overlay:
                overlay(args.files, args.overlay)
            if args.paths:
                path_overlay(args.files, args.trial, args.paths)
            return 0
        if not args.campaigns or not args.out:
            parser.error("--campaigns and --out are required")
        formats = [f for f in args.formats.split(",") if f]
        for f in formats:
            if f not in ("png", "pdf"):
                parser.error(f"unknown format {f!r}")
        os.makedirs(args.out, exist_ok=True)
        campaigns = {p: read_campaign(os.path.join(args.campaigns, f"{p}.h5"))
                     for p in args.panels.split(",") if p}
        for name, data in campaigns.items():
            trajectory_panel(name, data, args.out, formats)
            mse_panel(name, data, args.out, formats)
        if "fig4a" in campaigns and "fig4b" in campaigns:
            fig4c(campaigns["fig4a"], campaigns["fig4b"], args.out, formats)
    except (BadCampaignFile, BadStudyTable) as error:
        print(f"plot_figures: error: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
