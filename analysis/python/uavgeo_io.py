"""uavgeo campaign files (SPEC §11, §17) as xarray Datasets, for notebooks.

    import uavgeo_io
    c = uavgeo_io.open_campaign("fig7a.h5")
    c.trials.estimate.sel(axis="x")            # [trial, epoch]
    s = uavgeo_io.epoch_statistics(c)          # the per-epoch statistics of /summary
    p = uavgeo_io.phase_statistics(c)          # the rows of `uavgeo summary --csv`

open_campaign reads every group with h5py into one xarray.Dataset each, with
the dimensions SPEC §17 names (trial, epoch, position_epoch for the K+1
positions, uav, repeat, slot, emitter, threat, axis, axis_col; bound for the
low/high of a NEES band, column for x, y, kappa of a threat; phase for the
mission metrics of format 8, /trials/min_threat_clearance [trial, phase,
threat], min_uav_separation and waypoints_to_min_range [trial, phase],
final_gaps [trial, phase, uav]) and units and long_name on every variable
but /trials/measurements of slots of different units, which has no units
(CF's units are one unit) and the coordinate slot_units instead. Files of format 6 and older carry no
dimension scales, so the names come from the layout documented in
montecarlo/include/uavgeo/montecarlo/campaign_file.hpp; a dimension scale or
a units/long_name attribute the file has takes precedence.

The statistics follow montecarlo/src/campaign_statistics.cpp (per epoch) and
campaign_confidence.cpp (per phase) definition for definition, so that they
equal the file's /summary and `uavgeo summary --csv`: only completed trials
count, the error is |p̂(k) - p_e|² with p_e the true emitter of epoch k's
phase, the CRLB trace and efficiency are over the trials whose CRLB is finite
too, and a NEES is over the trials whose P is positive definite. The time to
accuracy is given without its bootstrap interval.
"""

import os
import re
from dataclasses import dataclass, field

import h5py
import numpy as np
import pandas as pd
import scipy.special
import xarray as xr
import yaml

FORMAT = "uavgeo-campaign"
NORMAL_QUANTILE_975 = scipy.special.ndtri(0.975)  # the 1.96 of a 95 % interval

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


@dataclass
class Campaign:
    path: str
    attrs: dict  # the root attributes: format, format_version, seed, trials, store, ...
    config: dict  # /config, the resolved mission YAML, parsed
    config_text: str
    epochs: xr.Dataset
    truth: xr.Dataset
    trials: xr.Dataset  # the completed trials unless opened with completed_only=False
    summary: xr.Dataset | None  # None until the campaign finished (format 1 files lack some of it)
    status_codes: dict = field(default_factory=dict)  # estimator status name -> code, from the file

    @property
    def format_version(self):
        return int(self.attrs["format_version"])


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


def _attributes(node):
    return {k: _attribute_value(v) for k, v in node.attrs.items() if k not in BOOKKEEPING_ATTRIBUTES}


def _file_dimension(dataset, axis):
    """The name and values of dataset's dimension `axis` as the file attaches it, or (None, None)."""
    scales = dataset.dims[axis]
    if len(scales) == 0:
        return None, None
    scale = scales[0]
    name = os.path.basename(scale.name)
    values = None
    marker = _text(scale.attrs.get("NAME", b""))
    if not (isinstance(marker, str) and marker.startswith(NETCDF_DIMENSION_ONLY)) and scale.shape:
        values = _text(scale[()])
    return name, values


def _read(source, dataset):
    """All of `dataset`; HDF5's failures (a chunk whose Fletcher-32 checksum fails, one that does not
    inflate, an index past the file's end) named with the file and dataset."""
    try:
        return dataset[()]
    except OSError as error:
        raise CampaignFileError(f"{source}: {dataset.name}: cannot read ({error})") from None


def _variable(source, group, name, dataset, sizes):
    documented_dims, units, long_name = LAYOUT[group].get(name, (None, None, None))
    _check_shape(source, dataset, documented_dims, sizes)
    data = _read(source, dataset)
    attrs = _attributes(dataset)
    dims, coords = [], {}
    for axis in range(data.ndim):
        file_name, values = _file_dimension(dataset, axis)
        if file_name is not None:
            dims.append(file_name)
            if values is not None and len(values) == data.shape[axis]:
                coords[file_name] = values
        elif documented_dims is not None and len(documented_dims) == data.ndim:
            dims.append(documented_dims[axis])
        else:
            raise CampaignFileError(f"{source}: /{group}/{name} has shape {data.shape}, which the campaign "
                                    f"layout does not describe")
    if data.dtype.kind == "S":
        data = data.astype(str)
    # Before format 7 /epochs/time said "s since mission start", which CF
    # readers take for a date's reference; the meaning is in long_name.
    if attrs.get("units") == "s since mission start":
        attrs["units"] = "s"
    attrs.setdefault("units", units)
    attrs.setdefault("long_name", long_name or attrs.get("description", name))
    return xr.Variable(dims, data, attrs), coords


