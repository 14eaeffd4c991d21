"""A 3-D replay of hmpc runs as one self-contained HTML file (docs/viewer.md).

`write_view(path, robots)` reads a run directory (`hmpc run --out DIR`:
summary.json + log.csv) or one robot's runs of a compare directory
(`hmpc compare --out DIR`: DIR/<robot>/<controller>/...), computes every
logged step's link poses with Pinocchio's forward kinematics on the robot's
URDF, and writes an HTML page that replays them in MeshCat's three.js viewer
(the `meshcat` wheel's viewer/dist/main.min.js, inlined): the links as the
URDF's meshes (COLLADA, STL, OBJ; `package://` resolved inside its package
root only) or as capsules where a link has none, the end-effector and
reference paths, the joints coloured by their distance to a limit, a time
slider with play/pause and speed, the errors, the solver status and the
task phase of the step shown. Several controllers of one robot play side by
side in one time base. The page needs no network and no server.

`robots` describes the robots as the C++ model loaded them (the keys of
`robot_entry`): `hmpc view` (apps/cmd_view.cpp) writes them from
hmpc::RobotModel, `hmpc.view()` from the Python bindings. This module needs
numpy, and for the poses and meshes `pinocchio` (the `pin` wheel) and
`collada` (pycollada); it does not import the compiled hmpc module.

A run directory that cannot be replayed (a missing, truncated or garbled
summary.json or log.csv, missing columns, ragged rows, non-finite values)
raises ViewError naming the file; nothing is written then.
"""

from __future__ import annotations

import base64
import gzip
import json
import math
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# Colours of the page (CSS hex). The arm's capsules have a hue of their own
# (teal) that no other element of the scene uses, so a screenshot can find
# them; the joint rings go from green (mid-range) over yellow to red (at a
# limit); controllers keep python/report.py's colours.
ARM_COLOUR = "#00a0a0"
MESH_COLOUR = "#b4b8c0"  # a mesh with no colour of its own, nor a URDF material
CONTROLLER_COLOURS = {"hmpc": "#1f77b4", "mpc": "#ff7f0e", "hqp": "#9467bd",
                      "oracle": "#2f2f2f"}
EXTRA_COLOURS = ("#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")
# At most this many logged steps become frames of the replay; a longer log is
# replayed at every k-th step (k = ceil(steps / MAX_FRAMES)), each frame
# showing the worst status of the steps it stands for. Fallbacks, rejected
# states and phase changes stay on the timeline at their own steps.
MAX_FRAMES = 6000
# Mesh files larger than this are not read (bytes), and a robot whose meshes
# add up to more triangles than this is drawn with capsules: the page stays a
# few MB. Both are far above the shipped arms' visual meshes.
MAX_MESH_FILE_BYTES = 64 << 20
MAX_TRIANGLES = 1_500_000
# The end-effector pose of the replay (Pinocchio on the URDF at the logged
# joint angles) is compared with the logged p_x, p_y, p_z; a larger largest
# distance (m) means the robot file does not describe the logged arm: the
# page then says so in a banner and view.py warns on stderr.
FK_WARN_M = 1e-3
# The log's status column is 100 x hmpc::ControlStatus + hmpc::FallbackReason
# (for a degraded step, + hmpc::DeadlineAction).
STATUS_NAMES = {0: "ok", 1: "fallback", 2: "rejected_state", 3: "degraded"}
REASON_NAMES = ["none", "qp_max_iterations", "qp_infeasible", "qp_numerical_error",
                "non_finite_command", "state_out_of_limits"]
# A degraded step's hmpc::DeadlineAction.
DEADLINE_NAMES = ["none", "skipped_low_level", "last_plan"]


class ViewError(ValueError):
    """A run directory or robot description that cannot be replayed: `file`
    names the file, `message` says what is wrong (one line)."""

    def __init__(self, file, message: str):
        super().__init__(f"{file}: {message}")
        self.file = str(file)
        self.message = message


# --------------------------------------------------------------------- run files


@dataclass
class RunData:
    """One run, as the replay needs it. Arrays have one row per logged step."""

    robot: str
    controller: str
    dir: Path
    summary: dict
    t: np.ndarray  # s, strictly increasing
    q: np.ndarray  # rad (or m), steps x dof
    p: np.ndarray  # m, world, steps x 3
    pref: np.ndarray  # m, world, steps x 3
    ep: np.ndarray  # |p - pref| per axis, m, steps x 3
    eo: np.ndarray | None  # |log(R R_ref^T)| per axis, rad, steps x 3 (None: not logged)
    status: np.ndarray  # int, 100 x status (STATUS_NAMES) + fallback reason (REASON_NAMES)
    phase: np.ndarray  # int, index into summary["phases"]
    held: np.ndarray | None  # 1 while the carried object is held


def _read_summary(path: Path) -> dict:
    if not path.is_file():
        raise ViewError(path, "missing: a run directory holds summary.json and log.csv "
                              "(hmpc run --out DIR)")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ViewError(path, "is not UTF-8 text (garbled)") from None
    except OSError as e:
        raise ViewError(path, f"cannot be read: {e.strerror or e}") from None
    if not text.strip():
        raise ViewError(path, "is empty")
    try:
        s = json.loads(text)
    except json.JSONDecodeError as e:
        raise ViewError(path, f"is not valid JSON (truncated or garbled): {e.msg} at line "
                              f"{e.lineno}, column {e.colno}") from None
    if not isinstance(s, dict):
        raise ViewError(path, "is not a JSON object")
    return s


def _need(summary: dict, path: Path, key: str, kind, what: str):
    v = summary.get(key)
    if not isinstance(v, kind) or isinstance(v, bool) and kind is not bool:
        raise ViewError(path, f"has no {what} '{key}'")
    return v


def _limits(summary: dict, path: Path, dof: int):
    """q_min, q_max from summary.json (None in JSON: unbounded)."""
    lim = summary.get("limits")
    out = []
    for key, fill in (("q_min", -math.inf), ("q_max", math.inf)):
        v = lim.get(key) if isinstance(lim, dict) else None
        if not isinstance(v, list) or len(v) != dof:
            raise ViewError(path, f"limits.{key} is not a list of {dof} joint limits")
        try:
            out.append(np.array([fill if x is None else float(x) for x in v], dtype=float))
        except (TypeError, ValueError):
            raise ViewError(path, f"limits.{key} holds a value that is not a number") from None
    return out


