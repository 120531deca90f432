"""The committed model files are exactly what models/r1pro/author.py writes from its TOML tables."""

from __future__ import annotations

import importlib.util

import pytest
import tomllib

from r1opt.config import PROJECT_ROOT

MODEL_DIR = PROJECT_ROOT / "models" / "r1pro"


def _author():
    spec = importlib.util.spec_from_file_location("author", MODEL_DIR / "author.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_urdf_and_mjcf_are_current():
    author = _author()
    facts = tomllib.loads((MODEL_DIR / "facts.toml").read_text())
    sim = tomllib.loads((MODEL_DIR / "sim.toml").read_text())
    assert (MODEL_DIR / "r1pro.urdf").read_text() == author.write_urdf(facts, sim), "run python models/r1pro/author.py"
    assert (MODEL_DIR / "r1pro.xml").read_text() == author.write_mjcf(facts, sim), "run python models/r1pro/author.py"


def test_committed_meshes_are_current_and_small():
    """The decimated render meshes (and their NOTICE) are what author.py makes from Galaxea's meshes."""
    author = _author()
    if not author.MESH_SOURCE.is_dir():
        pytest.skip(f"Galaxea's meshes not found at {author.MESH_SOURCE} (../shared is absent)")
    pytest.importorskip("trimesh", reason="the author extra (trimesh, fast-simplification) is not installed")
    facts = tomllib.loads((MODEL_DIR / "facts.toml").read_text())
    expected = author.decimated_meshes(facts, author.MESH_SOURCE)
    committed = {p.name: p.read_bytes() for p in (MODEL_DIR / "meshes").iterdir() if p.name != "LICENSE"}
    assert committed.keys() == expected.keys(), "run python models/r1pro/author.py"
    stale = [name for name, data in expected.items() if committed[name] != data]
    assert not stale, f"stale {stale}: run python models/r1pro/author.py"
    assert sum(len(d) for d in committed.values()) < 10e6
    assert "Apache License" in (MODEL_DIR / "meshes" / "LICENSE").read_text()
