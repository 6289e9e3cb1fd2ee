"""Benchmarks and reports of ancf: an importable package, one job a module.

Shared by every report and by the tests:
    cases        the models, built from scenes/*.toml with --set overrides where a scene exists
    references   analytic and published references (pure functions)
    markdown     numbers and tables as Markdown
    plotting     matplotlib figures (Agg)
    machine      CPU, cores, load and commit for the report headers

The reports (each `python benchmarks/<name>.py` or `python -m benchmarks.<name>`):
    report                 docs/report.md, the verification report (the package verification/)
    work_precision         benchmarks/results/work_precision.md against Exudyn (precision/,
                           with exudyn_peer, the Exudyn side); the 64-element pendulum alone:
                           --scenes pendulum64 --no-checks --suffix _pendulum64
    hard_cases             benchmarks/results/hard_cases.md and sections 3.1-3.3 of
                           docs/report.md: the hard-case suite, every integrator (hard/)
    floating_frame_report  docs/floating_frame.md, the floating frame against ANCF (ffr/)
    bench_kernels          the element kernels' time per element
    bench_stepper          the C engine's time per step against the Python loop
    sweep_plot             the README's sweep figure
    formulations           benchmarks/results/formulations.md, user formulations' studies
    newton_modes           full, modified and auto Newton side by side (benchmarks/results/
                           newton_modes.md): wall time, counts, error, difference from full
    monitor_cost           what the in-loop divergence monitor costs the Python loop
    rk4_step_cost          the C engine's RK4 start and step on Berzeri's pendulum, side by
                           side with other commits (--against REV ...)
    fixed_cost             the fixed cost of one C-engine run_dynamic call, part by part
                           (--baseline REV: another commit side by side)
"""

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
