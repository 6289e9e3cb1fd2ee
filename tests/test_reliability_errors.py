"""Errors in the words of the interface used: a static model its joints do not hold is refused
before any load step, as "not held" (scene keys in the CLI, a ModelError in Python), instead
of a Newton failure that blamed load steps and quadrature."""

from __future__ import annotations

import pytest
from conftest import REPO, run_ancf

from ancf_runtime import Beam, Joint, Model, System
from ancf_runtime.core.errors import ModelError
from ancf_runtime.core.model import Point
from ancf_runtime.solvers.analyses import run_static
from ancf_runtime.solvers.held import free_motions, not_held

ELASTICA = (REPO / "scenes" / "cantilever_elastica.toml").read_text()
CLAMP = '[[joints]]\ntype = "clamp"\nat = "beam.start"\n'


def beam() -> Beam:
    return Beam("b", (0.0, 0.0), (1.0, 0.0), 4, 7850.0, 2e11, 1e-3, 1e-8)


@pytest.mark.parametrize(
    ("joints", "free"),
    [
        ((), 3),
        ((("pin", 0.0),), 1),
        ((("pin", 0.0), ("pin", 1.0)), 0),
        ((("clamp", 0.0),), 0),
        ((("clamp", 0.5),), 0),
    ],
)
def test_free_motions_count_what_the_joints_leave(joints, free) -> None:
    b = beam()
    model = Model(beams=[b], joints=[Joint(kind, Point(b.name, s)) for kind, s in joints])
    assert free_motions(System(model, "numpy")).shape[1] == free


def test_a_chain_hinged_to_a_clamped_beam_can_still_turn() -> None:
    first = beam()
    second = Beam("c", (1.0, 0.0), (2.0, 0.0), 4, 7850.0, 2e11, 1e-3, 1e-8)
    revolute = Joint("revolute", first.end_point, second.start_point)
    model = Model(beams=[first, second], joints=[Joint("clamp", first.start_point), revolute])
    assert "beam 'c' can still move as a rigid body" in not_held(System(model, "numpy"))
    weld = Joint("weld", first.end_point, second.start_point)
    welded = Model(beams=[first, second], joints=[Joint("clamp", first.start_point), weld])
    assert not_held(System(welded, "numpy")) == ""


def test_a_servo_holds_the_rotation_a_single_pin_leaves() -> None:
    """A servo (a motor with stiffness) resists the turn about its pin; a torque motor does not."""
    from ancf_runtime.core.motors import Motor

    for motor, free in (
        (Motor("hub", Point("b", 0.0), angle=0.3, stiffness=50.0), 0),
        (Motor("hub", Point("b", 0.0), torque=1.0), 1),
    ):
        b = beam()
        model = Model(beams=[b], joints=[Joint("pin", b.start_point)], motors=[motor])
        assert free_motions(System(model, "numpy")).shape[1] == free


def test_the_python_api_says_not_held_in_its_own_words() -> None:
    system = System(Model(beams=[beam()]), "numpy")
    with pytest.raises(ModelError, match="the model is not held") as error:
        run_static(system)
    message = str(error.value)
    assert error.value.subject == ("joints",)
    assert "no joint holds beam 'b'" in message and "3 rigid-body motions" in message
    for wrong in ("load_steps", "quadrature", "Newton", "[[", "Formulation("):
        assert wrong not in message


@pytest.mark.parametrize("command", ["check", "run"])
def test_the_command_line_says_not_held_with_the_scene_key(tmp_path, command) -> None:
    assert CLAMP in ELASTICA
    scene = tmp_path / "free.toml"
    scene.write_text(ELASTICA.replace(CLAMP, ""))
    args = ("--out", str(tmp_path / "out"), "--no-plots") if command == "run" else ()
    done = run_ancf(command, str(scene), *args)
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert f"{scene}: joints: the model is not held" in done.stderr
    assert "load step" not in done.stderr and "quadrature" not in done.stderr
    assert not (tmp_path / "out").exists()
    pinned = tmp_path / "pinned.toml"
    pinned.write_text(ELASTICA.replace('type = "clamp"', 'type = "pin"'))
    done = run_ancf("check", str(pinned))
    assert done.returncode == 2 and "1 rigid-body motion free: beam 'beam'" in done.stderr


def test_every_test_docs_reliability_cites_exists() -> None:
    """docs/reliability.md names the test of each promise: each named test is there."""
    import re

    text = (REPO / "docs" / "reliability.md").read_text()
    assert "docs/reliability.md" in (REPO / "README.md").read_text()
    cited = re.findall(r"(test_[a-z_]+\.py)((?:(?:::|`, `::)test_[a-z_]+)*)", text)
    assert len(cited) > 20
    for file, names in cited:
        source = (REPO / "tests" / file).read_text()
        for name in re.findall(r"::(test_[a-z_]+)", names):
            assert f"def {name}(" in source, f"docs/reliability.md cites {file}::{name}"
