"""What every method shares: the run context (resume, evaluation schedule, clock, log, checkpoints),
networks, the replay buffer, ``common.precision``, and the run entry point (``run.py``)."""
