"""What the C++ reader refuses, checked the same way before uavgeo_io
computes anything from a file.

montecarlo/src/campaign_file_checks.cpp (when a file is opened) and
campaign_file_trials.cpp (when a trial's rows are read) check every value
that indexes a table or sizes one; the same checks here, so that a
notebook never computes statistics of a file
`uavgeo summary` refuses. Messages follow the app's, dataset first.
"""

import h5py
import numpy as np

from uavgeo_io_format import LABELS, PART_ONE_SLOTS, SUMMARY_DATASETS, CampaignFileError, _attribute_value, _read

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


def _check_codes(source, variable, name, what, code_of):
    """Every value -1 (trial not run) or one of the codes the dataset's attributes document."""
    codes = sorted(code_of.values())
    known = np.array([-1] + codes)
    _integers(source, variable, f"/trials/{name}")
    _check_rows(source, variable, f"/trials/{name}", lambda v: np.isin(v, known),
                f"an {what} is -1 (trial not run) or one of the codes its attributes document, "
                f"{', '.join(str(c) for c in codes)}")


def _check_trial_rows(source, trials, format_version, status_codes, termination_codes):
    """The per-trial values read_trial() and read_statuses() check."""
    _check_codes(source, trials.estimator_status, "estimator_status", "estimator status", status_codes)
    if "estimator_termination" in trials:
        _check_codes(source, trials.estimator_termination, "estimator_termination", "estimator termination",
                     termination_codes)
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
