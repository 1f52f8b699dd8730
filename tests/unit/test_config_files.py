"""Configs that build on others: extends, bodies_from, teacher_bodies_from; the shipped configs."""

from __future__ import annotations

from pathlib import Path

import pytest

from coroboree.config import load_config
from coroboree.errors import ConfigError

REPO = Path(__file__).resolve().parents[2]


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


def test_extends_bodies_from_and_teacher_bodies_from(tmp_path):
    write(
        tmp_path, "cal.toml", "[bodies.hex]\nkp = 9.0\n[bodies.hex.sensor]\nimpact_force = 30.0\n"
    )
    write(
        tmp_path,
        "base.toml",
        'name = "base"\nbodies_from = "cal.toml"\n[protocol]\ngammas = [5.0, 10.0]\n',
    )
    write(
        tmp_path, "plain.toml", 'extends = "base.toml"\nname = "plain"\nbodies_from = "default"\n'
    )
    write(
        tmp_path,
        "abl.toml",
        'extends = "plain.toml"\nname = "abl"\nteacher_bodies_from = "cal.toml"\n',
    )
    base, plain, abl = (load_config(tmp_path / f"{n}.toml") for n in ("base", "plain", "abl"))
    assert base.body("hex").kp == 9.0 and base.body("hex").sensor.impact_force == 30.0
    assert plain.body("hex").kp == 12.0 and plain.protocol.gammas == (5.0, 10.0)
    assert abl.body("hex").kp == 12.0 and abl.teacher_body("hex").kp == 9.0
    assert base.teacher_body("hex") == base.body("hex")  # teachers on the same bodies by default


@pytest.mark.parametrize(
    "files,needle",
    [
        ({"a.toml": 'extends = "a.toml"\n'}, "extends itself"),
        ({"a.toml": 'extends = "missing.toml"\n'}, "config file not found"),
        ({"a.toml": 'bodies_from = "x.toml"\n[bodies.hex]\nkp = 3.0\n'}, "not both"),
        ({"a.toml": "[protocol]\ndrive = nan\n"}, "finite"),
        ({"a.toml": '[protocol]\nstage_seeds = "teacher"\n'}, "protocol.stage_seeds"),
        ({"a.toml": "[bodies.hex]\nkpp = 3.0\n"}, "bodies.hex.kpp: unknown key"),
        ({"a.toml": "[calibration.hex]\nkp = [9.0, 8.0]\n"}, "calibration.hex.kp"),
        ({"a.toml": "[calibration.hex]\nkpx = [8.0, 9.0]\n"}, "not a parameter"),
        ({"a.toml": "[calibration.weights]\nluck = 1.0\n"}, "unknown term"),
    ],
)
def test_bad_configs_fail_with_the_key(tmp_path, files, needle):
    for name, text in files.items():
        write(tmp_path, name, text)
    with pytest.raises(ConfigError, match=needle):
        load_config(tmp_path / "a.toml")


@pytest.mark.parametrize(
    "rel", sorted(str(p.relative_to(REPO / "configs")) for p in (REPO / "configs").rglob("*.toml"))
)
def test_the_shipped_configs_load(rel):
    cfg = load_config(REPO / "configs" / rel, bodies_optional=True)
    assert cfg.name
    if Path(rel).name.startswith(("study", "ablation")):
        assert cfg.robots.source == "study" and cfg.protocol.stage_seeds == "pair"
        assert cfg.protocol.period == "authors" and cfg.protocol.homeostasis == "published"
