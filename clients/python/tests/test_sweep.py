"""Sweeps through the client: one sph-drop-sweep job, a child job per point, the status
aggregated from the children, summary.csv with analysis numbers, the sheet, cancellation of
every child with the sweep, and refusals naming the sweep document's pointers."""

import time

import pytest

from live_server import tiny_run, long_run
from sphdrop_client import ApiError, Client, JobFailed


def test_sweep_runs_every_point_and_summarises(server, tmp_path):
    client = Client(server.url)
    sweep = client.sweep(tiny_run(steps=200), vary={"kernel.adke.k": [0.8, 1.0], "fluid.shear_viscosity": [0.5, 1]},
                         tags={"study": "sweep-test"})
    assert sweep.process == "sph-drop-sweep"
    assert sweep.info["sweep"]["points"] == 4
    seen = []
    final = sweep.wait(progress=seen.append, poll=0.1, timeout=240)
    assert final["status"] == "successful"
    assert final["sweep"]["counts"]["successful"] == 4
    assert final["message"].startswith("4 points: 4 successful")
    progress = [s["progress"] for s in seen]
    assert progress == sorted(progress), progress
    assert any(s["status"] == "running" for s in seen)

    children = sweep.children()
    assert len(children) == 4
    for child, point in zip(children, final["sweep"]["children"]):
        info = child.refresh()
        assert info["processID"] == "sph-drop" and info["status"] == "successful"
        assert info["tags"] == {"study": "sweep-test"}
        assert point["href"].endswith("/jobs/" + child.id)
    assert children[3].refresh()["sim"]["total_steps"] == 200
    assert {o["name"] for o in children[0].outputs()} >= {"energy.csv", "movie.mp4", "run.json"}

    summary = sweep.summary()
    assert list(summary["point"]) == ["p01", "p02", "p03", "p04"]
    assert list(summary["run"]) == [c.id for c in children]
    assert list(summary["status"]) == ["successful"] * 4
    assert list(summary["kernel.adke.k"]) == [0.8, 1.0, 0.8, 1.0]
    assert list(summary["fluid.shear_viscosity"]) == [0.5, 0.5, 1.0, 1.0]
    assert (summary["ke_max"] > 0).all()          # from `sphdrop analyze` of each child
    assert (summary["radius"] > 0).all()          # from each child's run.json

    results = sweep.results()
    assert set(results) >= {"summary", "sheet", "children", "outputs"}
    sheet = sweep.download("sheet.png", to=tmp_path)
    assert sheet.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cancelling_a_sweep_cancels_its_children(server):
    client = Client(server.url)
    sweep = client.sweep(long_run(steps=2_000_000, lattice=20), points=[{"kernel.adke.k": k} for k in (0.7, 0.8, 0.9)])
    deadline = time.monotonic() + 60
    while sweep.refresh()["sweep"]["counts"]["running"] == 0:
        assert time.monotonic() < deadline
        time.sleep(0.05)
    assert sweep.status == "running"
    sweep.cancel()
    deadline = time.monotonic() + 30
    while True:
        info = sweep.refresh()
        if info["sweep"]["counts"]["dismissed"] == 3:
            break
        assert time.monotonic() < deadline, info["sweep"]
        time.sleep(0.1)
    assert info["status"] == "dismissed"
    assert all(c.refresh()["status"] == "dismissed" for c in sweep.children())
    with pytest.raises(JobFailed):
        sweep.wait(poll=0.1)


def test_sweep_refusals_name_the_pointer(server):
    client = Client(server.url)
    with pytest.raises(ApiError) as e:
        client.sweep(tiny_run(), vary={"kernel.adke.k": [0.5, 20], "fluid.viscosity": [1]})
    assert {x["pointer"] for x in e.value.errors} == {"/inputs/vary/kernel.adke.k/1", "/inputs/vary/fluid.viscosity"}
    with pytest.raises(ApiError) as e:
        client.sweep(tiny_run(), vary={"kernel.adke.k": [0.1 * i for i in range(1, 10)],
                                       "fluid.b": [0.1 + 0.01 * i for i in range(9)]})
    assert e.value.status == 400 and "81 points exceed the limit of 64" in str(e.value)
    with pytest.raises(ApiError) as e:
        client.sweep({"initial": {"lattice": [400, 400]}}, points=[{"kernel.adke.k": 0.9}])
    assert [x["pointer"] for x in e.value.errors] == ["/inputs/base/initial/lattice"]
    with pytest.raises(ApiError) as e:
        client.sweep(tiny_run(), points=[{"initial.lattice": [8, 8]}, {"initial.lattice": [300, 300]}])
    assert [x["pointer"] for x in e.value.errors] == ["/inputs/points/1/initial.lattice"]
    assert "exceed this service's limit" in e.value.errors[0]["detail"]
    with pytest.raises(ApiError) as e:
        client.sweep(tiny_run())  # nothing varied
    assert "nothing to sweep" in str(e.value)


def test_a_sweep_is_idempotent_by_key(server):
    client = Client(server.url)
    a = client.sweep(tiny_run(steps=10), vary={"kernel.adke.k": [0.9, 1.0]}, idempotency_key="sweep-key-1")
    b = client.sweep(tiny_run(steps=10), vary={"kernel.adke.k": [0.9, 1.0]}, idempotency_key="sweep-key-1")
    assert a.id == b.id
    assert [c.id for c in a.children()] == [c.id for c in b.children()]
    a.wait(poll=0.1, timeout=120)


def test_the_figure1_example_runs_end_to_end(server, tmp_path):
    """examples/python/figure1.py, shortened to 300 steps per run."""
    import os
    import pathlib
    import subprocess
    import sys

    example = pathlib.Path(__file__).resolve().parents[3] / "examples" / "python" / "figure1.py"
    out = tmp_path / "fig1.png"
    run = subprocess.run([sys.executable, str(example), "--url", server.url, "--steps", "300",
                          "--out", str(out), "--poll", "0.2"],
                         capture_output=True, text=True, timeout=240, env={**os.environ, "MPLBACKEND": "Agg"})
    assert run.returncode == 0, run.stderr
    assert "4 points: 4 successful" in run.stdout
    assert run.stdout.count("R(t_end) = ") == 4
    assert "D = 5, k = 0.5, \u03b5 = 0.8" in run.stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "fig1-sheet.png").exists()
