"""Segment: the person and each garment in a photo, offline: the learned segmenter
(``learned.LearnedSegmenter``, trained by ``dwnb train-segmenter``) where its weights
are installed, else mediapipe's person mask, GrabCut and a skin model (``segment``)."""
from dwnb.segment.offline import mask_iou, segment
from dwnb.stages import Segmentation

__all__ = ["Segmentation", "default_segmenter", "mask_iou", "segment"]


def default_segmenter():
    """The pipeline's segment stage: the shipped learned segmenter, falling back to the
    GrabCut segmenter (``segment``) where it finds no garment; ``segment`` alone in an
    install without the trained weights."""
    from dwnb.segment.learned import LearnedSegmenter, WithFallback, shipped_segmenter_available

    return WithFallback(LearnedSegmenter()) if shipped_segmenter_available() else segment
