"""Kernel intermediate form: a straight-line program over per-element scalars.

A :class:`KernelSpec` is what the backends see, and a :class:`ModuleSpec` groups the kernels
of one generated module. It is built from symbolic
outputs by :func:`build_kernel`, which runs one canonical CSE over every output, orders the
assignments by dependency and splits them into the always-computed section and the section
guarded by an optional output (the Jacobian), so force and Jacobian share one CSE block.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import sympy as sp

from .contract import ModelVariant


@dataclass(frozen=True)
class Argument:
    """A kernel argument: an array with one row of `shape` per element."""

    name: str
    role: str  # "input" or "output"
    shape: tuple[int, ...]
    symbol_prefix: str
    doc: str
    optional: bool = False

    @property
    def size(self) -> int:
        """Scalars per element (1 for a scalar argument)."""
        size = 1
        for extent in self.shape:
            size *= extent
        return size

    def symbols(self) -> tuple[sp.Symbol, ...]:
        """Per-element scalar symbols of an input, in row-major order."""
        if not self.shape:
            return (sp.Symbol(self.symbol_prefix, real=True),)
        return tuple(sp.Symbol(f"{self.symbol_prefix}{k}", real=True) for k in range(self.size))

    @property
    def symbol(self) -> sp.Symbol:
        """The first (for a scalar: the only) per-element symbol."""
        return self.symbols()[0]


def output_argument(
    name: str, shape: tuple[int, ...], doc: str, optional: bool = False
) -> Argument:
    """An output argument; its symbols are prefixed by its name."""
    return Argument(name, "output", shape, name, doc, optional)


@dataclass(frozen=True)
class Assignment:
    """target = expr, one line of the straight-line program."""

    target: sp.Symbol
    expr: sp.Expr


@dataclass(frozen=True)
class OutputWrite:
    """out[element, flat_index] = value; value is a symbol or a constant after CSE."""

    output: str
    flat_index: int
    index: tuple[int, ...]
    value: sp.Expr


@dataclass(frozen=True)
class Section:
    """Code run when `guard` (an optional output's name) is given, or always when None."""

    guard: str | None
    assignments: tuple[Assignment, ...]
    writes: tuple[OutputWrite, ...]


@dataclass(frozen=True)
class KernelSpec:
    """One kernel: its arguments and sections, with SymPy operation counts per section."""

    name: str
    doc: str
    arguments: tuple[Argument, ...]
    sections: tuple[Section, ...]
    operation_counts: tuple[tuple[str, int], ...] = field(default=())

    @property
    def inputs(self) -> tuple[Argument, ...]:
        """The input arguments, in order."""
        return tuple(a for a in self.arguments if a.role == "input")

    @property
    def outputs(self) -> tuple[Argument, ...]:
        """The output arguments, in order."""
        return tuple(a for a in self.arguments if a.role == "output")


@dataclass(frozen=True)
class ModuleSpec:
    """One generated module: the kernels of one formulation, or the common kernels."""

    name: str
    doc: str
    variant: ModelVariant | None
    kernels: tuple[KernelSpec, ...]


def _free_symbols(expr: sp.Expr) -> set[sp.Symbol]:
    return expr.free_symbols if isinstance(expr, sp.Basic) else set()


def _toposort(assignments: Sequence[Assignment]) -> list[Assignment]:
    """Stable topological order: each assignment after the ones it reads."""
    defined = {a.target: a for a in assignments}
    order: list[Assignment] = []
    state: dict[sp.Symbol, int] = {}
    for root in assignments:
        stack = [(root.target, False)]
        while stack:
            target, expanded = stack.pop()
            if expanded:
                if state.get(target) != 2:
                    state[target] = 2
                    order.append(defined[target])
                continue
            if state.get(target):
                continue
            state[target] = 1
            stack.append((target, True))
            deps = sorted(
                (
                    s
                    for s in _free_symbols(defined[target].expr)
                    if s in defined and not state.get(s)
                ),
                key=lambda s: s.name,
                reverse=True,
            )
            stack.extend((d, False) for d in deps)
    return order


def _dependency_closure(
    roots: Iterable[sp.Expr], defined: dict[sp.Symbol, Assignment]
) -> set[sp.Symbol]:
    needed: set[sp.Symbol] = set()
    stack = [s for r in roots for s in _free_symbols(r) if s in defined]
    while stack:
        s = stack.pop()
        if s in needed:
            continue
        needed.add(s)
        stack.extend(t for t in _free_symbols(defined[s].expr) if t in defined and t not in needed)
    return needed


def _operation_count(assignments: Iterable[Assignment], writes: Iterable[OutputWrite]) -> int:
    exprs = [a.expr for a in assignments] + [w.value for w in writes]
    return int(sum(sp.count_ops(e, visual=False) for e in exprs if isinstance(e, sp.Basic)))


def build_kernel(
    name: str,
    doc: str,
    arguments: Sequence[Argument],
    outputs: dict[str, dict[tuple[int, ...], sp.Expr]],
    definitions: Sequence[Assignment] = (),
    symmetric: Iterable[str] = (),
) -> KernelSpec:
    """Lower symbolic outputs to a :class:`KernelSpec`.

    outputs maps an output argument to {index: expression}. Missing indices are written as 0.
    definitions are named intermediate quantities (staged derivation: scaled coordinates,
    measures, density derivatives) that the output expressions refer to by symbol.
    For an output in `symmetric` (a square matrix) only entries with i <= j are given; the
    lower triangle is written from the same values.
    """
    symmetric = set(symmetric)
    by_name = {a.name: a for a in arguments}
    keyed: list[tuple[str, tuple[int, ...]]] = []
    exprs: list[sp.Expr] = []
    for out_name in sorted(outputs):
        for index in sorted(outputs[out_name]):
            keyed.append((out_name, index))
            exprs.append(sp.sympify(outputs[out_name][index]))
    definition_exprs = [d.expr for d in definitions]
    temporaries = sp.numbered_symbols("t", real=True)
    replacements, reduced = sp.cse(definition_exprs + exprs, symbols=temporaries, order="canonical")
    n_def = len(definitions)
    assignments = [Assignment(s, e) for s, e in replacements]
    assignments += [
        Assignment(d.target, r) for d, r in zip(definitions, reduced[:n_def], strict=True)
    ]
    values = dict(zip(keyed, reduced[n_def:], strict=True))

    # Name every non-trivial output value so that it can be written more than once.
    for (out_name, index), value in list(values.items()):
        if isinstance(value, sp.Basic) and not (value.is_Symbol or value.is_Number):
            target = sp.Symbol(f"{out_name}_{'_'.join(map(str, index))}", real=True)
            assignments.append(Assignment(target, value))
            values[(out_name, index)] = target
    assignments = _toposort(assignments)
    defined = {a.target: a for a in assignments}

    def writes_of(out_name: str) -> list[OutputWrite]:
        arg = by_name[out_name]
        result = []
        for flat in range(arg.size):
            index = tuple(int(i) for i in _unravel(flat, arg.shape))
            key = index
            if out_name in symmetric and index[0] > index[1]:
                key = (index[1], index[0])
            value = values.get((out_name, key), sp.Integer(0))
            result.append(OutputWrite(out_name, flat, index, value))
        return result

    required = [a.name for a in arguments if a.role == "output" and not a.optional]
    optional = [a.name for a in arguments if a.role == "output" and a.optional]
    required_writes = [w for o in required for w in writes_of(o)]
    required_symbols = _dependency_closure((w.value for w in required_writes), defined)
    sections = [
        Section(
            None,
            tuple(a for a in assignments if a.target in required_symbols),
            tuple(required_writes),
        )
    ]
    counts = [("required", _operation_count(sections[0].assignments, required_writes))]
    for out_name in optional:
        # Each optional section computes all it needs beyond the required section: any
        # subset of the optional outputs may be asked for.
        opt_writes = writes_of(out_name)
        needed = _dependency_closure((w.value for w in opt_writes), defined) - required_symbols
        section = Section(
            out_name, tuple(a for a in assignments if a.target in needed), tuple(opt_writes)
        )
        sections.append(section)
        counts.append((out_name, _operation_count(section.assignments, opt_writes)))
    return KernelSpec(name, doc, tuple(arguments), tuple(sections), tuple(counts))


def _unravel(flat: int, shape: tuple[int, ...]) -> tuple[int, ...]:
    index = []
    for extent in reversed(shape):
        index.append(flat % extent)
        flat //= extent
    return tuple(reversed(index))
