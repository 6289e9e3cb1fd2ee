"""Generate a kernel variant that is not shipped, into the kernel cache (needs SymPy).

A variant's folder is used only when every file matches the record written with it
(kernels.artifacts); a damaged folder is generated again, once, with a warning. When the
cache cannot be written (read-only, or its path runs through a file) the variant is generated
into a temporary folder for this process instead.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import shutil
import tempfile
from pathlib import Path
from types import ModuleType

from .artifacts import discard, folder_problem, install_folder, is_damage, warn_once
from .manifest import ABI_VERSION, manifest
from .paths import cache_dir, scratch_dir, unwritable_cache_warning


class KernelUnavailable(RuntimeError):
    """Kernels that cannot be loaded here. setting: what the user can change about it,
    "backend" (the C backend was asked for and does not work) or "formulation"."""

    def __init__(self, message: str, setting: str = "formulation") -> None:
        super().__init__(message)
        self.setting = setting


def on_demand_dir(module_name: str) -> Path:
    key = hashlib.sha256(
        f"{manifest()['generator_version']}|{ABI_VERSION}|{module_name}".encode()
    ).hexdigest()
    return cache_dir() / "variants" / key[:24]


def import_generator() -> ModuleType:
    """This runtime's generator (needs SymPy): the codegen/ of its own checkout when it runs from
    one (as codegen, or as an editable ancf_codegen), else the installed ancf_codegen, else a
    codegen/ on the path. Another checkout's generator could write files of another layout."""
    checkout = Path(__file__).resolve().parents[2] / "codegen" / "__init__.py"
    for name in ("codegen", "ancf_codegen"):
        spec = importlib.util.find_spec(name)
        if spec is not None and spec.origin and Path(spec.origin).resolve() == checkout:
            break
    else:
        name = "ancf_codegen" if importlib.util.find_spec("ancf_codegen") else "codegen"
    generator = importlib.import_module(name)
    if not hasattr(generator, "GENERATOR_VERSION"):
        raise ImportError(f"the package named {name} is not the ancf generator")
    importlib.import_module(f"{name}.generate")
    return generator


def generate_on_demand(
    module_name: str,
    axial: str,
    bending: str,
    quadrature: str,
    wanted: str | None = None,
    reference: str = "straight",
) -> Path:
    """Generate a non-standard variant (and its damping module) into the cache (needs SymPy);
    returns its folder. wanted: the module that must be there (default: the variant's);
    reference: "curved" for a curved-reference variant."""
    folder = on_demand_dir(module_name)
    needed = (f"{wanted or module_name}.py", f"{wanted or module_name}.c")
    problem = folder_problem(folder, needed)
    if not problem:
        return folder
    try:
        generator = import_generator()
    except ImportError as error:
        raise KernelUnavailable(
            f"kernel variant axial={axial!r} bending={bending!r} quadrature={quadrature!r} is not shipped "
            f"in generated/, and generating it needs SymPy ({error}). Install the generator with "
            f"`pip install 'ancf[codegen]'`, or run `python -m codegen --variant {axial} {bending} {quadrature} "
            f"--out {folder}` in a checkout."
        ) from error
    if is_damage(problem):
        warn_once(f"the cached kernel variant {folder} is damaged ({problem}); generating it again")
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=folder.parent))
    except OSError as error:  # read-only, or the cache path runs through a file
        folder = scratch_dir() / "variants" / module_name
        warn_once(unwritable_cache_warning(error))
        if not folder_problem(folder, needed):
            return folder
        folder.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=folder.parent))
    try:
        if reference == "straight":  # the entry point every generator version has
            generator.generate.generate_variant_files(axial, bending, quadrature, staging)
        else:
            generator.generate.generate_variant_files(
                axial, bending, quadrature, staging, reference=reference
            )
        if problem != "missing":  # damaged, or an older folder without every file
            discard(folder)
        install_folder(staging, folder)
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
    problem = folder_problem(folder, needed)
    if problem:
        raise KernelUnavailable(
            f"the kernel variant {folder} is damaged after generating it ({problem})"
        )
    return folder
