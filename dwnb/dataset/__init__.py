"""Generated datasets: layout, generation (process pool or Ray), loading, statistics."""
from dwnb.dataset.generate import GenerateReport, finished_samples, generate
from dwnb.dataset.layout import SPLITS, SampleSpec, read_index, read_manifest, split_of
from dwnb.dataset.stats import dataset_stats

__all__ = ["GenerateReport", "SPLITS", "SampleSpec", "dataset_stats", "finished_samples", "generate",
           "read_index", "read_manifest", "split_of"]
