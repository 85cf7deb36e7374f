"""The engine computes what it writes with elementwise arithmetic only.

numpy's ``@``/matmul, ``dot``, ``linalg`` (``inv``, ``solve``, ``cholesky``, ``qr``, ``eigvalsh``,
``det`` …) run BLAS/LAPACK kernels that OpenBLAS picks by CPU at run time, and numpy's wheel ships
SIMD kernels of ``sin``, ``cos``, ``arctan2`` … whose last bits differ between CPUs.  A mechanism
file or report computed with them changes with the runner.  This test reads the engine's source
and fails on any such call outside the few places listed below, each with its reason; the
functions of ``compliance_synth.numerics.linalg3`` that replace them are checked against numpy here too.
"""
from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from compliance_synth.numerics import linalg3

ENGINE = Path(__file__).resolve().parent.parent / "compliance_synth"

BANNED_NUMPY = {"dot", "vdot", "matmul", "inner", "outer_product", "tensordot", "sin", "cos", "tan",
                "arcsin", "arccos", "arctan", "arctan2", "sinh", "cosh", "tanh", "exp", "expm1", "log",
                "log1p", "log2", "log10", "power", "degrees", "radians", "deg2rad", "rad2deg"}
BANNED_MATH = {"sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "log", "log10", "log2",
               "radians", "degrees"}

# (module, function): why a banned call is allowed there; the module is dotted below compliance_synth/.
ALLOWED: dict = {}


def _banned_calls(path: Path):
    """``(function, line, what)`` for every banned use in one module."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = []

    def visit(node, where):
        for child in ast.iter_child_nodes(node):
            name = where
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                name = child.name
            if isinstance(child, ast.BinOp) and isinstance(child.op, ast.MatMult):
                found.append((name, child.lineno, "@"))
            if isinstance(child, ast.Attribute):
                base = child.value
                if isinstance(base, ast.Name) and base.id == "np" and child.attr in BANNED_NUMPY | {"linalg"}:
                    found.append((name, child.lineno, f"np.{child.attr}"))
                if isinstance(base, ast.Name) and base.id == "math" and child.attr in BANNED_MATH:
                    found.append((name, child.lineno, f"math.{child.attr}"))
                if child.attr == "dot" and not (isinstance(base, ast.Name) and base.id == "np"):
                    found.append((name, child.lineno, ".dot"))
            visit(child, name)

    visit(tree, "<module>")
    return found


def _modules():
    """``(dotted name below compliance_synth, path)`` of every module of the engine, packages included."""
    for path in sorted(ENGINE.rglob("*.py")):
        parts = path.relative_to(ENGINE).with_suffix("").parts
        yield ".".join(parts[:-1] if parts[-1] == "__init__" else parts), path


def test_the_engine_calls_no_cpu_dependent_kernel():
    offending = []
    for module, path in _modules():
        for function, line, what in _banned_calls(path):
            if (module, function) not in ALLOWED:
                offending.append(f"{path.relative_to(ENGINE)}:{line} {function}: {what}")
    assert offending == [], "\n".join(offending)


def test_the_guard_can_fail(tmp_path):
    """Control: the scanner sees each kind of banned call."""
    src = tmp_path / "m.py"
    src.write_text("import numpy as np, math\n"
                   "def f(a, b):\n    return a @ b, np.linalg.inv(a), np.dot(a, b), a.dot(b), np.arctan2(a, b), "
                   "math.cos(a)\n")
    assert sorted(w for _, _, w in _banned_calls(src)) == sorted(
        ["@", "np.linalg", "np.dot", ".dot", "np.arctan2", "math.cos"])


def test_the_allow_list_is_current():
    """Every allowed place still exists and still needs its exemption."""
    used = {(m, f) for m, p in _modules() for f, _, _ in _banned_calls(p)}
    assert set(ALLOWED) <= used, set(ALLOWED) - used


@pytest.mark.parametrize("shape", [(), (4,), (2, 3)])
def test_linalg3_agrees_with_numpy(shape):
    rng = np.random.default_rng(len(shape))
    A = rng.normal(size=shape + (3, 3))
    B = rng.normal(size=shape + (3, 3))
    x = rng.normal(size=shape + (3,))
    P = A @ np.swapaxes(A, -1, -2) + 0.1 * np.eye(3)
    assert np.allclose(linalg3.matmul(A, B), A @ B, rtol=0, atol=1e-14)
    assert np.allclose(linalg3.matvec(A, x), (A @ x[..., None])[..., 0], rtol=0, atol=1e-14)
    assert np.allclose(linalg3.dot(x, x), np.sum(x * x, axis=-1), rtol=1e-15)
    assert np.allclose(linalg3.det3(A), np.linalg.det(A), rtol=1e-12, atol=1e-14)
    assert np.allclose(linalg3.spd_inverse3(P), np.linalg.inv(P), rtol=1e-9, atol=1e-9)
    S = A + np.swapaxes(A, -1, -2)
    lo, hi = linalg3.eigvalsh_extremes3(S)
    w = np.linalg.eigvalsh(S)
    scale = np.max(np.abs(w), axis=-1)
    assert np.all(np.abs(lo - w[..., 0]) <= 1e-13 * scale) and np.all(np.abs(hi - w[..., -1]) <= 1e-13 * scale)
    assert lo.shape == shape and hi.shape == shape
    Phi = rng.normal(size=shape + (6, 5))
    rhs = rng.normal(size=shape + (6,))
    ref = np.linalg.lstsq(Phi.reshape(-1, 6, 5)[0], rhs.reshape(-1, 6)[0], rcond=None)[0]
    assert np.allclose(linalg3.lstsq_columns(Phi, rhs).reshape(-1, 5)[0], ref, rtol=1e-10, atol=1e-12)


def test_extreme_eigenvalues_of_special_matrices():
    """Repeated, zero and non-finite spectra: the iteration stops, never raises."""
    cases = [np.eye(3) * 3.0, np.diag([1.0, 2.0, 2.0]), np.diag([1.0, 1.0, 2.0]), np.zeros((3, 3)),
             np.diag([1e-300, 1.0, 1e300])]
    for S in cases:
        lo, hi = linalg3.eigvalsh_extremes3(S)
        w = np.linalg.eigvalsh(S)
        assert abs(lo - w[0]) <= 1e-7 * max(abs(w).max(), 1e-300) and abs(hi - w[-1]) <= 1e-7 * max(abs(w).max(), 1e-300)
    lo, hi = linalg3.eigvalsh_extremes3(np.full((3, 3), np.nan))
    assert np.isnan(lo) and np.isnan(hi)
    x = linalg3.lstsq_columns(np.zeros((6, 5)), np.ones(6))  # singular: non-finite, no exception
    assert not np.all(np.isfinite(x))
