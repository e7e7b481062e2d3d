"""The campaign file format as uavgeo_io reads it: the layout of formats 1
to 6 and the datasets added since (campaign_file.hpp, SPEC §11), the error a
refused file raises, and how a value comes out of HDF5.

A dataset the format gains is one row of LAYOUT (or of SUMMARY_DATASETS for
/summary); uavgeo_io re-exports every public name here.
"""

import numpy as np

FORMAT = "uavgeo-campaign"

# Labels of the dimensions whose entries have names.
LABELS = {
    "axis": ["x", "y"],
    "axis_col": ["x", "y"],
    "bound": ["low", "high"],
    "column": ["x", "y", "kappa"],
}
# Formats 1 and 2 stored the [aoa, scan] slots whatever the mission carried,
# without naming them (SPEC §13).
PART_ONE_SLOTS = (["aoa", "scan"], ["rad", "rad"])

# The layout of formats 1 to 6 (campaign_file.hpp, SPEC §11), and of the
# datasets added since: per group, per dataset, its dimensions, units and
# long_name.
LAYOUT = {
    "epochs": {
        "phase": (("epoch",), "1", "emitter index of epoch k (its phase)"),
        "waypoint_in_phase": (("epoch",), "1", "waypoint of epoch k counted from its phase's first"),
        "time": (("epoch",), "s", "time of epoch k since the mission start"),
        "beta": (("epoch",), "1", "beta (force term weight) used to plan from epoch k"),
    },
    "truth": {
        "emitters": (("emitter", "axis"), "m", "true emitter positions"),
        "threats": (("threat", "column"), "m", "threat positions and radii kappa"),
    },
    "trials": {
        "uav_positions": (("trial", "position_epoch", "uav", "axis"), "m", "UAV positions s(0) ... s(K)"),
        "measurements": (("trial", "epoch", "repeat", "uav", "slot"), None,
                         "measurement m of UAV i at epoch k, one slot per sensor kind"),
        "projected": (("trial", "epoch", "uav"), "1", "planner flag bits of UAV i's move planned from epoch k"),
        "estimate": (("trial", "epoch", "axis"), "m", "emitter estimate after epoch k (NaN where none)"),
        "crlb": (("trial", "epoch", "axis", "axis_col"), "m^2", "CRLB of epoch k at the true emitter"),
        "covariance": (("trial", "epoch", "axis", "axis_col"), "m^2",
                       "the estimator's own covariance of the estimate of epoch k"),
        "estimator_status": (("trial", "epoch"), "1", "estimator status code of epoch k (codes in attribute codes)"),
        "estimator_iterations": (("trial", "epoch"), "1", "solver iterations spent on epoch k"),
        "min_threat_clearance": (("trial", "phase", "threat"), "m", "smallest UAV distance to the threat in the phase"),
        "min_uav_separation": (("trial", "phase"), "m", "smallest distance between two UAVs in the phase"),
        "waypoints_to_min_range": (("trial", "phase"), "1", "first waypoint of the phase within d_min; -1 never"),
        "final_gaps": (("trial", "phase", "uav"), "degree", "angular gaps about the emitter at the phase's end"),
        "estimator_termination": (("trial", "epoch"), "1", "why the solve of epoch k ended (codes in attribute codes)"),
        "completed": (("trial",), "1", "1 once every dataset of the trial is written"),
    },
}
# /summary as kSummaryDatasets (montecarlo/include/uavgeo/montecarlo/campaign_datasets.hpp)
# lays it out, for files without the attributes (format 6 and older): per
# dataset its dimensions, units, long_name, the format that added it, and
# what it holds ("statistic", "count" of trials, or "band", never checked,
# as the C++ reader does not read it). A file of format 7 or later describes
# each dataset itself, and those attributes are what a reader shows.
SUMMARY_DATASETS = {
    "mse": (("epoch",), "m^2", "mean squared error of the estimate", 1, "statistic"),
    "mse_stderr": (("epoch",), "m^2", "standard error of mse", 1, "statistic"),
    "crlb_trace": (("epoch",), "m^2", "mean trace CRLB over trials_with_crlb", 1, "statistic"),
    "efficiency": (("epoch",), "1", "crlb_trace / mse over trials_with_crlb", 1, "statistic"),
    "rmse": (("epoch",), "m", "root mean squared error", 1, "statistic"),
    "trials_with_estimate": (("epoch",), "1", "completed trials with an estimate", 1, "count"),
    "trials_with_crlb": (("epoch",), "1", "of those, trials with a finite CRLB", 2, "count"),
    "nees": (("epoch",), "1", "mean NEES against the estimator's own covariance", 6, "statistic"),
    "nees_crlb": (("epoch",), "1", "mean NEES against the CRLB", 6, "statistic"),
    "trials_with_nees": (("epoch",), "1", "trials the nees is over", 6, "count"),
    "trials_with_nees_crlb": (("epoch",), "1", "trials the nees_crlb is over", 6, "count"),
    "nees_band": (("epoch", "bound"), "1", "95 % band of nees for a consistent estimator", 6, "band"),
    "nees_crlb_band": (("epoch", "bound"), "1", "95 % band of nees_crlb for a consistent estimator", 6, "band"),
}
LAYOUT["summary"] = {name: row[:3] for name, row in SUMMARY_DATASETS.items()}
GROUPS = tuple(LAYOUT)

# Attributes of HDF5's dimension-scale and netCDF-4's bookkeeping, which
# xarray shows as dimensions rather than as attributes.
BOOKKEEPING_ATTRIBUTES = {"CLASS", "NAME", "DIMENSION_LIST", "REFERENCE_LIST", "DIMENSION_LABELS",
                          "_Netcdf4Dimid", "_Netcdf4Coordinates", "_nc3_strict", "_NCProperties"}
# netCDF-4 marks a dimension that has no values of its own so.
NETCDF_DIMENSION_ONLY = "This is a netCDF dimension but not a netCDF variable"


class CampaignFileError(Exception):
    """A file that is not a campaign this reader understands; the message names the file and dataset."""


def _text(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray) and value.dtype.kind in "OSU":
        return [_text(v) for v in value.tolist()]
    return value


def _attribute_value(value):
    value = _text(value)
    if isinstance(value, np.generic):
        return value.item()
    return value


def _read(source, dataset):
    """All of `dataset`; HDF5's failures (a chunk whose Fletcher-32 checksum fails, one that does not
    inflate, an index past the file's end) named with the file and dataset."""
    try:
        return dataset[()]
    except OSError as error:
        raise CampaignFileError(f"{source}: {dataset.name}: cannot read ({error})") from None


def _dimension_coordinates(dataset):
    """Integer positions for the index dimensions, names for the labelled ones."""
    coords = {}
    for dim, size in dataset.sizes.items():
        if dim in dataset.coords:
            continue
        labels = LABELS.get(dim)
        coords[dim] = labels if labels is not None and len(labels) == size else np.arange(size)
    return coords
