"""The case file of a tuning on a benchmark's split (docs/tuning.md, "Cases
from the benchmark"): every case of the split in SUMMARY (an `hmpc
benchmark` summary.json) at the speeds the benchmark ran it, its edge and
one ladder step slower (speed 1 for a case without an edge), as `hmpc tune
--cases` reads it. The training split is written under `training:`, the
held-out split under `heldout:` (tune scores it, never chooses with it).
Robot and task paths are written relative to OUT's folder.

The shipped files are looked up in the repository two folders above
SUMMARY's (results/benchmark/ -> the repository), the benchmark's own
(random arms, reach-out tasks) beside SUMMARY.

Usage: tune_cases.py SUMMARY OUT
Exit 2 on a summary without cases or splits or without a training case, or a
file it names that is missing.
"""
import json
import os
import sys
from pathlib import Path


def case_files(summary_path):
    """{"training": [...], "heldout": [...]} of (robot, task, speed), absolute paths."""
    summary_path = Path(summary_path).resolve()
    out_dir = summary_path.parent
    # Paths in summary.json: shipped files relative to the repository the
    # benchmark ran in (the folder above results/), its own under its output.
    repo = out_dir.parent.parent
    s = json.loads(summary_path.read_text())
    if not s.get("cases") or not s.get("splits"):
        raise ValueError(f"{summary_path}: no cases or splits (not an hmpc benchmark summary)")

    def find(rel):
        for base in (out_dir, repo):
            if (base / rel).is_file():
                return base / rel
        raise ValueError(f"{summary_path}: '{rel}' is neither in {out_dir} nor in {repo}")

    task_files = {}
    for split in s["splits"].values():
        for name, f in zip(split["tasks"], split["task_files"]):
            task_files[name] = f
    lists = {"training": [], "heldout": []}
    for c in s["cases"]:
        robot = find(s["arms"][c["arm"]]["file"])
        f = task_files[c["task"]]
        task = find(f) if f else find(f"reach_out/{c['arm']}.yaml")
        for sp in c["speeds"]:
            lists[c["split"]].append((robot, task, 2.0 ** (sp["k"] / 2.0)))
    if not lists["training"]:
        raise ValueError(f"{summary_path}: the training split has no case to tune on")
    return lists


def write(lists, out, source):
    out = Path(out)
    base = out.resolve().parent
    lines = [f"# hmpc tune --cases: the cases of {source} at the speeds the benchmark ran them",
             "# (python/tune_cases.py; docs/tuning.md)."]
    for split in ("training", "heldout"):
        lines.append(f"{split}:" + ("" if lists[split] else " []"))
        for robot, task, speed in lists[split]:
            r, t = os.path.relpath(robot, base), os.path.relpath(task, base)
            lines.append(f"  - {{robot: {json.dumps(r)}, task: {json.dumps(t)}, speed: {speed!r}}}")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".partial")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(out)


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 2
    try:
        lists = case_files(argv[1])
    except (OSError, ValueError, KeyError, json.JSONDecodeError) as e:
        print(f"tune_cases.py: {e}", file=sys.stderr)
        return 2
    write(lists, argv[2], argv[1])
    print(f"wrote {argv[2]}: {len(lists['training'])} training, {len(lists['heldout'])} held-out cases")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
