"""Former home of the heyoka batch crossing driver, now :mod:`bifurc.backends.heyoka_batch`."""
from ..backends.heyoka_batch import BatchCrossings, batch_available, batch_crossings, parallel_batch_crossings

__all__ = ["BatchCrossings", "batch_available", "batch_crossings", "parallel_batch_crossings"]
