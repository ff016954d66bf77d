"""Errors of the client: the API's own (with its stable code and the HTTP status) and transport failures."""
from typing import Optional


class RoadmapError(Exception):
    """Base class of every error this client raises."""


class ApiError(RoadmapError):
    """The server answered with an error body {"error": {"code", "message"}} (docs/http.md, "Errors")."""

    def __init__(self, code: str, message: str, http_status: int, retry_after: Optional[float] = None):
        super().__init__("%s: %s (HTTP %d)" % (code, message, http_status))
        self.code = code
        self.message = message
        self.http_status = http_status
        self.retry_after = retry_after  # seconds, from Retry-After (503 only)

    @classmethod
    def from_body(cls, body: dict, http_status: int, retry_after: Optional[float] = None) -> "ApiError":
        err = body.get("error") if isinstance(body, dict) else None
        if not isinstance(err, dict):
            return cls("http_%d" % http_status, "the server answered without an error body", http_status, retry_after)
        return cls(str(err.get("code", "unknown")), str(err.get("message", "")), http_status, retry_after)


class TransportError(RoadmapError):
    """No usable answer: connection refused or reset, a timeout, or a body that is not JSON."""


class InvalidRequest(RoadmapError, ValueError):
    """Refused by the client before anything is sent: a value the server would refuse with a 400.

    field: the offending field as the server names it (`half_extents[1]` in an obstacle, `obstacles[3].points`
    in a request); code: the server's code for the same refusal (`invalid_field`, `too_many_points`,
    `too_many_obstacles`)."""

    def __init__(self, field: str, detail: str, code: str = "invalid_field"):
        super().__init__("%s %s" % (field, detail))
        self.field = field
        self.detail = detail          # what is wrong with it ("must be positive, got 0.0")
        self.code = code
        self.message = "%s %s" % (field, detail)
