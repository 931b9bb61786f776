"""The bounds of the C++ headers, for the Python schemas (:mod:`liggghts_sinter.schema`).

The installed package has no ``src_plugin``; these are the numbers of
``src_plugin/input_bounds.h`` and of the ``CONSTANTS`` table of
``src_plugin/sinter_pair_constants.h``, and tests/test_schema.py checks that they are.
"""
from __future__ import annotations

__all__ = ["MAX_TEMPERATURE_K", "MAX_PRESSURE_PA", "MAX_SKIN_DIAMETERS", "PAIR_CONSTANTS", "ZERO_C_K",
           "MAX_TEMPERATURE_C", "MAX_PRESSURE_MPA"]

MAX_TEMPERATURE_K = 5000.0
MAX_PRESSURE_PA = 1e10
MAX_SKIN_DIAMETERS = 5.0

ZERO_C_K = 273.15
MAX_TEMPERATURE_C = MAX_TEMPERATURE_K - ZERO_C_K
MAX_PRESSURE_MPA = MAX_PRESSURE_PA / 1e6

#: LIGGGHTS property -> (lo, hi, lo_open, is_switch), the CONSTANTS table in its order
PAIR_CONSTANTS = {
    "sinterAtomicVolume": (0.0, 1e-27, True, False),
    "sinterDiffusionPrefactor": (0.0, 1e12, True, False),
    "sinterActivationEnthalpy": (0.0, 2e6, False, False),
    "sinterBoundaryWidth": (0.0, 1e-8, True, False),
    "sinterSurfaceEnergy": (0.0, 10.0, False, False),
    "sinterDihedralAngle": (0.0, 180.0, True, False),
    "sinterActivationTemperature": (0.0, MAX_TEMPERATURE_K, True, False),
    "sinterDrivingForce": (0.0, 1.0, False, True),
    "sinterNeckFloor": (0.0, 1.0, True, False),
}
