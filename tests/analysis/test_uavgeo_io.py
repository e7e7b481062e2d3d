#!/usr/bin/python3
"""The Python reader (analysis/python/uavgeo_io.py) against campaign files the
app wrote and against what the app computed from them.

Run by test_python_reader (tests/analysis/test_python_reader.cpp), which
writes into DIRECTORY:
  full.h5, full.csv        fig7a, --store full, 6 trials of two 10-waypoint phases, and its `summary --csv`
  summary.h5, summary.csv  mix-aoa-tdoa, --store summary, the same trials
  masked.h5, masked.csv    full.h5 with trials 1 and 4 marked not completed (as an interrupted file
                           leaves them), and its `summary --csv`, which counts the other four
  holes.h5, holes.csv      full.h5 with estimates, CRLBs and covariances made NaN or not positive
                           definite here and there, statuses to match, its `summary --csv`, and in
                           holes.json the per-epoch statistics the app computes from it
  format1.h5, format1.csv  tests/data/campaign-format1.h5 (campaign format 1)
  mixed.h5                 mix-all-four, --store full, the same trials: slots of the units rad, rad, s, Hz
  format7.h5               tests/data/campaign-format7.h5 (format 7, mix-all-four, units "rad, rad, s, Hz")
and gives the uavgeo executable, whose `summary` must refuse the damaged
copies of full.h5 that the reader refuses.

    /usr/bin/python3 tests/analysis/test_uavgeo_io.py DIRECTORY UAVGEO [unittest arguments]
"""

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np
import pandas as pd
import xarray as xr

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "analysis", "python"))
import uavgeo_io  # noqa: E402

DIRECTORY = None
UAVGEO = None
RTOL = 1e-12
DIMENSIONS = {"trial", "epoch", "position_epoch", "uav", "repeat", "slot", "emitter", "threat", "axis", "axis_col",
              "bound", "column", "phase"}
# The rows of the mission metrics in `summary --csv` (safety_confidence.hpp).
MISSION_METRICS = ("min_threat_clearance_m_threat", "smallest_min_threat_clearance_m_threat",
                   "nearest_threat_clearance_m", "min_uav_separation_m", "smallest_min_uav_separation_m",
                   "waypoints_to_min_range", "fraction_reaching_min_range", "final_gap_deg_")


def path(name):
    return os.path.join(DIRECTORY, name)


def assert_close(test, actual, expected, what, atol=0.0):
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    test.assertEqual(actual.shape, expected.shape, what)
    test.assertTrue(np.array_equal(np.isnan(actual), np.isnan(expected)), f"{what}: NaN at other places\n"
                    f"reader {actual}\napp    {expected}")
    finite = ~np.isnan(actual)
    np.testing.assert_allclose(actual[finite], expected[finite], rtol=RTOL, atol=atol, err_msg=what)


