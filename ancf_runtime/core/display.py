"""A Result for people: a short text repr and an HTML table for notebooks.

Both list what the result holds, with units from core.quantities: status, samples and their
range, probes with components, energies, reactions, the solver's other arrays and the model.
Nothing here computes fields or copies arrays.
"""

from __future__ import annotations

import html as html_module
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .result_data import ResultData

KNOWN_PREFIXES = ("energy_", "probe_", "reaction_", "gauss_", "nodal_")
KNOWN_NAMES = ("t", "load_factor", "q", "qd")
MESSAGE_CHARACTERS = 160


def _status(result: ResultData) -> str:
    if result.ok:
        return "ok"
    where = f" at {result.abscissa_name} = {result.reached:.6g}" if len(result.time) else ""
    message = " ".join(result.message.split())
    if len(message) > MESSAGE_CHARACTERS:
        message = message[: MESSAGE_CHARACTERS - 3] + "..."
    return f"FAILED{where}: {message}"


def _samples(result: ResultData) -> str:
    n = len(result.time)
    if not n:
        return "no samples"
    unit = " s" if result.analysis != "static" else ""
    name = result.abscissa_name
    return (
        f"{n} sample{'s' * (n != 1)}, {name} = {result.time[0]:.6g} .. {result.time[-1]:.6g}{unit}"
    )


def rows(result: ResultData) -> list[tuple[str, str]]:
    """(heading, text) of every line of the repr."""
    described = result.quantities(fields=False)
    arrays = result.arrays(fields=False)
    out = [("status", _status(result)), ("samples", _samples(result))]
    probes = [
        f"{p.name} [{', '.join(p.components)}] {p.unit}"
        for p in result.probe_specs
        if p.name in result.probes
    ]
    if probes:
        out.append(("probes", "; ".join(probes)))
    if result.energy:
        out.append(("energy (J)", ", ".join(result.energy)))
    reactions = []
    for name in result.reactions:
        q = described[f"reaction_{name}"]
        reactions.append(f"{name} [{', '.join(q.components)}] {q.units_text}")
    if reactions:
        out.append(("reactions", "; ".join(reactions)))
    others = [
        f"{name} {tuple(arrays[name].shape)} {q.units_text}".rstrip()
        for name, q in described.items()
        if name not in KNOWN_NAMES and not name.startswith(KNOWN_PREFIXES)
    ]
    if others:
        out.append(("arrays", "; ".join(others)))
    out.append(("fields", "result.fields: axial strain, curvature, N, M along every beam"))
    model = result.system.model
    beams = ", ".join(f"{b.name} ({b.elements} el.)" for b in model.beams)
    system = result.system
    out.append(
        (
            "model",
            f"{beams}; {len(model.joints)} joint{'s' * (len(model.joints) != 1)}; "
            f"{system.n_full} coordinates, {system.n} independent",
        )
    )
    return out


def _head(result: ResultData) -> str:
    title = f" {result.title!r}" if result.title else ""
    method = f" ({result.method})" if result.method else ""
    return f"Result {result.analysis}{method}{title}"


def text(result: ResultData) -> str:
    """The repr: a head line and one indented line per part."""
    lines = [f"<{_head(result)}"]
    lines += [f"  {heading}: {body}" for heading, body in rows(result)]
    return "\n".join(lines) + ">"


def html(result: ResultData) -> str:
    """The notebook view: a two-column table, the status in red when the run failed."""
    cells = []
    for heading, body in rows(result):
        style = (
            ' style="color:#b00020;font-weight:bold"'
            if heading == "status" and not result.ok
            else ""
        )
        cells.append(
            f"<tr><th style='text-align:left'>{html_module.escape(heading)}</th>"
            f"<td style='text-align:left'{style}>{html_module.escape(body)}</td></tr>"
        )
    return f"<div><b>{html_module.escape(_head(result))}</b><table>{''.join(cells)}</table></div>"
