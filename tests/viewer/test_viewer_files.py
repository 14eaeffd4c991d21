"""`hmpc view` and report.html without a browser (CTest: viewer_files).

Real runs of the CLI: D on a shortened spiral, the Panda on the 30 s
spiral, P1's pick-and-place, and a compare directory of D (hmpc, hqp) and
P1 (hmpc). Checks the page's contents (the poses against the logged
end-effector positions, the meshes, its size), the refusal of corrupt run
directories (exit 2, one line naming the file, no page), mesh URIs that
leave their package root, and report.html against report.md.
"""

from __future__ import annotations

import json
import os
import random
import re
import shutil
import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fixtures  # noqa: E402
from fixtures import ROOT, cli, read_meta  # noqa: E402

sys.path.insert(0, str(ROOT / "python"))
import view  # noqa: E402

viewer = view._viewer()

# The size a 7-DoF arm's 30 s replay (meshes included) must stay under, bytes.
MAX_PAGE_BYTES = 5_000_000
# Pinocchio on the URDF at the logged joint angles against the logged
# end-effector position (the C++ model's kinematics), m: float32-free, both
# double precision.
FK_TOLERANCE_M = 1e-6


def setUpModule():
    global TMP, D, PANDA, PP, CMP, TASK, STDOUT
    TMP = fixtures.TempDir("view")
    t = TMP.path
    TASK = fixtures.short_spiral(t)
    D = fixtures.run(t, "D", "robots/D.yaml", TASK)
    PANDA = fixtures.run(t, "panda", "robots/panda.yaml", "tasks/spiral.yaml")
    PP = fixtures.run(t, "pp", "robots/P1.yaml", "tasks/pick_place_top.yaml")
    STDOUT = {r: cli("view", r).stdout for r in (D, PANDA, PP)}  # DIR/view.html each
    CMP = t / "cmp"
    cli("compare", "--robots", "robots/D.yaml", "robots/P1.yaml", "--controllers", "hmpc",
        "hqp", "--task", TASK, "--out", CMP, env={"MPLBACKEND": "Agg"})


def tearDownModule():
    TMP.cleanup()


def fresh_copy(src: Path, name: str) -> Path:
    dst = TMP.path / "attack" / name
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(src, dst)
    for f in dst.glob("*.html"):
        f.unlink()
    return dst


class RunPage(unittest.TestCase):
    def test_view_of_a_run_is_one_offline_page(self):
        page = D / "view.html"
        self.assertIn(f"wrote {page}", STDOUT[D])
        text = page.read_text(encoding="utf-8")
        # Every script is inside the page; nothing is fetched.
        self.assertNotRegex(text, r"<script[^>]*\bsrc=")
        self.assertNotRegex(text, r"<link[^>]*\bhref=")
        self.assertIn("MeshCat.Viewer", text)
        meta = read_meta(page)
        self.assertEqual(meta["robot"], "morphology_D")
        self.assertEqual(meta["dof"], 6)
        self.assertEqual([r["controller"] for r in meta["runs"]], ["hmpc"])
        rows = len((D / "log.csv").read_text().splitlines()) - 1
        self.assertEqual(meta["runs"][0]["frames"], rows)

    def test_the_same_run_gives_the_same_page(self):
        a = TMP.path / "a.html"
        cli("view", D, "--out", a)
        self.assertEqual(a.read_bytes(), (D / "view.html").read_bytes())

    def test_poses_put_the_end_effector_where_the_log_has_it(self):
        # Guards the forward kinematics and the joint order (log q_j ->
        # URDF joint) for a modular arm and a real arm's URDF.
        for run in (D, PANDA, PP):
            meta = read_meta(run / "view.html")
            self.assertLess(meta["runs"][0]["fk_error_m"], FK_TOLERANCE_M, run.name)
            self.assertEqual(meta["warnings"], [], run.name)

    def test_modular_arm_is_capsules(self):
        meta = read_meta(D / "view.html")
        kinds = [v["kind"] for v in meta["visuals"]]
        self.assertEqual(meta["meshes"], {})
        self.assertGreaterEqual(kinds.count("capsule"), 6)
        self.assertEqual(len(meta["markers"]), 6)

    def test_panda_shows_its_meshes_through_package_uris(self):
        meta = read_meta(PANDA / "view.html")
        urdf = (Path(viewer.default_package_roots()[0]) / "panda_description" / "urdf" /
                "panda.urdf").read_text()
        visual_meshes = re.findall(r"<visual>\s*(?:<origin[^>]*>\s*)?<geometry>\s*<mesh "
                                   r"filename=\"(package://[^\"]+)\"", urdf)
        self.assertEqual(len(visual_meshes), 11)
        kinds = [v["kind"] for v in meta["visuals"]]
        self.assertEqual(kinds.count("mesh"), len(visual_meshes))
        self.assertEqual(len(meta["meshes"]), len(set(visual_meshes)))
        self.assertNotIn("capsule", kinds)
        self.assertEqual(meta["notes"], [])
        self.assertGreater(meta["triangles"], 100_000)

    def test_seven_dof_thirty_second_page_is_a_few_mb(self):
        out = PANDA / "view.html"
        self.assertEqual(read_meta(out)["runs"][0]["steps"], 3001)
        self.assertLess(out.stat().st_size, MAX_PAGE_BYTES)

    def test_pick_and_place_phases_are_on_the_timeline(self):
        run = read_meta(PP / "view.html")["runs"][0]
        summary = json.loads((PP / "summary.json").read_text())
        names = [p["name"] for p in summary["phases"]]
        self.assertEqual(run["phases"], names)
        changes = [e for e in run["events"] if e[2] == "phase"]
        self.assertEqual([e[3] for e in changes], names[1:])

    def test_fallback_steps_are_marked_with_their_reason(self):
        d = fresh_copy(D, "fallbacks")
        lines = (d / "log.csv").read_text().splitlines()
        col = lines[0].split(",").index("status")
        for k in (100, 101, 102, 250):  # 101 = fallback, qp_max_iterations
            cells = lines[k].split(",")
            cells[col] = "101"
            lines[k] = ",".join(cells)
        (d / "log.csv").write_text("\n".join(lines) + "\n")
        cli("view", d)
        run = read_meta(d / "view.html")["runs"][0]
        falls = [e for e in run["events"] if e[2] == "fallback"]
        self.assertEqual([e[3] for e in falls], [3, 1])
        self.assertEqual(viewer.REASON_NAMES[101 % 100], "qp_max_iterations")

    def test_long_logs_are_replayed_at_every_kth_step(self):
        f = viewer._frames(20_001)
        self.assertLessEqual(len(f), viewer.MAX_FRAMES + 1)
        self.assertEqual((f[0], f[-1]), (0, 20_000))
        self.assertEqual(list(viewer._frames(5)), [0, 1, 2, 3, 4])