class Statistics(unittest.TestCase):
    def test_epoch_statistics_equal_the_file_summary(self):
        for name in ("full.h5", "summary.h5", "format1.h5"):
            campaign = uavgeo_io.open_campaign(path(name))
            computed = uavgeo_io.epoch_statistics(campaign)
            with h5py.File(path(name), "r") as h5:
                stored = {key: h5["summary"][key][()] for key in h5["summary"]}
            # Format 1 has no trials_with_crlb and no NEES; what it has must agree.
            self.assertEqual(len(stored), 6 if name == "format1.h5" else 13, name)
            for key, values in stored.items():
                assert_close(self, computed[key].values, values, f"{name}: /summary/{key}")
            if name == "format1.h5":
                self.assertTrue(np.isnan(computed.nees).all())
                self.assertTrue((computed.trials_with_nees == 0).all())
                self.assertTrue(np.isfinite(computed.nees_crlb).any())

    def test_phase_statistics_equal_summary_csv(self):
        for name in ("full", "summary", "masked", "holes", "format1"):
            campaign = uavgeo_io.open_campaign(path(name + ".h5"))
            computed = uavgeo_io.phase_statistics(campaign).set_index(["phase", "metric"])
            csv = pd.read_csv(path(name + ".csv")).set_index(["phase", "metric"])
            self.assertTrue((csv.campaign == name + ".h5").all())
            # The app lists every status it knows; an old file documents fewer, whose counts are 0.
            missing = set(csv.index) - set(computed.index)
            # Nor does it compute an older full file's mission metrics from its positions, as the app does.
            missing = {(p, metric) for p, metric in missing
                       if campaign.format_version >= 8 or not metric.startswith(MISSION_METRICS)}
            self.assertTrue(all(metric.startswith("solves_") and csv.loc[(p, metric), "value"] == 0
                                for p, metric in missing), f"{name}: the reader lacks {missing}")
            self.assertEqual(set(computed.index) - set(csv.index), set(), name)
            self.assertEqual(len(missing), 0 if name != "format1" else 2, name)
            columns = ["value", "standard_error", "ci95_low", "ci95_high"]
            for key in computed.index:
                # The reader gives the time to accuracy without the app's bootstrap interval.
                used = columns[:1] if key[1].startswith("waypoints_to") else columns
                # The app's running (Welford) variance and numpy's two-pass one agree to the rounding of
                # the values, not of a standard error far smaller than them (a final gap of 333 deg,
                # spread 0.001 deg).
                value = csv.loc[key, "value"]
                atol = RTOL * abs(value) if key[1].startswith(MISSION_METRICS) and np.isfinite(value) else 0.0
                assert_close(self, computed.loc[key, used].values, csv.loc[key, used].values, f"{name}: {key}", atol)

    def test_epoch_statistics_count_the_trials_the_app_counts(self):
        computed = uavgeo_io.epoch_statistics(uavgeo_io.open_campaign(path("holes.h5")))
        with open(path("holes.json")) as source:
            expected = json.load(source)
        for key, values in expected.items():
            assert_close(self, computed[key].values, [np.nan if v is None else v for v in values], f"holes: {key}")
        # The holes are where they were punched: epoch 0 lost two estimates, epoch 9 one, and more.
        self.assertEqual(computed.trials_with_estimate.values[[0, 1, 9, 19]].tolist(), [4, 5, 5, 6])
        self.assertEqual(computed.trials_with_crlb.values[[9, 12]].tolist(), [4, 6])
        self.assertEqual(computed.trials_with_nees.values[[9, 19]].tolist(), [4, 5])
        self.assertEqual(computed.trials_with_nees_crlb.values[[9, 12]].tolist(), [4, 5])

    def test_nees_against_a_direct_inverse(self):
        # Independent of the Cholesky form the reader shares with the app.
        rng = np.random.default_rng(7)
        a = rng.normal(size=(50, 2, 2))
        covariance = a @ a.transpose(0, 2, 1) + 0.1 * np.eye(2)
        error = rng.normal(size=(50, 2))
        expected = np.einsum("ni,nij,nj->n", error, np.linalg.inv(covariance), error)
        np.testing.assert_allclose(uavgeo_io.nees(error, covariance), expected, rtol=1e-12)
        not_definite = np.array([[[1.0, 0.0], [0.0, -1.0]], [[1.0, 0.0], [0.0, 0.0]], [[0.0, 0.0], [0.0, 1.0]],
                                 [[np.nan, 0.0], [0.0, 1.0]], [[1.0, np.inf], [0.0, 1.0]]])
        self.assertTrue(np.isnan(uavgeo_io.nees(np.ones((5, 2)), not_definite)).all())
        band = uavgeo_io.nees_band([0, 1, 100])
        self.assertTrue(np.isnan(band[0]).all())
        # χ²₂ with n = 1 has the closed-form quantile -2 ln(1 - q).
        np.testing.assert_allclose(band[1], [-2 * np.log(0.975), -2 * np.log(0.025)], rtol=1e-12)
        self.assertTrue(band[2, 0] < 2.0 < band[2, 1])


