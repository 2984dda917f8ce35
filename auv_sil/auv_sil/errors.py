"""The exceptions of ``auv_sil``: one base, :class:`SilError`, and a subclass per kind.

Every message is one line naming the file, field or run and the problem, so the command
line (``auv_sil.cli``) catches :class:`SilError` in one place, prints ``ERROR: <message>``
and exits 2 (a run that starts and then fails is reported by its status, exit 1).

::

    SilError
    ├── ScenarioError      a scenario field is missing, of the wrong type or out of range
    │   └── PresetError    a preset does not exist or its file is malformed
    ├── RunFailed          a graph run could not start or did not finish
    ├── ReportError        a bag cannot be reported on
    ├── ReplayError        a replay or playback cannot go on
    ├── LawError           a control law is unknown, does not load, or its parameters are not allowed
    └── NoRecordError      a run's time series was asked for, but the run did not record it

The bag library's errors (:class:`auv_bag.BagError`) and the recorder's
(:class:`auv_recorder.errors.RecorderError`, ``LiveError``) are their own packages'; the
command line catches all three (:data:`USER_ERRORS`).

``ScenarioError`` is also a ``ValueError`` and ``RunFailed`` a ``RuntimeError``, as they
were before this base existed.
"""
from __future__ import annotations

__all__ = ['SilError', 'ScenarioError', 'PresetError', 'RunFailed', 'ReportError', 'ReplayError',
           'LawError', 'NoRecordError', 'USER_ERRORS', 'yaml_error_text', 'did_you_mean']


class SilError(Exception):
    """Base class of every error ``auv_sil`` raises. Its message is one line (white space,
    newlines included, is folded to single spaces)."""

    def __init__(self, message: object = '') -> None:
        super().__init__(' '.join(str(message).split()))


class ScenarioError(SilError, ValueError):
    """A scenario field is missing, of the wrong type or out of range."""


class PresetError(ScenarioError):
    """A preset does not exist or its file is malformed."""


class RunFailed(SilError, RuntimeError):
    """A run could not start or did not finish."""


class ReportError(SilError):
    """A bag cannot be reported on (names the bag and the problem)."""


class ReplayError(SilError):
    """A replay or playback cannot go on (names the bag and the problem)."""


class LawError(SilError, ValueError):
    """A control law is not registered, its plug-in does not load, or its parameters are
    not allowed (names the law and what is allowed)."""


def yaml_error_text(err: Exception) -> str:
    """A YAML error in one line with where it is: ``mapping values are not allowed here (line
    3, column 9)`` (PyYAML's first line names neither)."""
    first = str(err).splitlines()[0] if str(err) else type(err).__name__
    problem = getattr(err, 'problem', None) or first
    mark = getattr(err, 'problem_mark', None) or getattr(err, 'context_mark', None)
    where = f' (line {mark.line + 1}, column {mark.column + 1})' if mark is not None else ''
    context = getattr(err, 'context', None)
    text = f'{problem}{where}' + (f', {context}' if context else '')
    return ' '.join(text.split())


def did_you_mean(word: str, choices: object) -> str:
    """`` did you mean X?`` for the closest of ``choices`` (difflib), or ``''``."""
    import difflib

    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=2, cutoff=0.6)
    return f' did you mean {" or ".join(close)}?' if close else ''


class NoRecordError(SilError, ValueError):
    """A run's time series was asked for (``to_pandas()``), but the run was made without
    recording it (``record=False``)."""


def _user_errors() -> tuple[type[Exception], ...]:
    from auv_bag.errors import BagError
    from auv_recorder.errors import RecorderError

    return (SilError, BagError, RecorderError)


#: What the command line reports as one ``ERROR:`` line and exit 2.
USER_ERRORS: tuple[type[Exception], ...] = _user_errors()
