"""Segment: the person and each garment in a photo, offline: the learned segmenter
(``learned.LearnedSegmenter``, trained by ``dwnb train-segmenter``) where its weights
are installed, else mediapipe's person mask, GrabCut and a skin model (``segment``)."""
from dwnb.segment.offline import mask_iou, segment
from dwnb.stages import Segmentation

__all__ = ["Segmentation", "mask_iou", "segment"]
