"""The JSON Schema of scene files, for editors that complete and check TOML (docs/scene.schema.json).

Generated from the scene's own definitions, so it cannot drift from the reader: the tables and
keys (schema.KEYS), the type of every key and which are required (schema.TYPES), and the
[solver] keys from the settings' metadata (their choices, ranges, units and documentation). Written by
``ancf schema --out docs/scene.schema.json``; a test checks that the committed file is current.
Unknown keys are refused, as the reader refuses them.
"""

from __future__ import annotations

import json
from dataclasses import MISSING
from typing import Any

from ...solvers.settings import OPTIONS_OF_ANALYSIS
from .schema import BACKENDS, KEYS, PROFILE, REQUIRED, TABLE, TABLES, TYPES, scene_fields

SCHEMA_ID = "https://ancf.invalid/scene.schema.json"


def setting_type(name: str) -> dict[str, Any]:
    """A [solver] key from the metadata of its settings fields (every analysis that has it)."""
    found = [
        (analysis, f)
        for analysis, cls in OPTIONS_OF_ANALYSIS.items()
        for f in scene_fields(cls)
        if f.name == name
    ]
    first = found[0][1]
    meta = first.metadata
    if "choices" in meta:
        out: dict[str, Any] = {"type": "string", "enum": list(meta["choices"])}
    elif meta.get("boolean"):
        out = {"type": "boolean"}
    elif meta.get("integer"):
        out = {"type": "integer", "minimum": meta.get("minimum", 1)}
        if meta.get("maximum") is not None:
            out["maximum"] = meta["maximum"]
    else:
        out = {"type": "number"}
        if meta.get("positive"):
            out["exclusiveMinimum"] = 0
        for key in ("minimum", "maximum"):
            if meta.get(key) is not None:
                out[key] = meta[key]
    unit = f" ({meta['unit']})" if meta.get("unit") else ""
    defaults = {
        a: f.default for a, f in found if f.default is not MISSING and f.default != float("inf")
    }
    shown = ", ".join(f"{v!r} ({a})" for a, v in defaults.items())
    out["description"] = f"{meta.get('doc', name)}{unit}; {', '.join(a for a, _ in found)}" + (
        f"; default {shown}" if shown else ""
    )
    return out


def table_schema(table: str) -> dict[str, Any]:
    """The schema of one table of KEYS, nested tables included."""
    properties: dict[str, Any] = {}
    for key in KEYS[table]:
        if table == "solver":
            properties[key] = (
                {"type": "string", "enum": list(BACKENDS), "description": "kernel backend"}
                if key == "backend"
                else setting_type(key)
            )
            continue
        kind, description = TYPES[table][key][:2]
        path = f"{table}.{key}" if table else key
        if kind == TABLE:
            properties[key] = {**table_schema(path), "description": description}
        elif kind == PROFILE:
            properties[key] = {
                "oneOf": [{"type": "number"}, table_schema("profile")],
                "description": f"{description}: a number (a constant) or a profile table",
            }
        elif kind == TABLES:
            properties[key] = {
                "type": "array",
                "items": table_schema(path),
                "description": description,
            }
        else:
            properties[key] = {**kind, "description": description}
    out: dict[str, Any] = {
        "type": "object",
        "properties": properties,
        "additionalProperties": False,
    }
    required = [key for key, spec in TYPES.get(table, {}).items() if REQUIRED in spec[2:]]
    if required:
        out["required"] = required
    return out


def scene_schema() -> dict[str, Any]:
    """The whole JSON Schema (draft 2020-12) of a scene file."""
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "ancf scene",
        "description": "A simulation of planar ANCF beams (docs/scene-format.md); units are SI.",
        **table_schema(""),
    }


def schema_text() -> str:
    """The schema as the JSON text of docs/scene.schema.json."""
    return json.dumps(scene_schema(), indent=2, ensure_ascii=False) + "\n"


if __name__ == "__main__":
    print(schema_text(), end="")
