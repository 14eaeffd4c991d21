"""hmpc.view(): the replay page from Python is the CLI's, byte for byte
(the same robot manifest from the bindings as apps/cmd_view.cpp writes from
hmpc::RobotModel), and a corrupt run directory raises ViewError naming the
file (docs/viewer.md)."""

import subprocess

import pytest


@pytest.fixture(scope="module")
def panda_run(tmp_path_factory, cli, root):
    out = tmp_path_factory.mktemp("view") / "panda"
    subprocess.run([cli, "run", "--robot", "robots/panda.yaml", "--task", "tasks/square.yaml",
                    "--out", str(out)], cwd=root, check=True, capture_output=True)
    return out


def test_view_from_python_is_the_cli_page(panda_run, cli, root, monkeypatch):
    import hmpc

    monkeypatch.chdir(root)
    a, b = panda_run.parent / "cli.html", panda_run.parent / "py.html"
    subprocess.run([cli, "view", str(panda_run), "--out", str(a)], cwd=root, check=True,
                   capture_output=True)
    assert hmpc.view(panda_run, out=b) == [b]
    assert a.read_bytes() == b.read_bytes()
    # Given the robot file, the same page again.
    c = panda_run.parent / "given.html"
    hmpc.view(panda_run, out=c, robot_files=["robots/panda.yaml"])
    assert c.read_bytes() == a.read_bytes()


def test_view_of_a_corrupt_run_raises_naming_the_file(panda_run, monkeypatch, root):
    import shutil

    import hmpc
    from hmpc import viewer

    monkeypatch.chdir(root)
    bad = panda_run.parent / "bad"
    shutil.copytree(panda_run, bad)
    (bad / "summary.json").write_text('{"robot": "panda", "contr')
    with pytest.raises(viewer.ViewError) as e:
        hmpc.view(bad)
    assert str(e.value).startswith(f"{bad / 'summary.json'}: is not valid JSON")
    assert isinstance(e.value, ValueError)
    assert not (bad / "view.html").exists()
