"""A user formulation file: run it, check what it defines, and derive its kernel module.

    # materials/hardening.py: energies per unit reference length
    PARAMETERS = {"k": "N", "c": "N m^3"}    # name -> unit: the extra per-beam parameters

    def axial(m, p):                          # m: the measures, p: the parameters
        eps = m.stretch - 1
        return m.EA / 2 * eps**2 + p.k / 4 * eps**4

    def bending(m, p):
        return m.EI / 2 * m.curvature**2 + p.c / 4 * m.curvature**4

    STRESS_FREE = True                        # optional: zero energy in the reference state

The measures are :data:`.symbolic.user.MEASURES` (docs/formulations.md lists them). Every
mistake is a :class:`FormulationError`, one line naming the file, the line where it is known
and what is wrong.
"""

from __future__ import annotations

import ast
import builtins
import hashlib
import keyword
import re
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import sympy as sp
from sympy.core.function import AppliedUndef

from ancf_runtime.kernels.user_formulations import shown_path

from .program import ModuleSpec
from .symbolic import user

PARAMETER_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,39}")
#: Names a parameter may not take: they mean something in the generated C or Python.
RESERVED = frozenset(
    {
        *keyword.kwlist,
        *[
            "auto",
            "break",
            "case",
            "char",
            "const",
            "continue",
            "default",
            "do",
            "double",
            "else",
            "enum",
            "extern",
            "float",
            "for",
            "goto",
            "if",
            "inline",
            "int",
            "long",
            "register",
            "restrict",
            "return",
            "short",
            "signed",
            "sizeof",
            "static",
            "struct",
            "switch",
            "typedef",
            "union",
            "unsigned",
            "void",
            "volatile",
            "while",
            "int64_t",
            "size_t",
        ],
        *[
            "sqrt",
            "pow",
            "fabs",
            "exp",
            "log",
            "log10",
            "log1p",
            "expm1",
            "sin",
            "cos",
            "tan",
            "asin",
            "acos",
            "atan",
            "atan2",
            "sinh",
            "cosh",
            "tanh",
            "fmin",
            "fmax",
            "floor",
            "ceil",
            "hypot",
            "cbrt",
            "erf",
            "erfc",
            "tgamma",
            "lgamma",
            "fmod",
        ],
        *[
            "np",
            "range",
            "min",
            "max",
            "start",
            "stop",
            "n",
            "i",
            "CHUNK",
            "ABI_VERSION",
            "MODULE",
            "VARIANT",
            "SIGNATURES",
            "OPERATION_COUNTS",
        ],
        *[
            "e",
            "ed",
            "position",
            "length",
            "youngs_modulus",
            "area",
            "second_moment",
            "force",
            "jacobian",
            "energy",
            "section",
            "extra",
            "reference_curvature",
            "l",
            "E",
            "A",
            "Izz",
            "Y",
        ],
    }
)


class FormulationError(ValueError):
    """A mistake in a user formulation, or a check it failed: one line."""

    def __init__(self, file: str, message: str, line: int | None = None) -> None:
        self.file, self.line = file, line
        self.message = " ".join(str(message).split())
        super().__init__(str(self))

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        return f"{where}: {self.message}"


@dataclass(frozen=True)
class UserFormulation:
    """A loaded formulation file: its energy densities, parameters and identity."""

    file: str  # as messages show it
    file_name: str
    digest: str  # sha256 of the text
    densities: user.Densities
    stress_free: bool
    parameters_line: int | None

    @property
    def parameters(self) -> tuple[tuple[str, str], ...]:
        return self.densities.parameters


def _line_in_file(error: BaseException, path: Path) -> int | None:
    """The line of the innermost traceback frame in the user's file."""
    frames = [f for f in traceback.extract_tb(error.__traceback__) if f.filename == str(path)]
    return frames[-1].lineno if frames else None


def _run(call: Callable[[], Any], path: Path, shown: str, what: str, line: int | None) -> Any:
    """call(), with any exception of the user's code as a FormulationError at its line."""
    try:
        return call()
    except FormulationError:
        raise
    except Exception as error:
        where = _line_in_file(error, path) or line
        raise FormulationError(shown, f"{what}: {type(error).__name__}: {error}", where) from None


def _assignment_line(tree: ast.Module, name: str) -> int | None:
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else []
        if any(isinstance(t, ast.Name) and t.id == name for t in targets):
            return node.lineno
    return None


def _parameters(value: Any, shown: str, line: int | None) -> tuple[tuple[str, str], ...]:
    if not isinstance(value, dict):
        raise FormulationError(
            shown, f"PARAMETERS must be a dict {{name: unit}}, got {type(value).__name__}", line
        )
    for name, unit in value.items():
        if not isinstance(name, str) or not PARAMETER_NAME.fullmatch(name):
            raise FormulationError(
                shown,
                f"parameter name {name!r} is not a name: letters, digits and '_', starting "
                "with a letter, up to 40 characters",
                line,
            )
        if name in RESERVED or name.endswith("_rows"):
            raise FormulationError(
                shown, f"parameter name {name!r} is reserved in the generated code; rename it", line
            )
        if not isinstance(unit, str):
            raise FormulationError(
                shown,
                f'the unit of parameter {name!r} must be a string such as "N", got {unit!r}',
                line,
            )
    return tuple(value.items())


