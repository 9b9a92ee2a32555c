"""Export of the MPCs as standalone C for a flight computer (no Python or CasADi at run time)."""

from octospar.export.c_code import CONTROLLERS, ExportResult, attitude_plant, export_c

__all__ = ["CONTROLLERS", "ExportResult", "attitude_plant", "export_c"]
