"""The statistics of a campaign, recomputed from its trials as uavgeo does:
the per-epoch /summary (campaign_statistics.cpp) and the per-phase rows of
`uavgeo summary --csv` (campaign_confidence.cpp). uavgeo_io re-exports them.
"""

import numpy as np
import pandas as pd
import scipy.special
import xarray as xr

from uavgeo_io_format import LAYOUT, SUMMARY_DATASETS, _dimension_coordinates

NORMAL_QUANTILE_975 = scipy.special.ndtri(0.975)  # the 1.96 of a 95 % interval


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
