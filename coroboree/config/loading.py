"""Reading a config: TOML (with ``extends``, ``bodies_from``, ``teacher_bodies_from``) into an
:class:`ExperimentConfig`, every value type-checked against its field; built-in configs by name."""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from pathlib import Path
from typing import Any

from coroboree.config.experiment import ExperimentConfig
from coroboree.errors import ConfigError


def _type_name(tp: Any) -> str:
    return {int: "an integer", float: "a number", str: "a string", bool: "true or false"}.get(
        tp, str(tp)
    )


def _coerce(value: Any, tp: Any, key: str) -> Any:
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise ConfigError(f"{key}: expected a table [{key}]")
        return _build(tp, value, key)
    if origin is tuple:
        (inner, _ellipsis) = typing.get_args(tp)
        if not isinstance(value, list):
            raise ConfigError(f"{key}: expected a list")
        return tuple(_coerce(v, inner, f"{key}[{i}]") for i, v in enumerate(value))
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{key}: expected a table")
        return {k: dict(v) if isinstance(v, dict) else v for k, v in value.items()}
    if origin in (typing.Union, types.UnionType):
        raise AssertionError("configs use no optional fields")
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key}: expected {_type_name(tp)}, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{key}: expected {_type_name(tp)}, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{key}: expected {_type_name(tp)}, got {value!r}")
        if not math.isfinite(value):
            raise ConfigError(f"{key}: expected a finite number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{key}: expected {_type_name(tp)}, got {value!r}")
        return value
    raise AssertionError(f"unsupported config type {tp}")


def _build(cls: type, data: dict[str, Any], prefix: str) -> Any:
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    kwargs = {}
    for k, v in data.items():
        key = f"{prefix}.{k}" if prefix else k
        if k not in names:
            raise ConfigError(f"{key}: unknown key")
        kwargs[k] = _coerce(v, hints[k], key)
    return cls(**kwargs)


