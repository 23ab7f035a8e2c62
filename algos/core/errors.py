"""The errors a run or a report names its bad input with; the command line prints them in one line."""


class ConfigError(ValueError):
    """A preset or override that does not fit the schema or the task registry."""


class DatasetError(ValueError):
    """A dataset file that is missing, corrupt, or not what was asked for."""


class TrainingDiverged(RuntimeError):
    """A NaN or inf in a loss, an action or an evaluation; the last good checkpoint is kept."""
