"""generated/ is current, byte-deterministic and compiles cleanly."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, has_compiler

from ancf_runtime.kernels import compiler as ccompile
from ancf_runtime.solvers.cengine import library as cstepper

GENERATED = REPO / "generated"
CENGINE = cstepper.CENGINE_DIR


def _run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "codegen", *args],
        cwd=REPO,
        capture_output=True,
        text=True,
        env={**os.environ, **(env or {})},
        timeout=600,
    )


def test_generated_folder_is_up_to_date() -> None:
    result = _run("--check")
    assert result.returncode == 0, result.stdout[-5000:] + result.stderr[-2000:]


def test_check_fails_with_a_diff_when_stale(tmp_path: Path) -> None:
    stale = tmp_path / "generated"
    shutil.copytree(GENERATED, stale, ignore=shutil.ignore_patterns("__pycache__"))
    target = stale / "element_common.c"
    target.write_text(target.read_text().replace("return ANCF_ABI_VERSION;", "return 0;"))
    result = _run("--check", "--out", str(stale))
    assert result.returncode == 1
    assert "generated/element_common.c" in result.stdout
    assert "-    return 0;" in result.stdout


@pytest.mark.parametrize("seed", ["0", "4242"])
def test_output_is_byte_identical_across_hash_seeds(tmp_path: Path, seed: str) -> None:
    result = _run(
        "--variant",
        "green-lagrange",
        "exact",
        "full",
        "--out",
        str(tmp_path),
        env={"PYTHONHASHSEED": seed},
    )
    assert result.returncode == 0, result.stderr
    # An on-demand variant is the same files as a shipped one, and nothing else: its elastic
    # kernels, its stepper (which includes the runtime's hand-written headers) and its damping
    # kernels (loaded only by damped models).
    names = (
        "elastic_gl_exact_full.py",
        "elastic_gl_exact_full.c",
        "stepper_elastic_gl_exact_full.c",
        "damping_gl_exact_full.py",
        "damping_gl_exact_full.c",
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names)
    for name in names:
        assert (tmp_path / name).read_bytes() == (GENERATED / name).read_bytes(), name


def test_every_generated_file_has_the_do_not_edit_header_and_no_timestamp() -> None:
    files = sorted(p for p in GENERATED.iterdir() if p.suffix in (".py", ".c", ".h", ".md"))
    assert len(files) >= 16
    for path in files:
        head = path.read_text().splitlines()[0]
        assert "DO NOT EDIT" in head, path.name
    import re

    stamp = re.compile(r"20\d\d-\d\d-\d\d|\d\d:\d\d:\d\d")
    for path in files:
        assert not stamp.search(path.read_text()), f"{path.name} contains a date or time"


STRICT = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")


def _strict_compile(source: Path, *args: str) -> subprocess.CompletedProcess:
    """The source through the strict flags; the steppers' includes and ABI as cstepper passes them."""
    cc = os.environ.get("CC", "cc")
    abi = f"-DANCF_STEPPER_ABI={cstepper.STEPPER_ABI_VERSION}"
    return subprocess.run(
        [cc, *STRICT, f"-I{CENGINE}", abi, *args, str(source)], capture_output=True, text=True
    )


@pytest.mark.skipif(not has_compiler(), reason="no C compiler")
@pytest.mark.parametrize("source", sorted(p.name for p in GENERATED.glob("*.c")))
def test_generated_c_compiles_without_warnings(source: str, tmp_path: Path) -> None:
    result = _strict_compile(GENERATED / source, "-O2", "-c", "-o", str(tmp_path / "kernel.o"))
    assert result.returncode == 0, result.stderr


def test_generated_folder_holds_no_header() -> None:
    """The C engine's headers are hand-written runtime sources, not generated ones."""
    assert not list(GENERATED.glob("*.h"))


def test_every_engine_header_is_compiled_through_the_generated_steppers() -> None:
    """test_generated_c_compiles_without_warnings checks a header only through the steppers that
    include it (directly or not): every ANCF stepper reaches every header but the floating
    frame's model and core, the floating-frame stepper every header but the ANCF model, its
    machines, rotated nodes (stepper_frames*.h), profiles, dense M^-1 (dense.h) and its core, and both the shared
    loop (stepper_engine.h and what it includes)."""
    headers = {p.name for p in CENGINE.glob("*.h")}
    ancf = {"stepper_core.h", "stepper_model.h", "stepper_machines.h", "profiles.h"}
    ancf |= {"stepper_frames.h", "stepper_frames_model.h", "stepper_machines_work.h", "dense.h"}
    frame = {"floating_frame_core.h", "floating_frame_model.h"}
    assert ancf | frame | {"stepper_engine.h"} <= headers
    steppers = sorted(GENERATED.glob("stepper_*.c"))
    assert len(steppers) >= 8
    for source in steppers:
        reached = [name for name, _ in ccompile.included_headers(source, CENGINE)]
        own, other = (frame, ancf) if source.name == "stepper_floating_frame.c" else (ancf, frame)
        assert reached[0] in own and reached[0].endswith("_core.h"), source.name
        assert set(reached) == headers - other, source.name


def test_the_manifest_carries_the_contract() -> None:
    """What the runtime mirrors of codegen reaches it through the manifest, consistent with the
    modules the manifest lists."""
    import json

    from codegen import contract

    manifest = json.loads((GENERATED / "manifest.json").read_text())
    frame = manifest["floating_frame"]
    assert frame == {
        "module": contract.FLOATING_FRAME_MODULE,
        "variants": list(contract.FLOATING_FRAME_VARIANTS),
        "max_modes": contract.MAX_MODES,
    }
    kernels = manifest["modules"][frame["module"]]["kernels"]
    assert sorted(k for k in kernels if k.startswith("modal_")) == sorted(
        f"modal_{n}" for n in range(1, frame["max_modes"] + 1)
    )
    assert sorted(k for k in kernels if k.startswith("hamiltonian_")) == sorted(
        f"hamiltonian_{n}" for n in range(1, frame["max_modes"] + 1)
    )
    assert manifest["common_module"] in manifest["modules"]
    for name, module in manifest["modules"].items():
        stepper = GENERATED / manifest["stepper_pattern"].format(module=name)
        has_stepper = module["variant"] is not None or name == frame["module"]
        assert stepper.exists() == has_stepper, name


def test_the_on_demand_entry_point_takes_plain_option_names(tmp_path: Path) -> None:
    from codegen.generate import generate_variant_files

    written = generate_variant_files("green-lagrange", "linear", "full", tmp_path / "out")
    assert sorted(p.name for p in written) == [
        "damping_gl_linear_full.c",
        "damping_gl_linear_full.py",
        "elastic_gl_linear_full.c",
        "elastic_gl_linear_full.py",
        "stepper_elastic_gl_linear_full.c",
    ]
    for path in written:
        assert path.read_bytes() == (GENERATED / path.name).read_bytes(), path.name
    with pytest.raises(ValueError, match="unknown bending model 'curly'"):
        generate_variant_files("green-lagrange", "curly", "full", tmp_path / "bad")
