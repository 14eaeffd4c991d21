"""make results-doc on the committed result files regenerates
docs/results.md and the generated parts of docs/benchmark.md,
tuning.md, performance.md and plant.md with no
difference: the docs' figures are the files', not typed."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_results_doc_regenerates_the_committed_docs(tmp_path):
    bench = tmp_path / "benchmark.md"
    bench.write_text((ROOT / "docs" / "benchmark.md").read_text())
    tuning = tmp_path / "tuning.md"
    tuning.write_text((ROOT / "docs" / "tuning.md").read_text())
    perf = tmp_path / "performance.md"
    perf.write_text((ROOT / "docs" / "performance.md").read_text())
    plant = tmp_path / "plant.md"
    plant.write_text((ROOT / "docs" / "plant.md").read_text())
    res = tmp_path / "results.md"
    p = subprocess.run([sys.executable, str(ROOT / "python" / "results_doc.py"),
                        "--results", str(ROOT / "results"), "--results-md", str(res),
                        "--benchmark-md", str(bench), "--tuning-md", str(tuning),
                        "--performance-md", str(perf), "--plant-md", str(plant)],
                       capture_output=True, text=True, timeout=100)
    assert p.returncode == 0, p.stderr
    for got, committed in ((res, ROOT / "docs" / "results.md"), (bench, ROOT / "docs" / "benchmark.md"),
                           (tuning, ROOT / "docs" / "tuning.md"),
                           (perf, ROOT / "docs" / "performance.md"),
                           (plant, ROOT / "docs" / "plant.md")):
        assert got.read_text() == committed.read_text(), (
            f"{committed.relative_to(ROOT)} differs from what `make results-doc` makes of results/: "
            "run make results-doc and commit both")


def test_the_doc_s_sources_are_tracked_by_git():
    # A clean clone has them: each file results_doc reads is committed.
    p = subprocess.run(["git", "-C", str(ROOT), "ls-files", "results"], capture_output=True, text=True)
    if p.returncode != 0:
        return  # not a git checkout (an installed copy)
    tracked = set(p.stdout.split())
    for f in ["results/machine.json", "results/compare/summary.json",
              "results/benchmark/summary.json", "results/benchmark_quick/summary.json",
              "results/tune/hmpc/tune.json", "results/tune/mpc/tune.json", "results/tune/hqp/tune.json",
              "results/perf/round2_D.json", "results/perf/round2_D_planner_off.json",
              "results/servo/ideal/summary.json", "results/servo/module/summary.json"]:
        assert f in tracked, f"{f} is not committed"
    assert any(f.startswith("results/robots/") and f.endswith(".json") for f in tracked)


def test_an_edges_folder_that_is_not_an_edges_run_is_named_not_shown(tmp_path):
    import shutil
    sys.path.insert(0, str(ROOT / "python"))
    import results_doc
    (tmp_path / "edges" / "plain").mkdir(parents=True)
    shutil.copy(ROOT / "results/benchmark/summary.json", tmp_path / "edges/plain/summary.json")
    text = "\n".join(results_doc.edge_variants_section(tmp_path))
    assert "results/edges/plain/summary.json is not an `hmpc benchmark --edges` output" in text
    assert "| hmpc |" not in text
    assert results_doc.edge_variants_section(tmp_path / "nothing") == []
