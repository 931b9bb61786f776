"""Readers of LIGGGHTS/LAMMPS text output and of the project's own files, one module per format.

* :mod:`.log`: thermo blocks of a log file (``read_log``, ``read_thermo``)
* :mod:`.dump`: ``dump custom`` / ``dump local`` frames and the frame index (seek to one frame)
* :mod:`.data_file`: LAMMPS data file header (``read_data_box``)
* :mod:`.sizes`: measured diameters and ``sizes.csv``
* :mod:`.measured`: measured relative density CSV (``read_measured_curve``: the loop's strict reader)
* :mod:`.dilatometer`: a raw push-rod dilatometer record as a densification curve (``read_dilatometer``)
* :mod:`.common`: ``ReadError`` (file and line), ``TruncatedWarning``, ``require_columns``, ``UNITS``
"""
from .common import UNITS, ReadError, TruncatedWarning, require_columns, steps_text
from .data_file import read_data_box
from .dump import (FrameIndex, frame_index, read_dump, read_dump_frame, read_dump_frames, read_dump_last,
                   read_dump_local, read_dump_local_frame, read_dump_local_frames, read_dump_local_last,
                   read_dump_local_step, read_dump_step)
from .log import read_log, read_thermo
from .dilatometer import read_dilatometer
from .measured import read_measured, read_measured_curve
from .sizes import read_diameters, read_sizes_csv

__all__ = [
    "UNITS", "ReadError", "TruncatedWarning", "require_columns", "steps_text",
    "read_log", "read_thermo",
    "FrameIndex", "frame_index", "read_dump", "read_dump_frames", "read_dump_frame", "read_dump_step",
    "read_dump_last", "read_dump_local", "read_dump_local_frames", "read_dump_local_frame",
    "read_dump_local_step", "read_dump_local_last",
    "read_data_box", "read_diameters", "read_sizes_csv", "read_measured",
    "read_measured_curve", "read_dilatometer",
]
