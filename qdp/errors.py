"""The one user-facing error type; every module that rejects input raises it (the CLI prints it as one line)."""


class ConfigError(ValueError):
    """A user-facing configuration problem: a bad config key or value, task, file or run folder."""
