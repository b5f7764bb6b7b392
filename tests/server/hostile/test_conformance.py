"""Issue 9, OGC API - Processes conformance: what a stock client (OWSLib 0.27 from Debian) and
the standard expect."""
import datetime as dt

from owslib.ogcapi import API

from hostile import HealthWatch, Service

EXEC = "/processes/sph-drop/execution"
TINY = {"initial": {"lattice": [6, 6]}, "time": {"steps": 10}}


def schema_objects(node, path="#"):
    """Every Schema Object in an OpenAPI document or a process description (by where it sits)."""
    if isinstance(node, dict):
        for k, v in node.items():
            here = f"{path}/{k}"
            if k == "schema" and isinstance(v, dict):
                yield from schema_tree(v, here)
            elif k == "schemas" and isinstance(v, dict):
                for name, s in v.items():
                    yield from schema_tree(s, f"{here}/{name}")
            else:
                yield from schema_objects(v, here)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from schema_objects(v, f"{path}/{i}")


def schema_tree(s, path):
    yield path, s
    for k in ("items", "additionalProperties", "not"):
        if isinstance(s.get(k), dict):
            yield from schema_tree(s[k], f"{path}/{k}")
    for k, v in s.get("properties", {}).items():
        yield from schema_tree(v, f"{path}/properties/{k}")
    for k in ("anyOf", "oneOf", "allOf"):
        for i, v in enumerate(s.get(k, [])):
            yield from schema_tree(v, f"{path}/{k}/{i}")


OAS30_TYPES = {"string", "number", "integer", "boolean", "array", "object"}


def oas30_problems(doc):
    problems = []
    for path, s in schema_objects(doc):
        if "$ref" in s:
            continue
        t = s.get("type")
        if t is not None and (not isinstance(t, str) or t not in OAS30_TYPES):
            problems.append(f"{path}: type {t!r}")
        for k in ("exclusiveMinimum", "exclusiveMaximum", "nullable"):
            if k in s and not isinstance(s[k], bool):
                problems.append(f"{path}: {k} {s[k]!r} is not a boolean")
        for k in ("const", "$schema", "examples", "prefixItems", "$defs", "dependentRequired"):
            if k in s:
                problems.append(f"{path}: {k} is not OpenAPI 3.0")
        if t == "array" and "items" not in s:
            problems.append(f"{path}: an array without items")
    components = doc.get("components", {}).get("schemas", {})
    for path, s in schema_objects(doc):
        ref = s.get("$ref")
        if ref is not None and not (ref.startswith("#/components/schemas/")
                                    and ref.split("/")[-1] in components):
            problems.append(f"{path}: $ref {ref} does not resolve")
    return problems


def test_owslib_reads_the_openapi_document_as_claimed():
    with Service() as svc, HealthWatch(svc):
        api = API(svc.base)
        doc = api.api()  # raises "Did not find service-desc link" on a mismatch
        assert doc["openapi"].startswith("3.0.")
        conf = api.conformance()["conformsTo"]
        assert "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/oas30" in conf
        assert oas30_problems(doc) == []


def test_process_description_uses_openapi_30_schemas_and_hides_from_checkpoint():
    with Service() as svc, HealthWatch(svc):
        desc = svc.get("/processes/sph-drop").json()
        inputs = {k: v for k, v in desc["inputs"].items()}
        assert oas30_problems({"inputs": inputs, "outputs": desc["outputs"]}) == []
        assert "from_checkpoint" not in inputs["initial"]["schema"]["properties"]
        assert "from_checkpoint" not in svc.get("/openapi.json").text
        from_job = inputs["initial"]["schema"]["properties"]["from_job"]
        assert from_job["type"] == "string" and from_job["nullable"] is True


def test_results_document_holds_only_the_declared_outputs():
    with Service() as svc, HealthWatch(svc):
        declared = svc.get("/processes/sph-drop").json()["outputs"]
        job = svc.submit({**TINY, "output": {"snapshot_every": 5, "frame_every": 0}})
        svc.wait_status(job, {"successful"}, 60)
        results = svc.get(f"/jobs/{job}/results").json()
        assert set(results) <= set(declared), set(results) - set(declared)
        for name, link in results.items():
            assert link["type"] == declared[name]["schema"]["contentMediaType"], name
            assert svc.get(link["href"][len(svc.base):]).status_code == 200
        rels = {l["rel"] for l in svc.get(f"/jobs/{job}").json()["links"]}
        assert "alternate" not in rels


