"""One spec's outcome: the service's synthesis of a spec file
(:func:`compliance_synth.service.synthesize.synthesize_file`) as the record the commands print and
write, its errors as a status and one-line message (no printing, no exits).

Shared by the single commands and by ``csynth batch`` workers, so every path gives the same
bytes and the same one-line messages.
"""
from __future__ import annotations

from dataclasses import dataclass

from compliance_synth.behaviour.deviation import bound_text
from compliance_synth.design.rounding import rounding_words
from compliance_synth.errors import CsynthError, InternalError
from compliance_synth.service.synthesize import synthesize_file


@dataclass
class Outcome:
    """What one spec produced: texts to write, or the error that stopped it.

    Attributes
    ----------
    spec : str
        The spec's path as given.
    kind : {"serial", "parallel"} or None
    status : str
        ``"realized"``, ``"not realized"``, ``"invalid"``, ``"skipped"``, ``"io error"``,
        ``"timeout"`` or ``"internal error"``.
    message : str
        The one-line message (``"<spec>: ..."``) of a spec that did not produce its files.
    mechanism_text, svg_text : str or None
        The files' texts (design 1).
    epsilon, tolerance, min_value : float or None
        ε, τ and the smallest value of design 1.
    exit_code : int
        0, or the error's exit status (2; 3 for no mechanism).
    extra_designs : list of tuple or None
        ``[(mechanism text, svg text)]`` for designs 2..N.
    seed : int or None
    warnings : list of str or None
        The mechanism file's warnings (``achieved.warnings``), shown to the user.
    detail : str
        What ``--verbose`` shows of the sampler's choices.
    within : dict or None
        ``--round``: the rounded design's verdict (:func:`deviation.judge`) and its words.
    space : {"planar", "spatial"}
        ``"spatial"``: a 6×6 spec, its designs spatial mechanism files (and their drawings).
    """

    spec: str
    kind: str | None
    status: str  # "realized" | "not realized" | "invalid" | "skipped" | "io error" | "timeout" | "internal error"
    message: str = ""
    mechanism_text: str | None = None
    svg_text: str | None = None
    epsilon: float | None = None
    tolerance: float | None = None
    min_value: float | None = None
    exit_code: int = 0
    extra_designs: list = None  # [(mechanism text, svg text)] for designs 2..N
    seed: int | None = None
    warnings: list = None  # the mechanism file's warnings (achieved.warnings), shown to the user
    detail: str = ""  # what `--verbose` shows of the sampler's choices
    within: dict | None = None  # --round: the rounded design's verdict (deviation.judge) and its words
    space: str = "planar"  # "spatial": a 6×6 spec's spatial mechanism files and drawings


def synthesize_spec(path, kind: str | None, seed: int | None = None, svg: bool = True,
                    designs: int = 1, round_digits: int = 3, components: int | None = None,
                    svg_view: str = "construction", rounding: dict | None = None, data=None,
                    units: tuple | None = None) -> Outcome:
    """Run one spec; CsynthError subclasses become an Outcome with the message and exit code.

    Parameters
    ----------
    path : str or Path
        The spec (``-``: stdin).
    kind : {"serial", "parallel"} or None
        The command's kind; None (batch): the spec's ``mechanism:``.
    seed : int or None
        ``--seed`` (None: the spec's, else 0).
    svg : bool
        Whether to draw the diagram.
    designs : int
        ``--designs``.
    round_digits : int
        Significant digits of the quality report's rounding check.
    components : int or None
        ``--components``.
    svg_view : {"construction", "build", "both"}
    rounding : dict or None
        ``{"positions": D, "values": N, "percent": P, "angle": A}`` (``--round``, ``--within``).
    data : optional
        The spec's document, if already read (batch reads it to tell specs from other files).
    units : (str, str) or None
        ``--units LENGTH,FORCE``: what is written converted to these units.

    Returns
    -------
    Outcome
        The texts to write, or the status and one-line message that stopped it (never raises a
        CsynthError).
    """

    source = str(path)
    try:
        made = synthesize_file(source, kind, seed, svg, designs, round_digits, components, svg_view, rounding, data,
                               units)
    except InternalError as exc:  # a defect of csynth, never filed as the user's fault
        return Outcome(source, kind, "internal error", f"{source}: {exc}", exit_code=exc.exit_code)
    except CsynthError as exc:
        lines = str(exc)
        if not lines.startswith(source + ":"):
            lines = f"{source}: {lines}"
        status = "not realized" if exc.exit_code == 3 else "invalid"
        return Outcome(source, kind, status, lines, exit_code=exc.exit_code)
    except Exception as exc:  # a defect: still one line, never a traceback
        return Outcome(source, kind, "internal error",
                       f"{source}: internal error: {type(exc).__name__}: {exc}", exit_code=2)
    (text, svg_text), report = made.texts[0], made.report
    checked = report.verification
    return Outcome(source, made.kind, "realized", "", text, svg_text, checked.epsilon, checked.tolerance,
                   checked.min_value, extra_designs=made.texts[1:], seed=made.seed, detail=made.detail,
                   warnings=made.warnings, within=made.within, space=made.space)


def rounded_text(rounding, outcome) -> str:
    """The result line of a rounded design after its spec's name: ``rounded (…): within … (worst: …);
    ε = … (τ = …)`` (``--round`` with ``--within``)."""
    w = outcome.within
    return (f"rounded ({rounding_words(rounding)}): within "
            f"{bound_text(w['percent'], w['angle'])} (worst: {w['text']}); ε = {outcome.epsilon:.2e} (τ = "
            f"{outcome.tolerance:.2e})")
