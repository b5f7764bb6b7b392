"""Production guidance, checked for real: deploy/nginx/sphdrop.conf in Debian's nginx in front of
sphdrop serve (TLS with a throwaway certificate, body limit, redirects, chunked uploads
buffered into Content-Length ones, links from --base-url)."""
import os
import shutil
import socket
import subprocess
import tempfile
import time

import pytest
import requests

from hostile import HealthWatch, Service

HERE = os.path.dirname(os.path.abspath(__file__))
DEPLOY = os.path.normpath(os.path.join(HERE, "..", "..", "..", "deploy", "nginx"))
NGINX = shutil.which("nginx") or "/usr/sbin/nginx"
TINY = {"initial": {"lattice": [6, 6]}, "time": {"steps": 10}}

pytestmark = pytest.mark.skipif(not os.path.exists(NGINX) or not shutil.which("openssl"),
                                reason="needs Debian's nginx and openssl")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Proxy:
    def __init__(self, api_port, tls_port):
        self.dir = tempfile.mkdtemp(prefix="sphdrop-nginx-")
        os.chmod(self.dir, 0o755)
        self.plain, self.tls = free_port(), tls_port
        subprocess.run(["bash", os.path.join(DEPLOY, "make-test-cert.sh"), self.dir], check=True)
        conf = open(os.path.join(DEPLOY, "sphdrop.conf")).read()
        for old, new in [("server api:8080;", f"server 127.0.0.1:{api_port};"),
                         ("listen 8080;", f"listen 127.0.0.1:{self.plain};"),
                         ("listen 8443 ssl http2;", f"listen 127.0.0.1:{self.tls} ssl http2;"),
                         ("$host:8443", f"$host:{self.tls}"),
                         ("/etc/nginx/tls/", self.dir + "/")]:
            assert old in conf, old
            conf = conf.replace(old, new)
        with open(os.path.join(self.dir, "sphdrop.conf"), "w") as f:
            f.write(conf)
        temp = {k: os.path.join(self.dir, k) for k in ("body", "proxy", "fastcgi", "uwsgi", "scgi")}
        for p in temp.values():
            os.makedirs(p, mode=0o777)
            os.chmod(p, 0o777)
        main = f"""daemon off;
pid {self.dir}/nginx.pid;
error_log {self.dir}/error.log info;
worker_processes 1;
events {{ worker_connections 1024; }}
http {{
    access_log {self.dir}/access.log;
    client_body_temp_path {temp['body']};
    proxy_temp_path {temp['proxy']};
    fastcgi_temp_path {temp['fastcgi']};
    uwsgi_temp_path {temp['uwsgi']};
    scgi_temp_path {temp['scgi']};
    include {self.dir}/sphdrop.conf;
}}
"""
        self.main = os.path.join(self.dir, "nginx.conf")
        with open(self.main, "w") as f:
            f.write(main)
        check = subprocess.run([NGINX, "-t", "-c", self.main], capture_output=True, text=True)
        assert check.returncode == 0, check.stderr
        self.proc = subprocess.Popen([NGINX, "-c", self.main], stderr=subprocess.PIPE)
        self.ca = os.path.join(self.dir, "fullchain.pem")
        self.base = f"https://127.0.0.1:{self.tls}"
        for _ in range(100):
            try:
                requests.get(self.base + "/health", verify=self.ca, timeout=1)
                break
            except requests.RequestException:
                time.sleep(0.05)

    def stop(self):
        self.proc.terminate()
        self.proc.wait(timeout=10)
        shutil.rmtree(self.dir, ignore_errors=True)


def test_nginx_in_front_terminates_tls_and_enforces_client_limits():
    tls_port = free_port()
    with Service("--base-url", f"https://127.0.0.1:{tls_port}") as svc, HealthWatch(svc):
        proxy = Proxy(svc.port, tls_port)
        try:
            base = proxy.base
            r = requests.get(base + "/health", verify=proxy.ca, timeout=5)
            assert r.status_code == 200 and r.headers.get("Strict-Transport-Security")
            # plain HTTP: /health answers, the API redirects to HTTPS
            assert requests.get(f"http://127.0.0.1:{proxy.plain}/health", timeout=5).status_code == 200
            r = requests.get(f"http://127.0.0.1:{proxy.plain}/jobs", timeout=5, allow_redirects=False)
            assert r.status_code == 301 and r.headers["Location"].startswith("https://")
            # submissions through TLS; links from --base-url
            r = requests.post(base + "/processes/sph-drop/execution", json={"inputs": TINY},
                              verify=proxy.ca, timeout=10)
            assert r.status_code == 201, r.text
            assert r.headers["Location"].startswith(f"https://127.0.0.1:{tls_port}/jobs/")
            # a chunked upload is buffered by nginx and reaches sphdrop with Content-Length
            chunks = (c for c in [b'{"inputs": ', b'{"time": {"steps": 10}, ', b'"initial": {"lattice": [6, 6]}}}'])
            r = requests.post(base + "/processes/sph-drop/execution", data=chunks, verify=proxy.ca,
                              headers={"Content-Type": "application/json"}, timeout=10)
            assert r.status_code == 201, r.text
            # a body over the limit ends at nginx
            before = requests.get(svc.url("/metrics"), timeout=5).text.count("status=\"413\"")
            r = requests.post(base + "/processes/sph-drop/execution", data=b" " * 300_000,
                              headers={"Content-Type": "application/json"}, verify=proxy.ca, timeout=10)
            assert r.status_code == 413
            assert requests.get(svc.url("/metrics"), timeout=5).text.count("status=\"413\"") == before
            # a download streams through
            job = requests.get(base + "/jobs?limit=1", verify=proxy.ca, timeout=5).json()["jobs"][0]["jobID"]
            svc.wait_status(job, {"successful"}, 60)
            r = requests.get(f"{base}/jobs/{job}/outputs/energy.csv", verify=proxy.ca, timeout=5,
                             headers={"Range": "bytes=0-3"})
            assert r.status_code == 206 and r.content == b"step"
        finally:
            proxy.stop()
