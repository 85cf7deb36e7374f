"""The ``csynth`` command line (README, "Use").  Thin: parse, load, call, write, print.

Heavy imports (numpy, pydantic, yaml, matplotlib) happen inside the commands, so
``csynth --help`` stays fast.
"""

import math
import os
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from typer.core import TyperCommand, TyperGroup

from compliance_synth.behaviour.units import check_unit  # the unit table alone (no numpy): 0.4 ms
from compliance_synth.errors import CsynthError

from . import signals
from .output_names import numbered, stem_of


def _flag_help_option(command, ctx):
    """The help option of ``command`` without a value metavar (it takes none)."""
    option = super(type(command), command).get_help_option(ctx)
    if option is not None:
        option.metavar = ""
    return option


def _flag_params(command, ctx):
    """The parameters of ``command``; flags (which take no value) show no value metavar."""
    params = super(type(command), command).get_params(ctx)
    for param in params:
        if getattr(param, "is_flag", False) and param.metavar is None:
            param.metavar = ""
        if param.param_type_name == "argument" and hasattr(param, "display_type_rich"):
            # typer >= 0.29 prints an argument's Python annotation (``<list[Path]>``) where 0.28
            # printed click's type name (``<path>``), with no option to choose: its public
            # display_type_rich, per parameter, gives 0.28's
            param.display_type_rich = _path_type
    return params


def _path_type(ctx):
    """``<path>``, as typer 0.28 writes csynth's arguments (all of them paths), on any typer."""
    return "<path>"


def _usage_pieces(command, ctx):
    """``[OPTIONS] SPEC`` in the conventions users know (typer writes ``{SPEC}``)."""
    from typer.core import TyperArgument as Argument

    pieces = [command.options_metavar] if command.options_metavar else []
    for param in command.get_params(ctx):
        if isinstance(param, Argument):
            name = param.metavar or param.name.upper()
            pieces.append(name if param.required else f"[{name}]")
    return pieces


class _Command(TyperCommand):
    get_help_option = _flag_help_option
    get_params = _flag_params
    collect_usage_pieces = _usage_pieces


