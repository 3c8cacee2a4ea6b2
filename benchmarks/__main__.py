"""Every benchmark, one after another: `python -m benchmarks` (what `make bench` runs); results go in BENCHMARKS.md."""

import importlib

BENCHMARKS = (
    "foundation_speed",
    "foundation_accuracy",
    "gesture_retarget",
    "bvh_retarget",
    "world",
    "learning",
    "social_envs",
    "stacked_seeds",
    "nav_bench",
    "perception",
    "gesture",
    "gesture_performed",
)

for name in BENCHMARKS:
    print(f"== benchmarks.{name}", flush=True)
    importlib.import_module(f"benchmarks.{name}").main()
