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
    "summary": {
        "mse": (("epoch",), "m^2", "mean squared error of the estimate"),
        "mse_stderr": (("epoch",), "m^2", "standard error of mse"),
        "crlb_trace": (("epoch",), "m^2", "mean trace CRLB over trials_with_crlb"),
        "efficiency": (("epoch",), "1", "crlb_trace / mse over trials_with_crlb"),
        "rmse": (("epoch",), "m", "root mean squared error"),
        "trials_with_estimate": (("epoch",), "1", "completed trials with an estimate"),
        "trials_with_crlb": (("epoch",), "1", "of those, trials with a finite CRLB"),
        "nees": (("epoch",), "1", "mean NEES against the estimator's own covariance"),
        "nees_crlb": (("epoch",), "1", "mean NEES against the CRLB"),
        "trials_with_nees": (("epoch",), "1", "trials the nees is over"),
        "trials_with_nees_crlb": (("epoch",), "1", "trials the nees_crlb is over"),
        "nees_band": (("epoch", "bound"), "1", "95 % band of nees for a consistent estimator"),
        "nees_crlb_band": (("epoch", "bound"), "1", "95 % band of nees_crlb for a consistent estimator"),
    },
}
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


def _variable(source, group, name, dataset):
    documented_dims, units, long_name = LAYOUT[group].get(name, (None, None, None))
    data = dataset[()]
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


def _group(source, h5, group, rows=None):
    if group not in h5:
        raise CampaignFileError(f"{source}: missing group /{group}")
    variables, coords = {}, {}
    for name, dataset in h5[group].items():
        if not isinstance(dataset, h5py.Dataset) or h5py.h5ds.is_scale(dataset.id):
            continue
        variable, file_coords = _variable(source, group, name, dataset)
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
        if "config" not in h5:
            raise CampaignFileError(f"{source}: missing dataset /config")
        config_text = _text(h5["config"][()])
        try:
            config = yaml.safe_load(config_text)
        except yaml.YAMLError as error:
            raise CampaignFileError(f"{source}: /config does not parse ({error})") from None
        if "trials/completed" not in h5:
            raise CampaignFileError(f"{source}: missing dataset /trials/completed")
        completed = h5["trials/completed"][()].astype(bool)
        rows = np.flatnonzero(completed) if completed_only else None
        epochs = _group(source, h5, "epochs")
        truth = _group(source, h5, "truth")
        trials = _slot_coordinates(source, _group(source, h5, "trials", rows), int(attrs["format_version"]))
        summary = _group(source, h5, "summary") if "summary" in h5 else None
    return Campaign(source, attrs, config, config_text, epochs, truth, trials, summary, _status_codes(source, trials))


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
    variables = {}
    for name, data in values.items():
        dims, units, long_name = LAYOUT["summary"][name]
        variables[name] = xr.Variable(dims, data, {"units": units, "long_name": long_name})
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
