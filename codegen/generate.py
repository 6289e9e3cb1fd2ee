"""The pipeline from formula to files, stage by stage.

1. derive    :mod:`.registry` lists the modules; :mod:`.symbolic` derives each kernel in SymPy
             and lowers it to a :class:`~.program.KernelSpec` (one canonical CSE).
2. emit      every backend prints every module (:data:`EMITTERS`); a backend sees KernelSpecs
             only, never SymPy derivations.
3. describe  the manifest (the runtime's view of the contract) and the kernel reference page.
4. write     each file atomically into the output folder (and prune what is no longer made).

:func:`generate_standard` runs all four for the committed generated/; :func:`generate_variant`
runs derive, emit and write for one formulation, and :func:`generate_variant_files` is the
same with plain option names: the runtime's stable entry point for on-demand generation.
:func:`generate_formulation_files` does it for a user's formulation file and checks what it
emitted (:mod:`.checks`) before it records the module.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import sympy as sp

from . import checks, docs, formulation, manifest, registry
from .backends.c import emitter as c_emitter
from .backends.c import stepper as c_stepper
from .backends.numpy import emitter as numpy_emitter
from .contract import GENERATOR_VERSION, ModelVariant
from .program import ModuleSpec

PACKAGE_INIT = '"""Generated element kernels (see the manifest). DO NOT EDIT; regenerate with `python -m codegen`."""\n'

#: Stage 2: each emitter maps the modules to {file name: text}.
EMITTERS: tuple[Callable[[list[ModuleSpec]], dict[str, str]], ...] = (
    numpy_emitter.emit,  # <module>.py
    c_emitter.emit,  # <module>.c
    c_stepper.emit,  # stepper_<module>.c of each formulation: the C engine's time loop
)


def emit(modules: list[ModuleSpec]) -> dict[str, str]:
    """Stage 2: file name -> text of every backend's files of these modules."""
    files: dict[str, str] = {}
    for emitter in EMITTERS:
        files.update(emitter(modules))
    return files


def describe(modules: list[ModuleSpec]) -> dict[str, str]:
    """Stage 3: the manifest, the kernel reference page and the package init."""
    return {
        manifest.FILE_NAME: manifest.render_manifest(modules),
        docs.FILE_NAME: docs.render_kernel_docs(modules),
        "__init__.py": PACKAGE_INIT,
    }


def _write(path: Path, text: str) -> Path:
    """Atomic write, so that readers never see a half-written kernel."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
    return path


def write(files: dict[str, str], out: Path) -> list[Path]:
    """Stage 4: every file into out (created if missing), in name order."""
    out.mkdir(parents=True, exist_ok=True)
    return [_write(out / name, files[name]) for name in sorted(files)]


def prune(out: Path, keep: Iterable[str]) -> list[Path]:
    """Remove the generated files in out (first line says DO NOT EDIT) that are not in keep."""
    keep = set(keep)
    stale = [
        p
        for p in sorted(out.iterdir())
        if p.is_file()
        and p.suffix in (".py", ".c", ".h", ".md")
        and p.name not in keep
        and "DO NOT EDIT" in p.read_text().partition("\n")[0]
    ]
    for path in stale:
        path.unlink()
    return stale


def generate_standard(out: Path) -> list[Path]:
    """The committed set: common kernels, the standard variants, the floating-frame beam,
    manifest, docs and package init; generated files no longer in the set are removed."""
    modules = registry.standard_modules()
    files = {**emit(modules), **describe(modules)}
    written = write(files, out)
    prune(out, files)
    return written


def generate_variant(variant: ModelVariant, out: Path) -> list[Path]:
    """One variant's files (NumPy, C and its C stepper) and its damping module's, e.g. into the
    on-demand kernel cache (a curved variant has none: damping takes straight references)."""
    modules = [registry.variant_module(variant)]
    if not variant.curved:
        modules.append(registry.damping_module(variant))
    return write(emit(modules), out)


def generate_variant_files(
    axial: str, bending: str, quadrature: str, out: Path, reference: str = "straight"
) -> list[Path]:
    """The stable entry point of on-demand generation: one variant by its option names (as in
    the manifest), written into out; ValueError for an unknown option."""
    return generate_variant(ModelVariant(axial, bending, quadrature, reference), Path(out))


FORMULATION_RECORD = "formulation.json"


def generate_formulation_files(
    path: str | Path, quadrature: str, out: str | Path, check: bool = True
) -> dict[str, Any]:
    """The stable entry point for user formulations (docs/formulations.md): load the file,
    derive and emit its module (NumPy, C and its C stepper) into out, run the checks of
    :mod:`.checks` on what was emitted and write FORMULATION_RECORD (module name, file, sha256,
    parameters, versions, check values); returns the record. Raises
    :class:`.formulation.FormulationError` (one line) for a mistake in the file or a failed
    check; out then holds no record, and the caller discards it."""
    loaded = formulation.load(path)
    module = formulation.derive(loaded, quadrature)
    try:
        files = emit([module])
    except Exception as error:  # a printer that cannot print what the user wrote
        raise formulation.FormulationError(
            loaded.file, f"cannot print the kernels: {type(error).__name__}: {error}"
        ) from None
    out = Path(out)
    write(files, out)
    results = checks.run_checks(out, module.name, loaded.stress_free) if check else []
    failed = next((c for c in results if not c.passed), None)
    if failed is not None:
        raise formulation.FormulationError(loaded.file, failed.failure())
    record = {
        "module": module.name,
        "file": loaded.file_name,
        "sha256": loaded.digest,
        "quadrature": quadrature,
        "parameters": dict(loaded.parameters),
        "stress_free": loaded.stress_free,
        "generator_version": GENERATOR_VERSION,
        "sympy_version": sp.__version__,
        "checks": {c.name: (None if c.skipped else c.value) for c in results},
        "skipped": {c.name: c.skipped for c in results if c.skipped},
    }
    write({FORMULATION_RECORD: json.dumps(record, indent=2, sort_keys=True) + "\n"}, out)
    return record
