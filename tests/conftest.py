"""Shared fixtures: the paper's Section 6 behaviour and seeded spec populations."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

settings.register_profile("csynth", derandomize=True, deadline=None, max_examples=60,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("csynth")

K_PAPER = np.array([[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]])
C_PAPER = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])


@pytest.fixture
def paper_C():
    return C_PAPER.copy()


@pytest.fixture
def paper_K():
    return K_PAPER.copy()


@pytest.fixture
def second_rename_fails(monkeypatch):
    """``os.replace`` fails (EXDEV, as across file systems) on its second call; the list of the
    destinations it was called with is returned.  ``monkeypatch.undo()`` once the command ran."""
    import errno
    import os

    real = os.replace
    calls = []

    def second_fails(src, dst, *a, **k):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(errno.EXDEV, "Invalid cross-device link")
        return real(src, dst, *a, **k)

    monkeypatch.setattr(os, "replace", second_fails)
    return calls


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist (``make test``: ``--dist loadgroup``), the tests that share a module-scoped
    fixture of their own module (a batch run, the drawn examples, a built wheel …) run on one worker,
    so that the fixture is made once, not once per worker; every other test goes to whichever
    worker is free.  Without xdist nothing changes."""
    if not config.pluginmanager.hasplugin("xdist"):
        return
    for item in items:
        info = getattr(item, "_fixtureinfo", None)
        if info is None:  # doctests
            continue
        module = item.nodeid.split("::")[0]
        for name in info.names_closure:
            defs = info.name2fixturedefs.get(name) or ()
            if any(d.scope != "function" and d.baseid == module and not getattr(d, "_autouse", False)
                   for d in defs):
                item.add_marker(pytest.mark.xdist_group(module))
                break
