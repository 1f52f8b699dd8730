"""Checkpoints as pickles that load only what a checkpoint holds.

A checkpoint pickles a run's state: the pymoo algorithm (NSGA-III, or the calibration's
CMA-ES with the ``cma`` strategy inside), the logbook and the counters, with the problem (it
holds the runner) left out as the persistent id ``("problem",)``. A plain unpickler runs
whatever a pickle names, so a file planted or damaged in ``store/checkpoints/`` would be code
run on ``--resume``. :func:`loads` runs nothing outside this module's allowlist:

1. before anything is unpickled, :func:`scan` reads the opcodes (``pickletools.genops``,
   which executes nothing) and lists every global the pickle names, what it calls, what it
   creates and its persistent ids; :func:`refusal` names the first of them outside the
   allowlist of ``checkpoint_allowlist`` (``CLASSES`` created, then their state set;
   ``CALLABLES``, the only things called; ``VALUES``, held as values), or a persistent id
   other than the problem and ``PERSISTENT``;
2. the unpickler's ``find_class`` and ``persistent_load`` resolve only those names;
3. the four allowlisted callables that would call or look up what their arguments name
   (``getattr`` and NumPy's random-generator constructors) are replaced by guards that
   check those arguments.

Anything else is a :class:`~coroboree.errors.CheckpointError` of one line that names the file
and the refused name; nothing is run and the file is left as it is. :func:`dumps` applies the
same check to every checkpoint it writes, so that a pymoo, cma or NumPy upgrade that adds a
class fails at the first generation (naming it) instead of at the resume of a long run.
"""

from __future__ import annotations

import importlib
import io
import pickle
import pickletools
import sys
import types
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.random import _pickle as np_random_pickle

from coroboree.errors import CheckpointError
from coroboree.method.evolution.checkpoint_allowlist import (
    ALLOWED,
    CALLABLES,
    CLASSES,
    PERSISTENT,
    Global,
)

PROBLEM_ID = ("problem",)

#: Opcodes our pickler never writes: protocol 0/1 object creation and the extension registry.
_NEVER = frozenset({"INST", "OBJ", "PERSID", "EXT1", "EXT2", "EXT4"})
#: Opcodes that modify the first object they consume.
_MODIFIES = frozenset({"BUILD", "APPEND", "APPENDS", "SETITEM", "SETITEMS", "ADDITEMS"})
_STRINGS = frozenset(
    {"STRING", "BINSTRING", "SHORT_BINSTRING", "UNICODE", "SHORT_BINUNICODE", "BINUNICODE"}
    | {"BINUNICODE8"}
)
_MARK = object()


@dataclass(frozen=True)
class PickleScan:
    """What a pickle references, read from its opcodes: every global it names; what it calls
    (REDUCE) and creates (NEWOBJ), as globals, or None for an object it computed; its
    persistent ids; the opcodes it uses that no checkpoint uses (``odd``)."""

    globals: frozenset[Global]
    called: frozenset[Global | None]
    created: frozenset[Global | None]
    persistent: frozenset[Any]
    odd: frozenset[str]


def _pop(stack: list[Any], before: list[Any]) -> list[Any]:
    """Take what an opcode consumes (``stack_before``) off the emulated stack, in stack order."""
    if pickletools.markobject in before:
        top = len(stack) - 1 - stack[::-1].index(_MARK)  # ValueError without a mark
        sliced = stack[top + 1 :]
        del stack[top:]
        n = before.index(pickletools.markobject)
    else:
        sliced, n = [], len(before)
    if len(stack) < n:
        raise ValueError("stack underflow")
    head = stack[len(stack) - n :] if n else []
    del stack[len(stack) - n :]
    return head + sliced


def scan(data: bytes) -> PickleScan:
    """The globals, calls, creations and persistent ids of pickle ``data``, without running it.

    The stack and memo are emulated as far as strings, tuples and globals go (the rest is
    None), which is what the names need. ValueError (or IndexError, KeyError) for a pickle
    that is truncated or malformed."""
    stack: list[Any] = []
    memo: dict[int, Any] = {}
    globals_: set[Global] = set()
    called: set[Global | None] = set()
    created: set[Global | None] = set()
    persistent: set[Any] = set()
    odd: set[str] = set()
    for op, arg, _pos in pickletools.genops(data):
        name = op.name
        if name in ("PUT", "BINPUT", "LONG_BINPUT"):
            memo[arg] = stack[-1]
            continue
        if name == "MEMOIZE":
            memo[len(memo)] = stack[-1]
            continue
        consumed = _pop(stack, op.stack_before)
        value: Any = None
        if name in _STRINGS:
            value = arg
        elif name in ("GET", "BINGET", "LONG_BINGET"):
            value = memo[arg]
        elif name in ("TUPLE", "TUPLE1", "TUPLE2", "TUPLE3"):
            value = tuple(consumed)
        elif name == "DUP":
            value = consumed[0]
        elif name in ("GLOBAL", "STACK_GLOBAL"):
            module, qualname = arg.split(" ", 1) if name == "GLOBAL" else consumed
            if not (isinstance(module, str) and isinstance(qualname, str)):
                raise ValueError("a global whose name is not a string")
            value = Global(module, qualname)
            globals_.add(value)
        elif name == "REDUCE":
            called.add(consumed[0] if isinstance(consumed[0], Global) else None)
        elif name in ("NEWOBJ", "NEWOBJ_EX"):
            created.add(consumed[0] if isinstance(consumed[0], Global) else None)
        elif name == "BINPERSID":
            pid = consumed[0]
            persistent.add(pid if isinstance(pid, tuple) else repr(pid))
        if name in _NEVER or (name in _MODIFIES and isinstance(consumed[0], Global)):
            odd.add(name)
        if name == "MARK":
            stack.append(_MARK)
        else:
            stack.extend([value] * len(op.stack_after))
    return PickleScan(
        frozenset(globals_),
        frozenset(called),
        frozenset(created),
        frozenset(persistent),
        frozenset(odd),
    )


