"""The HTTP client of the rotordem service (standard library ``urllib`` only).

>>> from rotordem import Client
>>> c = Client("http://127.0.0.1:8080")
>>> job = c.submit("api/examples/jeffcott_rub_sweep.json")
>>> job.wait(progress=lambda p: print(f"{p.fraction:.0%}"))
>>> orbit = job.series(0, "orbit", element="rotor")     # numpy arrays with units
"""

from __future__ import annotations

import gzip
import json
import os
import time
import urllib.error
import urllib.parse
import urllib.request
import uuid
from dataclasses import dataclass
from email.message import Message
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Union

from .errors import ApiError, JobFailed, RotordemError, WaitTimeout
from .series import Series

__all__ = ["Client", "Job", "Progress", "JobDocument"]

JobDocument = Union[Mapping[str, Any], str, "os.PathLike[str]"]
"""A job: the document as a dict, or the path of a JSON file."""

TERMINAL_STATES = ("succeeded", "failed", "cancelled")
SERIES_KINDS = {"orbit": "orbit", "poincare": "poincare", "contact-forces": "contact-forces",
                "contact_forces": "contact-forces", "contacts": "contact-forces"}


@dataclass(frozen=True)
class Progress:
    """What ``Job.wait(progress=...)`` passes to its callback whenever the job changes.

    Attributes:
        state: queued, running, cancelling, succeeded, failed or cancelled.
        speeds_done, speeds_total: speeds finished and in the job.
        fraction: speeds_done / speeds_total (0 to 1).
        seconds_left: the server's estimate (None when it has none).
        last_speed_rpm: the speed finished last [rpm] (None before the first).
        job: the whole job resource.
    """

    state: str
    speeds_done: int
    speeds_total: int
    fraction: float
    seconds_left: Optional[float]
    last_speed_rpm: Optional[float]
    job: Mapping[str, Any]

    @classmethod
    def of(cls, job: Mapping[str, Any]) -> "Progress":
        p = job.get("progress") or {}
        return cls(state=str(job.get("state", "")), speeds_done=int(p.get("speeds_done") or 0),
                   speeds_total=int(p.get("speeds_total") or 0),
                   fraction=float(p.get("fraction") or 0.0),
                   seconds_left=p.get("estimated_seconds_left"),
                   last_speed_rpm=p.get("last_speed_rpm"), job=job)


@dataclass
class _Response:
    status: int
    headers: Message
    body: bytes

    def header(self, name: str, default: str = "") -> str:
        value = self.headers.get(name)
        return default if value is None else str(value)

    def json(self) -> Any:
        return json.loads(self.body.decode("utf-8")) if self.body else None


class _NoRedirect(urllib.request.HTTPRedirectHandler):
    def redirect_request(self, *args: Any, **kwargs: Any) -> None:
        return None


def _retry_after(headers: Message) -> Optional[float]:
    value = headers.get("Retry-After")
    if value is None:
        return None
    try:
        return max(0.0, float(value))
    except ValueError:
        return None  # an HTTP date: not sent by rotordem


