"""Helpers for tests and benchmarks that run several sphdrop nodes on one machine: a
throwaway PostgreSQL server (tests/jobs/pg_cluster.sh), a shared data directory with one
--data view (a symbolic link) per node, node processes with their own logs, polling."""
import os
import subprocess
import sys
import time

CLUSTER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "jobs", "pg_cluster.sh")


def fail(msg):
    print("FAIL: " + msg, flush=True)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)
    print("ok: " + msg, flush=True)


class Cluster:
    def __init__(self, binary, root):
        self.binary, self.root = binary, root
        self.socket_dir = os.path.join(root, "pg")
        pg_cluster("start", self.socket_dir)
        self.procs = {}
        self.url = self.fresh_database("multinode")
        self.shared = os.path.join(root, "shared")
        os.makedirs(self.shared)

    def psql(self, db, sql):
        out = subprocess.run(["psql", "-X", "-q", "-At", "-h", self.socket_dir, "-U", "sphdrop",
                              "-d", db, "-c", sql], capture_output=True, text=True, timeout=30)
        if out.returncode != 0:
            fail("psql: %s: %s" % (sql, out.stderr.strip()))
        return [line.split("|") for line in out.stdout.splitlines() if line]

    def fresh_database(self, name):
        """An empty database; its URI becomes self.url."""
        self.db = name
        self.psql("postgres", "DROP DATABASE IF EXISTS %s WITH (FORCE)" % name)
        self.psql("postgres", "CREATE DATABASE %s" % name)
        self.url = "postgresql://sphdrop@/%s?host=%s" % (name, self.socket_dir)
        return self.url

    def sql(self, query):
        return self.psql(self.db, query)

    def view(self, name):
        """A node's own --data path: a symbolic link to the shared directory."""
        path = os.path.join(self.root, name)
        if not os.path.islink(path):
            os.symlink(self.shared, path)
        return path

    def start(self, name, args):
        log = open(os.path.join(self.root, name + ".log"), "w")
        self.procs[name] = (subprocess.Popen([self.binary] + args, stdout=log, stderr=subprocess.STDOUT), log)
        return self.procs[name][0]

    def log(self, name):
        with open(os.path.join(self.root, name + ".log")) as f:
            return f.read()

    def stop_all(self):
        for p, log in self.procs.values():
            if p.poll() is None:
                p.terminate()
        for p, log in self.procs.values():
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                p.kill()
            log.close()
        pg_cluster("stop", self.socket_dir)


def pg_cluster(command, directory):
    subprocess.run(["bash", CLUSTER, command, directory], check=True, timeout=120)


def wait_for(pred, seconds, what, step=0.05):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        v = pred()
        if v:
            return v
        time.sleep(step)
    fail("timed out after %.0f s waiting for %s" % (seconds, what))


