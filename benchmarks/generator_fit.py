"""How close the generator is to the public test cases: prints the table of docs/instances.md.

    python benchmarks/generator_fit.py [--public DIR] [--seeds 5]

Per size with public files (T1 = 50 x 50, T2 = 100 x 100): the mean of each statistic over the
public versions and over generated instances (versions 1..4 x seeds 0..S-1, source "numpy"),
then chi-square two-sample tests of the level histograms (pooled public vs pooled generated),
a few generated statistics at every paper size, and whether source "dataset" gives the public
fields exactly.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy.stats import chi2_contingency

from flyover.instances import load
from flyover.instances.generator import PAPER_SIZES, PAPER_VERSIONS, generate
from flyover.instances.stats import instance_stats, scalars

DEFAULT_PUBLIC = Path(__file__).resolve().parents[2] / "shared" / "instances" / "public"
SIZES = {1: 50, 2: 100}
ROWS = (
    "obstacle_share",
    "obstacle_level_mean",
    "obstacle_level_q10",
    "obstacle_level_q90",
    "ceiling_equals_obstacle",
    "ceiling_equals_obstacle_obstacles",
    "free_ground_only",
    "raised_ceiling_mean",
    "raised_ceiling_q10",
    "raised_ceiling_q90",
    "risk_mean",
    "risk_std",
    "risk_q10",
    "risk_q50",
    "risk_q90",
    "used_column_share",
    "row_span",
    "col_span",
    "distance",
    "edge_offset_mean",
    "edge_offset_max",
)
HISTOGRAMS = ("obstacle_hist", "ceiling_obstacle_hist", "ceiling_free_hist")
EVERY_SIZE_ROWS = (
    "obstacle_share",
    "ceiling_equals_obstacle",
    "risk_mean",
    "used_column_share",
    "distance",
    "edge_offset_mean",
)


def public_instances(folder: Path, test_case: int):
    files = sorted(folder.glob(f"TestCase{test_case}_*.mat"))
    return [load(f) for f in files]


def generated_instances(size: int, seeds: int):
    return [generate(size, v, s) for v in PAPER_VERSIONS for s in range(seeds)]


def mean_scalars(stats) -> dict[str, float]:
    table = [scalars(s) for s in stats]
    return {k: float(np.mean([row[k] for row in table])) for k in table[0]}


def chi2_p(public_stats, generated_stats, hist: str) -> float:
    observed = np.array(
        [np.sum([getattr(s, hist) for s in group], axis=0) for group in (public_stats, generated_stats)]
    )
    observed = observed[:, observed.sum(axis=0) > 0]
    return float(chi2_contingency(observed)[1])


def dataset_exact(folder: Path, test_case: int) -> str:
    results = []
    for f in sorted(folder.glob(f"TestCase{test_case}_*.mat")):
        public = load(f)
        version = int(f.stem.rsplit("_", 1)[1])
        replay = generate(SIZES[test_case], version, source="dataset")
        same = all(np.array_equal(getattr(public, a), getattr(replay, a)) for a in ("obstacle", "ceiling", "risk"))
        results.append(f"{f.stem}: {'identical' if same else 'DIFFERENT'}")
    return ", ".join(results)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--public", type=Path, default=DEFAULT_PUBLIC)
    parser.add_argument("--seeds", type=int, default=5)
    args = parser.parse_args(argv)
    columns, pvalues, exact = [], [], []
    for test_case, size in SIZES.items():
        public = [instance_stats(i) for i in public_instances(args.public, test_case)]
        if not public:
            print(f"no public files TestCase{test_case}_*.mat in {args.public}: skipped")
            continue
        generated = [instance_stats(i) for i in generated_instances(size, args.seeds)]
        columns.append((f"public T{test_case} (n={len(public)})", mean_scalars(public)))
        columns.append((f"generated {size} (n={len(generated)})", mean_scalars(generated)))
        pvalues.append((test_case, {h: chi2_p(public, generated, h) for h in HISTOGRAMS}))
        exact.append(dataset_exact(args.public, test_case))
    if not columns:
        return 1
    print("| statistic | " + " | ".join(name for name, _ in columns) + " |")
    print("|---|" + "---:|" * len(columns))
    for row in ROWS:
        print(f"| {row} | " + " | ".join(f"{values[row]:.4g}" for _, values in columns) + " |")
    print()
    print("| chi-square p, pooled histograms | " + " | ".join(h for h in HISTOGRAMS) + " |")
    print("|---|" + "---:|" * len(HISTOGRAMS))
    for test_case, p in pvalues:
        print(f"| T{test_case} | " + " | ".join(f"{p[h]:.3g}" for h in HISTOGRAMS) + " |")
    print()
    print("| generated, every paper size | " + " | ".join(str(n) for n in PAPER_SIZES) + " |")
    print("|---|" + "---:|" * len(PAPER_SIZES))
    every = {n: mean_scalars([instance_stats(i) for i in generated_instances(n, args.seeds)]) for n in PAPER_SIZES}
    for row in EVERY_SIZE_ROWS:
        print(f"| {row} | " + " | ".join(f"{every[n][row]:.4g}" for n in PAPER_SIZES) + " |")
    print()
    print("source 'dataset' vs public fields (obstacle, ceiling, risk): " + "; ".join(exact))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
