"""Generated datasets: layout, generation (process pool or Ray), photo framings, loading,
statistics, contact sheets."""
from dwnb.dataset.contact import contact_sheet
from dwnb.dataset.framing import COCO17, FRAMINGS, in_frame, keypoints_2d, random_framing
from dwnb.dataset.generate import GenerateReport, finished_samples, generate
from dwnb.dataset.layout import SPLITS, SampleSpec, read_index, read_manifest, split_of
from dwnb.dataset.stats import dataset_stats

__all__ = ["COCO17", "FRAMINGS", "GenerateReport", "SPLITS", "SampleSpec", "contact_sheet", "dataset_stats",
           "finished_samples", "generate", "in_frame", "keypoints_2d", "random_framing", "read_index",
           "read_manifest", "split_of"]
