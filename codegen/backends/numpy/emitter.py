"""The NumPy module of a ModuleSpec: ``<module>.py``, vectorized over elements in chunks."""

from __future__ import annotations

from pathlib import Path

import sympy as sp

from ...contract import ABI_VERSION, ModelVariant
from ...program import Argument, KernelSpec, ModuleSpec
from ..base import Backend, header_line, template_environment
from .printer import numpy_code

_TEMPLATES = template_environment(Path(__file__).parent / "templates")


class NumpyBackend(Backend):
    """Binds inputs as rows of a transposed chunk; writes outputs row-contiguously."""

    code = staticmethod(numpy_code)

    def signature(self, kernel: KernelSpec) -> str:
        return ", ".join(a.name + ("=None" if a.optional else "") for a in kernel.arguments)

    def bind(self, arg: Argument, used: set[sp.Symbol]) -> list[str]:
        symbols = [s for s in arg.symbols() if s in used]
        if not symbols:
            return []
        if not arg.shape:
            return [f"{symbols[0].name} = {arg.name}[start:stop]"]
        block = f"{arg.name}_rows"
        lines = [f"{block} = np.ascontiguousarray({arg.name}[start:stop].T)"]
        lines += [f"{s.name} = {block}[{arg.symbols().index(s)}]" for s in symbols]
        return lines

    def assign(self, target: str, value: str) -> str:
        return f"{target} = {value}"

    def open_output(self, arg: Argument) -> list[str]:
        # Rows are written contiguously, then stored with one transposed copy: strided
        # column writes into (n, 8, 8) cost more than the arithmetic.
        return [f"{arg.name}_rows = np.empty(({arg.size}, stop - start))"] if arg.shape else []

    def close_output(self, arg: Argument) -> list[str]:
        if not arg.shape:
            return []
        return [
            f"{arg.name}[start:stop] = {arg.name}_rows.T.reshape(stop - start, {', '.join(map(str, arg.shape))})"
        ]

    def write(self, arg: Argument, flat: int, index: tuple[int, ...], value: str) -> str:
        if not arg.shape:
            return f"{arg.name}[start:stop] = {value}"
        return f"{arg.name}_rows[{flat}] = {value}"


def _variant_keys(variant: ModelVariant) -> tuple[str, ...]:
    """The keys of VARIANT: the reference only where it is not straight."""
    keys = ("axial", "bending", "quadrature")
    return (*keys, "reference") if variant.curved else keys


def _variant_literal(variant: ModelVariant | None) -> str:
    if variant is None:
        return "None"
    return "{" + ", ".join(f'"{k}": "{getattr(variant, k)}"' for k in _variant_keys(variant)) + "}"


def render_module(module: ModuleSpec) -> str:
    """Python source of one module."""
    return _TEMPLATES.get_template("module.py.j2").render(
        header=header_line(module),
        module=module,
        abi_version=ABI_VERSION,
        variant_literal=_variant_literal(module.variant),
        kernels=[NumpyBackend().view(k) for k in module.kernels],
    )


def emit(modules: list[ModuleSpec]) -> dict[str, str]:
    """File name -> text: ``<module>.py`` of each module."""
    return {f"{m.name}.py": render_module(m) for m in modules}
