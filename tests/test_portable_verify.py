"""`csynth verify`'s report in portable arithmetic (README, "Same bits on every machine").

The verifier's diagnosis (rank of the design matrix, minimum-norm and minimax values, the normal
of the realizable set, the Prop. 3/4 (ii) texts, a suspect's turn in degrees) used LAPACK, BLAS
products and libm's arctangent, whose last bits change with the CPU's kernel; it now uses the
Jacobi routines of :mod:`compliance_synth.numerics.linalg3`.  Checked here: those routines against numpy
(to tolerance, over stacks) and on degenerate input, and verify's whole report — realized files
and files that are not — computed with every numpy.linalg function, numpy's products and libm's
trigonometry made to raise.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from compliance_synth.numerics import jacobi
from compliance_synth.cli.main import app
from compliance_synth.schemas.yaml_loader import load_yaml_bytes
from compliance_synth.schemas.yaml_writer import dump_yaml

ROOT = Path(__file__).resolve().parent.parent
SHAPES = [(), (4,), (2, 3)]


def _rotation(rng, shape):
    Q, _ = np.linalg.qr(rng.normal(size=shape + (3, 3)))
    return Q


def _check_eigh(S, w, V, atol):
    """``S V = V diag(w)``, ``V`` orthonormal, ``w`` ascending and numpy's eigenvalues."""
    assert np.all(np.diff(w, axis=-1) >= 0)
    assert np.allclose(S @ V, V * w[..., None, :], rtol=0, atol=atol)
    assert np.allclose(np.swapaxes(V, -1, -2) @ V, np.eye(3), rtol=0, atol=1e-14)
    assert np.allclose(w, np.linalg.eigvalsh(S), rtol=0, atol=atol)


@pytest.mark.parametrize("shape", SHAPES)
def test_eigh3_agrees_with_numpy(shape):
    rng = np.random.default_rng(10 + len(shape))
    A = rng.normal(size=shape + (3, 3))
    S = A + np.swapaxes(A, -1, -2)
    w, V = jacobi.eigh3(S)
    assert w.shape == shape + (3,) and V.shape == shape + (3, 3)
    _check_eigh(S, w, V, 1e-13 * np.max(np.abs(S)))
    # the lower triangle is read, as numpy.linalg.eigh does
    skew = S + np.triu(rng.normal(size=shape + (3, 3)), 1)
    assert np.array_equal(jacobi.eigh3(skew)[0], w)
    # an element's result does not depend on the rest of the stack
    flat_S, flat_w = S.reshape(-1, 3, 3), w.reshape(-1, 3)
    for k in range(len(flat_S)):
        assert np.array_equal(jacobi.eigh3(flat_S[k])[0], flat_w[k])


