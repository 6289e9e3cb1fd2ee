"""Bad scenes and bad arguments: exit code 2, one line on stderr naming the file and the key.

Most cases run `ancf check` in-process through cli.main (fast); a few run the real command in a
subprocess. A property-based test feeds random and mutated scenes and accepts nothing but a
valid scene or a SceneError.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ancf_runtime.app import cli, scene
from benchmarks.cases import PAPER

REPO = Path(__file__).resolve().parent.parent
SCENES = REPO / "scenes"
BASE = (SCENES / "paper_pendulum.toml").read_text()


def _edit(old: str, new: str, count: int = 1):
    def apply(text: str) -> str:
        assert old in text, f"test bug: {old!r} is not in the base scene"
        return text.replace(old, new, count)

    return apply


def _append(extra: str):
    return lambda text: text + "\n" + extra + "\n"


SECOND_BEAM = """
[[beams]]
name = "arm"
start = [1.8, 0.0]
end = [3.6, 0.0]
elements = 2
""" + "".join(f"{key} = {value!r}\n" for key, value in PAPER.params().items())  # the paper's beam

# (case id, text edit or None, --set overrides, substring the key part must contain)
CASES = [
    (
        "syntax-value",
        _edit("youngs_modulus = 68.95e9", "youngs_modulus = 68.95e9e"),
        [],
        "beams[0].youngs_modulus",
    ),
    ("syntax-header", _edit("[solver]", "[solver"), [], "TOML syntax error"),
    (
        "syntax-duplicate-key",
        _edit("elements = 4", "elements = 4\nelements = 5"),
        [],
        "TOML syntax error",
    ),
    (
        "unknown-top-key",
        _edit('analysis = "dynamic"', 'analysis = "dynamic"\ntitel = "x"'),
        [],
        "did you mean 'title'",
    ),
    ("unknown-beam-key", _edit("area = 0.0025", "aera = 0.0025"), [], "beams[0].aera"),
    ("unknown-table", _edit("[solver]", "[solvr]"), [], "did you mean 'solver'"),
    (
        "typo-suggests",
        _edit("youngs_modulus", "youngs_modulos"),
        [],
        "did you mean 'youngs_modulus'",
    ),
    ("elements-string", None, ['beams[0].elements="four"'], "beams[0].elements"),
    ("elements-fraction", None, ["beams[0].elements=4.5"], "beams[0].elements"),
    ("elements-zero", None, ["beams.arm.elements=0"], "beams[0].elements"),
    ("elements-huge", None, ["beams.arm.elements=100000000"], "beams[0].elements"),
    ("missing-area", _edit("area = 0.0025                     # m^2\n", ""), [], "beams[0].area"),
    ("missing-beams", None, ["beams=[]"], "beams"),
    ("no-beams-key", lambda t: t[: t.index("[[beams]]")], [], "beams"),
    ("duplicate-beam", _edit("[[joints]]", SECOND_BEAM + "\n[[joints]]"), [], "beams[1].name"),
    ("duplicate-probe", None, ['probes[1].name="tip"'], "probes[1].name"),
    ("point-off-beam", None, ['joints[0].at="arm@2.5"'], "joints[0].at"),
    ("point-negative", None, ['probes[0].at="arm@-0.1"'], "probes[0].at"),
    ("point-unknown-beam", None, ['probes[0].at="arms.end"'], "did you mean 'arm'"),
    ("point-bad-form", None, ['probes[0].at="arm.middle"'], "probes[0].at"),
    ("point-not-string", None, ["probes[0].at=1.8"], "probes[0].at"),
    ("point-nan", None, ['probes[0].at="arm@nan"'], "probes[0].at"),
    ("negative-E", None, ["beams.arm.youngs_modulus=-1"], "beams[0].youngs_modulus"),
    ("zero-area", None, ["beams.arm.area=0"], "beams[0].area"),
    ("negative-density", None, ["beams.arm.density=-2766"], "beams[0].density"),
    ("zero-second-moment", None, ["beams.arm.second_moment=0.0"], "beams[0].second_moment"),
    ("zero-length", None, ["beams.arm.end=[0,0]"], "beams[0].end"),
    ("end-not-pair", None, ["beams.arm.end=[1,2,3]"], "beams[0].end"),
    ("zero-time-step", None, ["solver.time_step=0"], "solver.time_step"),
    ("negative-end-time", None, ["solver.end_time=-1"], "solver.end_time"),
    ("unknown-integrator", None, ["solver.integrator=rk45"], "did you mean 'rk4'"),
    (
        "unknown-profile",
        None,
        ['joints[0].type="clamp"', 'joints[0].rotation={profile="spinup", angular_velocity=1.0}'],
        "joints[0].rotation.profile",
    ),
    (
        "spin-up-no-ramp",
        None,
        ['joints[0].type="clamp"', 'joints[0].rotation={profile="spin-up", angular_velocity=1.0}'],
        "joints[0].rotation.ramp_time",
    ),
    (
        "rotation-on-pin",
        None,
        ['joints[0].rotation={profile="constant", angular_velocity=1.0}'],
        "joints[0].rotation",
    ),
    (
        "stretch-on-plain-clamp",
        None,
        ['joints[0].type="clamp"', "joints[0].stretch=false"],
        "joints[0].stretch",
    ),
    (
        "driven-clamp-between-nodes",
        None,
        [
            'joints[0].type="clamp"',
            'joints[0].at="arm@0.2"',
            'joints[0].rotation={profile="constant", angular_velocity=1.0}',
        ],
        "joints[0]",
    ),
    ("unknown-joint", None, ["joints[0].type=hinge"], "joints[0].type"),
    ("unknown-load", None, ['loads=[{type="torque", at="arm.end", value=1.0}]'], "loads[0].type"),
    ("unknown-probe-type", None, ["probes[0].type=displacement"], "probes[0].type"),
    ("unknown-analysis", None, ["analysis=transient"], "analysis"),
    ("unknown-backend", None, ["solver.backend=cuda"], "solver.backend"),
    ("unknown-bending", None, ["model.bending=exakt"], "did you mean 'exact'"),
    (
        "nan-value",
        _edit("youngs_modulus = 68.95e9", "youngs_modulus = nan"),
        [],
        "beams[0].youngs_modulus",
    ),
    ("inf-value", None, ["solver.time_step=inf"], "solver.time_step"),
    ("minus-inf-gravity", None, ["model.gravity=[0.0, -inf]"], "model.gravity[1]"),
    ("gravity-three", None, ["model.gravity=[0, -9.81, 0]"], "model.gravity"),
    ("spectral-radius", None, ["solver.spectral_radius=1.5"], "solver.spectral_radius"),
    ("every-zero", None, ["output.every=0"], "output.every"),
    ("bool-for-number", None, ["beams.arm.density=true"], "beams[0].density"),
    ("number-for-bool", None, ["output.plots=1"], "output.plots"),
    ("date-for-number", _edit("end_time = 2.0", "end_time = 1979-05-27"), [], "solver.end_time"),
    ("title-number", None, ["title=5"], "title"),
    ("zero-tolerance", None, ["solver.tolerance=0"], "solver.tolerance"),
    ("zero-load-steps", None, ["solver.load_steps=0"], "solver.load_steps"),
    ("bad-beam-name", None, ['beams[0].name="arm.1"'], "beams[0].name"),
    ("bad-probe-name", None, ['probes[0].name="../escape"'], "probes[0].name"),
    (
        "revolute-apart",
        _append(
            SECOND_BEAM.replace('"arm"', '"arm2"').replace("[1.8, 0.0]", "[1.9, 0.0]")
            + '[[joints]]\ntype = "revolute"\nbetween = ["arm.end", "arm2.start"]'
        ),
        [],
        "joints[1].between",
    ),
    ("revolute-with-at", None, ['joints[0].type="revolute"'], "joints[0].at"),
    (
        "pin-with-between",
        None,
        ['joints=[{type="pin", between=["arm.start", "arm.end"]}]'],
        "joints[0].between",
    ),
    (
        "redundant-joint",
        None,
        ['joints=[{type="pin", at="arm.start"}, {type="clamp", at="arm.start"}]'],
        "joints[1]",
    ),
    ("frame-on-position", None, ['probes[0].frame="arm.start"'], "probes[0].frame"),
    ("velocity-in-static", None, ["analysis=static"], "probes[2].type"),
    ("force-scalar", None, ['loads=[{type="force", at="arm.end", value=10.0}]'], "loads[0].value"),
    (
        "moment-vector",
        None,
        ['loads=[{type="moment", at="arm.end", value=[0.0, 1.0]}]'],
        "loads[0].value",
    ),
    (
        "negative-ramp",
        None,
        ['loads=[{type="force", at="arm.end", value=[0.0, 1.0], ramp_time=-1}]'],
        "loads[0].ramp_time",
    ),
    (
        "spin-without-support",
        None,
        ["joints=[]", "initial.angular_velocity=2.0"],
        "initial.angular_velocity",
    ),
    ("too-many-modes", None, ["analysis=modes", "probes=[]", "solver.modes=1000"], "solver.modes"),
    ("beams-not-array", None, ["beams=3"], "beams"),
    ("model-not-table", None, ["model=1"], "model"),
    ("set-no-equals", None, ["solver.time_step"], "--set solver.time_step"),
    ("set-unknown-name", None, ["beams.foo.area=1"], "--set beams.foo.area"),
    ("set-index-range", None, ["beams[3].area=1"], "--set beams[3].area"),
    ("set-bad-path", None, ["solver..time_step=1"], "--set solver..time_step"),
]


def _check(path: Path, overrides: list[str], capsys) -> tuple[int, str, str]:
    argv = ["check", str(path)]
    for item in overrides:
        argv += ["--set", item]
    code = cli.main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _assert_one_line_error(code: int, err: str, path: Path, expected: str) -> None:
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert str(path) in lines[0], lines[0]
    assert expected in lines[0], lines[0]


def test_at_least_thirty_distinct_cases() -> None:
    assert len({c[0] for c in CASES}) == len(CASES) >= 30


@pytest.mark.parametrize(
    ("edit", "overrides", "expected"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_bad_scene(tmp_path: Path, capsys, edit, overrides, expected) -> None:
    path = tmp_path / "bad_scene.toml"
    path.write_text(edit(BASE) if edit else BASE)
    code, out, err = _check(path, overrides, capsys)
    _assert_one_line_error(code, err, path, expected)
    assert out == ""


def test_the_base_scene_is_valid(tmp_path: Path, capsys) -> None:
    path = tmp_path / "good.toml"
    path.write_text(BASE)
    code, out, err = _check(path, [], capsys)
    assert code == 0, err
    assert "scene ok" in out


def test_syntax_error_names_the_line(tmp_path: Path, capsys) -> None:
    path = tmp_path / "bad.toml"
    text = BASE.replace("elements = 4", "elements = = 4")
    line = text.splitlines().index("elements = = 4") + 1
    path.write_text(text)
    code, _, err = _check(path, [], capsys)
    assert code == 2
    assert f"{path}:{line}: beams[0].elements: TOML syntax error" in err


def test_missing_file(tmp_path: Path, capsys) -> None:
    path = tmp_path / "nowhere.toml"
    code, _, err = _check(path, [], capsys)
    _assert_one_line_error(code, err, path, "cannot read")


def test_not_utf8(tmp_path: Path, capsys) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes(BASE.replace("Flexible", "Fl\xe9xible").encode("latin-1"))
    code, _, err = _check(path, [], capsys)
    _assert_one_line_error(code, err, path, "UTF-8")


def test_out_folder_is_a_file(tmp_path: Path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    code = cli.main(
        ["run", str(SCENES / "paper_pendulum.toml"), "--out", str(blocker / "x"), "--no-plots"]
    )
    err = capsys.readouterr().err
    assert code == 2 and "--out" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "argv",
    [
        [],
        ["explode"],
        ["run"],
        ["run", "scenes/paper_pendulum.toml", "--progress", "fast"],
        ["check", "x.toml", "--backend", "cuda"],
        ["compile", "--jobs", "0"],
    ],
    ids=["nothing", "unknown-command", "no-scene", "bad-progress", "bad-backend", "no-jobs"],
)
def test_bad_arguments(argv: list[str], capsys) -> None:
    code = cli.main(argv)
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("ancf: error:"), err
    assert "ancf ancf" not in err


def test_ancf_alone_names_the_commands(capsys) -> None:
    assert cli.main([]) == 2
    err = capsys.readouterr().err
    assert all(name in err for name in cli.COMMANDS) and "(see `ancf --help`)" in err
    assert cli.main(["run"]) == 2
    assert "(see `ancf run --help`)" in capsys.readouterr().err


def test_help_and_version(capsys) -> None:
    assert cli.main(["--help"]) == 0
    assert cli.main(["--version"]) == 0
    assert "ancf" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        (["beams.arm.youngs_modulus=nan"], "beams[0].youngs_modulus"),
        (["solver.integrator=euler"], "solver.integrator"),
    ],
)
def test_bad_scene_in_a_subprocess(overrides: list[str], expected: str, tmp_path: Path) -> None:
    argv = [
        sys.executable,
        "-m",
        "ancf_runtime.app.cli",
        "run",
        "scenes/paper_pendulum.toml",
        "--out",
        str(tmp_path),
    ]
    for item in overrides:
        argv += ["--set", item]
    done = subprocess.run(argv, cwd=REPO, capture_output=True, text=True, timeout=120)
    _assert_one_line_error(
        done.returncode, done.stderr, Path("scenes/paper_pendulum.toml"), expected
    )
    assert not (tmp_path / "summary.json").exists()


# ---------------------------------------------------------------------------- consistency
def test_every_key_is_documented() -> None:
    doc = (REPO / "docs" / "scene-format.md").read_text()
    for table, keys in scene.KEYS.items():
        for key in keys:
            forms = (f"`{key}`", f"`[{key}]`", f"`[[{key}]]`")
            assert any(f in doc for f in forms), f"docs/scene-format.md lacks {table}.{key}"


# ---------------------------------------------------------------------------- property-based
def _toml_value(value) -> str:
    """A TOML value on one line (inline tables), enough for mutated scenes."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return (
            "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(v)}" for k, v in value.items()) + "}"
        )
    raise TypeError(value)


