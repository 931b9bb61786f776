"""Post-processing of liggghts-sinter (LIGGGHTS 3.8.0) output: readers returning pandas DataFrames."""

from .readers import (
    UNITS,
    ReadError,
    TruncatedWarning,
    read_dump,
    read_dump_frames,
    read_dump_last,
    read_dump_local,
    read_dump_local_frames,
    read_dump_local_last,
    read_log,
    read_thermo,
    require_columns,
)

__all__ = [
    "UNITS",
    "ReadError",
    "TruncatedWarning",
    "read_dump",
    "read_dump_frames",
    "read_dump_last",
    "read_dump_local",
    "read_dump_local_frames",
    "read_dump_local_last",
    "read_log",
    "read_thermo",
    "require_columns",
]
__version__ = "0.1.0"
