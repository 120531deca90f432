"""The committed model files are exactly what models/r1pro/author.py writes from its TOML tables."""

from __future__ import annotations

import importlib.util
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
