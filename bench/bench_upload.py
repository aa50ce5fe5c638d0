"""Phenome uploads over a noisy link: share installed, time per upload and retransmissions
through a ``SimulatedStation`` on a real pseudo-terminal, with every frame in either direction
corrupted (one bit flipped) with probability 0, 0.1, 0.3 and 0.5.

    python bench/bench_upload.py [--uploads 1000] [--out bench/results/upload.json]

Each upload is a 512-byte phenome (8 chunks, the largest a robot takes) with a new parameter
byte, sent by ``fsa_evolve.swarm.upload`` with the bridge's defaults (waits of 0.1 s doubling
to 0.5 s, 10 s in all). After every upload the robot's phenome is checked: it must be the one
just sent if the upload says installed, the one before if it says not installed, and one of
the two if it says unconfirmed (time ran out after every chunk and an END went out); anything
else is counted as wrong. Timings are wall-clock on this machine; reported, never asserted.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from fsa_evolve.swarm.station import SimulatedStation
from fsa_evolve.swarm.upload import RetryPolicy, SerialHost
from record import RESULTS, write_result

LEVELS = (0.0, 0.1, 0.3, 0.5)


def phenome(param: int, length: int = 512) -> bytes:
    """A valid phenome of ``length`` bytes: one MOVE state with always-true loops."""
    k = (length - 4) // 2
    return bytes((1, 2, param, k)) + bytes((1, 1)) * k


def run_level(corrupt: float, uploads: int, seed: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp, \
            SimulatedStation(Path(tmp) / "station", {1: phenome(255)}, seed=seed, period=0.05,
                             corrupt=corrupt) as station, SerialHost(str(Path(tmp) / "station")) as host:
        robot = station.firmware[1]
        seconds, resent, installed, unconfirmed, unconfirmed_held, wrong = [], [], 0, 0, 0, 0
        for k in tqdm(range(uploads), desc=f"corruption {corrupt:.0%}", leave=False):
            before, new = robot.phenome, phenome(k % 250 + 1)
            started = time.perf_counter()
            result = host.upload(1, new, RetryPolicy())
            seconds.append(time.perf_counter() - started)
            resent.append(result.retransmissions)
            installed += result.installed
            unconfirmed += result.unconfirmed
            unconfirmed_held += result.unconfirmed and robot.phenome == new
            allowed = (new,) if result.installed else (before, new) if result.unconfirmed else (before,)
            wrong += robot.phenome not in allowed
        s, r = np.array(seconds), np.array(resent)
        return {"corruption": corrupt, "uploads": uploads, "installed": installed, "share_installed": installed / uploads,
                "unconfirmed": unconfirmed, "unconfirmed_but_installed": unconfirmed_held, "wrong_phenome_held": wrong, "seconds_median": float(np.median(s)), "seconds_p99": float(np.quantile(s, 0.99)),
                "seconds_max": float(s.max()), "retransmissions_mean": float(r.mean()), "retransmissions_max": int(r.max()),
                "frames_corrupted": station.corrupted + station.corrupted_in}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--uploads", type=int, default=1000, help="uploads per corruption level; default 1000")
    parser.add_argument("--uploads-at-50", type=int, default=200,
                        help="uploads at 50 %% corruption (each failure costs the whole 10 s); default 200")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default=str(RESULTS / "upload.json"))
    args = parser.parse_args()
    rows = []
    for corrupt in LEVELS:
        n = args.uploads_at_50 if corrupt == 0.5 else args.uploads
        rows.append(run_level(corrupt, n, args.seed))
        r = rows[-1]
        print(f"{corrupt:4.0%}  {r['installed']:5d} of {n} installed  median {r['seconds_median'] * 1000:6.1f} ms  "
              f"p99 {r['seconds_p99'] * 1000:7.1f} ms  resent {r['retransmissions_mean']:.2f} frames/upload  "
              f"unconfirmed {r['unconfirmed']} ({r['unconfirmed_but_installed']} in fact installed)  "
              f"wrong phenome held {r['wrong_phenome_held']}", flush=True)
    print(f"wrote {write_result(args.out, {'rows': rows})}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