def _parse_log(path: Path) -> tuple[list, np.ndarray]:
    """log.csv as (header, rows x columns float array); ViewError naming the
    line on anything that is not a rectangular table of numbers."""
    if not path.is_file():
        raise ViewError(path, "missing: a run directory holds summary.json and log.csv "
                              "(hmpc run --out DIR)")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ViewError(path, "is not UTF-8 text (garbled)") from None
    except OSError as e:
        raise ViewError(path, f"cannot be read: {e.strerror or e}") from None
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if not lines or not lines[0].strip():
        raise ViewError(path, "is empty: no header line")
    header = [h.strip() for h in lines[0].split(",")]
    seen = set()
    for h in header:
        if not h:
            raise ViewError(path, "line 1: the header has an empty column name")
        if h in seen:
            raise ViewError(path, f"line 1: column '{h}' appears twice")
        seen.add(h)
    if len(lines) < 2:
        raise ViewError(path, "has a header but no rows")
    if not text.endswith("\n"):
        raise ViewError(path, f"line {len(lines)}: the last line has no end (truncated)")
    width = len(header)
    data = np.empty((len(lines) - 1, width))
    for i, line in enumerate(lines[1:]):
        cells = line.split(",")
        if len(cells) != width:
            raise ViewError(path, f"line {i + 2}: {len(cells)} fields, the header has {width} "
                                  "(truncated or garbled)")
        try:
            data[i] = [float(c) for c in cells]
        except ValueError:
            for k, c in enumerate(cells):
                try:
                    float(c)
                except ValueError:
                    raise ViewError(path, f"line {i + 2}: column {header[k]}: '{c.strip()[:40]}' "
                                          "is not a number") from None
    return header, data


def load_run(run_dir, summary: dict | None = None) -> RunData:
    """Reads and checks one run directory (summary.json, log.csv)."""
    d = Path(run_dir)
    spath = d / "summary.json"
    s = _read_summary(spath) if summary is None else summary
    robot = _need(s, spath, "robot", str, "robot name")
    controller = _need(s, spath, "controller", str, "controller name")
    dof = _need(s, spath, "dof", int, "joint count")
    if not 1 <= dof <= 64:
        raise ViewError(spath, f"dof is {dof}, not 1..64")
    q_min, q_max = _limits(s, spath, dof)
    steps = s.get("steps")

    lpath = d / "log.csv"
    header, data = _parse_log(lpath)
    col = {h: i for i, h in enumerate(header)}
    qcols = [f"q_{j}" for j in range(dof)]
    need = ["t", *qcols, "p_x", "p_y", "p_z", "pref_x", "pref_y", "pref_z"]
    missing = [c for c in need if c not in col]
    if missing:
        raise ViewError(lpath, f"missing columns {', '.join(missing)} (the run's summary.json "
                               f"says {dof} joints; a log has t, q_0..q_{dof - 1}, p_x..p_z, "
                               "pref_x..pref_z)")
    if f"q_{dof}" in col:
        raise ViewError(lpath, f"has a column q_{dof}, but summary.json says {dof} joints")
    if isinstance(steps, int) and not isinstance(steps, bool) and steps != len(data):
        raise ViewError(lpath, f"has {len(data)} rows, summary.json says {steps} steps "
                               "(truncated log?)")
    checked = need + [c for c in ("ep_x", "ep_y", "ep_z", "eo_x", "eo_y", "eo_z", "status",
                                  "phase") if c in col]
    block = data[:, [col[c] for c in checked]]
    bad = ~np.isfinite(block)
    dropped = 0
    if bad.any() and s.get("plant_diverged") is True:
        # A run whose physics went non-finite logs that step and ends there:
        # its last rows may hold NaNs, and are left out of the replay.
        first = int(np.argwhere(bad)[0][0])
        if first > 0 and not bad[:first].any():
            dropped = len(data) - first
            data, block, bad = data[:first], block[:first], bad[:first]
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise ViewError(lpath, f"line {r + 2}: column {checked[c]} is {block[r, c]} (a replay "
                               "needs finite times, joint angles, positions and errors)")
    t = data[:, col["t"]]
    if len(t) > 1 and not np.all(np.diff(t) > 0):
        r = int(np.argmax(np.diff(t) <= 0)) + 1
        raise ViewError(lpath, f"line {r + 2}: t = {t[r]:g} does not come after {t[r - 1]:g}")

    def cols(names):
        return data[:, [col[n] for n in names]]

    p = cols(["p_x", "p_y", "p_z"])
    pref = cols(["pref_x", "pref_y", "pref_z"])
    has = lambda prefix: all(f"{prefix}_{a}" in col for a in "xyz")  # noqa: E731
    ep = np.abs(cols(["ep_x", "ep_y", "ep_z"])) if has("ep") else np.abs(p - pref)
    eo = np.abs(cols(["eo_x", "eo_y", "eo_z"])) if has("eo") else None
    status = data[:, col["status"]].astype(int) if "status" in col else np.zeros(len(t), int)
    phase = data[:, col["phase"]].astype(int) if "phase" in col else np.zeros(len(t), int)
    held = None
    if "held" in col and np.all(np.isfinite(data[:, col["held"]])):
        held = data[:, col["held"]].astype(int)
    s = dict(s)
    s["_q_min"], s["_q_max"] = q_min, q_max
    s["_dropped"] = dropped
    return RunData(robot, controller, d, s, t, cols(qcols), p, pref, ep, eo, status, phase, held)


@dataclass
class ViewSet:
    """What one page shows: one robot's runs (one per controller)."""

    root: Path
    robot: str
    task: str
    runs: list  # RunData
    notes: list = field(default_factory=list)  # runs left out, and why


def _safe_name(name: str) -> str:
    """hmpc::safe_file_name: ASCII letters, digits, '_', '-', '.' kept, any
    every other byte of the UTF-8 name '_', at most 64 characters, no
    leading '.'."""
    ok = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.")
    s = "".join(chr(b) if chr(b) in ok else "_" for b in name.encode("utf-8"))[:64] or "_"
    return "_" + s[1:] if s[0] == "." else s


def view_file_name(robot: str | None) -> str:
    """The default page name: view.html for a run directory, view_<robot>.html
    for each robot of a compare directory (the robot name made safe)."""
    return "view.html" if robot is None else f"view_{_safe_name(robot)}.html"


