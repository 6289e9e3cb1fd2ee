"""docs/api.md names every public name of the package, every Result and Fields member and every
array the units table names."""

from __future__ import annotations

import dataclasses

import pytest
from conftest import REPO

import ancf_runtime
from ancf_runtime import Fields, Result
from ancf_runtime.core.quantities import NAMES

API = (REPO / "docs" / "api.md").read_text(encoding="utf-8")


def _members(cls: type) -> list[str]:
    fields = [f.name for f in dataclasses.fields(cls)]
    return sorted({*fields, *(n for n in dir(cls) if not n.startswith("_"))})


@pytest.mark.parametrize("name", ancf_runtime.__all__)
def test_every_export_is_documented(name: str) -> None:
    assert f"`{name}" in API, f"docs/api.md lacks {name}"


@pytest.mark.parametrize("name", _members(Result))
def test_every_result_member_is_documented(name: str) -> None:
    assert f"`{name}" in API, f"docs/api.md lacks Result.{name}"


@pytest.mark.parametrize("name", _members(Fields))
def test_every_fields_member_is_documented(name: str) -> None:
    assert f"`{name}" in API, f"docs/api.md lacks Fields.{name}"


@pytest.mark.parametrize("name", sorted(NAMES))
def test_every_named_array_is_documented(name: str) -> None:
    assert f"`{name}`" in API, f"docs/api.md lacks the array {name}"


MODEL_CLASSES = (
    "Beam",
    "Arc",
    "Joint",
    "Load",
    "Body",
    "Motor",
    "Damping",
    "Formulation",
    "Probe",
    "Ramp",
    "SpinUp",
    "Harmonic",
    "RestToRest",
    "Table",
)


@pytest.mark.parametrize("name", MODEL_CLASSES)
def test_every_model_field_is_documented(name: str) -> None:
    """Each constructor field of the model classes is named in the class's row of docs/api.md."""
    cls = getattr(ancf_runtime, name)
    row = next(
        line
        for line in API.splitlines()
        if line.startswith("| `") and f"`{name}`" in line.split("|")[1]
    )
    fields = [f.name for f in dataclasses.fields(cls) if f.init and not f.name.startswith("_")]
    missing = [f for f in fields if f"`{f}`" not in row]
    assert not missing, f"docs/api.md's {name} row lacks {missing}"
