"""The simulator dies with the host, however the host ends: SIGTERM is handled as Ctrl-C is
(the lines received are saved, the simulator stopped), and after SIGKILL the simulator
gets its parent-death signal. The host runs as its own process here, rendering through a
simulator paced to 19200 baud, and is signalled once the simulator has sent some lines
(its bytes written, from /proc: a count, not a time)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = [pytest.mark.timeout(120),
              pytest.mark.skipif(not Path("/proc/self/io").exists(),
                                 reason="needs Linux /proc to find the simulator")]


def simulators(pid: int) -> list[int]:
    """The fixray-sim processes `pid` started (not the make that builds it first)."""
    kids = []
    try:
        for task in Path(f"/proc/{pid}/task").iterdir():
            kids += [int(k) for k in (task / "children").read_text().split()]
        return [k for k in kids if Path(f"/proc/{k}/cmdline").read_bytes()
                .split(b"\0")[0].endswith(b"/fixray-sim")]
    except FileNotFoundError:   # a process that just ended
        return []


def bytes_written(pid: int) -> int:
    for line in Path(f"/proc/{pid}/io").read_text().splitlines():
        if line.startswith("wchar:"):
            return int(line.split()[1])
    return 0


def alive(pid: int) -> bool:
    """Running, not a zombie waiting for a reaper."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


def wait_for(cond, what: str, bound: float = 30.0):
    """Polls `cond` until it holds; `bound` is a safety net against a hang, not a
    measurement (the tests assert what happened, not how fast)."""
    end = time.monotonic() + bound
    while not cond():
        assert time.monotonic() < end, f"never: {what}"
        time.sleep(0.02)


def start_host(tmp_path):
    out = tmp_path / "demo.png"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    host = subprocess.Popen([sys.executable, "-m", "fixray", "render", "demo", "-o", str(out),
                             "--device", "sim", "--baud", "19200"],
                            stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True,
                            env=env)
    sims = []
    wait_for(lambda: bool(sims.extend(simulators(host.pid)) or sims) or host.poll() is not None,
             "the host started the simulator")
    assert host.poll() is None, host.stderr.read()
    sim = sims[0]
    # mid-render: a few lines' worth of bytes (the scene and HELLO are ~200)
    wait_for(lambda: bytes_written(sim) > 5000, "the simulator sent lines")
    return host, sim, out


@pytest.mark.parametrize("signum, said", [(signal.SIGTERM, "terminated"),
                                           (signal.SIGINT, "interrupted")])
def test_sigterm_and_ctrl_c_save_the_lines_and_stop_the_simulator(tmp_path, signum, said):
    host, sim, out = start_host(tmp_path)
    host.send_signal(signum)
    rc = host.wait(timeout=60)
    err = host.stderr.read().strip()
    host.stderr.close()
    assert rc == 128 + signum   # 143, 130
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    assert err.startswith(f"fixray: {said}; ") and "lines saved to" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.partial.png"]
    wait_for(lambda: not alive(sim), "the simulator ended")


def test_sigkill_of_the_host_leaves_no_simulator(tmp_path):
    host, sim, out = start_host(tmp_path)
    host.kill()
    host.wait(timeout=60)
    host.stderr.close()
    wait_for(lambda: not alive(sim), "the simulator ended after its parent's death")
    # nothing was finished, so nothing is under the output's name (not even a temp file)
    assert list(tmp_path.iterdir()) == []


def test_emulators_started_by_the_host_die_with_it():
    """QEMU and simavr cannot be changed to watch their parent: project.start_device
    gives every device process a parent-death signal before exec. A stand-in program
    (sleep) shows it for any of them."""
    code = ("import sys, time; from fixray.devices import build as project; "
            "p = project.start_device(['sleep', '100']); print(p.pid, flush=True); "
            "time.sleep(100)")
    host = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    child = int(host.stdout.readline())
    assert alive(child)
    host.kill()
    host.wait(timeout=60)
    host.stdout.close()
    wait_for(lambda: not alive(child), "the device process ended with its parent")