class Client:
    """A connection to one rotordem service.

    Args:
        url: the service's base URL, e.g. ``http://127.0.0.1:8080``.
        token: a bearer token, sent as ``Authorization: Bearer <token>`` (servers with tokens
            answer 401/403 problem+json without a valid one, raised as :class:`ApiError`).
        timeout: seconds to wait for each HTTP answer.
        retries: how many times an answer ``503`` with ``Retry-After`` (queue full, draining)
            is retried after waiting as told, at most ``max_retry_wait`` seconds a time.
    """

    def __init__(self, url: str = "http://127.0.0.1:8080", token: Optional[str] = None,
                 timeout: float = 30.0, retries: int = 5, max_retry_wait: float = 30.0) -> None:
        parsed = urllib.parse.urlsplit(url)
        if parsed.scheme not in ("http", "https") or not parsed.netloc:
            raise ValueError(f"url must be http(s)://host:port, got {url!r}")
        self.url = url.rstrip("/")
        self.token = token
        self.timeout = timeout
        self.retries = retries
        self.max_retry_wait = max_retry_wait
        self._opener = urllib.request.build_opener(_NoRedirect())
        self._openapi: Optional[Dict[str, Any]] = None

    # ---- transport ----

    def _url(self, path: str, query: Optional[Mapping[str, Any]] = None) -> str:
        url = path if path.startswith(("http://", "https://")) else self.url + path
        if query:
            items = [(k, v) for k, v in query.items() if v is not None]
            if items:
                url += ("&" if "?" in url else "?") + urllib.parse.urlencode(items)
        return url

    def request(self, method: str, path: str, body: Optional[bytes] = None,
                headers: Optional[Mapping[str, str]] = None,
                query: Optional[Mapping[str, Any]] = None, ok: Sequence[int] = (200,),
                retry: bool = True, stream: bool = False) -> Any:
        """Sends one request; returns the answer (``_Response``, or the open urllib response
        when ``stream``) if its status is in ``ok`` (and 304 when asked with If-None-Match),
        else raises :class:`ApiError`. A 503 with Retry-After is retried when ``retry``."""
        url = self._url(path, query)
        all_headers = {"Accept": "application/json, application/problem+json"}
        if not stream:
            all_headers["Accept-Encoding"] = "gzip"
        if self.token:
            all_headers["Authorization"] = "Bearer " + self.token
        all_headers.update(headers or {})
        attempt = 0
        while True:
            req = urllib.request.Request(url, data=body, headers=all_headers, method=method)
            try:
                raw = self._opener.open(req, timeout=self.timeout)
                status, response_headers = raw.status, raw.headers
            except urllib.error.HTTPError as e:
                raw, status, response_headers = e, e.code, e.headers
            except (urllib.error.URLError, OSError) as e:
                reason = getattr(e, "reason", e)
                raise RotordemError(f"cannot reach {self.url} ({method} {url}): {reason}") from e
            if stream and status in ok:
                return raw
            try:
                data = raw.read()
            finally:
                raw.close()
            if response_headers.get("Content-Encoding", "").lower() == "gzip":
                data = gzip.decompress(data)
            response = _Response(status, response_headers, data)
            if status in ok or (status == 304 and "If-None-Match" in all_headers):
                return response
            wait = _retry_after(response_headers)
            if status == 503 and retry and wait is not None and attempt < self.retries:
                attempt += 1
                time.sleep(min(wait, self.max_retry_wait))
                continue
            raise ApiError.from_response(status, data, response.header("Content-Type"), method,
                                         url, wait)

    def get_json(self, path: str, query: Optional[Mapping[str, Any]] = None) -> Any:
        """GET a JSON resource."""
        return self.request("GET", path, query=query).json()

    def openapi(self) -> Dict[str, Any]:
        """The service's OpenAPI document (``/v1/openapi.json``), fetched once."""
        if self._openapi is None:
            self._openapi = self.get_json("/v1/openapi.json")
        return self._openapi

    def advertises(self, path: str, method: str = "get", parameter: Optional[str] = None,
                   value: Optional[str] = None) -> bool:
        """Whether the OpenAPI document lists `path` (and its query `parameter`, with `value`
        in its enum when given). The client uses it to pick newer endpoints where they exist
        (``view=summary``, partial results) and today's otherwise."""
        try:
            doc = self.openapi()
        except RotordemError:
            return False
        op = (doc.get("paths", {}).get(path) or {}).get(method)
        if op is None:
            return False
        if parameter is None:
            return True
        params = list((doc["paths"][path].get("parameters") or [])) + list(
            op.get("parameters") or [])
        for p in params:
            if "$ref" in p:
                p = _resolve(doc, p["$ref"])
            if p.get("name") == parameter and p.get("in", "query") == "query":
                if value is None:
                    return True
                schema = p.get("schema") or {}
                if "$ref" in schema:
                    schema = _resolve(doc, schema["$ref"])
                allowed = schema.get("enum")
                if allowed is None and "const" in schema:
                    allowed = [schema["const"]]
                return allowed is None or value in allowed
        return False

    # ---- jobs ----

    def submit(self, job: JobDocument, idempotency_key: Optional[str] = None) -> "Job":
        """Submits a job (a dict, or the path of a JSON file) and returns it queued.

        An ``Idempotency-Key`` is always sent (a random one unless given), so a submission the
        client repeats after a ``503`` (queue full) is not queued twice. An invalid document
        raises :class:`ApiError` (422) with every error's JSON Pointer in ``pointers``.
        """
        if isinstance(job, (str, os.PathLike)):
            with open(job, "rb") as f:
                body = f.read()
        else:
            body = json.dumps(job).encode("utf-8")
        headers = {"Content-Type": "application/json",
                   "Idempotency-Key": idempotency_key or uuid.uuid4().hex}
        r = self.request("POST", "/v1/jobs", body=body, headers=headers, ok=(200, 201, 202))
        resource = r.json()
        return Job(self, resource["id"], resource, r.header("ETag") or None)

    def job(self, job_id: str) -> "Job":
        """An existing job by id (fetched once to check it exists)."""
        j = Job(self, job_id, {}, None)
        j.refresh()
        return j

    def jobs(self, state: Optional[Union[str, Sequence[str]]] = None,
             limit: int = 50) -> Iterator["Job"]:
        """Every job, newest first, following the pages; `state` filters (e.g. "running")."""
        query: Dict[str, Any] = {"limit": limit}
        if state:
            query["state"] = state if isinstance(state, str) else ",".join(state)
        path: Optional[str] = "/v1/jobs"
        while path:
            page = self.get_json(path, query)
            for resource in page.get("jobs", []):
                yield Job(self, resource["id"], resource, None)
            nxt = (page.get("links") or {}).get("next") or page.get("next")
            path, query = (nxt, {}) if isinstance(nxt, str) and nxt else (None, {})