class Layout(unittest.TestCase):
    def test_every_dimension_named_with_units(self):
        for name in ("full.h5", "summary.h5", "format1.h5"):
            campaign = uavgeo_io.open_campaign(path(name), completed_only=False)
            config = campaign.config
            with h5py.File(path(name), "r") as h5:
                kinds = list(dict.fromkeys(s for u in config["uavs"] for s in u["sensors"]))
                sizes = {"trial": int(h5.attrs["trials"]), "epoch": len(h5["epochs/phase"]),
                         "position_epoch": len(h5["epochs/phase"]) + 1, "uav": len(config["uavs"]),
                         "repeat": config["measurements_per_waypoint"],
                         "slot": len(kinds) if campaign.format_version >= 3 else 2,
                         "emitter": len(config["emitters"]), "threat": len(config.get("threats", [])),
                         "axis": 2, "axis_col": 2, "bound": 2, "column": 3, "phase": len(config["emitters"])}
                datasets = {g: set(h5[g]) for g in uavgeo_io.GROUPS if g in h5}
            for group in uavgeo_io.GROUPS:
                dataset = getattr(campaign, group)
                self.assertEqual(set(dataset.data_vars), datasets[group], f"{name}: /{group}")
                for dim, size in dataset.sizes.items():
                    self.assertIn(dim, DIMENSIONS, f"{name}: /{group}")
                    self.assertEqual(size, sizes[dim], f"{name}: /{group} dimension {dim}")
                for variable in dataset.data_vars.values():
                    what = f"{name}: /{group}/{variable.name}"
                    self.assertTrue(variable.attrs.get("units"), what)
                    self.assertTrue(variable.attrs.get("long_name"), what)
            trials = campaign.trials
            self.assertEqual(trials.estimate.dims, ("trial", "epoch", "axis"))
            self.assertEqual(trials.crlb.dims, ("trial", "epoch", "axis", "axis_col"))
            self.assertEqual(list(trials.axis.values), ["x", "y"])
            self.assertEqual(campaign.truth.threats.dims, ("threat", "column"))
            self.assertEqual(campaign.epochs.time.attrs["units"], "s")
            if "summary.h5" != name:
                self.assertEqual(trials.uav_positions.dims, ("trial", "position_epoch", "uav", "axis"))
                self.assertEqual(trials.measurements.dims, ("trial", "epoch", "repeat", "uav", "slot"))
                self.assertEqual(list(trials.slot.values), ["aoa", "scan"])
                self.assertEqual(trials.measurements.attrs["units"], "rad")
            else:
                self.assertNotIn("measurements", trials)
                self.assertEqual(campaign.summary.nees_band.dims, ("epoch", "bound"))
            self.assertEqual(campaign.attrs["seed"], 1 if name == "format1.h5" else 3)

    def test_measurements_of_mixed_slots_have_cf_units(self):
        # CF's units attribute is one UDUNITS unit: slots of several have none, and each slot's is in
        # slot_units, whether the file says so (format 8) or wrote "rad, rad, s, Hz" (format 7).
        for name in ("mixed.h5", "format7.h5"):
            campaign = uavgeo_io.open_campaign(path(name))
            measurements = campaign.trials.measurements
            self.assertNotIn("units", measurements.attrs, name)
            self.assertEqual(list(campaign.trials.slot_units.values), ["rad", "rad", "s", "Hz"], name)
            self.assertEqual(list(campaign.trials.slot.values), ["aoa", "scan", "tdoa", "fdoa"], name)
            for variable in campaign.trials.data_vars.values():
                if variable.name != "measurements":
                    self.assertTrue(variable.attrs.get("units"), f"{name}: {variable.name}")
        with xr.open_dataset(path("mixed.h5"), group="trials", engine="h5netcdf") as trials:
            self.assertNotIn("units", trials.measurements.attrs)
            self.assertEqual(trials.min_threat_clearance.dims, ("trial", "phase", "threat"))
            self.assertEqual(trials.final_gaps.dims, ("trial", "phase", "uav"))
            self.assertEqual(trials.final_gaps.attrs["units"], "degree")
            np.testing.assert_allclose(trials.final_gaps.sum("uav").values, 360.0, rtol=1e-12)
        # A format-7 file has no mission metrics; the reader does not invent them.
        self.assertNotIn("min_uav_separation", uavgeo_io.open_campaign(path("format7.h5")).trials)

    def test_dimensions_and_units_the_file_has_take_precedence(self):
        with tempfile.TemporaryDirectory() as scratch:
            copy = os.path.join(scratch, "scales.h5")
            shutil.copy(path("full.h5"), copy)
            with h5py.File(copy, "r+") as h5:
                estimate = h5["trials/estimate"]
                # A file of format 7 or newer has its own scales already.
                for axis in (0, 2):
                    for scale in list(estimate.dims[axis].values()):
                        estimate.dims[axis].detach_scale(scale)
                h5["trials/xy"] = np.array([b"east", b"north"])
                h5["trials/xy"].make_scale("xy")
                estimate.dims[2].attach_scale(h5["trials/xy"])
                # A netCDF-4 dimension without values of its own names the dimension only.
                h5["trials/run"] = np.zeros(6)
                h5["trials/run"].make_scale("This is a netCDF dimension but not a netCDF variable.         6")
                estimate.dims[0].attach_scale(h5["trials/run"])
                estimate.attrs["units"] = "metre"
            campaign = uavgeo_io.open_campaign(copy, completed_only=False)
            self.assertEqual(campaign.trials.estimate.dims, ("run", "epoch", "xy"))
            self.assertEqual(list(campaign.trials.xy.values), ["east", "north"])
            self.assertEqual(list(campaign.trials.run.values), list(range(6)))
            self.assertEqual(campaign.trials.estimate.attrs["units"], "metre")
            self.assertNotIn("xy", campaign.trials.data_vars)

    def test_refuses_what_is_no_campaign_naming_the_file(self):
        with tempfile.TemporaryDirectory() as scratch:
            text = os.path.join(scratch, "notes.h5")
            with open(text, "w") as out:
                out.write("not HDF5\n")
            other = os.path.join(scratch, "other.h5")
            with h5py.File(other, "w") as h5:
                h5.attrs["format"] = "something-else"
            broken = os.path.join(scratch, "broken.h5")
            shutil.copy(path("full.h5"), broken)
            with h5py.File(broken, "r+") as h5:
                del h5["trials/completed"]
            for file, reason in ((text, "not a readable HDF5 file"), (other, "not a uavgeo campaign file"),
                                 (broken, "missing dataset /trials/completed")):
                with self.assertRaises(uavgeo_io.CampaignFileError) as raised:
                    uavgeo_io.open_campaign(file)
                self.assertIn(file, str(raised.exception))
                self.assertIn(reason, str(raised.exception))


