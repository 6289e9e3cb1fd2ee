"""User formulations: a Python file of energy densities (docs/formulations.md), its kernels
generated, checked and cached on first use.

The runtime reads the file's PARAMETERS without running it (a literal dict, read with ``ast``),
so that a scene's parameters are checked before anything is generated; generating needs the
generator (SymPy). The cache key covers the generator version, the kernel ABI, the SymPy
version, the file's content and the quadrature. The generator emits and checks the kernels in
a temporary folder (codegen/checks.py); they are moved into the cache, atomically, only after
every check passed, so nothing is written to the cache for a formulation that fails.
"""

from __future__ import annotations

import ast
import contextlib
import hashlib
import importlib.metadata
import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from .manifest import ABI_VERSION, manifest
from .modules import KernelModule, load_folder
from .on_demand import KernelUnavailable, import_generator
from .paths import cache_dir

RECORD = "formulation.json"  # written by the generator next to the kernels it checked


class FormulationUnavailable(KernelUnavailable):
    """A user formulation that cannot be used: a mistake in its file, a failed check, or no
    generator. The message is one line naming the file."""

    def __init__(self, message: str) -> None:
        super().__init__(" ".join(message.split()), setting="formulation_file")


def shown_path(path: Path) -> str:
    """The path relative to the working directory when it is inside it, else absolute."""
    resolved = path.resolve()
    try:
        return str(resolved.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(resolved)


@dataclass(frozen=True)
class FormulationSource:
    """A formulation file as the runtime sees it: its content hash and declared parameters."""

    path: Path
    sha256: str
    parameters: tuple[tuple[str, str], ...]  # (name, unit) in declared order

    @property
    def units(self) -> dict[str, str]:
        return dict(self.parameters)


def _declared_parameters(tree: ast.Module, shown: str) -> tuple[tuple[str, str], ...]:
    """PARAMETERS = {name: unit} at the top level, read as a literal; () if there is none."""
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "PARAMETERS" for t in node.targets
        ):
            try:
                value = ast.literal_eval(node.value)
            except ValueError:
                value = None
            if not isinstance(value, dict) or not all(
                isinstance(k, str) and isinstance(v, str) for k, v in value.items()
            ):
                raise FormulationUnavailable(
                    f'{shown}:{node.lineno}: PARAMETERS must be a literal dict of names to units, such as {{"k": "N"}}'
                )
            return tuple(value.items())
    return ()


def read_source(path: str | Path) -> FormulationSource:
    """Read a formulation file without running it; raises FormulationUnavailable."""
    path = Path(path).resolve()
    shown = shown_path(path)
    try:
        data = path.read_bytes()
        text = data.decode("utf-8")
    except FileNotFoundError:
        raise FormulationUnavailable(f"{shown}: no such formulation file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise FormulationUnavailable(f"{shown}: cannot read the formulation: {error}") from None
    try:
        tree = ast.parse(text, str(path))
    except SyntaxError as error:
        raise FormulationUnavailable(f"{shown}:{error.lineno}: syntax error: {error.msg}") from None
    return FormulationSource(
        path, hashlib.sha256(data).hexdigest(), _declared_parameters(tree, shown)
    )


def sympy_version() -> str:
    """The installed SymPy's version, without importing it; raises FormulationUnavailable."""
    try:
        return importlib.metadata.version("sympy")
    except importlib.metadata.PackageNotFoundError:
        raise FormulationUnavailable(
            "user formulations are generated on first use and that needs SymPy: install the "
            "generator with `pip install 'ancf[codegen]'`"
        ) from None


def formulation_dir(source: FormulationSource, quadrature: str) -> Path:
    """The cache folder of a formulation's kernels (content-addressed)."""
    key = "|".join(
        (
            "formulation",
            manifest()["generator_version"],
            str(ABI_VERSION),
            sympy_version(),
            source.sha256,
            quadrature,
        )
    )
    return cache_dir() / "formulations" / hashlib.sha256(key.encode()).hexdigest()[:24]


def _generate(source: FormulationSource, quadrature: str, folder: Path) -> None:
    """Generate and check the kernels outside the cache, then move them into folder."""
    shown = shown_path(source.path)
    try:
        generator = import_generator()
    except ImportError as error:
        raise FormulationUnavailable(
            f"{shown}: generating its kernels needs the generator ({error}); install it with "
            f"`pip install 'ancf[codegen]'`, or run `python -m codegen --formulation {shown}` in a checkout"
        ) from error
    with tempfile.TemporaryDirectory(prefix="ancf-formulation-") as tmp:
        out = Path(tmp) / "kernels"
        try:
            generator.generate.generate_formulation_files(source.path, quadrature, out)
        except generator.formulation.FormulationError as error:
            raise FormulationUnavailable(str(error)) from None
        folder.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=folder.parent))
        try:
            for file in out.iterdir():
                if file.is_file():
                    shutil.copyfile(file, staging / file.name)
            with contextlib.suppress(OSError):  # another process won the race: same content
                os.replace(staging, folder)
        finally:
            if staging.exists():
                shutil.rmtree(staging, ignore_errors=True)


def load_formulation(
    path: str | Path, quadrature: str = "full", backend: str = "auto"
) -> KernelModule:
    """The elastic kernels of a user formulation file, generated and checked on first use."""
    source = read_source(path)
    folder = formulation_dir(source, quadrature)
    if not (folder / RECORD).exists():
        _generate(source, quadrature, folder)
    record = json.loads((folder / RECORD).read_text())
    module = load_folder(record["module"], folder, backend)
    module.parameter_units = dict(record["parameters"])
    return module