def _persistent_global(pid: Any) -> Global | None:
    """The name a ``("global", module, name)`` persistent id gives, else None."""
    if not (isinstance(pid, tuple) and len(pid) == 3 and pid[0] == "global"):
        return None
    _, module, name = pid
    return Global(module, name) if isinstance(module, str) and isinstance(name, str) else None


def refusal(found: PickleScan) -> str | None:
    """What in ``found`` no checkpoint holds (the first, in a stable order), or None."""
    names = sorted(found.globals - ALLOWED)
    if names:
        return f"it names {names[0]}"
    for pid in sorted(found.persistent - {PROBLEM_ID}, key=repr):
        name = _persistent_global(pid)
        if name not in PERSISTENT:
            return _persistent_refusal(pid, name)
    calls = sorted(found.called - CALLABLES, key=str)
    if calls:
        return "it calls a computed object" if calls[0] is None else f"it calls {calls[0]}"
    made = sorted(found.created - CLASSES, key=str)
    if made:
        return "it creates a computed class" if made[0] is None else f"it creates a {made[0]}"
    if found.odd:
        return f"it uses the opcode {min(found.odd)} as no checkpoint does"
    return None


def _persistent_refusal(pid: Any, name: Global | None) -> str:
    return f"it names {name} (as a persistent id)" if name is not None else f"its id {pid!r}"


# Guards for the callables that would call or look up what their arguments name -------------


class _Refused(pickle.UnpicklingError):
    """Raised while loading for a name outside the allowlist; ``what`` says which."""

    def __init__(self, what: str) -> None:
        super().__init__(what)
        self.what = what


#: The bound methods a checkpoint holds: cma keeps ``np.random.randn`` (a RandomState's).
_METHODS = frozenset({(np.random.RandomState, "randn")})


def _getattr(obj: Any, name: Any) -> Any:
    """``getattr`` for the bound methods of :data:`_METHODS` only."""
    if (type(obj), name) not in _METHODS:
        raise _Refused(f"it looks up {type(obj).__qualname__}.{name} (getattr)")
    return getattr(obj, name)


_np_bit_generator_ctor = np_random_pickle.__bit_generator_ctor
_np_generator_ctor = np_random_pickle.__generator_ctor
_np_randomstate_ctor = np_random_pickle.__randomstate_ctor


def _bit_generator_ctor(bit_generator: Any = "MT19937") -> Any:
    """NumPy's bit-generator rebuilder, for a BitGenerator class or name only (it calls it)."""
    ok = isinstance(bit_generator, str) or (
        isinstance(bit_generator, type) and issubclass(bit_generator, np.random.BitGenerator)
    )
    if not ok:
        raise _Refused(f"it makes a bit generator of a {type(bit_generator).__qualname__}")
    return _np_bit_generator_ctor(bit_generator)


def _ctor_check(bit_generator_ctor: Any) -> None:
    """Refuse a bit-generator constructor other than NumPy's (by identity: nothing is called)."""
    known = (None, _bit_generator_ctor, _np_bit_generator_ctor)
    if not any(bit_generator_ctor is f for f in known):
        raise _Refused(f"it makes a random generator with {type(bit_generator_ctor).__qualname__}")


def _generator_ctor(bit_generator_name: Any = "MT19937", bit_generator_ctor: Any = None) -> Any:
    """NumPy's Generator rebuilder, with the (guarded) bit-generator rebuilder only."""
    _ctor_check(bit_generator_ctor)
    return _np_generator_ctor(bit_generator_name, _bit_generator_ctor)


def _randomstate_ctor(bit_generator_name: Any = "MT19937", bit_generator_ctor: Any = None) -> Any:
    """NumPy's RandomState rebuilder, with the (guarded) bit-generator rebuilder only."""
    _ctor_check(bit_generator_ctor)
    return _np_randomstate_ctor(bit_generator_name, _bit_generator_ctor)


_GUARDS: dict[Global, Any] = {
    Global("builtins", "getattr"): _getattr,
    Global("numpy.random._pickle", "__bit_generator_ctor"): _bit_generator_ctor,
    Global("numpy.random._pickle", "__generator_ctor"): _generator_ctor,
    Global("numpy.random._pickle", "__randomstate_ctor"): _randomstate_ctor,
}


