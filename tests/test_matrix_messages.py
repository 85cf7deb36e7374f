"""A matrix error points at the mistake: the pair of entries that differs, the diagonal entry that is
not positive, the block or the coupling entries that break positive definiteness, or a matrix that is
singular in its own digits — each with the smallest eigenvalue where it is not positive definite."""
from __future__ import annotations

import pytest

from compliance_synth.errors import SpecError
from compliance_synth.behaviour.target import check_behaviour

C_PAPER = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]


@pytest.mark.parametrize("form, M, words", [
    ("compliance", [[1, 2, 0], [0, 1, 0], [0, 0, 1]], "not symmetric: C[0][1] = 2 but C[1][0] = 0"),
    ("compliance", [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, 0.34, 0.28]],
     "not symmetric: C[1][2] = -0.34 but C[2][1] = 0.34"),
    ("stiffness", [[6, -4, 2], [-4, 12, 10], [2, 1, 18]], "not symmetric: K[1][2] = 10 but K[2][1] = 1"),
    ("compliance", [[0.58, 0.46, -0.32], [0.47, 0.52, -0.34], [-0.32, -0.34, 0.28]],
     "not symmetric: C[0][1] = 0.46 but C[1][0] = 0.47 (rows and columns from 0); its symmetric part differs"),
    ("compliance", [[1, 0, 0], [0, -1, 0], [0, 0, 1]], "not positive definite: C[1][1] = -1 ≤ 0"),
    ("compliance", [[1, 2, 0], [2, 1, 0], [0, 0, 1]],
     "not positive definite: its smallest eigenvalue is -1 (largest 3): the translational block"),
    ("compliance", [[1, 0, 3], [0, 1, 0], [3, 0, 1]],
     "its smallest eigenvalue is -2 (largest 4): the coupling entries C[0][2] = 3 and C[1][2] = 0 are too large"),
    ("compliance", [[1, 1, 0], [1, 1, 0], [0, 0, 1]], "singular or nearly so in its own digits"),
])
def test_the_message_names_the_mistake(form, M, words):
    with pytest.raises(SpecError) as info:
        check_behaviour(M, form, form)
    assert words in str(info.value), str(info.value)
    assert str(info.value).startswith(f"{form}: matrix is not")


def test_rounding_asymmetry_is_still_accepted():
    """inv(C)-like skew at 1e-17 is below every bar: accepted, no pair named."""
    C = [row[:] for row in C_PAPER]
    C[0][1] += 1e-17
    check_behaviour(C, "compliance")
