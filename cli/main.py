"""The ``csynth`` command line (DESIGN.md "CLI").  Thin: parse, load, call, write, print.

Heavy imports (numpy, pydantic, yaml, matplotlib) happen inside the commands, so
``csynth --help`` stays fast.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from typer.core import TyperGroup


class _OneLineErrors(TyperGroup):
    """Usage errors (bad options, missing arguments) as one line on stderr, exit 2."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        from typer import _click  # the click that typer vendors (there is no other)

        try:
            rv = super().main(args=args, prog_name=prog_name, complete_var=complete_var,
                              standalone_mode=False, **extra)
        except _click.exceptions.NoArgsIsHelpError as exc:
            exc.show()
            rv = exc.exit_code
        except _click.exceptions.ClickException as exc:
            message = " ".join(exc.format_message().split())
            command = exc.ctx.command_path if getattr(exc, "ctx", None) else (prog_name or "csynth")
            typer.echo(f"{command}: {message}", err=True)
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
    help="Synthesize planar compliant mechanisms (5-joint serial, 5-spring parallel) that "
    "realize a given compliance or stiffness (Huang & Schimmels 2019).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

SpecArg = Annotated[Path, typer.Argument(help="Spec file (YAML).", show_default=False, readable=False)]
OutOpt = Annotated[Optional[Path], typer.Option("-o", "--output", help="Mechanism file to write "
                                                "[default: <spec stem>.mechanism.yaml]")]
SvgOpt = Annotated[Optional[Path], typer.Option("--svg", help="Diagram to write [default: <spec stem>.svg]")]
NoSvgOpt = Annotated[bool, typer.Option("--no-svg", help="Do not draw a diagram.")]
SeedOpt = Annotated[Optional[int], typer.Option("--seed", min=0, help="Sampler seed (overrides the spec's).")]
DesignsOpt = Annotated[int, typer.Option("--designs", min=1, max=100, help="Write the N best distinct designs "
                                         "(design k > 1 as <name>-k.mechanism.yaml / <name>-k.svg).")]
RoundOpt = Annotated[int, typer.Option("--round-values", min=1, max=17, help="Significant digits for the "
                                       "quality report's rounding error.")]


def _fail(lines: str, code: int):
    for line in str(lines).splitlines() or [""]:
        typer.echo(line, err=True)
    raise typer.Exit(code)


def _numbered(path: Path, k: int) -> Path:
    """``name.mechanism.yaml`` -> ``name-k.mechanism.yaml`` (design k of --designs)."""
    name = path.name
    for suffix in (".mechanism.yaml", ".yaml", ".yml", ".svg"):
        if name.endswith(suffix):
            return path.with_name(f"{name[: -len(suffix)]}-{k}{suffix}")
    return path.with_name(f"{name}-{k}")


def _synthesize_command(kind: str, spec: Path, output, svg, no_svg, seed, designs=1, round_digits=3):
    from .pipeline import OutputError, synthesize_spec, write_atomically

    if svg is not None and no_svg:
        _fail("--svg and --no-svg exclude each other", 2)
    stem = spec.name.rsplit(".", 1)[0] if "." in spec.name else spec.name
    mech_path = output or Path(f"{stem}.mechanism.yaml")
    svg_path = svg or Path(f"{stem}.svg")
    paths = [(mech_path, svg_path)] + [(_numbered(mech_path, k), _numbered(svg_path, k))
                                       for k in range(2, designs + 1)]
    if no_svg:
        paths = [(m, None) for m, _ in paths]
    roles = [(spec, "the spec")]
    for k, (m, v) in enumerate(paths, start=1):
        design = "the " if k == 1 else f"design {k}'s "
        roles.append((m, f"{design}mechanism file" + (" (-o)" if k == 1 else "")))
        if v is not None:
            roles.append((v, f"{design}diagram" + (" (--svg)" if k == 1 else "")))
    seen = {}  # realpath: ./x, d/../x and symlinks are the same file (inputs too)
    for p, role in roles:
        first = seen.setdefault(os.path.realpath(p), role)
        if first != role:
            _fail(f"{p}: {role} would be the same file as {first}: each output needs its own path", 2)
    outcome = synthesize_spec(spec, kind, seed=seed, svg=not no_svg, designs=designs,
                              round_digits=round_digits)
    if outcome.exit_code:
        _fail(outcome.message, outcome.exit_code)
    texts = [(outcome.mechanism_text, outcome.svg_text), *(outcome.extra_designs or [])]
    files = []
    for (m, v), (text, picture) in zip(paths, texts):
        files.append((m, text))
        if v is not None:
            files.append((v, picture))
    try:
        write_atomically(files)
    except OutputError as exc:
        _fail(str(exc), 2)
    names = " and ".join(str(p) for p, _ in files)
    typer.echo(f"{spec}: realized (ε = {outcome.epsilon:.2e} ≤ τ = {outcome.tolerance:.2e}); wrote {names}")


