"""Restricted unpickling: only plain containers, numbers, strings and numpy arrays are rebuilt.

``pickle.load`` on an untrusted file can run arbitrary code; :func:`safe_loads` refuses every global
outside a short allow-list (the ones numpy needs to rebuild arrays, dtypes and scalars). With
``sparse=True`` (official SMPL-X / SMPL-H body-model ``.pkl`` files) it also admits scipy's CSC / CSR / COO
sparse matrices under their old and new module paths, and ``copy_reg._reconstructor`` + ``object``, which
Python 2 pickles (protocols 0/1) use to rebuild them. Chumpy objects (old SMPL / MANO ``.pkl``) are refused
with their own message: chumpy is not imported.
"""

from __future__ import annotations

import copyreg
import functools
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


@functools.cache
def _sparse_globals() -> dict[tuple[str, str], object]:
    """Sparse matrix classes by every module path a body-model pickle names them with (SciPy's sparse package is
    imported here, on the first body-model file: every reader of this module would pay ~0.1 s for it)."""
    from scipy import sparse

    classes = {(f"scipy.sparse.{prefix}{kind}", f"{kind}_matrix"): getattr(sparse, f"{kind}_matrix")
               for kind in ("csc", "csr", "coo") for prefix in ("", "_")}
    return classes | {("copy_reg", "_reconstructor"): copyreg._reconstructor,
                      ("copyreg", "_reconstructor"): copyreg._reconstructor,
                      ("__builtin__", "object"): object, ("builtins", "object"): object}


class UnsafePickleError(R1optError, pickle.UnpicklingError):
    """The pickle asks for a global outside the allow-list."""


class _RestrictedUnpickler(pickle.Unpickler):
    def __init__(self, data: bytes, sparse: bool, encoding: str):
        super().__init__(io.BytesIO(data), encoding=encoding)
        self.sparse = sparse

    def find_class(self, module: str, name: str):
        if (module, name) in _ALLOWED_GLOBALS or (module.startswith("numpy") and name.endswith("DType")):
            return super().find_class(module, name)
        if self.sparse and (module, name) in _sparse_globals():
            return _sparse_globals()[module, name]
        if module.split(".")[0] == "chumpy":
            raise UnsafePickleError(f"refusing to load chumpy object {module}.{name}: chumpy is not unpickled; "
                                    f"convert the file to plain arrays (e.g. smplx's tools/clean_ch.py) or use "
                                    f"the model's .npz release")
        raise UnsafePickleError(f"refusing to load global {module}.{name}")


def safe_loads(data: bytes, *, sparse: bool = False, encoding: str = "ASCII"):
    """Unpickle ``data`` allowing only plain data and numpy arrays (and scipy sparse matrices with ``sparse``).

    ``encoding="latin1"`` reads Python 2 pickles, whose numpy arrays hold their bytes as ``str``.
    """
    return _RestrictedUnpickler(data, sparse, encoding).load()