class _OneLineErrors(TyperGroup):
    """Usage errors (bad options, missing arguments) as one line on stderr, exit 2."""

    get_help_option = _flag_help_option
    get_params = _flag_params

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            rv = super().main(args=args, prog_name=prog_name, complete_var=complete_var,
                              standalone_mode=False, **extra)
        except typer.TyperException as exc:  # typer's public base of its usage errors
            ctx = getattr(exc, "ctx", None)
            if self.no_args_is_help and not (sys.argv[1:] if args is None else list(args)):
                exc.show()  # `csynth` alone: typer's help
            else:
                command = ctx.command_path if ctx is not None else (prog_name or "csynth")
                typer.echo(f"{command}: {' '.join(exc.format_message().split())}", err=True)
            rv = exc.exit_code
        except typer.Abort:
            typer.echo("aborted", err=True)
            rv = 1
        if not standalone_mode:
            return rv
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(
    name="csynth",
    cls=_OneLineErrors,
    help="Synthesize planar compliant mechanisms — serial chains of 3 to 8 elastic joints (revolute; "
    "prismatic with types) or parallel suspensions of 3 to 8 springs (line; torsional with types), five "
    "by default — that realize a given compliance or stiffness (Huang & Schimmels 2019); spatial (6×6) "
    "behaviours too: classified, and realized by joints or springs in space (six by default, up to 12).",
    epilog="Example: csynth serial examples/paper-serial.yaml && csynth verify paper-serial.mechanism.yaml",
    no_args_is_help=True,
    add_completion=False,  # csynth's own --install-completion / --show-completion [SHELL] (_root)
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _show_version(value: bool):
    if value:
        import compliance_synth  # start-up: only this command loads it

        typer.echo(f"csynth {compliance_synth.__version__}")
        raise typer.Exit(0)


_SHELLS = ("bash", "zsh", "fish", "powershell", "pwsh")


def _shell(value: str) -> str:
    """The shell a completion option names."""
    shell = value
    if shell not in _SHELLS:
        raise typer.BadParameter(f"expected one of {', '.join(_SHELLS)}, got {shell!r}")
    return shell


def _show_completion(value: Optional[str]):
    if value is not None:
        from typer.completion import get_completion_script

        typer.echo(get_completion_script(prog_name="csynth", complete_var="_CSYNTH_COMPLETE", shell=_shell(value)))
        raise typer.Exit(0)


def _install_completion(value: Optional[str]):
    if value is not None:
        from typer.completion import install

        shell, path = install(shell=_shell(value), prog_name="csynth", complete_var="_CSYNTH_COMPLETE")
        typer.echo(f"{shell} completion installed in {path}; it takes effect in a new shell")
        raise typer.Exit(0)


_COMPLETION_HELP = "bash, zsh, fish, powershell or pwsh."


@app.callback()
def _root(version: Annotated[bool, typer.Option("--version", "-V", callback=_show_version, is_eager=True,
                                                metavar="", help="Print the version and exit.")] = False,
          install_completion: Annotated[Optional[str], typer.Option(
              "--install-completion", metavar="SHELL", callback=_install_completion,
              is_eager=True, help="Install shell completion for SHELL: " + _COMPLETION_HELP)] = None,
          show_completion: Annotated[Optional[str], typer.Option(
              "--show-completion", metavar="SHELL", callback=_show_completion,
              is_eager=True, help="Print the completion script for SHELL: " + _COMPLETION_HELP)] = None):
    """Synthesize planar compliant mechanisms — serial chains of 3 to 8 elastic joints (revolute;
    prismatic with types) or parallel suspensions of 3 to 8 springs (line; torsional with types),
    five by default — that realize a given compliance or stiffness (Huang & Schimmels 2019); spatial
    (6×6) behaviours too: classified, and realized by joints or springs in space (six by default,
    up to 12)."""


def _command(example: str):
    """A command with one example in its help epilog; its docstring is its help, one paragraph (the
    help panels would keep the docstring's line breaks)."""
    def register(command):
        return app.command(cls=_Command, epilog=f"Example: {example}",
                           help=" ".join((command.__doc__ or "").split()))(command)
    return register


SpecArg = Annotated[Path, typer.Argument(help="Spec file (YAML).", show_default=False, readable=False,
                                         metavar="SPEC")]
OutOpt = Annotated[Optional[Path], typer.Option("-o", "--output", metavar="MECH", help="Mechanism file to write "
                                                "(default: <spec stem>.mechanism.yaml in the current folder; "
                                                "- for stdout). SPEC - reads stdin.")]
SvgOpt = Annotated[Optional[Path], typer.Option("--svg", metavar="SVG", help="Diagram to write "
                                                "(default: beside the mechanism file, with its stem).")]
NoSvgOpt = Annotated[bool, typer.Option("--no-svg", metavar="", help="Do not draw a diagram.")]
QuietOpt = Annotated[bool, typer.Option("-q", "--quiet", metavar="", help="Print errors only.")]
VerboseOpt = Annotated[bool, typer.Option("-v", "--verbose", metavar="",
                                          help="Also print the sampler's choices and timings (stderr).")]
SeedOpt = Annotated[Optional[int], typer.Option("--seed", min=0, metavar="N",
                                                help="Sampler seed (overrides the spec's).")]
DesignsOpt = Annotated[int, typer.Option("--designs", min=1, max=100, metavar="N", help="Write the N best "
                                         "distinct designs (design k > 1 as <name>-k.mechanism.yaml / <name>-k.svg).")]
ComponentsOpt = Annotated[Optional[int], typer.Option("--components", min=1, max=12, metavar="N", help="Number "
                                                     "of joints or springs, 3 to 8 (overrides the spec's; default 5); "
                                                     "a 6×6 spec: from its rank to 12 (default 6).")]
_VIEW_HELP = ("construction (the default: the paper's construction), build (the mechanism alone, to scale, "
              "with coordinates, values and lengths in the file's units) or both side by side.")
SvgViewOpt = Annotated[str, typer.Option("--svg-view", metavar="VIEW", help="What the diagram shows: " + _VIEW_HELP)]
RoundOpt = Annotated[int, typer.Option("--round-values", min=1, max=17, metavar="DIGITS", help="Significant "
                                       "digits for the quality report's rounding error.")]


RoundDesignOpt = Annotated[Optional[str], typer.Option("--round", metavar="positions=D,values=N", help="Write the "
                                                       "design rounded: free positions to multiples of D (in the "
                                                       "units written: the spec's, or those of --units), "
                                                       "values to N significant digits, prismatic joints' directions "
                                                       "to multiples of A degrees (directions=A; each may be left "
                                                       "out), with its deviation block; exit 3 when not within "
                                                       "--within.")]
WithinOpt = Annotated[Optional[str], typer.Option("--within", metavar="P%", help="Physical tolerance: the relative "
                                                  "errors of the principal compliances and the centre's shift over ℓ "
                                                  "within P % (with --round: default 1 %).")]
WithinAngleOpt = Annotated[Optional[str], typer.Option("--within-angle", metavar="A", help="Also bound the "
                                                       "rotation of the principal directions by A degrees.")]
UnitsOpt = Annotated[Optional[str], typer.Option("--units", metavar="LENGTH,FORCE", help="Write the mechanism "
                                                 "in these units (e.g. mm,N), converted from the spec's own; "
                                                 "the file is verified again in them.")]


def _positive_number(option: str, text: str, suffixes=()):
    """``text`` as a positive finite number (an optional unit suffix removed), or exit 2."""
    import math

    raw = text.strip()
    for suffix in suffixes:
        if raw.endswith(suffix):
            raw = raw[: -len(suffix)].strip()
            break
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        _fail(f"{option} {text!r}: expected a positive number", 2)
    return value


def _rounding_option(round_text, within, within_angle):
    """``--round positions=D,values=N`` with ``--within P%`` / ``--within-angle A`` as the pipeline's
    ``rounding`` (None without --round); usage errors exit 2 naming the option."""
    from fractions import Fraction

    if round_text is None:
        if within is not None or within_angle is not None:
            _fail("--within and --within-angle bound a rounded design's deviation: give --round too "
                  "(`csynth verify --within` judges a file)", 2)
        return None
    rounding = {"positions": None, "values": None, "directions": None}
    for item in round_text.split(","):
        key, eq, value = item.strip().partition("=")
        if not eq or key not in rounding or rounding[key] is not None:
            _fail(f"--round {round_text!r}: expected positions=D,values=N[,directions=A] (each at most once; "
                  "any may be left out)", 2)
        if key in ("positions", "directions"):  # a step: a length, or an angle in degrees
            try:
                ok = Fraction(value.strip()) > 0 and _positive_number(f"--round {key}", value.strip()) > 0
            except (ValueError, ZeroDivisionError):
                ok = False
            if not ok:
                _fail(f"--round {key}={value}: expected a positive "
                      + ("length (e.g. 0.1)" if key == "positions" else "angle in degrees (e.g. 0.5)"), 2)
            rounding[key] = value.strip()
        else:
            if not value.strip().isdigit() or not 1 <= int(value) <= 17:
                _fail(f"--round values={value}: expected a number of significant digits from 1 to 17", 2)
            rounding[key] = int(value)
    percent, rounding["angle"] = _within_bounds(within, within_angle)
    rounding["percent"] = percent if percent is not None else 1.0
    return rounding


def _within_bounds(within, within_angle):
    """``--within P%`` and ``--within-angle A`` as numbers (None where not given); exit 2 on a bad one."""
    return (None if within is None else _positive_number("--within", within, ("%",)),
            None if within_angle is None else _positive_number("--within-angle", within_angle, ("°", "deg")))


def _fail(lines: str, code: int):
    for line in str(lines).splitlines() or [""]:
        typer.echo(line, err=True)
    raise typer.Exit(code)


def _check_view(option: str, view: str):
    from compliance_synth.diagram import VIEWS  # start-up: only this command loads it

    if view not in VIEWS:
        _fail(f"{option} {view!r}: give construction, build or both", 2)


def _not_a_regular_file(path) -> bool:
    """An existing output that is not a regular file or a folder (a device such as /dev/null, a
    FIFO, a socket): it is written to directly, and gets no diagram beside it."""
    import stat

    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


def _units_option(text):
    """``--units LENGTH,FORCE`` as ``(length, force)``, each of the unit table (exit 2 otherwise)."""
    if text is None:
        return None
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 2:
        _fail(f"--units: expected LENGTH,FORCE (e.g. mm,N), got {text!r}", 2)
    try:
        return check_unit("length", parts[0]), check_unit("force", parts[1])
    except ValueError as exc:
        _fail(f"--units: {exc}", 2)


def _synthesize_command(kind: str, spec: Path, output, svg, no_svg, seed, designs=1, round_digits=3,
                        quiet=False, verbose=False, components=None, svg_view="construction", rounding=None,
                        units=None):
    import time

    from compliance_synth.schemas.atomic import OutputError, write_atomically  # start-up: only this command loads it

    from .pipeline import rounded_text, synthesize_spec  # start-up: only this command loads it

    _check_view("--svg-view", svg_view)

    if quiet and verbose:
        _fail("--quiet and --verbose exclude each other", 2)
    start = time.perf_counter()
    if svg is not None and no_svg:
        _fail("--svg and --no-svg exclude each other", 2)
    to_stdout = output is not None and str(output) == "-"
    if to_stdout and designs > 1:
        _fail("-o - writes one mechanism to stdout: --designs needs files", 2)
    stem = "stdin" if str(spec) == "-" else (spec.name.rsplit(".", 1)[0] if "." in spec.name else spec.name)
    mech_path = output or Path(f"{stem}.mechanism.yaml")
    # the diagram goes beside the mechanism file, with its stem (-o out/a.yaml -> out/a.svg); with
    # -o - (stdout) only where --svg names it
    svg_path = svg or mech_path.with_name(stem_of(mech_path.name) + ".svg")
    if svg is None and (to_stdout or _not_a_regular_file(mech_path)):
        no_svg = True  # -o - or a device or FIFO (/dev/null): no diagram beside it unless --svg names one
    paths = [(None if to_stdout else mech_path, svg_path)] + [(numbered(mech_path, k), numbered(svg_path, k))
                                                              for k in range(2, designs + 1)]
    if no_svg:
        paths = [(m, None) for m, _ in paths]
    roles = [(spec, "the spec")] if str(spec) != "-" else []
    for k, (m, v) in enumerate(paths, start=1):  # m None: the mechanism goes to stdout
        design = "the " if k == 1 else f"design {k}'s "
        if m is not None:
            roles.append((m, f"{design}mechanism file" + (" (-o)" if k == 1 else "")))
        if v is not None:
            roles.append((v, f"{design}diagram" + (" (--svg)" if k == 1 else "")))
    seen = {}  # realpath: ./x, d/../x and symlinks are the same file (inputs too)
    for p, role in roles:
        first = seen.setdefault(os.path.realpath(p), role)
        if first != role:
            _fail(f"{p}: {role} would be the same file as {first}: each output needs its own path", 2)
    outcome = synthesize_spec(spec, kind, seed=seed, svg=not no_svg, designs=designs,
                              round_digits=round_digits, components=components, svg_view=svg_view,
                              rounding=rounding, units=units)
    if outcome.exit_code:
        _fail(outcome.message, outcome.exit_code)
    synthesized = time.perf_counter()
    texts = [(outcome.mechanism_text, outcome.svg_text), *(outcome.extra_designs or [])]
    files = []
    for (m, v), (text, picture) in zip(paths, texts):
        if m is not None:
            files.append((m, text))
        if v is not None:
            files.append((v, picture))
    try:
        write_atomically(files)
    except OutputError as exc:
        _fail(str(exc), 2)
    if to_stdout:  # the pipe carries YAML only: the result line goes to stderr
        sys.stdout.write(outcome.mechanism_text)
    names = " and ".join(["stdout"] * to_stdout + [str(p) for p, _ in files])
    if verbose:
        typer.echo(f"{spec}: seed {outcome.seed}; {outcome.detail}", err=True)
        done = "synthesized and verified" if no_svg else "synthesized, verified and drawn"
        typer.echo(f"{spec}: {done} in {synthesized - start:.3f} s, written in "
                   f"{time.perf_counter() - synthesized:.3f} s", err=True)
    if not quiet and outcome.within is not None:
        typer.echo(f"{spec}: {rounded_text(rounding, outcome)}; wrote {names}", err=to_stdout)
    elif not quiet:
        typer.echo(f"{spec}: realized (ε = {outcome.epsilon:.2e} ≤ τ = {outcome.tolerance:.2e}); wrote {names}",
                   err=to_stdout)
        for warning in outcome.warnings or []:  # after the result line; -q silences them
            typer.echo(f"{spec}: warning: {warning}", err=True)


def _synthesis_command(kind: str, example: str, doc: str):
    """``csynth serial`` / ``csynth parallel``: one command, the kind its only difference."""
    def command(spec: SpecArg, output: OutOpt = None, svg: SvgOpt = None, no_svg: NoSvgOpt = False,
                seed: SeedOpt = None, components: ComponentsOpt = None, designs: DesignsOpt = 1,
                round_values: RoundOpt = 3, quiet: QuietOpt = False, verbose: VerboseOpt = False,
                svg_view: SvgViewOpt = "construction", round_design: RoundDesignOpt = None,
                within: WithinOpt = None, within_angle: WithinAngleOpt = None, units: UnitsOpt = None):
        _synthesize_command(kind, spec, output, svg, no_svg, seed, designs, round_values, quiet, verbose,
                            components, svg_view, _rounding_option(round_design, within, within_angle),
                            _units_option(units))

    command.__name__ = command.__qualname__ = kind
    command.__doc__ = doc
    return _command(example)(command)


serial = _synthesis_command("serial", "csynth serial examples/paper-serial.yaml -o chain.mechanism.yaml", """\
Synthesize a serial mechanism of revolute joints (prismatic ones too with types; five unless the
    spec or --components says otherwise) realizing the spec's compliance; a 6×6 spec: joints in
    space (revolute, prismatic, helical; six by default).""")
parallel = _synthesis_command("parallel", "csynth parallel examples/paper-parallel.yaml --no-svg", """\
Synthesize a parallel mechanism of line springs (torsional ones too with types; five unless the
    spec or --components says otherwise) realizing the spec's stiffness; a 6×6 spec: springs in
    space (line, torsional, screw; six by default).""")


@_command("csynth verify chain.mechanism.yaml other.mechanism.yaml --json")
def verify(mechs: Annotated[list[Path], typer.Argument(help="Mechanism files (YAML).", show_default=False,
                                                      readable=False, metavar="MECH...")],
           tol: Annotated[Optional[float], typer.Option("--tol", metavar="T", help="Tolerance on ε instead of τ.")] = None,
           as_json: Annotated[bool, typer.Option("--json", metavar="", help="Print the report as JSON (a list "
                                                 "for several files).")] = False,
           round_values: RoundOpt = 3, quiet: QuietOpt = False,
           within: Annotated[Optional[str], typer.Option("--within", metavar="P%", help="Judge the deviation "
                                                         "instead of ε: exit 0 when the principal compliances' "
                                                         "relative errors and the centre's shift over ℓ are within "
                                                         "P %, 1 otherwise, naming the worst.")] = None,
           within_angle: WithinAngleOpt = None,
           refit: Annotated[Optional[str], typer.Option("--refit", metavar="values|NAME", help="Write the file "
                                                        "refit: `values` recomputes the values for the geometry; "
                                                        "a component (J3, S2) is first moved back by its suspect "
                                                        "displacement (planar files; a spatial file: `values` "
                                                        "only). Exit 0 written, 3 no admissible refit.")] = None,
           output: Annotated[Optional[Path], typer.Option("-o", "--output", metavar="PATH", help="The refit file "
                                                          "(default: <stem>.refit.mechanism.yaml beside MECH; "
                                                          "- for stdout).")] = None):
    """Check mechanism files against their targets; exit 1 when one does not realize its target
    (2 for an unreadable or invalid file: the highest status of the files)."""
    from .reports import refit_file, verify_files  # start-up: only this command loads it

    if tol is not None and not (math.isfinite(tol) and tol > 0):
        _fail(f"--tol {tol:g}: must be a finite positive number (the tolerance on ε)", 2)
    bounds = None
    if within is not None:
        bounds = _within_bounds(within, within_angle)
    elif within_angle is not None:
        _fail("--within-angle adds the principal directions to --within P%: give --within too", 2)
    if refit is None:
        if output is not None:
            _fail("-o names the file --refit writes: give --refit values or --refit NAME", 2)
        raise typer.Exit(verify_files(mechs, tol, as_json, round_values, quiet, bounds))
    if bounds is not None:
        _fail("--within judges files as they are: it does not combine with --refit", 2)
    if len(mechs) != 1:
        _fail(f"--refit writes one file: give one mechanism file ({len(mechs)} given)", 2)
    raise typer.Exit(refit_file(mechs[0], refit, output, tol, as_json, round_values, quiet))


@_command("csynth classify docs/spatial/rcc.yaml --json")
def classify(spec: SpecArg,
             as_json: Annotated[bool, typer.Option("--json", metavar="", help="Print the classification as "
                                                   "JSON (docs/classify-json.md).")] = False,
             write_mechanism: Annotated[Optional[Path], typer.Option("--write-mechanism", metavar="OUT",
                                                                     help="6×6 specs: also write a spatial "
                                                                     "mechanism file realizing it (springs for a "
                                                                     "stiffness, joints for a compliance; screw "
                                                                     "elements only where O3 needs them).")] = None):
    """Say what a spec's behaviour is (3×3 or 6×6) and which element types realize it: for 6×6
    the PSD rank, ρ, line springs / revolute joints, the screw elements needed (j*) and ε_min."""
    from .classify import classify_command  # start-up: only this command loads it

    raise typer.Exit(classify_command(spec, as_json, write_mechanism))


@_command("csynth draw chain.mechanism.yaml -o chain.svg")
def draw(mech: Annotated[Path, typer.Argument(help="Mechanism file (YAML).", show_default=False, readable=False,
                                              metavar="MECH")],
         output: Annotated[Optional[Path], typer.Option("-o", "--output", metavar="FILE", help="Diagram to "
                                                        "write, SVG, PNG or PDF by its suffix (default: <mechanism "
                                                        "stem>.svg in the current folder).")] = None,
         view: Annotated[str, typer.Option("--view", metavar="VIEW", help=_VIEW_HELP)] = "construction",
         quiet: QuietOpt = False):
    """Redraw the diagram of a mechanism file (SVG, PNG or PDF): its construction, or the build view;
    a spatial file (space: spatial): its 3-D view, three projections and numbers. A file that does
    not realize its target is drawn without its construction, "not realized (ε = …)" in the title."""

    # start-up: only this command loads it
    from compliance_synth.schemas.atomic import OutputError, same_file, write_atomically

    _check_view("--view", view)

    target = output or Path(f"{stem_of(mech.name)}.svg")
    clash = same_file([mech, target], "the diagram needs its own path")
    if clash:
        _fail(clash, 2)
    try:
        from compliance_synth.service.outputs import diagram_of  # start-up: only this command loads it

        picture = diagram_of(mech, target, view)
    except CsynthError as exc:
        _fail(str(exc), exc.exit_code)
    except Exception as exc:  # a defect or an undrawable file: still one line, never a traceback
        _fail(f"{mech}: cannot draw: {type(exc).__name__}: {exc}", 2)
    try:
        write_atomically({target: picture})
    except OutputError as exc:
        _fail(str(exc), 2)
    if not quiet:
        typer.echo(f"wrote {target}")


@_command("csynth schema --out schemas")
def schema(out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Folder for spec.schema.json, "
                                                       "mechanism.schema.json and spatial_mechanism.schema.json "
                                                       "(default: print one JSON object on stdout).")] = None,
           quiet: QuietOpt = False):
    """Export the JSON Schemas of the spec, mechanism and spatial mechanism files."""
    import json

    from compliance_synth.schemas.export import json_schemas  # start-up: only this command loads it

    from compliance_synth.schemas.atomic import OutputError, write_atomically  # start-up: only this command loads it

    schemas = json_schemas()
    if out is None:
        typer.echo(json.dumps(schemas, indent=2, sort_keys=True))
        return
    try:
        if out.exists() and not out.is_dir():
            _fail(f"{out}: not a folder", 2)
        out.mkdir(parents=True, exist_ok=True)  # as `batch --out` does
    except OSError as exc:
        _fail(f"{out}: cannot create the folder: {exc.strerror or exc}", 2)
    try:
        write_atomically({out / f"{key}.schema.json": json.dumps(value, indent=2, sort_keys=True) + "\n"
                          for key, value in schemas.items()})
    except OutputError as exc:
        _fail(str(exc), 2)
    if not quiet:
        typer.echo(f"wrote {out / 'spec.schema.json'}, {out / 'mechanism.schema.json'} and "
                   f"{out / 'spatial_mechanism.schema.json'}")


