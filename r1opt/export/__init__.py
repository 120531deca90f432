"""Other tools' formats (``python -m r1opt.export``): GMR's robot-motion pickle, BeyondMimic's CSV, mjlab's npz."""

from r1opt.export.beyondmimic import CSV_JOINTS, csv_rows, write_beyondmimic
from r1opt.export.formats import FORMATS, export_file
from r1opt.export.gmr import gmr_motion, write_gmr
from r1opt.export.mjlab import mjcf_orders, mjlab_arrays, write_mjlab
from r1opt.export.source import ExportMotion, load_export_input

__all__ = [
    "FORMATS", "export_file", "CSV_JOINTS", "csv_rows", "write_beyondmimic", "gmr_motion", "write_gmr",
    "mjcf_orders", "mjlab_arrays", "write_mjlab", "ExportMotion", "load_export_input",
]
