"""Python call overhead of the foresight package against the native calls it wraps.

Usage: python overhead.py MODEL  (a FIN-DWH model file over 7 joints). Prints medians of
``Model.feedforward`` on one 80-point trajectory and of one ``Stream.step`` (told the end with
``set_end``; with the window of ``Stream.points`` points built by ``foresight.window`` and
without), to put beside the native numbers of
``cargo bench -p deploy`` run on the same model (``FORESIGHT_BENCH_MODEL=MODEL``).
"""

import sys
import time

import numpy as np

import foresight


def median_us(f, n):
    ts = []
    for _ in range(n):
        t0 = time.perf_counter_ns()
        f()
        ts.append(time.perf_counter_ns() - t0)
    ts.sort()
    return ts[len(ts) // 2] / 1e3, ts[int(0.999 * (len(ts) - 1))] / 1e3


def main():
    model = foresight.Model(sys.argv[1])
    t = np.arange(80)[:, None] * 0.05
    w = 1.0 + 0.2 * np.arange(7)[None, :]
    ph = 0.4 * np.arange(7)[None, :]
    q0 = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
    pos, vel, acc = q0 + 0.3 * np.sin(w * t + ph), 0.3 * w * np.cos(w * t + ph), -0.3 * w**2 * np.sin(w * t + ph)
    ff, _ = median_us(lambda: model.feedforward(pos, vel, acc), 3000)
    print(f"Model.feedforward, one 80-point trajectory: median {ff:.1f} µs")
    s = model.stream()
    # The window at t: the desired points t … t + points − 1, the final point repeated.
    rows = [np.minimum(np.arange(k, k + s.points), 79) for k in range(79)]
    wins = [foresight.window(pos[r], vel[r], acc[r]) for r in rows]
    k = [0]

    def step():
        if k[0] % 79 == 0:
            s.reset()
            s.set_end(80, 1.0)
        s.step(wins[k[0] % 79])
        k[0] += 1

    med, p999 = median_us(step, 200_000)
    print(f"Stream.step, one window of {s.points} points: median {med:.2f} µs, p99.9 {p999:.2f} µs")
    r = rows[3]
    s.reset()
    med, _ = median_us(lambda: s.step(foresight.window(pos[r], vel[r], acc[r])), 100_000)
    print(f"foresight.window + Stream.step: median {med:.2f} µs")

if __name__ == "__main__":
    main()
