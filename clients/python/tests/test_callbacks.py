"""Callbacks (OGC `subscriber`) with a receiver on loopback: the status document POSTed to
inProgressUri while a job runs, to successUri or failedUri when it ends; retries with back-off
when the receiver fails; refused URLs (scheme, host not allowed) named by pointer; an operator
allow-list (--callback-allow)."""

import http.server
import json
import threading
import time

import pytest

from live_server import Server, tiny_run, long_run
from sphdrop_client import ApiError, Client


class Receiver:
    """An HTTP server on 127.0.0.1 recording every POST; `fail_first` answers 500 first."""

    def __init__(self, host="127.0.0.1", fail_first=0):
        self.posts = []
        self.fail_first = fail_first
        receiver = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_POST(self):
                body = self.rfile.read(int(self.headers.get("Content-Length", 0)))
                receiver.posts.append((time.monotonic(), self.path, self.headers.get("Content-Type"), body))
                failing = len(receiver.posts) <= receiver.fail_first
                self.send_response(500 if failing else 204)
                self.end_headers()

            def log_message(self, *args):
                pass

        self.httpd = http.server.ThreadingHTTPServer((host, 0), Handler)
        self.url = "http://%s:%d" % (host, self.httpd.server_address[1])
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()

    def wait(self, count, timeout=60):
        deadline = time.monotonic() + timeout
        while len(self.posts) < count:
            assert time.monotonic() < deadline, "only %d of %d callbacks arrived: %s" % (
                len(self.posts), count, [p[1] for p in self.posts])
            time.sleep(0.05)
        return self.posts

    def bodies(self, path):
        return [json.loads(p[3]) for p in self.posts if p[1] == path]

    def close(self):
        self.httpd.shutdown()


def test_progress_and_success_are_posted(server):
    rx = Receiver()
    try:
        # long enough (about a second here) for the notifier's 250 ms polls to see it running
        run = tiny_run(steps=20000, lattice=12)
        run["output"].update({"frame_every": 2000, "snapshot_every": 10000, "energy_every": 100})
        job = Client(server.url).submit(run, subscriber={
            "successUri": rx.url + "/done?token=abc", "inProgressUri": rx.url + "/progress",
            "failedUri": rx.url + "/failed"})
        job.wait(poll=0.1)
        rx.wait(1 + 1)  # at least one progress notice and the success
        time.sleep(1.0)  # nothing else should follow
        done = rx.bodies("/done?token=abc")
        assert len(done) == 1 and done[0]["jobID"] == job.id and done[0]["status"] == "successful"
        assert done[0]["links"][0]["href"].startswith(server.url + "/jobs/" + job.id)
        progress = rx.bodies("/progress")
        assert progress and all(p["status"] == "running" for p in progress)
        assert [p["progress"] for p in progress] == sorted(p["progress"] for p in progress)
        assert not rx.bodies("/failed")
        assert all(p[2] == "application/json" for p in rx.posts)
    finally:
        rx.close()


def test_failure_and_dismissal_go_to_failed_uri(server):
    rx = Receiver()
    try:
        client = Client(server.url)
        job = client.submit(long_run(steps=2_000_000, lattice=16), subscriber={"failedUri": rx.url + "/failed"})
        while job.refresh()["status"] != "running":
            time.sleep(0.05)
        job.cancel()
        rx.wait(1)
        assert rx.bodies("/failed")[0]["status"] == "dismissed"
    finally:
        rx.close()


def test_retries_with_back_off(server):
    rx = Receiver(fail_first=2)
    try:
        job = Client(server.url).submit(tiny_run(steps=20), subscriber={"successUri": rx.url + "/done"})
        job.wait(poll=0.1)
        posts = rx.wait(3, timeout=30)
        assert [p[1] for p in posts] == ["/done"] * 3
        gaps = [b[0] - a[0] for a, b in zip(posts, posts[1:])]
        assert gaps[0] >= 0.9 and gaps[1] >= 1.9, gaps  # 1 s, then 2 s
        assert json.loads(posts[2][3])["status"] == "successful"
    finally:
        rx.close()


def test_refused_subscribers_name_the_pointer(server):
    client = Client(server.url)
    cases = {
        "ftp://127.0.0.1/x": "only http:// and https://",
        "http://example.com/hook": "is not one this service calls back",
        "http://10.0.0.1:8080/hook": "is not one this service calls back",
        "http://user:pw@127.0.0.1/x": "user information",
        "http://127.0.0.1:99999/x": "invalid port",
        "http://127.0.0.1/a b": "spaces",
    }
    for url, why in cases.items():
        with pytest.raises(ApiError) as e:
            client.submit(tiny_run(), subscriber={"successUri": url})
        assert [x["pointer"] for x in e.value.errors] == ["/subscriber/successUri"], url
        assert why in e.value.errors[0]["detail"], (url, e.value.errors)
    with pytest.raises(ApiError) as e:
        client.submit(tiny_run(), subscriber={"whenDone": "http://127.0.0.1/x"})
    assert e.value.errors[0]["pointer"] == "/subscriber/whenDone"


def test_operator_allow_list(tmp_path):
    s = Server(tmp_path, extra=("--callback-allow", "127.0.0.2,receiver.invalid"))
    rx = Receiver(host="127.0.0.2")
    try:
        client = Client(s.url)
        with pytest.raises(ApiError) as e:  # loopback is no longer implied
            client.submit(tiny_run(), subscriber={"successUri": "http://127.0.0.1:9/x"})
        assert "127.0.0.1" in e.value.errors[0]["detail"]
        job = client.submit(tiny_run(steps=20), subscriber={"successUri": rx.url + "/ok"})
        job.wait(poll=0.1)
        assert rx.wait(1)[0][1] == "/ok"
        client.submit(tiny_run(steps=10), subscriber={"successUri": "http://receiver.invalid/x"}).wait(poll=0.1)
    finally:
        rx.close()
        s.stop()
    assert "callback" in (tmp_path / "serve.log").read_text()
