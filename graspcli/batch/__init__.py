"""Batch execution: schedule units of work (specs, candidate chunks) serially, in a process pool or on Dask.

Each unit is a call of a :mod:`graspcli.pipeline` function; this package
never looks inside a spec.
"""
from graspcli.batch.runner import BatchResult, RunOptions, run_batch

__all__ = ["BatchResult", "RunOptions", "run_batch"]