def _dimension_coordinates(dataset):
    """Integer positions for the index dimensions, names for the labelled ones."""
    coords = {}
    for dim, size in dataset.sizes.items():
        if dim in dataset.coords:
            continue
        labels = LABELS.get(dim)
        coords[dim] = labels if labels is not None and len(labels) == size else np.arange(size)
    return coords


def _group(source, h5, group, sizes, rows=None):
    if group not in h5:
        raise CampaignFileError(f"{source}: missing group /{group}")
    variables, coords = {}, {}
    for name, dataset in h5[group].items():
        if not isinstance(dataset, h5py.Dataset) or h5py.h5ds.is_scale(dataset.id):
            continue
        variable, file_coords = _variable(source, group, name, dataset, sizes)
        variables[name] = variable
        coords.update(file_coords)
    result = xr.Dataset(variables, coords=coords, attrs=_attributes(h5[group]))
    result = result.assign_coords(_dimension_coordinates(result))
    return result if rows is None else result.isel(trial=rows)


def _slot_coordinates(source, trials, format_version):
    if "measurements" not in trials:
        return trials
    if format_version >= 3:
        attrs = trials.measurements.attrs
        if "slots" not in attrs or "slot_units" not in attrs:
            raise CampaignFileError(f"{source}: /trials/measurements lacks its attributes slots and slot_units")
        names, units = list(attrs["slots"]), list(attrs["slot_units"])
    else:
        names, units = PART_ONE_SLOTS
    if len(names) != trials.sizes["slot"] or len(units) != len(names):
        raise CampaignFileError(f"{source}: /trials/measurements has {trials.sizes['slot']} slots but its "
                                f"attributes name {names} in {units}")
    trials = trials.assign_coords(slot=names, slot_units=("slot", units))
    # One unit, or none: format 7 wrote "rad, s" for mixed slots, which is no
    # CF unit; slot_units says each slot's.
    if len(set(units)) == 1:
        trials.measurements.attrs["units"] = units[0]
    else:
        trials.measurements.attrs.pop("units", None)
    return trials


def _status_codes(source, trials):
    """Status name -> code as /trials/estimator_status's attribute codes documents them."""
    text = trials.estimator_status.attrs.get("codes")
    if not isinstance(text, str):
        raise CampaignFileError(f"{source}: /trials/estimator_status lacks its attribute codes")
    return {m.group(2): int(m.group(1)) for m in re.finditer(r"^(\d+) (\w+):", text, re.MULTILINE)}


def open_campaign(path, completed_only=True):
    """The campaign file at `path`, every group read into memory.

    With completed_only (the default) `trials` holds the completed trials
    only, their `trial` coordinate the trial's index in the file; otherwise
    every row, those of trials not (yet) run holding fill values, and
    `trials.completed` says which are which.

    A file `uavgeo summary` refuses is refused here too, with a
    CampaignFileError naming the file and the dataset (see _check_schedule
    and the checks after it).
    """
    source = os.fspath(path)
    try:
        h5 = h5py.File(source, "r")
    except OSError as error:
        raise CampaignFileError(f"{source}: not a readable HDF5 file ({error})") from None
    with h5:
        attrs = _attributes(h5)
        if attrs.get("format") != FORMAT:
            raise CampaignFileError(f"{source}: not a uavgeo campaign file (root attribute format is "
                                    f"{attrs.get('format')!r})")
        _check_root_attributes(source, attrs)
        if "config" not in h5:
            raise CampaignFileError(f"{source}: missing dataset /config")
        config_text = _text(_read(source, h5["config"]))
        try:
            config = yaml.safe_load(config_text)
        except yaml.YAMLError as error:
            raise CampaignFileError(f"{source}: /config does not parse ({error})") from None
        if not isinstance(config, dict):
            raise CampaignFileError(f"{source}: /config does not parse (a mission config is a mapping)")
        if "trials/completed" not in h5:
            raise CampaignFileError(f"{source}: missing dataset /trials/completed")
        sizes = _sizes(source, h5, attrs, config)
        completed = _completed_flags(source, h5, sizes)
        rows = np.flatnonzero(completed) if completed_only else None
        epochs = _group(source, h5, "epochs", sizes)
        truth = _group(source, h5, "truth", sizes)
        _check_schedule(source, epochs, sizes["emitter"])
        _check_truth(source, truth)
        _check_config(source, attrs, config, sizes, epochs, truth)
        format_version = int(attrs["format_version"])
        _check_rows_written(source, h5, completed)
        trials = _slot_coordinates(source, _group(source, h5, "trials", sizes, rows), format_version)
        summary = _group(source, h5, "summary", sizes) if "summary" in h5 else None
    if "measurements" in trials and list(trials.slot.values) != _configured_slots(config, attrs):
        _refuse(source, f"the attribute slots of /trials/measurements = {list(trials.slot.values)}, but the sensors "
                        f"of /config make it {_configured_slots(config, attrs)}")
    status_codes = _status_codes(source, trials)
    _check_trial_rows(source, trials, format_version, status_codes)
    if summary is not None:
        _check_summary(source, summary, sizes["trial"], format_version)
    return Campaign(source, attrs, config, config_text, epochs, truth, trials, summary, status_codes)