@app.command()
def serial(spec: SpecArg, output: OutOpt = None, svg: SvgOpt = None, no_svg: NoSvgOpt = False,
           seed: SeedOpt = None, designs: DesignsOpt = 1, round_values: RoundOpt = 3):
    """Synthesize a five-joint serial mechanism realizing the spec's compliance."""
    _synthesize_command("serial", spec, output, svg, no_svg, seed, designs, round_values)


@app.command()
def parallel(spec: SpecArg, output: OutOpt = None, svg: SvgOpt = None, no_svg: NoSvgOpt = False,
             seed: SeedOpt = None, designs: DesignsOpt = 1, round_values: RoundOpt = 3):
    """Synthesize a five-spring parallel mechanism realizing the spec's stiffness."""
    _synthesize_command("parallel", spec, output, svg, no_svg, seed, designs, round_values)


@app.command()
def verify(mech: Annotated[Path, typer.Argument(help="Mechanism file (YAML).", show_default=False, readable=False)],
           tol: Annotated[Optional[float], typer.Option("--tol", help="Tolerance on ε instead of τ.")] = None,
           as_json: Annotated[bool, typer.Option("--json", help="Print the report as JSON.")] = False,
           round_values: RoundOpt = 3):
    """Check a mechanism file against its target; exit 1 when it does not realize it."""
    from .reports import verify_file

    code = verify_file(mech, tol, as_json, round_values)
    raise typer.Exit(code)


@app.command()
def draw(mech: Annotated[Path, typer.Argument(help="Mechanism file (YAML).", show_default=False, readable=False)],
         output: Annotated[Optional[Path], typer.Option("-o", "--output", help="SVG to write "
                                                        "[default: <mechanism stem>.svg]")] = None):
    """Redraw the construction diagram of a mechanism file."""
    from compliance_synth.errors import CsynthError

    from .pipeline import OutputError, same_file, write_atomically

    try:
        from compliance_synth.diagram import render_svg
        from compliance_synth.schemas.mechanism import load_mechanism

        mechanism = load_mechanism(mech)
        svg = render_svg(mechanism.model_dump(exclude_none=True))
    except CsynthError as exc:
        _fail(str(exc), exc.exit_code)
    except Exception as exc:  # a defect or an undrawable file: still one line, never a traceback
        _fail(f"{mech}: cannot draw: {type(exc).__name__}: {exc}", 2)
    name = mech.name
    for suffix in (".mechanism.yaml", ".yaml", ".yml"):
        if name.endswith(suffix):
            name = name[: -len(suffix)]
            break
    target = output or Path(f"{name}.svg")
    clash = same_file([mech, target], "the diagram needs its own path")
    if clash:
        _fail(clash, 2)
    try:
        write_atomically({target: svg})
    except OutputError as exc:
        _fail(str(exc), 2)
    typer.echo(f"wrote {target}")


@app.command()
def schema(out: Annotated[Optional[Path], typer.Option("--out", help="Folder for spec.schema.json "
                                                       "and mechanism.schema.json")] = None):
    """Export the JSON Schemas of the spec and mechanism files."""
    import json

    from compliance_synth.schemas.export import json_schemas

    from .pipeline import OutputError, write_atomically

    schemas = json_schemas()
    if out is None:
        typer.echo(json.dumps(schemas, indent=2, sort_keys=True))
        return
    if out.exists() and not out.is_dir():
        _fail(f"{out}: not a folder", 2)
    try:
        out.mkdir(parents=True, exist_ok=True)  # as `batch --out` does
    except OSError as exc:
        _fail(f"{out}: cannot create the folder: {exc.strerror or exc}", 2)
    try:
        write_atomically({out / f"{key}.schema.json": json.dumps(value, indent=2, sort_keys=True) + "\n"
                          for key, value in schemas.items()})
    except OutputError as exc:
        _fail(str(exc), 2)
    typer.echo(f"wrote {out / 'spec.schema.json'} and {out / 'mechanism.schema.json'}")


@app.command()
def batch(inputs: Annotated[list[Path], typer.Argument(help="Spec files or folders (searched recursively "
                                                       "for *.yaml / *.yml).", show_default=False)],
          out: Annotated[Path, typer.Option("--out", help="Output folder.")],
          jobs: Annotated[Optional[int], typer.Option("--jobs", min=1, help="Worker processes "
                                                      "[default: number of CPUs]")] = None,
          no_svg: NoSvgOpt = False,
          report: Annotated[Optional[Path], typer.Option("--report", help="JSON report to write.")] = None,
          junit: Annotated[Optional[Path], typer.Option("--junit", help="JUnit XML to write.")] = None):
    """Synthesize every spec (each names its mechanism:) into --out; exit 1 if any failed."""
    from .batch import run_batch

    raise typer.Exit(run_batch(inputs, out, jobs, no_svg, report, junit))


def main():  # console script entry point
    try:
        app()
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)


if __name__ == "__main__":
    main()
