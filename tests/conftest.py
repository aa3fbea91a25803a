import os

from hypothesis import HealthCheck, settings

# "ci" replays the same examples on every run (derandomized), so that a green run can be
# reproduced; `.ci/run` selects it. "dev" explores new examples on each run.
settings.register_profile(
    "ci",
    max_examples=300,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", max_examples=100, deadline=None)
settings.load_profile(
    os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else "dev")
)
