"""Batch execution: one work unit per spec, serial or in a process pool."""
from graspcli.batch.runner import BatchResult, RunOptions, SpecOutcome, process_spec, run_batch

__all__ = ["BatchResult", "RunOptions", "SpecOutcome", "process_spec", "run_batch"]
