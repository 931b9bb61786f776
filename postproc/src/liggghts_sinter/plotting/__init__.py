"""Figures of the paper (Nosewicz, Rojek et al., Materials 2019). Every figure is a table
(``*_table`` / ``size_distribution``) and a plot drawn only from that table (``plot_*``);
:func:`.common.write_figure` writes both, so ``name.csv`` holds exactly the plotted numbers.

* :mod:`.size_figures`: Fig. 4 / 5 (particle sizes)
* :mod:`.cycle_figures`: Fig. 3, 8-15 and residual stresses of cycle runs
* :mod:`.pair_figure`: the history of a two-particle contact
* :mod:`.common`: :func:`~.common.pyplot` (the one place that sets the Agg backend), saving
"""
