"""Headless Chromium (Debian's chromium + chromium-driver) driven by selenium,
for the replay page's browser tests (tests/viewer/test_viewer_browser.py)
and the README's screenshot.

    browser.py PAGE.html SHOT.png [--time T] [--size 1280x800] [--no-ready]
               [--repeat N] [--warm-up page|webgl]

opens PAGE at time T (its #t= hash) N times, waits until the page says it
is ready and prints when that was (ms after the navigation started), saves a
screenshot and prints the browser console's messages; exit status 1 when
the console has an error.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
# How long a page may take to say it is ready (s): a bound for a hung page,
# not a measurement (docs/viewer.md has those).
READY_TIMEOUT_S = 60


def available() -> str | None:
    """None when Chromium, its driver and selenium are there, else what is missing."""
    for exe in (CHROMIUM, CHROMEDRIVER):
        if not shutil.which(exe):
            return f"{exe} is not installed (scripts/setup.sh installs chromium and chromium-driver)"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed in .venv (requirements.txt)"
    return None


class Browser:
    """One headless Chromium: open(), screenshot(), console()."""

    def __init__(self, width=1280, height=800):
        import os
        import tempfile

        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service

        # The profile and Chromium's temporary files (its singleton socket
        # folder) in one folder of ours, removed by close().
        self.tmp = tempfile.mkdtemp(prefix="hmpc_chromium_")
        opts = webdriver.ChromeOptions()
        opts.binary_location = CHROMIUM
        opts.add_argument(f"--user-data-dir={self.tmp}/profile")
        for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                  f"--window-size={width},{height}", "--hide-scrollbars",
                  "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                  "--force-device-scale-factor=1", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update"):
            opts.add_argument(a)
        opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
        service = Service(CHROMEDRIVER, env={**os.environ, "TMPDIR": self.tmp})
        self.driver = webdriver.Chrome(service=service, options=opts)
        # The page's viewport itself is width x height (the window is larger).
        self.driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
            "width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})

    def close(self):
        try:
            self.driver.quit()
        finally:
            shutil.rmtree(self.tmp, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def open(self, page: Path, t: float | None = None, ready=True):
        """Loads `page` (at time t of a replay); waits for a replay's ready
        flag, or with ready=False only for the load to finish."""
        url = Path(page).resolve().as_uri() + (f"#t={t}" if t is not None else "")
        self.driver.get(url)  # returns once the document has loaded
        if ready:
            self.wait_ready()

    def wait_ready(self):
        end = time.monotonic() + READY_TIMEOUT_S
        while time.monotonic() < end:
            if self.driver.execute_script("return document.body && document.body.dataset.ready"):
                return
            err = self.driver.execute_script(
                "var e = document.getElementById('hmpc-error'); return e && !e.hidden && e.textContent")
            if err:
                raise RuntimeError(err)
            time.sleep(0.05)
        raise TimeoutError(f"the page did not get ready in {READY_TIMEOUT_S} s")

    def settle(self, frames=3):
        """Let the page draw `frames` animation frames."""
        self.driver.execute_async_script(
            "var n = arguments[0], done = arguments[1];"
            "(function f() { if (n-- <= 0) done(); else requestAnimationFrame(f); })();", frames)

    def screenshot(self, path: Path):
        self.settle()
        self.driver.save_screenshot(str(path))

    def console(self) -> list:
        """The console's entries since the last call: dicts with level, message."""
        return self.driver.get_log("browser")

    def js(self, script, *args):
        return self.driver.execute_script(script, *args)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("page", type=Path)
    ap.add_argument("shot", type=Path)
    ap.add_argument("--time", type=float)
    ap.add_argument("--size", default="1280x800")
    ap.add_argument("--no-ready", action="store_true",
                    help="a page that is not a replay: do not wait for its ready flag")
    ap.add_argument("--repeat", type=int, default=1,
                    help="open the replay this many times and print each open time")
    ap.add_argument("--warm-up", choices=("page", "webgl"),
                    help="first open a small local page (page: as in a browser that is already "
                         "running; webgl: one that also made a WebGL context, as a browser that "
                         "has drawn 3-D before has its GPU side started)")
    args = ap.parse_args(argv)
    missing = available()
    if missing:
        print(missing, file=sys.stderr)
        return 1
    w, h = (int(x) for x in args.size.split("x"))
    with Browser(w, h) as b:
        if args.warm_up:
            import tempfile

            with tempfile.TemporaryDirectory() as d:
                blank = Path(d) / "blank.html"
                gl = ("<canvas id=c></canvas><script>document.getElementById('c')"
                      ".getContext('webgl2').clear(16384)</script>" if args.warm_up == "webgl" else "")
                blank.write_text(f"<!DOCTYPE html><title>blank</title><p>blank</p>{gl}\n")
                b.open(blank, ready=False)
        for i in range(args.repeat):
            if i:
                b.driver.get("about:blank")
            b.open(args.page, args.time, ready=not args.no_ready)
            if not args.no_ready:
                # From the start of the navigation to the first drawn frame.
                ms = b.js("return window.hmpcView.readyMs")
                print(f"open {i + 1}: ready {ms:.0f} ms after the navigation started")
        b.screenshot(args.shot)
        log = b.console()
    for e in log:
        print(f"console {e['level']}: {e['message']}")
    return 1 if any(e["level"] == "SEVERE" for e in log) else 0


if __name__ == "__main__":
    sys.exit(main())
