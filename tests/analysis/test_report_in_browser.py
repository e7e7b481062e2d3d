#!/usr/bin/python3
"""`uavgeo report` pages as a browser shows them (SPEC §23).

Makes a campaign report, a comparison report and a study report from small
real campaigns, loads each in headless Chromium (Debian `chromium`) over
the DevTools protocol and checks that every image decodes, that nothing is
logged as an error, that the page asks for nothing but itself and its data:
URIs, and that a screenshot is not one colour. A page made to fail (a
broken image, a console error, a fetch) must be caught by the same checks,
so that they are known to be able to fail.

Usage: test_report_in_browser.py UAVGEO CONFIGS_DIR WORK_DIR
Fails (exit 1) when chromium is missing: the check is the test.
"""

import base64
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402
import numpy as np  # noqa: E402
import websocket  # noqa: E402  (Debian python3-websocket)

CHROMIUM = "/usr/bin/chromium"
TIMEOUT_S = 60


def run(argv):
    result = subprocess.run(argv, capture_output=True, text=True)
    if result.returncode != 0:
        raise SystemExit(f"FAILED: {' '.join(argv)}: status {result.returncode}\n{result.stderr}")
    return result


class Browser:
    """A headless Chromium of its own (fresh profile) and one page's DevTools session."""

    def __init__(self):
        self.profile = tempfile.mkdtemp(prefix="uavgeo-chromium-")
        self.process = subprocess.Popen(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--window-size=1280,1600", f"--user-data-dir={self.profile}", "--remote-debugging-port=0",
             "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = os.path.join(self.profile, "DevToolsActivePort")
        deadline = time.monotonic() + TIMEOUT_S
        while not (os.path.exists(port_file) and open(port_file).read().count("\n") >= 1):
            if time.monotonic() > deadline or self.process.poll() is not None:
                self.close()
                raise SystemExit("FAILED: chromium did not open its DevTools port")
            time.sleep(0.1)
        port = int(open(port_file).read().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=TIMEOUT_S) as response:
            targets = json.load(response)
        page = next(t for t in targets if t["type"] == "page")
        self.socket = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=TIMEOUT_S)
        self.next_id = 0
        self.events = []

    def call(self, method, **params):
        self.next_id += 1
        self.socket.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            message = json.loads(self.socket.recv())
            if message.get("id") == self.next_id:
                if "error" in message:
                    raise SystemExit(f"FAILED: {method}: {message['error']}")
                return message["result"]
            self.events.append(message)

    def wait_for(self, event):
        while not any(e.get("method") == event for e in self.events):
            self.events.append(json.loads(self.socket.recv()))

    def close(self):
        if hasattr(self, "socket"):
            self.socket.close()
        self.process.terminate()
        try:
            self.process.wait(timeout=TIMEOUT_S)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        shutil.rmtree(self.profile, ignore_errors=True)


def problems_of_page(path):
    """What is wrong with the page at `path` as Chromium shows it; empty when nothing."""
    browser = Browser()
    try:
        for domain in ("Page", "Runtime", "Log", "Network"):
            browser.call(f"{domain}.enable")
        browser.call("Page.navigate", url="file://" + os.path.abspath(path))
        browser.wait_for("Page.loadEventFired")
        images = browser.call("Runtime.evaluate", returnByValue=True, expression=(
            "Array.from(document.images).map(i => ({complete: i.complete, width: i.naturalWidth,"
            " src: i.src.slice(0, 30)}))"))["result"]["value"]
        shot = base64.b64decode(browser.call("Page.captureScreenshot", format="png")["data"])
        # Anything logged after the load (a late image error) is in by now.
        browser.call("Runtime.evaluate", expression="0")
        events = list(browser.events)
    finally:
        browser.close()

    problems = []
    if not images:
        problems.append("no image on the page")
    for image in images:
        if not (image["complete"] and image["width"] > 0):
            problems.append(f"image {image['src']}… does not decode")
        if not image["src"].startswith("data:image/png;base64,"):
            problems.append(f"image {image['src']}… is not a data: URI")
    for event in events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            problems.append(f"console error: {params.get('args')}")
        elif method == "Runtime.exceptionThrown":
            problems.append(f"exception: {params.get('exceptionDetails', {}).get('text')}")
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            problems.append(f"logged error: {params['entry'].get('text')} {params['entry'].get('url', '')}")
        elif method == "Network.requestWillBeSent":
            url = params.get("request", {}).get("url", "")
            if not (url.startswith("data:") or url == "file://" + os.path.abspath(path)):
                problems.append(f"the page asks for {url[:80]}")
    pixels = matplotlib.image.imread(io.BytesIO(shot), format="png")
    if pixels.size == 0 or np.all(pixels == pixels[0, 0]):
        problems.append("the screenshot is one colour")
    return problems


