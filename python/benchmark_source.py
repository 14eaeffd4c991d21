"""`hmpc benchmark --edges FROM`: an earlier benchmark's summary.json read
and checked, and the arms and tasks this build makes from its splits
checked against it, so that figures carried over from it are never mixed
with figures of other arms, tasks, seeds or statistics
(docs/benchmark.md, "Re-running on known edges").

Every refusal is a SourceError whose message names the file and the
field; python/benchmark.py turns it into exit 2 with that one line."""
from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import benchmark_stats as stats
from benchmark_report import METRIC_TITLES, REACH_OUT, RUNNERS, SPLIT_NAMES

# Relative tolerance of a recorded number against this build's: summaries
# before exact homes rounded them to 6 significant digits.
RECORD_RTOL = 1e-5


class SourceError(Exception):
    """FROM cannot be used: the message names the file and the field."""


def file_sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def model_record(info):
    """What an arm's model is, as `hmpc robots` describes it (DoF, limits,
    home, the end effector at home, reach): recorded per arm in
    summary.json and compared by --edges."""
    lim = info["limits"]
    return {"dof": info["dof"], "home": info["home"], "ee_position_home": info["ee_position_home"],
            "reach_m": info["reach_m"],
            "limits": {k: lim[k] for k in ("q_min", "q_max", "v_max", "a_max")}}


# --- reading -----------------------------------------------------------------

def _kind(x, kind):
    if kind is int:
        return isinstance(x, int) and not isinstance(x, bool)
    if kind is float:
        return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
    return isinstance(x, kind)


def _need(x, where, kind, what):
    if not _kind(x, kind):
        raise SourceError(f"{where}: expected {what}")
    return x


def _get(d, key, where, kind, what):
    if not isinstance(d, dict) or key not in d:
        raise SourceError(f"{where}.{key}: missing")
    return _need(d[key], f"{where}.{key}", kind, what)


def _numbers(x, where, n=None):
    _need(x, where, list, "a list of numbers")
    if not all(_kind(v, float) for v in x) or (n is not None and len(x) != n):
        raise SourceError(f"{where}: expected {n if n is not None else 'a list of'} finite numbers")
    return x


