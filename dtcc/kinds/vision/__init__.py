"""Vision pipelines on Atari (thesis chapter 5): CMA-ES kernels feeding a GP decision tree.

``stage`` is the feature stage (crop, resize, integer kernel correlation, argmax; defined
and registered in ``dtcc.tasks``, so ``dtcc.emit.render`` compiles a pipeline like any
policy), ``gp`` the typed tree GP over the IR, ``cmaes`` the kernel search, ``behaviour``
the DBSCAN evaluation skipping, ``run`` the run kind.
Modules are imported on demand (they need the ``atari`` extra: ale-py, cma, scikit-learn).
"""

__all__: list[str] = []
