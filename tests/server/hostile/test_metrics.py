"""Issue 9, metrics: /metrics in the Prometheus text format, read by a stock parser
(python3-prometheus-client from Debian) and checked line by line against the exposition rules."""
import re

from prometheus_client.parser import text_string_to_metric_families

from hostile import HealthWatch, Service

TINY = {"initial": {"lattice": [6, 6]}, "time": {"steps": 10}}
NAME = r"[a-zA-Z_:][a-zA-Z0-9_:]*"
LABELS = r'\{(' + r'[a-zA-Z_][a-zA-Z0-9_]*="(?:[^"\\\n]|\\.)*"' + r'(?:,[a-zA-Z_][a-zA-Z0-9_]*="(?:[^"\\\n]|\\.)*")*)?\}'
SAMPLE = re.compile(rf"^({NAME})({LABELS})? (-?[0-9.eE+-]+|NaN|\+Inf|-Inf)$")


def check_exposition_rules(text):
    assert text.endswith("\n")
    declared = {}
    for line in text.splitlines():
        if line.startswith("# HELP "):
            continue
        if line.startswith("# TYPE "):
            _, _, name, kind = line.split(" ", 3)
            assert kind in {"counter", "gauge", "histogram", "summary", "untyped"}
            assert name not in declared, f"TYPE of {name} twice"
            declared[name] = kind
            continue
        m = SAMPLE.match(line)
        assert m, f"not a sample line: {line!r}"
        name = m.group(1)
        family = re.sub(r"_(bucket|sum|count)$", "", name)
        assert name in declared or family in declared, f"{name} sampled before its TYPE"
    return declared


def families(svc):
    r = svc.get("/metrics")
    assert r.status_code == 200
    assert r.headers["Content-Type"].startswith("text/plain; version=0.0.4")
    check_exposition_rules(r.text)
    return {f.name: f for f in text_string_to_metric_families(r.text)}, r.text


def test_metrics_parse_and_count_what_happened():
    with Service() as svc, HealthWatch(svc):
        job = svc.submit(TINY)
        svc.wait_status(job, {"successful"}, 60)
        for _ in range(3):
            svc.get(f"/jobs/{job}")
        svc.get("/jobs/0123456789abcdef")
        svc.get("/nope/" + "x" * 50)  # client text never becomes a label
        f, text = families(svc)
        jobs = {s.labels["status"]: s.value for s in f["sphdrop_jobs"].samples}
        assert jobs["successful"] == 1 and jobs["accepted"] == 0
        assert f["sphdrop_queue_depth"].samples[0].value == 0
        req = {(s.labels["route"], s.labels["method"], s.labels["status"]): s.value
               for s in f["sphdrop_http_requests"].samples if s.name == "sphdrop_http_requests_total"}
        assert req[("/jobs/{jobID}", "GET", "200")] >= 3
        assert req[("/jobs/{jobID}", "GET", "404")] == 1
        assert ("unmatched", "GET", "404") in req
        assert "xxxxx" not in text
        hist = [s for s in f["sphdrop_http_request_duration_seconds"].samples
                if s.labels.get("route") == "/jobs/{jobID}"]
        buckets = [s for s in hist if s.name.endswith("_bucket")]
        counts = [s.value for s in buckets]
        assert counts == sorted(counts)  # cumulative
        assert buckets[-1].labels["le"] == "+Inf"
        count = [s.value for s in hist if s.name.endswith("_count")][0]
        assert buckets[-1].value == count >= 4
        assert "sphdrop_steps_per_second" in f
        assert "sphdrop_http_connections_open" in f


def test_steps_per_second_while_a_job_runs():
    with Service() as svc, HealthWatch(svc):
        job = svc.submit({"initial": {"lattice": [20, 20]}, "time": {"steps": 1_000_000},
                          "output": {"snapshot_every": 0, "frame_every": 0, "checkpoint_every": 0}})
        svc.wait_status(job, {"running"}, 30)
        import time
        rate = 0
        for _ in range(50):
            f, _ = families(svc)
            rate = f["sphdrop_steps_per_second"].samples[0].value
            if rate > 0:
                break
            time.sleep(0.2)
        assert rate > 0
        running = {s.labels["status"]: s.value for s in f["sphdrop_jobs"].samples}["running"]
        assert running == 1
        assert svc.get(f"/jobs/{job}", ).status_code == 200
        import requests
        requests.delete(svc.url(f"/jobs/{job}"), timeout=10)