def _density(
    function: Any, name: str, parameters: tuple[str, ...], path: Path, shown: str
) -> sp.Expr:
    """The energy density function(m, p), checked to be a scalar SymPy expression of the
    measures and the parameters."""
    line = getattr(getattr(function, "__code__", None), "co_firstlineno", None)
    if not callable(function):
        raise FormulationError(
            shown, f"{name} must be a function {name}(m, p), got {type(function).__name__}"
        )
    m, p = user.measures_namespace(), user.parameters_namespace(parameters)
    value = _run(lambda: function(m, p), path, shown, f"{name}(m, p)", line)
    if isinstance(value, sp.MatrixBase):
        if value.shape != (1, 1):
            rows, columns = value.shape
            raise FormulationError(
                shown,
                f"{name}(m, p) returned a {rows}x{columns} matrix, not a scalar energy density",
                line,
            )
        value = value[0, 0]
    if value is None or isinstance(value, (str, bool, list, tuple, dict, set)):
        raise FormulationError(
            shown,
            f"{name}(m, p) returned {type(value).__name__}, not a scalar energy density",
            line,
        )
    try:
        expr = sp.sympify(value, strict=True)
    except (sp.SympifyError, TypeError):
        raise FormulationError(
            shown,
            f"{name}(m, p) returned {type(value).__name__}, not a scalar energy density",
            line,
        ) from None
    if not isinstance(expr, sp.Expr):
        raise FormulationError(
            shown,
            f"{name}(m, p) returned {expr} ({type(expr).__name__}), not a scalar energy density",
            line,
        )
    unknown = sorted(s.name for s in expr.free_symbols - user.allowed_symbols(parameters))
    if unknown:
        raise FormulationError(
            shown,
            f"the {name} energy contains the unknown symbol {unknown[0]!r}; write it in the "
            "measures m.* and the parameters p.* (declared in PARAMETERS)",
            line,
        )
    functions = sorted(str(f.func) for f in expr.atoms(AppliedUndef))
    if functions:
        raise FormulationError(
            shown, f"the {name} energy calls the unknown function {functions[0]!r}", line
        )
    if expr.has(sp.I, sp.zoo, sp.nan, sp.oo, -sp.oo, sp.Derivative, sp.Integral):
        raise FormulationError(
            shown,
            f"the {name} energy is not a finite real expression (it holds I, oo, nan, a "
            "Derivative or an Integral)",
            line,
        )
    return expr


def load(path: str | Path) -> UserFormulation:
    """Run a formulation file and check what it defines; raises FormulationError."""
    path = Path(path).resolve()
    shown = shown_path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise FormulationError(shown, f"cannot read the formulation: {error}") from None
    try:
        tree = ast.parse(text, str(path))
        code = compile(tree, str(path), "exec")
    except SyntaxError as error:
        raise FormulationError(shown, f"syntax error: {error.msg}", error.lineno) from None
    namespace: dict[str, Any] = {
        "__name__": "ancf_user_formulation",
        "__file__": str(path),
        "__builtins__": builtins,
    }
    _run(lambda: exec(code, namespace), path, shown, "running the file", None)
    parameters_line = _assignment_line(tree, "PARAMETERS")
    parameters = _parameters(namespace.get("PARAMETERS", {}), shown, parameters_line)
    names = tuple(n for n, _ in parameters)
    densities = []
    for name in ("axial", "bending"):
        if name not in namespace:
            raise FormulationError(
                shown, f"defines no function {name}(m, p): give the {name} energy density"
            )
        densities.append(_density(namespace[name], name, names, path, shown))
    stress_free = namespace.get("STRESS_FREE", True)
    if not isinstance(stress_free, bool):
        raise FormulationError(
            shown, "STRESS_FREE must be True or False", _assignment_line(tree, "STRESS_FREE")
        )
    return UserFormulation(
        shown,
        path.name,
        hashlib.sha256(text.encode()).hexdigest(),
        user.Densities(densities[0], densities[1], parameters),
        stress_free,
        parameters_line,
    )


def derive(formulation: UserFormulation, quadrature: str = "full") -> ModuleSpec:
    """The kernel module of a loaded formulation; raises FormulationError."""
    variant = user.FormulationVariant(formulation.file_name, formulation.digest, quadrature)
    try:
        module = user.formulation_module(formulation.densities, variant)
    except (TypeError, ValueError, NotImplementedError, AttributeError) as error:
        raise FormulationError(
            formulation.file, f"cannot derive the kernels: {type(error).__name__}: {error}"
        ) from None
    clashes = user.name_clashes(module)
    if clashes:
        raise FormulationError(
            formulation.file,
            f"parameter name {clashes[0]!r} is also a name in the generated code; rename it",
            formulation.parameters_line,
        )
    return module