def test_eigh3_of_repeated_and_degenerate_spectra():
    rng = np.random.default_rng(3)
    Q = _rotation(rng, ())
    spectra = [[3.0, 3.0, 3.0], [1.0, 2.0, 2.0], [1.0, 1.0, 2.0], [0.0, 0.0, 0.0], [0.0, 0.0, 5.0],
               [-1.0, 0.0, 1.0], [-2.0, -2.0, 2.0], [1e-12, 1.0, 1.0], [-1e200, 0.0, 3e200], [1e-200, 1e-200, 2e-200]]
    for lam in spectra:
        for S in (np.diag(lam), Q @ np.diag(lam) @ Q.T):
            S = 0.5 * (S + S.T)
            w, V = jacobi.eigh3(S)
            _check_eigh(S, w, V, 1e-14 * max(np.max(np.abs(lam)), 1e-300))
    w, V = jacobi.eigh3(np.full((3, 3), np.nan))
    assert np.all(np.isnan(w))
    w, V = jacobi.eigh3(np.diag([1.0, np.inf, 2.0]))  # non-finite: no exception, no hang
    assert not np.all(np.isfinite(w))


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("m, n", [(6, 5), (6, 3), (6, 8), (5, 6)])
def test_svd_rank_and_lstsq_agree_with_numpy(shape, m, n):
    rng = np.random.default_rng(100 * m + n + len(shape))
    A = rng.normal(size=shape + (m, n)) * np.exp(rng.normal(size=shape + (1, n)))  # columns of mixed size
    b = rng.normal(size=shape + (m,))
    U, s, V = jacobi.svd_jacobi(A)
    assert U.shape == shape + (m, n) and s.shape == shape + (n,) and V.shape == shape + (n, n)
    ref = np.linalg.svd(A, compute_uv=False)
    k = min(m, n)
    scale = np.max(s, axis=-1, keepdims=True)
    assert np.allclose(s[..., :k], ref, rtol=0, atol=1e-14 * scale)
    assert np.all(s[..., k:] <= 1e-14 * scale)
    assert np.allclose(A @ V, U * s[..., None, :], rtol=0, atol=1e-14 * scale[..., None])
    assert np.allclose(np.swapaxes(V, -1, -2) @ V, np.eye(n), rtol=0, atol=1e-13)
    assert np.all(jacobi.numerical_rank(A, 1e-9) == k)
    x = jacobi.lstsq_min_norm(A, b)
    flat = [np.linalg.lstsq(a, c, rcond=None)[0] for a, c in zip(A.reshape(-1, m, n), b.reshape(-1, m))]
    ref_x = np.array(flat).reshape(shape + (n,))
    cond = np.linalg.cond(A)[..., None]
    assert np.all(np.abs(x - ref_x) <= 1e-13 * cond * np.max(np.abs(ref_x), axis=-1, keepdims=True))


def test_rank_deficient_designs():
    """Rank-deficient 6×5 designs: the rank, the minimum-norm solution with numpy's ``rcond`` rule,
    the null vectors; zero and non-finite matrices give no exception."""
    rng = np.random.default_rng(7)
    for r in (0, 1, 3, 4):
        A = rng.normal(size=(6, r)) @ rng.normal(size=(r, 5)) if r else np.zeros((6, 5))
        b = rng.normal(size=6)
        assert jacobi.numerical_rank(A, 1e-9) == np.linalg.matrix_rank(A) == r
        x = jacobi.lstsq_min_norm(A, b, rcond=1e-9)
        assert np.allclose(x, np.linalg.lstsq(A, b, rcond=1e-9)[0], rtol=0, atol=1e-12 * (1 + np.abs(x).max()))
        _, s, V = jacobi.svd_jacobi(A)
        if r:
            assert np.allclose(A @ V[:, r:], 0.0, atol=1e-13 * s[0])
    # two equal columns (two coincident joints): rank 4 and the minimum-norm split between them
    A = rng.normal(size=(6, 5))
    A[:, 2] = A[:, 1]
    b = rng.normal(size=6)
    x = jacobi.lstsq_min_norm(A, b, rcond=1e-9)
    assert jacobi.numerical_rank(A, 1e-9) == 4 and abs(x[1] - x[2]) <= 1e-12 * np.abs(x).max()
    # the left null vector of a full-rank 6×5 design, as verify takes it
    A = rng.normal(size=(6, 5))
    _, s, V = jacobi.svd_jacobi(A.T)
    q = np.linalg.svd(A)[0][:, 5]
    assert abs(abs(V[:, 5] @ q) - 1.0) <= 1e-13 and s[5] <= 1e-14 * s[0]
    for bad in (np.full((6, 5), np.nan), np.where(np.eye(6, 5) > 0, np.inf, 0.0)):
        U, s, V = jacobi.svd_jacobi(bad)  # non-finite in, non-finite out: no exception, no hang
        assert not np.all(np.isfinite(s))


# --- verify's report does not touch a CPU-dependent kernel ----------------------------------

def _forbid_kernels(monkeypatch):
    """Every numpy.linalg function, numpy's products and libm's trigonometry raise from here on."""
    def forbidden(name):
        def raise_(*args, **kwargs):
            raise AssertionError(f"{name} called: its last bits depend on the CPU's kernel")

        return raise_

    for name in dir(np.linalg):
        obj = getattr(np.linalg, name)
        if callable(obj) and not isinstance(obj, type) and not name.startswith("_"):
            monkeypatch.setattr(np.linalg, name, forbidden(f"numpy.linalg.{name}"))
    for name in ("dot", "vdot", "matmul", "inner", "tensordot", "sin", "cos", "tan", "arctan", "arctan2"):
        monkeypatch.setattr(np, name, forbidden(f"numpy.{name}"))
    for name in ("atan", "atan2", "sin", "cos", "tan", "degrees", "radians"):
        monkeypatch.setattr(math, name, forbidden(f"math.{name}"))