def _compare_entries(root: Path):
    """(robot, controller, dir, error) of each run of a compare directory."""
    spath = root / "summary.json"
    top = _read_summary(spath)
    runs = top.get("runs")
    if not isinstance(runs, list):
        raise ViewError(spath, "is neither a run's summary (no 'controller') nor a compare "
                               "summary (no 'runs' list)")
    out = []
    for i, e in enumerate(runs):
        if not isinstance(e, dict) or not isinstance(e.get("robot"), str) or not isinstance(
                e.get("controller"), str):
            raise ViewError(spath, f"runs[{i}] has no robot and controller")
        d = e.get("dir")
        if d is not None and not isinstance(d, str):
            raise ViewError(spath, f"runs[{i}].dir is not a string")
        err = e.get("error") or e.get("message")
        out.append((e["robot"], e["controller"], d, str(err) if err else None))
    return top, out


def compare_robots(root) -> list:
    """The robot names of a compare directory, in its order (one entry for a
    run directory: its robot). Raises ViewError like load_view_set."""
    root = Path(root)
    spath = root / "summary.json"
    if spath.is_file() and "controller" in _read_summary(spath):
        return [_need(_read_summary(spath), spath, "robot", str, "robot name")]
    if not spath.is_file():
        return sorted({r for r, _, _ in _discover(root)})
    _, entries = _compare_entries(root)
    names = []
    for r, _, _, _ in entries:
        if r not in names:
            names.append(r)
    return names


def _discover(root: Path):
    """Run directories DIR/<robot dir>/<controller>/ with a summary.json, for a
    compare directory without its top-level summary: (robot, controller, dir)."""
    found = []
    if root.is_dir():
        for rdir in sorted(p for p in root.iterdir() if p.is_dir()):
            for cdir in sorted(p for p in rdir.iterdir() if p.is_dir()):
                if (cdir / "summary.json").is_file():
                    s = _read_summary(cdir / "summary.json")
                    found.append((str(s.get("robot", rdir.name)), cdir.name, cdir))
    if not found:
        raise ViewError(root / "summary.json", "missing: not a run directory (hmpc run --out) "
                                               "nor a compare directory (hmpc compare --out)")
    return found


def load_view_set(root, robot: str | None = None) -> ViewSet:
    """The runs one page shows: the run of a run directory, or the runs of
    `robot` in a compare directory (needed when it holds several robots)."""
    root = Path(root)
    if not root.is_dir():
        raise ViewError(root, "is not a directory")
    spath = root / "summary.json"
    if spath.is_file():
        top = _read_summary(spath)
        if "controller" in top:  # a run directory
            run = load_run(root, top)
            if robot is not None and robot not in (run.robot, _safe_name(run.robot)):
                raise ViewError(spath, f"is a run of '{run.robot}', not of '{robot}'")
            return ViewSet(root, run.robot, str(top.get("task", "?")), [run])
        top, entries = _compare_entries(root)
        task = str(top.get("task", "?"))
        triples = [(r, c, (root / d) if d else root / _safe_name(r) / c, err)
                   for r, c, d, err in entries]
    else:
        task = "?"
        triples = [(r, c, d, None) for r, c, d in _discover(root)]
    names = []
    for r, _, _, _ in triples:
        if r not in names:
            names.append(r)
    if robot is None:
        if len(names) != 1:
            raise ViewError(root, f"holds runs of {len(names)} robots ({', '.join(names)}): "
                                  "pick one with --robot NAME")
        robot = names[0]
    chosen = [x for x in triples if robot in (x[0], _safe_name(x[0]))]
    if not chosen:
        raise ViewError(spath, f"has no runs of robot '{robot}'; it has: {', '.join(names)}")
    runs, notes = [], []
    for r, c, d, err in chosen:
        if err is not None and not (d / "summary.json").is_file():
            notes.append(f"{c}: the run failed ({err}); not shown")
            continue
        run = load_run(d)
        if task == "?":
            task = str(run.summary.get("task", "?"))
        runs.append(run)
    if not runs:
        raise ViewError(spath, f"robot '{robot}' has no run to show: " + "; ".join(notes))
    return ViewSet(root, chosen[0][0], task, runs, notes)


# ------------------------------------------------------------------------ robots


def robot_entry(name, source, urdf_xml, urdf_path, ee_frame, joint_names, locked_joints,
                locked_positions) -> dict:
    """One robot of a manifest: as hmpc::RobotModel has it (name, its robot
    file, the URDF text and the file it was read from ("" when generated from
    modules), the ee frame, the controlled joints in log order (q_0, q_1,
    ...) and the locked joints with their positions, rad or m)."""
    return {"name": str(name), "source": str(source), "urdf_xml": str(urdf_xml),
            "urdf_path": str(urdf_path), "ee_frame": str(ee_frame),
            "joint_names": [str(j) for j in joint_names],
            "locked": [[str(j), float(v)] for j, v in zip(locked_joints, locked_positions)]}


def read_manifest(path) -> dict:
    """The manifest apps/cmd_view.cpp writes: {"package_roots": [dir, ...],
    "robots": [robot_entry, ...]}."""
    path = Path(path)
    try:
        m = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise ViewError(path, f"cannot read the robot manifest: {e}") from None
    if not isinstance(m, dict) or not isinstance(m.get("robots"), list):
        raise ViewError(path, "is not a robot manifest")
    return m


def default_package_roots() -> list:
    """hmpc::package_roots() from Python: $HMPC_PACKAGE_PATH's folders, then
    the share/ folders of the cmeel prefix beside the loaded Pinocchio."""
    roots = [p for p in os.environ.get("HMPC_PACKAGE_PATH", "").split(":") if p]
    try:
        import pinocchio

        prefix = Path(pinocchio.__file__).resolve().parents[4]  # .../cmeel.prefix
        roots += [str(prefix / "share" / "example-robot-data" / "robots"),
                  str(prefix / "share")]
    except (ImportError, IndexError):
        pass
    return roots


