"""SPEC §17: a campaign file opens in xarray (through h5netcdf) group by group,
every dimension named by a dimension scale and every variable with units and
long_name, except a quantity of no one unit (/trials/measurements of mixed
slots), which has none and names each slot's in slot_units: CF units are one
UDUNITS string, never a list such as "rad, s". The mission metrics are there
in both store modes; the root records the command line and the --set
overrides.

Usage: check_netcdf_conventions.py UAVGEO CONFIG WORKDIR. Runs two short
campaigns (--store full and summary) and checks their files. Missing modules
are a failure, not a skip: CI installs them (scripts/install-deps)."""
import pathlib
import shlex
import subprocess
import sys

import h5py
import xarray

GROUPS = ["/", "epochs", "truth", "trials", "summary"]
# SPEC §17's names, and the sizes this campaign gives them.
TRIALS, UAVS, EMITTERS, THREATS, EPOCHS = 3, 3, 2, 2, 10


# The mission metrics (format 8), in both store modes.
METRICS = [("min_threat_clearance", ("trial", "phase", "threat"), "m"),
           ("min_uav_separation", ("trial", "phase"), "m"),
           ("waypoints_to_min_range", ("trial", "phase"), "1"),
           ("final_gaps", ("trial", "phase", "uav"), "degree")]


def of_mixed_units(variable, attribute):
    """Whether `attribute` may be absent: the units of slots that differ."""
    slot_units = [str(u) for u in variable.attrs.get("slot_units", [])]
    return attribute == "units" and len(set(slot_units)) > 1


def run_campaign(uavgeo, config, out, store):
    command = [uavgeo, "campaign", config, "--trials", str(TRIALS), "--seed", "7", "--out", str(out),
               "--store", store, "--threads", "1",
               "--set", "emitters[0].waypoints=5", "--set", "emitters[1].waypoints=5",
               "--set", "planner.beta_max=3.5"]
    subprocess.run(command, check=True, capture_output=True)
    return command


def check_file(path, command, store):
    failures = []
    expected_dims = {"trial": TRIALS, "epoch": EPOCHS, "position_epoch": EPOCHS + 1, "uav": UAVS, "axis": 2,
                     "axis_col": 2, "emitter": EMITTERS, "threat": THREATS, "column": 3, "bound": 2,
                     "repeat": 1, "slot": 4, "phase": EMITTERS}
    seen_dims = {}
    for group in GROUPS:
        with xarray.open_dataset(path, group=group, engine="h5netcdf") as ds:
            # Every value read through h5py's HDF5, each per-trial chunk's
            # Fletcher-32 (written by uavgeo's own filter code) verified.
            ds.load()
            for name, size in ds.sizes.items():
                if str(name).startswith("phony_dim"):
                    failures.append(f"{path}:{group}: phony dimension {name}")
                seen_dims[name] = size
            for name, variable in ds.variables.items():
                for attribute in ("units", "long_name"):
                    if attribute not in variable.attrs and not of_mixed_units(variable, attribute):
                        failures.append(f"{path}:{group}/{name}: no {attribute}")
                if "," in str(variable.attrs.get("units", "")):
                    failures.append(f"{path}:{group}/{name}: units {variable.attrs['units']!r} is a list")
                if "time" in str(name) and variable.dtype.kind == "M":
                    failures.append(f"{path}:{group}/{name}: decoded as dates")
            if group == "/":
                # Shell-quoted: read back by a shell, it is the argv that ran.
                if shlex.split(ds.attrs.get("command_line", "")) != [str(c) for c in command]:
                    failures.append(f"{path}: command_line {ds.attrs.get('command_line')!r} is not {command!r}")
                if ds.attrs.get("overrides") != "emitters[0].waypoints=5\nemitters[1].waypoints=5\nplanner.beta_max=3.5":
                    failures.append(f"{path}: overrides {ds.attrs.get('overrides')!r}")
            if group == "trials":
                estimate = ds["estimate"]
                if estimate.dims != ("trial", "epoch", "axis"):
                    failures.append(f"{path}: /trials/estimate has dims {estimate.dims}")
                if ds["crlb"].dims != ("trial", "epoch", "axis", "axis_col"):
                    failures.append(f"{path}: /trials/crlb has dims {ds['crlb'].dims}")
                for metric, dims, units in METRICS:
                    if metric not in ds or ds[metric].dims != dims or ds[metric].attrs.get("units") != units:
                        failures.append(f"{path}: /trials/{metric} is not {dims} in {units}")
                if store == "full":
                    if ds["uav_positions"].dims != ("trial", "position_epoch", "uav", "axis"):
                        failures.append(f"{path}: /trials/uav_positions has dims {ds['uav_positions'].dims}")
                    if ds["measurements"].dims != ("trial", "epoch", "repeat", "uav", "slot"):
                        failures.append(f"{path}: /trials/measurements has dims {ds['measurements'].dims}")
                    measurements = ds["measurements"]
                    if "units" in measurements.attrs or list(measurements.attrs.get("slot_units", [])) != [
                            "rad", "rad", "s", "Hz"]:
                        failures.append(f"{path}: /trials/measurements units {measurements.attrs.get('units')!r}, "
                                        f"slot_units {measurements.attrs.get('slot_units')!r}")
            if group == "epochs" and ds["time"].attrs["units"] != "s":
                failures.append(f"{path}: /epochs/time units {ds['time'].attrs['units']!r}")
            if group == "summary" and ds["nees_band"].dims != ("epoch", "bound"):
                failures.append(f"{path}: /summary/nees_band has dims {ds['nees_band'].dims}")
    for name, size in expected_dims.items():
        if store == "summary" and name in ("position_epoch", "uav", "repeat", "slot"):
            continue
        if seen_dims.get(name) != size:
            failures.append(f"{path}: dimension {name} has size {seen_dims.get(name)}, not {size}")
    # Every dataset of the file, h5py's view: none without units (xarray
    # skips nothing, but say so independently).
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            is_dimension = b"not a netCDF variable" in obj.attrs.get("NAME", b"")
            if (isinstance(obj, h5py.Dataset) and not is_dimension and "units" not in obj.attrs
                    and not of_mixed_units(obj, "units")):
                failures.append(f"{path}:/{name}: no units (h5py)")
            if is_dimension and "long_name" not in obj.attrs:
                failures.append(f"{path}:/{name}: a dimension without long_name")
        f.visititems(visit)
    return failures


def main():
    uavgeo, config, workdir = sys.argv[1], sys.argv[2], pathlib.Path(sys.argv[3])
    workdir.mkdir(parents=True, exist_ok=True)
    failures = []
    for store in ("full", "summary"):
        out = workdir / f"netcdf-{store}.h5"
        out.unlink(missing_ok=True)
        command = run_campaign(uavgeo, config, out, store)
        failures += check_file(out, command, store)
    for failure in failures:
        print(failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
