"""A streamed run killed mid-way (SIGKILL, as a crash or an OOM kill would end
it): the script run in a subprocess until its partial folder records enough
points, then killed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time


def partials(folder) -> list[str]:
    """The partial folders of streamed runs in ``folder``."""
    return [n for n in os.listdir(folder) if n.endswith(".partial")]


def done(folder) -> int:
    """Points a partial folder in ``folder`` records as stored (0 if none yet)."""
    for name in partials(folder):
        try:
            with open(os.path.join(folder, name, "progress.json")) as fh:
                return json.load(fh)["done"]
        except (OSError, ValueError):
            return 0
    return 0


def kill_when_done(script, out, at_least: int, *, timeout: float = 120.0) -> None:
    """Run ``script out`` and SIGKILL it once ``at_least`` points are stored beside ``out``."""
    folder = os.path.dirname(os.fspath(out))
    proc = subprocess.Popen([sys.executable, os.fspath(script), os.fspath(out)])
    try:
        deadline = time.monotonic() + timeout
        while done(folder) < at_least:
            assert proc.poll() is None, "the run ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.02)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