@_command("csynth batch examples --out out --junit out/junit.xml --report out/report.json")
def batch(inputs: Annotated[list[Path], typer.Argument(help="Spec files or folders (searched recursively "
                                                       "for *.yaml / *.yml).", show_default=False,
                                                       metavar="PATH...")],
          out: Annotated[Path, typer.Option("--out", metavar="DIR", help="Output folder.")],
          jobs: Annotated[Optional[int], typer.Option("--jobs", min=1, metavar="N", help="Worker processes "
                                                      "(default: the CPUs available).")] = None,
          no_svg: NoSvgOpt = False,
          report: Annotated[Optional[Path], typer.Option("--report", metavar="R.json",
                                                         help="JSON report to write.")] = None,
          junit: Annotated[Optional[Path], typer.Option("--junit", metavar="J.xml",
                                                        help="JUnit XML to write.")] = None,
          exclude: Annotated[Optional[list[str]], typer.Option("--exclude", metavar="GLOB",
                                                               help="Skip files in the folders whose relative "
                                                               "path or name matches GLOB (repeatable).")] = None,
          timeout: Annotated[Optional[float], typer.Option("--timeout", metavar="S", help="Stop a spec "
                                                           "still running after S seconds (status timeout; "
                                                           "default: no limit).")] = None,
          quiet: QuietOpt = False):
    """Synthesize every spec (each names its mechanism:) into --out; exit 1 if any failed."""
    from .batch import run_batch  # start-up: only this command loads it

    raise typer.Exit(run_batch(inputs, out, jobs, no_svg, report, junit, tuple(exclude or ()), timeout, quiet))


