"""Pose estimation in a photo with mediapipe's bundled legacy pose model (offline).

`estimate_pose(image)` returns a `PoseEstimate`: mediapipe's 33 landmarks in
pixels with their visibility, the 33 world landmarks in metres, and the person
mask. mediapipe 0.10.14 is the newest release that bundles its models with the
legacy `mediapipe.solutions.pose` API; only model_complexity=1 (the "full"
model) is bundled, the others would try to download. Install it without its
dependency list (which pulls jax):

    pip install --no-deps mediapipe==0.10.14
    pip install absl-py attrs flatbuffers "protobuf<5" opencv-python-headless matplotlib

World landmarks are mediapipe's: origin between the hips, metres, axes aligned
with the camera (x to the image's right, y down, z away from the camera).
"""
from __future__ import annotations

import threading
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["PoseEstimate", "estimate_pose", "load_image", "draw_landmarks", "LANDMARK_NAMES", "COCO_FROM_MEDIAPIPE",
           "BODY_PARTS"]

LANDMARK_NAMES = (
    "nose", "left_eye_inner", "left_eye", "left_eye_outer", "right_eye_inner", "right_eye", "right_eye_outer",
    "left_ear", "right_ear", "mouth_left", "mouth_right", "left_shoulder", "right_shoulder", "left_elbow",
    "right_elbow", "left_wrist", "right_wrist", "left_pinky", "right_pinky", "left_index", "right_index",
    "left_thumb", "right_thumb", "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle", "right_ankle",
    "left_heel", "right_heel", "left_foot_index", "right_foot_index")
# anny's COCO keypoint name -> mediapipe landmark index ("left" is the person's left in both).
COCO_FROM_MEDIAPIPE = {
    "nose": 0, "left_eye": 2, "right_eye": 5, "left_ear": 7, "right_ear": 8, "left_shoulder": 11,
    "right_shoulder": 12, "left_elbow": 13, "right_elbow": 14, "left_wrist": 15, "right_wrist": 16,
    "left_hip": 23, "right_hip": 24, "left_knee": 25, "right_knee": 26, "left_ankle": 27, "right_ankle": 28,
    "left_heel": 29, "right_heel": 30, "left_big_toe": 31, "right_big_toe": 32,
}
# The body parts a photo may show or crop off, by their mediapipe landmarks.
BODY_PARTS = {"head": (0, 2, 5, 7, 8), "shoulders": (11, 12), "elbows": (13, 14), "wrists": (15, 16),
              "hips": (23, 24), "knees": (25, 26), "ankles": (27, 28)}
# Skeleton edges for drawing, as landmark index pairs.
_EDGES = ((11, 12), (11, 13), (13, 15), (12, 14), (14, 16), (11, 23), (12, 24), (23, 24), (23, 25), (25, 27),
          (24, 26), (26, 28), (27, 29), (29, 31), (27, 31), (28, 30), (30, 32), (28, 32), (0, 2), (0, 5), (2, 7),
          (5, 8), (9, 10), (15, 17), (15, 19), (15, 21), (16, 18), (16, 20), (16, 22))
_INSTALL = ('mediapipe 0.10.14 is needed for pose estimation: pip install --no-deps mediapipe==0.10.14 && '
            'pip install absl-py attrs flatbuffers "protobuf<5" opencv-python-headless matplotlib')


@dataclass(frozen=True, eq=False)
class PoseEstimate:
    """One person's pose in one image.

    landmarks (33, 2) pixels (u, v), origin at the image's top-left corner, u right,
    v down (dwnb.Camera's convention); visibility (33,) in [0, 1]; world_landmarks
    (33, 3) metres, hip-centred, x right, y down, z away from the camera; mask (H, W)
    float32 person probability in [0, 1]; width, height: the image size in pixels;
    crop (x0, y0, x1, y1) the part of the image the model saw (the whole image unless
    several people were found); detector: how the person was found ("pose detector":
    mediapipe's own, face-based; "person mask": its selfie segmentation's region, for
    a photo without a face to detect: cropped at the chin, a back view; dwnb.body.roi_pose)."""

    landmarks: np.ndarray
    visibility: np.ndarray
    world_landmarks: np.ndarray
    mask: np.ndarray
    width: int
    height: int
    crop: tuple = (0, 0, 0, 0)
    landmark_names: tuple = LANDMARK_NAMES
    detector: str = "pose detector"

    def __post_init__(self):
        for name, shape in (("landmarks", (33, 2)), ("visibility", (33,)), ("world_landmarks", (33, 3))):
            a = np.array(getattr(self, name), dtype=np.float64)
            if a.shape != shape:
                raise ValueError(f"PoseEstimate.{name}: expected shape {shape}, got {a.shape}")
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    def in_frame(self, min_visibility: float = 0.5) -> np.ndarray:
        """(33,) bool: each landmark visible (at least ``min_visibility``) and inside the image."""
        u, v = self.landmarks[:, 0], self.landmarks[:, 1]
        inside = (u >= 0) & (u < self.width) & (v >= 0) & (v < self.height)
        return inside & (self.visibility >= min_visibility)

    def parts_in_frame(self, min_visibility: float = 0.5) -> dict:
        """{part: bool} for BODY_PARTS: whether any of the part's landmarks is in frame
        (a photo cropped at the chin has no head; a waist-up one no knees or ankles)."""
        seen = self.in_frame(min_visibility)
        return {part: bool(seen[list(idx)].any()) for part, idx in BODY_PARTS.items()}

    def to_dict(self) -> dict:
        """JSON-ready: per landmark its name, pixel (u, v), visibility and world (x, y, z) in metres."""
        return {
            "image_size": [self.width, self.height],
            "crop": list(self.crop),
            "detector": self.detector,
            "parts_in_frame": self.parts_in_frame(),
            "convention": {"pixels": "u right, v down, origin at the image's top-left corner",
                           "world": "metres, origin between the hips, x right, y down, z away from the camera"},
            "landmarks": [{"name": n, "pixel": [float(u), float(v)], "visibility": float(s),
                           "world": [float(x) for x in w]}
                          for n, (u, v), s, w in zip(self.landmark_names, self.landmarks, self.visibility,
                                                     self.world_landmarks)],
        }


