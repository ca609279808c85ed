"""Shared fixtures: a synthetic scenario on disk, loaded and compiled."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

import simcore

sys.path.insert(0, str(Path(__file__).parent))

from builders import scenario_dict, vehicle_dict, write_case  # noqa: E402



@pytest.fixture
def make_scenario(tmp_path):
    """make_scenario(edit_vehicle=None, edit_scenario=None) -> loaded Scenario.

    The edit functions receive the dicts of tests/builders.py and change them in place.
    """
    counter = iter(range(1000))

    def make(edit_vehicle=None, edit_scenario=None):
        v, s = vehicle_dict(), scenario_dict()
        if edit_vehicle:
            edit_vehicle(v)
        if edit_scenario:
            edit_scenario(s)
        d = tmp_path / f"case{next(counter)}"
        d.mkdir()
        return simcore.load(write_case(d, v, s))

    return make


_SESSION_KERNELS = os.environ.get("SIMCORE_KERNELS")


def _generic_unless_marked(node, monkeypatch) -> None:
    """Tests run the generic RK4 kernels unless marked `generated_kernels`: the generated ones
    (simcore/integrate/generated.py) equal them bit for bit (tests/test_generated.py), and each
    model pattern they meet would cost a compilation of several seconds. A marked test runs
    with the choice the session was started with (unset: "auto")."""
    if node.get_closest_marker("generated_kernels") is None:
        monkeypatch.setenv("SIMCORE_KERNELS", "generic")
    elif _SESSION_KERNELS is None:
        monkeypatch.delenv("SIMCORE_KERNELS", raising=False)
    else:
        monkeypatch.setenv("SIMCORE_KERNELS", _SESSION_KERNELS)


@pytest.fixture(scope="module", autouse=True)
def _module_kernel_choice(request):
    """The kernel choice of the module's marker for its module-scoped fixtures, which are set up
    before any test's own fixtures (a study run in one would otherwise compile the generated
    kernels of every case it meets)."""
    with pytest.MonkeyPatch.context() as mp:
        _generic_unless_marked(request.node, mp)
        yield


@pytest.fixture(autouse=True)
def _kernel_choice(request, monkeypatch):
    """The kernel choice of the test's own marker (module or function)."""
    _generic_unless_marked(request.node, monkeypatch)