def _variants(tmp_path):
    """The paper's two files as written, and edited: a component moved, a value changed by 1 %,
    the values deleted, two components made degenerate; and a four-joint chain, moved."""
    paths = []
    for stem, key, value in (("paper-serial", "joints", "compliance"), ("paper-parallel", "springs", "stiffness")):
        src = ROOT / "docs" / f"{stem}.mechanism.yaml"
        doc = load_yaml_bytes(src.read_bytes())
        paths.append(src)

        def write(tag, edit):
            d = load_yaml_bytes(src.read_bytes())
            edit(d[key])
            path = tmp_path / f"{stem}-{tag}.mechanism.yaml"
            path.write_text(dump_yaml(d))
            paths.append(path)

        if key == "joints":
            write("moved", lambda c: c[2].update(position=[c[2]["position"][0] + 0.01, c[2]["position"][1]]))
            write("coincident", lambda c: c[2].update(position=list(c[1]["position"])))
        else:
            def shift(c):
                dx, dy = c[3]["direction"]
                c[3].update(point=[c[3]["point"][0] - 0.01 * dy, c[3]["point"][1] + 0.01 * dx])
                c[3].pop("attachments", None)

            def turn(c):
                c[3].update(direction=[0.6, 0.8])
                c[3].pop("attachments", None)

            write("shifted", shift)
            write("turned", turn)
        write("value", lambda c: c[1].update({value: c[1][value] * 1.01}))
        write("novalues", lambda c: [x.pop(value) for x in c])
        assert doc[key]
    return paths


def test_verify_report_calls_no_cpu_dependent_kernel(tmp_path, monkeypatch):
    runner = CliRunner()
    spec = tmp_path / "four.yaml"
    spec.write_text(dump_yaml({"mechanism": "serial", "seed": 3, "compliance": [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34],
                                                                                  [-0.32, -0.34, 0.28]]}))
    four = tmp_path / "four.mechanism.yaml"
    res = runner.invoke(app, ["serial", str(spec), "--components", "4", "-o", str(four), "--no-svg", "-q"])
    assert res.exit_code == 0, res.output
    doc = load_yaml_bytes(four.read_bytes())
    doc["joints"][1]["position"] = [doc["joints"][1]["position"][0] + 0.02, doc["joints"][1]["position"][1]]
    moved4 = tmp_path / "four-moved.mechanism.yaml"
    moved4.write_text(dump_yaml(doc))
    paths = _variants(tmp_path) + [four, moved4]
    # the reports with the kernels available (the reference) ...
    ref = {p: (runner.invoke(app, ["verify", "--json", str(p)]), runner.invoke(app, ["verify", str(p)]))
           for p in paths}
    _forbid_kernels(monkeypatch)
    realized = set()
    for p in paths:  # ... and without them: the same reports, byte for byte
        js, human = runner.invoke(app, ["verify", "--json", str(p)]), runner.invoke(app, ["verify", str(p)])
        assert js.exception is None or isinstance(js.exception, SystemExit), (p, js.exception)
        assert (js.exit_code, js.output) == (ref[p][0].exit_code, ref[p][0].output), p
        assert (human.exit_code, human.output) == (ref[p][1].exit_code, ref[p][1].output), p
        rep = json.loads(js.output)
        if rep["realized"]:
            realized.add(p.name)
    # both kinds of outcome were exercised, and a suspect spring's turn in degrees among them
    assert {"paper-serial.mechanism.yaml", "paper-parallel.mechanism.yaml", "four.mechanism.yaml"} <= realized
    assert len(realized) < len(paths)
    turned = json.loads(ref[tmp_path / "paper-parallel-turned.mechanism.yaml"][0].output)
    assert any(s["rotation"] is not None for s in turned["suspects"])
