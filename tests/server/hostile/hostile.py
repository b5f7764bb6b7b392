"""Helpers of the hostile-client suite: a real `sphdrop serve` in a temporary directory, a
/health watcher that must see every probe answered within 1 s while an attack runs, and raw
socket tools for what no well-behaved client library sends.

A case is a pytest test that starts a service, runs its attack inside `with HealthWatch(svc):`
and asserts on what the attack saw; the watch's exit asserts that /health stayed under 1 s
throughout and that the process is still alive. See README.md next to this file.
"""
import os
import signal
import socket
import subprocess
import tempfile
import threading
import time

import requests

HEALTH_LIMIT_S = 1.0


def binary():
    path = os.environ.get("SPHDROP_BIN")
    if not path:
        raise RuntimeError("set SPHDROP_BIN to the sphdrop executable")
    return path


class Service:
    """`sphdrop serve` on 127.0.0.1 and a free port, with its own data directory."""

    def __init__(self, *args, tokens=None, workers=1):
        self.dir = tempfile.TemporaryDirectory(prefix="sphdrop-hostile-")
        self.data = os.path.join(self.dir.name, "data")
        port_file = os.path.join(self.dir.name, "port")
        cmd = [binary(), "serve", "--data", self.data, "--port", "0", "--port-file", port_file,
               "--workers", str(workers), "--threads-per-job", "1"]
        if tokens:
            token_file = os.path.join(self.dir.name, "tokens")
            with open(token_file, "w") as f:
                f.write("\n".join(tokens) + "\n")
            cmd += ["--token-file", token_file]
        cmd += list(args)
        self.log_path = os.path.join(self.dir.name, "serve.log")
        self.log = open(self.log_path, "w")
        env = dict(os.environ, OMP_NUM_THREADS="1")
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT, env=env)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError("sphdrop serve exited at start:\n" + self.log_tail())
            try:
                with open(port_file) as f:
                    text = f.read().strip()
                if text:
                    self.port = int(text)
                    break
            except (FileNotFoundError, ValueError):
                pass
            time.sleep(0.05)
        else:
            raise RuntimeError("sphdrop serve did not start:\n" + self.log_tail())
        self.base = f"http://127.0.0.1:{self.port}"
        self.headers = {"Authorization": f"Bearer {tokens[0]}"} if tokens else {}

    def url(self, path):
        return self.base + path

    def get(self, path, **kw):
        kw.setdefault("timeout", 10)
        return requests.get(self.url(path), headers={**self.headers, **kw.pop("headers", {})}, **kw)

    def post_json(self, path, doc, **kw):
        kw.setdefault("timeout", 10)
        return requests.post(self.url(path), json=doc, headers={**self.headers, **kw.pop("headers", {})}, **kw)

    def submit(self, inputs, **kw):
        r = self.post_json("/processes/sph-drop/execution", {"inputs": inputs}, **kw)
        assert r.status_code == 201, r.text
        return r.json()["jobID"]

    def wait_status(self, job, wanted, seconds=60):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            s = self.get("/jobs/" + job).json()
            if s["status"] in wanted:
                return s
            time.sleep(0.1)
        raise AssertionError(f"job {job} not {wanted} after {seconds} s: {s}")

    def alive(self):
        return self.proc.poll() is None

    def rss_kib(self):
        with open(f"/proc/{self.proc.pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        raise RuntimeError("no VmRSS")

    def log_tail(self, lines=40):
        self.log.flush()
        with open(self.log_path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        self.dir.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()


class HealthWatch:
    """Probes GET /health on a fresh connection every `every` seconds while the block runs.
    On exit it asserts that every probe was answered 200 (or, with allow_busy, 503 with
    Retry-After: the connection cap at work) within HEALTH_LIMIT_S and that the server lives."""

    def __init__(self, svc, every=0.2, allow_busy=False, label=None):
        self.svc, self.every, self.allow_busy, self.label = svc, every, allow_busy, label
        self.latencies, self.failures = [], []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _probe(self):
        t0 = time.monotonic()
        try:
            r = requests.get(self.svc.url("/health"), timeout=HEALTH_LIMIT_S + 0.5,
                             headers={"Connection": "close"})
            dt = time.monotonic() - t0
            ok = r.status_code == 200 or (self.allow_busy and r.status_code == 503
                                          and "Retry-After" in r.headers)
            if not ok:
                self.failures.append(f"status {r.status_code} after {dt:.3f} s")
            elif dt > HEALTH_LIMIT_S:
                self.failures.append(f"answered after {dt:.3f} s")
            self.latencies.append(dt)
        except requests.RequestException as e:
            self.failures.append(f"no answer within {HEALTH_LIMIT_S + 0.5} s: {type(e).__name__}")
            self.latencies.append(time.monotonic() - t0)

    def _run(self):
        while not self._stop.is_set():
            self._probe()
            self._stop.wait(self.every)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, exc_type, exc, tb):
        self._stop.set()
        self._thread.join()
        self._probe()  # and once more after the attack
        if self.label:
            print(f"{self.label}: /health {self.summary()}, {len(self.failures)} failed")
        if exc_type is None:
            assert self.svc.alive(), "the server died:\n" + self.svc.log_tail()
            assert not self.failures, (f"/health failed {len(self.failures)} of "
                                       f"{len(self.latencies)} probes: {self.failures[:5]}")
        return False

    def summary(self):
        lat = sorted(self.latencies)
        if not lat:
            return "no probes"
        return (f"{len(lat)} probes, median {1000 * lat[len(lat) // 2]:.1f} ms, "
                f"max {1000 * lat[-1]:.1f} ms")


def connect(svc, timeout=5):
    s = socket.create_connection(("127.0.0.1", svc.port), timeout=timeout)
    s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    return s


def read_response(sock, timeout=5):
    """Reads one response (head and Content-Length body) or until the peer closes; returns
    (status or None, head text, body bytes)."""
    sock.settimeout(timeout)
    data = b""
    try:
        while b"\r\n\r\n" not in data:
            chunk = sock.recv(65536)
            if not chunk:
                break
            data += chunk
        head, _, body = data.partition(b"\r\n\r\n")
        length = 0
        for line in head.split(b"\r\n")[1:]:
            k, _, v = line.partition(b":")
            if k.strip().lower() == b"content-length":
                length = int(v.strip())
        while len(body) < length:
            chunk = sock.recv(65536)
            if not chunk:
                break
            body += chunk
    except (socket.timeout, ConnectionError):
        head, body = data.partition(b"\r\n\r\n")[0], b""
    text = head.decode("latin-1")
    status = int(text.split(" ")[1]) if text.startswith("HTTP/1.") else None
    return status, text, body


def header(head_text, name):
    for line in head_text.split("\r\n")[1:]:
        k, _, v = line.partition(":")
        if k.strip().lower() == name.lower():
            return v.strip()
    return None
