"""The fuzzing target (tests/fuzz_public_api.py) with a small budget: random hostile inputs at
every public function, in worker subprocesses, must give no panic, abort, hang, unexpected
exception or non-finite output from finite input (findings listed in its KNOWN table, core
findings left open, are counted apart). Run it yourself with a large budget:

    python tests/fuzz_public_api.py --n 200000 --seed 1
"""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys

import pytest

FUZZ = pathlib.Path(__file__).with_name("fuzz_public_api.py")


def _fuzz(tmp_path, *args, timeout=120):
    out = tmp_path / "fuzz.json"
    p = subprocess.run(
        [sys.executable, str(FUZZ), "--json", str(out), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert out.exists(), p.stdout[-3000:] + p.stderr[-3000:]
    return json.loads(out.read_text()), p


@pytest.mark.slow
def test_the_harness_sees_aborts_hangs_and_panics(tmp_path):
    report, p = _fuzz(
        tmp_path, "--n", "40", "--seed", "3", "--timeout", "2", "--targets",
        "fuzzy_map,_abort,_hang,_panic",
    )  # fmt: skip
    counts, per = report["counts"], report["per_target"]
    assert report["inputs"] == 40
    assert per["_abort"] == {"abort": per["_abort"]["abort"]} and counts["abort"] >= 1
    assert per["_hang"] == {"hang": per["_hang"]["hang"]} and counts["hang"] >= 1
    assert per["_panic"] == {"panic": per["_panic"]["panic"]} and counts["panic"] >= 1
    assert set(per["fuzzy_map"]) <= {"ok", "expected"}, per["fuzzy_map"]
    assert p.returncode == 1  # findings: a failing exit status


@pytest.mark.slow
@pytest.mark.parametrize("seed", [20261213])
def test_fuzzing_finds_nothing_new(tmp_path, seed):
    report, p = _fuzz(tmp_path, "--n", "15000", "--seed", str(seed), "--timeout", "30")
    counts = report["counts"]
    assert report["inputs"] == 15000
    new = [f for f in report["findings"] if not f["known"]]
    summary = "\n".join(
        f"{f['outcome']} in {f['target']} x{f['count']}: {f['detail'][:200]} "
        f"(replay: python tests/fuzz_public_api.py --replay {f['replay'][0]})"
        for f in new
    )
    for k in ("panic", "abort", "hang", "unexpected", "nonfinite", "generator"):
        assert counts[k] == 0, f"{counts}\n{summary}"
    assert p.returncode == 0, summary
    # the inputs reach the code: most targets are called successfully some of the time
    assert all(c.get("ok", 0) > 0 for c in report["per_target"].values()), report["per_target"]
