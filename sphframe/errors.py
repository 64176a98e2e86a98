"""The errors sphframe reports to the user as one line (``sphframe ...`` prints ``error: ...`` and
exits with status 2)."""
from __future__ import annotations


class ExperimentError(ValueError):
    """An experiment is invalid; the message names the field and the fix."""


class PluginBuildError(ExperimentError):
    """Plugin code raised while the run was being built (a plugin's ``build()``, ``discretise``,
    ``rest_polyline``, a term's builder, a probe's ``setup`` ...).  The message names the plugin,
    the distribution it comes from, what it was doing and the original message; the original
    exception is chained (``sphframe run --debug`` prints its traceback)."""


class SetupWarning(UserWarning):
    """A run that will go but may not be what was meant, found while it is built (e.g. a wave
    higher than its depth can carry); ``sphframe run`` prints it as one ``warning: ...`` line."""


#: the last SIGTERM / SIGINT a handler of sphframe's raised Interrupted for (None: none): a raise that
#: lands in a callback from compiled code (LLVM's object cache, while a loop compiles) is swallowed by
#: ctypes, so the raising handlers note the signal here first and the run checks it at its next step
#: boundary, the command at its end (:func:`note_signal`, :func:`pending_signal`)
_PENDING: list = [None]


def note_signal(signum: int) -> None:
    _PENDING[0] = signum


def pending_signal() -> int | None:
    return _PENDING[0]


def clear_signal() -> None:
    _PENDING[0] = None


class Interrupted(KeyboardInterrupt):
    """SIGTERM or SIGINT stopped sphframe (``signum``: the signal).  ``sphframe ...`` raises it from
    its first instruction on (so that a run being built or compiled stops at once, its file, if it
    has one yet, marked ``interrupted``) and exits with 128 + signum after one line."""

    def __init__(self, message: str, signum: int):
        super().__init__(message)
        self.signum = signum