def _resolve(name: Global) -> Any:
    """The object an allowlisted name stands for (its guard where it has one)."""
    guard = _GUARDS.get(name)
    if guard is not None:
        return guard
    obj: Any = importlib.import_module(name.module)
    for part in name.name.split("."):
        obj = getattr(obj, part)
    return obj


# Pickling and unpickling -----------------------------------------------------------------


def _decorated_global(obj: Any) -> Global | None:
    """The name of a module-level function that a decorator without functools.wraps
    replaced by a closure (pymoo's ``default_random_state``): plain pickle cannot name it."""
    if not isinstance(obj, types.FunctionType) or "<locals>" not in obj.__qualname__:
        return None
    for cell in obj.__closure__ or ():
        inner = cell.cell_contents
        if isinstance(inner, types.FunctionType):
            module = sys.modules.get(inner.__module__)
            if module is not None and getattr(module, inner.__name__, None) is obj:
                return Global(inner.__module__, inner.__name__)
    return None


class _Pickler(pickle.Pickler):
    """Pickles a run's state with its problem replaced by a placeholder (the problem holds
    the runner), and decorated module-level functions by name."""

    def __init__(self, file: io.BytesIO, problem: Any) -> None:
        super().__init__(file, protocol=pickle.HIGHEST_PROTOCOL)
        self._problem = problem

    def persistent_id(self, obj: Any) -> Any:
        if obj is self._problem:
            return PROBLEM_ID
        name = _decorated_global(obj)
        return None if name is None else ("global", *name)


class _Unpickler(pickle.Unpickler):
    """Resolves the allowlisted names only; the placeholder becomes ``problem``."""

    def __init__(self, file: io.BytesIO, problem: Any) -> None:
        super().__init__(file)
        self._problem = problem

    def find_class(self, module: str, name: str) -> Any:
        g = Global(module, name)
        if g not in ALLOWED:
            raise _Refused(f"it names {g}")
        return _resolve(g)

    def persistent_load(self, pid: Any) -> Any:
        if pid == PROBLEM_ID:
            return self._problem
        name = _persistent_global(pid)
        if name is None or name not in PERSISTENT:
            raise _Refused(_persistent_refusal(pid, name))
        return _resolve(name)


def bad_checkpoint(source: str | Path | None, problem: str) -> CheckpointError:
    """The one-line error for checkpoint ``source`` (a path, or None for bytes) and what is
    wrong with it; it says that nothing was loaded or changed, and what to do."""
    where = f"checkpoint {source}" if source is not None else "checkpoint"
    problem = " ".join(problem.split())  # one line, whatever an exception's text holds
    return CheckpointError(
        f"{where} {problem}; nothing in it was loaded and the file is left as it is: "
        "move it away, or rerun without --resume to start the run over"
    )


def dumps(state: Any, problem: Any) -> bytes:
    """``state`` pickled with ``problem`` left out; CheckpointError when it holds anything
    :func:`loads` would refuse (a library upgrade that added a class: the allowlist needs it)."""
    buf = io.BytesIO()
    _Pickler(buf, problem).dump(state)
    data = buf.getvalue()
    why = refusal(scan(data))
    if why is not None:
        raise CheckpointError(
            f"the run's state cannot be checkpointed safely: {why}, which no checkpoint may "
            "hold (a pymoo, cma or NumPy upgrade?); add it to the allowlist in "
            "coroboree/method/evolution/checkpoint.py once it is known to be safe to load"
        )
    return data


def read(path: Path) -> bytes:
    """The bytes of checkpoint file ``path``; CheckpointError when it cannot be read."""
    try:
        return path.read_bytes()
    except OSError as exc:
        raise bad_checkpoint(
            path, f"cannot be read ({type(exc).__name__}: {exc.strerror or exc})"
        ) from None


def loads(data: bytes, problem: Any, source: str | Path | None = None) -> Any:
    """Unpickle checkpoint ``data`` (from ``source``, for the message) with ``problem`` put
    back, running nothing outside the allowlist; CheckpointError for an empty, truncated or
    malformed pickle and for one that names anything else."""
    if not data:
        raise bad_checkpoint(source, "is empty")
    try:
        found = scan(data)
    except Exception as exc:  # genops and the emulated stack raise several types
        raise bad_checkpoint(source, f"is truncated or not a pickle ({exc})") from None
    why = refusal(found)
    if why is not None:
        raise bad_checkpoint(
            source, f"is refused: {why}, which no evolution or calibration checkpoint holds"
        )
    try:
        return _Unpickler(io.BytesIO(data), problem).load()
    except _Refused as exc:
        raise bad_checkpoint(
            source, f"is refused: {exc.what}, which no evolution or calibration checkpoint holds"
        ) from None
    except Exception as exc:  # an allowlisted class may reject damaged state in many ways
        raise bad_checkpoint(source, f"is damaged ({type(exc).__name__}: {exc})") from None