def _dump(data: dict) -> str:
    return "\n".join(f"{json.dumps(k)} = {_toml_value(v)}" for k, v in data.items()) + "\n"


def _paths(node, prefix=()):
    """Every (container path, key) in a parsed scene."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield prefix, key
            yield from _paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield prefix, i
            yield from _paths(value, (*prefix, i))


def _at(data, path):
    for part in path:
        data = data[part]
    return data


SHIPPED = {p.name: tomllib.loads(p.read_text()) for p in sorted(SCENES.glob("*.toml"))}
ODD_VALUES = st.one_of(
    st.sampled_from(
        [
            0,
            -1,
            1,
            3,
            2**63 - 1,
            0.0,
            -0.0,
            1e-300,
            1e300,
            math.nan,
            math.inf,
            -math.inf,
            True,
            False,
        ]
    ),
    st.sampled_from(
        ["", "arm", "arm.end", "arm@0.5", "arm@99", "beam.start", "pin", "clamp", "x@y", "rk4"]
    ),
    st.sampled_from([[], [0.0], [0.0, 0.0], [1.0, "x"], [{}], {}, {"profile": "spin-up"}]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.text(max_size=12),
)


@st.composite
def mutated_scenes(draw) -> dict:
    data = json.loads(json.dumps(SHIPPED[draw(st.sampled_from(sorted(SHIPPED)))]))
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_paths(data))
        if not paths:
            break
        parent_path, key = draw(st.sampled_from(paths))
        parent = _at(data, parent_path)
        operation = draw(st.sampled_from(["replace", "delete", "rename", "add", "duplicate"]))
        if operation == "replace":
            parent[key] = draw(ODD_VALUES)
        elif operation == "delete":
            del parent[key]
        elif operation == "rename" and isinstance(parent, dict):
            parent[key + draw(st.sampled_from(["s", "_", "x"]))] = parent.pop(key)
        elif operation == "add" and isinstance(parent, dict):
            parent[draw(st.text(alphabet="abcdefghij_", min_size=1, max_size=8))] = draw(ODD_VALUES)
        elif operation == "duplicate" and isinstance(parent, list):
            parent.append(json.loads(json.dumps(parent[key])))
    return data


def _check_never_crashes(path: Path, capsys) -> None:
    code, out, err = _check(path, [], capsys)
    assert code in (0, 2), err
    if code == 2:
        assert len(err.strip().splitlines()) == 1 and str(path) in err, err
    else:
        assert "degrees of freedom" in out


SETTINGS = settings(
    max_examples=100,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


@SETTINGS
@given(data=mutated_scenes())
def test_mutated_scenes_never_crash(data: dict, tmp_path: Path, capsys) -> None:
    path = tmp_path / "mutated.toml"
    path.write_text(_dump(data))
    _check_never_crashes(path, capsys)


@SETTINGS
@given(
    name=st.sampled_from(sorted(SHIPPED)),
    cuts=st.lists(
        st.tuples(st.floats(0, 1), st.integers(0, 8), st.text(max_size=4)), min_size=1, max_size=3
    ),
)
def test_mutated_text_never_crashes(name: str, cuts, tmp_path: Path, capsys) -> None:
    text = (SCENES / name).read_text()
    for where, length, insert in cuts:
        i = int(where * len(text))
        text = text[:i] + insert + text[i + length :]
    path = tmp_path / "garbled.toml"
    path.write_text(text)
    _check_never_crashes(path, capsys)


@settings(max_examples=50, deadline=None)
@given(text=st.text(max_size=200))
def test_random_text_raises_only_scene_errors(text: str) -> None:
    try:
        scene.parse_scene(text, "random.toml")
    except scene.SceneError as error:
        assert "\n" not in str(error) and str(error).startswith("random.toml")


@settings(max_examples=50, deadline=None)
@given(key=st.text(max_size=20), value=st.text(max_size=20))
def test_random_overrides_raise_only_scene_errors(key: str, value: str) -> None:
    try:
        scene.parse_scene(BASE, "base.toml", [f"{key}={value}"])
    except scene.SceneError as error:
        assert "\n" not in str(error)


def test_pathological_scene_text_gives_one_line(tmp_path) -> None:
    """Thousands of nested brackets, a byte-order mark and a 100,000-character name: one line
    each (exit 2), or, for the byte-order mark, a scene that loads."""
    deep = tmp_path / "deep.toml"
    deep.write_text("title = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(scene.SceneError, match="nested more than 32 levels"):
        scene.load_scene(deep)
    text = (REPO / "scenes" / "paper_pendulum.toml").read_text()
    bom = tmp_path / "bom.toml"
    bom.write_text(text, encoding="utf-8-sig")
    assert scene.load_scene(bom).model.beams[0].name == "arm"
    long = tmp_path / "long.toml"
    long.write_text(text.replace('name = "arm"', f'name = "{"a" * 100000}"', 1))
    with pytest.raises(scene.SceneError) as error:
        scene.load_scene(long)
    assert len(str(error.value)) < 600 and "at most 64 characters" in str(error.value)


def test_a_broken_pipe_ends_quietly(tmp_path) -> None:
    """`ancf check scene.toml | head -1`: exit 0 and no BrokenPipeError."""
    shell = f"{sys.executable} -m ancf_runtime.app.cli check {REPO / 'scenes' / 'paper_pendulum.toml'} | head -1"
    done = subprocess.run(["bash", "-o", "pipefail", "-c", shell], capture_output=True, text=True)
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    assert done.stdout.startswith("scene: ")
