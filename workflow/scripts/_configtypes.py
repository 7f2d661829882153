"""Config values typed as the config schema declares, before the schema judges them.

Snakemake reads a nested ``--config`` override (``fluid={"offset": 3.0}``) with YAML's base
loader, which gives every value inside as text (``"3.0"``, ``"false"``); YAML 1.1, which reads
``config.yaml``, takes ``2e-5`` (no dot) for text too. :func:`coerce` turns such text into the
number, integer or boolean the schema asks for at that place, and leaves anything else as it is,
so that the schema's verdict on a value that really is wrong still names it.

Imported by ``workflow/rules/common.smk`` and by the tests; it needs only the standard library.
"""

from __future__ import annotations

import math

_TRUE, _FALSE = {"true", "yes", "on"}, {"false", "no", "off"}


def _types(schema: dict) -> set:
    t = schema.get("type")
    out = {t} if isinstance(t, str) else set(t or ())
    for alt in schema.get("oneOf", []) + schema.get("anyOf", []):
        out |= _types(alt)
    return out


def _scalar(text: str, types: set):
    low = text.strip().lower()
    if "boolean" in types and (low in _TRUE or low in _FALSE):
        return low in _TRUE
    if types & {"integer", "number"}:
        try:
            value = float(low)
        except ValueError:
            return text
        if not math.isfinite(value):
            return text
        if "integer" in types and value.is_integer():
            return int(value)
        return value if "number" in types else text
    return text


def coerce(value, schema: dict):
    """``value`` with every text that the schema types as a number, integer or boolean converted
    (recursively through objects and arrays); other values unchanged."""
    if isinstance(value, dict):
        props = schema.get("properties", {})
        extra = schema.get("additionalProperties")
        out = {}
        for k, v in value.items():
            sub = props.get(k, extra if isinstance(extra, dict) else {})
            out[k] = coerce(v, sub)
        return out
    if isinstance(value, list):
        items = schema.get("items", {})
        return [coerce(v, items if isinstance(items, dict) else {}) for v in value]
    if isinstance(value, str):
        types = _types(schema)
        if types & {"number", "integer", "boolean"}:
            return _scalar(value, types)
    return value
