"""The one exception type the CLI turns into a one-line message and exit code 2."""


class BipedError(Exception):
    """A user-facing problem with input data, a config or a file (exit code 2)."""
