"""The closed loop with measured data (forward models, candidate effects, calibration).

Forward models (this package's ``schedule``, ``reduced``, ``dem``): a process
:class:`~liggghts_sinter.loop.schedule.Schedule`; the reduced representative-contact model on the
plugin's own kernel (:func:`~liggghts_sinter.loop.reduced.simulate_reduced`, milliseconds per
curve); the DEM model on a reduced specimen (:func:`~liggghts_sinter.loop.dem.simulate_dem`).
Candidate effects: ``data/effects.toml`` (:mod:`liggghts_sinter.loop.effects`).
"""
