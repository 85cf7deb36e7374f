"""Independent verification and diagnosis of a mechanism against its target (Secs. 3, 4).

:func:`verify` recomputes the achieved matrix (Eq. 8 or Eq. 10) exactly from the elements
and values as written, judges it by the realization error ε against τ (``accuracy``),
evaluates the conditions of Proposition 1/2 (the equality Eq. 20/23 and the five
inequalities Eq. 21/24 with their margins), the degeneracy, each component's leverage, the
springs' attachments, and where the centre lies relative to the region Section 4.4 requires;
when the configuration fails it says why in the language of Propositions 3/4.

The equality, made quantitative.  For a fixed geometry the matrices the five elements can
realize are the span ``V`` of the ``e_i e_iᵀ`` (Eq. 8 / Eq. 10): five-dimensional in the six
of symmetric 3×3 matrices unless the configuration is degenerate.  The two sides of Eq. 20/23
for an element r — two Eq. 25/26 pairings ``f_ijᵀ M f_pq / ((f_ijᵀ e_r)(f_pqᵀ e_r))`` — differ
by a linear functional ``⟨G, M⟩`` that vanishes on V, so with ``M = L Lᵀ`` and ``W = Lᵀ G L``

    ε_min = min over all values of ε = |lhs − rhs| / ‖W‖_*          (‖·‖_*: nuclear norm)

exactly: the spectral distance, whitened by the target, from M to the hyperplane V.  The
equality "holds" when ``ε_min ≤ τ`` (some values, of any sign, realize the target within τ);
the relative mismatch of the two sides this allows is ``τ ‖W‖_* / max(|lhs|, |rhs|)``.  Files
without values are judged as geometry: the values computed are the ones that reach ε_min
(the target moved onto V by the smallest whitened change), and the best-conditioned Eq. 25/26
pairing of each element is reported beside them.

The package, by concern:

* :mod:`.orchestration` — :func:`verify`: the steps in order and the report (:func:`verify_of`
  of a :class:`~compliance_synth.design.mechanism.Mechanism`; :func:`verification_report` and
  :func:`report_of` give it typed);
* :mod:`.report` — :class:`VerificationReport` and :func:`report_json`, the one conversion to
  ``csynth verify --json``;
* :mod:`.equality` — Eq. 25/26 pairings, ε_min, the minimax / least-squares values;
* :mod:`.degeneracies` — degeneracies named by component, spring attachments;
* :mod:`.diagnosis` — the wording of a diagnosis;
* :mod:`.suspects` — which single component or value, undone, explains a realization error
  (the report's ``suspects``; ``csynth verify --refit``).

Below it, shared with the design code (which imports nothing from here):
:mod:`compliance_synth.behaviour.achieved` (elements from the written geometry, the exact achieved matrix,
the whitened problem, the refit) and :mod:`compliance_synth.behaviour.propositions` (Props. 3/4 (ii) and the
Section 4.4 region of the centre).

Every tolerance is named in :mod:`compliance_synth.tolerances`; ``INCIDENCE_TOLERANCE``,
``LOW_LEVERAGE`` and ``ZERO_LEVERAGE`` stay importable from here (the former ``FAR``, 1e8 ℓ, is the reach
limit ``tolerances.REACH_LIMIT``).
"""
from __future__ import annotations

from compliance_synth.behaviour.achieved import achieved_exact, achieved_exact_matrix, written_elements
from compliance_synth.behaviour.propositions import centre_region, geometric_condition
from compliance_synth.tolerances import INCIDENCE_TOL, LOW_LEVERAGE, ZERO_LEVERAGE
from .degeneracies import attachment_checks
from .orchestration import report_of, verification_report, verify, verify_of
from .report import VerificationReport, report_dict, report_json

INCIDENCE_TOLERANCE = INCIDENCE_TOL  # the verifier's former name of tolerances.INCIDENCE_TOL

__all__ = ["verify", "verify_of", "verification_report", "report_of", "VerificationReport", "report_dict",
           "report_json", "achieved_exact", "achieved_exact_matrix", "centre_region", "written_elements",
           "geometric_condition", "attachment_checks", "INCIDENCE_TOLERANCE", "LOW_LEVERAGE"]
