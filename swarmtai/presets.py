"""The presets of ``experiments.toml``: where the file is, its tables read and checked, and a
preset's ``inherit`` chain resolved (a preset is a table with an optional ``inherit``,
``description``, ``abstract`` -- a base that is not listed -- and the configuration's sections;
:mod:`swarmtai.config` checks the sections).
"""

from __future__ import annotations

import copy
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import tomllib


def experiments_path() -> Path:
    """experiments.toml: ``$SWARMTAI_EXPERIMENTS``, else one in the working directory, else the
    package's own (``swarmtai/experiments.toml``, installed with it)."""
    env = os.environ.get("SWARMTAI_EXPERIMENTS")
    if env:
        return Path(env)
    local = Path.cwd() / "experiments.toml"
    if local.is_file():
        return local
    return Path(__file__).resolve().parent / "experiments.toml"


PRESET_NAME = re.compile(r"[a-z0-9][a-z0-9-]{0,99}")
"""Preset names: lower-case letters, digits and dashes, so a default run directory
``runs/PRESET-sSEED`` always lies inside ``runs/``."""


def load_presets(path: Path | None = None) -> dict[str, dict[str, Any]]:
    """The raw preset tables of experiments.toml."""
    path = path or experiments_path()
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise SwarmtaiError(f"cannot read presets file {path}: {exc.strerror}") from exc
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, RecursionError) as exc:
        raise SwarmtaiError(f"{path}: not valid TOML ({exc})") from exc
    for name, table in data.items():
        if not PRESET_NAME.fullmatch(name):
            raise SwarmtaiError(
                f"{path}: preset name {name[:40]!r}{'...' if len(name) > 40 else ''} must be "
                "lower-case letters, digits and dashes, at most 100 of them"
            )
        if not isinstance(table, dict):
            raise SwarmtaiError(f"{path}: preset '{name}' must be a table")
    return data


def merge_tables(base: dict[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``top`` laid over it, table by table (a preset over the one it inherits)."""
    out = copy.deepcopy(base)
    for key, value in top.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), dict):
            out[key] = merge_tables(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def resolve_preset(name: str, presets: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """The preset's table with its ``inherit`` chain applied (base first)."""
    chain: list[str] = []
    current: str | None = name
    while current is not None:
        if current not in presets:
            known = ", ".join(sorted(p for p, t in presets.items() if not t.get("abstract")))
            if current == name:
                raise SwarmtaiError(f"unknown preset '{name}' (known: {known})")
            raise SwarmtaiError(f"preset '{chain[-1]}' inherits unknown preset '{current}'")
        if current in chain:
            raise SwarmtaiError(f"presets inherit in a cycle: {' -> '.join([*chain, current])}")
        chain.append(current)
        parent = presets[current].get("inherit")
        if parent is not None and not isinstance(parent, str):
            raise SwarmtaiError(f"preset '{current}': inherit must be a preset name")
        current = parent
    merged: dict[str, Any] = {}
    for link in reversed(chain):
        merged = merge_tables(merged, presets[link])
    merged.pop("inherit", None)
    merged.pop("abstract", None)
    merged["preset"] = name
    return merged


def preset_summaries(presets_file: Path | None = None) -> list[tuple[str, str]]:
    """(name, description) of every listed (non-abstract) preset, in file order."""
    presets = load_presets(presets_file)
    return [
        (name, str(resolve_preset(name, presets).get("description", "")))
        for name, table in presets.items()
        if not table.get("abstract")
    ]
