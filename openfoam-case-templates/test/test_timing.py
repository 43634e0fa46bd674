#!/usr/bin/env python3
"""(c) Time per exchange, 20x10x30 mesh (6000 cells), water column, open top.

Measures, from the driver side, for NSTEPS exchanges:
  put   = writing voidfraction/Ksl/Us/fExp .bin (python array.tofile)
  step  = "step K" -> "done K" (solver: read inputs, one fluid step, write outputs)
  get   = reading U.bin, p.bin, alpha.bin
and the start-up time (launch to FIFOs open). Inputs change every step
(eps = 1 - 0.3 in a slab that moves up) so that the solver does real work.
"""
import math
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import foamcase as fc  # noqa: E402

ROOT = os.environ.get("BRIDGE_FOAM_TEST_DIR", "/tmp/bridge-foam-tests")
NSTEPS = int(os.environ.get("NSTEPS", "100"))
NX, NY, NZ = 20, 10, 30


def main():
    case = os.path.join(ROOT, "timing")
    fc.prepare(case, {"DOMAIN_XMAX": 0.2, "DOMAIN_YMAX": 0.1, "DOMAIN_ZMAX": 0.3,
                      "NX": NX, "NY": NY, "NZ": NZ, "WATER_LEVEL": 0.2,
                      "BC_YMIN": "wall", "BC_YMAX": "wall", "DELTA_T": 0.0005})
    n = NX * NY * NZ
    t0 = time.time()
    d = fc.Driver(case)
    t_start = time.time() - t0
    zc = [d.get("C")[3 * c + 2] for c in range(n)]
    puts, steps, gets = [], [], []
    for k in range(1, NSTEPS + 1):
        zs = 0.05 + 0.1 * k / NSTEPS
        eps = [1.0 - 0.3 * math.exp(-((z - zs) / 0.02) ** 2) for z in zc]
        ksl = [1e3 * (1 - e) for e in eps]
        us = [0.0] * (3 * n)
        for c in range(n):
            us[3 * c + 2] = 0.1 * (1 - eps[c])
        fexp = [0.0] * (3 * n)
        t = time.time()
        d.put(eps, ksl, us, fexp)
        t1 = time.time()
        d.step(k)
        t2 = time.time()
        U, p, a = d.get("U"), d.get("p"), d.get("alpha")
        t3 = time.time()
        assert len(U) == 3 * n and len(p) == n and len(a) == n
        puts.append(t1 - t)
        steps.append(t2 - t1)
        gets.append(t3 - t2)
    t = time.time()
    rc = d.stop()
    t_stop = time.time() - t
    ms = lambda xs: 1e3 * statistics.mean(xs)  # noqa: E731
    med = lambda xs: 1e3 * statistics.median(xs)  # noqa: E731
    print("timing %dx%dx%d (%d cells), %d exchanges: start-up %.2f s; per exchange mean (median): "
          "put %.2f (%.2f) ms, step %.2f (%.2f) ms, get %.2f (%.2f) ms, total %.2f ms; stop %.2f s, exit %d"
          % (NX, NY, NZ, n, NSTEPS, t_start, ms(puts), med(puts), ms(steps), med(steps),
             ms(gets), med(gets), ms(puts) + ms(steps) + ms(gets), t_stop, rc))
    return 0 if rc == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
