"""Canonicalisation with Google's Gemini image models (generateContent, REST).

Environment: ``GEMINI_API_KEY`` (or ``GOOGLE_API_KEY``), optionally
``DWNB_GEMINI_MODEL`` (default ``gemini-2.5-flash-image``) and
``DWNB_GEMINI_BASE_URL`` (default ``https://generativelanguage.googleapis.com``).
"""
from __future__ import annotations

import base64
import json
import os
import time

import numpy as np

from dwnb.image import from_image_bytes, to_png_bytes
from dwnb.stages import CanonicalImage, PoseEstimate
from dwnb.canonicalise.client import VLMError, parse_json, post
from dwnb.canonicalise.prompt import CANONICAL_PROMPT

DEFAULT_MODEL = "gemini-2.5-flash-image"
DEFAULT_BASE_URL = "https://generativelanguage.googleapis.com"


class GeminiCanonicaliser:
    """Sends the photo and the canonicalisation prompt to a Gemini image model."""

    name = "gemini"

    def __init__(self, api_key: str | None = None, model: str | None = None, base_url: str | None = None,
                 prompt: str = CANONICAL_PROMPT, timeout: float = 120.0, retries: int = 2, backoff: float = 2.0):
        key = api_key or os.environ.get("GEMINI_API_KEY") or os.environ.get("GOOGLE_API_KEY")
        if not key:
            raise VLMError("gemini: no API key: set GEMINI_API_KEY (or pass api_key=...), "
                           "or use the offline canonicaliser", None, "gemini")
        self._api_key: str = key
        self.model = model or os.environ.get("DWNB_GEMINI_MODEL", DEFAULT_MODEL)
        self.base_url = (base_url or os.environ.get("DWNB_GEMINI_BASE_URL", DEFAULT_BASE_URL)).rstrip("/")
        self.prompt = prompt
        self.timeout, self.retries, self.backoff = float(timeout), int(retries), float(backoff)

    def __repr__(self) -> str:  # never shows the key
        return f"GeminiCanonicaliser(model={self.model!r}, base_url={self.base_url!r})"

    def __call__(self, image: np.ndarray, pose: PoseEstimate | None = None) -> CanonicalImage:
        """The model's redrawing of `image` (the pose estimate is not needed: the model sees the person)."""
        start = time.perf_counter()
        body = json.dumps({
            "contents": [{"role": "user", "parts": [
                {"text": self.prompt},
                {"inline_data": {"mime_type": "image/png", "data": base64.b64encode(to_png_bytes(image)).decode()}},
            ]}],
            "generationConfig": {"responseModalities": ["TEXT", "IMAGE"]},
        }).encode()
        url = f"{self.base_url}/v1beta/models/{self.model}:generateContent"
        reply = post(url, body, {"Content-Type": "application/json", "x-goog-api-key": self._api_key},
                     provider="gemini", timeout=self.timeout, retries=self.retries, backoff=self.backoff,
                     secrets=[self._api_key])
        data = parse_json(reply.body, "gemini")
        picture = _first_image(data)
        out = from_image_bytes(picture, "gemini")
        return CanonicalImage(out, "gemini", self.prompt,
                              info={"model": self.model, "attempts": reply.attempts,
                               "seconds": round(time.perf_counter() - start, 3)})


def _first_image(data: dict) -> bytes:
    feedback = data.get("promptFeedback") or {}
    if isinstance(feedback, dict) and feedback.get("blockReason"):
        raise VLMError(f"gemini: the request was blocked ({feedback['blockReason']})", None, "gemini")
    candidates = data.get("candidates")
    if not isinstance(candidates, list) or not candidates:
        raise VLMError("gemini: the reply has no candidates", None, "gemini")
    texts = []
    for candidate in candidates:
        parts = ((candidate or {}).get("content") or {}).get("parts") or []
        for part in parts:
            if not isinstance(part, dict):
                continue
            inline = part.get("inlineData") or part.get("inline_data")
            if isinstance(inline, dict) and inline.get("data"):
                try:
                    return base64.b64decode(inline["data"], validate=True)
                except (ValueError, TypeError):
                    raise VLMError("gemini: the image data is not valid base64", None, "gemini") from None
            if isinstance(part.get("text"), str):
                texts.append(part["text"])
        reason = (candidate or {}).get("finishReason")
    said = f"; it said: {' '.join(texts)[:200]}" if texts else ""
    raise VLMError(f"gemini: the reply holds no image (finish reason {reason}){said}", None, "gemini")
