"""Check the stated rule of the default preset: it is the result of
``it2fpid calibrate --budget 2000 --seed 0`` (run by .ci/run, which passes its JSON here).

    python scripts/check_calibrated_preset.py CALIBRATION.json

Exit status 1, with the values to paste into ``CALIBRATED`` (rust/sim/study/mod.rs), if the
calibration no longer finds exactly the preset.
"""

from __future__ import annotations

import json
import sys

import it2fpid


def main(path: str) -> int:
    c = json.loads(open(path).read())
    found, preset = c["setup"], it2fpid.PRESETS["calibrated"]
    keys = ("kp", "kd", "ka", "kb", "reference", "speed", "metric")
    if (c["budget"], c["seed"]) != (2000, 0):
        print(f"{path}: expected a calibration with budget 2000 and seed 0", file=sys.stderr)
        return 1
    stale = [k for k in keys if found[k] != preset[k]]
    if stale:
        print("the calibrated preset is stale; calibrate --budget 2000 --seed 0 finds:")
        for k in keys:
            print(f"  {k}: {found[k]!r}   (preset: {preset[k]!r})")
        return 1
    print(f"calibrated preset = calibrate --budget 2000 --seed 0 (objective {c['objective']:.4f})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
