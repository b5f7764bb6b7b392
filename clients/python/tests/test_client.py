"""sphdrop_client against a real `sphdrop serve` (conftest.py): submit, progress, outputs,
downloads, energy tables, idempotency, cancellation, tokens, and every refusal as ApiError
carrying the service's problem detail."""

import csv
import io
import zipfile

import pytest
import requests

from live_server import tiny_run, long_run
from sphdrop_client import ApiError, Client, JobFailed


def test_submit_wait_with_progress_then_outputs(server, tmp_path):
    client = Client(server.url)
    job = client.submit(tiny_run(steps=400), tags={"study": "client-test"})
    assert len(job.id) >= 16 and job.status in ("accepted", "running")
    seen = []
    final = job.wait(progress=seen.append, poll=0.05)
    assert final["status"] == "successful" and final["progress"] == 100
    assert seen and seen[-1]["status"] == "successful"
    progress = [s.get("progress", 0) for s in seen]
    assert progress == sorted(progress), progress  # never goes back
    assert final["tags"] == {"study": "client-test"}

    names = {o["name"]: o for o in job.outputs()}
    for name in ("energy.csv", "run.json", "particles.pvd", "movie.mp4", "frames/frame_00008.png"):
        assert name in names, sorted(names)
    assert names["movie.mp4"]["media_type"] == "video/mp4"
    assert {o["name"] for o in job.outputs(kind="frame")} == {"frames/frame_%05d.png" % i for i in range(9)}

    path = job.download("energy.csv", to=tmp_path)
    assert path == tmp_path / "energy.csv" and path.stat().st_size == names["energy.csv"]["bytes"]
    movie = job.download("movie.mp4", to=tmp_path / "m" / "run.mp4")
    assert movie.read_bytes()[4:8] == b"ftyp"
    assert not list(tmp_path.glob("**/.*.part"))

    rows = list(csv.DictReader(io.StringIO(path.read_text())))
    energy = job.energy()
    assert len(energy) == len(rows) == 41  # steps 0, 10, ..., 400
    assert list(energy["step"])[-1] == 400
    assert energy["radius"].iloc[-1] == pytest.approx(float(rows[-1]["radius"]), rel=1e-12)
    assert "successful" in repr(job)
    assert "energy_log" in job.results() or job.results()


def test_invalid_input_raises_with_every_pointer(server):
    client = Client(server.url)
    with pytest.raises(ApiError) as e:
        client.submit({"kernel": {"adke": {"k": 50}}, "time": {"steps": -1}, "colour": 1})
    err = e.value
    assert err.status == 400 and err.type.endswith("invalid-input")
    pointers = {x["pointer"] for x in err.errors}
    assert pointers == {"/inputs/kernel/adke/k", "/inputs/time/steps", "/inputs/colour"}
    assert "/inputs/kernel/adke/k: must be in (0, 10]" in str(err)


def test_unknown_job_and_bad_output_names(server):
    client = Client(server.url)
    with pytest.raises(ApiError) as e:
        client.job("0123456789abcdef0123456789abcdef")
    assert e.value.status == 404 and "no-such-job" in e.value.type
    job = client.submit(tiny_run(steps=20))
    job.wait(poll=0.05)
    with pytest.raises(ApiError) as e:
        job.download("../jobs.db")  # requests removes the dot segment: another path, no route
    assert e.value.status in (400, 404)
    with pytest.raises(ApiError) as e:
        job.download(".hidden")
    assert e.value.status == 400 and "hidden" in e.value.detail
    with pytest.raises(ApiError) as e:
        job.text("nothing-here.csv")
    assert e.value.status == 404 and "nothing-here.csv" in e.value.detail


def test_idempotency_key_replays_and_conflicts(server):
    client = Client(server.url)
    first = client.submit(tiny_run(steps=20), idempotency_key="client-test-key-1")
    again = client.submit(tiny_run(steps=20), idempotency_key="client-test-key-1")
    assert again.id == first.id
    with pytest.raises(ApiError) as e:
        client.submit(tiny_run(steps=30), idempotency_key="client-test-key-1")
    assert e.value.status == 422 and "different request body" in e.value.detail
    first.wait(poll=0.05)


