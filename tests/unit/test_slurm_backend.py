"""The slurm backend without a Slurm: its config section, the worker job it would submit, and
the one-line errors before anything runs (the real cluster is in tests/slow)."""

from __future__ import annotations

import os
import stat

import pytest

from coroboree.config import RunnerConfig, SlurmConfig, config_from_dict
from coroboree.errors import ConfigError, CoroError
from coroboree.pipeline.backends.slurm import (
    check_submission,
    cluster_options,
    job_bounds,
    prologue,
    worker_jobs,
)
from tests.conftest import coro


def slurm_config(**settings) -> SlurmConfig:
    return config_from_dict({"runner": {"backend": "slurm", "slurm": settings}}).runner.slurm


def test_the_section_reads_every_setting_a_user_expects():
    s = slurm_config(
        queue="compute",
        account="lab42",
        cores=8,
        memory="16GB",
        walltime="1-12:00:00",
        job_extra_directives=["--qos=long"],
        prologue=["module load python/3.11"],
        worker_env={"CORO_SHARED": "/shared/coro"},
        python="/opt/venv/bin/python",
        minimum_jobs=1,
        maximum_jobs=10,
    )
    assert (s.queue, s.account, s.cores, s.memory, s.walltime) == (
        "compute",
        "lab42",
        8,
        "16GB",
        "1-12:00:00",
    )
    assert s.job_extra_directives == ("--qos=long",) and s.worker_env["CORO_SHARED"]


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"cores": 0}, "runner.slurm.cores: must be at least 1"),
        ({"memory": "plenty"}, "runner.slurm.memory: expected an amount"),
        ({"walltime": "2h"}, "runner.slurm.walltime: expected HH:MM:SS"),
        ({"minimum_jobs": 2}, "runner.slurm.minimum_jobs: .*needs maximum_jobs"),
        ({"maximum_jobs": 2, "minimum_jobs": 3}, "runner.slurm.maximum_jobs"),
        ({"worker_env": {"A B": "x"}}, "runner.slurm.worker_env.A B"),
        ({"queues": "x"}, "runner.slurm.queues: unknown key"),
    ],
)
def test_a_bad_setting_is_one_clear_error(settings, message):
    with pytest.raises(ConfigError, match=message):
        slurm_config(**settings)


def test_slurm_starts_its_own_scheduler():
    with pytest.raises(ConfigError, match="runner.scheduler: the slurm backend"):
        config_from_dict({"runner": {"backend": "slurm", "scheduler": "tcp://h:8786"}})


def test_workers_become_jobs_of_cores_cpus_fixed_or_adaptive():
    assert worker_jobs(SlurmConfig(cores=1), 16) == 16
    assert worker_jobs(SlurmConfig(cores=8), 17) == 3
    assert job_bounds(SlurmConfig(cores=4), 16) == (4, 4)
    assert job_bounds(SlurmConfig(minimum_jobs=0, maximum_jobs=32), 16) == (0, 32)


def test_the_worker_environment_is_single_threaded_unless_set_and_quoted():
    lines = prologue(SlurmConfig(prologue=("module load x",), worker_env={"A": "it's"}))
    assert lines[0] == "module load x"
    assert "export OMP_NUM_THREADS=1" in lines and "export A='it'\"'\"'s'" in lines
    assert "export OMP_NUM_THREADS=4" in prologue(SlurmConfig(worker_env={"OMP_NUM_THREADS": "4"}))


def test_worker_jobs_get_the_local_clusters_quiet_dask_settings():
    """The environment a worker job exports, read the way a new Dask process reads it, sets
    every key of ``QUIET_DASK`` to its value (a misspelt variable would be ignored by Dask)."""
    import dask

    from coroboree.pipeline.backends.dask_settings import QUIET_DASK

    exported = dict(line.removeprefix("export ").split("=", 1) for line in prologue(SlurmConfig()))
    read = dask.config.collect_env({k: v for k, v in exported.items() if k.startswith("DASK_")})
    assert len(QUIET_DASK) == 4
    for key, value in QUIET_DASK.items():
        assert dask.config.get(key, config=read) == value, key


def test_empty_settings_are_left_to_dask_jobqueue():
    options = cluster_options(SlurmConfig())
    assert "queue" not in options and "account" not in options
    assert options["processes"] == options["cores"] == 1
    assert "host" not in options["scheduler_options"]


def test_the_job_script_says_what_the_config_asks(tmp_path):
    pytest.importorskip("dask_jobqueue")
    from dask_jobqueue import SLURMCluster

    s = SlurmConfig(
        queue="compute",
        account="lab42",
        cores=4,
        memory="8GB",
        walltime="02:00:00",
        job_extra_directives=("--qos=long",),
        python="/opt/venv/bin/python",
        scheduler_host="127.0.0.1",
        log_directory=str(tmp_path),
    )
    with SLURMCluster(**cluster_options(s)) as cluster:
        script = cluster.job_script()
    for line in (
        "#SBATCH -p compute",
        "#SBATCH -A lab42",
        "#SBATCH --cpus-per-task=4",
        "#SBATCH -t 02:00:00",
        "#SBATCH --qos=long",
        "#SBATCH -J coro-worker",
        "export OMP_NUM_THREADS=1",
    ):
        assert line in script, line
    assert "/opt/venv/bin/python -m distributed.cli.dask_worker tcp://127.0.0.1:" in script
    assert "--nworkers 4" in script and "--nthreads 1" in script


def _fake_sbatch(folder, stderr: str, code: int) -> None:
    exe = folder / "sbatch"
    exe.write_text(f"#!/bin/sh\necho '{stderr}' >&2\nexit {code}\n")
    exe.chmod(exe.stat().st_mode | stat.S_IEXEC)


def test_a_job_slurm_refuses_is_one_line_naming_slurms_reason(tmp_path, monkeypatch):
    _fake_sbatch(tmp_path, "sbatch: error: Invalid account or account/partition combination", 1)
    monkeypatch.setenv("PATH", f"{tmp_path}{os.pathsep}{os.environ['PATH']}")
    with pytest.raises(CoroError, match="Slurm refuses the worker job: sbatch: error: Invalid acc"):
        check_submission("#!/bin/bash\n")


def test_without_sbatch_the_command_says_so_and_runs_nothing(tmp_path, legacy_dir):
    pytest.importorskip("dask_jobqueue")
    config = tmp_path / "s.toml"
    config.write_text(
        f'name = "s"\n[robots]\nsource = "legacy"\nlegacy_path = "{legacy_dir}"\n'
        '[protocol]\nseconds = 20.0\n[runner]\nbackend = "slurm"\n'
    )
    store = tmp_path / "store"
    env_path = os.environ["PATH"]
    os.environ["PATH"] = str(tmp_path)  # no sbatch here
    try:
        r = coro("pairs", str(config), "--robots", "quad_00,quad_01", "--store", str(store))
    finally:
        os.environ["PATH"] = env_path
    assert r.returncode == 1
    assert r.stderr.strip().splitlines()[-1] == (
        "coro: error: the slurm backend needs Slurm's sbatch on PATH (run coro on a node that "
        "can submit jobs)"
    )
    ran = {p.name for p in (store / "jobs").iterdir()}
    assert ran <= {"legacy-robots", "legacy-pairs"}  # the study's data imported, nothing run


def test_runner_config_default_is_untouched_by_the_slurm_section():
    assert RunnerConfig().backend == "loky" and RunnerConfig().slurm == SlurmConfig()
