"""Errors of the sphdrop client: every failed request raises ApiError carrying the server's
problem+json document (RFC 9457); a job that ends failed or dismissed raises JobFailed from
Job.wait()."""


class ApiError(Exception):
    """A request the service refused or could not serve.

    Attributes: status (HTTP status), type, title, detail, errors (the per-field problems of a
    400: [{"pointer": "/inputs/kernel/adke/k", "detail": "must be in (0, 10]"}]), problem (the
    whole document), retry_after (seconds, when the server sent Retry-After), url.
    """

    def __init__(self, status, problem, url="", retry_after=None):
        self.status = status
        self.problem = problem if isinstance(problem, dict) else {}
        self.type = self.problem.get("type", "")
        self.title = self.problem.get("title", "")
        self.detail = self.problem.get("detail", "") or (problem if isinstance(problem, str) else "")
        self.errors = list(self.problem.get("errors", []) or [])
        self.url = url
        self.retry_after = retry_after
        super().__init__(self._text())

    def _text(self):
        text = "HTTP %d" % self.status
        if self.title:
            text += " " + self.title
        if self.detail:
            text += ": " + self.detail
        for e in self.errors:
            where = e.get("pointer", e.get("parameter", ""))
            text += "\n  %s: %s" % (where or "/", e.get("detail", ""))
        return text


class JobFailed(Exception):
    """Job.wait(check=True) on a job that ended failed or dismissed.

    Attributes: job (the Job), status ("failed" or "dismissed"), kind (failure.kind: input,
    numerical, resource, timeout, internal), reason.
    """

    def __init__(self, job, info):
        self.job = job
        self.info = info
        self.status = info.get("status", "")
        failure = info.get("failure") or {}
        self.kind = failure.get("kind", "")
        self.reason = failure.get("reason", info.get("message", ""))
        what = "job %s %s" % (job.id, self.status)
        if self.kind:
            what += " (%s)" % self.kind
        super().__init__(what + (": " + self.reason if self.reason else ""))
