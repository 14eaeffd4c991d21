"""The replay pages in a real browser: Debian's Chromium, headless, driven by
selenium through chromium-driver (CTest: viewer_browser).

D's spiral (shortened): a screenshot shows the arm (pixels of its teal), a
second one after moving the time slider differs in the arm's region, the
console has no error, and nothing was fetched from a network. The Panda's
page draws its meshes; a compare page plays its controllers in one time
base; report.html opens its replays.
"""

from __future__ import annotations

import sys
import unittest
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import browser  # noqa: E402
import fixtures  # noqa: E402
from fixtures import cli, read_meta  # noqa: E402

MISSING = browser.available()
# The arm's capsules are ARM_COLOUR (hmpc/viewer.py, teal #00a0a0): lit, a
# pixel keeps that hue. A pixel is "arm" when its hue is within this many
# degrees of 180 and it is saturated and bright enough to be no background,
# grid or line antialiasing.
ARM_HUE_DEG, ARM_HUE_TOL_DEG = 180.0, 12.0
ARM_MIN_SATURATION, ARM_MIN_VALUE = 0.45, 0.2
# A screenshot shows the arm when at least this many of its pixels are arm
# (the D arm covers tens of thousands at 1280 x 800).
MIN_ARM_PIXELS = 3000
# Two screenshots "differ in the arm's region" when this fraction of the
# pixels in the box around both arms changed by more than PIXEL_DIFF (0-255),
# and the arm itself moved: the pixels that are arm in one screenshot and not
# in the other are at least MIN_ARM_MOVED of the larger arm (the joint rings,
# which change colour with time, and the paths are not arm pixels).
MIN_CHANGED_FRACTION, PIXEL_DIFF = 0.05, 40
MIN_ARM_MOVED = 0.2


def load_png(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB")).astype(float)


def arm_mask(img: np.ndarray) -> np.ndarray:
    rgb = img / 255.0
    mx, mn = rgb.max(axis=2), rgb.min(axis=2)
    sat = np.where(mx > 0, (mx - mn) / np.maximum(mx, 1e-9), 0)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    d = np.maximum(mx - mn, 1e-9)
    hue = np.where(mx == r, (g - b) / d % 6, np.where(mx == g, (b - r) / d + 2, (r - g) / d + 4))
    hue = hue * 60.0
    return ((np.abs(hue - ARM_HUE_DEG) < ARM_HUE_TOL_DEG) & (sat > ARM_MIN_SATURATION) &
            (mx > ARM_MIN_VALUE))


def setUpModule():
    global TMP, D, PANDA, CMP, B
    if MISSING:  # a missing install step fails here, not a silent skip
        raise RuntimeError(MISSING)
    TMP = fixtures.TempDir("browser")
    t = TMP.path
    task = fixtures.short_spiral(t)
    D = fixtures.run(t, "D", "robots/D.yaml", task)
    cli("view", D)
    PANDA = fixtures.run(t, "panda", "robots/panda.yaml", task)
    cli("view", PANDA)
    CMP = t / "cmp"
    cli("compare", "--robots", "robots/D.yaml", "--controllers", "hmpc", "mpc", "--task", task,
        "--out", CMP, env={"MPLBACKEND": "Agg"})
    B = browser.Browser(1280, 800)


def tearDownModule():
    if "B" in globals():
        B.close()
    if "TMP" in globals():
        TMP.cleanup()


def severe(log):
    return [e["message"] for e in log if e["level"] == "SEVERE"]


class Replay(unittest.TestCase):
    def setUp(self):
        B.console()  # drop what earlier tests left

    def test_d_spiral_shows_the_arm_and_moves_with_the_slider(self):
        B.open(D / "view.html", t=1.0)
        shot1, shot2 = TMP.path / "d_t1.png", TMP.path / "d_t7.png"
        B.screenshot(shot1)
        # The slider itself: its value set and its input event sent, as a
        # drag does.
        B.js("const s = document.getElementById('time'); s.value = '7';"
             "s.dispatchEvent(new Event('input', {bubbles: true}));")
        self.assertAlmostEqual(B.js("return window.hmpcView.time"), 7.0, places=6)
        B.screenshot(shot2)
        a, b = load_png(shot1), load_png(shot2)
        m1, m2 = arm_mask(a), arm_mask(b)
        self.assertGreater(int(m1.sum()), MIN_ARM_PIXELS, "no arm in the first screenshot")
        self.assertGreater(int(m2.sum()), MIN_ARM_PIXELS, "no arm in the second screenshot")
        ys, xs = np.nonzero(m1 | m2)
        box = (slice(ys.min(), ys.max() + 1), slice(xs.min(), xs.max() + 1))
        changed = np.abs(a[box] - b[box]).max(axis=2) > PIXEL_DIFF
        self.assertGreater(changed.mean(), MIN_CHANGED_FRACTION)
        moved = int((m1 ^ m2).sum()) / max(int(m1.sum()), int(m2.sum()))
        self.assertGreater(moved, MIN_ARM_MOVED, "the arm did not move")
        self.assertIn("t 7.00 s", B.js("return document.querySelector('.hud').textContent"))
        log = B.console()
        self.assertEqual(severe(log), [])
        # Offline: the page loaded nothing from anywhere.
        fetched = B.js("return performance.getEntriesByType('resource').map(e => e.name)")
        self.assertEqual([u for u in fetched if not u.startswith(("data:", "blob:"))], [])

    def test_play_advances_the_time(self):
        B.open(D / "view.html", t=0.0)
        B.js("document.getElementById('speed').value = '0.1';"
             "document.getElementById('speed').dispatchEvent(new Event('change'));"
             "document.getElementById('play').click();")
        B.settle(5)
        self.assertGreater(B.js("return window.hmpcView.time"), 0.0)
        self.assertTrue(B.js("return window.hmpcView.playing"))
        B.js("document.getElementById('play').click();")
        self.assertFalse(B.js("return window.hmpcView.playing"))
        self.assertEqual(severe(B.console()), [])

    def test_panda_draws_its_meshes(self):
        B.open(PANDA / "view.html", t=2.0)
        B.settle()
        stats = B.js("return window.hmpcView.stats()")
        meta = read_meta(PANDA / "view.html")
        self.assertEqual(stats["meshes"], 11)
        # Triangles drawn in the last frame: the meshes' (and a few rings').
        self.assertGreater(stats["triangles"][0], meta["triangles"])
        self.assertEqual(severe(B.console()), [])

    def test_compare_page_plays_its_controllers_in_one_time_base(self):
        B.open(CMP / "view_morphology_D.html", t=3.0)
        self.assertEqual(B.js("return window.hmpcView.panes.length"), 2)
        huds = B.js("return [...document.querySelectorAll('.hud')].map(h => h.textContent)")
        self.assertEqual(len(huds), 2)
        for h in huds:
            self.assertIn("t 3.00 s, step 301/801", h)
        self.assertEqual(severe(B.console()), [])

    def test_report_html_opens_its_replays(self):
        B.open(CMP / "report.html", ready=False)
        link = B.driver.find_element("css selector", 'a[href="view_morphology_D.html"]')
        link.click()
        B.wait_ready()
        self.assertEqual(B.js("return window.hmpcView.panes.length"), 2)
        self.assertEqual(severe(B.console()), [])


if __name__ == "__main__":
    unittest.main()
