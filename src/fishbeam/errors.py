"""The two errors fishbeam raises for its users: bad input and an output that cannot be written.

They sit below every other module (``units`` and ``io`` raise them), so that any layer can."""


class InputError(ValueError):
    """Bad user input: the message names the file, the variable and the problem."""


class OutputError(OSError):
    """An output that cannot be written: the message names the file and the cause (a folder
    that is not writable, a full disk, an output that would overwrite an input)."""
