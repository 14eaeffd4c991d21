"""An output folder written whole or not at all, for the scripts that fill
one from many runs (benchmark.py, design.py).

The outputs are made in a staging folder beside `out`, named
`.NAME.partial-HOST-PID-XXXXXXXX` (staging_prefix and mkdtemp's random
part), and moved into `out` once finished (commit). A run killed by
SIGKILL, which no handler sees, leaves its staging folder behind; the next
run into the same `out` removes it (remove_stale_staging) once its owner
is gone."""
from __future__ import annotations

import os
import re
import shutil
import signal
import socket


def staging_prefix(out):
    """The staging folder's name up to mkdtemp's random part:
    `.NAME.partial-HOST-PID-`, so a later run can tell whose it is."""
    return f".{out.name}.partial-{socket.gethostname()}-{os.getpid()}-"


def owner_alive(pid, folder):
    """Whether process `pid` of this host can be the one that made `folder`:
    it exists (not a zombie) and started before the folder last changed (the
    owner made the folder after it started; a later process is a reused pid)."""
    import psutil
    if pid == os.getpid():
        return True
    try:
        proc = psutil.Process(pid)
        if proc.status() == psutil.STATUS_ZOMBIE:
            return False
        started = proc.create_time()
    except psutil.NoSuchProcess:
        return False
    except psutil.Error:
        return True   # cannot tell: keep it
    st = folder.stat()
    return started <= min(st.st_mtime, st.st_ctime) + 1.0


def remove_stale_staging(out, log, what):
    """Remove the staging folders of earlier runs into `out` whose owner is
    gone: `.NAME.partial-HOST-PID-*` beside `out` with HOST this host and no
    live process PID that predates the folder. Folders of other hosts (a
    shared file system), of live runs, and names of another form are left
    alone. Each removal is logged as `PROG: removed ...` with
    what = (PROG, the run's noun). Returns the folders removed."""
    prog, noun = what
    host = socket.gethostname()
    head = f".{out.name}.partial-"
    pattern = re.compile(re.escape(head) + r"(?P<host>.+)-(?P<pid>\d+)-[a-z0-9_]{8}")
    removed = []
    for p in sorted(out.parent.iterdir()):
        m = pattern.fullmatch(p.name) if p.name.startswith(head) else None
        if not m or m["host"] != host or p.is_symlink() or not p.is_dir():
            continue
        if owner_alive(int(m["pid"]), p):
            continue
        shutil.rmtree(p, ignore_errors=True)
        if not p.exists():
            removed.append(p)
            log(f"{prog}: removed {p}, the staging folder of a {noun} that was killed "
                f"(process {m['pid']} is gone)")
    return removed


def commit(staging, out, signals):
    """Move the finished outputs from `staging` into `out` (created if
    missing), each replacing what had its name; `signals` wait meanwhile."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, set(signals))
    try:
        out.mkdir(parents=True, exist_ok=True)
        for entry in sorted(staging.iterdir()):
            target = out / entry.name
            if target.is_dir() and not target.is_symlink():
                shutil.rmtree(target)
            elif target.exists() or target.is_symlink():
                target.unlink()
            os.replace(entry, target)
        staging.rmdir()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
