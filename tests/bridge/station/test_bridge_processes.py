"""The bridge as an operator runs it: liftgym_twin and liftgym_bridge as processes, a config
file, the operator console on stdin, and the Python client on the socket.

Run by ctest as `bridge_processes` (the binaries and the package from the build tree):

    LIFTGYM_TWIN_BIN=build/bridge/twin/liftgym_twin \
    LIFTGYM_BRIDGE_BIN=build/bridge/station/liftgym_bridge PYTHONPATH=build/python \
        /usr/bin/python3 tests/bridge/station/test_bridge_processes.py -v
"""

from __future__ import annotations

import json
import math
import os
import queue
import re
import signal
import subprocess
import tempfile
import threading
import time
import unittest
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

import liftgym

REPO_ROOT = Path(__file__).resolve().parents[3]
EXAMPLE_CONFIG = REPO_ROOT / "bridge" / "cell" / "tactile_cell.example.json"
START_TIMEOUT_S = 30.0
# object01 (400 x 38 x 60 mm) at seed 3, as the twin places it: probed on its +y face.
OBJECT = "object01"
SEED = 3
HALF_WIDTH_M = 0.019


def binary(variable: str) -> str:
    path = os.environ.get(variable, "")
    if not path or not os.access(path, os.X_OK):
        raise unittest.SkipTest(f"{variable} does not name a built binary (run through ctest)")
    return path