def test_wrong_methods_get_405_with_allow():
    with Service() as svc, HealthWatch(svc):
        job = svc.submit(TINY)
        import requests
        cases = [("PUT", f"/jobs/{job}", {"GET", "HEAD", "DELETE"}),
                 ("POST", "/jobs", {"GET", "HEAD"}),
                 ("DELETE", "/processes/sph-drop", {"GET", "HEAD"}),
                 ("GET", EXEC, {"POST"}),
                 ("PATCH", "/health", {"GET", "HEAD"})]
        for method, path, allowed in cases:
            r = requests.request(method, svc.url(path), data=b"", timeout=5)
            assert r.status_code == 405, (method, path, r.status_code)
            assert {m.strip() for m in r.headers["Allow"].split(",")} == allowed
            assert r.headers["Content-Type"] == "application/problem+json"
        assert requests.put(svc.url("/no/such/path"), data=b"", timeout=5).status_code == 404


def test_job_list_limit_and_filters_are_applied_not_ignored():
    with Service("--workers", "1") as svc, HealthWatch(svc):
        ids = [svc.submit(TINY) for _ in range(12)]
        assert len(svc.get("/jobs").json()["jobs"]) == 10  # the OGC default
        assert len(svc.get("/jobs?limit=10000").json()["jobs"]) == 12
        assert svc.get("/jobs?limit=10001").status_code == 400
        now = dt.datetime.now(dt.timezone.utc)
        past = (now - dt.timedelta(days=2)).strftime("%Y-%m-%dT%H:%M:%SZ")
        yesterday = (now - dt.timedelta(days=1)).strftime("%Y-%m-%dT%H:%M:%SZ")
        future = (now + dt.timedelta(days=1)).strftime("%Y-%m-%dT%H:%M:%SZ")
        assert svc.get(f"/jobs?datetime={past}/{yesterday}").json()["jobs"] == []
        assert len(svc.get(f"/jobs?limit=100&datetime={yesterday}/..").json()["jobs"]) == 12
        assert len(svc.get(f"/jobs?limit=100&datetime=../{future}").json()["jobs"]) == 12
        created = svc.get(f"/jobs/{ids[0]}").json()["created"]
        assert ids[0] in [j["jobID"] for j in svc.get(f"/jobs?limit=100&datetime={created}").json()["jobs"]]
        assert svc.get("/jobs?datetime=yesterday").status_code == 400
        for j in ids:
            svc.wait_status(j, {"successful", "failed"}, 120)
        assert svc.get("/jobs?minDuration=100000").json()["jobs"] == []
        assert len(svc.get("/jobs?limit=100&maxDuration=100000").json()["jobs"]) == 12
        assert svc.get("/jobs?minDuration=-1").status_code == 400
        assert svc.get("/jobs?minDuration=5&maxDuration=1").status_code == 400
        page = svc.get(f"/jobs?limit=5&datetime={yesterday}/..").json()
        nxt = [l["href"] for l in page["links"] if l["rel"] == "next"][0]
        assert "datetime=" in nxt  # the filter survives paging


def test_process_list_honours_limit():
    with Service() as svc, HealthWatch(svc):
        assert len(svc.get("/processes?limit=1").json()["processes"]) == 1
        assert svc.get("/processes?limit=0").status_code == 400
        assert svc.get("/processes?limit=x").status_code == 400


def test_an_over_long_range_end_is_clamped():
    with Service() as svc, HealthWatch(svc):
        job = svc.submit(TINY)
        svc.wait_status(job, {"successful"}, 60)
        full = svc.get(f"/jobs/{job}/outputs/energy.csv")
        assert full.status_code == 200
        n = len(full.content)
        for rng in ("bytes=0-99999999999999999999", "bytes=0-" + "9" * 40, f"bytes=10-{10 * n}"):
            r = svc.get(f"/jobs/{job}/outputs/energy.csv", headers={"Range": rng})
            assert r.status_code == 206, (rng, r.status_code)
            start = 10 if rng.startswith("bytes=10") else 0
            assert r.content == full.content[start:]
            assert r.headers["Content-Range"] == f"bytes {start}-{n - 1}/{n}"
        r = svc.get(f"/jobs/{job}/outputs/energy.csv", headers={"Range": "bytes=99999999999999999999-"})
        assert r.status_code == 416
