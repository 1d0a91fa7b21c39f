"""srem.plan beside the same plan through the Rust API, episode by episode, in one process.

    python python/bench/overhead.py EPISODES_DIR

Each episode (``srem bench generate`` output) is planned with the default sampler settings and
seed 0 both ways, in alternating order, ``REPEATS`` times; the Rust side is
``_srem._rust_plan_seconds`` (the module built with ``--features overhead``), timed inside Rust
around ``Instruction::read(..).grounded(..).plan(..)``; the Python side is ``srem.plan`` timed
around the call. Prints the medians and the median per-episode ratio.
"""

import json
import statistics
import sys
import time
from pathlib import Path

import srem
from srem import _srem as native

REPEATS = 3


def main() -> None:
    folder = Path(sys.argv[1])
    library = srem.Library.default()
    rust_s, python_s, ratios, refused = [], [], [], 0
    paths = sorted(p for p in folder.glob("*.json") if p.is_file())
    for k, path in enumerate(paths):
        episode = json.loads(path.read_text())
        scene, text = srem.Scene.from_dict(episode["scene"]), episode["instruction"]
        best_rust, best_python = float("inf"), float("inf")
        try:
            for r in range(REPEATS):
                order = (0, 1) if (k + r) % 2 == 0 else (1, 0)
                for side in order:
                    if side == 0:
                        best_rust = min(best_rust, native._rust_plan_seconds(scene, text, library, 0))
                    else:
                        start = time.perf_counter()
                        srem.plan(scene, text, library, seed=0)
                        best_python = min(best_python, time.perf_counter() - start)
        except srem.SremError:
            refused += 1
            continue
        rust_s.append(best_rust)
        python_s.append(best_python)
        ratios.append(best_python / best_rust)
    n = len(rust_s)
    print(f"episodes planned: {n} of {len(paths)} ({refused} refused with an error)")
    print(f"Rust API   median {1e3 * statistics.median(rust_s):8.2f} ms   total {sum(rust_s):7.2f} s")
    print(f"srem.plan  median {1e3 * statistics.median(python_s):8.2f} ms   total {sum(python_s):7.2f} s")
    print(f"overhead: median per-episode {100 * (statistics.median(ratios) - 1):+.2f} %, "
          f"of the medians {100 * (statistics.median(python_s) / statistics.median(rust_s) - 1):+.2f} %, "
          f"of the totals {100 * (sum(python_s) / sum(rust_s) - 1):+.2f} %")


if __name__ == "__main__":
    main()
