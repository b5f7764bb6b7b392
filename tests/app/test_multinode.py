#!/usr/bin/env python3
"""Several nodes on one machine: a real PostgreSQL, one API-only node (`sphdrop serve --store
postgresql://... --workers 0`) and three `sphdrop worker` processes, each with its own --data
view (a symbolic link) of one shared directory.

30 jobs are submitted; a worker is killed with SIGKILL in the middle of the long one, which
must be re-claimed after its lease and resumed from its checkpoint by another worker; every
job must end successful exactly once, the store's claim history must show no job with two
live holders, and a cancel sent to the API must stop a job on any worker within 2 s. Then the
PostgreSQL server is stopped and started again under a running job: the API answers 503 with
Retry-After meanwhile, the job keeps running and its lease is renewed (no second attempt).

usage: test_multinode.py SPHDROP_BIN [--report FILE]
It starts its own PostgreSQL server (tests/jobs/pg_cluster.sh: initdb + pg_ctl in a temporary
directory, unix socket, fsync off), since it stops and restarts it.
"""
import argparse
import json
import os
import shutil
import signal
import tempfile
import time

import requests

from nodes import Cluster, check, fail, pg_cluster, wait_for

LEASE_S = 4          # short, so that fail-over is quick here; production default is 30 s
SHORT = {"initial": {"lattice": [8, 8]}, "time": {"steps": 300},
         "output": {"frames": False, "snapshot_every": 300}}
# The engine does 12x12 at ~16 steps/ms on one core of the development machine; the long jobs are sized so
# that no plausible machine finishes them before the test acts on them (a 16,000-step job
# once ended before its cancel arrived), and the checks below fail if one did.
LONG_STEPS = 64000
CHECKPOINT_EVERY = 1000
LONG = {"initial": {"lattice": [12, 12]}, "time": {"steps": LONG_STEPS},
        "output": {"frames": False, "checkpoint_every": CHECKPOINT_EVERY, "snapshot_every": 16000}}
# cancel targets: about ten minutes unless the cancel stops them (the service limits
# particles x steps to 2e9)
ENDLESS = {"initial": {"lattice": [12, 12]}, "time": {"steps": 10000000},
           "output": {"frames": False, "checkpoint_every": 0, "snapshot_every": 0,
                      "energy_every": 1000}}
