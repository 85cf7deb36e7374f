"""Shared fixtures: the paper's Section 6 behaviour and seeded spec populations."""
from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

settings.register_profile("csynth", derandomize=True, deadline=None, max_examples=60,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("csynth")

K_PAPER = np.array([[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]])
C_PAPER = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])


# `make test-latest` runs the suite against the newest release of every dependency (no constraints
# file, CSYNTH_UNPINNED=1): the tests that compare bytes committed with the pinned versions
# (constraints.txt: docs/ diagrams, schemas/*.json) skip there, with this reason printed (-rs).
UNPINNED = os.environ.get("CSYNTH_UNPINNED") == "1"
pinned_bytes = pytest.mark.skipif(UNPINNED, reason="compares bytes committed with the versions pinned in "
                                  "constraints.txt; make test-latest runs the newest releases")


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



# Under pytest-xdist (`make test`: -n auto --dist loadgroup) these modules go to one worker each,
# whole, so that the expensive module-scoped fixture their tests share is made once, not once per
# worker: the batch runs (test_batch: --jobs 1 and 2, with diagrams), the drawn examples and
# seeded cases (test_diagram, test_build_view), the examples' mechanisms whose labels are measured
# (test_label_placement), the wheel built by pip (test_packaging).  Every
# other test is a unit of its own and goes to whichever worker is free.  (xdist's own loadgroup
# reads `xdist_group` marks from the test ids, which pytest 9.2's node ids no longer let it
# change, so the grouping is decided here; test_suite_layout.py checks the list.)
SHARED_FIXTURE_MODULES = frozenset({"tests/test_batch.py", "tests/test_build_view.py", "tests/test_diagram.py",
                                    "tests/test_label_placement.py", "tests/test_packaging.py"})


@pytest.hookimpl(tryfirst=True, optionalhook=True)  # before xdist's own scheduler; a no-op without xdist
def pytest_xdist_make_scheduler(config, log):
    if config.getvalue("dist") != "loadgroup":
        return None
    from xdist.scheduler import LoadScopeScheduling

    class SharedFixtureModules(LoadScopeScheduling):
        def _split_scope(self, nodeid):
            module = nodeid.split("::")[0]
            return module if module in SHARED_FIXTURE_MODULES else nodeid

    return SharedFixtureModules(config, log)
