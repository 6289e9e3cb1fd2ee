# The shipped green-lagrange + average-strain variant (the paper's eq. 3), as a user
# formulation: r''.r'' / f^4 at the 3 bending Gauss points integrates the element's
# int r''.r'' dY / f^4 exactly (r'' is linear in Y).
def axial(m, p):
    return m.EA / 2 * m.green_lagrange**2


def bending(m, p):
    return m.EI / 2 * m.ddr_squared / m.mean_stretch_squared**2
