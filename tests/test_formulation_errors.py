"""Mistakes in a user formulation and in the scenes that name one, and the automatic checks.

Every mistake is one line naming the file, the line where it is known and what is wrong; a
formulation that fails a check says which check and by how much; nothing reaches the kernel
cache for a formulation that fails.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from conftest import REPO, needs_compiler
from test_runtime_without_sympy import BLOCK_SYMPY

from ancf_runtime import kernels
from ancf_runtime.app.scene import SceneError, build_system, load_scene, parse_scene
from ancf_runtime.kernels import paths, user_formulations
from codegen import checks, formulation
from codegen.__main__ import main as codegen_main

HARDENING = REPO / "scenes" / "materials" / "hardening.py"
GOOD_AXIAL = "def axial(m, p):\n    return m.EA / 2 * m.green_lagrange**2\n"
GOOD_BENDING = "def bending(m, p):\n    return m.EI / 2 * m.ddr_squared\n"

# (case, the file's text, the line the message names or None, what it says)
FILE_MISTAKES = [
    ("syntax", "def axial(m, p)\n    return 0\n", 1, "syntax error: expected ':'"),
    (
        "unknown measure",
        "def axial(m, p):\n    eps = m.strain\n    return eps\n" + GOOD_BENDING,
        2,
        "axial(m, p): AttributeError: m has no 'strain'; the measures are: dr, ddr,",
    ),
    (
        "unknown name",
        "def axial(m, p):\n    return m.EA / 2 * eps**2\n" + GOOD_BENDING,
        2,
        "axial(m, p): NameError: name 'eps' is not defined",
    ),
    (
        "undeclared parameter",
        'PARAMETERS = {"k": "N"}\n'
        + GOOD_AXIAL
        + "def bending(m, p):\n    return p.c * m.ddr_squared\n",
        5,
        "bending(m, p): AttributeError: p has no 'c'; PARAMETERS declares: k",
    ),
    (
        "non-scalar energy",
        "def axial(m, p):\n    return m.EA * m.dr\n" + GOOD_BENDING,
        1,
        "axial(m, p) returned a 2x1 matrix, not a scalar energy density",
    ),
    (
        "unknown symbol",
        "import sympy as sp\n"
        + GOOD_AXIAL
        + "def bending(m, p):\n    return sp.Symbol('x') * m.EI\n",
        4,
        "the bending energy contains the unknown symbol 'x'",
    ),
    ("missing function", GOOD_AXIAL, None, "defines no function bending(m, p)"),
    (
        "parameters not a dict",
        'PARAMETERS = ["k"]\n' + GOOD_AXIAL + GOOD_BENDING,
        1,
        "PARAMETERS must be a dict {name: unit}, got list",
    ),
    (
        "reserved parameter name",
        'PARAMETERS = {"sqrt": "-"}\n' + GOOD_AXIAL + GOOD_BENDING,
        1,
        "parameter name 'sqrt' is reserved in the generated code",
    ),
    (
        "an error while the file runs",
        "import no_such_module\n" + GOOD_AXIAL + GOOD_BENDING,
        1,
        "running the file: ModuleNotFoundError: No module named 'no_such_module'",
    ),
]


@pytest.mark.parametrize(
    ("case", "text", "line", "message"), FILE_MISTAKES, ids=[c[0] for c in FILE_MISTAKES]
)
def test_a_mistake_in_the_file_is_one_line_with_file_and_line(
    case: str, text: str, line: int | None, message: str, tmp_path: Path
) -> None:
    path = tmp_path / "bad.py"
    path.write_text(text)
    with pytest.raises(formulation.FormulationError) as caught:
        formulation.load(path)
    error = str(caught.value)
    where = f"{path}:{line}: " if line else f"{path}: "
    assert error.startswith(where) and message in error, error
    assert "\n" not in error


def _scene(tmp_path: Path, formulation_key: str, beam_extra: str, model_extra: str = "") -> str:
    return textwrap.dedent(
        f"""
        analysis = "static"
        [model]
        {formulation_key}
        {model_extra}
        [[beams]]
        name = "beam"
        start = [0.0, 0.0]
        end = [1.0, 0.0]
        elements = 2
        density = 1000.0
        youngs_modulus = 1e6
        area = 1e-2
        second_moment = 1e-6
        {beam_extra}
        [[joints]]
        type = "clamp"
        at = "beam.start"
        """
    )


HARDENING_KEY = f'formulation = "{HARDENING}"'
GOOD_PARAMETERS = "parameters = { k = 1e4, c = 1.0 }"
SCENE_MISTAKES = [
    (
        HARDENING_KEY,
        "",
        "",
        "beams[0].parameters",
        "missing: hardening.py declares k (N), c (N m^3)",
    ),
    (
        HARDENING_KEY,
        "parameters = { k = 1e4 }",
        "",
        "beams[0].parameters",
        "missing parameter 'c' (N m^3): hardening.py declares k (N), c (N m^3)",
    ),
    (
        HARDENING_KEY,
        "parameters = { k = 1e4, c = 1.0, kk = 2.0 }",
        "",
        "beams[0].parameters.kk",
        "unknown parameter 'kk'; did you mean 'k'? hardening.py declares",
    ),
    (
        HARDENING_KEY,
        'parameters = { k = "stiff", c = 1.0 }',
        "",
        "beams[0].parameters.k",
        "expected a finite number (in N), got string 'stiff'",
    ),
    (
        "",
        GOOD_PARAMETERS,
        "",
        "beams[0].parameters",
        "parameters belong to a user formulation: name its file in [model] formulation",
    ),
    (
        HARDENING_KEY,
        GOOD_PARAMETERS,
        'bending = "exact"',
        "model.bending",
        "a user formulation (model.formulation) defines its own axial and bending energies",
    ),
    (
        'formulation = "nowhere.py"',
        "",
        "",
        "model.formulation",
        "nowhere.py: no such formulation file",
    ),
]


@pytest.mark.parametrize(("key", "beam", "model", "where", "message"), SCENE_MISTAKES)
def test_scene_mistakes_are_one_line_with_the_key(
    key, beam, model, where, message, tmp_path
) -> None:
    with pytest.raises(SceneError) as caught:
        parse_scene(_scene(tmp_path, key, beam, model), tmp_path / "scene.toml")
    error = str(caught.value)
    assert error.startswith(f"{tmp_path / 'scene.toml'}: {where}: ") and message in error, error


def _formulations_cache() -> set[str]:
    folder = paths.cache_dir() / "formulations"
    return {p.name for p in folder.iterdir()} if folder.exists() else set()


def test_a_scene_with_a_broken_formulation_says_where_and_writes_nothing(tmp_path) -> None:
    """The syntax error shows when the scene loads (the file is read, not run); the NameError
    when the system is built (the generator runs it)."""
    (tmp_path / "syntax.py").write_text(GOOD_AXIAL + "def bending(m, p):\n    return (\n")
    (tmp_path / "name.py").write_text(GOOD_AXIAL + "def bending(m, p):\n    return m.EI * kappa\n")
    scene = tmp_path / "scene.toml"
    scene.write_text(_scene(tmp_path, 'formulation = "syntax.py"', ""))
    with pytest.raises(
        SceneError, match=r"scene.toml: model.formulation: .*syntax.py:4: syntax error"
    ):
        load_scene(scene)
    scene.write_text(_scene(tmp_path, 'formulation = "name.py"', ""))
    before = _formulations_cache()
    with pytest.raises(SceneError) as caught:
        build_system(load_scene(scene))
    assert str(caught.value).startswith(f"{scene}: model.formulation: ")
    assert "name.py:4: bending(m, p): NameError: name 'kappa' is not defined" in str(caught.value)
    assert _formulations_cache() == before


SQRT_OF_STRAIN = (
    "import sympy as sp\n\n\ndef axial(m, p):\n    return m.EA * sp.sqrt(m.engineering_strain)**3\n\n\n"
    + GOOD_BENDING
)
PRESTRESSED = (
    "def axial(m, p):\n    return m.EA / 2 * m.green_lagrange**2 + m.EA * 1e-3 * m.green_lagrange\n"
    + GOOD_BENDING
)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            SQRT_OF_STRAIN,
            r"check 'finite' failed: the energy, force or Jacobian is not finite at \d+ of 16 test states",
        ),
        (
            PRESTRESSED,
            r"check 'reference' failed: the energy and force at the reference state \(straight, "
            r"unstretched\) are 0\.0\d+ of their size at the test states, not zero \(the limit is "
            r"1e-10\); set STRESS_FREE = False for a prestressed law",
        ),
    ],
    ids=["not finite", "not stress-free"],
)
def test_a_formulation_that_fails_a_check_is_refused_and_not_cached(
    text, message, tmp_path
) -> None:
    """Compressed states make sqrt(|r'| - 1) NaN; a linear term in the strain leaves a force
    of 1e-3 EA at the reference state (measured: 1.0e-3 of the test states' forces)."""
    path = tmp_path / "law.py"
    path.write_text(text)
    before = _formulations_cache()
    with pytest.raises(kernels.FormulationUnavailable, match=rf"^{path}: {message}") as caught:
        kernels.load_formulation(path, "reduced")
    assert "\n" not in str(caught.value)
    assert _formulations_cache() == before


@pytest.fixture(scope="module")
def hardening_folder() -> Path:
    """The hardening formulation's kernels as the cache holds them (shared with the other tests)."""
    kernels.load_formulation(HARDENING)
    return user_formulations.formulation_dir(user_formulations.read_source(HARDENING), "full")


def _corrupted(folder: Path, tmp_path: Path, suffix: str, old: str, new: str) -> tuple[Path, str]:
    record = user_formulations.RECORD
    module = __import__("json").loads((folder / record).read_text())["module"]
    copy = tmp_path / "kernels"
    shutil.copytree(folder, copy)
    source = copy / f"{module}{suffix}"
    text = source.read_text()
    assert text.count(old) == 1
    source.write_text(text.replace(old, new))
    return copy, module


@needs_compiler
def test_the_checks_catch_a_force_that_is_not_the_energy_s_gradient(
    hardening_folder, tmp_path
) -> None:
    """One entry of the NumPy force scaled by 1.001: the force, Jacobian and backend checks fail,
    by 1e-3 (measured: 1.0e-3 each)."""
    folder, module = _corrupted(
        hardening_folder,
        tmp_path,
        ".py",
        "force_rows[3] = force_3",
        "force_rows[3] = 1.001 * force_3",
    )
    results = {c.name: c for c in checks.run_checks(folder, module, stress_free=True)}
    assert not results["force"].passed and 5e-4 < results["force"].value < 1.1e-3
    assert not results["backends"].passed and 5e-4 < results["backends"].value < 1.1e-3
    assert not results["jacobian"].passed  # against differences of the wrong force
    assert results["finite"].passed and results["reference"].passed
    assert (
        results["force"]
        .failure()
        .startswith(
            "check 'force' failed: the force and finite differences of the energy differ by "
        )
    )


@needs_compiler
def test_the_checks_catch_c_kernels_that_differ_from_numpy(hardening_folder, tmp_path) -> None:
    folder, module = _corrupted(
        hardening_folder,
        tmp_path,
        ".c",
        "energy[2 * i + 1] = energy_1;",
        "energy[2 * i + 1] = 1.001 * energy_1;",
    )
    results = checks.run_checks(folder, module, stress_free=True)
    failed = [c for c in results if not c.passed]
    assert [c.name for c in failed] == ["backends"]
    assert 5e-4 < failed[0].value < 1.1e-3


def test_the_codegen_command_checks_and_writes_a_formulation(tmp_path, capsys) -> None:
    """python -m codegen --formulation FILE --out DIR: the kernels, the record and the checks;
    a formulation that fails is one line on stderr and exit code 1. This one uses the reference
    curvature, an extra per-element input the kernels then take."""
    path = tmp_path / "reference.py"
    path.write_text(
        GOOD_AXIAL
        + "def bending(m, p):\n    return m.EI / 2 * (m.curvature - m.reference_curvature)**2\n"
    )
    out = tmp_path / "out"
    assert (
        codegen_main(["--formulation", str(path), "--out", str(out), "--quadrature", "reduced"])
        == 0
    )
    printed = capsys.readouterr().out
    assert "check force" in printed and "(limit 1e-06) ok" in printed
    record = __import__("json").loads((out / "formulation.json").read_text())
    assert (
        record["module"].startswith("elastic_user_reference_") and record["quadrature"] == "reduced"
    )
    python = checks.import_numpy_module(out, record["module"])
    names = [a[0] for a in python.SIGNATURES["elastic_force"]]
    assert names == [
        "e",
        "length",
        "youngs_modulus",
        "area",
        "second_moment",
        "reference_curvature",
        "force",
        "jacobian",
    ]
    assert (out / f"stepper_{record['module']}.c").exists()
    (tmp_path / "bad.py").write_text(GOOD_AXIAL)
    assert (
        codegen_main(["--formulation", str(tmp_path / "bad.py"), "--out", str(tmp_path / "x")]) == 1
    )
    error = capsys.readouterr().err
    assert (
        error.strip()
        == f"{tmp_path / 'bad.py'}: defines no function bending(m, p): give the bending energy density"
    )


def test_without_sympy_a_scene_without_a_formulation_runs_and_one_with_says_how(tmp_path) -> None:
    body = f"""
        import sys
        from ancf_runtime.app.scene import SceneError, build_system, load_scene
        build_system(load_scene({str(REPO / "scenes" / "cantilever_rollup.toml")!r}))
        assert "sympy" not in sys.modules
        try:
            build_system(load_scene({str(REPO / "scenes" / "hardening_rollup.toml")!r}))
        except SceneError as error:
            print(error)
        """
    env = {**os.environ, "ANCF_CACHE_DIR": str(tmp_path)}
    done = subprocess.run(
        [sys.executable, "-c", BLOCK_SYMPY + textwrap.dedent(body)],
        cwd=REPO,
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    line = done.stdout.strip()
    assert "\n" not in line and "hardening_rollup.toml: model.formulation: " in line
    assert "pip install 'ancf[codegen]'" in line
