"""One Ctrl-C stops a sweep within seconds, on an install without psutil and without the
``pgrep`` command (loky's two ways of killing its workers), whether the signal reaches the whole
process group (a terminal's Ctrl-C) or the main process alone: exit 130, one line saying what
was kept and how to go on, no traceback; the same command then finishes the sweep.

About a minute on 2 cores: ``.venv/bin/pytest -m slow tests/slow/test_interrupt.py``.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time

import pytest

from tests.conftest import coro, done_count, short_sweep_config, wait_for_done

pytestmark = pytest.mark.slow

ROBOTS = "quad_00,quad_01,quad_02,quad_03,hex_00,hex_01,hex_02"
# the base install's view: no psutil to import, no pgrep on the PATH
WITHOUT_PSUTIL = (
    "import sys; sys.modules['psutil'] = None; "
    "from coroboree.cli.main import main; sys.argv[0] = 'coro'; main()"
)


@pytest.mark.parametrize("who", ["group", "main process"])
def test_one_ctrl_c_stops_the_sweep_and_says_how_to_go_on(legacy_dir, tmp_path, who):
    config = short_sweep_config(tmp_path / "c.toml", legacy_dir, "interrupt", seconds=10.0)
    store = tmp_path / "store"
    args = ["pairs", str(config), "--robots", ROBOTS, "--store", str(store)]
    empty = tmp_path / "bin"
    empty.mkdir()
    env = {**os.environ, "PATH": str(empty)}
    proc = subprocess.Popen(
        [sys.executable, "-c", WITHOUT_PSUTIL, *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,  # its own group, as a terminal's foreground job
    )
    wait_for_done(store, "pair", 2, proc, timeout=240)
    assert proc.poll() is None, proc.communicate()[1][-2000:]
    sent = time.time()
    if who == "group":
        os.killpg(proc.pid, signal.SIGINT)
    else:
        os.kill(proc.pid, signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail("still running 30 s after one Ctrl-C")
    took = time.time() - sent
    assert proc.returncode == 130, err[-2000:]
    assert took < 10, f"{took:.1f} s to stop"
    assert "Traceback" not in err and "psutil" not in err, err[-2000:]
    line = next(x for x in err.splitlines() if x.startswith("coro: interrupted: "))
    found = re.search(r"pairs Γ=10: (\d+) of (\d+) done", line)
    assert found and "run the same command again to continue" in line, line
    kept, total = done_count(store, "pair"), int(found.group(2))
    assert kept >= int(found.group(1)) >= 2  # what it said was kept is in the store
    again = coro(*args)
    assert again.returncode == 0, again.stderr[-2000:]
    assert done_count(store, "pair") == total