class Masking(unittest.TestCase):
    def test_incomplete_trials_masked_or_selectable(self):
        masked = uavgeo_io.open_campaign(path("masked.h5"))
        self.assertEqual(list(masked.trials.trial.values), [0, 2, 3, 5])
        everything = uavgeo_io.open_campaign(path("masked.h5"), completed_only=False)
        self.assertEqual(list(everything.trials.completed.values), [1, 0, 1, 1, 0, 1])
        # The rows of the trials marked incomplete still hold data: masking, not fill values, leaves them out.
        self.assertTrue(np.isfinite(everything.trials.estimate.sel(trial=1).values).any())
        full = uavgeo_io.open_campaign(path("full.h5"))
        for statistics in (uavgeo_io.epoch_statistics(masked), uavgeo_io.epoch_statistics(everything)):
            self.assertLessEqual(int(statistics.trials_with_estimate.max()), 4)
            # Equal to the statistics of the full file's four trials that are still complete.
            kept = uavgeo_io.Campaign(**{**full.__dict__, "trials": full.trials.sel(trial=[0, 2, 3, 5])})
            for key, values in uavgeo_io.epoch_statistics(kept).data_vars.items():
                assert_close(self, statistics[key].values, values.values, f"masked.h5: {key}")
        self.assertFalse(np.allclose(uavgeo_io.epoch_statistics(masked).mse[-1], full.summary.mse[-1]))


def set_element(name, index, value):
    def edit(h5):
        h5[name][index] = value
    return edit


def replace_dataset(name, data):
    def edit(h5):
        del h5[name]
        h5[name] = data
    return edit


def flip_byte_in_chunk(name, row):
    """As a bad sector would: one byte in the middle of row `row`'s chunk, which its Fletcher-32 checksum covers."""
    def edit(h5):
        info = h5[name].id.get_chunk_info_by_coord((row,) + (0,) * (h5[name].ndim - 1))
        return info.byte_offset + info.size // 2
    return edit


