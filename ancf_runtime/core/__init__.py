"""Layer 1: the model a user builds and the System it assembles into.

Model objects (beams, joints, loads), constraint elimination, matrix storage and LU,
probes, energies, reactions, fields along the beams and the Result every analysis returns,
with its views for people (repr, figures, animation, tables, VTK).
"""
