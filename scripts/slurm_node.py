"""A single-node Slurm on 127.0.0.1 in a folder of its own: munged, slurmctld and slurmd.

For the slow tier's real-Slurm test and the scale benchmark, and for trying the slurm
backend on one machine. Needs the packages of ``scripts/install_slurm.sh`` and root (slurmd
starts each job as its user). Everything it writes (slurm.conf, the munge key, sockets,
state, logs) lives under the given folder; each daemon is its own process and is stopped
by its pid, never by name::

    python scripts/slurm_node.py start /tmp/slurm   # prints the SLURM_CONF to export
    python scripts/slurm_node.py stop /tmp/slurm

or, from Python, ``with slurm_node(folder) as node: ...`` (``node.env`` holds SLURM_CONF).
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

DAEMONS = ("munged", "slurmctld", "slurmd")


class SlurmUnavailable(RuntimeError):
    """Slurm cannot be started here (not installed, not root, or a daemon did not come up)."""


@dataclass(frozen=True)
class SlurmNode:
    """A running single-node Slurm: its folder, partition, CPUs and the client environment."""

    folder: Path
    partition: str
    cpus: int
    pids: dict[str, int]

    @property
    def conf(self) -> Path:
        return self.folder / "etc" / "slurm.conf"

    @property
    def env(self) -> dict[str, str]:
        """What a client command (sbatch, squeue, scancel) needs in its environment."""
        return {"SLURM_CONF": str(self.conf)}


def _which(name: str) -> str:
    found = shutil.which(name) or shutil.which(name, path="/usr/sbin:/usr/bin")
    if found is None:
        raise SlurmUnavailable(f"{name} is not installed (run scripts/install_slurm.sh)")
    return found


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _write_conf(folder: Path, cpus: int, memory_mb: int, partition: str) -> Path:
    host = socket.gethostname().split(".")[0]
    ctld, slurmd = _free_port(), _free_port()
    for sub in ("etc", "state", "spool", "log", "run", "munge"):
        (folder / sub).mkdir(parents=True, exist_ok=True)
    conf = folder / "etc" / "slurm.conf"
    conf.write_text(
        "\n".join(
            [
                "ClusterName=coro-local",
                f"SlurmctldHost={host}(127.0.0.1)",
                f"SlurmctldPort={ctld}",
                f"SlurmdPort={slurmd}",
                "SlurmUser=root",
                "SlurmdUser=root",
                "AuthType=auth/munge",
                "CredType=cred/munge",
                f"AuthInfo=socket={folder / 'munge' / 'munge.socket'}",
                f"StateSaveLocation={folder / 'state'}",
                f"SlurmdSpoolDir={folder / 'spool'}",
                f"SlurmctldPidFile={folder / 'run' / 'slurmctld.pid'}",
                f"SlurmdPidFile={folder / 'run' / 'slurmd.pid'}",
                f"SlurmctldLogFile={folder / 'log' / 'slurmctld.log'}",
                f"SlurmdLogFile={folder / 'log' / 'slurmd.log'}",
                "ProctrackType=proctrack/linuxproc",
                "TaskPlugin=task/none",
                "JobAcctGatherType=jobacct_gather/none",
                "AccountingStorageType=accounting_storage/none",
                "JobCompType=jobcomp/none",
                "MpiDefault=none",
                "SwitchType=switch/none",
                "SchedulerType=sched/backfill",
                "SelectType=select/cons_tres",
                "SelectTypeParameters=CR_Core_Memory",
                "ReturnToService=2",
                "SlurmdParameters=config_overrides",
                "SlurmctldTimeout=30",
                "SlurmdTimeout=30",
                "InactiveLimit=0",
                "KillWait=5",
                "MinJobAge=30",
                "SlurmctldDebug=info",
                "SlurmdDebug=info",
                f"NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory={memory_mb} "
                "State=UNKNOWN",
                f"PartitionName={partition} Nodes={host} Default=YES MaxTime=INFINITE "
                "State=UP OverSubscribe=NO",
                "",
            ]
        )
    )
    return conf


def _start(args: list[str], log: Path, env: dict[str, str]) -> subprocess.Popen:
    with log.open("ab") as out:
        return subprocess.Popen(
            args, stdout=out, stderr=subprocess.STDOUT, env=env, start_new_session=True
        )


def _wait(check, what: str, proc: subprocess.Popen, log: Path, timeout: float = 30.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if proc.poll() is not None:
            tail = log.read_text(errors="replace")[-600:] if log.exists() else ""
            raise SlurmUnavailable(f"{what} exited with {proc.returncode}: {tail.strip()}")
        if check():
            return
        time.sleep(0.3)
    raise SlurmUnavailable(f"{what} did not come up in {timeout:.0f} s")


def _node_idle(env: dict[str, str]) -> bool:
    out = subprocess.run(
        [_which("sinfo"), "-h", "-o", "%t"], env=env, capture_output=True, text=True
    )
    return out.returncode == 0 and out.stdout.strip().startswith(("idle", "mix", "alloc"))


def start(
    folder: Path, cpus: int | None = None, memory_mb: int = 4096, partition: str = "debug"
) -> SlurmNode:
    """Start munged, slurmctld and slurmd for a node of ``cpus`` CPUs; see the module docstring."""
    if os.geteuid() != 0:
        raise SlurmUnavailable("a local Slurm needs root (slurmd runs jobs as their user)")
    munged, ctld, slurmd = _which("munged"), _which("slurmctld"), _which("slurmd")
    folder = Path(folder).resolve()
    cpus = cpus or (os.cpu_count() or 2)
    conf = _write_conf(folder, cpus, memory_mb, partition)
    env = {**os.environ, "SLURM_CONF": str(conf)}
    m = folder / "munge"
    key = m / "munge.key"
    key.write_bytes(os.urandom(1024))
    key.chmod(0o600)
    for path in (folder, m):
        path.chmod(0o755)
    pids: dict[str, int] = {}
    procs: list[subprocess.Popen] = []
    try:
        args = [
            munged,
            "--foreground",
            "--force",
            f"--socket={m / 'munge.socket'}",
            f"--key-file={key}",
            f"--pid-file={m / 'munged.pid'}",
            f"--log-file={m / 'munged.log'}",
            f"--seed-file={m / 'munged.seed'}",
        ]
        procs.append(_start(args, folder / "log" / "munged.out", env))
        _wait(lambda: (m / "munge.socket").exists(), "munged", procs[-1], m / "munged.log")
        pids["munged"] = procs[-1].pid
        procs.append(_start([ctld, "-D", "-i", "-f", str(conf)], folder / "log" / "ctld.out", env))
        pids["slurmctld"] = procs[-1].pid
        ping = [_which("scontrol"), "ping"]
        _wait(
            lambda: "UP" in subprocess.run(ping, env=env, capture_output=True, text=True).stdout,
            "slurmctld",
            procs[-1],
            folder / "log" / "slurmctld.log",
        )
        procs.append(_start([slurmd, "-D", "-f", str(conf)], folder / "log" / "slurmd.out", env))
        pids["slurmd"] = procs[-1].pid
        _wait(lambda: _node_idle(env), "slurmd", procs[-1], folder / "log" / "slurmd.log", 60)
    except BaseException:
        for p in reversed(procs):
            _stop_pid(p.pid)
        raise
    (folder / "run" / "pids.json").write_text(json.dumps(pids))
    return SlurmNode(folder, partition, cpus, pids)


def _stop_pid(pid: int, grace: float = 10.0) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(pid, signal.SIGTERM)
    end = time.monotonic() + grace
    while time.monotonic() < end:
        try:
            done, _ = os.waitpid(pid, os.WNOHANG)
        except ChildProcessError:  # not our child: poll for it
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                return
            done = 0
        if done:
            return
        time.sleep(0.2)
    with contextlib.suppress(ProcessLookupError):
        os.killpg(pid, signal.SIGKILL)


def stop(folder: Path) -> None:
    """Stop the daemons that :func:`start` recorded in ``folder`` (by pid, slurmd first)."""
    record = Path(folder) / "run" / "pids.json"
    if not record.exists():
        return
    pids = json.loads(record.read_text())
    for name in reversed(DAEMONS):
        if name in pids:
            _stop_pid(int(pids[name]))
    record.unlink()


@contextlib.contextmanager
def slurm_node(folder: Path, cpus: int | None = None, memory_mb: int = 4096) -> Iterator[SlurmNode]:
    """A running single-node Slurm for the length of the ``with`` block."""
    node = start(folder, cpus, memory_mb)
    try:
        yield node
    finally:
        stop(node.folder)


def main(argv: list[str]) -> int:
    if len(argv) < 2 or argv[0] not in ("start", "stop"):
        print("usage: python scripts/slurm_node.py start|stop FOLDER [CPUS]", file=sys.stderr)
        return 2
    folder = Path(argv[1])
    if argv[0] == "stop":
        stop(folder)
        return 0
    try:
        node = start(folder, int(argv[2]) if len(argv) > 2 else None)
    except SlurmUnavailable as exc:
        print(f"slurm_node: {exc}", file=sys.stderr)
        return 1
    print(f"export SLURM_CONF={node.conf}   # partition {node.partition}, {node.cpus} CPUs")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
