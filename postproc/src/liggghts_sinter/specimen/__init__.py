"""DEM specimen of NiAl - 20 vol% Al2O3 powder (Nosewicz et al., Materials 2019, Section 3.1).

The paper builds its specimen in two stages: loose particles, randomly distributed in space
with the real powder's size distributions (Table 1), are compacted dynamically by a prescribed
contraction of the boundaries. Here, by concern:

* :mod:`.sizes`: Table 1 size statistics, truncated-lognormal fitting and sampling;
* :mod:`.packing`: the loose random packing, contacts, fabric and uniformity measures;
* :mod:`.data_file`: writing the LAMMPS data file;
* :mod:`.dilution`: a loose specimen that holds together, as a diluted jammed one (A69);
* :mod:`.force_biased`: the jammed specimen by the force-biased algorithm (the kernel library's C++);
* :mod:`.generator`: the whole procedure with the LIGGGHTS compaction run.

All functions take lengths in metres unless the name says ``_um``.
"""
from . import box_safety
from .data_file import write_data, write_dump
from .dilution import DILUTE_BELOW_PHI, dilute_specimen
from .force_biased import force_biased_packing, write_packed_specimen
from .generator import (DAMPING_STEPS, DENSE_PHI_MAX, DENSE_PHI_START, DILUTE_TOLERANCE, GENERATE_SCRIPT, JAM_DPHI, JAM_PRESSURE, PACKERS, VTOL, generate, liggghts_binary, make_loose,
                        rayleigh_time, run_generate, time_step)
from .packing import (BAND_SIGMAS, CONTACT_GAP, DISPERSION_MAX, FABRIC_MIN, analyse_specimen,
                      ceramic_uniformity, contact_pairs, fabric_anisotropy, loose_packing,
                      random_mixture_spread)
from .sizes import (MATERIAL_CONSTANTS, STATS_TOL, TABLE1_MIXTURE, TABLE1_PHASES, TABLE1_SIZES, VOLUME_TOL,
                    fit_truncated_lognormal, format_statistics, generate_sizes, sample_sizes, scaled_count,
                    select_phases, size_statistics, table1_phases, with_material_constants)

__all__ = [
    "TABLE1_SIZES", "TABLE1_PHASES", "TABLE1_MIXTURE", "MATERIAL_CONSTANTS", "table1_phases",
    "with_material_constants", "STATS_TOL", "VOLUME_TOL", "fit_truncated_lognormal", "sample_sizes",
    "scaled_count", "generate_sizes", "size_statistics", "format_statistics", "select_phases",
    "CONTACT_GAP", "FABRIC_MIN", "DISPERSION_MAX", "BAND_SIGMAS", "loose_packing", "contact_pairs",
    "fabric_anisotropy", "ceramic_uniformity", "random_mixture_spread", "analyse_specimen",
    "write_data", "write_dump", "DENSE_PHI_MAX", "DENSE_PHI_START", "JAM_DPHI", "JAM_PRESSURE",
    "GENERATE_SCRIPT", "DAMPING_STEPS", "VTOL", "rayleigh_time", "time_step", "make_loose", "liggghts_binary",
    "run_generate", "generate", "DILUTE_BELOW_PHI", "DILUTE_TOLERANCE", "dilute_specimen", "box_safety",
    "PACKERS", "force_biased_packing", "write_packed_specimen",
]
