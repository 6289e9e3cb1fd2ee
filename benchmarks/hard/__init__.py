"""The hard-case suite: the hardest runs a user would try first, every integrator, side by side
with Exudyn where Exudyn can run the model.

    cases   the models (from the shipped scenes and benchmarks.cases) with their closed forms
    runs    the integrators, one measured run of ours or of Exudyn
    tables  the tables and the targets of issue 12
    main    the command: python -m benchmarks.hard_cases [--quick]

It writes benchmarks/results/hard_cases[_quick].md and .json, and (full runs) sections 3.1-3.3
of docs/report.md (benchmarks/verification/hard_cases.py formats them from the same runs).
"""
