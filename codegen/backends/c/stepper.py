"""The C stepper file of one formulation: its kernels inlined into the C engine's time loop.

The loop that :mod:`ancf_runtime.cstepper` drives is formulation-independent and hand-written
C, ``ancf_runtime/solvers/cengine/stepper_core.h`` (CORE_HEADER) and the headers it includes:
assembly into the reduced band matrix, a banded LU with partial pivoting, Newton (full or
modified), generalized-alpha, the energy-conserving scheme, RK4, step cuts and regrowth, and
the names of its arrays (the layout). What varies is generated here: one C file per
formulation variant (``stepper_<module>.c``) defines the variant's ``elastic_force`` and
``elastic_energy`` kernels as the header's kernel interface (``element_force``,
``element_energy``), printed from the same KernelSpecs by the same C backend as the kernel
module (no math is derived here), names the prefix of the entry points and includes the
header, which exports them. The compiler sees one translation unit per variant, so the kernels
stay inlined.
"""

from __future__ import annotations

from ...contract import STEPPER_PATTERN
from ...program import KernelSpec, ModuleSpec
from ..base import KernelView, header_line
from .emitter import TEMPLATES, CBackend

CORE_HEADER = "stepper_core.h"

#: The kernel interface of CORE_HEADER: the argument names of its element kernel prototypes.
KERNEL_INTERFACE = {
    "elastic_force": (
        "e",
        "length",
        "youngs_modulus",
        "area",
        "second_moment",
        "force",
        "jacobian",
    ),
    "elastic_energy": ("e", "length", "youngs_modulus", "area", "second_moment", "energy"),
}


def file_name(module_name: str) -> str:
    """File of a variant's stepper, e.g. ``stepper_elastic_gl_exact_full.c``."""
    return STEPPER_PATTERN.format(module=module_name)


def _kernel(module: ModuleSpec, name: str) -> KernelSpec:
    """The module's kernel, checked against the argument order of the kernel interface."""
    kernel = next((k for k in module.kernels if k.name == name), None)
    if kernel is None:
        raise ValueError(f"module {module.name} has no kernel {name!r}")
    names = tuple(a.name for a in kernel.arguments)
    if names != KERNEL_INTERFACE[name]:
        raise ValueError(
            f"{module.name}.{name} takes {names}; {CORE_HEADER} calls it with {KERNEL_INTERFACE[name]}"
        )
    return kernel


def _kernel_views(module: ModuleSpec) -> tuple[KernelView, KernelView]:
    """The C views of a variant's elastic_force and elastic_energy."""
    if module.variant is None:
        raise ValueError("a stepper needs a formulation variant, not the common module")
    backend = CBackend()
    return (
        backend.view(_kernel(module, "elastic_force")),
        backend.view(_kernel(module, "elastic_energy")),
    )


def render_stepper(module: ModuleSpec) -> str:
    """C source of the stepper of one variant module (it includes CORE_HEADER)."""
    force, energy = _kernel_views(module)
    return TEMPLATES.get_template("stepper.c.j2").render(
        header=header_line(module),
        module=module,
        prefix=f"ancf_stepper_{module.name}_",
        core_header=CORE_HEADER,
        force=force,
        energy=energy,
    )


def emit(modules: list[ModuleSpec]) -> dict[str, str]:
    """File name -> C source: a stepper per straight variant module (none for the others: a
    curved variant's kernels take a per-element reference the engine does not carry)."""
    return {
        file_name(m.name): render_stepper(m)
        for m in modules
        if m.variant is not None and not m.variant.curved
    }
