"""docs/scene.schema.json: generated from the scene reader's tables and the settings, current,
accepting every shipped scene and refusing the mistakes the reader refuses."""

from __future__ import annotations

import copy
import json
import tomllib

import pytest
from conftest import REPO

from ancf_runtime.app.scene import KEYS
from ancf_runtime.app.scene.jsonschema import scene_schema, schema_text
from ancf_runtime.app.scene.schema import TYPES

jsonschema = pytest.importorskip("jsonschema")
SCENES = sorted((REPO / "scenes").glob("*.toml"))
COMMITTED = REPO / "docs" / "scene.schema.json"


@pytest.fixture(scope="module")
def validator():
    schema = scene_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def test_committed_schema_is_current() -> None:
    assert COMMITTED.read_text(encoding="utf-8") == schema_text(), (
        "docs/scene.schema.json is stale: run `ancf schema --out docs/scene.schema.json`"
    )


def test_every_key_has_a_type() -> None:
    for table, keys in KEYS.items():
        if table != "solver":
            assert set(keys) == set(TYPES[table]), f"schema.TYPES[{table!r}] must type every key"


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_every_shipped_scene_is_valid(path, validator) -> None:
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    assert [e.message for e in validator.iter_errors(data)] == []


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d["beams"][0].update(lenght=1.8), "'lenght' was unexpected"),
        (lambda d: d["beams"][0].update(youngs_modulus=-1.0), "less than or equal to the minimum"),
        (lambda d: d["solver"].update(integrator="rk5"), "'rk5' is not one of"),
        (lambda d: d["solver"].update(max_iterations=0), "less than the minimum of 1"),
        (lambda d: d["joints"][0].update(at="arm.middle"), "does not match"),
        (lambda d: d.pop("beams"), "'beams' is a required property"),
        (lambda d: d["output"].update(color_by="stress"), "'stress' is not one of"),
        (lambda d: d["solver"].update(adaptive="no"), "'no' is not of type 'boolean'"),
    ],
    ids=["typo", "negative", "integrator", "iterations", "point", "no-beams", "color", "bool"],
)
def test_a_bad_scene_is_refused(change, message, validator) -> None:
    data = copy.deepcopy(tomllib.loads((REPO / "scenes" / "paper_pendulum.toml").read_text()))
    change(data)
    errors = [e.message for e in validator.iter_errors(data)]
    assert any(message in e for e in errors), errors


def test_solver_keys_carry_their_settings_documentation() -> None:
    solver = json.loads(schema_text())["properties"]["solver"]["properties"]
    assert (
        solver["time_step"]["exclusiveMinimum"] == 0 and "(s)" in solver["time_step"]["description"]
    )
    assert solver["spectral_radius"]["maximum"] == 1.0
    assert "default 12 (dynamic), 25 (static)" in solver["max_iterations"]["description"]