def resolve_mesh_uri(uri: str, urdf_path: str, package_roots) -> Path:
    """The file a URDF mesh filename names, or ViewError.

    package://PKG/PATH is looked up as ROOT/PKG/PATH in each root in order,
    as the robot loader does; PKG must be one plain name and the file, with
    every symbolic link resolved, must lie inside ROOT/PKG: a PATH with '..'
    that leaves the package (package://pkg/../../etc/passwd) is refused, never
    opened. A relative filename is taken from the URDF's folder and must stay
    inside the folder above it (the URDF's package). Absolute paths and
    file:// URIs are refused."""
    what = f"mesh '{uri}'"
    if uri.startswith("package://"):
        rest = uri[len("package://"):]
        pkg, _, sub = rest.partition("/")
        if not pkg or not sub or pkg in (".", "..") or "\\" in pkg:
            raise ViewError(what, "expected package://PACKAGE/PATH")
        tried = []
        for root in package_roots:
            base = Path(root) / pkg
            cand = base / sub
            tried.append(str(cand))
            try:
                real, real_base = cand.resolve(strict=True), base.resolve(strict=True)
            except (OSError, RuntimeError):
                continue
            if not real.is_relative_to(real_base):
                raise ViewError(what, f"leaves its package root {base}: refused")
            if real.is_file():
                return real
        raise ViewError(what, "found under no package root; tried: " + " ".join(tried))
    if uri.startswith("file://") or os.path.isabs(uri):
        raise ViewError(what, "an absolute path: refused (use package://)")
    if not urdf_path:
        raise ViewError(what, "a relative path in a URDF that has no file")
    urdf_dir = Path(urdf_path).resolve().parent
    cand = urdf_dir / uri
    try:
        real = cand.resolve(strict=True)
    except (OSError, RuntimeError):
        raise ViewError(what, f"no such file {cand}") from None
    if not real.is_relative_to(urdf_dir.parent) or not real.is_file():
        raise ViewError(what, f"leaves the URDF's package {urdf_dir.parent}: refused")
    return real


# A mesh: positions (n x 3, m), optional triangle indices (k x 3; None: every
# three positions are a triangle), and material groups (first index, index
# count, rgba), all in the mesh file's frame scaled to metres.
@dataclass
class Mesh:
    positions: np.ndarray
    indices: np.ndarray | None
    groups: list


def _load_dae(path: Path) -> Mesh:
    import warnings

    with warnings.catch_warnings():
        # pycollada builds numpy.matrix objects, which numpy warns about.
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        return _read_dae(path)


def _read_dae(path: Path) -> Mesh:
    import collada  # pycollada

    try:
        c = collada.Collada(str(path), ignore=[collada.common.DaeUnsupportedError,
                                               collada.common.DaeBrokenRefError])
    except Exception as e:  # pycollada raises many kinds on a broken file
        raise ViewError(path, f"not a readable COLLADA file: {e}") from None
    unit = float(c.assetInfo.unitmeter or 1.0)
    up = str(c.assetInfo.upaxis or "Z_UP")
    pos, idx, groups, n = [], [], [], 0
    if c.scene is None:
        raise ViewError(path, "has no scene")
    for bg in c.scene.objects("geometry"):
        for prim in bg.primitives():
            if hasattr(prim, "triangleset"):  # polylists and polygons: triangulated
                prim = prim.triangleset()
            vi = getattr(prim, "vertex_index", None)
            if vi is None or prim.vertex is None or np.ndim(vi) != 2 or np.shape(vi)[1] != 3:
                continue  # lines, points
            if len(vi) == 0:
                continue
            used, inv = np.unique(np.asarray(vi).reshape(-1), return_inverse=True)
            pos.append(np.asarray(prim.vertex, dtype=float)[used])
            start = sum(len(i) for i in idx) * 3
            idx.append(inv.reshape(-1, 3) + n)
            n += len(used)
            rgba = (0.7, 0.7, 0.7, 1.0)
            eff = getattr(getattr(prim, "material", None), "effect", None)
            if eff is not None and isinstance(eff.diffuse, tuple) and len(eff.diffuse) >= 3:
                rgba = tuple(float(x) for x in eff.diffuse[:3]) + (1.0,)
            groups.append([start, len(vi) * 3, list(rgba)])
    if not pos:
        raise ViewError(path, "has no triangles")
    P = np.vstack(pos) * unit
    if up == "Y_UP":
        P = P[:, [0, 2, 1]] * np.array([1.0, -1.0, 1.0])
    elif up == "X_UP":
        P = P[:, [1, 0, 2]] * np.array([-1.0, 1.0, 1.0])
    return Mesh(P, np.vstack(idx), groups)


def _load_stl(path: Path) -> Mesh:
    raw = path.read_bytes()
    if len(raw) >= 84:
        n = int.from_bytes(raw[80:84], "little")
        if len(raw) == 84 + 50 * n and n > 0:
            rec = np.frombuffer(raw, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                     ("a", "<u2")]), count=n, offset=84)
            return Mesh(rec["v"].reshape(-1, 3).astype(float), None, [[0, 3 * n, None]])
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError:
        raise ViewError(path, "not a binary STL (its size does not match its triangle count) "
                              "nor an ASCII one") from None
    verts = [[float(x) for x in line.split()[1:4]] for line in text.splitlines()
             if line.strip().startswith("vertex")]
    if not verts or len(verts) % 3:
        raise ViewError(path, "an ASCII STL without whole triangles")
    return Mesh(np.array(verts), None, [[0, len(verts), None]])


def _load_obj(path: Path) -> Mesh:
    verts, faces = [], []
    for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v" and len(parts) >= 4:
            verts.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f" and len(parts) >= 4:
            ids = [int(p.split("/")[0]) for p in parts[1:]]
            ids = [i - 1 if i > 0 else len(verts) + i for i in ids]
            faces += [[ids[0], ids[k], ids[k + 1]] for k in range(1, len(ids) - 1)]
    if not verts or not faces:
        raise ViewError(path, "an OBJ file without faces")
    f = np.array(faces)
    if f.min() < 0 or f.max() >= len(verts):
        raise ViewError(path, "an OBJ face names a vertex that does not exist")
    return Mesh(np.array(verts), f, [[0, f.size, None]])


