#!/usr/bin/python3
"""Draws the figures of one campaign for `uavgeo report` (SPEC §23).

The MSE, CRLB and NEES panel of `uavgeo figures` into OUT/campaign_mse.png
and, where the file keeps the UAV positions (--store full), the trajectory
panel into OUT/campaign.png, with plot_figures.py's own drawing code: the
report shows a campaign as the figures pipeline does.
"""

import argparse
import os
import sys

import plot_figures


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--campaign", required=True, help="the campaign file (HDF5)")
    parser.add_argument("--title", default="", help="the panels' title")
    parser.add_argument("--out", required=True, help="folder for the figures")
    parser.add_argument("--dpi", type=int, default=140, help="resolution of the PNG figures")
    args = parser.parse_args(argv)
    plot_figures.SETTINGS["dpi"] = args.dpi
    try:
        data = plot_figures.read_campaign(args.campaign)
        os.makedirs(args.out, exist_ok=True)
        # The panels title themselves by their name; a campaign of no paper
        # panel is titled as the caller says.
        plot_figures.TITLES["campaign"] = args.title or os.path.basename(args.campaign)
        plot_figures.mse_panel("campaign", data, args.out, ["png"])
        if data["paths"] is not None:
            plot_figures.trajectory_panel("campaign", data, args.out, ["png"])
    except plot_figures.BadCampaignFile as error:
        print(f"report_figures: error: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