class Process:
    """A child process whose stdout lines are read on a thread, and whose stdin takes lines."""

    def __init__(self, args: List[str]) -> None:
        self.args = args
        self.proc = subprocess.Popen(
            args, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1
        )
        self.lines: "queue.Queue[str]" = queue.Queue()
        self.seen: List[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.put(line.rstrip("\n"))

    def wait_for(self, pattern: str, timeout: float = START_TIMEOUT_S) -> re.Match:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                break
            self.seen.append(line)
            match = re.search(pattern, line)
            if match:
                return match
        raise AssertionError(f"{self.args[0]} printed no line matching {pattern!r}; it printed {self.seen}")

    def send(self, line: str) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()

    def stop(self, sig: Optional[int] = None, timeout: float = 20.0) -> int:
        if self.proc.poll() is None and sig is not None:
            self.proc.send_signal(sig)
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            raise AssertionError(f"{self.args[0]} did not exit within {timeout} s")


def probe_action(start, direction, travel: float, speed: float) -> Dict[str, np.ndarray]:
    return {
        "primitive": 0,
        "probe": np.array([*start, *direction, travel, speed], dtype=np.float64),
        "slide": np.array([0, 0, 1, 0.01, 0.02], dtype=np.float64),
        "lift": np.array([0.75, 0.0, 0.0, 0.03, 0.02, 4.0, 0.03], dtype=np.float64),
    }


class BridgeProcessesTest(unittest.TestCase):
    def setUp(self) -> None:
        twin_bin = binary("LIFTGYM_TWIN_BIN")
        bridge_bin = binary("LIFTGYM_BRIDGE_BIN")
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        # The twin in real time: the robot-side watchdog counts simulated time.
        self.twin = Process([twin_bin, "--object", OBJECT, "--seed", str(SEED), "--time-scale", "1"])
        self.addCleanup(self._stop_quietly, self.twin)
        ports: Dict[str, int] = {}
        while True:
            m = self.twin.wait_for(r"^(rtde|dashboard|modbus|optoforce-[abc]) \S+:(\d+)$|^ready$")
            if m.group(0) == "ready":
                break
            ports[m.group(1)] = int(m.group(2))
        self.assertEqual(len(ports), 6, self.twin.seen)

        config = json.loads(EXAMPLE_CONFIG.read_text())
        self.log_path = Path(self.tmp.name) / "safety.jsonl"
        config["log_path"] = str(self.log_path)
        config["robot"].update(host="127.0.0.1", rtde_port=ports["rtde"], dashboard_port=ports["dashboard"],
                               play_program_on_connect=True)
        config["gripper"].update(host="127.0.0.1", port=ports["modbus"])
        config["optoforce"]["filter_hz"] = 0
        for finger in "ABC":
            config["optoforce"][finger] = {"host": "127.0.0.1", "port": ports["optoforce-" + finger.lower()]}
        # Between client calls the keepalive holds the arm; it must start well inside the
        # robot-side watchdog's 100 ms on a loaded machine.
        config["safety"]["step_watchdog_s"] = 0.025
        config_path = Path(self.tmp.name) / "cell.json"
        config_path.write_text(json.dumps(config))

        self.bridge = Process([bridge_bin, "--config", str(config_path), "--bind", "tcp://127.0.0.1:*"])
        self.addCleanup(self._stop_quietly, self.bridge)
        self.bridge.wait_for(r"^connected to the cell$")
        self.endpoint = self.bridge.wait_for(r"^listening on (tcp://\S+)$").group(1)

    @staticmethod
    def _stop_quietly(process: Process) -> None:
        if process.proc.poll() is None:
            process.proc.kill()
            process.proc.wait()

    def twin_truth(self) -> Dict[str, List[float]]:
        self.twin.send("truth")
        line = self.twin.wait_for(r"^ok object=").string
        return {k: [float(x) for x in v.split(",")] for k, v in re.findall(r"(\w+)=([-\d.,]+)", line)}

    def test_operator_wait_then_a_probe_finds_the_face_where_the_twin_has_it(self) -> None:
        with liftgym.Client(self.endpoint, timeout=60.0) as client:
            self.assertEqual(client.server_info.backend, "hardware")
            env = client.make("TactileProbe-v0", seed=SEED)
            # The first reset moves home and then waits for the operator: a status, not a timeout.
            with self.assertRaises(liftgym.UnavailableError) as wait:
                env.reset(options={"object": OBJECT})
            self.assertIn("waiting for the operator", str(wait.exception))
            self.bridge.wait_for(r"^operator: place " + OBJECT)
            self.bridge.send("ready tester")
            self.bridge.wait_for(r"^ok")
            obs, info = env.reset(options={"object": OBJECT})
            self.assertFalse(info["ground_truth"]["available"])

            truth = self.twin_truth()
            x0, y0, _ = truth["position"]
            theta = truth["theta"][0]
            # A probe along -y at the object's middle, 2 cm above the table, from 5 cm outside.
            x = x0
            face_y = y0 + HALF_WIDTH_M / math.cos(theta)
            start = [x, face_y + 0.05, 0.02]
            obs, _, terminated, truncated, info = env.step(probe_action(start, [0, -1, 0], 0.08, 0.02))
            self.assertEqual(int(obs["outcome"]), 0, f"no contact: {info}")
            point = np.asarray(obs["point"], dtype=np.float64)
            # The dome's vertex met the face within a millimetre of where the twin has it (the
            # bisection's resolution on object01 is 6 mm).
            self.assertAlmostEqual(point[1], face_y, delta=1e-3)
            self.assertAlmostEqual(point[0], x, delta=1e-3)
            env.close()

        # The safety log recorded the session: commands received and applied, with the client.
        events = [json.loads(line) for line in self.log_path.read_text().splitlines() if line.strip()]
        kinds = {e.get("event") for e in events}
        self.assertTrue({"command_received", "command_applied"} <= kinds, kinds)
        # Who sent them: the session the server saw (peer and client name).
        senders = {e.get("client", "") for e in events if e.get("event") == "command_received"}
        self.assertTrue(any(senders), senders)
        self.assertTrue(any(e.get("event") == "note" and "zeroed" in e.get("message", "") for e in events))

        # Both stop cleanly: the bridge on SIGTERM, the twin on its console's quit.
        self.assertEqual(self.bridge.stop(signal.SIGTERM), 0, self.bridge.seen)
        self.twin.send("quit")
        self.assertEqual(self.twin.stop(), 0, self.twin.seen)


if __name__ == "__main__":
    unittest.main()
