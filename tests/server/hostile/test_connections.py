"""Issue 9, #2 (slow and idle sockets), #3 (unbounded headers), #9 (keep-alive latency) and the
connection cap: the server keeps answering /health within 1 s throughout."""
import select
import socket
import statistics
import threading
import time

import requests

from hostile import HealthWatch, Service, connect, header, read_response


class SocketHerd:
    """`count` connections kept open by one thread for `seconds`: each sends `line` every
    `every` seconds after a request line (slow), or nothing (idle); a connection the server
    closes is opened again at once (a reconnecting client)."""

    def __init__(self, svc, count, seconds, every=None, line=b"X-Slow: 1\r\n"):
        self.svc, self.count, self.seconds, self.every, self.line = svc, count, seconds, every, line
        self.reconnects = 0
        self.refusals = {}
        self.thread = threading.Thread(target=self.run, daemon=True)

    def open_one(self):
        s = socket.socket()
        s.setblocking(False)
        s.connect_ex(("127.0.0.1", self.svc.port))
        if self.every is not None:
            try:
                s.send(b"GET /health HTTP/1.1\r\nHost: x\r\n")
            except BlockingIOError:
                pass
        return s

    def run(self):
        socks = [self.open_one() for _ in range(self.count)]
        end = time.monotonic() + self.seconds
        next_send = time.monotonic() + (self.every or 0)
        while time.monotonic() < end:
            readable, _, _ = select.select(socks, [], [], 0.05)
            for s in readable:
                try:
                    data = s.recv(4096)
                except (BlockingIOError, ConnectionError):
                    data = b""
                if data.startswith(b"HTTP/1.1 "):
                    code = data[9:12].decode()
                    self.refusals[code] = self.refusals.get(code, 0) + 1
                if not data or data.startswith(b"HTTP/"):
                    socks.remove(s)
                    s.close()
                    socks.append(self.open_one())
                    self.reconnects += 1
            if self.every is not None and time.monotonic() >= next_send:
                for s in socks:
                    try:
                        s.send(self.line)
                    except (BlockingIOError, ConnectionError):
                        pass
                next_send += self.every
        for s in socks:
            s.close()

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.thread.join()
        return False


def test_200_slow_sockets_do_not_silence_the_server():
    # one header line every 3 s, for longer than the head deadline; refused ones reconnect
    with Service() as svc, HealthWatch(svc, label="slow sockets (200, 14 s)"), \
            SocketHerd(svc, 200, 14, every=3.0) as herd:
        time.sleep(14)
    print(f"slow sockets: {herd.reconnects} reconnects, answers {herd.refusals}")
    assert herd.refusals.get("408", 0) >= 150  # the head deadline closed them


def test_200_idle_reconnecting_sockets_do_not_delay_others():
    with Service() as svc, HealthWatch(svc, label="idle sockets (200, 12 s)"), \
            SocketHerd(svc, 200, 12) as herd:
        time.sleep(12)
    print(f"idle sockets: {herd.reconnects} reconnects")
    assert herd.reconnects >= 150  # the idle timeout closed them


def test_a_million_header_lines_are_refused_without_resident_growth():
    with Service() as svc, HealthWatch(svc):
        for _ in range(20):  # warm up the allocator and the thread pool
            svc.get("/health")
        before = svc.rss_kib()
        flood = b"".join(b"X-%07d: y\r\n" % i for i in range(1_000_000))  # 10^6 lines, 14 MB
        s = connect(svc, timeout=10)
        sent = 0
        try:
            s.sendall(b"GET /health HTTP/1.1\r\nHost: x\r\n")
            for at in range(0, len(flood), 1 << 20):
                s.sendall(flood[at:at + (1 << 20)])
                sent = at + (1 << 20)
        except (BrokenPipeError, ConnectionResetError):
            pass
        status, head, body = read_response(s)
        s.close()
        after = svc.rss_kib()
        print(f"header flood: {min(sent, len(flood)) / 1e6:.1f} MB of {len(flood) / 1e6:.1f} MB sent "
              f"before the server closed; answer {status}; resident {before} -> {after} KiB")
        assert status in (400, 431)
        assert after - before < 16 * 1024, f"resident memory grew by {(after - before) / 1024:.1f} MiB"


def test_too_many_header_fields_get_431_with_a_problem():
    with Service() as svc, HealthWatch(svc):
        s = connect(svc)
        s.sendall(b"GET /health HTTP/1.1\r\nHost: x\r\n" + b"".join(b"X-%d: y\r\n" % i for i in range(150)) + b"\r\n")
        status, head, body = read_response(s)
        assert status == 431
        assert header(head, "Content-Type") == "application/problem+json"
        assert b"header fields" in body
        # one huge header line: 431 as well, not an unbounded buffer
        s = connect(svc)
        s.sendall(b"GET /health HTTP/1.1\r\nHost: x\r\nX-Big: " + b"a" * 200_000 + b"\r\n\r\n")
        status, _, _ = read_response(s)
        assert status == 431


def test_keep_alive_responses_are_not_delayed_by_nagle():
    with Service() as svc, HealthWatch(svc):
        session = requests.Session()
        for _ in range(5):
            session.get(svc.url("/health"))
        latencies = []
        for _ in range(200):
            t0 = time.perf_counter()
            r = session.get(svc.url("/health"))
            latencies.append(time.perf_counter() - t0)
            assert r.status_code == 200
        median = statistics.median(latencies)
        print(f"keep-alive: requests.Session median {1000 * median:.2f} ms, "
              f"p90 {1000 * sorted(latencies)[180]:.2f} ms over 200 requests on one connection")
        assert median < 0.010  # Nagle + delayed ACK gave 40 ms


def test_beyond_the_connection_cap_new_connections_get_503_at_once():
    with Service("--http-threads", "16") as svc:
        idle = [connect(svc) for _ in range(16)]  # hold every connection thread
        time.sleep(0.3)
        t0 = time.monotonic()
        s = connect(svc)
        s.sendall(b"GET /health HTTP/1.1\r\nHost: x\r\n\r\n")
        status, head, body = read_response(s, timeout=3)
        elapsed = time.monotonic() - t0
        assert status == 503, head
        assert header(head, "Retry-After") is not None
        assert elapsed < 1.0
        for c in idle:
            c.close()
        time.sleep(0.5)
        with HealthWatch(svc):  # capacity comes back
            time.sleep(1)


def test_a_slow_body_is_ended_by_the_request_deadline():
    with Service("--request-timeout", "3") as svc, HealthWatch(svc):
        s = connect(svc, timeout=10)
        body = b'{"inputs": {}}' + b" " * 986
        s.sendall(b"POST /processes/sph-drop/execution HTTP/1.1\r\nHost: x\r\n"
                  b"Content-Type: application/json\r\nContent-Length: %d\r\n\r\n" % len(body))
        t0 = time.monotonic()
        status = None
        for i in range(len(body)):
            try:
                s.send(body[i:i + 1])
            except (BrokenPipeError, ConnectionResetError):
                break
            r, _, _ = select.select([s], [], [], 0.25)
            if r:
                status, head, _ = read_response(s)
                break
        elapsed = time.monotonic() - t0
        assert status == 408
        assert 2.5 < elapsed < 6
