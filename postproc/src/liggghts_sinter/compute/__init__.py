"""Computing, no plotting: :mod:`.micromechanics` (one snapshot: contacts, coordination Eq. 17-18,
necks, equilibrium contacts, residual stresses), :mod:`.solid_fraction` (one snapshot: the volume
fraction of the union of the spheres) and :mod:`.statistics` (a run: the snapshot table, the
Fig. 14 moments, the densification rate)."""