def write_small_study(directory, configs):
    """tests/support/test_files.hpp's write_small_study: fig7a cut to 8
    waypoints per phase, two sensor mixes × two β_max, 3 trials a point."""
    with open(os.path.join(configs, "fig7a.yaml")) as f:
        base = f.read().replace("waypoints: 250", "waypoints: 8")
    with open(os.path.join(directory, "base.yaml"), "w") as f:
        f.write(base)
    study = os.path.join(directory, "small.yaml")
    with open(study, "w") as f:
        f.write("""name: small
base: base.yaml
trials: 3
seed: 3
factors:
  - name: mix
    variants:
      - {name: aoa_only, set: {"uavs[0].sensors": [aoa], "uavs[1].sensors": [aoa], "uavs[2].sensors": [aoa]}}
      - {name: hybrid, set: {"uavs[0].sensors": [aoa, scan], "uavs[1].sensors": [aoa, scan], "uavs[2].sensors": [aoa, scan]}}
  - {key: planner.beta_max, name: beta, values: [0, 10]}
""")
    return study


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    uavgeo, configs, work = argv
    if not os.access(CHROMIUM, os.X_OK):
        print(f"FAILED: no {CHROMIUM}: install Debian's chromium (scripts/install-deps)", file=sys.stderr)
        return 1
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)

    short = ["--trials", "3", "--seed", "5", "--threads", "1", "--store", "full",
             "--set", "emitters[0].waypoints=20", "--set", "emitters[1].waypoints=20"]
    first, second = os.path.join(work, "beta10.h5"), os.path.join(work, "beta0.h5")
    run([uavgeo, "campaign", os.path.join(configs, "fig7a.yaml"), "--out", first] + short)
    run([uavgeo, "campaign", os.path.join(configs, "fig7a.yaml"), "--out", second] + short +
        ["--set", "planner.beta_max=0"])
    study_dir = os.path.join(work, "study")
    run([uavgeo, "study", write_small_study(work, configs), "--out", study_dir, "--threads", "1"])

    pages = {
        "campaign": ([first], os.path.join(work, "campaign.html")),
        "comparison": ([first, second], os.path.join(work, "comparison.html")),
        "study": ([study_dir], os.path.join(work, "study", "report.html")),
    }
    failures = 0
    for name, (inputs, page) in pages.items():
        run([uavgeo, "report"] + inputs + ["--out", page])
        problems = problems_of_page(page)
        for problem in problems:
            print(f"FAILED: {name} report {page}: {problem}")
        failures += bool(problems)
        if not problems:
            print(f"ok: {name} report {page}")

    # The checks can fail: a page with each fault must be caught by them.
    broken = os.path.join(work, "broken.html")
    with open(broken, "w") as f:
        f.write('<!DOCTYPE html><html><body><p>broken</p><img src="data:image/png;base64,AAAA">'
                '<script>console.error("deliberate")</script><img src="http://127.0.0.1:9/x.png"></body></html>')
    caught = problems_of_page(broken)
    missed = [text for text in ("does not decode", "console error", "asks for http://127.0.0.1:9", "is not a data: URI")
              if not any(text in problem for problem in caught)]
    if missed:
        print(f"FAILED: the checks miss a broken page's {missed} (they found {caught})")
    else:
        print("ok: the checks catch a broken page's faults")
    failures += bool(missed)
    print(f"{len(pages) + 1 - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