def config_from_dict(data: dict[str, Any], source: str = "config") -> ExperimentConfig:
    """Build and validate a config from parsed TOML."""
    cfg = _build(ExperimentConfig, data, "")
    cfg.validate()
    return cfg


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` on top of ``base``: tables merge key by key, other values replace."""
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


# The config keys that name a folder or file: a relative value is read from the config file's folder
# (not the working directory), so a config means the same from anywhere.
PATH_KEYS = (("store",), ("robots", "legacy_path"), ("pair_fit", "start"))


def _resolve_paths(data: dict[str, Any], folder: Path) -> None:
    """Make the relative folder paths of one file's table absolute against ``folder``."""
    for keys in PATH_KEYS:
        table = data
        for k in keys[:-1]:
            table = table.get(k) if isinstance(table.get(k), dict) else None
            if table is None:
                break
        if table is None:
            continue
        value = table.get(keys[-1])
        if isinstance(value, str) and value and not Path(value).expanduser().is_absolute():
            table[keys[-1]] = str((folder / value).resolve())
        elif isinstance(value, str) and value:
            table[keys[-1]] = str(Path(value).expanduser())


def _read_toml(
    path: Path, seen: tuple[Path, ...] = (), bodies_optional: bool = False
) -> dict[str, Any]:
    """A TOML file as a dict, with ``extends = "other.toml"`` (relative to this file) merged
    under it and ``teacher_bodies_from`` resolved into a ``teacher_bodies`` table."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{path}: config file not found") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: malformed TOML ({exc})") from None
    _resolve_paths(data, path.parent)
    if "bodies_from" in data and "bodies" in data:
        raise ConfigError(f"{path}: give either bodies_from or a [bodies] table, not both")
    own_bodies_from = data.get("bodies_from")
    if path.resolve() in seen:
        raise ConfigError(f"{path}: extends itself (through {' -> '.join(map(str, seen))})")
    seen = (*seen, path.resolve())
    base = data.pop("extends", None)
    if base is not None:
        if not isinstance(base, str):
            raise ConfigError(f"{path}: extends: expected a file name")
        data = _merge(_read_toml(path.parent / base, seen, bodies_optional), data)
    if isinstance(own_bodies_from, str) and own_bodies_from:
        source_path = path.parent / own_bodies_from
        if own_bodies_from == "default" or (bodies_optional and not source_path.exists()):
            data["bodies"] = {}
        else:
            data["bodies"] = _read_toml(source_path, seen).get("bodies", {})
    source = data.get("teacher_bodies_from")
    if isinstance(source, str) and source and "teacher_bodies" not in data:
        source_path = path.parent / source
        if source == "default" or (bodies_optional and not source_path.exists()):
            data["teacher_bodies"] = {}
        else:
            data["teacher_bodies"] = _read_toml(source_path, seen).get("bodies", {})
    fit = data.get("pair_fit")
    if isinstance(fit, dict) and isinstance(fit.get("start"), str) and fit["start"]:
        fit["start_bodies"] = _read_toml(Path(fit["start"]), seen).get("bodies", {})
    return data


PACKAGED_CONFIGS = "coroboree.configs"  # the repository's configs/ folder, shipped in the package
# Its subfolders: the calibration search's records (experiments too, not the defaults) and the
# [bodies] fragments that ``coro calibrate`` and ``coro fit-pairs`` write. Names are unique
# across the folders, so any of them resolves by name.
EXPERIMENTAL_FOLDER = "experimental"
BODIES_FOLDER = "bodies"
CONFIG_SUBFOLDERS = (EXPERIMENTAL_FOLDER, BODIES_FOLDER)


def packaged_config_files() -> dict[Path, Path]:
    """The shipped config files: each one's path relative to the configs folder → its path."""
    from importlib.resources import files

    try:
        top = files(PACKAGED_CONFIGS)
    except ModuleNotFoundError:
        return {}
    out = {}
    for sub in ("", *CONFIG_SUBFOLDERS):
        folder = top.joinpath(sub) if sub else top
        if not folder.is_dir():
            continue
        for f in sorted(folder.iterdir(), key=lambda f: f.name):
            if f.name.endswith(".toml") and f.is_file():
                out[Path(sub) / f.name] = Path(str(f))
    return out


def packaged_configs(bodies: bool = True) -> dict[str, Path]:
    """The configs shipped with the package, by name (file stem) → path, from every folder;
    without ``bodies``, only the experiments (the top folder and ``experimental/``)."""
    return {
        rel.stem: path
        for rel, path in packaged_config_files().items()
        if bodies or rel.parent != Path(BODIES_FOLDER)
    }


def resolve_config(arg: str | Path) -> Path:
    """A config argument as a file: an existing path, else a built-in config by name (``quick``,
    ``study.toml``, ``study-7ms``), or ``configs/[SUBFOLDER/]NAME.toml`` from outside the
    repository (the packaged copy; a name alone finds a config in any subfolder)."""
    path = Path(arg)
    if path.exists():
        return path
    name = path.stem if path.suffix == ".toml" else path.name
    builtin = {rel.stem: (rel, p) for rel, p in packaged_config_files().items()}
    if name in builtin:
        rel, found = builtin[name]
        if path.parent in (Path("."), Path("configs"), Path("configs") / rel.parent):
            return found
    names = ", ".join(sorted(packaged_configs(bodies=False))) or "none installed"
    raise ConfigError(f"{arg}: config file not found (give a path, or a built-in config: {names})")


def load_config(path: str | Path, bodies_optional: bool = False) -> ExperimentConfig:
    """Read, parse and validate a TOML experiment file (a path or a built-in config's name, see
    :func:`resolve_config`); errors name the file and key.

    ``extends = "base.toml"`` (relative to the file) starts from another
    config; ``bodies_from = "other.toml"`` (or "default") takes the bodies of
    another config (e.g. ``bodies/calibrated.toml``) instead of a ``[bodies]`` table;
    ``teacher_bodies_from = "other.toml"`` (or "default") lets the teachers'
    free runs use another config's bodies (an ablation: teacher signals from
    one body set, learners on another). With ``bodies_optional`` a missing
    ``bodies_from`` file means the default bodies (``coro calibrate`` writes it).
    """
    path = resolve_config(path)
    data = _read_toml(path, bodies_optional=bodies_optional)
    try:
        return config_from_dict(data, str(path))
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
