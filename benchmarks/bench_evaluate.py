"""Evaluation throughput: the paper-scale protocol (3 types × 2 families × 20 seeds, both phases).

Runs ``configs/paper_scale.yaml`` from scratch with the process backend and 1, then 2 workers (fresh
output directories), and reports wall time and episodes/s. Target (issue #5): ≤ 120 s with 2 workers.

Usage: ``python benchmarks/bench_evaluate.py [--workers 1 2] [--out benchmarks/results/evaluate.json]``
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine_info, write_result

from riskwarn_env.evaluation import evaluate, load_evaluation_config

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "paper_scale.yaml"
TARGET_S = 120.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "evaluate.json"))
    args = parser.parse_args()
    config = load_evaluation_config(CONFIG)
    rows, summaries = [], []
    for workers in args.workers:
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            summary = evaluate(config.replace(backend="process", workers=workers), tmp, show_progress=False)
            elapsed = time.perf_counter() - start
            summaries.append(json.dumps(summary, sort_keys=True, default=str))
        rows.append(
            {
                "workers": workers,
                "episodes": summary["episodes"],
                "wall_time_s": round(elapsed, 1),
                "episodes_per_s": round(summary["episodes"] / elapsed, 2),
                "met": bool(workers < 2 or elapsed <= TARGET_S),
            }
        )
        print(rows[-1])
    result = {
        "benchmark": "evaluate",
        "config": str(CONFIG.name),
        "target_s_with_2_workers": TARGET_S,
        "rows": rows,
        "identical_summaries": len(set(summaries)) == 1,
        "machine": machine_info(),
    }
    out = write_result(args.out, result)
    print(f"identical summaries across worker counts: {result['identical_summaries']}; wrote {out}")


if __name__ == "__main__":
    main()