class _StdoutFailed(Exception):
    """Writing to stdout failed (raised instead of the OSError, which click would turn into exit 1)."""

    def __init__(self, error: OSError):
        super().__init__(str(error))
        self.error = error


class _GuardedStdout:
    """``sys.stdout`` whose write/flush failures reach :func:`main` as :class:`_StdoutFailed`."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text):
        try:
            return self._stream.write(text)
        except OSError as exc:
            raise _StdoutFailed(exc) from None

    def flush(self):
        try:
            return self._stream.flush()
        except OSError as exc:
            raise _StdoutFailed(exc) from None

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _invoked(commands, argv):
    """The commands typer builds for this run: only the one named by ``argv[1]`` when it names one
    (typer builds every command's Click object, ~2 ms each, and a run dispatches to one); all of
    them otherwise (``csynth``, ``csynth --help``, a misspelt command, shell completion), so that
    help, suggestions and completion see every command."""
    if len(argv) < 2 or any(var.endswith("_COMPLETE") for var in os.environ):
        return commands
    from typer.main import get_command_name

    picked = [c for c in commands if (c.name or get_command_name(c.callback.__name__)) == argv[1]]
    return picked or commands


def main():  # console script entry point
    import gc

    # No cyclic garbage collection in a command's run: start-up creates some 10^5 objects (numpy,
    # pydantic, typer, the models) that the collector would scan again and again (~3 % of a
    # process) and frees nothing; one spec's work makes little cyclic garbage and the process
    # ends.  `csynth batch`, which runs long, turns it back on (cli/batch.py, run_batch).
    gc.disable()
    # Set before numpy is first imported (in the commands): 3x3 algebra gains nothing from BLAS
    # threads (batch workers get the same), and starting them and their spinning costs each run
    # CPU time; the results are the same.  Pydantic plugins (entry points of the `pydantic`
    # group) are not loaded for csynth's own file models: finding them imports importlib.metadata
    # and reads every installed package's metadata (~3 % of a run).  A value the user set stays.
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    if "_CSYNTH_COMPLETE" in os.environ:  # a shell asks for completions: typer's shell classes, for that only
        from typer.completion import completion_init

        completion_init()

    signals.install()  # SIGTERM, SIGHUP ...: an exception, so temporary files and workers are cleaned up
    stdout = sys.stdout
    sys.stdout = _GuardedStdout(stdout)
    commands = app.registered_commands
    app.registered_commands = _invoked(commands, sys.argv)
    try:
        try:
            app()
        finally:
            app.registered_commands = commands
            sys.stdout.flush()  # a closed or full stdout fails here, not in the interpreter's exit
            sys.stdout = stdout
    except signals.Terminated as terminated:
        signals.die(terminated.signum)
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    except _StdoutFailed as failed:
        sys.stdout = stdout
        _silence_stdout()
        if isinstance(failed.error, BrokenPipeError):  # `| head -0`: the reader left; the shell's status
            sys.exit(141)
        typer.echo(f"csynth: cannot write to standard output: {failed.error.strerror or failed.error}",
                   err=True)  # `> /dev/full`
        sys.exit(2)
    except Exception as exc:  # a defect of csynth: still one line, never a traceback
        typer.echo(f"csynth: internal error: {type(exc).__name__}: {exc}", err=True)
        sys.exit(2)


def _silence_stdout():
    """Point stdout at /dev/null so the interpreter's own final flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    main()