def test_cancel_and_failed_wait(server):
    client = Client(server.url)
    job = client.submit(long_run(steps=2_000_000, lattice=20))
    while job.refresh()["status"] == "accepted":
        pass
    job.cancel()
    final = job.wait(poll=0.05, check=False, timeout=60)
    assert final["status"] == "dismissed"
    with pytest.raises(JobFailed) as e:
        job.wait(poll=0.05)
    assert e.value.status == "dismissed" and job.id in str(e.value)
    with pytest.raises(ApiError) as e:
        job.results()
    assert e.value.status in (404, 410)


def test_listing_follows_pages(server):
    client = Client(server.url)
    ids = [client.submit(tiny_run(steps=10)).id for _ in range(3)]
    listed = [j.id for j in client.jobs(limit=2)]
    assert set(ids) <= set(listed)
    assert len(listed) == len(set(listed))
    for job_id in ids:
        client.job(job_id).wait(poll=0.05)
    assert set(ids) <= {j.id for j in client.jobs(status="successful", limit=2)}


def test_tokens(token_server):
    with pytest.raises(ApiError) as e:
        Client(token_server.url).processes()
    assert e.value.status == 401 and "Bearer" in e.value.detail
    with pytest.raises(ApiError) as e:
        Client(token_server.url, token="wrong").processes()
    assert e.value.status == 401
    client = Client(token_server.url, token="s3cret-token-for-tests")
    assert any(p["id"] == "sph-drop" for p in client.processes())
    assert client.health()["status"] == "ok"


def test_the_service_down_is_a_connection_error():
    with pytest.raises(requests.ConnectionError):
        Client("http://127.0.0.1:9", timeout=2).processes()


def test_outputs_zip_holds_every_output(server, tmp_path):
    client = Client(server.url)
    job = client.submit(tiny_run(steps=200))
    job.wait(poll=0.05)
    listing = {o["name"]: o["bytes"] for o in job.outputs()}
    path = job.archive(to=tmp_path)
    assert path.name == job.id + "-outputs.zip"
    with zipfile.ZipFile(path) as z:
        assert z.testzip() is None
        infos = {i.filename: i for i in z.infolist()}
        assert {n: i.file_size for n, i in infos.items()} == listing
        assert z.read("energy.csv").decode() == job.text("energy.csv")
        assert infos["movie.mp4"].compress_type == zipfile.ZIP_STORED      # already compressed
        assert infos["frames/frame_00000.png"].compress_type == zipfile.ZIP_STORED
        assert infos["energy.csv"].compress_type == zipfile.ZIP_DEFLATED
    assert not [p for p in (server.data / "jobs" / job.id).iterdir() if p.name.startswith(".outputs-")]
    with pytest.raises(ApiError) as e:
        Client(server.url).request("GET", "/jobs/0123456789abcdef/outputs.zip")
    assert e.value.status == 404


def test_results_by_reference(server):
    client = Client(server.url)
    job = client.submit(tiny_run(steps=100), outputs={"energy_log": {"transmissionMode": "reference"},
                                                      "movie": {"transmissionMode": "reference"}})
    job.wait(poll=0.05)
    results = job.results()
    for output in ("energy_log", "snapshots", "run", "movie", "archive", "frames"):
        assert results[output]["href"].startswith(server.url + "/jobs/" + job.id + "/outputs"), output
    described = client.process("sph-drop")["outputs"]
    assert {"movie", "archive"} <= set(described)
    assert client.process("sph-drop")["outputTransmission"] == ["reference"]
    for href in (results["movie"]["href"], results["archive"]["href"]):
        assert client.request("GET", href).status_code == 200

    with pytest.raises(ApiError) as e:
        client.submit(tiny_run(), outputs={"energy_log": {"transmissionMode": "value"}, "nope": {}})
    assert {x["pointer"] for x in e.value.errors} == {"/outputs/energy_log/transmissionMode", "/outputs/nope"}
    assert "only \"reference\"" in str(e.value)
