"""Between a report model (``model.report``: dataclasses) and its JSON: ``decode`` (plain data to
the typed model, strictly: a key the model lacks is an error), ``encode`` (back, absent keys
left out) and ``json_schema`` (the JSON Schema, generated from the model's types and
descriptions; the descriptions of glossary fields are the glossary's).
"""

from __future__ import annotations

import dataclasses
import functools
import types
import typing
from typing import Any, Literal, TypeVar, Union, get_args, get_origin

from ..jsondata import plain
from .fields import ABSENT
from .report import Report

T = TypeVar("T")

_SCALARS = {bool: "boolean", int: "integer", float: "number", str: "string"}


class ModelError(ValueError):
    """Data that does not follow its model: a bug in what wrote it, named by its JSON pointer."""


@functools.cache
def _hints(cls) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _fields(cls):
    hints = _hints(cls)
    return [(f, hints[f.name]) for f in dataclasses.fields(cls)]


def _members(tp) -> tuple[Any, ...]:
    """The members of a union (X | None), or the type alone."""
    return get_args(tp) if get_origin(tp) in (Union, types.UnionType) else (tp,)


def decode(tp, value, where: str = ""):
    """``value`` (plain JSON data) as the type ``tp`` of a model: dataclasses built field by
    field, lists item by item; any other value is kept as it is (the JSON Schema checks it)."""
    if value is None:
        return None
    classes = [m for m in _members(tp) if dataclasses.is_dataclass(m)]
    if classes and isinstance(value, dict):
        return _decode_record(classes[0], value, where)
    lists = [m for m in _members(tp) if get_origin(m) is list]
    if lists and isinstance(value, list):
        (item,) = get_args(lists[0]) or (Any,)
        if not _holds_record(item):  # a grid or a list of numbers is kept as it is
            return value
        return [decode(item, v, f"{where}/{i}") for i, v in enumerate(value)]
    return value


@functools.cache
def _holds_record(tp) -> bool:
    """Whether a type holds a model record (a dataclass) anywhere inside it."""
    return dataclasses.is_dataclass(tp) or any(_holds_record(a) for a in get_args(tp))


def as_model(cls: type[T], data: T | dict) -> T:
    """``data`` as the model ``cls``: plain data decoded, a model kept as it is."""
    return data if isinstance(data, cls) else decode(cls, data)


def as_record(cls, data):
    """A computing layer's plain result (a dict that may hold numpy values) as the model ``cls``:
    numpy values as Python ones, non-finite numbers as null (``jsondata.plain``), then decoded
    strictly (a key the model lacks is an error). The stages call it once, where a layer below
    hands them a dict; the writers never decode."""
    return decode(cls, plain(data))


def plain_record(obj):
    """A typed record with every value JSON-ready, in place: numpy values as Python ones and each
    non-finite number as null (as ``jsondata.plain`` does for plain data). Returns ``obj``."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if value is ABSENT:
            continue
        setattr(obj, f.name, _plain_value(value))
    return obj


def _plain_value(value):
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return plain_record(value)
    if isinstance(value, list) and any(dataclasses.is_dataclass(v) for v in value):
        return [_plain_value(v) for v in value]
    return plain(value)


def typed(data) -> Report:
    """The typed report (``model.report.Report``): an evaluate result's own (its ``report``, never
    decoded again), a Report as it is, or report.json's plain data decoded (a file read back)."""
    own = getattr(data, "report", None)
    return own if isinstance(own, Report) else as_model(Report, data)


def _decode_record(cls, data: dict, where: str):
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = [k for k in data if k not in known]
    if unknown:
        raise ModelError(f"{where or '/'}: {', '.join(map(repr, unknown))} not in the model's {cls.__name__}")
    values = {}
    for f, tp in _fields(cls):
        if f.name in data:
            values[f.name] = decode(tp, data[f.name], f"{where}/{f.name}")
        elif not f.metadata.get("optional"):
            raise ModelError(f"{where or '/'}: {f.name!r} missing ({cls.__name__} requires it)")
    return cls(**values)


def encode(obj):
    """A model's plain JSON data: fields in their declared order, absent optional keys left out."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {
            f.name: encode(getattr(obj, f.name))
            for f in dataclasses.fields(obj)
            if getattr(obj, f.name) is not ABSENT
        }
    if isinstance(obj, list):
        return [encode(v) for v in obj]
    return obj


def _description(f) -> str | None:
    if "glossary" in f.metadata:
        from .glossary import DEFINITIONS

        return f.metadata["prefix"] + DEFINITIONS[f.metadata["glossary"]]
    return f.metadata.get("description") or None


def json_schema(model, *, title: str, schema_id: str) -> dict:
    """The JSON Schema (draft 2020-12) of a model class, or of a union of them (one of them):
    one definition per dataclass, every object closed (no key outside the model), required keys
    those not marked optional."""
    defs: dict[str, dict] = {}
    members = _members(model)
    for m in members:
        _schema_of(m, defs)
    root = (
        defs.pop(members[0].__name__)
        if len(members) == 1
        else {"oneOf": [_schema_of(m, defs) for m in members]}
    )
    docs = [" ".join((m.__doc__ or m.__name__).split()) for m in members]
    text = docs[0] if len(docs) == 1 else "one of: " + "; ".join(docs)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": schema_id,
        "title": title,
        **root,
        "description": text,
        "$defs": dict(sorted(defs.items())),
    }


def _schema_of(tp, defs: dict) -> dict:
    members = _members(tp)
    if len(members) > 1:
        nullable = type(None) in members
        rest = [m for m in members if m is not type(None)]
        if all(m in _SCALARS for m in rest):
            names = [_SCALARS[m] for m in rest] + (["null"] if nullable else [])
            return {"type": names[0] if len(names) == 1 else names}
        parts = [_schema_of(m, defs) for m in rest] + ([{"type": "null"}] if nullable else [])
        return parts[0] if len(parts) == 1 else {"anyOf": parts}
    if tp is Any:
        return {}
    if tp in _SCALARS:
        return {"type": _SCALARS[tp]}
    origin = get_origin(tp)
    if origin is Literal:
        return {"enum": list(get_args(tp))}
    if origin is list or tp is list:
        args = get_args(tp)
        return {"type": "array", **({"items": _schema_of(args[0], defs)} if args else {})}
    if origin is dict or tp is dict:
        args = get_args(tp)
        return {"type": "object", **({"additionalProperties": _schema_of(args[1], defs)} if args else {})}
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        name = tp.__name__
        if name not in defs:
            defs[name] = {}  # placeholder: a model may hold itself (PulseLikeness.pair)
            props, required = {}, []
            for f, ftp in _fields(tp):
                prop = {**_schema_of(ftp, defs), **f.metadata.get("schema", {})}
                desc = _description(f)
                props[f.name] = {**prop, "description": desc} if desc else prop
                if not f.metadata.get("optional"):
                    required.append(f.name)
            defs[name] = {
                "type": "object",
                "description": " ".join((tp.__doc__ or "").split()) or name,
                "properties": props,
                "required": required,
                "additionalProperties": False,
            }
        return {"$ref": f"#/$defs/{name}"}
    raise TypeError(f"no JSON Schema for {tp!r}")


__all__ = ["ModelError", "as_model", "decode", "encode", "json_schema", "as_record", "plain_record", "typed"]