OUTAGE_STEPS = 150000


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("--report")
    args = ap.parse_args()
    root = tempfile.mkdtemp(prefix="sphdrop-multinode-")
    os.chmod(root, 0o755)  # the server's unprivileged user reaches its socket directory
    c = None
    report = {"lease_seconds": LEASE_S}
    t_begin = time.monotonic()
    try:
        c = Cluster(os.path.abspath(args.binary), root)
        port_file = os.path.join(root, "api.port")
        c.start("api", ["serve", "--store", c.url, "--workers", "0", "--data", c.view("api"),
                        "--port", "0", "--port-file", port_file, "--lease-seconds", str(LEASE_S)])
        wait_for(lambda: os.path.exists(port_file), 30, "the API node")
        api = "http://127.0.0.1:%s" % open(port_file).read().strip()
        workers = {}
        for i in (1, 2, 3):
            name = "worker%d" % i
            workers[name] = c.start(name, ["worker", "--store", c.url, "--data", c.view(name),
                                           "--threads", "1", "--lease-seconds", str(LEASE_S)])
        s = requests.Session()
        health = s.get(api + "/health", timeout=5)
        check(health.status_code == 200 and health.json()["workers"]["configured"] == 0,
              "the API-only node is healthy with 0 workers of its own")

        def submit(cfg):
            r = s.post(api + "/processes/sph-drop/execution", json={"inputs": cfg}, timeout=10)
            if r.status_code != 201:
                fail("submit: %d %s" % (r.status_code, r.text))
            return r.json()["jobID"]

        def status(job):
            return s.get(api + "/jobs/" + job, timeout=10).json()

        # --- 30 jobs, a worker killed in the middle of the long one ------------------------
        victim = submit(LONG)
        shorts = [submit(SHORT) for _ in range(29)]
        jobs = [victim] + shorts
        # one status read per poll: "sim" exists before its first step is reported
        wait_for(lambda: (status(victim).get("sim") or {}).get("step", -1) >= 2 * CHECKPOINT_EVERY,
                 120, "the long job to pass its second checkpoint")
        row = c.sql("SELECT worker, attempts FROM jobs WHERE id = '%s'" % victim)[0]
        holder_pid = int(row[0].split(":")[1])
        holder = next(n for n, p in workers.items() if p.pid == holder_pid)
        energy = os.path.join(c.shared, "jobs", victim, "energy.csv")
        before = open(energy).read().splitlines()
        os.kill(holder_pid, signal.SIGKILL)
        t_kill = time.monotonic()
        workers[holder].wait()
        last_step = int(before[-1].split(",")[0])
        if last_step >= LONG_STEPS:
            fail("the long job had ended (step %d) before its worker was killed" % last_step)
        print("killed %s (pid %d) at step %d of job %s" % (holder, holder_pid, last_step, victim))

        def running_again():
            j = status(victim)
            return j if j["status"] in ("running", "successful") and j.get("attempts", 0) >= 2 else None
        wait_for(running_again, 10 * LEASE_S, "the job to run again elsewhere")
        report["failover_seconds"] = round(time.monotonic() - t_kill, 2)
        print("fail-over: %.2f s (lease %d s)" % (report["failover_seconds"], LEASE_S))
        check(report["failover_seconds"] < LEASE_S + 3,
              "re-claimed within lease + reaper period (%.2f s)" % report["failover_seconds"])

        # --- everything ends successful exactly once ----------------------------------------
        wait_for(lambda: all(status(j)["status"] in ("successful", "failed", "dismissed") for j in jobs),
                 240, "all 30 jobs to end", step=0.5)
        report["jobs_seconds"] = round(time.monotonic() - t_begin, 1)
        final = {j: status(j) for j in jobs}
        check(all(v["status"] == "successful" for v in final.values()), "all 30 jobs successful")
        claims = c.sql("SELECT job_id, attempt, worker, extract(epoch from claimed), "
                       "COALESCE(extract(epoch from ended)::text, ''), COALESCE(how, '') FROM claims")
        by_job = {}
        for job_id, attempt, worker, claimed, ended, how in claims:
            by_job.setdefault(job_id, []).append((int(attempt), worker, float(claimed),
                                                  float(ended) if ended else None, how))
        for j in jobs:
            cl = sorted(by_job.get(j, []))
            check_ok = sum(1 for x in cl if x[4] == "successful") == 1
            if not check_ok:
                fail("job %s claims %s" % (j, cl))
            for a, b in zip(cl, cl[1:]):
                if a[3] is None or a[3] > b[2]:
                    fail("job %s had two live holders: %s" % (j, cl))
        check(True, "every job ended successful exactly once; no job had two live holders "
                    "(%d claims)" % len(claims))
        vc = sorted(by_job[victim])
        check(len(vc) == 2 and vc[0][4] == "expired" and vc[1][4] == "successful" and
              vc[0][1].split(":")[1] != vc[1][1].split(":")[1],
              "the long job: claim 1 expired on the killed worker, claim 2 finished elsewhere")
        # resumed, not restarted: the rows the first worker wrote up to a checkpoint it
        # certainly completed are still there byte for byte (wall-clock column included)
        safe = (last_step // CHECKPOINT_EVERY - 1) * CHECKPOINT_EVERY
        after = open(energy).read().splitlines()
        upto = lambda rows: [r for r in rows[1:] if int(r.split(",")[0]) <= safe]
        check(safe > 0 and upto(before) == upto(after) and int(after[-1].split(",")[0]) == LONG_STEPS,
              "resumed from its checkpoint: energy rows up to step %d unchanged, run completed" % safe)
        resumer = next(n for n in workers if n != holder and
                       ("%s running attempt=2" % victim) in c.log(n))
        check("resuming from its checkpoint" in c.log(resumer), "%s resumed it" % resumer)

        # --- cancel reaches a job on any worker within 2 s -------------------------------
        # (now that the 30 are done) both remaining workers get one long job each; both cancelled
        targets = [submit(ENDLESS), submit(ENDLESS)]
        wait_for(lambda: all(status(j)["status"] == "running" for j in targets), 120,
                 "both cancel targets to run")
        cancels = []
        for job in targets:
            on = c.sql("SELECT worker FROM jobs WHERE id = '%s'" % job)[0][0]
            t0 = time.monotonic()
            s.delete(api + "/jobs/" + job, timeout=10)
            wait_for(lambda: status(job)["status"] == "dismissed", 2.0, "cancel within 2 s")
            cancels.append({"worker": on, "seconds": round(time.monotonic() - t0, 3)})
        report["cancel"] = cancels
        check(len({x["worker"] for x in cancels}) == 2 and all(x["seconds"] <= 2.0 for x in cancels),
              "cancel from the API stopped jobs on two workers within 2 s: %s" % cancels)

        # --- PostgreSQL stopped and started again under a running job ------------------------
        # the short-lease workers drain (SIGTERM: exit 0); one with a production-like lease runs it
        for n, p in workers.items():
            if p.poll() is None:
                p.terminate()
                check(p.wait(20) == 0, "%s drained on SIGTERM with exit 0" % n)
        c.start("worker4", ["worker", "--store", c.url, "--data", c.view("worker4"),
                            "--threads", "1", "--lease-seconds", "20"])
        job = submit({"initial": {"lattice": [12, 12]}, "time": {"steps": OUTAGE_STEPS},
                      "output": {"frames": False, "checkpoint_every": 5000, "snapshot_every": 0}})
        wait_for(lambda: status(job)["status"] == "running", 60, "the outage job to run")
        pg_cluster("halt", c.socket_dir)
        t_down = time.monotonic()
        answers = []
        for path in ("/jobs/" + job, "/health", "/jobs"):
            t0 = time.monotonic()
            r = requests.get(api + path, timeout=15)
            answers.append((path, r.status_code, r.headers.get("Retry-After"), time.monotonic() - t0))
        r = requests.post(api + "/processes/sph-drop/execution", json={"inputs": SHORT}, timeout=15)
        answers.append(("POST execution", r.status_code, r.headers.get("Retry-After"), 0))
        time.sleep(max(0.0, 1.5 - (time.monotonic() - t_down)))
        pg_cluster("resume", c.socket_dir)
        report["outage_seconds"] = round(time.monotonic() - t_down, 2)
        report["outage_answers"] = [{"path": a[0], "status": a[1], "retry_after": a[2],
                                     "seconds": round(a[3], 3)} for a in answers]
        print("during the outage:", answers)
        check(all(a[1] == 503 and a[2] for a in answers if a[0] != "/health") and
              answers[1][1] == 503 and all(a[3] < 2 for a in answers),
              "the API answered 503 (Retry-After) at once while PostgreSQL was down")
        wait_for(lambda: requests.get(api + "/health", timeout=5).status_code == 200, 30,
                 "the API to answer again")
        check(status(job)["status"] == "running",
              "the outage job was still running after PostgreSQL came back")
        end = wait_for(lambda: (lambda j: j if j["status"] in ("successful", "failed") else None)(status(job)),
                       180, "the outage job to end", step=0.5)
        check(end["status"] == "successful" and end.get("attempts") == 1,
              "the job kept running through a %.1f s outage and its lease was renewed (1 attempt)"
              % report["outage_seconds"])
        report["total_seconds"] = round(time.monotonic() - t_begin, 1)
        print(json.dumps(report, indent=1))
        if args.report:
            with open(args.report, "w") as f:
                json.dump(report, f, indent=1)
    except BaseException:
        if c:  # what the nodes said, for the CTest log
            for name in sorted(c.procs):
                print("--- %s.log (last lines)" % name)
                print("\n".join(c.log(name).splitlines()[-15:]))
        raise
    finally:
        if c:
            c.stop_all()
        if os.environ.get("KEEP") != "1":
            shutil.rmtree(root, ignore_errors=True)
        else:
            print("kept", root)


if __name__ == "__main__":
    main()
