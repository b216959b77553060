"""Error types whose message is shown to the user as one line, without a traceback."""


class NnvsicError(Exception):
    """A user's mistake (bad config, bad argument, missing file): one clear line, exit non-zero."""


class ConfigError(NnvsicError):
    """A scene configuration that cannot be used; the message names the file and the field."""


class InfeasibleError(NnvsicError):
    """A valid scene that cannot be done (no rest posture, a path out of reach): exit 1."""

    exit_code = 1
