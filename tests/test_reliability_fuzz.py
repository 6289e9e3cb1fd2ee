"""Fuzzed scene files: whatever the structure or the values, `ancf` exits 0, 2 or 3, writes
one line on stderr for a bad scene (exit 2), never a traceback, and loses nothing that was in
--out before.

Each example mutates the paper pendulum scene (values replaced by values of any TOML type,
keys deleted or added, tables replaced) or its text (characters inserted or removed), and runs
`ancf check` or a short `ancf run` in this process (an exception escaping main() fails the
test with its traceback). The number of examples is bounded so that the module takes well
under a minute.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
import tempfile
import tomllib
from pathlib import Path
from typing import Any

from conftest import REPO
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ancf_runtime.app.cli import main
from ancf_runtime.app.sweep.values import toml_value

BASE = tomllib.loads((REPO / "scenes" / "paper_pendulum.toml").read_text())
BASE["solver"]["end_time"] = 0.05
# Runs are bounded: a few seconds and a few MB whatever the fuzzed values ask for.
BOUNDS = ("--set", "solver.max_wall_time=3", "--set", "solver.max_stored_mb=100")
FUZZ = settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

SCALARS = st.one_of(
    st.booleans(),
    st.sampled_from([0, -1, 1, 2, 3, 7, 10**6, 10**20, -(10**20)]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([1e-12, 1e-3, 0.5, 1e308, -1e308, 5e-324]),
    st.text(max_size=12),
    st.sampled_from(["arm.start", "arm.end", "arm@0.5", "pin", "clamp", "static", "modes", "rk4"]),
    st.just("x" * 300),
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=6,
)


def paths(data: Any, prefix: tuple = ()) -> list[tuple]:
    """Every key path of a parsed scene, tables and arrays included."""
    found = [prefix] if prefix else []
    if isinstance(data, dict):
        for key, value in data.items():
            found += paths(value, (*prefix, key))
    elif isinstance(data, list):
        for i, value in enumerate(data):
            found += paths(value, (*prefix, i))
    return found


PATHS = paths(BASE)
MUTATION = st.one_of(
    st.tuples(st.just("set"), st.sampled_from(PATHS), VALUES),
    st.tuples(st.just("delete"), st.sampled_from(PATHS), st.none()),
    st.tuples(
        st.just("add"), st.sampled_from([(), *PATHS]), st.tuples(st.text(max_size=8), VALUES)
    ),
)


def mutate(data: dict, mutations: list) -> dict:
    data = copy.deepcopy(data)
    for kind, path, value in mutations:
        parent = data
        try:
            for key in path[:-1] if kind != "add" else path:
                parent = parent[key]
            if kind == "set":
                parent[path[-1]] = value
            elif kind == "delete":
                del parent[path[-1]]
            elif isinstance(parent, dict):
                parent[value[0]] = value[1]
        except (KeyError, IndexError, TypeError):
            continue  # an earlier mutation removed or replaced this path
    return data


def toml_text(data: dict) -> str:
    """A scene as TOML: each top-level key as one line (tables become inline tables)."""
    return "".join(f"{json.dumps(key)} = {toml_value(value)}\n" for key, value in data.items())


CODES: list[int] = []  # the exit codes seen, for a look at what the fuzz reached


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def check_case(text: str, command: str) -> int:
    """Run `ancf COMMAND` on the scene text; assert the promises of the command line; returns
    the exit code."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        scene = folder / "scene.toml"
        scene.write_text(text, encoding="utf-8", errors="surrogatepass")
        out = folder / "out"
        out.mkdir()
        (out / "notes.txt").write_text("the user's notes")
        (out / "probe_mine.csv").write_text("t,x\n")
        before = snapshot(out)
        args = [command, str(scene)]
        if command == "run":
            args += ["--out", str(out), "--quiet", "--no-plots", *BOUNDS]
        stderr, stdout = io.StringIO(), io.StringIO()
        with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(stdout):
            code = main(args)
        lines = stderr.getvalue().splitlines()
        assert code in (0, 2, 3), (code, lines)
        assert "Traceback" not in stderr.getvalue()
        assert all(line.startswith("ancf: ") and len(line) <= 900 for line in lines), lines
        if code == 2:
            assert len(lines) == 1, lines
            assert snapshot(out) == before  # a bad scene touches nothing
        kept = snapshot(out)
        assert kept["notes.txt"] == before["notes.txt"]
        assert kept["probe_mine.csv"] == before["probe_mine.csv"]
        CODES.append(code)
        return code


@FUZZ
@given(st.lists(MUTATION, min_size=1, max_size=4))
def test_fuzzed_scene_structure_and_values_with_check(mutations) -> None:
    check_case(toml_text(mutate(BASE, mutations)), "check")


@settings(FUZZ, max_examples=40)
@given(st.lists(MUTATION, min_size=1, max_size=3))
def test_fuzzed_scenes_run_or_fail_cleanly(mutations) -> None:
    check_case(toml_text(mutate(BASE, mutations)), "run")


@FUZZ
@given(st.data())
def test_fuzzed_scene_text(data) -> None:
    """Characters inserted into or cut from the file: syntax errors are one line too."""
    text = (REPO / "scenes" / "paper_pendulum.toml").read_text()
    for _ in range(data.draw(st.integers(1, 3))):
        at = data.draw(st.integers(0, len(text)))
        if data.draw(st.booleans()):
            text = text[:at] + data.draw(st.text(max_size=6)) + text[at:]
        else:
            text = text[:at] + text[at + data.draw(st.integers(1, 40)) :]
    check_case(text, "check")


def test_the_fuzz_can_reach_a_valid_scene() -> None:
    """The mutation of nothing is the base scene itself, which checks and runs (exit 0): the
    fuzz starts from a scene that works, so its failures are the mutations'."""
    assert math.isclose(BASE["solver"]["end_time"], 0.05)
    assert check_case(toml_text(BASE), "check") == 0
    assert check_case(toml_text(BASE), "run") == 0