def load_image(image: str | Path | np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 RGB from a path (any format Pillow reads) or an (H, W, 3|4) / (H, W) array."""
    if isinstance(image, (str, Path)):
        from PIL import Image, UnidentifiedImageError

        path = Path(image)
        if not path.is_file():
            raise OSError(f"image: {path} does not exist or is not a file")
        try:
            with Image.open(path) as im:
                return np.asarray(im.convert("RGB")).copy()
        except (UnidentifiedImageError, OSError) as exc:
            raise ValueError(f"image: {path} is not an image Pillow can read ({exc})") from None
    a = np.asarray(image)
    if a.ndim == 2:
        a = np.repeat(a[:, :, None], 3, axis=2)
    if a.ndim != 3 or a.shape[2] not in (3, 4) or min(a.shape[:2]) < 16:
        raise ValueError(f"image: expected an (H, W, 3) RGB array at least 16 pixels wide, got shape {a.shape}")
    a = a[:, :, :3]
    if a.dtype != np.uint8:
        if not np.issubdtype(a.dtype, np.floating) or not np.isfinite(a).all() or a.min() < 0 or a.max() > 1:
            raise ValueError(f"image: expected uint8 or float values in [0, 1], got dtype {a.dtype}")
        a = np.round(a * 255).astype(np.uint8)
    return np.ascontiguousarray(a)


_lock = threading.Lock()
_solutions: dict = {}


def _mediapipe():
    try:
        from mediapipe.python.solutions import pose, selfie_segmentation
    except ImportError as exc:
        raise RuntimeError(f"{_INSTALL} ({exc})") from exc
    return pose, selfie_segmentation


def _pose_solution():
    if "pose" not in _solutions:
        pose, _ = _mediapipe()
        # model_complexity=1 is the only bundled landmark model; 0 and 2 would download.
        _solutions["pose"] = pose.Pose(static_image_mode=True, model_complexity=1, enable_segmentation=True,
                                       min_detection_confidence=0.5)
    return _solutions["pose"]


def _people_solution():
    if "people" not in _solutions:
        _, selfie = _mediapipe()
        _solutions["people"] = selfie.SelfieSegmentation(model_selection=0)
    return _solutions["people"]


def _components(mask: np.ndarray) -> list[tuple[int, tuple]]:
    """(area, (x0, y0, x1, y1)) of each connected region of a boolean mask, largest first."""
    import cv2

    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    out = [(int(stats[i, cv2.CC_STAT_AREA]), (int(stats[i, 0]), int(stats[i, 1]), int(stats[i, 0] + stats[i, 2]),
                                              int(stats[i, 1] + stats[i, 3]))) for i in range(1, n)]
    return sorted(out, reverse=True)


def _people_boxes(rgb: np.ndarray) -> list[tuple[int, tuple]]:
    """Person-sized regions of mediapipe's selfie (all people) segmentation, largest first."""
    seg = _people_solution().process(rgb).segmentation_mask
    if seg is None:
        return []
    regions = _components(seg > 0.5)
    if not regions:
        return []
    big = regions[0][0]
    return [r for r in regions if r[0] >= 0.2 * big and r[0] >= 0.005 * seg.size]


def estimate_pose(image: str | Path | np.ndarray, min_visibility: float = 0.0) -> PoseEstimate:
    """The pose of the person in `image` (a path or an (H, W, 3) RGB array).

    Raises OSError for a missing file, ValueError for something that is not an image
    and for an image with no person in it. With several people, estimates the
    largest and warns (UserWarning). `min_visibility` > 0 raises ValueError when the
    mean visibility of the body landmarks (shoulders to ankles) is below it."""
    rgb = load_image(image)
    H, W = rgb.shape[:2]
    crop = (0, 0, W, H)
    with _lock:
        people = _people_boxes(rgb)
        if len(people) > 1:
            x0, y0, x1, y1 = people[0][1]
            mx, my = int(0.25 * (x1 - x0)) + 8, int(0.15 * (y1 - y0)) + 8
            crop = (max(0, x0 - mx), max(0, y0 - my), min(W, x1 + mx), min(H, y1 + my))
            warnings.warn(f"estimate_pose: found {len(people)} people; using the largest, in pixels "
                          f"x {crop[0]}-{crop[2]}, y {crop[1]}-{crop[3]}", UserWarning, stacklevel=2)
        sub = np.ascontiguousarray(rgb[crop[1]:crop[3], crop[0]:crop[2]])
        result = _pose_solution().process(sub)
    if result.pose_landmarks is None:  # no face for the detector: the landmark model on the person's region
        pixels, visibility, world, mask, crop, detector = _from_person_mask(rgb, people)
    else:
        h, w = sub.shape[:2]
        lm = result.pose_landmarks.landmark
        pixels = np.array([[p.x * w + crop[0], p.y * h + crop[1]] for p in lm])
        visibility = np.array([p.visibility for p in lm])
        world = np.array([[p.x, p.y, p.z] for p in result.pose_world_landmarks.landmark])
        mask = np.zeros((H, W), np.float32)
        if result.segmentation_mask is not None:
            mask[crop[1]:crop[3], crop[0]:crop[2]] = result.segmentation_mask
        detector = "pose detector"
    body = [i for i in range(11, 29)]
    if min_visibility > 0 and visibility[body].mean() < min_visibility:
        raise ValueError(f"image: the person is barely visible (mean landmark visibility "
                         f"{visibility[body].mean():.2f} < {min_visibility})")
    return PoseEstimate(pixels, visibility, world, mask, W, H, crop, detector=detector)


#: the landmark model's person presence below which a person-mask region is "nobody"
MIN_PRESENCE = 0.5


def _from_person_mask(rgb: np.ndarray, people: list):
    """Landmarks by the landmark model on the largest person region of the selfie
    segmentation (dwnb.body.roi_pose), for a photo the face-based detector saw nobody in."""
    from dwnb.body.roi_pose import landmarks_in_box

    if not people:
        raise ValueError("image: no person found (neither mediapipe's pose detector nor its person "
                         "segmentation saw anyone)")
    H, W = rgb.shape[:2]
    roi = landmarks_in_box(rgb, people[0][1])  # (roi_pose holds its own model's lock)
    if roi.presence < MIN_PRESENCE and len(people) > 1:
        # one person the frame cut into several regions (a waist-down crop: two legs)
        boxes = np.array([b for _, b in people])
        union = (boxes[:, 0].min(), boxes[:, 1].min(), boxes[:, 2].max(), boxes[:, 3].max())
        whole = landmarks_in_box(rgb, union)
        roi = whole if whole.presence > roi.presence else roi
    if roi.presence < MIN_PRESENCE:
        raise ValueError(f"image: no person found (mediapipe's pose detector saw nobody, and its landmark model "
                         f"on the person-shaped region gives a person presence of {roi.presence:.2f})")
    cx, cy, side = roi.region
    crop = (max(0, int(cx - side / 2)), max(0, int(cy - side / 2)), min(W, int(cx + side / 2)),
            min(H, int(cy + side / 2)))
    return roi.pixels, roi.visibility, roi.world, roi.mask, crop, "person mask"


def draw_landmarks(image: str | Path | np.ndarray, estimate: PoseEstimate,
                   projected: ArrayLike | None = None) -> np.ndarray:
    """(H, W, 3) uint8: the image, the person mask tinted, the landmarks and skeleton in
    green (more transparent where less visible) and, if given, `projected` (n, 2)
    pixels (e.g. the fitted body's keypoints) as red crosses."""
    from PIL import Image, ImageDraw

    rgb = load_image(image).astype(np.float32)
    if estimate.mask is not None and estimate.mask.shape == rgb.shape[:2]:
        rgb = rgb * (1 - 0.25 * estimate.mask[..., None]) + 0.25 * estimate.mask[..., None] * np.array([80, 140, 255])
    im = Image.fromarray(np.clip(rgb, 0, 255).astype(np.uint8))
    draw = ImageDraw.Draw(im)
    r = max(2, round(min(estimate.width, estimate.height) / 150))
    P = estimate.landmarks
    for a, b in _EDGES:
        draw.line([tuple(P[a]), tuple(P[b])], fill=(40, 220, 60), width=max(1, r // 2 + 1))
    for (u, v), s in zip(P, estimate.visibility):
        c = (40, 220, 60) if s >= 0.5 else (150, 200, 150)
        draw.ellipse([u - r, v - r, u + r, v + r], fill=c, outline=(0, 0, 0))
    if projected is not None:
        for u, v in np.asarray(projected, dtype=np.float64).reshape(-1, 2):
            if np.isfinite(u) and np.isfinite(v):
                draw.line([(u - r, v - r), (u + r, v + r)], fill=(230, 40, 40), width=2)
                draw.line([(u - r, v + r), (u + r, v - r)], fill=(230, 40, 40), width=2)
    return np.asarray(im)
