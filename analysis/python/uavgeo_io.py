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

The parts: uavgeo_io_format.py (the layout table, CampaignFileError),
uavgeo_io_checks.py (what the C++ reader refuses) and
uavgeo_io_statistics.py; this module reads the groups and re-exports the rest.
"""

import os
import re
from dataclasses import dataclass, field

import h5py
import numpy as np
import xarray as xr
import yaml

# The format, the refusals and the statistics live in sibling modules; their
# public names are re-exported (__all__), so a notebook needs only uavgeo_io.
from uavgeo_io_checks import (PLANNER_FLAG_MASK, SENSOR_KINDS, _check_config, _check_root_attributes,
                              _check_rows_written, _check_schedule, _check_shape, _check_summary,
                              _check_trial_rows, _check_truth, _completed_flags, _configured_slots, _refuse,
                              _sizes)
from uavgeo_io_format import (BOOKKEEPING_ATTRIBUTES, FORMAT, GROUPS, LABELS, LAYOUT, NETCDF_DIMENSION_ONLY,
                              PART_ONE_SLOTS, SUMMARY_DATASETS, CampaignFileError, _attribute_value,
                              _dimension_coordinates, _read, _text)
from uavgeo_io_statistics import NORMAL_QUANTILE_975, epoch_statistics, nees, nees_band, phase_statistics

__all__ = ["BOOKKEEPING_ATTRIBUTES", "FORMAT", "GROUPS", "LABELS", "LAYOUT", "NETCDF_DIMENSION_ONLY",
           "NORMAL_QUANTILE_975", "PART_ONE_SLOTS", "PLANNER_FLAG_MASK", "SENSOR_KINDS", "SUMMARY_DATASETS",
           "Campaign", "CampaignFileError", "epoch_statistics", "nees", "nees_band", "open_campaign",
           "phase_statistics"]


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


def _status_codes(source, trials, name="estimator_status"):
    """Name -> code as /trials/<name>'s attribute codes documents them (the statuses, the terminations)."""
    text = trials[name].attrs.get("codes")
    if not isinstance(text, str):
        raise CampaignFileError(f"{source}: /trials/{name} lacks its attribute codes")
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
    termination_codes = (_status_codes(source, trials, "estimator_termination")
                         if "estimator_termination" in trials else {})
    _check_trial_rows(source, trials, format_version, status_codes, termination_codes)
    if summary is not None:
        _check_summary(source, summary, sizes["trial"], format_version)
    return Campaign(source, attrs, config, config_text, epochs, truth, trials, summary, status_codes)