# --- what the C++ reader refuses ------------------------------------------
# montecarlo/src/campaign_file_checks.cpp (when a file is opened) and
# campaign_file_trials.cpp (when a trial's rows are read) check every value
# that indexes a table or sizes one; the same checks here, so that a
# notebook never computes statistics of a file
# `uavgeo summary` refuses. Messages follow the app's, dataset first.

# The bits planner flags may set (kPlannerFlagMask, core/include/uavgeo/core/planner.hpp);
# formats 1 to 3 stored eq. (17)'s flag alone.
PLANNER_FLAG_MASK = 0b1111
# SPEC §13's sensor kinds in slot order (kSensorKinds).
SENSOR_KINDS = ("aoa", "scan", "tdoa", "fdoa")


def _refuse(source, what):
    raise CampaignFileError(f"{source}: {what}")


def _shape_text(shape):
    return "[" + ", ".join(str(d) for d in shape) + "]"


def _count_text(count, noun):
    return f"{count} {noun}{'' if count == 1 else 's'}"


def _check_root_attributes(source, attrs):
    for name in ("format_version", "trials"):
        if not isinstance(attrs.get(name), int):
            _refuse(source, f"the attribute {name} of / is {attrs.get(name)!r}, but it should be an integer")
    if attrs["format_version"] < 1:
        _refuse(source, f"campaign format version {attrs['format_version']}, which no uavgeo writes (the first is 1)")
    if attrs["trials"] < 1:
        _refuse(source, f"the attribute trials of / = {attrs['trials']}, but a campaign has a trial at least")


def _dataset(source, h5, name):
    if name not in h5 or not isinstance(h5[name], h5py.Dataset):
        _refuse(source, f"/{name} is missing")
    return h5[name]


def _sizes(source, h5, attrs, config):
    """The extents of the layout's dimensions: N, K, E, T and the /trials attributes U, M; the slot count S
    from the sensors /config gives."""
    phase = _dataset(source, h5, "epochs/phase")
    if len(phase.shape) != 1 or phase.shape[0] == 0:
        _refuse(source, f"/epochs/phase has shape {_shape_text(phase.shape)}, but it should be [K], K >= 1 epochs")
    emitters = _dataset(source, h5, "truth/emitters")
    if len(emitters.shape) != 2 or emitters.shape[0] == 0 or emitters.shape[1] != 2:
        _refuse(source, f"/truth/emitters has shape {_shape_text(emitters.shape)}, but it should be [E, 2], "
                        f"E >= 1 emitters")
    threats = _dataset(source, h5, "truth/threats")
    if len(threats.shape) != 2 or threats.shape[1] != 3:
        _refuse(source, f"/truth/threats has shape {_shape_text(threats.shape)}, but it should be [T, 3]")
    if "trials" not in h5:
        _refuse(source, "missing group /trials")
    counts = {}
    for name, noun in (("uavs", "a mission has a UAV"), ("measurements_per_waypoint", "a waypoint has a measurement")):
        value = _attribute_value(h5["trials"].attrs.get(name))
        if not isinstance(value, int) or value < 1:
            _refuse(source, f"the attribute {name} of /trials = {value!r}, but {noun} at least")
        counts[name] = value
    k = phase.shape[0]
    return {"trial": attrs["trials"], "epoch": k, "position_epoch": k + 1, "uav": counts["uavs"],
            "repeat": counts["measurements_per_waypoint"], "slot": len(_configured_slots(config, attrs)),
            "emitter": emitters.shape[0], "threat": threats.shape[0], "axis": 2, "axis_col": 2, "bound": 2,
            "column": 3}


