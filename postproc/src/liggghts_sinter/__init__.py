"""liggghts_sinter: post-processing and specimen generation for the liggghts-sinter LIGGGHTS plugin.

Subpackages by concern: :mod:`.readers` (one reader per file format), :mod:`.compute`
(micromechanics and statistics, no plotting), :mod:`.plotting` (figures: table + plot),
:mod:`.specimen` (Table 1 sizes, packing, data file, the LIGGGHTS generator run);
modules :mod:`.cycle` (a cycle run folder), :mod:`.report`, :mod:`.vtk_export`,
:mod:`.pair_history`, :mod:`.watch` (live progress of a running cycle); CLI in ``__main__``.
The readers' public names are re-exported here.
"""

__all__ = [
    "UNITS",
    "FrameIndex",
    "ReadError",
    "TruncatedWarning",
    "frame_index",
    "read_dump",
    "read_dump_frame",
    "read_dump_frames",
    "read_dump_last",
    "read_dump_local",
    "read_dump_local_frame",
    "read_dump_local_frames",
    "read_dump_local_last",
    "read_dump_local_step",
    "read_dump_step",
    "read_log",
    "read_thermo",
    "require_columns",
]
__version__ = "0.1.0"


def __getattr__(name: str):
    # the re-exports are imported on first use (PEP 562): the command line and the light modules
    # need not wait for pandas
    if name in __all__:
        from . import readers
        return getattr(readers, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
