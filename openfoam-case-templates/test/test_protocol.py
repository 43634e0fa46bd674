#!/usr/bin/env python3
"""(d) Protocol and void-fraction checks.

1. moving eps: a slab of eps = 0.7 (Gaussian in z) rising through the water
   of a 20x1x20 box with an open top, initial voidfraction.bin given.
   Reports the water volume sum(eps*alpha*V) drift and the alpha bounds,
   with the alpha continuity correction on (required: bounded alpha, drift
   < 1e-3) and off (required: drift < 1e-9; alpha overshoots 1, reported).
   If the old-time level of
   eps were lost (ddt(eps) = 0) the displaced water would not move and the
   continuity error printed by the solver would be of order max|ddt(eps)|.
2. errors: a .bin file of the wrong size, eps = 0, a bad command line, end of
   input without "stop": each must give "ERROR ..." (log and an "error ..."
   line on from_foam) and a non-zero exit status.
3. no .tmp files are left in the exchange directory (outputs are renamed
   into place before "done K").
"""
import glob
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import foamcase as fc  # noqa: E402

ROOT = os.environ.get("BRIDGE_FOAM_TEST_DIR", "/tmp/bridge-foam-tests")
NSTEPS = int(os.environ.get("NSTEPS", "100"))
DT = 0.0005


def eps_at(zc, k):
    zs = 0.03 + 0.05 * k / NSTEPS
    return [1.0 - 0.3 * math.exp(-((z - zs) / 0.015) ** 2) for z in zc]


def moving(corr):
    case = os.path.join(ROOT, "moving-eps-" + corr)
    fc.prepare(case, {"EPS_CONT_CORR": corr, "DELTA_T": DT, "WATER_LEVEL": 0.1053})
    ex = os.path.join(case, "exchange")
    os.makedirs(ex, exist_ok=True)
    # cell centres from the mesh: cell c = i + nx*(j + ny*k), dz = 0.01
    n = 400
    zc = [((c // 20) + 0.5) * 0.01 for c in range(n)]
    fc.write_bin(os.path.join(ex, "voidfraction.bin"), eps_at(zc, 0))
    d = fc.Driver(case)
    C = d.get("C")
    assert max(abs(C[3 * c + 2] - zc[c]) for c in range(n)) < 1e-12
    V = d.get("V")
    a0 = fc.read_internal(os.path.join(case, "0", "alpha.water"))
    e0 = eps_at(zc, 0)
    w0 = sum(e0[c] * a0[c] * V[c] for c in range(n))
    worst, amin, amax = 0.0, 1.0, 0.0
    for k in range(1, NSTEPS + 1):
        e = eps_at(zc, k)
        d.put(e, [0.0] * n, [0.0] * (3 * n), [0.0] * (3 * n))
        d.step(k)
        a = d.get("alpha")
        w = sum(e[c] * a[c] * V[c] for c in range(n))
        worst = max(worst, abs(w - w0) / w0)
        amin, amax = min(amin, min(a)), max(amax, max(a))
    rc = d.stop()
    log = open(os.path.join(case, "log.bridgeInterFoam")).read()
    cont = [float(l.split("sum local = ")[1].split(",")[0]) for l in log.splitlines() if "sum local" in l]
    cont = cont[2::3]   # the final pressure corrector of each step (nCorrectors 3)
    # scale: max |ddt(eps)|*dt per step
    de = max(max(abs(x - y) for x, y in zip(eps_at(zc, k), eps_at(zc, k - 1))) for k in range(1, NSTEPS + 1))
    if corr == "yes":   # bounded, water volume lags by about one step
        ok = rc == 0 and worst < 1e-3 and amin > -1e-6 and amax < 1 + 1e-6 and max(cont) < 1e-3 * de
    else:               # conservative, not bounded (reported, not required)
        ok = rc == 0 and worst < 1e-9 and max(cont) < 1e-3 * de
    print("moving eps, correction %-3s, %d steps: max rel water volume drift %.2e, alpha in [%.2e, 1%+.2e], "
          "max continuity error %.1e (max eps change per step %.1e)  %s"
          % (corr, NSTEPS, worst, amin, amax - 1, max(cont), de, "ok" if ok else "FAIL"))
    return ok


def error_case(name, action):
    case = os.path.join(ROOT, "error-" + name)
    fc.prepare(case, {})
    d = fc.Driver(case)
    n = d.ncells
    good = ([1.0] * n, [0.0] * n, [0.0] * (3 * n), [0.0] * (3 * n))
    d.put(*good)
    d.step(1)
    answer = action(d, n, good)
    try:
        rc = d.proc.wait(30)
    except subprocess.TimeoutExpired:
        d.proc.kill()
        rc = "hang"
    d.logf.close()
    log = open(os.path.join(case, "log.bridgeInterFoam")).read()
    err = [l for l in log.splitlines() if l.startswith("ERROR")]
    ok = rc not in (0, "hang") and err and (answer is None or answer.startswith("error"))
    print("error %-10s: exit %s, %s, from_foam %r  %s"
          % (name, rc, err[0] if err else "no ERROR line", (answer or "").strip(), "ok" if ok else "FAIL"))
    return ok


def bad_size(d, n, good):
    d.put(*good)
    fc.write_bin(os.path.join(d.dir, "Ksl.bin"), [0.0] * (n - 1))
    d.to.write("step 2\n")
    d.to.flush()
    return d.fr.readline()


def bad_eps(d, n, good):
    d.put([0.0] + [1.0] * (n - 1), *good[1:])
    d.to.write("step 2\n")
    d.to.flush()
    return d.fr.readline()


def bad_line(d, n, good):
    d.to.write("go 2\n")
    d.to.flush()
    return d.fr.readline()


def eof(d, n, good):
    d.to.close()
    return d.fr.readline() or None


def main():
    os.makedirs(ROOT, exist_ok=True)
    oks = [moving("yes"), moving("no")]
    for name, act in (("bad-size", bad_size), ("eps=0", bad_eps), ("bad-line", bad_line), ("eof", eof)):
        oks.append(error_case(name, act))
    tmps = glob.glob(os.path.join(ROOT, "*", "exchange", "*.tmp"))
    print("left-over .tmp files: %d" % len(tmps))
    oks.append(not tmps)
    return 0 if all(oks) else 1


if __name__ == "__main__":
    sys.exit(main())