def _configured_slots(config, attrs):
    if attrs["format_version"] < 3:
        return PART_ONE_SLOTS[0]
    uavs = config.get("uavs") or []
    carried = {kind for uav in uavs if isinstance(uav, dict) for kind in (uav.get("sensors") or [])}
    return [kind for kind in SENSOR_KINDS if kind in carried]


def _check_shape(source, dataset, documented_dims, sizes):
    if documented_dims is None:
        return
    expected = tuple(sizes.get(d) for d in documented_dims)
    if None in expected:
        return  # a dimension this reader does not size
    if dataset.shape != expected:
        what = ", ".join(f"{d} = {sizes[d]}" for d in dict.fromkeys(documented_dims) if d not in LABELS)
        _refuse(source, f"{dataset.name} has shape {_shape_text(dataset.shape)}, but {what} make it "
                        f"{_shape_text(expected)}")
    if dataset.dtype.kind not in "iuf":
        _refuse(source, f"{dataset.name} holds {dataset.dtype}, but it should hold numbers")


def _completed_flags(source, h5, sizes):
    completed = h5["trials/completed"]
    if completed.shape != (sizes["trial"],):
        _refuse(source, f"/trials/completed has shape {_shape_text(completed.shape)}, but N = {sizes['trial']} "
                        f"makes it [{sizes['trial']}]")
    if completed.dtype.kind not in "iu":
        _refuse(source, f"/trials/completed holds {completed.dtype}, but completion flags are integers")
    flags = _read(source, completed)
    bad = np.flatnonzero((flags != 0) & (flags != 1))
    if len(bad):
        _refuse(source, f"/trials/completed[{bad[0]}] = {flags[bad[0]]}, but a completion flag is 0 or 1")
    return flags.astype(bool)


def _integers(source, variable, name):
    if variable.dtype.kind not in "iu":
        _refuse(source, f"{name} holds {variable.dtype}, but it should hold integers")
    return variable.values.astype(np.int64)


def _check_schedule(source, epochs, emitters):
    """SPEC §7's phases as EpochSchedule::from_config lays them out (check_schedule in campaign_file_checks.cpp)."""
    phase = _integers(source, epochs.phase, "/epochs/phase")
    waypoint = _integers(source, epochs.waypoint_in_phase, "/epochs/waypoint_in_phase")
    for k, p in enumerate(phase):
        at = f"/epochs/phase[{k}] = {p}"
        if p < 0 or p >= emitters:
            _refuse(source, f"{at}, but /truth/emitters has {_count_text(emitters, 'emitter')}")
        if k == 0 and p != 0:
            _refuse(source, f"{at}, but the first epoch is of phase 0")
        if k > 0 and p not in (phase[k - 1], phase[k - 1] + 1):
            _refuse(source, f"{at} after /epochs/phase[{k - 1}] = {phase[k - 1]}: the phases run in order, each "
                            f"emitter's epochs one after the other")
    if phase[-1] + 1 != emitters:
        _refuse(source, f"/epochs/phase ends in phase {phase[-1]}, but /truth/emitters has "
                        f"{_count_text(emitters, 'emitter')}, each with a phase")
    expected = 0
    for k in range(len(phase)):
        expected = expected + 1 if k > 0 and phase[k] == phase[k - 1] else 0
        if waypoint[k] != expected:
            _refuse(source, f"/epochs/waypoint_in_phase[{k}] = {waypoint[k]}, but epoch {k} is waypoint {expected} "
                            f"of phase {phase[k]}")
    time, beta = epochs.time.values, epochs.beta.values
    for k in range(len(phase)):
        if not np.isfinite(time[k]) or time[k] < 0:
            _refuse(source, f"/epochs/time[{k}] = {time[k]:.10g}, but times are finite seconds since the mission "
                            f"start")
        if k > 0 and not time[k] > time[k - 1]:
            _refuse(source, f"/epochs/time[{k}] = {time[k]:.10g} is not after /epochs/time[{k - 1}] = "
                            f"{time[k - 1]:.10g}")
        if not np.isfinite(beta[k]) or beta[k] < 0:
            _refuse(source, f"/epochs/beta[{k}] = {beta[k]:.10g}, but beta is finite and >= 0")


