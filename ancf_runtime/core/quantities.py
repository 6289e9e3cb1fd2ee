"""The one table of what every result array means: its unit, dimensions and component labels.

result.npz, the repr of a Result, to_dataframe, to_xarray, the VTK files and docs/api.md all
read units from here. An array is described by its exact name, else by its prefix
(``energy_``, ``probe_``, ``reaction_``, ``gauss_``, ``nodal_``); an array that nothing here
names still appears everywhere, with an empty unit and generic dimensions. A new result array
gets its unit by one row in NAMES (or PREFIXES).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .probes import PROBE_TYPES, Probe

#: The section fields along the beams (core.fields), in kernel order, with their short names.
FIELD_NAMES = ("axial_strain", "curvature", "normal_force", "bending_moment")
FIELD_ALIASES = {
    "strain": "axial_strain",
    "curvature": "curvature",
    "N": "normal_force",
    "M": "bending_moment",
}
FIELD_SYMBOLS = {"axial_strain": "ε", "curvature": "κ", "normal_force": "N", "bending_moment": "M"}
SAMPLE = "sample"  # the first dimension of every per-sample array: time, or load factor


@dataclass(frozen=True)
class Quantity:
    """What an array holds. unit: of every entry, or per component (component_units);
    dims: dimension names, SAMPLE first for per-sample arrays; components: labels of the last
    dimension, when it has labels."""

    description: str
    unit: str = ""
    dims: tuple[str, ...] = (SAMPLE,)
    components: tuple[str, ...] = ()
    component_units: tuple[str, ...] = ()

    def unit_of(self, component: int) -> str:
        """The unit of one component (of every entry when the units are uniform)."""
        return self.component_units[component] if self.component_units else self.unit

    @property
    def units_text(self) -> str:
        """The unit for people: "m", or "N, N, N m" for mixed components."""
        return ", ".join(dict.fromkeys(self.component_units)) if self.component_units else self.unit


NAMES: dict[str, Quantity] = {
    "t": Quantity("time", "s"),
    "load_factor": Quantity("load factor of the static load steps", "-"),
    "q": Quantity(
        "absolute nodal coordinates [x, y, x', y'] of every node", "m, -", (SAMPLE, "coordinate")
    ),
    "qd": Quantity("their time derivatives", "m/s, 1/s", (SAMPLE, "coordinate")),
    "frequencies_hz": Quantity("natural frequencies (negative: unstable)", "Hz", ("mode",)),
    "mode_shapes": Quantity(
        "mode shapes in the full coordinates, mass-normalized (phi^T M phi = 1)",
        "-",
        ("mode", "coordinate"),
    ),
    "axial_fraction": Quantity(
        "share of each mode's kinetic energy along the beam", "-", ("mode",)
    ),
    "omega_squared": Quantity(
        "squared circular frequencies, sign kept (negative: unstable)", "rad^2/s^2", ("mode",)
    ),
    "negative_eigenvalues": Quantity(
        "negative eigenvalues of the tangent stiffness (0: stable)", "-", (SAMPLE,)
    ),
    "path_length": Quantity(
        "arc-length continuation: the scaled path length from the start", "-", (SAMPLE,)
    ),
    "buckling_factors": Quantity(
        "critical load factors of linear buckling (the loads times it buckle)", "-", ("mode",)
    ),
    "buckling_modes": Quantity(
        "buckling mode shapes in the full coordinates, largest entry 1",
        "-",
        ("mode", "coordinate"),
    ),
    "takeovers": Quantity(
        "dynamic: [from, to] of each window where the energy-conserving scheme took over from "
        "generalized-alpha (a beam folding)",
        "s",
        ("window", "from, to"),
    ),
    "modal_state": Quantity(
        "floating frame: [angle, modal amplitudes]", "rad, m", (SAMPLE, "state")
    ),
    "modal_rate": Quantity("floating frame: their rates", "rad/s, m/s", (SAMPLE, "state")),
    "gauss_arc_length": Quantity("arc length of each Gauss point along its beam", "m", ("gauss",)),
    "gauss_beam": Quantity("beam index of each Gauss point (model order)", "-", ("gauss",)),
    "nodal_arc_length": Quantity("arc length of each node along its beam", "m", ("node",)),
    "nodal_beam": Quantity("beam index of each node (model order)", "-", ("node",)),
}

ENERGY_DESCRIPTIONS = {
    "kinetic": "kinetic energy",
    "axial": "axial strain energy",
    "bending": "bending strain energy",
    "gravity": "gravity potential (zero at y = 0)",
    "external": "work of the applied loads",
    "total": "kinetic + axial + bending + gravity - external",
}
REACTION_COMPONENTS = ("Fx", "Fy", "M")
REACTION_UNITS = ("N", "N", "N m")


def field_quantity(name: str, where: str) -> Quantity:
    """A section field at the Gauss points (where="gauss") or smoothed at the nodes ("nodal")."""
    unit = PROBE_TYPES[name][1]
    place = "at the Gauss points" if where == "gauss" else "smoothed at the nodes"
    dim = "gauss" if where == "gauss" else "node"
    return Quantity(f"{name.replace('_', ' ')} {place}", unit, (SAMPLE, dim))


def probe_quantity(probe: Probe) -> Quantity:
    what = f"{probe.type.replace('_', ' ')} at {probe.where}"
    return Quantity(what, probe.unit, (SAMPLE, f"probe_{probe.name}_component"), probe.components)


def reaction_quantity(name: str, width: int, joint: str = "") -> Quantity:
    """A ground reaction: [Fx, Fy] of a pin, [Fx, Fy, M] of a clamp."""
    what = f"ground reaction at {joint}" if joint else "ground reaction"
    dims = (SAMPLE, f"reaction_{name}_component")
    return Quantity(what, "", dims, REACTION_COMPONENTS[:width], REACTION_UNITS[:width])


def describe(
    name: str,
    array: np.ndarray,
    samples: int,
    probes: dict[str, Probe] | None = None,
    joints: dict[str, str] | None = None,
) -> Quantity:
    """The Quantity of a result array by its name (probes and joints: name -> spec/description)."""
    if name in NAMES:
        return NAMES[name]
    for where in ("gauss", "nodal"):
        field = name.removeprefix(f"{where}_")
        if field != name and field in PROBE_TYPES:
            return field_quantity(field, where)
    if name.startswith("energy_"):
        kind = name.removeprefix("energy_")
        return Quantity(ENERGY_DESCRIPTIONS.get(kind, f"{kind} energy"), "J")
    if name.startswith("probe_") and probes and name.removeprefix("probe_") in probes:
        return probe_quantity(probes[name.removeprefix("probe_")])
    if name.startswith("reaction_") and np.ndim(array) == 2:
        joint = name.removeprefix("reaction_")
        return reaction_quantity(joint, np.shape(array)[1], (joints or {}).get(joint, ""))
    return generic(name, array, samples)


def generic(name: str, array: np.ndarray, samples: int) -> Quantity:
    """An array nothing here names: per sample when its first length is the sample count."""
    shape = np.shape(array)
    per_sample = len(shape) >= 1 and shape[0] == samples
    dims = [SAMPLE] if per_sample else []
    dims += [f"{name}_{i}" for i in range(len(dims), len(shape))]
    return Quantity(name.replace("_", " "), "", tuple(dims))
