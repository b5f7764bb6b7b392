"""Issue 9, #1 (deep JSON) and #10 (Host header writes the links)."""
import json

from hostile import HealthWatch, Service, connect, header, read_response

EXEC = "/processes/sph-drop/execution"
TINY = {"initial": {"lattice": [6, 6]}, "time": {"steps": 10}}


def test_deeply_nested_json_is_refused_with_a_pointer():
    depth = 40_000
    body = '{"inputs":{"x":' + '{"a":' * depth + "1" + "}" * depth + "}}"
    with Service() as svc, HealthWatch(svc):
        r = svc.post_json(EXEC, None, data=body.encode(), headers={"Content-Type": "application/json"})
        assert r.status_code == 400
        p = r.json()
        assert p["type"].endswith("/json-too-deep")
        pointer = p["errors"][0]["pointer"]
        assert pointer.startswith("/inputs/x/a/a/")
        assert len(svc.get("/jobs").json()["jobs"]) == 0
        # deep arrays too, and a deep value inside tags
        arrays = '{"inputs": {}, "tags": {"t": ' + "[" * depth + "]" * depth + "}}"
        r = svc.post_json(EXEC, None, data=arrays.encode(), headers={"Content-Type": "application/json"})
        assert r.status_code == 400
        assert r.json()["errors"][0]["pointer"].startswith("/tags/t/0/0/")
        # a normal request still works
        svc.submit(TINY)


def test_host_header_never_writes_the_links():
    with Service() as svc, HealthWatch(svc):
        for host in ("evil.example", "evil.example:443", "127.0.0.1@evil.example"):
            s = connect(svc)
            body = json.dumps({"inputs": TINY}).encode()
            s.sendall(b"POST " + EXEC.encode() + b" HTTP/1.1\r\nHost: " + host.encode() +
                      b"\r\nContent-Type: application/json\r\nConnection: close\r\n"
                      b"Content-Length: %d\r\n\r\n" % len(body) + body)
            status, head, resp = read_response(s)
            assert status == 201
            location = header(head, "Location")
            assert "evil" not in location
            assert location.startswith(svc.base + "/jobs/")
            assert "evil" not in resp.decode()
            s = connect(svc)
            s.sendall(b"GET / HTTP/1.1\r\nHost: " + host.encode() + b"\r\nConnection: close\r\n\r\n")
            status, head, resp = read_response(s)
            assert status == 200
            assert "evil" not in resp.decode()
    # with --base-url the links start with it, whatever Host says
    with Service("--base-url", "https://sph.example.org/api/") as svc, HealthWatch(svc):
        r = svc.post_json(EXEC, {"inputs": TINY}, headers={"Host": "evil.example"})
        assert r.headers["Location"].startswith("https://sph.example.org/api/jobs/")
        links = svc.get("/", headers={"Host": "evil.example"}).json()["links"]
        assert all(l["href"].startswith("https://sph.example.org/api/") for l in links)
