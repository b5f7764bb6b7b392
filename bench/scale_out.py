#!/usr/bin/env python3
"""Scale-out figures for docs/performance.md, on one machine with a real PostgreSQL 15:

1. the queue: store_bench (1000 jobs, 4 concurrent workers: claims/s, duplicates, submit
   latency p50/p99) on PostgreSQL with fsync on and off, and on SQLite for comparison;
2. throughput of short jobs (2000 steps, 900 particles, default outputs) through one API-only
   node and 1, 2, 3 `sphdrop worker` processes (1 thread each), against the same runs done
   directly with `sphdrop run` one after the other (no queue); with the CPU time of every
   process per job (workers, API node, PostgreSQL server), which a loaded machine disturbs far
   less than wall time;
3. fail-over with the default lease (30 s): SIGKILL of the worker running a job, until the
   job runs again on another worker.

usage: bench/scale_out.py BUILD_DIR [--jobs 12] [--skip-queue] [--skip-failover] [--json FILE]
Takes about 3 minutes on 2 cores. Wall-clock figures: run it on a quiet machine.
"""
import argparse
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import requests

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "app"))
from nodes import Cluster, pg_cluster, wait_for  # noqa: E402

SHORT_JOB = {"initial": {"lattice": [30, 30]}, "time": {"steps": 2000}}


def queue_bench(build, c, root):
    out = {}
    for durable in (False, True):
        pg_cluster("stop", c.socket_dir)
        os.environ["PG_DURABLE"] = "1" if durable else "0"
        pg_cluster("start", c.socket_dir)
        url = c.fresh_database("queue")
        r = subprocess.run([os.path.join(build, "bench", "store_bench"), "--store", url,
                            "--jobs", "1000", "--workers", "4"], capture_output=True, text=True)
        print(r.stdout, r.stderr, flush=True)
        out["postgresql_fsync_" + ("on" if durable else "off")] = json.loads(r.stdout)
    os.environ["PG_DURABLE"] = "0"
    db = os.path.join(root, "queue.db")
    r = subprocess.run([os.path.join(build, "bench", "store_bench"), "--store", "sqlite:" + db,
                        "--jobs", "1000", "--workers", "4"], capture_output=True, text=True)
    print(r.stdout, r.stderr, flush=True)
    out["sqlite"] = json.loads(r.stdout)
    return out


def start_api(c, name, extra=()):
    port_file = os.path.join(c.root, name + ".port")
    c.start(name, ["serve", "--store", c.url, "--workers", "0", "--data", c.view(name),
                   "--port", "0", "--port-file", port_file] + list(extra))
    wait_for(lambda: os.path.exists(port_file), 30, "the API node")
    return "http://127.0.0.1:%s" % open(port_file).read().strip()


def stop(c, names):
    """Stops the nodes; returns their CPU seconds (user + system) by name."""
    cpu = {}
    for n in names:
        p, log = c.procs.pop(n)
        p.terminate()
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        cpu[n] = usage.ru_utime + usage.ru_stime
        log.close()
    return cpu


def postgres_cpu(c):
    """CPU seconds of the PostgreSQL server so far: the postmaster, its exited children (backends
    of closed connections) and its live ones (background processes)."""
    tick = os.sysconf("SC_CLK_TCK")
    with open(os.path.join(c.socket_dir, "data", "postmaster.pid")) as f:
        master = int(f.readline())

    def stat(pid):
        with open("/proc/%d/stat" % pid) as f:
            return f.read().rsplit(")", 1)[1].split()
    fields = stat(master)
    total = sum(int(x) for x in fields[11:15])  # utime stime cutime cstime
    for pid in (int(d) for d in os.listdir("/proc") if d.isdigit()):
        try:
            f = stat(pid)
        except OSError:
            continue
        if int(f[1]) == master:
            total += int(f[11]) + int(f[12])
    return total / tick