def _check_truth(source, truth):
    for e, position in enumerate(truth.emitters.values):
        if not np.isfinite(position).all():
            _refuse(source, f"/truth/emitters[{e}] = ({position[0]:.10g}, {position[1]:.10g}) is not a position")
    for t, (x, y, kappa) in enumerate(truth.threats.values):
        if not (np.isfinite([x, y, kappa]).all() and kappa > 0):
            _refuse(source, f"/truth/threats[{t}] = ({x:.10g}, {y:.10g}, {kappa:.10g}), but a threat is a finite "
                            f"position with kappa > 0")


def _require_configured_count(source, name, stored, noun, configured):
    if stored != configured:
        _refuse(source, f"{name} has {_count_text(stored, noun)}, but /config has {configured}")


def _check_config(source, attrs, config, sizes, epochs, truth):
    """The resolved /config says again what the attributes and datasets say (check_config)."""
    if config.get("name") != attrs.get("name"):
        _refuse(source, f"the attribute name of / = \"{attrs.get('name')}\", but /config names the mission "
                        f"\"{config.get('name')}\"")
    try:
        uavs = len(config["uavs"])
        repeats = config.get("measurements_per_waypoint", 1)
        emitters = [(float(e["position"][0]), float(e["position"][1]), int(e["waypoints"]))
                    for e in config["emitters"]]
        threats = [(float(t["position"][0]), float(t["position"][1]), float(t["kappa"]))
                   for t in config.get("threats") or []]
    except (KeyError, TypeError, ValueError, IndexError) as error:
        _refuse(source, f"/config does not describe a mission ({error!r})")
    if uavs != sizes["uav"]:
        _refuse(source, f"the attribute uavs of /trials = {sizes['uav']}, but /config has {_count_text(uavs, 'UAV')}")
    if repeats != sizes["repeat"]:
        _refuse(source, f"the attribute measurements_per_waypoint of /trials = {sizes['repeat']}, but /config has "
                        f"{repeats}")
    positions = truth.emitters.values
    _require_configured_count(source, "/truth/emitters", len(positions), "emitter", len(emitters))
    phase = epochs.phase.values
    for e, (x, y, waypoints) in enumerate(emitters):
        if (positions[e] != (x, y)).any():
            _refuse(source, f"/truth/emitters[{e}] = ({positions[e][0]:.10g}, {positions[e][1]:.10g}), but /config "
                            f"puts emitter {e} at ({x:.10g}, {y:.10g})")
        if (phase == e).sum() != waypoints:
            _refuse(source, f"/config gives emitter {e} {waypoints} waypoints, but /epochs/phase has "
                            f"{(phase == e).sum()} epochs of phase {e}")
    stored_threats = truth.threats.values
    _require_configured_count(source, "/truth/threats", len(stored_threats), "threat", len(threats))
    for t, threat in enumerate(threats):
        if (stored_threats[t] != threat).any():
            _refuse(source, f"/truth/threats[{t}] = ({', '.join(f'{v:.10g}' for v in stored_threats[t])}), but "
                            f"/config has ({', '.join(f'{v:.10g}' for v in threat)})")
def _check_rows_written(source, h5, completed):
    """A trial is marked completed only once its rows are on disk, one chunk a row: a dataset with fewer
    chunks than marks lost rows (a flush cut short)."""
    marked = int(completed.sum())
    for name, dataset in h5["trials"].items():
        if not isinstance(dataset, h5py.Dataset) or dataset.chunks is None or dataset.chunks[0] != 1:
            continue
        written = dataset.id.get_num_chunks()
        if written < marked:
            _refuse(source, f"/trials/completed marks {_count_text(marked, 'trial')} completed, but {dataset.name} "
                            f"holds rows of {written}")


def _check_rows(source, variable, name, valid, rule):
    """Refuses the first element of `variable` (of the trials read) that is not `valid`, by its index in the file."""
    values = variable.values
    bad = np.argwhere(~valid(values))
    if len(bad):
        index = list(bad[0])
        trial_axis = variable.dims.index("trial") if "trial" in variable.dims else None
        if trial_axis is not None:
            index[trial_axis] = int(variable["trial"].values[index[trial_axis]])
        _refuse(source, f"{name}[{', '.join(str(int(i)) for i in index)}] = {values[tuple(bad[0])]}, but {rule}")


