"""The sphdrop job service from Python: submit run configurations and sweeps, follow their
progress, list and download their outputs. Uses `requests` only (pandas when present, for
energy() and summary())."""

import csv
import io
import os
import pathlib
import tempfile
import time
import urllib.parse

import requests

from .errors import ApiError, JobFailed

FINAL = ("successful", "failed", "dismissed")
RUN_PROCESS = "sph-drop"
SWEEP_PROCESS = "sph-drop-sweep"

try:  # optional: tables as DataFrames
    import pandas as _pandas
except ImportError:  # pragma: no cover - depends on the environment
    _pandas = None


def _table(text):
    """A CSV text as a pandas DataFrame, or as a list of dicts (numbers converted) without pandas."""
    if _pandas is not None:
        return _pandas.read_csv(io.StringIO(text))
    rows = []
    for row in csv.DictReader(io.StringIO(text)):
        converted = {}
        for key, value in row.items():
            try:
                converted[key] = float(value) if value not in ("", None) else None
            except ValueError:
                converted[key] = value
        rows.append(converted)
    return rows


class Client:
    """A connection to one sphdrop service.

    >>> client = Client("http://127.0.0.1:8080", token=None)
    >>> job = client.submit({"initial": {"lattice": [16, 16]}, "time": {"steps": 2000}})
    >>> job.wait(progress=lambda s: print(s["progress"], s.get("message")))
    >>> job.energy()            # pandas DataFrame of energy.csv
    """

    def __init__(self, url, token=None, timeout=30.0, session=None):
        self.url = url.rstrip("/")
        self.timeout = timeout
        self.session = session or requests.Session()
        if token:
            self.session.headers["Authorization"] = "Bearer " + token
        self.session.headers.setdefault("Accept", "application/json")

    # --- plumbing ----------------------------------------------------------------------------
    def _url(self, path):
        return path if path.startswith(("http://", "https://")) else self.url + path

    def request(self, method, path, **kwargs):
        """Sends a request; returns the response, or raises ApiError with the problem document."""
        kwargs.setdefault("timeout", self.timeout)
        url = self._url(path)
        response = self.session.request(method, url, **kwargs)
        if response.status_code >= 400:
            raise _api_error(response, url)
        return response

    def get_json(self, path, params=None):
        return self.request("GET", path, params=params).json()

    # --- the service --------------------------------------------------------------------------
    def landing(self):
        return self.get_json("/")

    def processes(self):
        return self.get_json("/processes")["processes"]

    def process(self, process_id=RUN_PROCESS):
        return self.get_json("/processes/" + urllib.parse.quote(process_id, safe=""))

    def service_info(self):
        return self.get_json("/service-info")

    def health(self):
        return self.get_json("/health")

    # --- jobs ---------------------------------------------------------------------------------
    def submit(self, config, idempotency_key=None, tags=None, subscriber=None, outputs=None,
               process=RUN_PROCESS):
        """Submits one run (the `inputs` of an sph-drop job: the same document as `sphdrop run`
        takes; keys left out take their defaults). Returns the Job. With `idempotency_key`, a
        repeated call with the same config returns the same job; a different config with the
        same key raises ApiError (422). `subscriber`: {"successUri", "inProgressUri",
        "failedUri"} the service POSTs the status document to. `outputs`: {outputID:
        {"transmissionMode": "reference"}} (every output is returned by reference)."""
        body = {"inputs": config}
        if outputs:
            body["outputs"] = outputs
        if tags:
            body["tags"] = tags
        if subscriber:
            body["subscriber"] = subscriber
        headers = {"Prefer": "respond-async", "Content-Type": "application/json"}
        if idempotency_key is not None:
            headers["Idempotency-Key"] = idempotency_key
        response = self.request("POST", "/processes/%s/execution" % urllib.parse.quote(process, safe=""),
                                json=body, headers=headers)
        info = response.json()
        return Job(self, info["jobID"], info)

    def sweep(self, base, vary=None, points=None, idempotency_key=None, tags=None,
              subscriber=None):
        """Submits a parameter study as one sph-drop-sweep job: `base` is a run configuration,
        `vary` a grid {"fluid.shear_viscosity": [0.5, 1, 2], ...} and/or `points` a list of
        override sets [{"kernel.adke.k": 0.9, "kernel.adke.sensitivity": 0.6}, ...]. Each point
        runs as its own sph-drop job (Job.children()); the sweep's results are summary.csv
        (Job.summary()), sheet.png and links to the children."""
        inputs = {"base": base}
        if vary:
            inputs["vary"] = vary
        if points:
            inputs["points"] = points
        return self.submit(inputs, idempotency_key=idempotency_key, tags=tags,
                           subscriber=subscriber, process=SWEEP_PROCESS)

    def job(self, job_id):
        """The job with this id (its status is fetched now)."""
        job = Job(self, job_id, None)
        job.refresh()
        return job

    def jobs(self, status=None, process=None, limit=50):
        """Every job visible to this client, newest first (follows the service's paging)."""
        params = {"limit": limit}
        if status:
            params["status"] = status if isinstance(status, str) else ",".join(status)
        if process:
            params["processID"] = process
        page = self.get_json("/jobs", params)
        while True:
            for info in page.get("jobs", []):
                yield Job(self, info["jobID"], info)
            nxt = [l["href"] for l in page.get("links", []) if l.get("rel") == "next"]
            if not nxt:
                return
            page = self.get_json(nxt[0])


