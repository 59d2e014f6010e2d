"""Canonicalise: the person of the photo re-drawn front-facing in a T-pose (docs/canonical.md).

The canonical view (`view`) is the one definition of that layout, shared with the
dataset generator. Offline, `OfflineCanonicaliser` warps the photo into it part by
part (`warp`); where a user has them, hosted image models redraw it instead
(`GeminiCanonicaliser`, `OpenAICanonicaliser`: configured from environment
variables, bounded retries, `VLMError` with the provider's message, the API key
never logged or stored).
"""
from dwnb.canonicalise.client import VLMError
from dwnb.canonicalise.gemini import GeminiCanonicaliser
from dwnb.canonicalise.offline import OfflineCanonicaliser
from dwnb.canonicalise.openai_images import OpenAICanonicaliser
from dwnb.canonicalise.prompt import CANONICAL_PROMPT
from dwnb.canonicalise.view import (CANONICAL_BACKGROUND, CANONICAL_FOV_DEG, CANONICAL_HEIGHT_FRACTION,
                                    canonical_camera, canonical_landmarks, canonical_t_body)
from dwnb.canonicalise.warp import CanonicalWarp, build_warp, warp_mask

__all__ = ["CANONICAL_BACKGROUND", "CANONICAL_FOV_DEG", "CANONICAL_HEIGHT_FRACTION", "CANONICAL_PROMPT",
           "CanonicalWarp", "GeminiCanonicaliser", "OfflineCanonicaliser", "OpenAICanonicaliser", "VLMError",
           "build_warp", "canonical_camera", "canonical_landmarks", "canonical_t_body", "warp_mask"]
