"""rotordem: a Python client of the rotordem rotor-dynamics service.

Submit a job, watch it, and read its results as numpy arrays with units::

    from rotordem import Client
    job = Client("http://127.0.0.1:8080").submit("api/examples/jeffcott_rub_sweep.json")
    job.wait(progress=lambda p: print(f"{p.speeds_done}/{p.speeds_total}"))
    orbit = job.series(2, "orbit", element="rotor")     # orbit["x"] [m] against orbit["t"] [s]
    job.download("rub.h5")                              # HDF5, resumable

Standard library HTTP (urllib) and numpy; xarray is optional (``to_xarray()``).
"""

from .client import Client, Job, JobDocument, Progress
from .errors import ApiError, JobFailed, RotordemError, WaitTimeout
from .series import Series

__version__ = "0.1.0"

__all__ = ["Client", "Job", "JobDocument", "Progress", "Series", "ApiError", "JobFailed",
           "RotordemError", "WaitTimeout", "__version__"]
