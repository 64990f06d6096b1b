"""How a report model's field is declared and read: its description (its own words, ``doc``, or
the glossary's, ``gloss``), whether its key may be absent (``optional``: then its value is
``ABSENT``, which is not null), the JSON Schema keywords that narrow it, and the fields every
report shares (``schema_version``, ``non_finite``)."""

from __future__ import annotations

from dataclasses import field
from typing import Any

from ..constants import SCHEMA_VERSION


class _Absent:
    """The value of an optional field whose key is absent from the data (not the same as null):
    false, and empty where a list is read."""

    def __repr__(self) -> str:
        return "ABSENT"

    def __reduce__(self) -> str:
        return "ABSENT"  # pickled by name: a record sent to a worker and back keeps the one ABSENT

    def __bool__(self) -> bool:
        return False

    def __iter__(self):
        return iter(())

    def __len__(self) -> int:
        return 0


#: An optional field's value when its key is absent.
ABSENT: Any = _Absent()


def given(value) -> bool:
    """Whether a field holds a value: its key present and not null."""
    return value is not None and value is not ABSENT


def doc(text: str = "", *, optional: bool = False, **schema: Any) -> Any:
    """A field described in its own words; ``optional``: its key may be absent; ``schema``:
    JSON Schema keywords that narrow its type (``minimum=0``, ``const=1``)."""
    meta = {"description": text, "optional": optional, "schema": schema}
    return field(default=ABSENT, metadata=meta) if optional else field(metadata=meta)


def gloss(key: str, *, optional: bool = False, prefix: str = "", **schema: Any) -> Any:
    """A field described by the glossary's entry ``key`` (model.glossary.DEFINITIONS), after
    ``prefix``; ``optional`` and ``schema`` as for ``doc``."""
    meta = {"glossary": key, "prefix": prefix, "optional": optional, "schema": schema}
    return field(default=ABSENT, metadata=meta) if optional else field(metadata=meta)


def schema_version_field() -> Any:
    """The ``schema_version`` field every report opens with: the schema's version, a constant."""
    return doc("the schema version: keys are only added within one", const=SCHEMA_VERSION)


def non_finite_field() -> Any:
    """The optional ``non_finite`` field: where a number that was not finite was written null."""
    return doc(
        "JSON pointer -> reason ('NaN', 'Infinity') for each number that was not finite and is null here.",
        optional=True,
    )


__all__ = ["ABSENT", "doc", "given", "gloss", "non_finite_field", "schema_version_field"]
