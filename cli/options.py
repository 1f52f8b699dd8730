"""Numeric command-line options: one parser, one range table, one wording.

Every ``int`` or ``float`` option of every command is parsed by :func:`number_parser` (the
app adds it to each option, see ``cli/app.py``), and comma-separated lists of numbers
(``coro pairs --gamma 5,10,20``) by :func:`numbers_parser`, item by item with the same rule.
A value that is not a number, not finite or out of its range is a usage error: Click prints
``Invalid value for '--gamma': expected a number > 0, got 'abc'`` and the exit code is 2, the
same for the same mistake in every command.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import typer


@dataclass(frozen=True)
class NumberRule:
    """What an option accepts: whole numbers or any finite number, within [low, high]
    (``low_open``: low itself excluded)."""

    whole: bool = False
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False

    def describe(self) -> str:
        """The rule in words, e.g. "a number > 0", "a whole number ≥ 1", "a number in (0, 2]"."""
        what = "a whole number" if self.whole else "a number"
        has_low, has_high = math.isfinite(self.low), math.isfinite(self.high)
        if has_low and has_high:
            left = "(" if self.low_open else "["
            return f"{what} in {left}{self.low:g}, {self.high:g}]"
        if has_low:
            return f"{what} {'>' if self.low_open else '≥'} {self.low:g}"
        if has_high:
            return f"{what} ≤ {self.high:g}"
        return what if self.whole else "a finite number"

    def admits(self, value: float) -> bool:
        above = value > self.low or (value == self.low and not self.low_open)
        return above and value <= self.high


POSITIVE = NumberRule(low=0.0, low_open=True)
COUNT = NumberRule(whole=True, low=1)

# The options' ranges by parameter name (an option not named here takes any finite number of
# its type).
RULES: dict[str, NumberRule] = {
    "seconds": POSITIVE,
    "drive": NumberRule(low=0.0, high=2.0, low_open=True),
    "gamma": POSITIVE,
    "impulse": POSITIVE,
    "workers": COUNT,
    "pairs": COUNT,
    "individuals": COUNT,
    "seed": NumberRule(whole=True, low=0),
    "replicates": COUNT,
    "pair_robots": NumberRule(whole=True, low=2),
    "generations": COUNT,
    "chains": COUNT,
    "length": COUNT,
    "rounds": COUNT,
    "size": NumberRule(whole=True, low=0),
}


def rule_for(name: str, whole: bool) -> NumberRule:
    """The rule of the option ``name`` (its parameter name), for an int (``whole``) or float."""
    rule = RULES.get(name, NumberRule())
    return rule if rule.whole == whole else NumberRule(whole, rule.low, rule.high, rule.low_open)


def parse_number(text: str, rule: NumberRule) -> int | float:
    """``text`` as a number that ``rule`` admits; else ``typer.BadParameter`` (a usage error)."""
    bad = typer.BadParameter(f"expected {rule.describe()}, got {text!r}")
    try:
        value: int | float = int(text) if rule.whole else float(text)
    except ValueError:
        raise bad from None
    if not (math.isfinite(value) and rule.admits(value)):
        raise bad
    return value


def number_parser(name: str, whole: bool) -> Callable[[str], int | float]:
    """The parser of the numeric option ``name``."""
    rule = rule_for(name, whole)

    def parse(text: str) -> int | float:
        if isinstance(text, int | float) and not isinstance(text, bool):
            text = str(text)  # a default value
        return parse_number(text, rule)

    parse.rule = rule  # type: ignore[attr-defined]  (read by the tests)
    return parse


def numbers_parser(name: str, whole: bool = False) -> Callable[[str], tuple[int | float, ...]]:
    """The parser of an option holding comma-separated numbers, each by ``name``'s rule."""
    rule = rule_for(name, whole)

    def parse(text: str) -> tuple[int | float, ...]:
        if isinstance(text, tuple):
            return text
        return tuple(parse_number(item, rule) for item in str(text).split(","))

    parse.rule = rule  # type: ignore[attr-defined]
    return parse
