"""The hosted canonicalisers against a local server that answers as the providers'
API references document (success, error statuses, timeouts, malformed bodies)."""
from __future__ import annotations

import base64
import email.parser
import email.policy
import io
import json
import logging
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import numpy as np
import pytest
from PIL import Image

from dwnb.image import load_image
from dwnb.stages import Canonicaliser
from dwnb.canonicalise import CANONICAL_PROMPT, GeminiCanonicaliser, OpenAICanonicaliser, VLMError

KEY = "sk-test-SECRET-123456"


def png(w=96, h=128, colour=(200, 30, 30)) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", (w, h), colour).save(buf, format="PNG")
    return buf.getvalue()


class Server:
    """Scripted replies: each is (status, json-or-bytes, delay seconds, headers)."""

    def __init__(self):
        self.replies, self.requests = [], []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):
                pass

            def do_POST(self):
                length = int(self.headers.get("Content-Length", 0))
                outer.requests.append({"path": self.path, "headers": {k.lower(): v for k, v in self.headers.items()},
                                       "body": self.rfile.read(length)})
                status, body, delay, headers = outer.replies.pop(0) if outer.replies else (500, b"no reply", 0, {})
                if delay:
                    time.sleep(delay)
                data = body if isinstance(body, bytes) else json.dumps(body).encode()
                try:
                    self.send_response(status)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    for k, v in headers.items():
                        self.send_header(k, v)
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}"
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()

    def reply(self, status, body, delay=0.0, headers=None):
        self.replies.append((status, body, delay, headers or {}))

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture
def server():
    s = Server()
    yield s
    s.close()


@pytest.fixture
def photo():
    return load_image(np.full((160, 120, 3), 90, np.uint8))


def gemini_ok(image_bytes=None):
    return {"candidates": [{"content": {"role": "model", "parts": [
        {"text": "Here is the image."},
        {"inlineData": {"mimeType": "image/png", "data": base64.b64encode(image_bytes or png()).decode()}}]},
        "finishReason": "STOP", "index": 0}],
        "usageMetadata": {"promptTokenCount": 1290, "candidatesTokenCount": 1290, "totalTokenCount": 2580},
        "modelVersion": "gemini-2.5-flash-image"}


def gemini(server, **kw):
    return GeminiCanonicaliser(api_key=KEY, base_url=server.url, backoff=0.01, **kw)


def openai(server, **kw):
    return OpenAICanonicaliser(api_key=KEY, base_url=server.url + "/v1", backoff=0.01, **kw)


# ------------------------------------------------------------------------------- Gemini
def test_gemini_request_and_success(server, photo):
    server.reply(200, gemini_ok(png(64, 80)))
    backend = gemini(server, model="gemini-test-image")
    assert isinstance(backend, Canonicaliser)
    result = backend(photo)
    assert result.method == "gemini" and result.image.shape == (80, 64, 3)
    assert result.info["model"] == "gemini-test-image" and result.info["attempts"] == 1
    req = server.requests[0]
    assert req["path"] == "/v1beta/models/gemini-test-image:generateContent"
    assert req["headers"]["x-goog-api-key"] == KEY
    body = json.loads(req["body"])
    parts = body["contents"][0]["parts"]
    assert parts[0]["text"] == CANONICAL_PROMPT
    sent = Image.open(io.BytesIO(base64.b64decode(parts[1]["inline_data"]["data"])))
    assert parts[1]["inline_data"]["mime_type"] == "image/png" and sent.size == (120, 160)
    assert body["generationConfig"]["responseModalities"] == ["TEXT", "IMAGE"]


def test_gemini_accepts_snake_case_inline_data(server, photo):
    reply = gemini_ok()
    part = reply["candidates"][0]["content"]["parts"][1]
    part["inline_data"] = {"mime_type": "image/png", "data": part.pop("inlineData")["data"]}
    server.reply(200, reply)
    assert gemini(server)(photo).image.shape == (128, 96, 3)


