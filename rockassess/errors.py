"""Exception types of rockassess.

The library raises these and never exits; the CLI turns them into one line on
stderr and exit code 2.
"""


class RockassessError(Exception):
    """Bad input or a request the library cannot answer (CLI exit code 2)."""


class PluginNotFoundError(RockassessError, LookupError):
    """No plugin of that kind and name is installed; the message lists those that are."""


class PluginLoadError(RockassessError, ImportError):
    """A plugin's entry point exists but its code failed to import or is malformed."""


class UnsupportedCaseError(RockassessError):
    """A solver was asked something outside what it can answer (e.g. closed-form criteria)."""


class Note(UserWarning):
    """Something the user should know that is not wrong (printed as ``rockassess: note:``)."""


class PluginOutputError(Exception):
    """A plugin returned what its contract forbids (a wrong shape, NaN where a value is due, a
    probability outside [0, 1]): a plugin's bug, never an answer (CLI exit code 3, naming it)."""