def _check_trial_rows(source, trials, format_version, status_codes):
    """The per-trial values read_trial() and read_statuses() check."""
    codes = sorted(status_codes.values())
    known = np.array([-1] + codes)
    _integers(source, trials.estimator_status, "/trials/estimator_status")
    _check_rows(source, trials.estimator_status, "/trials/estimator_status", lambda v: np.isin(v, known),
                f"an estimator status is -1 (trial not run) or one of the codes its attributes document, "
                f"{', '.join(str(c) for c in codes)}")
    _integers(source, trials.estimator_iterations, "/trials/estimator_iterations")
    _check_rows(source, trials.estimator_iterations, "/trials/estimator_iterations", lambda v: v >= 0,
                "an iteration count is >= 0")
    if "projected" in trials:
        bits = PLANNER_FLAG_MASK if format_version >= 4 else 1
        _integers(source, trials.projected, "/trials/projected")
        _check_rows(source, trials.projected, "/trials/projected", lambda v: (v.astype(np.int64) & ~bits) == 0,
                    "a flag sets only the bits its attribute flag_masks documents" if format_version >= 4 else
                    "a flag of campaign format 1 to 3 is 0 or 1")


def _check_summary(source, summary, trials, format_version):
    """read_statistics(): every dataset of the file's format there, counts between 0 and N, a subset's count at
    most trials_with_estimate's."""
    present = {name: kind for name, (_, _, _, first, kind) in SUMMARY_DATASETS.items() if first <= format_version}
    for name, kind in present.items():
        if kind != "band" and name not in summary:
            _refuse(source, f"/summary/{name} is missing")
    counts = [name for name, kind in present.items() if kind == "count"]
    for name in counts:
        values = _integers(source, summary[name], f"/summary/{name}")
        bad = np.flatnonzero((values < 0) | (values > trials))
        if len(bad):
            _refuse(source, f"/summary/{name}[{bad[0]}] = {values[bad[0]]}, but the file has "
                            f"{_count_text(trials, 'trial')}")
    with_estimate = summary.trials_with_estimate.values
    for name in counts:
        if name == "trials_with_estimate":
            continue
        bad = np.flatnonzero(summary[name].values > with_estimate)
        if len(bad):
            _refuse(source, f"/summary/{name}[{bad[0]}] = {summary[name].values[bad[0]]}, more than "
                            f"/summary/trials_with_estimate[{bad[0]}] = {with_estimate[bad[0]]}")


# --- statistics -----------------------------------------------------------