def _resolve(doc: Mapping[str, Any], ref: str) -> Dict[str, Any]:
    node: Any = doc
    for part in ref.lstrip("#/").split("/"):
        node = node.get(part.replace("~1", "/").replace("~0", "~"), {})
    return dict(node)


class Job:
    """One job of a :class:`Client`. ``resource`` is the job resource last fetched."""

    def __init__(self, client: Client, job_id: str, resource: Mapping[str, Any],
                 etag: Optional[str]) -> None:
        self.client = client
        self.id = job_id
        self.resource: Dict[str, Any] = dict(resource)
        self._etag = etag
        self._result: Optional[Dict[str, Any]] = None

    def __repr__(self) -> str:
        return f"Job({self.id!r}, state={self.state!r})"

    @property
    def path(self) -> str:
        return "/v1/jobs/" + self.id

    @property
    def state(self) -> str:
        """The state when last fetched."""
        return str(self.resource.get("state", ""))

    @property
    def progress(self) -> Progress:
        """The progress when last fetched."""
        return Progress.of(self.resource)

    def refresh(self) -> bool:
        """Fetches the job with ``If-None-Match``; returns whether it changed (a 304 did not)."""
        headers = {"If-None-Match": self._etag} if self._etag else {}
        r = self.client.request("GET", self.path, headers=headers)
        if r.status == 304:
            return False
        self.resource = r.json()
        self._etag = r.header("ETag") or None
        return True

    def wait(self, progress: Optional[Callable[[Progress], None]] = None,
             timeout: Optional[float] = None, poll: float = 1.0,
             raise_on_failure: bool = True) -> "Job":
        """Polls until the job has finished; returns it.

        Args:
            progress: called with a :class:`Progress` each time the job changed (the polls send
                ``If-None-Match``: an unchanged job costs a 304 with no body).
            timeout: seconds before :class:`WaitTimeout` (None: no limit).
            poll: the longest pause between polls [s] (they start at 0.1 s and grow).
            raise_on_failure: raise :class:`JobFailed` for a failed or cancelled job.
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        pause = 0.1
        first = True
        while True:
            changed = self.refresh()
            if (changed or first) and progress is not None:
                progress(self.progress)
            first = False
            if self.state in TERMINAL_STATES:
                if self.state != "succeeded" and raise_on_failure:
                    raise JobFailed(self.resource)
                return self
            if deadline is not None and time.monotonic() + pause > deadline:
                raise WaitTimeout(self.resource, timeout or 0.0)
            time.sleep(pause)
            pause = min(poll, pause * 1.5)

    def result(self) -> Dict[str, Any]:
        """The JSON result (every speed: regime, period, evidence, run, Poincaré points)."""
        if self._result is None:
            self._result = self.client.get_json(self.path + "/result")
        return self._result

    def summary(self) -> Dict[str, Any]:
        """The result without the bulky per-point data: ``view=summary`` where the server
        advertises it in its OpenAPI document, else the full result."""
        if self.client.advertises("/v1/jobs/{id}/result", parameter="view", value="summary"):
            return dict(self.client.get_json(self.path + "/result", {"view": "summary"}))
        return self.result()

    def speeds(self, since: int = 0) -> Dict[str, Any]:
        """The speeds finished so far from index `since`: ``{"speeds": [...], "complete":
        bool}``. Uses ``GET /v1/jobs/{id}/speeds?since=N`` where the server advertises it
        (results while the job runs); otherwise the finished result (empty until then)."""
        if self.client.advertises("/v1/jobs/{id}/speeds"):
            return dict(self.client.get_json(self.path + "/speeds", {"since": since}))
        if self.state != "succeeded":
            self.refresh()
        if self.state != "succeeded":
            return {"speeds": [], "complete": False}
        return {"speeds": self.result().get("speeds", [])[since:], "complete": True}

    def series(self, k: int, kind: str = "orbit", element: Optional[str] = None,
               start: int = 0, count: Optional[int] = None,
               stride: int = 1) -> Union[Series, Dict[str, Series]]:
        """Series of speed index `k` as numpy arrays with units.

        Args:
            k: the speed's index in run order (``result()["speeds"][k]``).
            kind: ``orbit``, ``poincare`` or ``contact-forces``.
            element: the element (or contact pair ``inner:outer``); None: every series of that
                kind, as ``{name: Series}``.
            start, count, stride: samples start, start + stride, ... (count None: all).

        The server caps the samples of one answer; the pages are followed until done.
        """
        segment = SERIES_KINDS.get(kind)
        if segment is None:
            raise ValueError(f"kind must be one of orbit, poincare, contact-forces; got {kind!r}")
        if element is None:
            probe = self.client.get_json(f"{self.path}/speeds/{k}/{segment}",
                                         {"start": 0, "count": 1})
            return {name: self._one_series(k, segment, name, start, count, stride)
                    for name in probe.get("series", {})}
        return self._one_series(k, segment, element, start, count, stride)

    def _one_series(self, k: int, segment: str, name: str, start: int, count: Optional[int],
                    stride: int) -> Series:
        pages: List[Mapping[str, Any]] = []
        query: Dict[str, Any] = {"element": name, "start": start, "stride": stride}
        remaining = count
        speed_rpm: Optional[float] = None
        while True:
            if remaining is not None:
                query["count"] = remaining
            body = self.client.get_json(f"{self.path}/speeds/{k}/{segment}", query)
            speed_rpm = body.get("speed_rpm")
            entry = body["series"][name]
            pages.append(entry)
            got = int(entry.get("count", 0))
            if remaining is not None:
                remaining -= got
            nxt = entry.get("next_start")
            if nxt is None or got == 0 or (remaining is not None and remaining <= 0):
                break
            query["start"] = nxt
        return Series.from_pages(name, segment, k, speed_rpm, pages)

    def download(self, path: Union[str, "os.PathLike[str]"], resume: bool = True,
                 chunk_bytes: int = 1 << 20) -> str:
        """Downloads the HDF5 result to `path`; returns the path.

        The bytes go to ``PATH.part`` first (with its ETag in ``PATH.part.etag``); an
        interrupted download is resumed with ``Range`` and ``If-Range`` (a changed file is
        downloaded again from the start), and ``PATH`` appears only when complete.
        """
        target = os.fspath(path)
        part, etag_file = target + ".part", target + ".part.etag"
        offset = 0
        headers: Dict[str, str] = {}
        if resume and os.path.exists(part) and os.path.exists(etag_file):
            with open(etag_file) as f:
                etag = f.read().strip()
            offset = os.path.getsize(part)
            if etag and offset > 0:
                headers = {"Range": f"bytes={offset}-", "If-Range": etag}
        try:
            raw = self.client.request("GET", self.path + "/result.h5", headers=headers,
                                      ok=(200, 206), stream=True)
        except ApiError as e:
            if e.status != 416 or not headers:
                raise
            # The part file is not shorter than the file (whole, or of another file): start over.
            os.remove(part)
            return self.download(path, resume=False, chunk_bytes=chunk_bytes)
        with raw:
            status = raw.status
            total = _content_total(raw.headers, status, offset)
            mode = "ab" if status == 206 else "wb"
            if status == 200:
                offset = 0
            with open(etag_file, "w") as f:
                f.write(raw.headers.get("ETag", ""))
            with open(part, mode) as out:
                while True:
                    data = raw.read(chunk_bytes)
                    if not data:
                        break
                    out.write(data)
        size = os.path.getsize(part)
        if total is not None and size != total:
            raise RotordemError(f"download of {self.id} stopped at {size} of {total} bytes; "
                                f"call download() again to resume")
        os.replace(part, target)
        os.remove(etag_file)
        return target

    def cancel(self) -> Dict[str, Any]:
        """Cancels the job (queued: at once; running: it stops within a few thousand steps).
        A finished job raises :class:`ApiError` 409."""
        r = self.client.request("POST", self.path + "/cancel", ok=(200, 202))
        self.resource = r.json()
        self._etag = None
        return self.resource

    def delete(self) -> None:
        """Deletes a finished job and its files (409 while it is queued or running)."""
        self.client.request("DELETE", self.path, ok=(204,))

    def to_xarray(self) -> Any:
        """The per-speed summary as an ``xarray.Dataset`` over the dimension ``speed_rpm``:
        regime, period, confidence, lyapunov_per_revolution, zero_one_k (needs xarray)."""
        try:
            import numpy as np
            import xarray as xr
        except ImportError as e:  # pragma: no cover - depends on the machine
            raise ImportError("to_xarray() needs xarray (Debian: apt-get install "
                              "python3-xarray)") from e
        speeds = self.summary().get("speeds", [])

        def column(get: Callable[[Mapping[str, Any]], Any]) -> Any:
            return np.array([np.nan if get(s) is None else get(s) for s in speeds], dtype=float)

        evidence: Callable[[Mapping[str, Any], str], Any] = \
            lambda s, key: (s.get("evidence") or {}).get(key)
        rpm = column(lambda s: s.get("rpm"))
        data = {
            "regime": ("speed_rpm", np.array([s.get("regime") or "" for s in speeds], dtype=object),
                       {"long_name": "motion regime"}),
            "period": ("speed_rpm", column(lambda s: s.get("period")),
                       {"units": "1", "long_name": "period of the Poincare map in revolutions"}),
            "confidence": ("speed_rpm", column(lambda s: s.get("confidence")),
                           {"units": "1", "long_name": "confidence of the classification"}),
            "lyapunov_per_revolution": (
                "speed_rpm", column(lambda s: evidence(s, "lyapunov_per_revolution")),
                {"units": "revolution-1", "long_name": "largest Lyapunov exponent"}),
            "zero_one_k": ("speed_rpm", column(lambda s: evidence(s, "zero_one_k")),
                           {"units": "1", "long_name": "0-1 test for chaos, K"}),
        }
        return xr.Dataset(data, coords={"speed_rpm": ("speed_rpm", rpm,
                                                      {"units": "rpm", "long_name": "shaft speed"})},
                          attrs={"job": self.id})


def _content_total(headers: Message, status: int, offset: int) -> Optional[int]:
    """The whole file's size from Content-Range (206) or Content-Length (200)."""
    if status == 206:
        value = headers.get("Content-Range", "")
        if "/" in value and not value.endswith("*"):
            return int(value.rsplit("/", 1)[1])
        return None
    length = headers.get("Content-Length")
    return int(length) if length is not None else None