@pytest.mark.parametrize("status, error, message", [
    (400, {"code": 400, "message": "Image input is not supported.", "status": "INVALID_ARGUMENT"},
     "HTTP 400: Image input is not supported. (INVALID_ARGUMENT)"),
    (403, {"code": 403, "message": "Method doesn't allow unregistered callers.", "status": "PERMISSION_DENIED"},
     "HTTP 403"),
])
def test_gemini_client_errors_are_not_retried(server, photo, status, error, message):
    server.reply(status, {"error": error})
    with pytest.raises(VLMError) as err:
        gemini(server)(photo)
    assert message in str(err.value) and err.value.status == status
    assert len(server.requests) == 1


def test_gemini_retries_rate_limits_then_succeeds(server, photo):
    server.reply(429, {"error": {"code": 429, "message": "Resource has been exhausted.", "status": "RESOURCE_EXHAUSTED"}},
                 headers={"Retry-After": "0"})
    server.reply(503, {"error": {"code": 503, "message": "The model is overloaded.", "status": "UNAVAILABLE"}})
    server.reply(200, gemini_ok())
    result = gemini(server, retries=2)(photo)
    assert result.info["attempts"] == 3 and len(server.requests) == 3


def test_gemini_gives_up_after_bounded_retries(server, photo):
    for _ in range(3):
        server.reply(500, {"error": {"code": 500, "message": "Internal error.", "status": "INTERNAL"}})
    with pytest.raises(VLMError, match=r"HTTP 500: Internal error.*after 3 attempts"):
        gemini(server, retries=2)(photo)
    assert len(server.requests) == 3


def test_gemini_timeout(server, photo):
    server.reply(200, gemini_ok(), delay=1.0)
    server.reply(200, gemini_ok(), delay=1.0)
    start = time.perf_counter()
    with pytest.raises(VLMError, match="no answer within 0.3 s"):
        gemini(server, timeout=0.3, retries=1)(photo)
    assert time.perf_counter() - start < 5  # bounded: two attempts of 0.3 s plus backoff


@pytest.mark.parametrize("body, message", [
    (b"<html>502 Bad Gateway</html>", "not JSON"),
    ({"candidates": []}, "no candidates"),
    ({"promptFeedback": {"blockReason": "SAFETY"}}, r"blocked \(SAFETY\)"),
    ({"candidates": [{"content": {"parts": [{"text": "I cannot help with that."}]}, "finishReason": "STOP"}]},
     "holds no image.*I cannot help with that"),
    ({"candidates": [{"content": {"parts": [{"inlineData": {"mimeType": "image/png", "data": "%%%"}}]}}]},
     "not valid base64"),
    ({"candidates": [{"content": {"parts": [{"inlineData": {"mimeType": "image/png",
                                                            "data": base64.b64encode(b"not a png").decode()}}]}}]},
     "not an image"),
])
def test_gemini_malformed_replies(server, photo, body, message):
    server.reply(200, body)
    with pytest.raises((VLMError, ValueError), match=message):
        gemini(server)(photo)


def test_missing_keys_say_what_to_set(monkeypatch):
    for var in ("GEMINI_API_KEY", "GOOGLE_API_KEY", "OPENAI_API_KEY"):
        monkeypatch.delenv(var, raising=False)
    with pytest.raises(VLMError, match="set GEMINI_API_KEY"):
        GeminiCanonicaliser()
    with pytest.raises(VLMError, match="set OPENAI_API_KEY"):
        OpenAICanonicaliser()


def test_environment_configuration(monkeypatch, server, photo):
    monkeypatch.setenv("GEMINI_API_KEY", KEY)
    monkeypatch.setenv("DWNB_GEMINI_MODEL", "gemini-env-model")
    monkeypatch.setenv("DWNB_GEMINI_BASE_URL", server.url)
    server.reply(200, gemini_ok())
    GeminiCanonicaliser(backoff=0.01)(photo)
    assert server.requests[0]["path"] == "/v1beta/models/gemini-env-model:generateContent"


