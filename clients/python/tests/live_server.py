"""A real `sphdrop serve` for tests (the client's and the browser test): started on a free port
with a fresh data directory (SPHDROP_BIN names the executable; default: the build tree's)."""

import os
import pathlib
import signal
import subprocess
import time

import requests

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_BIN = HERE.parents[2] / "build" / "app" / "sphdrop"


def tiny_run(steps=200, lattice=8):
    """A run of a fraction of a second with frames (so also a movie) and snapshots."""
    return {"initial": {"lattice": [lattice, lattice]},
            "time": {"steps": steps},
            "output": {"energy_every": 10, "snapshot_every": 100, "frame_every": 50,
                       "checkpoint_every": 0, "frame": {"width": 96, "height": 96}}}


def long_run(steps=2_000_000, lattice=20):
    """A run that lasts until it is cancelled, writing only its energy log (so that its
    estimated outputs stay within the service's max_job_bytes)."""
    return {"initial": {"lattice": [lattice, lattice]},
            "time": {"steps": steps},
            "output": {"energy_every": 1000, "snapshot_every": 0, "frames": False,
                       "checkpoint_every": 0}}


class Server:
    def __init__(self, tmp, token=None, extra=()):
        binary = os.environ.get("SPHDROP_BIN", str(DEFAULT_BIN))
        self.data = tmp / "data"
        port_file = tmp / "port"
        args = [binary, "serve", "--data", str(self.data), "--port", "0", "--port-file", str(port_file),
                "--workers", "1", "--threads-per-job", "1", *extra]
        if token:
            (tmp / "tokens").write_text("# test\n" + token + "\n")
            args += ["--token-file", str(tmp / "tokens")]
        self.log = open(tmp / "serve.log", "wb")
        self.process = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 30
        while not (port_file.exists() and port_file.read_text().strip()):
            if self.process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("sphdrop serve did not start; see %s" % (tmp / "serve.log"))
            time.sleep(0.05)
        self.url = "http://127.0.0.1:%s" % port_file.read_text().strip()
        while requests.get(self.url + "/health", timeout=5).status_code != 200:
            time.sleep(0.05)

    def stop(self):
        self.process.send_signal(signal.SIGTERM)
        try:
            self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.log.close()
