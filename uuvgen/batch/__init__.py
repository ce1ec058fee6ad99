"""``uuvgen batch``: Monte Carlo studies, truths computed once, runs on Dask.

``study`` (the file), ``draws`` (distributions), ``planner`` (runs, seeds, shared truths),
``store`` (local or fsspec output), ``manifest``, ``runner`` (Dask), ``navigation`` (the
reference filter on every run), ``summary`` (with the ANEES/ANIS tests across runs).
"""
