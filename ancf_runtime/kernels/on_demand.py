"""Generate a kernel variant that is not shipped, into the kernel cache (needs SymPy)."""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.util
import os
import shutil
import tempfile
from pathlib import Path
from types import ModuleType

from .manifest import ABI_VERSION, manifest
from .paths import cache_dir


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
    wanted = wanted or module_name
    if (folder / f"{wanted}.py").exists() and (folder / f"{wanted}.c").exists():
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
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=folder.parent))
    try:
        if reference == "straight":  # the entry point every generator version has
            generator.generate.generate_variant_files(axial, bending, quadrature, staging)
        else:
            generator.generate.generate_variant_files(
                axial, bending, quadrature, staging, reference=reference
            )
        with contextlib.suppress(OSError):  # another process won the race; its folder is equivalent
            os.replace(staging, folder)
        if staging.exists():  # an older folder without every file: add the missing ones
            for path in staging.iterdir():
                with contextlib.suppress(OSError):
                    if not (folder / path.name).exists():
                        os.replace(path, folder / path.name)
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
    return folder
