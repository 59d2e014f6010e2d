"""A small HTTP client for hosted models: timeouts, bounded retries, clear errors,
and secrets kept out of every message (standard library only)."""
from __future__ import annotations

import json
import logging
import socket
import time
import urllib.error
import urllib.request
import uuid
from collections.abc import Sequence
from dataclasses import dataclass

log = logging.getLogger("dwnb.canonicalise")

RETRY_STATUSES = {408, 429, 500, 502, 503, 504}


class VLMError(RuntimeError):
    """A hosted model could not produce the image; ``status`` is the HTTP status if any."""

    def __init__(self, message: str, status: int | None = None, provider: str = ""):
        self.status = status
        self.provider = provider
        super().__init__(message)


@dataclass(frozen=True)
class Response:
    status: int
    body: bytes
    attempts: int


def redact(text: str, secrets: Sequence[str | None]) -> str:
    for s in secrets:
        if s:
            text = text.replace(s, "[redacted]")
    return text


def multipart(fields: dict[str, str], files: dict[str, tuple[str, bytes, str]]) -> tuple[bytes, str]:
    """multipart/form-data body and its content type. files: name -> (filename, data, mime)."""
    boundary = "dwnb-" + uuid.uuid4().hex
    out = bytearray()
    for name, value in fields.items():
        out += (f"--{boundary}\r\nContent-Disposition: form-data; name=\"{name}\"\r\n\r\n{value}\r\n").encode()
    for name, (filename, data, mime) in files.items():
        out += (f"--{boundary}\r\nContent-Disposition: form-data; name=\"{name}\"; filename=\"{filename}\"\r\n"
                f"Content-Type: {mime}\r\n\r\n").encode()
        out += data + b"\r\n"
    out += f"--{boundary}--\r\n".encode()
    return bytes(out), f"multipart/form-data; boundary={boundary}"


def post(url: str, body: bytes, headers: dict[str, str], *, provider: str, timeout: float, retries: int,
         backoff: float, secrets: Sequence[str | None] = ()) -> Response:
    """POST with up to ``retries`` retries on timeouts, connection errors and 408/429/5xx
    (exponential backoff from ``backoff`` s, or the server's Retry-After up to 30 s)."""
    last: VLMError | None = None
    for attempt in range(1, retries + 2):
        request = urllib.request.Request(url, data=body, headers=headers, method="POST")
        try:
            with urllib.request.urlopen(request, timeout=timeout) as reply:
                return Response(reply.status, reply.read(), attempt)
        except urllib.error.HTTPError as exc:
            detail = _error_message(exc.read())
            last = VLMError(redact(f"{provider}: HTTP {exc.code}: {detail}", secrets), exc.code, provider)
            if exc.code not in RETRY_STATUSES:
                raise last from None
            wait = _retry_after(exc.headers.get("Retry-After"), backoff * 2 ** (attempt - 1))
        except (TimeoutError, socket.timeout):
            last = VLMError(f"{provider}: no answer within {timeout:g} s", None, provider)
            wait = backoff * 2 ** (attempt - 1)
        except urllib.error.URLError as exc:
            reason = exc.reason
            if isinstance(reason, (TimeoutError, socket.timeout)):
                last = VLMError(f"{provider}: no answer within {timeout:g} s", None, provider)
            else:
                last = VLMError(redact(f"{provider}: cannot connect ({reason})", secrets), None, provider)
            wait = backoff * 2 ** (attempt - 1)
        if attempt <= retries:
            log.info("%s: attempt %d failed (%s); retrying in %.1f s", provider, attempt, last, wait)
            time.sleep(wait)
    raise VLMError(f"{last} (after {retries + 1} attempts)", last.status if last else None, provider)


def _retry_after(header: str | None, default: float) -> float:
    try:
        return min(30.0, max(0.0, float(header))) if header is not None else default
    except ValueError:
        return default


def _error_message(body: bytes) -> str:
    """The provider's own error message (both Gemini and OpenAI use {"error": {"message": ...}})."""
    try:
        data = json.loads(body.decode("utf-8"))
        err = data.get("error", {}) if isinstance(data, dict) else {}
        message = err.get("message") if isinstance(err, dict) else None
        status = err.get("status") or err.get("type") if isinstance(err, dict) else None
        if message:
            return f"{message} ({status})" if status else str(message)
    except (UnicodeDecodeError, json.JSONDecodeError, AttributeError):
        pass
    text = body[:200].decode("utf-8", "replace").strip()
    return text or "no details"


def parse_json(body: bytes, provider: str) -> dict:
    try:
        data = json.loads(body.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        raise VLMError(f"{provider}: the reply is not JSON", None, provider) from None
    if not isinstance(data, dict):
        raise VLMError(f"{provider}: the reply is not a JSON object", None, provider)
    return data