def load(text):
    """FROM's summary.json (a folder holding one, or the file), checked for
    every field that --edges reads. Its resolved path is in `_path`, and in
    `_shown` the summary.json as the command line named it (`text`, or
    `text`/summary.json for a folder): the outputs record both, since a
    relative name alone depends on the working folder."""
    p = Path(text)
    f = p / "summary.json" if p.is_dir() else p
    if p.is_dir() and not f.is_file():
        raise SourceError(f"{text}: a folder without a summary.json")
    if not f.is_file():
        raise SourceError(f"{text}: no such benchmark folder or summary.json")
    f = f.resolve()
    try:
        s = json.loads(f.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise SourceError(f"{f}: not a benchmark summary.json: {str(e).splitlines()[0]}")
    if not (isinstance(s, dict) and str(s.get("benchmark", "")).startswith("hmpc benchmark")):
        raise SourceError(f"{f}: not a benchmark summary.json (its 'benchmark' is not "
                          "'hmpc benchmark ...')")
    validate(s, str(f))
    s["_path"] = str(f)
    s["_shown"] = str(p / "summary.json") if p.is_dir() else text
    return s


def validate(s, f):
    """Raise SourceError naming the first field of summary `s` (file `f`)
    that --edges reads and that is missing or of the wrong kind."""
    c = _get(s, "conditions", f, dict, "a mapping")
    seeds = _get(c, "seeds", f"{f}: conditions", int, "an integer")
    if not 1 <= seeds <= 100:
        raise SourceError(f"{f}: conditions.seeds: expected 1..100, got {seeds}")
    st = _get(c, "statistics", f"{f}: conditions", dict, "a mapping")
    _get(st, "resamples", f"{f}: conditions.statistics", int, "an integer")
    ct = _get(c, "controllers", f"{f}: conditions", dict, "a mapping")
    _get(ct, "servo", f"{f}: conditions.controllers", str, "a string")
    settings = _get(ct, "settings", f"{f}: conditions.controllers", dict, "a mapping")
    for r in RUNNERS[:-1]:
        if r not in settings or not (settings[r] is None or isinstance(settings[r], str)):
            raise SourceError(f"{f}: conditions.controllers.settings.{r}: expected a file or null")
    splits = _get(s, "splits", f, dict, "a mapping")
    for name in SPLIT_NAMES:
        w = f"{f}: splits.{name}"
        sp = _get(splits, name, f"{f}: splits", dict, "a mapping")
        robots = _get(sp, "robots", w, list, "a list of robot files")
        if not all(isinstance(r, str) for r in robots):
            raise SourceError(f"{w}.robots: expected a list of robot files")
        rnd = _get(sp, "random", w, dict, "a mapping")
        _get(rnd, "seed", f"{w}.random", int, "an integer")
        _get(rnd, "count", f"{w}.random", int, "an integer")
        tasks = _get(sp, "tasks", w, list, "a list of task names")
        files = _get(sp, "task_files", w, list, "a list of task files")
        if len(tasks) != len(files) or not all(
                (t == REACH_OUT and p is None) or (isinstance(t, str) and isinstance(p, str))
                for t, p in zip(tasks, files)):
            raise SourceError(f"{w}.task_files: expected one file per task (null for {REACH_OUT})")
        _get(sp, "task_sha256", w, list, "a list of the tasks' file hashes")
        _get(sp, "arms", w, list, "a list of arm names")
    arms = _get(s, "arms", f, dict, "a mapping of arms")
    for name, arm in arms.items():
        w = f"{f}: arms.{name}"
        _need(arm, w, dict, "a mapping")
        _get(arm, "split", w, str, "a split name")
        _get(arm, "file_sha256", w, str, "the robot file's hash")
        _get(arm, "model", w, dict, "the arm's model record")
        homes = _get(arm, "seed_homes", w, dict, "a mapping of seed to home")
        for sd in range(1, seeds + 1):
            if str(sd) not in homes:
                raise SourceError(f"{w}.seed_homes: no home of seed {sd}")
            _numbers(homes[str(sd)], f"{w}.seed_homes.{sd}")
    cases = _get(s, "cases", f, list, "a list of cases")
    for i, case in enumerate(cases):
        w = f"{f}: cases[{i}]"
        _need(case, w, dict, "a mapping")
        split = _get(case, "split", w, str, "a split name")
        if split not in SPLIT_NAMES:
            raise SourceError(f"{w}.split: expected {' or '.join(SPLIT_NAMES)}, got '{split}'")
        arm = _get(case, "arm", w, str, "an arm name")
        if arm not in arms:
            raise SourceError(f"{w}.arm: '{arm}' is not in arms")
        _get(case, "task", w, str, "a task name")
        k = case.get("edge_k")
        if k is not None and not (_kind(k, int) and stats.LADDER_MIN <= k <= stats.LADDER_MAX):
            raise SourceError(f"{w}.edge_k: expected null or a ladder step "
                              f"{stats.LADDER_MIN}..{stats.LADDER_MAX}, got {k!r}")
        probes = _get(case, "probes", w, list, "a list of [k, completed]")
        if not all(isinstance(p, list) and len(p) == 2 and _kind(p[0], int)
                   and isinstance(p[1], bool) for p in probes):
            raise SourceError(f"{w}.probes: expected a list of [k, completed]")
        speeds = _get(case, "speeds", w, list, "a list of speeds")
        for j, sp in enumerate(speeds):
            ws = f"{w}.speeds[{j}]"
            _need(sp, ws, dict, "a mapping")
            _get(sp, "k", ws, int, "a ladder step")
            _get(sp, "roles", ws, list, "a list of roles")
            runners = _get(sp, "runners", ws, dict, "a mapping of runners")
            for r in RUNNERS:
                e = _get(runners, r, f"{ws}.runners", dict, "a mapping")
                wr = f"{ws}.runners.{r}"
                _get(e, "completed", wr, int, "an integer")
                _get(e, "runs", wr, int, "an integer")
                _get(e, "seeds", wr, list, "a list of seeds")
                values = _get(e, "values", wr, dict, "a mapping of figures")
                for m in list(METRIC_TITLES) + ["violations", "fallbacks"]:
                    _get(values, m, f"{wr}.values", list, "a list")
                _get(e, "stats", wr, dict, "a mapping of intervals")


def given_splits(s):
    """The splits as FROM's benchmark was given them."""
    out = {}
    for name in SPLIT_NAMES:
        sp = s["splits"][name]
        out[name] = {"robots": list(sp["robots"]), "random": dict(sp["random"]),
                     "tasks": [REACH_OUT if t == REACH_OUT else p
                               for t, p in zip(sp["tasks"], sp["task_files"])]}
    return out


# --- checking this build's arms and tasks against FROM -----------------------

def _close(a, b):
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return abs(a - b) <= RECORD_RTOL * max(1.0, abs(a), abs(b))
    return a == b


def check_inputs(s, arms, split_task_files):
    """This build's arms ({name: {file, info, homes, reach_record}}) and task
    files ({split: [path or None]}) against FROM: the same arms (robot file
    bytes, model, every seed's home, the reach-out task) and the same task
    file bytes."""
    f = s["_path"]
    if set(arms) != set(s["arms"]):
        extra = sorted(set(arms) ^ set(s["arms"]))
        raise SourceError(f"{f}: arms: this build makes {len(arms)} arms from its splits, it "
                          f"records {len(s['arms'])} (differing: {', '.join(extra[:3])})")
    for name, arm in arms.items():
        rec = s["arms"][name]
        w = f"{f}: arms.{name}"
        if file_sha256(arm["file"]) != rec["file_sha256"]:
            raise SourceError(f"{w}: its robot file {arm['file']} changed since")
        if not _close(model_record(arm["info"]), rec["model"]):
            raise SourceError(f"{w}.model: this build's model of the arm differs (DoF, limits, "
                              "home or end effector)")
        for sd, home in arm["homes"].items():
            if not _close(home, rec["seed_homes"][str(sd)]):
                raise SourceError(f"{w}.seed_homes.{sd}: differs from this build's (the home "
                                  "rule changed since)")
        mine, theirs = arm.get("reach_record"), rec.get("reach_out")
        if (mine is None) != (theirs is None) or (mine is not None and not _close(mine, theirs)):
            raise SourceError(f"{w}.reach_out: this build's reach-out task differs")
    for split, files in split_task_files.items():
        recorded = s["splits"][split]["task_sha256"]
        names = s["splits"][split]["tasks"]
        if len(recorded) != len(files):
            raise SourceError(f"{f}: splits.{split}.task_sha256: expected one per task")
        for name, path, sha in zip(names, files, recorded):
            if path is not None and file_sha256(path) != sha:
                raise SourceError(f"{f}: splits.{split}: the task '{name}' ({path}) changed since")


def case_records(s, cases, speed_roles):
    """FROM's record of each case of `cases`, in that order; each must have
    the speeds of its edge (speed_roles(edge_k))."""
    f = s["_path"]
    by_key = {(c["split"], c["arm"], c["task"]): c for c in s["cases"]}
    out = []
    for c in cases:
        rec = by_key.get((c["split"], c["arm"], c["task"]))
        if rec is None:
            raise SourceError(f"{f}: cases: has no case {c['split']} {c['arm']} {c['task']}")
        ks = sorted(sp["k"] for sp in rec["speeds"])
        if ks != sorted(speed_roles(rec["edge_k"])):
            raise SourceError(f"{f}: cases: {c['arm']} {c['task']}: its speeds {ks} are not its "
                              f"edge's ({rec['edge_k']}) and one step slower")
        out.append(rec)
    if len(by_key) != len(cases):
        raise SourceError(f"{f}: cases: has {len(by_key)} cases, its splits make {len(cases)}")
    return out
