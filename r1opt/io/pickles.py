"""Restricted unpickling: only plain containers, numbers, strings and numpy arrays are rebuilt.

``pickle.load`` on an untrusted file can run arbitrary code; :func:`safe_load` refuses every global
outside a short allow-list (the ones numpy needs to rebuild arrays, dtypes and scalars).
"""

from __future__ import annotations

import io
import pickle

from r1opt.errors import R1optError

_ALLOWED_GLOBALS = {
    ("numpy", "ndarray"), ("numpy", "dtype"),
    ("numpy.core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "_reconstruct"),
    ("numpy.core.multiarray", "scalar"), ("numpy._core.multiarray", "scalar"),
    ("numpy.core.numeric", "_frombuffer"), ("numpy._core.numeric", "_frombuffer"),
    ("builtins", "complex"), ("builtins", "set"), ("builtins", "frozenset"), ("builtins", "slice"),
    ("collections", "OrderedDict"), ("_codecs", "encode"),
}


class UnsafePickleError(R1optError, pickle.UnpicklingError):
    """The pickle asks for a global outside the allow-list."""


class _RestrictedUnpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str):
        if (module, name) in _ALLOWED_GLOBALS or (module.startswith("numpy") and name.endswith("DType")):
            return super().find_class(module, name)
        raise UnsafePickleError(f"refusing to load global {module}.{name}")


def safe_loads(data: bytes):
    """Unpickle ``data`` allowing only plain data and numpy arrays."""
    return _RestrictedUnpickler(io.BytesIO(data)).load()
