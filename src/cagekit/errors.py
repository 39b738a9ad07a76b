"""Exceptions.  ``UserError`` is what the CLI turns into a one-line message and exit code 2."""

from __future__ import annotations


class CagekitError(Exception):
    """Base class of all cagekit errors."""


class CagekitWarning(UserWarning):
    """Input that is allowed but probably not what was meant (e.g. two fingers on one base).

    Issued with :func:`warnings.warn`; the command line prints it as one ``cagekit: warning: ...`` line
    on stderr.
    """


class UserError(CagekitError, ValueError):
    """Bad input from a user: a file, a field or a value that is not allowed.

    Parameters
    ----------
    message : str
        What is wrong and what is allowed.
    source : str, optional
        The file or command-line option the value came from.
    field : str, optional
        The dotted path of the offending field, e.g. ``fingers[0].joints[1].range``.
    """

    def __init__(self, message: str, source: str | None = None, field: str | None = None):
        self.source = source
        self.field = field
        self.detail = message
        prefix = ""
        if source:
            prefix += f"{source}: "
        if field:
            prefix += f"{field}: "
        super().__init__(prefix + message)
