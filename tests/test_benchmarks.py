"""The benchmark suite runs (in its quick mode) and writes its record; speed itself is measured, not asserted."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_benchmark_suite_runs_quick_and_writes_a_record(tmp_path):
    out = tmp_path / "bench.json"
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run.py"), "--quick", "--json", str(out)],
                       capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    for section in ("== kernel", "== end to end", "== thresholds", "== fit"):
        assert section in r.stdout
    record = json.loads(out.read_text())
    assert record["baseline_a"]["max_rel_diff_T_ratio"] < 1e-12 and record["T_ratio_solve"]["max_rel_diff"] < 1e-12
    assert record["kernel_10000"]["one_core"] > 0 and "verdict" in record["bound"]
    e2e = next(v for k, v in record.items() if k.startswith("e2e_"))
    assert e2e["peak_rss_bytes"] > 0 and e2e["ratio_to_floor"] > 0
    fit = next(v for k, v in record.items() if k.startswith("fit_"))
    assert fit["evaluations"] > 0 and fit["e_ci95"][0] < fit["e"] < fit["e_ci95"][1]
