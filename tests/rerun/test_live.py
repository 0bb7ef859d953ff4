"""Streams runs to a live Rerun gRPC server (the `rerun` CLI of rerun-sdk==0.36.3, started
headless with `--save`, so what it received can be read back) from `hddas simulate
--rerun-connect` and from `hddas serve --rerun-viewer` + `POST /api/rerun/send`; and
downloads `GET /api/run.rrd` for a single run and an A/B pair.

Needs the same binary as test_recording.py (`cargo build -p hddas --features rerun`).
"""

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import unittest
import urllib.error
import urllib.parse
import urllib.request
import warnings
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
BINARY = Path(os.environ.get("HDDAS_BIN", REPO / "target" / "debug" / "hddas"))
SHORT = {"duration_s": "1", "transient_s": "0.5"}
# Only turns a hang into a failure; nothing here is a timing assertion.
WAIT_S = 60

# The viewer's --save stream is still open while it is read, so it has no footer yet.
warnings.filterwarnings("ignore", message="RRD file has no footer")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rows_per_entity(path):
    """Temporal rows per entity path, over every recording in the file."""
    from rerun.experimental import RrdReader

    reader = RrdReader(path)
    counts = Counter()
    for store in reader.recordings():
        for chunk in reader.stream(store=store).to_chunks():
            if not chunk.is_static:
                counts[chunk.entity_path] += chunk.num_rows
    return counts


def wait_for_port(port, proc):
    deadline = time.monotonic() + WAIT_S
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"process exited with {proc.returncode}")
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.1)
    raise TimeoutError(f"nothing listens on {port}")


def end_group(proc):
    """SIGTERM to the process group `proc` leads, then SIGKILL to what is left of it."""
    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        pass
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        pass
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


class LiveViewer(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not BINARY.exists():
            raise unittest.SkipTest(f"{BINARY} missing: run `cargo build -p hddas --features rerun` first")
        if shutil.which("rerun") is None:
            raise unittest.SkipTest("the `rerun` CLI (pip install rerun-sdk==0.36.3) is not on PATH")
        cls.tmp = tempfile.TemporaryDirectory()
        cls.saved = os.path.join(cls.tmp.name, "received.rrd")
        cls.viewer_port = free_port()
        cls.viewer = subprocess.Popen(
            ["rerun", "--port", str(cls.viewer_port), "--save", cls.saved],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            # Its own process group: `rerun` is a wrapper whose viewer child must end with it.
            start_new_session=True,
        )
        wait_for_port(cls.viewer_port, cls.viewer)
        cls.server = subprocess.Popen(
            [str(BINARY), "serve", "--port", "0", "--rerun-viewer", f"127.0.0.1:{cls.viewer_port}"],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
            start_new_session=True,
        )
        line = cls.server.stdout.readline()
        match = re.search(r"http://([\d.]+:\d+)/", line)
        if not match:
            cls.tearDownClass()
            raise RuntimeError(f"unexpected first line from hddas serve: {line!r}")
        cls.base = f"http://{match.group(1)}"

    @classmethod
    def tearDownClass(cls):
        # Each child leads its own process group; ending the group ends what it started too
        # (the `rerun` wrapper's viewer), so the suite leaves no process behind.
        for proc in (getattr(cls, "server", None), getattr(cls, "viewer", None)):
            if proc:
                end_group(proc)
        if getattr(cls, "server", None):
            cls.server.stdout.close()
        cls.tmp.cleanup()

    def request(self, path, method="GET"):
        req = urllib.request.Request(self.base + path, method=method)
        try:
            with urllib.request.urlopen(req, timeout=WAIT_S) as res:
                return res.status, res.headers, res.read()
        except urllib.error.HTTPError as e:
            return e.code, e.headers, e.read()

    def received_rows(self):
        # The server writes what it receives as it arrives; give it a moment to reach disk.
        deadline = time.monotonic() + WAIT_S
        while time.monotonic() < deadline:
            if os.path.exists(self.saved):
                try:
                    return rows_per_entity(self.saved)
                except Exception:  # a partly written last message
                    pass
            time.sleep(0.2)
        self.fail("the viewer saved nothing")

    def test_1_cli_streams_to_the_viewer(self):
        out = subprocess.run(
            [str(BINARY), "simulate", "--duration-s", "1", "--set", "transient_s=0.5", "--json",
             "--rerun-connect", f"127.0.0.1:{self.viewer_port}"],
            check=True, capture_output=True, text=True, timeout=WAIT_S,
        )
        samples = json.loads(out.stdout)["samples"]
        self.assertEqual(samples, 1000)
        time.sleep(1)
        self.assertEqual(self.received_rows()["/vehicle/sprung/accel"], samples)

    def test_2_page_send_streams_an_ab_pair(self):
        b = urllib.parse.urlencode({**SHORT, "damping_ns_per_m": "3600"})
        query = urllib.parse.urlencode({**SHORT, "vs": b})
        status, _, body = self.request(f"/api/rerun/send?{query}", method="POST")
        self.assertEqual(status, 200, body)
        reply = json.loads(body)
        self.assertTrue(reply["sent"])
        self.assertIn(f":{self.viewer_port}/proxy", reply["viewer"])
        self.assertIn("c = 3600 N·s/m", reply["recording"])
        time.sleep(1)
        rows = self.received_rows()
        self.assertEqual(rows["/a/vehicle/sprung/accel"], 1000)
        self.assertEqual(rows["/b/vehicle/sprung/accel"], 1000)

    def test_3_rrd_download_single_and_pair(self):
        status, headers, body = self.request("/api/run.rrd?" + urllib.parse.urlencode(SHORT))
        self.assertEqual(status, 200, body[:200])
        self.assertEqual(headers["Content-Type"], "application/octet-stream")
        self.assertRegex(headers["Content-Disposition"], r'attachment; filename="hddas_[\w.-]+\.rrd"')
        self.assertEqual(body[:4], b"RRF2")
        single = os.path.join(self.tmp.name, "single.rrd")
        Path(single).write_bytes(body)
        self.assertEqual(rows_per_entity(single)["/vehicle/sprung/accel"], 1000)

        b = urllib.parse.urlencode({**SHORT, "seed": "7"})
        status, headers, body = self.request("/api/run.rrd?" + urllib.parse.urlencode({**SHORT, "vs": b}))
        self.assertEqual(status, 200, body[:200])
        self.assertIn("_vs_", headers["Content-Disposition"])
        pair = os.path.join(self.tmp.name, "pair.rrd")
        Path(pair).write_bytes(body)
        rows = rows_per_entity(pair)
        self.assertEqual(rows["/a/tire/fx"], 1000)
        self.assertEqual(rows["/b/tire/fx"], 1000)
        self.assertNotIn("/tire/fx", rows)

    def test_4_bad_run_b_is_refused_by_name(self):
        status, _, body = self.request("/api/run.rrd?vs=" + urllib.parse.quote("damping_ns_per_m=-1"))
        self.assertEqual(status, 400)
        self.assertEqual(json.loads(body)["error"]["field"], "vs.damping_ns_per_m")


if __name__ == "__main__":
    unittest.main()
