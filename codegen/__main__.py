"""Regenerate generated/ (``python -m codegen``) or check it is current (``--check``).

``--formulation FILE --out DIR`` generates a user formulation's kernels (docs/formulations.md)
into DIR, for inspection, after the same checks the runtime runs before its first use."""

from __future__ import annotations

import argparse
import difflib
import sys
import tempfile
from pathlib import Path

from .checks import LIMITS, WHAT
from .contract import AXIAL_MODELS, BENDING_MODELS, QUADRATURES, ModelVariant
from .formulation import FormulationError
from .generate import generate_formulation_files, generate_standard, generate_variant

REPO_GENERATED = Path(__file__).resolve().parent.parent / "generated"


def _compare(expected: Path, actual: Path) -> list[str]:
    """Unified diffs between two generated trees; empty when identical."""
    diffs: list[str] = []
    names = sorted(
        {p.name for p in expected.iterdir() if p.is_file()}
        | {p.name for p in actual.iterdir() if p.is_file()}
    )
    for name in names:
        if name == "__pycache__":
            continue
        a, b = expected / name, actual / name
        old = a.read_text().splitlines(keepends=True) if a.exists() else []
        new = b.read_text().splitlines(keepends=True) if b.exists() else []
        if old != new:
            diffs.extend(difflib.unified_diff(old, new, f"generated/{name}", f"regenerated/{name}"))
    return diffs


def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit code (1: --check found generated/ stale)."""
    parser = argparse.ArgumentParser(prog="python -m codegen", description=__doc__)
    parser.add_argument(
        "--check", action="store_true", help="regenerate into a temporary folder and diff"
    )
    parser.add_argument(
        "--out", type=Path, default=REPO_GENERATED, help="output folder (default: generated/)"
    )
    parser.add_argument(
        "--variant",
        nargs=3,
        metavar=("AXIAL", "BENDING", "QUADRATURE"),
        help=f"generate one variant only; AXIAL in {AXIAL_MODELS}, BENDING in {BENDING_MODELS}, "
        f"QUADRATURE in {QUADRATURES}",
    )
    parser.add_argument(
        "--formulation",
        type=Path,
        metavar="FILE",
        help="generate and check a user formulation's kernels into --out (docs/formulations.md)",
    )
    parser.add_argument(
        "--quadrature",
        choices=QUADRATURES,
        default="full",
        help="the Gauss rules of --formulation (default: full)",
    )
    args = parser.parse_args(argv)
    if args.formulation:
        return _formulation(args.formulation, args.quadrature, args.out, parser)
    if args.variant:
        try:
            variant = ModelVariant(*args.variant)
        except ValueError as error:
            parser.error(str(error))
        written = generate_variant(variant, args.out)
        print("\n".join(str(p) for p in written))
        return 0
    if args.check:
        with tempfile.TemporaryDirectory() as tmp:
            generate_standard(Path(tmp))
            diffs = _compare(args.out, Path(tmp))
        if diffs:
            sys.stdout.writelines(diffs)
            print(
                f"\ngenerated/ is stale: run `python -m codegen` and commit the result ({args.out})"
            )
            return 1
        print(f"generated/ is up to date ({args.out})")
        return 0
    written = generate_standard(args.out)
    print(f"wrote {len(written)} files to {args.out}")
    return 0


def _formulation(path: Path, quadrature: str, out: Path, parser) -> int:
    """Generate and check a user formulation into out; 1 (the message on stderr) if it fails."""
    if out == REPO_GENERATED:
        parser.error("--formulation writes into the folder given by --out, never generated/")
    try:
        record = generate_formulation_files(path, quadrature, out)
    except FormulationError as error:
        print(error, file=sys.stderr)
        return 1
    print(
        f"{record['module']}: {record['file']} (sha256 {record['sha256'][:12]}), {quadrature} quadrature"
    )
    for name, value in record["checks"].items():
        skipped = record["skipped"].get(name)
        shown = f"skipped: {skipped}" if skipped else f"{value:.2e} (limit {LIMITS[name]:g}) ok"
        print(f"  check {name:<10} {shown}: {WHAT[name]}")
    print("\n".join(str(p) for p in sorted(out.iterdir()) if p.is_file()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
