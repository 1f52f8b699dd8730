"""The shipped configs in their folders (experiments on top, ``experimental/``, ``bodies/``): each
one found by name, shipped as package data, copied by ``coro init`` with its folder."""

from __future__ import annotations

import fnmatch
import tomllib
from pathlib import Path

import pytest
from coroboree.cli.main import app
from typer.testing import CliRunner

from coroboree import api
from coroboree.config import load_config
from coroboree.config.loading import packaged_config_files, packaged_configs, resolve_config
from coroboree.errors import ConfigError

REPO = Path(__file__).resolve().parents[2]
CONFIGS = REPO / "configs"


def test_every_config_file_is_packaged_once_by_name():
    on_disk = sorted(p.relative_to(CONFIGS) for p in CONFIGS.rglob("*.toml"))
    assert sorted(packaged_config_files()) == on_disk
    assert {p.parent for p in on_disk} == {Path("."), Path("bodies"), Path("experimental")}
    assert len(packaged_configs()) == len(on_disk), "config names are unique across folders"
    data = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    globs = data["package-data"]["coroboree.configs"]
    assert all(any(fnmatch.fnmatch(str(p), g) for g in globs) for p in on_disk), globs


@pytest.mark.parametrize("rel", sorted(map(str, packaged_config_files())))
def test_every_packaged_config_loads_by_name(rel, tmp_path, monkeypatch):
    name = Path(rel).stem
    path = CONFIGS / rel
    assert resolve_config(name) == path == resolve_config(f"{name}.toml")
    assert load_config(name) == load_config(path)
    monkeypatch.chdir(tmp_path)  # outside the repository: configs/… paths find the shipped copy
    assert resolve_config(f"configs/{rel}") == path
    assert resolve_config(f"configs/{name}.toml") == path


def test_the_not_found_error_lists_the_experiments_only():
    with pytest.raises(ConfigError) as err:
        resolve_config("no-such-config")
    listed = str(err.value).split("built-in config: ")[1].rstrip(")").split(", ")
    assert sorted(listed) == sorted(packaged_configs(bodies=False))
    assert {"quick", "study", "study-7ms-pairs"} <= set(listed)
    assert not any(n.startswith("calibrated") for n in listed)
    with pytest.raises(ConfigError):  # a subfolder is not a name of its own
        resolve_config("configs/bodies/study.toml")


def test_init_copies_the_subfolders_and_the_copies_load(tmp_path):
    r = CliRunner().invoke(app, ["init", str(tmp_path / "cfgs")])
    assert r.exit_code == 0, r.output
    copies = tmp_path / "cfgs"
    assert sorted(p.relative_to(copies) for p in copies.rglob("*.toml")) == sorted(
        packaged_config_files()
    )
    copy = load_config(copies / "experimental" / "study-7ms-pairs.toml")
    shipped = load_config("study-7ms-pairs")
    assert Path(copy.pair_fit.start) == (copies / "bodies" / "calibrated-7ms.toml").resolve()
    assert (
        copy.bodies == shipped.bodies
        and copy.pair_fit.start_bodies == shipped.pair_fit.start_bodies
    )
    # the copy's own bodies file is the one read
    (copies / "bodies" / "calibrated-7ms-pairs.toml").write_text("[bodies.quad]\nkp = 9.0\n")
    assert load_config(copies / "experimental" / "study-7ms-pairs.toml").bodies == {
        "quad": {"kp": 9.0}
    }


def test_calibrate_writes_into_the_bodies_folder(tmp_path):
    """``coro calibrate``'s default target for the shipped layout: the bodies_from file of an
    experimental config, ``bodies/calibrated.toml`` for one whose bodies are the defaults."""
    for name, written in [
        ("study-7ms", "calibrated-7ms.toml"),
        ("study-fast", "calibrated-fast.toml"),
        ("study", "calibrated.toml"),
        ("study-default", "calibrated.toml"),
    ]:
        cfg = load_config(name, bodies_optional=True)
        for arg in (name, f"configs/{name}.toml", resolve_config(name)):
            target = api.calibration_target(cfg, Path(arg), None)
            assert target.resolve() == CONFIGS / "bodies" / written, (name, arg)
    assert CliRunner().invoke(app, ["init", str(tmp_path)]).exit_code == 0
    for rel in ("experimental/study-7ms.toml", "study-default.toml"):
        cfg = load_config(tmp_path / rel, bodies_optional=True)
        target = api.calibration_target(cfg, tmp_path / rel, None)
        assert target.parent == tmp_path / "bodies", (rel, target)
