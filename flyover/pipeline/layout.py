"""Where the study keeps its files, relative to the project folder (the stages run there).

The one list of the study's data paths: the stages, the plan and ``flyover study`` read them here.
``dvc.yaml`` names the same paths literally (DVC reads no Python); tests/pipeline/test_layout.py checks
that the two agree.
"""

from pathlib import Path

from flyover.core.io import own_folders

DATA = Path("data")
INSTANCES = DATA / "instances"  # the study's .mat files and index.json
REFERENCE = DATA / "reference"  # one reference front per instance and index.json
TUNING = DATA / "tuning"  # TUNING/ALGORITHM/GROUP.json and index.json
EVALUATION = DATA / "evaluation"  # EVALUATION/ALGORITHM.json: the runs' summary
RUNS = DATA / "runs"  # RUNS/ALGORITHM/INSTANCE/VARIANT-sSEED.json, one per finished run
CACHE = DATA / "cache"
REFERENCE_CACHE = CACHE / "reference"  # one file per finished instance (kept across reruns)
TUNING_CACHE = CACHE / "tuning"  # SMAC3's run folders ALG/GROUP-KEY/, shared boxes ALG/GROUP-box-KEY.json
PROGRESS = DATA / "progress.json"  # the running study's progress (flyover.pipeline.progress), no DVC output

REPORTS = Path("results")  # the generated report; the code that writes it is reports/
REPORT_OUT = REPORTS / "out"  # tables (md, csv, tex) and figures/
FIGURES = REPORT_OUT / "figures"
PLOTS = REPORTS / "plots"  # the CSVs of `dvc plots`
METRICS = REPORTS / "metrics.json"
README = REPORTS / "README.md"

INDEX = "index.json"

own_folders(DATA, REPORTS)  # a symbolic link planted there is replaced when written, never followed


def index(folder: Path) -> Path:
    """The index file a stage writes into its output folder."""
    return folder / INDEX


def tuning_of(algorithm: str) -> Path:
    return TUNING / algorithm


def evaluation_of(algorithm: str) -> Path:
    return EVALUATION / f"{algorithm}.json"


def runs_of(algorithm: str) -> Path:
    return RUNS / algorithm
