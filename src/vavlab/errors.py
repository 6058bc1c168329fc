"""The root of vavlab's own exceptions.

Every error vavlab raises on purpose derives from :class:`VavlabError`; where callers
already rely on a builtin (``ValueError`` for bad input, ``FileNotFoundError`` for a missing
file, ``LookupError`` for an unknown name) the subclass keeps that builtin as a second base.
The command line catches :class:`VavlabError` and prints its message with exit code 2.
"""

from __future__ import annotations


class VavlabError(Exception):
    """Base class of every error vavlab raises on purpose; the message names the fix."""


class ConfigError(VavlabError, ValueError):
    """Bad settings or input values (a ``ValueError``)."""


class InputFileError(VavlabError, FileNotFoundError):
    """A required input file or folder does not exist (a ``FileNotFoundError``)."""
