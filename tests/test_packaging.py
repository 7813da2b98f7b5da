"""What a wheel holds: every package below swarmtai/ and every data file the code reads
(pyproject.toml's package discovery and package data; `.ci/run` builds and installs the wheel)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from setuptools import find_packages

from swarmtai.fileio import tomllib

ROOT = Path(__file__).resolve().parents[1]


def test_every_package_is_found() -> None:
    on_disk = {
        ".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "swarmtai").rglob("__init__.py")
    }
    with open(ROOT / "pyproject.toml", "rb") as fh:
        find = tomllib.load(fh)["tool"]["setuptools"]["packages"]["find"]
    assert set(find_packages(str(ROOT), include=find["include"])) == on_disk
    assert "swarmtai.behaviours" in on_disk


def test_every_data_file_is_declared() -> None:
    """The package's files that are not Python (presets, the claims files, py.typed) are its
    package data, and nothing declared is missing."""
    with open(ROOT / "pyproject.toml", "rb") as fh:
        declared = tomllib.load(fh)["tool"]["setuptools"]["package-data"]
    listed = {
        (ROOT / package.replace(".", "/") / name).resolve()
        for package, names in declared.items()
        for name in names
    }
    present = {
        p.resolve()
        for p in (ROOT / "swarmtai").rglob("*")
        if p.is_file() and p.suffix not in (".py", ".pyc") and "__pycache__" not in p.parts
    }
    assert present == listed
    assert all(p.is_file() for p in listed)


def test_python_dash_m_swarmtai_is_the_command_line() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "swarmtai", "--version"], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("swarmtai, version ")