def throughput(build, c, n_workers, n_jobs):
    c.fresh_database("throughput%d" % n_workers)
    api = start_api(c, "api%d" % n_workers)
    names = []
    for i in range(n_workers):
        names.append("tw%d_%d" % (n_workers, i))
        c.start(names[-1], ["worker", "--store", c.url, "--data", c.view(names[-1]), "--threads", "1"])
    time.sleep(1)
    s = requests.Session()
    pg0 = postgres_cpu(c)
    t0 = time.monotonic()
    ids = [s.post(api + "/processes/sph-drop/execution", json={"inputs": SHORT_JOB}, timeout=30).json()["jobID"]
           for _ in range(n_jobs)]
    # one listing per half second (a client polling each job would cost the API and the
    # database more than the queue itself does)
    done = lambda: sum(j["status"] == "successful" for j in
                       s.get(api + "/jobs?limit=100", timeout=30).json()["jobs"]) == n_jobs
    wait_for(done, 1800, "the jobs", step=0.5)
    wall = time.monotonic() - t0
    cpu = stop(c, names + ["api%d" % n_workers])
    time.sleep(0.5)  # the backends of the closed connections are reaped
    pg = postgres_cpu(c) - pg0
    workers = sum(cpu[n] for n in names)
    per_job = lambda x: round(x / n_jobs, 3)
    return {"workers": n_workers, "jobs": n_jobs, "seconds": round(wall, 1),
            "jobs_per_min": round(60 * n_jobs / wall, 1),
            "cpu_s_per_job": {"workers": per_job(workers), "api": per_job(cpu["api%d" % n_workers]),
                              "postgres": per_job(pg),
                              "total": per_job(workers + cpu["api%d" % n_workers] + pg)}}


def direct(build, root, n_jobs):
    cfg = os.path.join(root, "short.json")
    with open(cfg, "w") as f:
        json.dump(SHORT_JOB, f)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    for i in range(n_jobs):
        subprocess.run([os.path.join(build, "app", "sphdrop"), "run", cfg, "--out",
                        os.path.join(root, "direct%d" % i), "--quiet"], check=True, env=env)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return {"workers": "sphdrop run, one after the other", "jobs": n_jobs, "seconds": round(wall, 1),
            "jobs_per_min": round(60 * n_jobs / wall, 1),
            "cpu_s_per_job": {"total": round(cpu / n_jobs, 3)}}


def failover(c):
    c.fresh_database("failover")
    api = start_api(c, "fapi")
    names = ["fw0", "fw1"]
    for n in names:
        c.start(n, ["worker", "--store", c.url, "--data", c.view(n), "--threads", "1"])
    s = requests.Session()
    job = s.post(api + "/processes/sph-drop/execution",
                 json={"inputs": {"initial": {"lattice": [30, 30]}, "time": {"steps": 200000},
                                  "output": {"frames": False}}}, timeout=30).json()["jobID"]
    wait_for(lambda: s.get(api + "/jobs/" + job).json()["status"] == "running", 60, "the job to run")
    time.sleep(3)
    pid = int(c.sql("SELECT worker FROM jobs WHERE id = '%s'" % job)[0][0].split(":")[1])
    os.kill(pid, signal.SIGKILL)
    t_kill = time.monotonic()
    wait_for(lambda: s.get(api + "/jobs/" + job).json().get("attempts", 0) >= 2, 120,
             "the job to run again", step=0.1)
    seconds = time.monotonic() - t_kill
    s.delete(api + "/jobs/" + job)
    return {"lease_seconds": 30, "reap_every_seconds": 5, "seconds": round(seconds, 1)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--jobs", type=int, default=12)
    ap.add_argument("--skip-failover", action="store_true")
    ap.add_argument("--skip-queue", action="store_true")
    ap.add_argument("--json")
    args = ap.parse_args()
    build = os.path.abspath(args.build)
    root = tempfile.mkdtemp(prefix="sphdrop-scale-")
    os.chmod(root, 0o755)
    c = None
    report = {"load_average_at_start": os.getloadavg()}
    try:
        c = Cluster(os.path.join(build, "app", "sphdrop"), root)
        if not args.skip_queue:
            report["queue"] = queue_bench(build, c, root)
        report["throughput"] = [direct(build, root, args.jobs)]
        for n in (1, 2, 3):
            report["throughput"].append(throughput(build, c, n, args.jobs))
            print(report["throughput"][-1], flush=True)
        if not args.skip_failover:
            report["failover"] = failover(c)
        report["load_average_at_end"] = os.getloadavg()
        print(json.dumps(report, indent=1))
        if args.json:
            with open(args.json, "w") as f:
                json.dump(report, f, indent=1)
    finally:
        if c:
            c.stop_all()
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
