"""Keep Numba's on-disk cache consistent across the kernel's modules.

Numba's `cache=True` checks only the timestamp of the file that defines a function, so
an edited callee in another module (equations.py called from rk4.py, constants in
layout.py) would leave a stale compiled caller in the cache. `ensure_consistent()` hashes
every kernel source file and purges the cached kernels when the hash changes.

Nothing happens at import: the Python entries to the kernels (integrate/run.py
`simulate`, model/system.py `refined_grid`, `build_system`, `frozen_system`; analysis/linear.py
goes through them) call `ensure_consistent_once()` before their
first kernel call, which is before Numba reads its cache (it does so when a kernel is
first called); the cost is reading a few files, once per process.
"""

from __future__ import annotations

import hashlib
import threading
from pathlib import Path

_ROOT = Path(__file__).resolve().parent
KERNEL_SOURCES = ("model/layout.py", "model/equations.py", "model/system.py", "integrate/common.py",
                  "integrate/rk4.py", "integrate/dopri5.py", "integrate/peaks.py", "integrate/lanes.py",
                  "integrate/generated.py", "integrate/generated_lanes.py")
"""Every module with Numba kernels or constants they fold, relative to the package."""
CACHE_DIRS = ("model", "integrate")
"""Packages whose __pycache__ holds the kernels' Numba cache files (*.nbi, *.nbc)."""
STAMP = "integrate/__pycache__/kernel_sources.sha256"

_lock = threading.Lock()
_checked = False


def _digest(root: Path) -> str:
    h = hashlib.sha256()
    for rel in KERNEL_SOURCES:
        p = root / rel
        if p.exists():  # tests/test_defects.py checks that every listed file exists
            h.update(rel.encode())
            h.update(p.read_bytes())
    return h.hexdigest()


_digests: dict[Path, str] = {}


def sources_digest(root: Path = _ROOT) -> str:
    """The hash of the kernel sources (hex), computed once per process: the generated
    kernels (integrate/generated.py) are named by it."""
    if root not in _digests:
        _digests[root] = _digest(root)
    return _digests[root]


def ensure_consistent(root: Path = _ROOT) -> bool:
    """Purge the kernels' Numba cache files under package directory `root` if the kernel
    sources changed since the stamp was written; True if it purged."""
    stamp = root / STAMP
    digest = _digest(root)
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass
    for sub in CACHE_DIRS:
        for f in (root / sub / "__pycache__").glob("*.nb[ic]"):
            try:
                f.unlink()
            except OSError:
                pass
    try:
        stamp.parent.mkdir(parents=True, exist_ok=True)
        stamp.write_text(digest)
    except OSError:  # read-only install: Numba falls back to its own checks
        pass
    return True


def ensure_consistent_once() -> None:
    """`ensure_consistent()` on the first call in this process (thread-safe); later calls do nothing."""
    global _checked
    if _checked:
        return
    with _lock:
        if not _checked:
            ensure_consistent()
            _checked = True
