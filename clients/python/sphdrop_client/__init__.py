"""sphdrop_client: a Python client of the sphdrop job service (OGC API - Processes).

    from sphdrop_client import Client
    client = Client("http://127.0.0.1:8080", token="...")
    job = client.submit({"initial": {"lattice": [20, 20]}, "time": {"steps": 4000}})
    job.wait(progress=lambda s: print(s["progress"], "%"))
    df = job.energy()
"""

from .client import Client, Job, FINAL, RUN_PROCESS, SWEEP_PROCESS
from .errors import ApiError, JobFailed

__all__ = ["Client", "Job", "ApiError", "JobFailed", "FINAL", "RUN_PROCESS", "SWEEP_PROCESS"]
__version__ = "0.1.0"
