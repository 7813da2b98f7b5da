"""Typed, frozen configuration sections built from plain mappings (TOML, JSON, overrides).

One loader for every section: unknown keys and wrong types are errors that name the key;
every number must be finite and at most :data:`MAX_MAGNITUDE` in size; each dataclass's
``__post_init__`` checks its own, tighter ranges.
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Collection, Mapping
from typing import Any, TypeVar

from swarmtai.errors import SwarmtaiError

T = TypeVar("T")

MAX_MAGNITUDE = 1e9
"""No configuration number is larger than this (nor infinite, nor NaN)."""


def section_from_dict(
    cls: type[T],
    values: Mapping[str, Any],
    section: str,
    *,
    also_known: Collection[str] = (),
    hidden: Collection[str] = (),
) -> T:
    """Build the frozen dataclass ``cls`` from ``values``, checking keys and types.
    ``hidden``: fields of ``cls`` that are not keys; ``also_known``: keys of the section read
    elsewhere (offered, like the fields, when an unknown key looks like one)."""
    if not isinstance(values, Mapping):
        raise SwarmtaiError(f"[{section}] must be a table of keys")
    defaults = cls()
    known = {f.name for f in dataclasses.fields(cls)} - set(hidden)  # type: ignore[arg-type]
    converted: dict[str, Any] = {}
    for key, value in values.items():
        if key not in known:
            every = sorted(known | set(also_known))
            close = difflib.get_close_matches(str(key), every, n=3)
            if close:
                hint = f"did you mean {' or '.join(f'{section}.{c}' for c in close)}?"
            else:
                hint = f"the keys of [{section}]: {', '.join(every) or 'none'}"
            raise SwarmtaiError(f"unknown key {section}.{key} ({hint})")
        default = getattr(defaults, key)
        expected = type(default)
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        # checked before any int -> float conversion, which overflows for huge integers
        if number and not (abs(value) <= MAX_MAGNITUDE):  # also false for NaN
            shown = value if abs(value) < 10**30 or isinstance(value, float) else "a huge integer"
            raise SwarmtaiError(
                f"{section}.{key} must be a finite number of size at most "
                f"{MAX_MAGNITUDE:g}, got {shown}"
            )
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if expected is tuple and isinstance(value, list):  # a TOML array of numbers
            value = _number_tuple(value, f"{section}.{key}")
        if isinstance(value, bool) != (expected is bool) or not isinstance(value, expected):
            raise SwarmtaiError(
                f"{section}.{key} must be {expected.__name__}, got {type(value).__name__} {value!r}"
            )
        converted[key] = value
    try:
        return dataclasses.replace(defaults, **converted)  # type: ignore[type-var]
    except SwarmtaiError as exc:
        message = str(exc)
        raise SwarmtaiError(message if section in message else f"{section}: {message}") from None


def _number_tuple(values: list[Any], key: str) -> tuple[float, ...]:
    """A list of finite numbers of size at most MAX_MAGNITUDE, as a tuple of floats."""
    out = []
    for value in values:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SwarmtaiError(f"{key} must be a list of numbers, got {type(value).__name__}")
        if not abs(value) <= MAX_MAGNITUDE:
            raise SwarmtaiError(f"{key} must hold finite numbers of size at most {MAX_MAGNITUDE:g}")
        out.append(float(value))
    return tuple(out)


def section_to_dict(obj: Any) -> dict[str, Any]:
    """The plain mapping of a section (for config.toml and checkpoints; tuples as lists)."""
    return {
        f.name: list(v) if isinstance(v := getattr(obj, f.name), tuple) else v
        for f in dataclasses.fields(obj)
    }