def test_keys_never_appear_in_errors_logs_or_repr(server, photo, caplog):
    caplog.set_level(logging.DEBUG, logger="dwnb.canonicalise")
    server.reply(500, {"error": {"message": f"bad key {KEY}", "status": "INTERNAL"}})
    server.reply(401, {"error": {"message": f"Incorrect API key provided: {KEY}", "type": "invalid_request_error"}})
    with pytest.raises(VLMError) as err:
        gemini(server, retries=1)(photo)
    assert KEY not in str(err.value) and "[redacted]" in str(err.value)
    assert KEY not in caplog.text
    assert KEY not in repr(gemini(server)) and KEY not in repr(openai(server))


# ------------------------------------------------------------------------------- OpenAI
def test_openai_request_and_success(server, photo):
    server.reply(200, {"created": 1713833628, "data": [{"b64_json": base64.b64encode(png(70, 90)).decode()}],
                       "usage": {"total_tokens": 100, "input_tokens": 50, "output_tokens": 50}})
    result = openai(server, model="gpt-image-test")(photo)
    assert result.method == "openai" and result.image.shape == (90, 70, 3)
    req = server.requests[0]
    assert req["path"] == "/v1/images/edits"
    assert req["headers"]["authorization"] == f"Bearer {KEY}"
    assert req["headers"]["content-type"].startswith("multipart/form-data; boundary=")
    message = email.parser.BytesParser(policy=email.policy.HTTP).parsebytes(
        b"Content-Type: " + req["headers"]["content-type"].encode() + b"\r\n\r\n" + req["body"])
    form = {part.get_param("name", header="content-disposition"): part for part in message.iter_parts()}
    assert form["model"].get_content().strip() == "gpt-image-test"
    assert form["prompt"].get_content().strip() == CANONICAL_PROMPT and form["n"].get_content().strip() == "1"
    assert form["image"].get_filename() == "photo.png"
    sent = Image.open(io.BytesIO(form["image"].get_payload(decode=True)))
    assert sent.size == (120, 160)


@pytest.mark.parametrize("status, body, message", [
    (400, {"error": {"message": "Invalid image file or mode.", "type": "invalid_request_error",
                     "param": "image", "code": "invalid_image_format"}},
     "HTTP 400: Invalid image file or mode. (invalid_request_error)"),
    (401, {"error": {"message": "Incorrect API key provided.", "type": "invalid_request_error", "param": None,
                     "code": "invalid_api_key"}}, "HTTP 401"),
])
def test_openai_errors(server, photo, status, body, message):
    server.reply(status, body)
    with pytest.raises(VLMError) as err:
        openai(server)(photo)
    assert message in str(err.value) and len(server.requests) == 1


def test_openai_retry_and_timeout(server, photo):
    server.reply(429, {"error": {"message": "Rate limit reached.", "type": "requests", "code": "rate_limit_exceeded"}})
    server.reply(200, {"created": 1, "data": [{"b64_json": base64.b64encode(png()).decode()}]})
    assert openai(server)(photo).info["attempts"] == 2
    server.reply(200, {"created": 1, "data": []}, delay=1.0)
    with pytest.raises(VLMError, match="no answer within 0.2 s"):
        openai(server, timeout=0.2, retries=0)(photo)


@pytest.mark.parametrize("body, message", [
    ({"created": 1, "data": []}, "no image data"),
    ({"created": 1, "data": [{"url": "https://example.invalid/x.png"}]}, "no b64_json"),
    (b"garbage", "not JSON"),
])
def test_openai_malformed(server, photo, body, message):
    server.reply(200, body)
    with pytest.raises(VLMError, match=message):
        openai(server)(photo)


def test_unreachable_server(photo):
    backend = GeminiCanonicaliser(api_key=KEY, base_url="http://127.0.0.1:9", retries=0, timeout=2)
    with pytest.raises(VLMError, match="cannot connect"):
        backend(photo)