# full.h5 (K = 20 epochs of phases 0 and 1, 6 trials) damaged as tests/hardening/test_corrupt_files.cpp damages
# its files: name, edit, what both refusals name.
CORRUPTIONS = [
    ("phase_beyond_the_emitters", set_element("epochs/phase", 15, 7), "/epochs/phase[15] = 7"),
    ("phase_negative", set_element("epochs/phase", 2, -1), "/epochs/phase[2] = -1"),
    ("phase_out_of_order", set_element("epochs/phase", 2, 1), "/epochs/phase[3] = 0 after /epochs/phase[2] = 1"),
    ("phase_missing_an_emitter", replace_dataset("epochs/phase", np.zeros(20, np.int32)),
     "/epochs/phase ends in phase 0"),
    ("phase_of_another_rank", replace_dataset("epochs/phase", np.zeros((20, 1), np.int32)),
     "/epochs/phase has shape [20, 1]"),
    ("waypoint_in_phase_not_counting", set_element("epochs/waypoint_in_phase", 12, 7),
     "/epochs/waypoint_in_phase[12] = 7"),
    ("time_going_back", set_element("epochs/time", 4, 1.0), "/epochs/time[4] = 1 is not after /epochs/time[3]"),
    ("beta_negative", set_element("epochs/beta", 1, -0.5), "/epochs/beta[1] = -0.5"),
    ("emitter_moved", set_element("truth/emitters", (0, 1), 5.0), "/truth/emitters[0] = (0, 5)"),
    ("threat_kappa_negative", set_element("truth/threats", (1, 2), -1.0), "/truth/threats[1]"),
    ("estimate_of_another_shape", replace_dataset("trials/estimate", np.zeros((6, 20, 3))),
     "/trials/estimate has shape [6, 20, 3]"),
    ("completed_two", set_element("trials/completed", 1, 2), "/trials/completed[1] = 2"),
    ("status_no_code", set_element("trials/estimator_status", (2, 3), 9), "/trials/estimator_status[2, 3] = 9"),
    ("summary_count_above_the_trials", set_element("summary/trials_with_estimate", 2, 9),
     "/summary/trials_with_estimate[2] = 9"),
    ("summary_short", replace_dataset("summary/mse", np.ones(19)), "/summary/mse has shape [19]"),
    ("estimate_chunk_checksum", flip_byte_in_chunk("trials/estimate", 2), "/trials/estimate"),
    ("crlb_chunk_checksum", flip_byte_in_chunk("trials/crlb", 4), "/trials/crlb"),
]


def digest(file):
    with open(file, "rb") as source:
        return hashlib.sha256(source.read()).hexdigest()


class Corruption(unittest.TestCase):
    """What `uavgeo summary` refuses the reader refuses, naming the file and the dataset: never statistics."""

    def test_refuses_the_files_summary_refuses(self):
        with tempfile.TemporaryDirectory() as scratch:
            for name, edit, message in CORRUPTIONS:
                with self.subTest(name):
                    damaged = os.path.join(scratch, name + ".h5")
                    shutil.copy(path("full.h5"), damaged)
                    with h5py.File(damaged, "r+") as h5:
                        flip_at = edit(h5)
                    if flip_at is not None:
                        with open(damaged, "r+b") as raw:
                            raw.seek(flip_at)
                            byte = raw.read(1)[0]
                            raw.seek(flip_at)
                            raw.write(bytes([byte ^ 0x10]))
                    before = digest(damaged)
                    for completed_only in (True, False):
                        with self.assertRaises(uavgeo_io.CampaignFileError) as raised:
                            uavgeo_io.open_campaign(damaged, completed_only=completed_only)
                        self.assertIn(damaged, str(raised.exception))
                        self.assertIn(message, str(raised.exception))
                    summary = subprocess.run([UAVGEO, "summary", damaged], capture_output=True, text=True)
                    self.assertEqual(summary.returncode, 2, summary.stdout + summary.stderr)
                    self.assertIn(damaged, summary.stderr)
                    self.assertIn(message, summary.stderr)
                    self.assertEqual(summary.stdout, "")
                    self.assertEqual(digest(damaged), before, "reading changed the file")

    def test_the_undamaged_copy_is_read_by_both(self):
        self.assertEqual(subprocess.run([UAVGEO, "summary", path("full.h5")], capture_output=True).returncode, 0)
        self.assertEqual(len(uavgeo_io.open_campaign(path("full.h5")).trials.trial), 6)


if __name__ == "__main__":
    DIRECTORY = sys.argv.pop(1)
    UAVGEO = sys.argv.pop(1)
    unittest.main()