def load_mesh(path: Path) -> Mesh:
    size = path.stat().st_size
    if size > MAX_MESH_FILE_BYTES:
        raise ViewError(path, f"larger than {MAX_MESH_FILE_BYTES >> 20} MiB: not read")
    ext = path.suffix.lower()
    loader = {".dae": _load_dae, ".stl": _load_stl, ".obj": _load_obj}.get(ext)
    if loader is None:
        raise ViewError(path, f"mesh format '{ext}' is not supported (dae, stl, obj)")
    try:
        m = loader(path)
    except (OSError, ValueError) as e:
        if isinstance(e, ViewError):
            raise
        raise ViewError(path, f"cannot be read: {e}") from None
    if not np.all(np.isfinite(m.positions)):
        raise ViewError(path, "has non-finite vertex positions")
    return m


def _rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(
        y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _floats(text, n, default):
    if text is None:
        return list(default)
    try:
        v = [float(x) for x in text.split()]
    except ValueError:
        return list(default)
    return v if len(v) == n and all(math.isfinite(x) for x in v) else list(default)


def _origin(el) -> np.ndarray:
    """The 4 x 4 transform of a URDF <origin xyz rpy> (identity if absent)."""
    T = np.eye(4)
    o = el.find("origin") if el is not None else None
    if o is not None:
        T[:3, :3] = _rpy_matrix(*_floats(o.get("rpy"), 3, (0, 0, 0)))
        T[:3, 3] = _floats(o.get("xyz"), 3, (0, 0, 0))
    return T


def _se3(M) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.asarray(M.rotation)
    T[:3, 3] = np.asarray(M.translation).reshape(3)
    return T


def _quat(R) -> list:
    """Unit quaternion [x, y, z, w] of one rotation matrix."""
    return _quats(np.asarray(R, dtype=float)[None])[0].tolist()


def _quats(Rs) -> np.ndarray:
    """Quaternions [x, y, z, w] of a stack of rotation matrices (n x 3 x 3),
    each the closest of the two signs to the one before (smooth in time)."""
    Rs = np.asarray(Rs, dtype=float)
    tr = Rs[:, 0, 0] + Rs[:, 1, 1] + Rs[:, 2, 2]
    q = np.empty((len(Rs), 4))
    # Shepperd's method: the largest of w, x, y, z first.
    cand = np.stack([tr, Rs[:, 0, 0], Rs[:, 1, 1], Rs[:, 2, 2]], axis=1)
    k = np.argmax(cand, axis=1)
    for case in range(4):
        m = k == case
        if not m.any():
            continue
        R = Rs[m]
        if case == 0:
            s = np.sqrt(1.0 + tr[m]) * 2
            q[m] = np.stack([(R[:, 2, 1] - R[:, 1, 2]) / s, (R[:, 0, 2] - R[:, 2, 0]) / s,
                             (R[:, 1, 0] - R[:, 0, 1]) / s, 0.25 * s], axis=1)
        elif case == 1:
            s = np.sqrt(1.0 + R[:, 0, 0] - R[:, 1, 1] - R[:, 2, 2]) * 2
            q[m] = np.stack([0.25 * s, (R[:, 0, 1] + R[:, 1, 0]) / s,
                             (R[:, 0, 2] + R[:, 2, 0]) / s, (R[:, 2, 1] - R[:, 1, 2]) / s], axis=1)
        elif case == 2:
            s = np.sqrt(1.0 + R[:, 1, 1] - R[:, 0, 0] - R[:, 2, 2]) * 2
            q[m] = np.stack([(R[:, 0, 1] + R[:, 1, 0]) / s, 0.25 * s,
                             (R[:, 1, 2] + R[:, 2, 1]) / s, (R[:, 0, 2] - R[:, 2, 0]) / s], axis=1)
        else:
            s = np.sqrt(1.0 + R[:, 2, 2] - R[:, 0, 0] - R[:, 1, 1]) * 2
            q[m] = np.stack([(R[:, 0, 2] + R[:, 2, 0]) / s, (R[:, 1, 2] + R[:, 2, 1]) / s,
                             0.25 * s, (R[:, 1, 0] - R[:, 0, 1]) / s], axis=1)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    flip = np.sum(q[1:] * q[:-1], axis=1) < 0
    sign = np.cumprod(np.where(np.concatenate([[False], flip]), -1.0, 1.0))
    return q * sign[:, None]


class RobotScene:
    """A robot's drawable parts, fixed to the bodies (Pinocchio joints) that
    carry them, and the forward kinematics that moves those bodies.

    visuals: {"body": joint id, "T": 4x4 in the body's frame, "kind":
    "mesh" (with "mesh": key into meshes, "colour": rgba or None) |
    "box" ("size") | "cylinder" ("radius", "length"; along z) | "sphere"
    ("radius") | "capsule" ("a", "b" end points in the body frame, "radius")}.
    markers: one per controlled joint (log order): its body, the joint's
    origin and axis in that body's frame, and a radius, m."""

    def __init__(self, spec: dict, package_roots):
        import xml.etree.ElementTree as ET

        import pinocchio as pin

        self.spec = spec
        self.name = spec["name"]
        src = spec.get("source") or spec["name"]
        try:
            self.model = pin.buildModelFromXML(spec["urdf_xml"])
        except Exception as e:  # Pinocchio raises std::exception subclasses
            raise ViewError(src, f"Pinocchio cannot read the robot's URDF: {e}") from None
        self.data = self.model.createData()
        m = self.model
        self.notes = []
        # q of the full model from the logged joints and the locked ones.
        self.q0 = pin.neutral(m)
        self.controlled = []
        for jn in spec["joint_names"]:
            if not m.existJointName(jn):
                raise ViewError(src, f"joint '{jn}' of the robot model is not in its URDF")
            self.controlled.append(m.getJointId(jn))
        for jn, v in spec.get("locked", []):
            if m.existJointName(jn):
                self._set(self.q0, m.getJointId(jn), v)
        ee = spec["ee_frame"]
        self.ee_frame = m.getFrameId(ee, pin.BODY) if m.existFrame(ee, pin.BODY) else (
            m.getFrameId(ee) if m.existFrame(ee) else None)
        if self.ee_frame is None or self.ee_frame >= len(m.frames):
            raise ViewError(src, f"ee frame '{ee}' is not in the URDF")

        root = ET.fromstring(spec["urdf_xml"])
        materials = {}
        for mat in root.findall("material"):
            c = mat.find("color")
            if mat.get("name") and c is not None:
                materials[mat.get("name")] = _floats(c.get("rgba"), 4, (0.7, 0.7, 0.7, 1))
        links = {l.get("name"): l for l in root.findall("link")}
        self.meshes = {}  # key -> Mesh
        self.visuals = []
        drawn = set()
        triangles = 0
        mesh_visuals = []
        for lname, link in links.items():
            fid = self._body_frame(lname)
            if fid is None:
                continue
            f = m.frames[fid]
            T_body_link = _se3(f.placement)
            for vis in link.findall("visual"):
                g = vis.find("geometry")
                if g is None or len(g) == 0:
                    continue
                shape = g[0]
                T = T_body_link @ _origin(vis)
                colour = None
                mat = vis.find("material")
                if mat is not None:
                    c = mat.find("color")
                    colour = (_floats(c.get("rgba"), 4, (0.7, 0.7, 0.7, 1)) if c is not None
                              else materials.get(mat.get("name")))
                v = {"body": int(f.parentJoint), "T": T, "link": lname, "colour": colour}
                if shape.tag == "mesh":
                    uri = shape.get("filename") or ""
                    scale = _floats(shape.get("scale"), 3, (1, 1, 1))
                    try:
                        path = resolve_mesh_uri(uri, spec.get("urdf_path", ""), package_roots)
                        key = f"{path}|{scale}"
                        if key not in self.meshes:
                            mesh = load_mesh(path)
                            mesh.positions = mesh.positions * np.array(scale)
                            self.meshes[key] = mesh
                        mesh = self.meshes[key]
                        triangles += (len(mesh.indices) if mesh.indices is not None
                                      else len(mesh.positions) // 3)
                    except ViewError as e:
                        self.notes.append(f"link {lname}: {e}; drawn as a capsule")
                        continue
                    v.update(kind="mesh", mesh=key)
                    mesh_visuals.append(v)
                elif shape.tag == "box":
                    v.update(kind="box", size=_floats(shape.get("size"), 3, (0.05,) * 3))
                elif shape.tag == "cylinder":
                    v.update(kind="cylinder", radius=_floats(shape.get("radius"), 1, (0.02,))[0],
                             length=_floats(shape.get("length"), 1, (0.05,))[0])
                elif shape.tag == "sphere":
                    v.update(kind="sphere", radius=_floats(shape.get("radius"), 1, (0.02,))[0])
                else:
                    continue
                self.visuals.append(v)
                drawn.add(lname)
        if triangles > MAX_TRIANGLES:
            self.notes.append(f"the meshes have {triangles} triangles, more than "
                              f"{MAX_TRIANGLES}: drawn as capsules")
            self.visuals = [v for v in self.visuals if v["kind"] != "mesh"]
            drawn = {v["link"] for v in self.visuals}
            self.meshes = {}
        self.triangles = sum((len(x.indices) if x.indices is not None else len(x.positions) // 3)
                             for x in self.meshes.values())
        # Capsules: from each link without a visual to each child link's origin.
        segments = []
        for j in root.findall("joint"):
            par, chi = j.find("parent"), j.find("child")
            if par is None or chi is None or par.get("link") in drawn:
                continue
            pf = self._body_frame(par.get("link"))
            if pf is None:
                continue
            Tp = _se3(m.frames[pf].placement)
            b = (Tp @ _origin(j))[:3, 3]
            a = Tp[:3, 3]
            if np.linalg.norm(b - a) > 1e-4:
                segments.append((int(m.frames[pf].parentJoint), a, b))
        total = sum(np.linalg.norm(b - a) for _, a, b in segments)
        self.capsule_radius = float(np.clip(0.03 * total, 0.008, 0.04)) if segments else 0.03
        for body, a, b in segments:
            self.visuals.append({"body": body, "T": np.eye(4), "kind": "capsule", "a": a,
                                 "b": b, "radius": self.capsule_radius, "link": None,
                                 "colour": None})
        # Joint rings: at each controlled joint's origin, about its axis.
        joints = {j.get("name"): j for j in root.findall("joint")}
        ring = self.capsule_radius * 1.5 if segments else 0.06
        self.markers = []
        for jn, jid in zip(spec["joint_names"], self.controlled):
            axis = np.array(_floats(joints[jn].find("axis").get("xyz") if joints.get(jn) is not
                                    None and joints[jn].find("axis") is not None else None, 3,
                                    (1, 0, 0)))
            axis = axis / (np.linalg.norm(axis) or 1.0)
            self.markers.append({"body": int(jid), "axis": axis.tolist(), "radius": ring,
                                 "joint": jn})
        self.bodies = sorted({v["body"] for v in self.visuals} | {mk["body"]
                                                                     for mk in self.markers})

    def _body_frame(self, link: str):
        import pinocchio as pin

        if link and self.model.existFrame(link, pin.BODY):
            return self.model.getFrameId(link, pin.BODY)
        return None

    def _set(self, q, jid, value):
        j = self.model.joints[jid]
        if j.nq == 1:
            q[j.idx_q] = value
        elif j.nq == 2:  # continuous joint: (cos, sin)
            q[j.idx_q], q[j.idx_q + 1] = math.cos(value), math.sin(value)

    def poses(self, q_log: np.ndarray):
        """Per step: every body's world position (steps x bodies x 3, m) and
        quaternion (steps x bodies x 4, [x, y, z, w]), and the ee position
        (steps x 3)."""
        import pinocchio as pin

        m, d = self.model, self.data
        n = len(q_log)
        P = np.empty((n, len(self.bodies), 3))
        R = np.empty((n, len(self.bodies), 3, 3))
        ee = np.empty((n, 3))
        q = self.q0.copy()
        for k in range(n):
            for jid, v in zip(self.controlled, q_log[k]):
                self._set(q, jid, v)
            pin.forwardKinematics(m, d, q)
            for b, jid in enumerate(self.bodies):
                M = d.oMi[jid]
                P[k, b] = M.translation
                R[k, b] = M.rotation
            ee[k] = pin.updateFramePlacement(m, d, self.ee_frame).translation
        Q = np.stack([_quats(R[:, b]) for b in range(len(self.bodies))], axis=1) if n else \
            np.empty((0, len(self.bodies), 4))
        return P, Q, ee


# ------------------------------------------------------------------------- page


class _Blob:
    """The page's binary arrays, concatenated (each aligned to 8 bytes),
    gzip-compressed and base64-encoded into one script element."""

    def __init__(self):
        self.parts, self.size = [], 0

    def add(self, a, dtype) -> list:
        a = np.ascontiguousarray(np.asarray(a, dtype=dtype))
        raw = a.tobytes()
        ref = [np.dtype(dtype).name, self.size, int(a.size)]
        self.parts.append(raw)
        pad = (-len(raw)) % 8
        if pad:
            self.parts.append(b"\0" * pad)
        self.size += len(raw) + pad
        return ref

    def encoded(self) -> str:
        raw = b"".join(self.parts)
        return base64.b64encode(gzip.compress(raw, compresslevel=9, mtime=0)).decode("ascii")


def _encode_mesh(blob: _Blob, mesh: Mesh) -> dict:
    lo, hi = mesh.positions.min(axis=0), mesh.positions.max(axis=0)
    span = np.where(hi - lo > 0, hi - lo, 1.0)
    qpos = np.round((mesh.positions - lo) / span * 65535.0)
    out = {"lo": lo.tolist(), "span": span.tolist(), "pos": blob.add(qpos, np.uint16),
           "groups": [[g[0], g[1], g[2]] for g in mesh.groups]}
    if mesh.indices is not None:
        dt = np.uint16 if len(mesh.positions) <= 65535 else np.uint32
        out["idx"] = blob.add(mesh.indices.reshape(-1), dt)
    return out


def _colour(controller: str, i: int) -> str:
    return CONTROLLER_COLOURS.get(controller, EXTRA_COLOURS[i % len(EXTRA_COLOURS)])


def _events(run: RunData, phases: list) -> list:
    """Timeline marks: runs of fallback / rejected steps ([t0, t1, kind,
    count]) and phase changes ([t, t, "phase", name])."""
    ev = []
    for code, kind in ((1, "fallback"), (2, "rejected_state")):
        hit = np.flatnonzero(run.status // 100 == code)
        if hit.size:
            breaks = np.flatnonzero(np.diff(hit) > 1)
            starts = np.concatenate([[0], breaks + 1])
            ends = np.concatenate([breaks, [hit.size - 1]])
            for s, e in zip(starts, ends):
                ev.append([float(run.t[hit[s]]), float(run.t[hit[e]]), kind, int(e - s + 1)])
    change = np.flatnonzero(np.diff(run.phase) != 0) + 1
    for k in change:
        ph = int(run.phase[k])
        name = phases[ph] if 0 <= ph < len(phases) else str(ph)
        ev.append([float(run.t[k]), float(run.t[k]), "phase", name])
    return sorted(ev, key=lambda e: e[0])


def _frames(n: int) -> np.ndarray:
    stride = max(1, math.ceil(n / MAX_FRAMES))
    idx = np.arange(0, n, stride)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    return idx


def build_page_data(vs: ViewSet, scene: RobotScene) -> tuple:
    """The page's metadata (JSON-able) and its binary blob."""
    blob = _Blob()
    meshes = {}
    mesh_ids = {}
    for key, mesh in scene.meshes.items():
        mesh_ids[key] = f"m{len(mesh_ids)}"
        meshes[mesh_ids[key]] = _encode_mesh(blob, mesh)
    visuals = []
    for v in scene.visuals:
        e = {"body": scene.bodies.index(v["body"]), "kind": v["kind"],
             "p": v["T"][:3, 3].tolist(), "q": _quat(v["T"][:3, :3]),
             "colour": v.get("colour")}
        if v["kind"] == "mesh":
            e["mesh"] = mesh_ids[v["mesh"]]
        elif v["kind"] == "box":
            e["size"] = v["size"]
        elif v["kind"] in ("cylinder", "sphere"):
            e["radius"] = v["radius"]
            if v["kind"] == "cylinder":
                e["length"] = v["length"]
        elif v["kind"] == "capsule":
            e.update(a=np.asarray(v["a"]).tolist(), b=np.asarray(v["b"]).tolist(),
                     radius=v["radius"])
        visuals.append(e)
    markers = [{"body": scene.bodies.index(mk["body"]), "axis": mk["axis"],
                "radius": mk["radius"], "joint": mk["joint"]} for mk in scene.markers]
    runs, warnings, lo, hi = [], [], None, None
    for i, run in enumerate(vs.runs):
        dof = run.q.shape[1]
        if dof != len(scene.controlled):
            raise ViewError(run.dir / "summary.json",
                            f"the run has {dof} joints, robot '{scene.name}' of "
                            f"{scene.spec.get('source') or 'the manifest'} has "
                            f"{len(scene.controlled)}")
        fr = _frames(len(run.t))
        P, Q, ee = scene.poses(run.q[fr])
        fk_err = float(np.max(np.linalg.norm(ee - run.p[fr], axis=1))) if len(fr) else 0.0
        if run.summary.get("_dropped"):
            vs.notes.append(f"{run.controller}: the plant diverged; the last "
                            f"{run.summary['_dropped']} logged step(s) are not finite and are "
                            "not shown")
        if fk_err > FK_WARN_M:
            warnings.append(f"{run.controller}: the robot file's kinematics put the end effector "
                            f"up to {fk_err * 1000:.1f} mm from the logged position: the robot "
                            f"file may not describe the logged arm")
        # Worst status of the steps each frame stands for.
        worst = np.maximum.reduceat(run.status, fr)
        phases = [str(p.get("name", k)) if isinstance(p, dict) else str(k)
                  for k, p in enumerate(run.summary.get("phases") or [])]
        pts = np.concatenate([P.reshape(-1, 3), run.p, run.pref])
        lo = pts.min(axis=0) if lo is None else np.minimum(lo, pts.min(axis=0))
        hi = pts.max(axis=0) if hi is None else np.maximum(hi, pts.max(axis=0))
        eo = run.eo[fr] if run.eo is not None else None
        reasons = run.summary.get("fallback_reasons")
        reasons = {str(k): v for k, v in reasons.items() if isinstance(v, int)} if isinstance(
            reasons, dict) else {}
        completed = run.summary.get("completed")
        fallbacks = run.summary.get("fallbacks")
        runs.append({
            "controller": run.controller, "colour": _colour(run.controller, i),
            "dir": str(run.dir), "steps": int(len(run.t)), "frames": int(len(fr)),
            "t_end": float(run.t[-1]),
            "completed": completed if isinstance(completed, bool) else None,
            "fallbacks": fallbacks if isinstance(fallbacks, int) else None,
            "fallback_reasons": reasons,
            "phases": phases, "events": _events(run, phases), "fk_error_m": fk_err,
            "q_min": [x if math.isfinite(x) else None for x in run.summary["_q_min"]],
            "q_max": [x if math.isfinite(x) else None for x in run.summary["_q_max"]],
            "t": blob.add(run.t[fr], np.float64),
            "pos": blob.add(P, np.float32), "quat": blob.add(Q, np.float32),
            "q": blob.add(run.q[fr], np.float32),
            "path": blob.add(run.p[fr], np.float32), "ref": blob.add(run.pref[fr], np.float32),
            "ep": blob.add(run.ep[fr] * 1000.0, np.float32),
            "eo": blob.add(eo * 180.0 / math.pi, np.float32) if eo is not None else None,
            "status": blob.add(worst, np.uint16),
            "phase": blob.add(run.phase[fr], np.uint16),
            "held": blob.add(run.held[fr], np.uint8) if run.held is not None else None,
        })
    meta = {
        "robot": vs.robot, "task": vs.task, "robot_file": scene.spec.get("source", ""),
        "dof": len(scene.controlled), "joint_names": scene.spec["joint_names"],
        "bodies": len(scene.bodies), "meshes": meshes, "visuals": visuals,
        "markers": markers, "runs": runs, "arm_colour": ARM_COLOUR,
        "mesh_colour": MESH_COLOUR, "bounds": [lo.tolist(), hi.tolist()],
        "notes": vs.notes + scene.notes, "warnings": warnings, "triangles": scene.triangles,
        "status_names": STATUS_NAMES, "reason_names": REASON_NAMES,
        "deadline_names": DEADLINE_NAMES,
    }
    return meta, blob


def _meshcat_js() -> tuple[str, str]:
    """MeshCat's bundled viewer (three.js inside) and its licence notices."""
    import importlib.util

    # Found, not imported: the package's Python side (a ZeroMQ server,
    # IPython) is not needed for its viewer's files.
    spec = importlib.util.find_spec("meshcat")
    if spec is None or not spec.submodule_search_locations:
        raise ViewError("meshcat", "the meshcat package is not installed (requirements.txt)")
    base = Path(list(spec.submodule_search_locations)[0]).resolve() / "viewer"
    js = (base / "dist" / "main.min.js").read_text(encoding="utf-8")
    notice = (base / "LICENSE").read_text(encoding="utf-8")
    third = base / "dist" / "main.min.js.LICENSE.txt"
    if third.is_file():
        notice += "\n" + third.read_text(encoding="utf-8")
    return js, notice


def _script_safe(text: str) -> str:
    """Text that cannot end the <script> element it is put in."""
    return text.replace("</", "<\\/").replace("<!--", "<\\!--")


def render_html(meta: dict, blob: _Blob) -> str:
    from . import _viewer_page as page  # noqa: PLC0415 (the page's CSS and JS)

    js, notice = _meshcat_js()
    title = f"hmpc replay: {meta['robot']} on {meta['task']}"
    esc = lambda s: (s.replace("&", "&amp;").replace("<", "&lt;")  # noqa: E731
                     .replace(">", "&gt;").replace('"', "&quot;"))
    return "".join([
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n",
        f"<title>{esc(title)}</title>\n",
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n",
        f"<style>{page.CSS}</style>\n</head>\n<body>\n",
        page.BODY,
        "\n<!-- MeshCat viewer (meshcat on PyPI, viewer/dist/main.min.js), licences:\n",
        notice.replace("--", "- -"), "\n-->\n",
        f"<script>{_script_safe(js)}</script>\n",
        "<script id=\"hmpc-meta\" type=\"application/json\">",
        _script_safe(json.dumps(meta, separators=(",", ":"), allow_nan=False)), "</script>\n",
        "<script id=\"hmpc-bin\" type=\"application/octet-stream\">", blob.encoded(),
        "</script>\n",
        f"<script>{_script_safe(page.JS)}</script>\n</body>\n</html>\n",
    ])


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp.{os.getpid()}")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def find_robot(robots: list, name: str, where) -> dict:
    for r in robots:
        if r.get("name") == name:
            return r
    files = ", ".join(r.get("source") or r.get("name", "?") for r in robots) or "none"
    raise ViewError(where, f"robot '{name}': no robot file of that name (looked at: {files}); "
                           "give it with --robot-file FILE")


def write_view(run_dir, robots: list, out=None, robot: str | None = None,
               package_roots=None) -> list:
    """Writes the replay page of a run directory, or of one robot of a compare
    directory, to `out` (default DIR/view.html, DIR/view_<robot>.html);
    returns [(path, meta)]. Raises ViewError before writing anything. A
    compare directory of several robots needs `robot` when `out` is given;
    without both it gets one page per robot (write_views), and the first
    robot that cannot be replayed raises its ViewError after the others'
    pages are written."""
    root = Path(run_dir)
    roots = default_package_roots() if package_roots is None else list(package_roots)
    if robot is None and root.is_dir() and len(names := compare_robots(root)) > 1:
        if out is not None:
            raise ViewError(root, f"holds runs of {len(names)} robots ({', '.join(names)}): "
                                  "pick one with --robot NAME, or leave out --out for one page "
                                  "each")
        pages, errors = write_views(root, robots, roots)
        if errors:
            raise errors[0]
        return pages
    vs = load_view_set(root, robot)
    spec = find_robot(robots, vs.robot, vs.runs[0].dir / "summary.json")
    meta, blob = build_page_data(vs, RobotScene(spec, roots))
    single = len(vs.runs) == 1 and vs.runs[0].dir == root
    target = Path(out) if out is not None else root / view_file_name(
        None if single else vs.robot)
    _atomic_write(target, render_html(meta, blob))
    return [(target, meta)]


def write_views(root, robots: list, package_roots=None) -> tuple:
    """One page per robot of a compare directory, DIR/view_<robot>.html, each
    on its own: a robot whose runs cannot be replayed gets none and its
    ViewError is returned. Returns ([(path, meta)], [ViewError])."""
    root = Path(root)
    roots = default_package_roots() if package_roots is None else list(package_roots)
    pages, errors = [], []
    for name in compare_robots(root):
        try:
            pages += write_view(root, robots, robot=name, package_roots=roots)
        except ViewError as e:
            errors.append(e)
    return pages, errors
