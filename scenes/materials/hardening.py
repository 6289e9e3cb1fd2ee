# A hardening axial law and a cubic bending law: energies per unit reference length (J/m).
# The format is documented in docs/formulations.md; scenes/hardening_rollup.toml uses it.
PARAMETERS = {"k": "N", "c": "N m^3"}  # the extra per-beam parameters and their units


def axial(m, p):  # m: the measures and section constants, p: the parameters
    eps = m.stretch - 1  # engineering strain |r'| - 1
    return m.EA / 2 * eps**2 + p.k / 4 * eps**4  # N = EA eps + k eps^3


def bending(m, p):  # m.curvature: the exact curvature (r' x r'')/|r'|^3
    return m.EI / 2 * m.curvature**2 + p.c / 4 * m.curvature**4  # M = EI kappa + c kappa^3
