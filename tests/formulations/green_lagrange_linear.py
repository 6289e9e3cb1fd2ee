# The shipped green-lagrange + linear variant, written as a user formulation.
def axial(m, p):
    return m.EA / 2 * m.green_lagrange**2


def bending(m, p):
    return m.EI / 2 * m.ddr_squared
