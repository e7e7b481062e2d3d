"""The README's "In a notebook" snippet runs as written (issue 24).

Usage: test_readme_notebook.py UAVGEO README WORKDIR. Takes the first
```python block after the heading "### In a notebook" from README itself, so
that an edit of the README that does not run fails here; runs it, with the
names it uses (analysis/python, fig7a.h5) relative to WORKDIR as they are to
the repository in a reader's shell: fig7a.h5 a short fig7a campaign made
here, analysis/python a link to the repository's. One epoch of the campaign
is made to lack its estimate (as insufficient data leaves it), so that the
snippet's error must be NaN there, not 0, for its mean to be /summary's.
"""
import pathlib
import re
import shutil
import subprocess
import sys

import h5py
import numpy as np

HEADING = "### In a notebook"
TRIALS, WAYPOINTS = 3, 4


def snippet(readme):
    text = readme.read_text()
    start = text.index(HEADING)
    match = re.compile(r"^```python\n(.*?)^```", re.MULTILINE | re.DOTALL).search(text, start)
    if match is None:
        sys.exit(f"{readme}: no ```python block after {HEADING!r}")
    return match.group(1)


def main():
    uavgeo, readme, workdir = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    shutil.rmtree(workdir, ignore_errors=True)
    (workdir / "analysis").mkdir(parents=True)
    (workdir / "analysis" / "python").symlink_to(readme.parent.resolve() / "analysis" / "python")
    config = readme.parent / "configs" / "fig7a.yaml"
    subprocess.run([uavgeo, "campaign", str(config), "--trials", str(TRIALS), "--seed", "1", "--threads", "1",
                    "--out", str(workdir / "fig7a.h5"), "--set", f"emitters[0].waypoints={WAYPOINTS}",
                    "--set", f"emitters[1].waypoints={WAYPOINTS}"], check=True, capture_output=True)
    with h5py.File(workdir / "fig7a.h5", "r+") as h5:
        h5["trials/estimate"][1, 0] = [np.nan, np.nan]
        h5["trials/estimator_status"][1, 0] = 1  # insufficient_data
    code = snippet(readme)
    # The names the README's comments promise, checked after the snippet ran.
    code += "\n".join([
        "",
        "import numpy as np",
        f"assert c.trials.estimate.sel(axis='x').isel(epoch=-1).shape == ({TRIALS},)",
        f"assert error.dims == ('trial', 'epoch') and error.shape == ({TRIALS}, {2 * WAYPOINTS})",
        "assert np.isnan(error.values[1, 0]) and np.isfinite(error.values[[0, 2], 0]).all()",
        "assert np.allclose(error.mean('trial').values, s.mse.values, rtol=1e-12, atol=0)",
        "assert set(p.columns) >= {'phase', 'metric', 'value', 'standard_error', 'ci95_low', 'ci95_high'}",
        "print('snippet ran')",
        "",
    ])
    run = subprocess.run([sys.executable, "-c", code], cwd=workdir, capture_output=True, text=True)
    if run.returncode != 0 or "snippet ran" not in run.stdout:
        sys.exit(f"{readme}: the snippet under {HEADING!r} does not run:\n{code}\n{run.stdout}{run.stderr}")
    print(f"{readme}: the snippet under {HEADING!r} runs")


if __name__ == "__main__":
    main()
