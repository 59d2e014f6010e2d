"""Predict: a sewing pattern from the photo's and canonical image's garment and the fitted body.

Now the retrieval baseline (`RetrievalPredictor`: the nearest reference design by
frozen image features, scaled to the body); the fusion transformer lands here next.
`metrics` measures predictions against ground truth (METRICS.md)."""
from dwnb.predict.metrics import PatternMetrics, chamfer_distance, evaluate_patterns, match_panels, outline_points

__all__ = ["PatternMetrics", "RetrievalPredictor", "chamfer_distance", "evaluate_patterns", "match_panels",
           "outline_points"]


def __getattr__(name: str) -> type:
    # the retrieval predictor pulls torch and the image backbone: loaded on first use
    if name == "RetrievalPredictor":
        from dwnb.predict.retrieval import RetrievalPredictor

        return RetrievalPredictor
    raise AttributeError(name)
