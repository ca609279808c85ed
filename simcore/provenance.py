"""Provenance stored with every output: simcore version, git commit, UTC date, command line,
and the run id: a random uuid4 hex naming this run, written into its HDF5, MCAP and Rerun
files alike (HDF5 root attribute `run_id`, MCAP `provenance` metadata, Rerun recording id) so
that files of different runs left side by side (e.g. by a kill between renames) can be told apart."""

from __future__ import annotations

import datetime as _dt
import functools
import subprocess
import sys
import uuid
from pathlib import Path

from simcore import __version__


@functools.lru_cache(maxsize=1)
def git_commit() -> str:
    """The commit of the simcore checkout (with '-dirty' if modified), or 'unknown'; asked of
    git once per process (what this process imported: `git describe --dirty` scans the
    checkout, several ms a run)."""
    root = Path(__file__).resolve().parent.parent
    try:
        out = subprocess.run(["git", "-C", str(root), "describe", "--always", "--dirty", "--abbrev=40"],
                             capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else "unknown"


def new_run_id() -> str:
    return uuid.uuid4().hex


def provenance() -> dict[str, str]:
    return {
        "run_id": new_run_id(),
        "simcore_version": __version__,
        "git_commit": git_commit(),
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "command_line": " ".join(sys.argv),
    }
