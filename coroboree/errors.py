"""Errors that reach the user as one line (the CLI prints them and exits 1)."""

from __future__ import annotations


class CoroError(Exception):
    """A user-facing error: bad input, a missing file, an unknown robot."""


class LegacyDataError(CoroError):
    """The study's published data folder is missing files or holds a malformed line."""


class ConfigError(CoroError):
    """A malformed experiment config: unknown key, wrong type or range."""


class Interrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C, with what it kept: ``summary`` says, per stage, how many jobs
    are done (every done job is in the store; the same command continues from there)."""

    def __init__(self, summary: str) -> None:
        super().__init__(summary)
        self.summary = summary


class CheckpointError(CoroError, ValueError):
    """An evolution or calibration checkpoint that is refused: empty, truncated, not ours, or
    naming anything a checkpoint does not hold (the message names the file and what)."""


def check_setting(cond: bool, key: str, message: str) -> None:
    """Raise ``ConfigError("<key>: <message>")`` unless ``cond``: how every config section and
    algorithm setting reports a bad value (``key`` is its dotted TOML path)."""
    if not cond:
        raise ConfigError(f"{key}: {message}")
