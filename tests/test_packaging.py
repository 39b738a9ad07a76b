"""Packaging: one version, the licence, py.typed (the wheel itself is built and installed by `make wheel-check`)."""

from __future__ import annotations

import tomllib
from importlib import metadata, resources
from pathlib import Path

import cagekit
from cagekit.cli.main import build_parser

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_the_version_is_declared_once_and_read_from_the_metadata():
    version = PYPROJECT["project"]["version"]
    assert "version" not in PYPROJECT["project"].get("dynamic", [])
    assert cagekit.__version__ == metadata.version("cagekit") == version
    action = next(a for a in build_parser()._actions if "--version" in a.option_strings)
    assert action.version == f"cagekit {version}"
    grep = [p for p in (ROOT / "src").rglob("*.py") if f'"{version}"' in p.read_text()]
    assert not grep, f"the version is written out again in {grep}"


def test_licence_is_the_spdx_string_with_its_file():
    assert PYPROJECT["project"]["license"] == "BSD-3-Clause"
    assert PYPROJECT["project"]["license-files"] == ["LICENSE"]
    text = (ROOT / "LICENSE").read_text()
    assert "BSD 3-Clause License" in text and "cagekit contributors" in text
    assert any(r.startswith("setuptools>=77") for r in PYPROJECT["build-system"]["requires"])


def test_py_typed_ships_with_the_package():
    assert resources.files("cagekit").joinpath("py.typed").is_file()
    assert "py.typed" in PYPROJECT["tool"]["setuptools"]["package-data"]["cagekit"]


def test_changelog_names_the_version():
    assert f"[{PYPROJECT['project']['version']}]" in (ROOT / "CHANGELOG.md").read_text()