class Job:
    """One job of the service. `info` is its latest status document (statusInfo)."""

    def __init__(self, client, job_id, info=None):
        self.client = client
        self.id = job_id
        self.info = info or {}

    def __repr__(self):
        return "<Job %s %s %s%%>" % (self.id, self.status, self.info.get("progress", "?"))

    @property
    def status(self):
        return self.info.get("status")

    @property
    def process(self):
        return self.info.get("processID")

    def _path(self, tail=""):
        return "/jobs/" + urllib.parse.quote(self.id, safe="") + tail

    def refresh(self):
        """Fetches the status document; returns it."""
        self.info = self.client.get_json(self._path())
        return self.info

    def wait(self, progress=None, poll=1.0, timeout=None, check=True):
        """Polls until the job is final. `progress(info)` is called with each new status
        document. Connection errors (a restarting server) are retried for up to a minute.
        Returns the final status document; with `check`, raises JobFailed unless successful."""
        deadline = None if timeout is None else time.monotonic() + timeout
        last_seen, down_since = None, None
        while True:
            try:
                info = self.refresh()
                down_since = None
            except requests.ConnectionError:
                down_since = down_since or time.monotonic()
                if time.monotonic() - down_since > 60:
                    raise
                time.sleep(min(5.0, max(poll, 0.5)))
                continue
            seen = (info.get("status"), info.get("progress"), info.get("message"), info.get("updated"))
            if progress is not None and seen != last_seen:
                progress(info)
            last_seen = seen
            if info.get("status") in FINAL:
                break
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError("job %s still %s after %s s" % (self.id, info.get("status"), timeout))
            time.sleep(poll)
        if check and self.info.get("status") != "successful":
            raise JobFailed(self, self.info)
        return self.info

    def cancel(self):
        """Cancels an accepted or running job (status dismissed); returns the status document."""
        self.info = self.client.request("DELETE", self._path()).json()
        return self.info

    def results(self):
        """The results document of a successful job (raises ApiError before and on failure)."""
        return self.client.get_json(self._path("/results"))

    def outputs(self, kind=None):
        """Every output file: [{"name", "kind", "media_type", "bytes", "href", ...}]."""
        params = {"limit": 1000}
        if kind:
            params["kind"] = kind
        page = self.client.get_json(self._path("/outputs"), params)
        entries = list(page.get("outputs", []))
        while True:
            nxt = [l["href"] for l in page.get("links", []) if l.get("rel") == "next"]
            if not nxt:
                return entries
            page = self.client.get_json(nxt[0])
            entries.extend(page.get("outputs", []))

    def output_url(self, name):
        return self.client.url + self._path("/outputs/" + urllib.parse.quote(name, safe="/"))

    def download(self, name, to="."):
        """Downloads output `name` ("energy.csv", "frames/frame_00003.png") into the folder or
        file `to`; returns the file's path. Written through a temporary file, so a broken
        download never leaves a partial file under the final name."""
        target = pathlib.Path(to)
        if target.is_dir() or str(to).endswith(os.sep):
            target = target / pathlib.PurePosixPath(name).name
        return self._download(self.output_url(name), target)

    def _download(self, url, target):
        target.parent.mkdir(parents=True, exist_ok=True)
        response = self.client.request("GET", url, stream=True)
        fd, tmp = tempfile.mkstemp(dir=str(target.parent), prefix="." + target.name, suffix=".part")
        try:
            with os.fdopen(fd, "wb") as out:
                for chunk in response.iter_content(chunk_size=1 << 16):
                    out.write(chunk)
            expected = response.headers.get("Content-Length")
            if expected is not None and os.path.getsize(tmp) != int(expected):
                raise IOError("%s: got %d of %s bytes" % (url, os.path.getsize(tmp), expected))
            os.replace(tmp, target)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        finally:
            response.close()
        return target

    def archive(self, to="."):
        """Downloads every output file in one ZIP (outputs.zip) into the folder or file `to`."""
        target = pathlib.Path(to)
        if target.is_dir():
            target = target / ("%s-outputs.zip" % self.id)
        return self._download(self.client.url + self._path("/outputs.zip"), target)

    def text(self, name):
        """An output file's content as text."""
        return self.client.request("GET", self.output_url(name)).text

    def energy(self):
        """energy.csv (one row per output.energy_every steps: time, energies, radius, aspect
        ratio, ...) as a pandas DataFrame, or a list of dicts without pandas. Works while the
        job runs (the file grows)."""
        return _table(self.text("energy.csv"))

    # --- sweeps -------------------------------------------------------------------------------
    def children(self):
        """The point jobs of a sweep, in point order."""
        children = self.info.get("sweep", {}).get("children")
        if children is None:
            children = self.refresh().get("sweep", {}).get("children", [])
        return [Job(self.client, child["jobID"], None) for child in children]

    def summary(self):
        """A finished sweep's summary.csv: one row per point (varied values, status, final
        diagnostics, analysis numbers), as a DataFrame or a list of dicts."""
        return _table(self.text("summary.csv"))


def _api_error(response, url):
    retry_after = response.headers.get("Retry-After")
    try:
        retry_after = float(retry_after) if retry_after is not None else None
    except ValueError:
        retry_after = None
    try:
        problem = response.json()
    except ValueError:
        problem = (response.text or "")[:500]
    return ApiError(response.status_code, problem, url, retry_after)