class ComparePages(unittest.TestCase):
    def test_compare_wrote_one_page_per_robot_with_its_controllers(self):
        for robot, ctrls in (("morphology_D", ["hmpc", "hqp"]), ("P1", ["hmpc", "hqp"])):
            meta = read_meta(CMP / f"view_{robot}.html")
            self.assertEqual([r["controller"] for r in meta["runs"]], ctrls)
            self.assertEqual(meta["robot"], robot)

    def test_view_of_a_compare_dir_picks_a_robot(self):
        out = TMP.path / "cmp_d.html"
        cli("view", CMP, "--robot", "morphology_D", "--out", out)
        self.assertEqual(read_meta(out)["robot"], "morphology_D")
        p = cli("view", CMP, "--out", out, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("pick one with --robot NAME", p.stderr)
        p = cli("view", CMP, "--robot", "nobody", check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("no runs of robot 'nobody'; it has: morphology_D, P1", p.stderr)

    def test_report_html_is_report_md_with_the_replays(self):
        html = (CMP / "report.html").read_text(encoding="utf-8")
        md = (CMP / "report.md").read_text(encoding="utf-8")
        # Every row of report.md's results table is a row of report.html's.
        table = md.split("## Results", 1)[1].split("###", 1)[0]
        rows = [r for r in table.splitlines() if r.startswith("| ") and "---" not in r][1:]
        self.assertEqual(len(rows), 4)
        for r in rows:
            cells = [c.strip() for c in r.strip("|").split("|")]
            self.assertIn("<td>" + "</td>\n<td>".join(cells) + "</td>", html)
        for fig in re.findall(r"\]\(([^)]+\.png)\)", md):
            self.assertIn(f'src="{fig}"', html)
        self.assertIn("Paper claims", html)
        for robot in ("morphology_D", "P1"):
            self.assertIn(f'<a href="view_{robot}.html">', html)
        self.assertNotRegex(html, r"<script[^>]*\bsrc=|https?://")

    def test_report_html_says_which_robot_has_no_replay(self):
        d = fresh_copy(CMP, "no_views")
        p = subprocess_report(d)
        self.assertEqual(p.returncode, 0, p.stderr)
        html = (d / "report.html").read_text()
        self.assertIn(f"none yet: <code>hmpc view {d} --robot P1</code>", html)
        self.assertNotIn('<a href="view_', html)


def subprocess_report(d: Path):
    import subprocess

    return subprocess.run([fixtures.PYTHON, str(ROOT / "python" / "report.py"), "--no-figures",
                           str(d)],
                          capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})


class CorruptRunDirs(unittest.TestCase):
    """Exit 2, one line on stderr naming the file, and no page."""

    def refused(self, d: Path, file: str, expect: str, args=()):
        p = cli("view", d, *args, check=False)
        self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
        lines = p.stderr.splitlines()
        self.assertEqual(len(lines), 1, p.stderr)
        self.assertTrue(lines[0].startswith(f"hmpc view: error: {d / file}: "), lines[0])
        self.assertIn(expect, lines[0])
        self.assertNotIn("Traceback", p.stderr)
        self.assertEqual(list(d.rglob("*.html")), [])
        return lines[0]

    def edit(self, name, file, change):
        d = fresh_copy(D, name)
        path = d / file
        change(path)
        return d

    def test_missing_files(self):
        self.refused(self.edit("no_log", "log.csv", Path.unlink), "log.csv", "missing")
        self.refused(self.edit("no_summary", "summary.json", Path.unlink), "summary.json",
                     "missing")

    def test_truncated_files(self):
        def half(p):
            p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])

        self.refused(self.edit("half_log", "log.csv", half), "log.csv", "truncated")
        self.refused(self.edit("half_summary", "summary.json", half), "summary.json",
                     "not valid JSON (truncated or garbled)")

        def drop_rows(p):
            p.write_text("\n".join(p.read_text().splitlines()[:-10]) + "\n")

        self.refused(self.edit("short_log", "log.csv", drop_rows), "log.csv",
                     "summary.json says 801 steps (truncated log?)")

    def test_empty_files(self):
        self.refused(self.edit("empty_log", "log.csv", lambda p: p.write_text("")), "log.csv",
                     "is empty")
        self.refused(self.edit("empty_summary", "summary.json", lambda p: p.write_text("")),
                     "summary.json", "is empty")
        self.refused(self.edit("header_only", "log.csv",
                               lambda p: p.write_text(p.read_text().splitlines()[0] + "\n")),
                     "log.csv", "no rows")

    def test_garbled_files(self):
        rng = random.Random(35)

        def garbage(p):
            p.write_bytes(bytes(rng.randrange(256) for _ in range(4096)))

        self.refused(self.edit("binary_log", "log.csv", garbage), "log.csv", "")
        self.refused(self.edit("binary_summary", "summary.json", garbage), "summary.json", "")

        def cell(p):
            lines = p.read_text().splitlines()
            cells = lines[40].split(",")
            cells[3] = "abc"
            lines[40] = ",".join(cells)
            p.write_text("\n".join(lines) + "\n")

        line = self.refused(self.edit("text_cell", "log.csv", cell), "log.csv", "line 41")
        self.assertIn("column q_1: 'abc' is not a number", line)
        self.refused(self.edit("array_summary", "summary.json", lambda p: p.write_text("[1]\n")),
                     "summary.json", "not a JSON object")

    def test_wrong_columns(self):
        def rename(p):
            text = p.read_text()
            p.write_text(text.replace(",q_4,", ",joint_4,", 1))

        self.refused(self.edit("renamed", "log.csv", rename), "log.csv", "missing columns q_4")

        def ragged(p):
            lines = p.read_text().splitlines()
            lines[7] = ",".join(lines[7].split(",")[:-3])
            p.write_text("\n".join(lines) + "\n")

        self.refused(self.edit("ragged", "log.csv", ragged), "log.csv",
                     "line 8: 39 fields, the header has 42")

        def dof(p):
            s = json.loads(p.read_text())
            s["dof"] = 7
            for k in ("q_min", "q_max", "v_max", "a_max"):
                s["limits"][k].append(1.0)
            p.write_text(json.dumps(s))

        self.refused(self.edit("dof", "summary.json", dof), "log.csv", "missing columns q_6")

    def test_nan_and_inf(self):
        for value, tag in (("nan", "nan"), ("inf", "inf")):
            def put(p, value=value):
                lines = p.read_text().splitlines()
                col = lines[0].split(",").index("q_2")
                cells = lines[300].split(",")
                cells[col] = value
                lines[300] = ",".join(cells)
                p.write_text("\n".join(lines) + "\n")

            line = self.refused(self.edit(f"{tag}_q", "log.csv", put), "log.csv", "line 301")
            self.assertIn(f"column q_2 is {value}", line)

    def test_a_corrupt_run_of_a_compare_dir(self):
        d = fresh_copy(CMP, "cmp_corrupt")
        log = d / "morphology_D" / "hqp" / "log.csv"
        log.write_bytes(log.read_bytes()[:5000])
        self.refused(d, "morphology_D/hqp/log.csv", "truncated", ("--robot", "morphology_D"))
        # Without --robot: the other robot's page is still written.
        p = cli("view", d, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertEqual(len(p.stderr.splitlines()), 1, p.stderr)
        self.assertIn(str(log), p.stderr)
        self.assertTrue((d / "view_P1.html").is_file())
        self.assertFalse((d / "view_morphology_D.html").exists())

    def test_not_a_run_dir(self):
        empty = TMP.path / "attack" / "empty"
        empty.mkdir(parents=True, exist_ok=True)
        self.refused(empty, "summary.json", "missing")
        p = cli("view", TMP.path / "attack" / "nowhere", check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("is not a directory", p.stderr)


class PackageUris(unittest.TestCase):
    """Mesh filenames are resolved inside their package root, never outside."""

    @classmethod
    def setUpClass(cls):
        base = TMP.path / "pkgs"
        cls.root = base / "root"
        (cls.root / "toy" / "meshes").mkdir(parents=True, exist_ok=True)
        (base / "outside").mkdir(exist_ok=True)
        tri = ("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\n"
               "vertex 0 0.1 0\nendloop\nendfacet\nendsolid t\n")
        (cls.root / "toy" / "meshes" / "ok.stl").write_text(tri)
        (base / "outside" / "secret.stl").write_text(tri)
        link = cls.root / "toy" / "meshes" / "link.stl"
        if not link.exists():
            link.symlink_to(base / "outside" / "secret.stl")
        cls.base = base

    def resolve(self, uri, urdf=""):
        return viewer.resolve_mesh_uri(uri, urdf, [str(self.root)])

    def test_inside_the_package(self):
        ok = (self.root / "toy" / "meshes" / "ok.stl").resolve()
        self.assertEqual(self.resolve("package://toy/meshes/ok.stl"), ok)
        self.assertEqual(self.resolve("package://toy/meshes/../meshes/ok.stl"), ok)

    def test_escapes_are_refused(self):
        for uri in ("package://toy/../../outside/secret.stl", "package://toy/meshes/link.stl",
                    "package://../outside/secret.stl", "package://toy/../../../etc/passwd",
                    "package://../../etc/passwd", "/etc/passwd", "file:///etc/passwd"):
            with self.assertRaises(viewer.ViewError, msg=uri):
                self.resolve(uri)

    def test_a_robot_whose_mesh_leaves_its_package_gets_a_capsule(self):
        # End to end: the escaping mesh is a valid STL; read, it would be in
        # the page.
        b = self.base
        urdf = b / "toy.urdf"
        urdf.write_text(
            '<?xml version="1.0"?>\n<robot name="toy">\n'
            '<link name="base"/>\n'
            '<link name="l1"><visual><geometry><mesh filename="package://toy/../../outside/'
            'secret.stl"/></geometry></visual></link>\n'
            '<link name="l2"><visual><geometry><mesh filename="package://toy/meshes/ok.stl"/>'
            '</geometry></visual></link>\n'
            '<link name="tool"/>\n'
            '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
            '<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>'
            '<limit lower="-2" upper="2" velocity="2" effort="10"/></joint>\n'
            '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>'
            '<origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>'
            '<limit lower="-2" upper="2" velocity="2" effort="10"/></joint>\n'
            '<joint name="tool_fixed" type="fixed"><parent link="l2"/><child link="tool"/>'
            '<origin xyz="0.3 0 0"/></joint>\n</robot>\n')
        yaml = b / "toy.yaml"
        yaml.write_text("name: toy\nurdf: toy.urdf\nee_frame: tool\nhome: [0.1, 0.5]\n"
                        "limits: {velocity: 2.0, acceleration: 0.5}\n")
        task = b / "line.yaml"
        task.write_text("name: line\nframe: start\npriorities: {high: [x, z], low: []}\n"
                        "max_velocity: 0.05\nmax_acceleration: 0.1\nwaypoints:\n"
                        "  - {position: [0.0, 0.0, 0.0]}\n  - {position: [0.0, 0.0, 0.02]}\n")
        env = {"HMPC_PACKAGE_PATH": str(self.root)}
        run = b / "run"
        p = cli("run", "--robot", yaml, "--task", task, "--out", run, env=env, check=False)
        if p.returncode != 0:
            self.skipTest(f"toy run: {p.stderr.strip()}")
        p = cli("view", run, "--robot-file", yaml, env=env)
        meta = read_meta(run / "view.html")
        self.assertEqual(len(meta["meshes"]), 1)  # ok.stl only
        self.assertEqual([v["kind"] for v in meta["visuals"]].count("mesh"), 1)
        self.assertTrue(any("leaves its package root" in n and "drawn as a capsule" in n
                            for n in meta["notes"]), meta["notes"])
        self.assertIn("leaves its package root", p.stderr)


if __name__ == "__main__":
    unittest.main()
