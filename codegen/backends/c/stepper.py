"""The C stepper file of one formulation: its kernels inlined into the C engine's time loop.

The loop that :mod:`ancf_runtime.cstepper` drives is formulation-independent and hand-written
C, ``ancf_runtime/solvers/cengine/stepper_core.h`` (CORE_HEADER) and the headers it includes:
assembly into the reduced band matrix, a banded LU with partial pivoting, Newton (full or
modified), generalized-alpha, the energy-conserving scheme, RK4, step cuts and regrowth, and
the names of its arrays (the layout). What varies is generated here: one C file per
formulation variant (``stepper_<module>.c``) defines the variant's ``elastic_force`` and
``elastic_energy`` kernels as the header's kernel interface (``element_force``,
``element_energy``), printed from the same KernelSpecs by the same C backend as the kernel
module (no math is derived here; a module's extra per-element inputs are packed into the
interface's one ``extra`` row per element), names the prefix of the entry points and includes the
header, which exports them. The compiler sees one translation unit per variant, so the kernels
stay inlined.
"""

from __future__ import annotations

from dataclasses import replace

import sympy as sp

from ...contract import STEPPER_PATTERN
from ...program import Argument, Assignment, KernelSpec, ModuleSpec, Section
from ..base import KernelView, header_line
from .emitter import TEMPLATES, CBackend

CORE_HEADER = "stepper_core.h"

#: The kernel interface of CORE_HEADER: the argument names of its element kernel prototypes.
#: EXTRA is one row per element of every further per-element input of the module (a user
#: formulation's parameters, say), packed in the order of the force kernel's signature.
_STANDARD = ("e", "length", "youngs_modulus", "area", "second_moment", "extra")
KERNEL_INTERFACE = {
    "elastic_force": (*_STANDARD, "force", "jacobian"),
    "elastic_energy": (*_STANDARD, "energy"),
}
EXTRA = "extra"


def file_name(module_name: str) -> str:
    """File of a variant's stepper, e.g. ``stepper_elastic_gl_exact_full.c``."""
    return STEPPER_PATTERN.format(module=module_name)


def extra_inputs(kernel: KernelSpec) -> tuple[Argument, ...]:
    """The kernel's inputs after the standard ones of the interface, in signature order."""
    standard = KERNEL_INTERFACE[kernel.name][: KERNEL_INTERFACE[kernel.name].index(EXTRA)]
    return kernel.inputs[len(standard) :]


def _kernel(module: ModuleSpec, name: str) -> KernelSpec:
    """The module's kernel, checked against the argument order of the kernel interface: its
    standard inputs, any extra inputs, then its outputs."""
    kernel = next((k for k in module.kernels if k.name == name), None)
    if kernel is None:
        raise ValueError(f"module {module.name} has no kernel {name!r}")
    interface = KERNEL_INTERFACE[name]
    split = interface.index(EXTRA)
    names = tuple(a.name for a in kernel.arguments)
    inputs = names[: len(kernel.inputs)]
    if inputs[:split] != interface[:split] or names[len(inputs) :] != interface[split + 1 :]:
        raise ValueError(
            f"{module.name}.{name} takes {names}; {CORE_HEADER} calls it with {interface}"
        )
    return kernel


def _packed(kernel: KernelSpec, extras: tuple[Argument, ...]) -> KernelSpec:
    """The kernel with the extra inputs `extras` packed into one argument EXTRA of a row per
    element (entry j of the row is the j-th scalar of the extras, in order)."""
    own = extra_inputs(kernel)
    if not {a.name for a in own} <= {a.name for a in extras}:
        raise ValueError(f"{kernel.name} takes extra inputs the force kernel does not")
    symbols = [s for a in extras for s in a.symbols()]
    packed = Argument(
        EXTRA, "input", (len(symbols),), EXTRA, "further per-element inputs, one row per element"
    )
    rename = dict(zip(symbols, packed.symbols(), strict=True))

    def section(s: Section) -> Section:
        return Section(
            s.guard,
            tuple(Assignment(a.target, a.expr.xreplace(rename)) for a in s.assignments),
            tuple(
                replace(
                    w, value=w.value.xreplace(rename) if isinstance(w.value, sp.Basic) else w.value
                )
                for w in s.writes
            ),
        )

    standard = kernel.inputs[: len(kernel.inputs) - len(own)]
    return replace(
        kernel,
        arguments=(*standard, packed, *kernel.outputs),
        sections=tuple(section(s) for s in kernel.sections),
    )


def _kernel_views(module: ModuleSpec) -> tuple[KernelView, KernelView]:
    """The C views of a variant's elastic_force and elastic_energy, extras packed."""
    if module.variant is None:
        raise ValueError("a stepper needs a formulation variant, not the common module")
    backend = CBackend()
    force, energy = _kernel(module, "elastic_force"), _kernel(module, "elastic_energy")
    extras = extra_inputs(force)
    return (
        backend.view(_packed(force, extras)),
        backend.view(_packed(energy, extras)),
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
    """File name -> C source: a stepper per variant module (none for the others)."""
    return {file_name(m.name): render_stepper(m) for m in modules if m.variant is not None}
