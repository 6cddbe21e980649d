"""Error types. Every bad input raises :class:`InputError`, a ``ValueError`` whose message names the
offending input and the allowed values; the CLI prints that message on one line and exits with status 2."""


class InputError(ValueError):
    """An input (parameter, numerics option, range, file, CLI option) is not allowed."""
