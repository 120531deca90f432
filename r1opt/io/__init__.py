"""Versioned file contracts, restricted unpickling and atomic writes."""

from r1opt.io.atomic import atomic_write_bytes, atomic_writer, code_version
from r1opt.io.pickles import UnsafePickleError, safe_loads
from r1opt.io.raw import RAW_VERSION, ContractError, RawMotion, RawTargets, load_raw, save_raw, validate_raw
from r1opt.io.report import REPORT_VERSION, FeasibilityReport, load_report, save_report
from r1opt.io.reference import REFERENCE_VERSION, Reference, load_reference, save_reference, validate_reference

__all__ = [
    "atomic_write_bytes", "atomic_writer", "code_version", "UnsafePickleError", "safe_loads",
    "RAW_VERSION", "ContractError", "RawMotion", "RawTargets", "load_raw", "save_raw", "validate_raw",
    "REPORT_VERSION", "FeasibilityReport", "load_report", "save_report",
    "REFERENCE_VERSION", "Reference", "load_reference", "save_reference", "validate_reference",
]
