#!/usr/bin/env python3
"""(b) Water at rest in a 20x10x30 box (0.2 x 0.1 x 0.3 m), walls, open top,
driven through the FIFOs for NSTEPS steps of 1 ms:

  rest-face-eps1:  level 0.15 m (on a cell face), eps = 1, Ksl = 0, Us = 0,
                   fExp = 0
  rest-cut-eps1:   level 0.1537 m (cuts a cell layer, alpha = 0.37 there),
                   same inputs.
                   Stock interFoam itself shows spurious currents of 2e-5 to
                   1.2e-4 m/s in these cases (1000:1 density ratio, 50 steps; not
                   removed by a tighter pressure tolerance or sigma = 0), so
                   these two cases also run stock interFoam and require the
                   same max|U| (to 1e-9 m/s) instead of max|U| < 1e-6
  rest-cut-eps06:  level 0.1537 m, eps = 0.6 everywhere (also the initial
                   voidfraction.bin), Ksl = 1e4, Us = 0,
                   fExp = (1 - eps)*rho*g: the reaction of the buoyancy that
                   the DEM side gives the particles (model B pressure term):
                   max|U| < 1e-6 m/s

p is compared with the hydrostatic rho_w*g*(level - z) + rho_a*g*(zmax - level)
in the cells that are all water (alpha = 1), relative bound 1e-4. Also checks
the cell order (x fastest, then y, then z) from C.bin and the exact initial
volume fraction of the cut cells (setAlphaField).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import foamcase as fc  # noqa: E402

ROOT = os.environ.get("BRIDGE_FOAM_TEST_DIR", "/tmp/bridge-foam-tests")
NSTEPS = int(os.environ.get("NSTEPS", "50"))
NX, NY, NZ = 20, 10, 30
LX, LY, LZ = 0.2, 0.1, 0.3
RHO_W, RHO_A, G = 1000.0, 1.0, 9.81


def check_order(C):
    dx, dy, dz = LX / NX, LY / NY, LZ / NZ
    worst = 0.0
    for k in range(NZ):
        for j in range(NY):
            for i in range(NX):
                c = i + NX * (j + NY * k)
                want = ((i + 0.5) * dx, (j + 0.5) * dy, (k + 0.5) * dz)
                worst = max(worst, max(abs(C[3 * c + d] - want[d]) for d in range(3)))
    return worst


def run_case(name, LEVEL, eps_value, ksl_value, with_fexp, compare_stock=False):
    case = os.path.join(ROOT, name)
    values = {"DOMAIN_XMAX": LX, "DOMAIN_YMAX": LY, "DOMAIN_ZMAX": LZ,
              "NX": NX, "NY": NY, "NZ": NZ, "WATER_LEVEL": LEVEL,
              "BC_YMIN": "wall", "BC_YMAX": "wall", "DELTA_T": 0.001,
              "END_TIME": "%.10g" % (NSTEPS * 0.001), "WRITE_INTERVAL": NSTEPS,
              # against stock interFoam: without the alpha continuity correction
              # (round-off identical; with it, differences at the pressure
              # tolerance grow into different spurious currents here)
              "EPS_CONT_CORR": "no" if compare_stock else "yes"}
    fc.prepare(case, values)
    stock_umax = None
    if compare_stock:
        stock = case + "-stock"
        fc.prepare(stock, values)
        fc.run(["interFoam"], stock, "log.interFoam")
        Us = fc.read_internal(os.path.join(stock, "%.10g" % (NSTEPS * 0.001), "U"))
        stock_umax = max(abs(c) for v in Us for c in v)
    n = NX * NY * NZ
    alpha0 = fc.read_internal(os.path.join(case, "0", "alpha.water"))
    kcut = int(LEVEL / (LZ / NZ))
    frac = LEVEL / (LZ / NZ) - kcut
    if frac > 1 - 1e-9:
        kcut, frac = kcut + 1, 0.0
    dfrac = max(abs(alpha0[i + NX * (j + NY * kcut)] - frac) for i in range(NX) for j in range(NY))

    ex = os.path.join(case, "exchange")
    os.makedirs(ex, exist_ok=True)
    eps = [eps_value] * n
    fc.write_bin(os.path.join(ex, "voidfraction.bin"), eps)   # initial eps
    d = fc.Driver(case)
    C = d.get("C")
    order_err = check_order(C)
    alpha = alpha0
    for k in range(1, NSTEPS + 1):
        fexp = [0.0] * (3 * n)
        if with_fexp:
            for c in range(n):
                rho = alpha[c] * RHO_W + (1 - alpha[c]) * RHO_A
                fexp[3 * c + 2] = -(1 - eps[c]) * rho * G
        d.put(eps, [ksl_value] * n, [0.0] * (3 * n), fexp)
        d.step(k)
        alpha = d.get("alpha")
    U = d.get("U")
    p = d.get("p")
    rc = d.stop()
    umax = max(abs(x) for x in U)
    worst_p = 0.0
    pmax = 0.0
    for c in range(n):
        if alpha[c] > 1 - 1e-12:
            z = C[3 * c + 2]
            pex = RHO_W * G * (LEVEL - z) + RHO_A * G * (LZ - LEVEL)
            worst_p = max(worst_p, abs(p[c] - pex))
            pmax = max(pmax, pex)
    if stock_umax is None:
        u_ok = umax < 1e-6
        stock_txt = ""
    else:
        u_ok = abs(umax - stock_umax) < 1e-9 and umax < 1e-3
        stock_txt = " (stock interFoam %.3e)" % stock_umax
    ok = rc == 0 and u_ok and order_err < 1e-12 and dfrac < 1e-9 and worst_p < 1e-4 * pmax
    print("%s: level %g, eps=%g Ksl=%g fExp=%s, %d steps: max|U| = %.3e m/s%s, "
          "max|p - p_hydrostatic| = %.3e Pa (max p %.1f Pa, rel %.1e), cell order err %.1e m, "
          "cut-cell alpha err %.1e (alpha %.4f)  %s"
          % (name, LEVEL, eps_value, ksl_value, "(1-eps)rho g" if with_fexp else "0", NSTEPS, umax,
             stock_txt, worst_p, pmax, worst_p / pmax, order_err, dfrac, frac, "ok" if ok else "FAIL"))
    return ok


def main():
    os.makedirs(ROOT, exist_ok=True)
    oks = [run_case("rest-face-eps1", 0.15, 1.0, 0.0, False, compare_stock=True),
           run_case("rest-cut-eps1", 0.1537, 1.0, 0.0, False, compare_stock=True),
           run_case("rest-cut-eps06", 0.1537, 0.6, 1e4, True)]
    return 0 if all(oks) else 1


if __name__ == "__main__":
    sys.exit(main())
