"""SymPy printer of element-wise NumPy expressions."""

from __future__ import annotations

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from ..base import ArithmeticPrinter


class NumpyPrinter(ArithmeticPrinter, PythonCodePrinter):
    """Prints element-wise NumPy expressions; every symbol is a 1-D array over elements."""

    sqrt_name = "np.sqrt"

    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": False})

    def _print_generic_pow(self, expr: sp.Pow) -> str:
        return f"np.power({self._print(expr.base)}, {self._print(expr.exp)})"

    def _print_sign(self, expr: sp.Function) -> str:
        return f"np.sign({self._print(expr.args[0])})"

    def _print_Abs(self, expr: sp.Function) -> str:
        return f"np.abs({self._print(expr.args[0])})"

    def _print_cos(self, expr: sp.Function) -> str:
        return f"np.cos({self._print(expr.args[0])})"

    def _print_sin(self, expr: sp.Function) -> str:
        return f"np.sin({self._print(expr.args[0])})"

    def _print_atan2(self, expr: sp.Function) -> str:
        return f"np.arctan2({self._print(expr.args[0])}, {self._print(expr.args[1])})"


def numpy_code(expr: sp.Expr) -> str:
    """One expression as NumPy source."""
    return NumpyPrinter().doprint(expr)
