"""The one error type for bad input: the CLI turns it into one line on stderr and exit code 2."""


class InputError(Exception):
    """Bad input. The message names the file, and where it helps the pattern or edge.

    >>> raise InputError("shirt.json: panel 'front', edge 3: endpoint 9 out of range (7 vertices)")
    """