def nees(error, covariance):
    """eᵀP⁻¹e over the trailing axes (error [..., 2], covariance [..., 2, 2]);
    NaN unless P is finite and positive definite. Eigen's LLT, as
    campaign_statistics.cpp's nees() takes it: from P's lower triangle."""
    p00, p10, p11 = covariance[..., 0, 0], covariance[..., 1, 0], covariance[..., 1, 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        l00 = np.sqrt(p00)
        l10 = p10 / l00
        pivot = p11 - l10 * l10
        y0 = error[..., 0] / l00
        y1 = (error[..., 1] - l10 * y0) / np.sqrt(pivot)
        usable = np.isfinite(covariance).all(axis=(-2, -1)) & (p00 > 0) & (pivot > 0)
        return np.where(usable, y0 * y0 + y1 * y1, np.nan)


def nees_band(trials):
    """[χ²₂ₙ(0.025)/n, χ²₂ₙ(0.975)/n] for n = trials, [..., 2]; NaN where n < 1."""
    n = np.asarray(trials, dtype=float)
    safe = np.where(n >= 1, n, 1.0)
    # The χ²₂ₙ quantile is 2·P⁻¹(n, q), P the regularized lower incomplete gamma function.
    band = np.stack([2 * scipy.special.gammaincinv(safe, 0.025) / safe,
                     2 * scipy.special.gammaincinv(safe, 0.975) / safe], axis=-1)
    return np.where((n >= 1)[..., None], band, np.nan)


def _completed(campaign):
    trials = campaign.trials
    if "completed" in trials:
        trials = trials.isel(trial=np.flatnonzero(trials.completed.values != 0))
    return trials


def _arrays(campaign):
    """The completed trials' estimates [n,K,2], CRLBs and covariances [n,K,2,2]
    (NaN for a file of format 5 or older), statuses [n,K], and the truth [K,2]."""
    trials = _completed(campaign)
    estimate = trials.estimate.transpose("trial", "epoch", "axis").values
    crlb = trials.crlb.transpose("trial", "epoch", "axis", "axis_col").values
    if "covariance" in trials:
        covariance = trials.covariance.transpose("trial", "epoch", "axis", "axis_col").values
    else:
        covariance = np.full_like(crlb, np.nan)
    status = trials.estimator_status.transpose("trial", "epoch").values.astype(np.int64)
    emitters = campaign.truth.emitters.transpose("emitter", "axis").values
    truth = emitters[campaign.epochs.phase.values]
    return estimate, crlb, covariance, status, truth


def _mean(values, counted):
    """Per column: the mean of values where counted, its sample variance, the count (NaN means for none)."""
    count = counted.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(counted, values, 0.0).sum(axis=0) / count
        deviation = np.where(counted, values - mean, 0.0)
        variance = (deviation * deviation).sum(axis=0) / (count - 1)
    mean = np.where(count > 0, mean, np.nan)
    variance = np.where(count > 1, variance, np.nan)
    return mean, variance, count


def epoch_statistics(campaign):
    """/summary recomputed from the completed trials (campaign_statistics.cpp), as an xarray.Dataset over epoch."""
    estimate, crlb, covariance, _, truth = _arrays(campaign)
    deviation = estimate - truth
    error = (deviation * deviation).sum(axis=-1)
    has_estimate = np.isfinite(estimate).all(axis=-1)
    trace = crlb[..., 0, 0] + crlb[..., 1, 1]
    with_crlb = has_estimate & np.isfinite(trace)
    mse, variance, with_estimate = _mean(error, has_estimate)
    crlb_trace, _, crlb_count = _mean(trace, with_crlb)
    mse_with_crlb, _, _ = _mean(error, with_crlb)
    own = nees(deviation, covariance)
    bound = nees(deviation, crlb)
    nees_own, _, nees_count = _mean(own, has_estimate & np.isfinite(own))
    nees_bound, _, nees_crlb_count = _mean(bound, has_estimate & np.isfinite(bound))
    with np.errstate(invalid="ignore"):
        values = {
            "mse": mse,
            "mse_stderr": np.sqrt(variance / with_estimate),
            "crlb_trace": crlb_trace,
            "efficiency": crlb_trace / mse_with_crlb,
            "rmse": np.sqrt(mse),
            "trials_with_estimate": with_estimate.astype(np.int64),
            "trials_with_crlb": crlb_count.astype(np.int64),
            "nees": nees_own,
            "nees_crlb": nees_bound,
            "trials_with_nees": nees_count.astype(np.int64),
            "trials_with_nees_crlb": nees_crlb_count.astype(np.int64),
            "nees_band": nees_band(nees_count),
            "nees_crlb_band": nees_band(nees_crlb_count),
        }
    if set(values) != set(SUMMARY_DATASETS):
        raise AssertionError("epoch_statistics computes other datasets than /summary holds")
    variables = {}
    for name, data in values.items():
        dims, units, long_name = LAYOUT["summary"][name]
        # The file's own description where it has one (format 7 and later).
        stored = campaign.summary[name].attrs if campaign.summary is not None and name in campaign.summary else {}
        variables[name] = xr.Variable(dims, data, {"units": stored.get("units", units),
                                                   "long_name": stored.get("long_name", long_name)})
    result = xr.Dataset(variables)
    return result.assign_coords(_dimension_coordinates(result))


def _estimate(mean, variance, count):
    """campaign_confidence.cpp's estimate_of: value, standard error, 95 % interval."""
    with np.errstate(invalid="ignore", divide="ignore"):
        se = np.sqrt(variance / count)
    se = np.where(count > 1, se, np.nan)
    z = NORMAL_QUANTILE_975
    return [mean, se, mean - z * se, mean + z * se]


def _waypoints_until_below(rmse, threshold):
    """The 1-based waypoint from which rmse stays below threshold to the end; NaN if it never does."""
    below = rmse < threshold  # NaN (no trial) is not below
    if not below[-1]:
        return np.nan
    last_above = np.flatnonzero(~below)
    return float(last_above[-1] + 2) if len(last_above) else 1.0


def _mission_metric_rows(trials, p, row):
    """Phase p's rows of the mission metrics (safety_confidence.cpp), from the datasets of format 8."""
    def stat(metric, values, smallest=False):
        values = np.asarray(values, dtype=float)
        row(p, metric, *_estimate(*_mean(values, np.isfinite(values))))
        if smallest:
            kept = values[~np.isnan(values)]
            row(p, "smallest_" + metric, kept.min() if kept.size else np.nan)

    if "min_threat_clearance" in trials:
        clearance = trials.min_threat_clearance.isel(phase=p).transpose("trial", "threat").values
        for t in range(clearance.shape[1]):
            stat(f"min_threat_clearance_m_threat{t}", clearance[:, t], smallest=True)
        if clearance.shape[1] > 0:
            # min, not nanmin: a trial with no clearance (not completed) has no nearest one either.
            stat("nearest_threat_clearance_m", clearance.min(axis=1))
    stat("min_uav_separation_m", trials.min_uav_separation.isel(phase=p).values, smallest=True)
    waypoints = trials.waypoints_to_min_range.isel(phase=p).values
    stat("waypoints_to_min_range", np.where(waypoints >= 0, waypoints, np.nan))
    stat("fraction_reaching_min_range", (waypoints >= 0).astype(float))
    gaps = trials.final_gaps.isel(phase=p).transpose("trial", "uav").values
    for j in range(gaps.shape[1]):
        stat(f"final_gap_deg_{j}", gaps[:, j])


def phase_statistics(campaign):
    """Per phase, what `uavgeo summary --csv` writes (campaign_confidence.cpp), as a pandas DataFrame with columns
    phase, metric, value, standard_error, ci95_low, ci95_high; the waypoint rows without their bootstrap interval,
    the mission metrics only from a file of format 8 (the app computes an older full file's from its positions)."""
    estimate, crlb, covariance, status, truth = _arrays(campaign)
    deviation = estimate - truth
    error = (deviation * deviation).sum(axis=-1)
    # A status of -1 (not run) in a completed trial is a damaged cell: no solve, no estimate.
    run = status >= 0
    has_estimate = np.isfinite(estimate).all(axis=-1) & run
    phase = campaign.epochs.phase.values
    rows = []
    nan = np.nan

    def row(p, metric, value, se=nan, low=nan, high=nan):
        rows.append((p, metric, float(value), float(se), float(low), float(high)))

    for p in range(int(phase.max()) + 1):
        epochs = np.flatnonzero(phase == p)
        last = epochs[-1]
        final = has_estimate[:, last]
        final_error = error[:, last]
        mse = _estimate(*_mean(final_error, final))
        rmse = np.sqrt(mse[0])
        with np.errstate(invalid="ignore", divide="ignore"):
            rmse_row = [rmse, mse[1] / (2 * rmse), np.sqrt(np.maximum(mse[2], 0.0)), np.sqrt(mse[3])]
        trace = crlb[:, last, 0, 0] + crlb[:, last, 1, 1]
        paired = final & np.isfinite(trace)
        crlb_mean, crlb_variance, n = _mean(trace, paired)
        error_mean, error_variance, _ = _mean(final_error, paired)
        ratio = crlb_mean / error_mean if n > 0 else nan
        ratio_se = nan
        if n > 1:
            cross = ((trace - crlb_mean) * (final_error - error_mean))[paired].sum() / (n - 1)
            ratio_se = np.sqrt(max(0.0, crlb_variance - 2 * ratio * cross + ratio * ratio * error_variance) /
                               (n * error_mean * error_mean))
        z = NORMAL_QUANTILE_975
        own = nees(deviation[:, last], covariance[:, last])
        bound = nees(deviation[:, last], crlb[:, last])
        own_moments = _mean(own, final & np.isfinite(own))
        bound_moments = _mean(bound, final & np.isfinite(bound))
        row(p, "final_mse_m2", *mse)
        row(p, "final_rmse_m", *rmse_row)
        row(p, "final_crlb_trace_m2", *_estimate(crlb_mean, crlb_variance, n))
        row(p, "efficiency", ratio, ratio_se, ratio - z * ratio_se, ratio + z * ratio_se)
        row(p, "final_nees", *_estimate(*own_moments))
        row(p, "final_nees_crlb", *_estimate(*bound_moments))
        for metric, count in (("final_nees_band", own_moments[2]), ("final_nees_crlb_band", bound_moments[2])):
            low, high = nees_band(count)
            row(p, metric, 2.0 if count > 0 else nan, nan, low, high)
        mean_error, _, _ = _mean(error[:, epochs], has_estimate[:, epochs])
        with np.errstate(invalid="ignore"):
            curve = np.sqrt(mean_error)
        row(p, "waypoints_to_rmse_1km", _waypoints_until_below(curve, 1000.0))
        row(p, "waypoints_to_rmse_100m", _waypoints_until_below(curve, 100.0))
        phase_status = status[:, epochs]
        for name, code in sorted(campaign.status_codes.items(), key=lambda item: item[1]):
            row(p, f"solves_{name}", (phase_status == code).sum())
        row(p, "solves_carried_forward", ((phase_status != 0) & has_estimate[:, epochs]).sum())
        converged = status[:, last] == 0
        row(p, "final_converged", converged.sum())
        row(p, "final_carried_forward", (~converged & final).sum())
        row(p, "final_without_estimate", (~converged & ~final).sum())
        if "min_uav_separation" in campaign.trials:
            _mission_metric_rows(_completed(campaign), p, row)
    return pd.DataFrame(rows, columns=["phase", "metric", "value", "standard_error", "ci95_low", "ci95_high"])
