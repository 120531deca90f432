"""Versioned file contracts, restricted unpickling and atomic writes."""

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "atomic": ["atomic_write_bytes", "atomic_writer", "code_version"],
    "pickles": ["UnsafePickleError", "safe_loads"],
    "raw": ["RAW_VERSION", "ContractError", "RawMotion", "RawTargets", "load_raw", "save_raw", "validate_raw"],
    "report": ["REPORT_VERSION", "FeasibilityReport", "load_report", "save_report"],
    "reference": ["REFERENCE_VERSION", "Reference", "load_reference", "save_reference", "validate_reference"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
