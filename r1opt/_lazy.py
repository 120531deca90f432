"""Lazy package exports (PEP 562): ``from r1opt.qp import IKSolver`` imports ``r1opt.qp.solve`` on first use.

A package's ``__init__`` then costs nothing, so importing one light module of it (its ``config``, a joint
table) or answering ``--help`` does not load Pinocchio, numba, SciPy or MuJoCo.
"""

from __future__ import annotations

import importlib
import sys
from typing import Any, Callable


def lazy_exports(package: str, modules: dict[str, list[str]]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package`` exporting ``modules[m]`` from its submodule ``m``."""
    owner = {name: module for module, names in modules.items() for name in names}

    def __getattr__(name: str) -> Any:
        module = owner.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(owner))

    return __getattr__, __dir__
