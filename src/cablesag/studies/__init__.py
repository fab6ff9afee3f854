"""The paper's studies on a robot: trajectory (Fig. 3), payload (Fig. 4), poses (Table I).

Each ``run_*_study`` returns a :class:`StudyTable` in long form (one row per sample and
model); :func:`reproduce` runs them all with the workspace study and writes CSV, PNG and a
report. Definitions, columns and units: ``docs/studies.md``.
"""

from __future__ import annotations

from cablesag.studies.common import MODELS, PAPER_MODELS, REFERENCE, StudyTable, evaluate
from cablesag.studies.payload import run_payload_study
from cablesag.studies.poses import pose_table, run_poses_study
from cablesag.studies.report import findings, write_report
from cablesag.studies.reproduce import ReproduceResult, reproduce
from cablesag.studies.trajectory import run_trajectory_study

__all__ = [
    "MODELS",
    "PAPER_MODELS",
    "REFERENCE",
    "ReproduceResult",
    "StudyTable",
    "evaluate",
    "findings",
    "pose_table",
    "reproduce",
    "run_payload_study",
    "run_poses_study",
    "run_trajectory_study",
    "write_report",
]
