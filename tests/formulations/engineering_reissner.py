# The shipped engineering + reissner variant (Exudyn's), written as a user formulation.
def axial(m, p):
    return m.EA / 2 * m.engineering_strain**2


def bending(m, p):
    return m.EI / 2 * m.curvature_reissner**2
