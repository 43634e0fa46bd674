#!/usr/bin/env python3
"""(a) Dam break, 20x1x20 box: stock interFoam against bridgeInterFoam driven
through the FIFOs with voidfraction=1, Ksl=0, Us=0, fExp=0 every step.

Compares alpha.water and U after NSTEPS steps and prints the max differences,
for the alpha continuity correction off (expected: round-off) and on
(expected: differences of the order of the pressure solver tolerance).
Exit status 1 if a difference is above its bound.
"""
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import foamcase as fc  # noqa: E402

ROOT = os.environ.get("BRIDGE_FOAM_TEST_DIR", "/tmp/bridge-foam-tests")
NSTEPS = int(os.environ.get("NSTEPS", "50"))
DT = 0.001

SETFIELDS = """FoamFile { version 2.0; format ascii; class dictionary; object setFieldsDict; }
defaultFieldValues ( volScalarFieldValue alpha.water 0 );
regions ( boxToCell { box (-1 -1 -1) (0.0801 1 0.1201); fieldValues ( volScalarFieldValue alpha.water 1 ); } );
"""


def make_case(case, corr):
    fc.prepare(case, {"EPS_CONT_CORR": corr, "DELTA_T": DT, "END_TIME": "%.10g" % (NSTEPS * DT),
                      "WRITE_INTERVAL": NSTEPS, "BC_ZMAX": "open"})
    # dam-break column (test only): water in x < 0.08, z < 0.12
    open(os.path.join(case, "system", "setFieldsDict"), "w").write(SETFIELDS)
    fc.run(["setFields"], case, "log.setFields")


def maxdiff(a, b):
    return max(abs(x - y) for x, y in zip(a, b))


def main():
    os.makedirs(ROOT, exist_ok=True)
    ok = True
    for corr, bound_alpha, bound_u in (("no", 1e-10, 1e-10), ("yes", 1e-5, 1e-4)):
        stock = os.path.join(ROOT, "dambreak-stock-" + corr)
        coupled = os.path.join(ROOT, "dambreak-bridge-" + corr)
        make_case(stock, corr)
        if os.path.exists(coupled):
            shutil.rmtree(coupled)
        shutil.copytree(stock, coupled)

        t = time.time()
        fc.run(["interFoam"], stock, "log.interFoam")
        t_stock = time.time() - t

        t = time.time()
        d = fc.Driver(coupled)
        n = d.ncells
        one, zero, zero3 = [1.0] * n, [0.0] * n, [0.0] * (3 * n)
        for k in range(1, NSTEPS + 1):
            d.put(one, zero, zero3, zero3)
            d.step(k)
        alpha_b = d.get("alpha")
        u_b = d.get("U")
        rc = d.stop()
        t_bridge = time.time() - t
        if rc != 0:
            sys.exit("ERROR bridgeInterFoam exited with %d" % rc)

        tname = "%.10g" % (NSTEPS * DT)
        alpha_s = fc.read_internal(os.path.join(stock, tname, "alpha.water"))
        u_s = [c for v in fc.read_internal(os.path.join(stock, tname, "U")) for c in v]
        # the ascii fields bridgeInterFoam wrote at the same time
        alpha_bw = fc.read_internal(os.path.join(coupled, tname, "alpha.water"))

        da = maxdiff(alpha_s, alpha_b)
        du = maxdiff(u_s, u_b)
        da_w = maxdiff(alpha_bw, alpha_b)
        umax = max(abs(x) for x in u_s)
        passed = da <= bound_alpha and du <= bound_u
        ok = ok and passed
        print("dambreak %dx1x20, %d steps of %g s, continuity correction %-3s: "
              "max|d alpha| = %.3e, max|d U| = %.3e m/s (max|U| = %.3f m/s), "
              "ascii-vs-bin alpha %.1e; interFoam %.2f s, bridgeInterFoam+FIFO %.2f s  %s"
              % (20, NSTEPS, DT, corr, da, du, umax, da_w, t_stock, t_bridge, "ok" if passed else "FAIL"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
