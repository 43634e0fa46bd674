#!/usr/bin/env python3
"""Helpers for the openfoam-case-templates tests (python3 standard library only).

- fill(): copy the templates (system/ constant/ 0/) and substitute @NAME@
- prepare(): fill + blockMesh + setAlphaField
- Driver: drives bridgeInterFoam through the FIFO protocol of PROTOCOL.md
- read_internal(): internalField of an ASCII OpenFOAM field file
"""
import array
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TEMPLATES = os.path.dirname(HERE)
CACHE = os.path.join(os.environ.get("BRIDGE_CACHE", os.path.expanduser("~/.cache/bridge")), "openfoam-v1912")

# Values a test normally wants; every placeholder must end up with a value.
DEFAULTS = {
    "DOMAIN_XMIN": "0", "DOMAIN_YMIN": "0", "DOMAIN_ZMIN": "0",
    "DOMAIN_XMAX": "0.2", "DOMAIN_YMAX": "0.01", "DOMAIN_ZMAX": "0.2",
    "NX": "20", "NY": "1", "NZ": "20",
    "DELTA_T": "0.001", "END_TIME": "1000", "WRITE_INTERVAL": "100000",
    "WATER_LEVEL": "0.1",
    "BC_XMIN": "wall", "BC_XMAX": "wall", "BC_YMIN": "slip", "BC_YMAX": "slip",
    "BC_ZMIN": "wall", "BC_ZMAX": "open",
    "RHO_WATER": "1000", "NU_WATER": "1e-06", "RHO_AIR": "1", "NU_AIR": "1.48e-05",
    "SIGMA": "0.07", "GRAVITY": "9.81",
    "P_TOL": "1e-07", "EPS_CONT_CORR": "yes",
}

PLACEHOLDER = re.compile(r"@([A-Z0-9_]+)@")


def foam_env():
    env = dict(os.environ)
    env.update({
        "WM_PROJECT": "OpenFOAM", "WM_PROJECT_VERSION": "v1912",
        "WM_PROJECT_DIR": "/usr/share/openfoam", "FOAM_ETC": "/usr/share/openfoam/etc",
    })
    envsh = os.path.join(CACHE, "env.sh")
    if os.path.exists(envsh):
        for line in open(envsh):
            m = re.match(r"\s*export\s+([A-Za-z_][A-Za-z0-9_]*)=(.*)$", line)
            if m:
                env[m.group(1)] = m.group(2).strip()
    return env


def solver_path():
    return os.path.join(CACHE, "bin", "bridgeInterFoam")


def fill(case, values):
    """Copy the templates into case/ with every @NAME@ replaced."""
    vals = dict(DEFAULTS)
    vals.update({k: str(v) for k, v in values.items()})
    for sub in ("system", "constant", "0"):
        for name in sorted(os.listdir(os.path.join(TEMPLATES, sub))):
            src = os.path.join(TEMPLATES, sub, name)
            text = open(src).read()

            def rep(m):
                if m.group(1) not in vals:
                    raise KeyError("no value for placeholder @%s@ in %s" % (m.group(1), src))
                return vals[m.group(1)]
            out = PLACEHOLDER.sub(rep, text)
            os.makedirs(os.path.join(case, sub), exist_ok=True)
            open(os.path.join(case, sub, name), "w").write(out)


def run(cmd, case, log):
    with open(os.path.join(case, log), "w") as f:
        r = subprocess.run(cmd, cwd=case, env=foam_env(), stdout=f, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        sys.exit("ERROR %s failed in %s (see %s)" % (" ".join(cmd), case, log))


def prepare(case, values):
    if os.path.exists(case):
        subprocess.run(["rm", "-rf", case], check=True)
    fill(case, values)
    run(["blockMesh"], case, "log.blockMesh")
    run(["setAlphaField"], case, "log.setAlphaField")


def read_internal(path):
    """internalField of an ASCII OpenFOAM field: list of floats or of 3-tuples."""
    text = open(path).read()
    i = text.index("internalField")
    rest = text[i + len("internalField"):].lstrip()
    if rest.startswith("uniform"):
        raise ValueError("uniform field in %s" % path)
    m = re.match(r"nonuniform\s+List<(scalar|vector)>\s*(\d+)\s*\(", rest)
    if not m:
        raise ValueError("cannot parse %s" % path)
    kind, n = m.group(1), int(m.group(2))
    body = rest[m.end():]
    if kind == "scalar":
        vals = body.split(None, n)[:n]
        return [float(v) for v in vals]
    tuples = re.findall(r"\(\s*([^\s()]+)\s+([^\s()]+)\s+([^\s()]+)\s*\)", body)
    return [tuple(float(x) for x in t) for t in tuples[:n]]


def write_bin(path, values):
    a = array.array("d", values)
    with open(path, "wb") as f:
        a.tofile(f)


def read_bin(path):
    a = array.array("d")
    with open(path, "rb") as f:
        a.frombytes(f.read())
    return a


class Driver:
    """The bridge side of PROTOCOL.md."""

    def __init__(self, case, exchange=None, log="log.bridgeInterFoam", extra_args=()):
        self.case = case
        self.dir = exchange or os.path.join(case, "exchange")
        os.makedirs(self.dir, exist_ok=True)
        for n in ("to_foam", "from_foam"):
            p = os.path.join(self.dir, n)
            if os.path.exists(p):
                os.unlink(p)
            os.mkfifo(p)
        self.logf = open(os.path.join(case, log), "w")
        self.proc = subprocess.Popen([solver_path(), "-case", case, "-exchangeDir", self.dir] + list(extra_args),
                                     env=foam_env(), stdout=self.logf, stderr=subprocess.STDOUT)
        # same order as the solver: to_foam, then from_foam
        self.to = open(os.path.join(self.dir, "to_foam"), "w")
        self.fr = open(os.path.join(self.dir, "from_foam"), "r")
        self.ncells = len(read_bin(os.path.join(self.dir, "V.bin")))

    def put(self, eps, ksl, us, fexp):
        n = self.ncells
        for name, vals, size in (("voidfraction", eps, n), ("Ksl", ksl, n), ("Us", us, 3 * n), ("fExp", fexp, 3 * n)):
            if len(vals) != size:
                raise ValueError("%s: %d values, expected %d" % (name, len(vals), size))
            write_bin(os.path.join(self.dir, name + ".bin"), vals)

    def step(self, k):
        self.to.write("step %d\n" % k)
        self.to.flush()
        line = self.fr.readline()
        if line.strip() != "done %d" % k:
            raise RuntimeError("step %d: solver answered %r (exit %s)" % (k, line, self.proc.poll()))

    def get(self, name):
        return read_bin(os.path.join(self.dir, name + ".bin"))

    def stop(self, timeout=60):
        self.to.write("stop\n")
        self.to.flush()
        self.to.close()
        rc = self.proc.wait(timeout)
        self.fr.close()
        self.logf.close()
        return rc
