"""Exceptions of the rotordem client.

Every error answer of the service is ``application/problem+json`` (RFC 9457); the client raises it
as :class:`ApiError` with its fields, including every JSON Pointer of an invalid document.
"""

from __future__ import annotations

import json
from typing import Any, Dict, List, Mapping, Optional

__all__ = ["RotordemError", "ApiError", "JobFailed", "WaitTimeout"]


class RotordemError(Exception):
    """Base class of every exception this package raises."""


class ApiError(RotordemError):
    """An HTTP error answer of the service.

    Attributes:
        status: the HTTP status (422, 404, 409, 503, ...).
        title: the problem's title ("Invalid job document").
        detail: the problem's detail (what exactly went wrong).
        type: the problem type (``/v1/problems/invalid-job``); ``slug`` is its last segment.
        errors: the problem's ``errors`` list, e.g. ``[{"pointer": "/scene/elements/0/mass",
            "message": "must be >= 0, got -1"}]`` (query parameters and headers have
            ``parameter`` / ``header`` instead of ``pointer``).
        pointers: the JSON Pointers of ``errors``, in order.
        problem: the whole problem document (extensions such as ``state`` included).
        retry_after: the ``Retry-After`` header in seconds, when the answer had one.
    """

    def __init__(self, status: int, problem: Mapping[str, Any], method: str = "",
                 url: str = "", retry_after: Optional[float] = None) -> None:
        self.status = status
        self.problem: Dict[str, Any] = dict(problem)
        self.title: str = str(problem.get("title", ""))
        self.detail: str = str(problem.get("detail", ""))
        self.type: str = str(problem.get("type", "about:blank"))
        raw_errors = problem.get("errors", [])
        self.errors: List[Dict[str, Any]] = [dict(e) for e in raw_errors
                                             if isinstance(e, Mapping)]
        self.pointers: List[str] = [str(e["pointer"]) for e in self.errors if "pointer" in e]
        self.method = method
        self.url = url
        self.retry_after = retry_after
        super().__init__(self._message())

    @property
    def slug(self) -> str:
        """The last segment of the problem type, e.g. ``invalid-job``."""
        return self.type.rsplit("/", 1)[-1]

    def _message(self) -> str:
        head = f"{self.status} {self.title}".strip()
        if self.detail:
            head += f": {self.detail}"
        lines = [head]
        for e in self.errors:
            where = e.get("pointer", e.get("parameter", e.get("header", "")))
            lines.append(f"  {where}: {e.get('message', '')}")
        if self.method or self.url:
            lines.append(f"  ({self.method} {self.url})")
        return "\n".join(lines)

    @classmethod
    def from_response(cls, status: int, body: bytes, content_type: str, method: str, url: str,
                      retry_after: Optional[float]) -> "ApiError":
        """Builds the error from an HTTP answer (a non-problem body becomes the detail)."""
        problem: Dict[str, Any]
        try:
            parsed = json.loads(body.decode("utf-8")) if body else {}
            problem = parsed if isinstance(parsed, dict) else {"detail": str(parsed)}
        except (UnicodeDecodeError, json.JSONDecodeError):
            problem = {"detail": body[:500].decode("utf-8", "replace")}
        if "problem+json" not in content_type and "title" not in problem:
            problem.setdefault("title", f"HTTP {status}")
        problem.setdefault("status", status)
        return cls(status, problem, method, url, retry_after)


class JobFailed(RotordemError):
    """``Job.wait()`` found the job ``failed`` or ``cancelled``.

    Attributes:
        job: the job resource (``state``, ``error`` with ``reason`` and ``errors``).
        reason: ``error.reason`` of a failed job ("" for a cancelled one).
    """

    def __init__(self, job: Mapping[str, Any]) -> None:
        self.job: Dict[str, Any] = dict(job)
        error = job.get("error") or {}
        self.reason: str = str(error.get("reason", "")) if isinstance(error, Mapping) else ""
        state = job.get("state", "?")
        text = f"job {job.get('id', '?')} {state}"
        super().__init__(text + (f": {self.reason}" if self.reason else ""))


class WaitTimeout(RotordemError):
    """``Job.wait(timeout=...)`` ran out of time; ``job`` is the last resource seen."""

    def __init__(self, job: Mapping[str, Any], timeout: float) -> None:
        self.job: Dict[str, Any] = dict(job)
        super().__init__(f"job {job.get('id', '?')} still {job.get('state', '?')} "
                         f"after {timeout:g} s")
