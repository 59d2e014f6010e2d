"""Segment: the person and each garment in a photo (offline: mediapipe's person mask, GrabCut, a skin model)."""
from dwnb.segment.offline import mask_iou, segment
from dwnb.stages import Segmentation

__all__ = ["Segmentation", "mask_iou", "segment"]
