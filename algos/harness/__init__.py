"""What every method shares: the run context (resume, evaluation schedule, clock, log, checkpoints),
networks, ``common.precision``, and a run directory's bookkeeping (``run.py``) around the method's code,
which the dispatcher (``algos.run``) calls."""
