"""The root of vavlab's own exceptions.

Every error vavlab raises on purpose derives from :class:`VavlabError`, and its message names
the problem and the fix. The kinds:

- :class:`InputError`: a bad value handed to a vavlab function (an array of the wrong shape,
  a table without a needed column, a file whose content is not what it should be);
  :class:`InputFileError`: a required file or folder that does not exist.
- :class:`ConfigError`: bad settings: a component's parameters, a run's settings, a
  command-line option, a spec or preset.
- :class:`EnergyPlusError`: the EnergyPlus engine or its model failed, or EnergyPlus is not
  installed (:class:`EnergyPlusSetupError`); the subclasses are in :mod:`vavlab.energyplus.errors`.
- :class:`ModelCompatibilityError`: a trained model (``model.zip``), extracted rules
  (``rules.json``) or a plant design made for another building or observation vector.
- :class:`CallOrderError`: a method called out of order (``step()`` before ``reset()``).

Where callers already rely on a builtin the subclass keeps it as a second base: ``ValueError``
for bad values and settings, ``FileNotFoundError`` for a missing file, ``TypeError`` for an
argument of the wrong type, ``RuntimeError`` for a call out of order or a missing EnergyPlus,
so ``except ValueError`` in user code still works. The command line catches
:class:`VavlabError` and prints its message with exit code 2; any other exception is a bug.
"""

from __future__ import annotations


class VavlabError(Exception):
    """Base class of every error vavlab raises on purpose; the message names the fix."""


class InputError(VavlabError, ValueError):
    """A bad value or file content handed to vavlab (a ``ValueError``)."""


class InputTypeError(InputError, TypeError):
    """An argument of the wrong type (a ``TypeError`` and a ``ValueError``)."""


class ConfigError(VavlabError, ValueError):
    """Bad settings: parameters, run settings, options (a ``ValueError``)."""


class InputFileError(VavlabError, FileNotFoundError):
    """A required input file or folder does not exist (a ``FileNotFoundError``)."""


class EnergyPlusError(VavlabError):
    """EnergyPlus failed: the engine, its model or its installation."""


class EnergyPlusSetupError(EnergyPlusError, RuntimeError):
    """EnergyPlus is not installed, incomplete or lacks a needed API function (a ``RuntimeError``)."""


class ModelCompatibilityError(VavlabError, ValueError):
    """A model, rules file or design made for another building or observation (a ``ValueError``)."""


class CallOrderError(VavlabError, RuntimeError):
    """A method called out of order, e.g. ``step()`` before ``reset()`` (a ``RuntimeError``)."""
