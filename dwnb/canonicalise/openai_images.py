"""Canonicalisation with an OpenAI-compatible images API (``POST /images/edits``).

Environment: ``OPENAI_API_KEY``, optionally ``DWNB_OPENAI_IMAGE_MODEL`` (default
``gpt-image-1``), ``OPENAI_BASE_URL`` (default ``https://api.openai.com/v1``; any
compatible server) and ``DWNB_OPENAI_IMAGE_SIZE`` (default ``1024x1536``).
"""
from __future__ import annotations

import base64
import os
import time

import numpy as np

from dwnb.image import from_image_bytes, to_png_bytes
from dwnb.stages import CanonicalImage, PoseEstimate
from dwnb.canonicalise.client import VLMError, multipart, parse_json, post
from dwnb.canonicalise.prompt import CANONICAL_PROMPT

DEFAULT_MODEL = "gpt-image-1"
DEFAULT_BASE_URL = "https://api.openai.com/v1"
DEFAULT_SIZE = "1024x1536"  # portrait: a standing person


class OpenAICanonicaliser:
    """Sends the photo to the images edit endpoint with the canonicalisation prompt."""

    name = "openai"

    def __init__(self, api_key: str | None = None, model: str | None = None, base_url: str | None = None,
                 size: str | None = None, prompt: str = CANONICAL_PROMPT, timeout: float = 180.0,
                 retries: int = 2, backoff: float = 2.0):
        self._api_key = api_key or os.environ.get("OPENAI_API_KEY")
        if not self._api_key:
            raise VLMError("openai: no API key: set OPENAI_API_KEY (or pass api_key=...), "
                           "or use the offline canonicaliser", None, "openai")
        self.model = model or os.environ.get("DWNB_OPENAI_IMAGE_MODEL", DEFAULT_MODEL)
        self.base_url = (base_url or os.environ.get("OPENAI_BASE_URL", DEFAULT_BASE_URL)).rstrip("/")
        self.size = size or os.environ.get("DWNB_OPENAI_IMAGE_SIZE", DEFAULT_SIZE)
        self.prompt = prompt
        self.timeout, self.retries, self.backoff = float(timeout), int(retries), float(backoff)

    def __repr__(self) -> str:  # never shows the key
        return f"OpenAICanonicaliser(model={self.model!r}, base_url={self.base_url!r})"

    def __call__(self, image: np.ndarray, pose: PoseEstimate | None = None) -> CanonicalImage:
        """The model's redrawing of `image` (the pose estimate is not needed: the model sees the person)."""
        start = time.perf_counter()
        body, content_type = multipart(
            {"model": self.model, "prompt": self.prompt, "n": "1", "size": self.size},
            {"image": ("photo.png", to_png_bytes(image), "image/png")})
        reply = post(f"{self.base_url}/images/edits", body,
                     {"Content-Type": content_type, "Authorization": f"Bearer {self._api_key}"},
                     provider="openai", timeout=self.timeout, retries=self.retries, backoff=self.backoff,
                     secrets=[self._api_key])
        data = parse_json(reply.body, "openai")
        items = data.get("data")
        if not isinstance(items, list) or not items or not isinstance(items[0], dict):
            raise VLMError("openai: the reply has no image data", None, "openai")
        b64 = items[0].get("b64_json")
        if not isinstance(b64, str):
            raise VLMError("openai: the reply has no b64_json image (is response_format url?)", None, "openai")
        try:
            raw = base64.b64decode(b64, validate=True)
        except (ValueError, TypeError):
            raise VLMError("openai: the image data is not valid base64", None, "openai") from None
        out = from_image_bytes(raw, "openai")
        return CanonicalImage(out, "openai", self.prompt,
                              info={"model": self.model, "size": self.size, "attempts": reply.attempts,
                               "seconds": round(time.perf_counter() - start, 3)})
