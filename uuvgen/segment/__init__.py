"""Trajectory segmentation (Lin et al. 2026, Sec. 3.1): GPR speed change points, OPTICS
plane segments, and the mission plan they imply.

``TrialSegmenter(...).fit(trajectory)`` ties the three; ``infer_plan`` turns its
``segments_`` into a `generate` mission (a :class:`Plan` holding a validated ``Mission``).
Import cost is small: pydantic is loaded only when a plan is validated (OPTICS is
``uuvgen.segment.reachability``, not scikit-learn's estimator, whose import alone takes a
second).
"""

from uuvgen.segment.gpr import SPEED_LABELS, SpeedChangePoints, predictive_stats
from uuvgen.segment.optics import HORIZONTAL_LABELS, VERTICAL_LABELS, PlaneSegmenter
from uuvgen.segment.plan import Plan, infer_plan, plan_document, plan_durations, plan_to_yaml
from uuvgen.segment.records import Segment, SegmentSet
from uuvgen.segment.segmenter import TrialSegmenter

__all__ = [
    "HORIZONTAL_LABELS",
    "Plan",
    "SPEED_LABELS",
    "VERTICAL_LABELS",
    "PlaneSegmenter",
    "Segment",
    "SegmentSet",
    "SpeedChangePoints",
    "TrialSegmenter",
    "infer_plan",
    "plan_document",
    "plan_durations",
    "plan_to_yaml",
    "predictive_stats",
]
