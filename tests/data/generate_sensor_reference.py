#!/usr/bin/python3
"""Independent golden values for the TDOA and FDOA sensor kinds (SPEC §13) and
their mixes with AOA and scan (SPEC §3), computed from first principles with
mpmath at 50 significant digits.

For every kind present in an epoch the script forms the explicit measurement
vector h(p) (raw bearings for AOA; differences against a reference UAV for the
difference kinds scan, tdoa, fdoa), its analytic Jacobian J, and the full
covariance Sigma of that vector, and computes FIM_kind = M_rep * J^T Sigma^-1 J
with an explicit matrix inverse.  Sigma is evaluated at the true p and held
fixed (the term differentiating Sigma is left out, SPEC §4).  The epoch FIM is
the sum over kinds.

Conventions
  * scan: the measurement vector is the TOI differences t_j - t_ref (seconds),
    h_j = s*(phi_j - phi_ref)/omega, Jacobian s*(grad phi_j - grad phi_ref)/omega,
    covariance sigma_ref^2 11^T + diag(sigma_j^2) (s^2).  The angle form
    (phi_j - phi_ref with covariance omega^2 * (...)) is computed too and
    asserted identical.
  * tdoa: t_i = d_i/c (the unknown emission time cancels in the differences).
  * fdoa: f_i = -(f0/c) v_i^T (r_i - p)/d_i, v_i held constant.
  * "fim" uses the first UAV of each difference kind (index order) as the
    reference, "fim_other_reference" the last one.  Every other choice of
    reference, and the raw-measurement form with the nuisance (t0, t_e,
    common frequency offset) eliminated, are asserted equal as well.
  * fim_by_kind blocks include the factor measurements_per_waypoint, so they
    sum to fim.

Checks (the script raises AssertionError if any fails): analytic Jacobians vs
mpmath.diff (1e-20 relative), reference independence, scan angle/TOI forms,
nuisance-elimination form, symmetry, positive definiteness, CRLB*FIM = I.

Run:  /usr/bin/python3 tests/data/generate_sensor_reference.py
It rewrites sensor_fim.json and sensor_crlb_path.json next to itself,
byte-identically on every run (fixed seed, random.Random.random() only).
"""

import json
import math
import os
import random

import mpmath as mp

mp.mp.dps = 50

C = mp.mpf(299792458)
KINDS = ("aoa", "scan", "tdoa", "fdoa")
DIFF_KINDS = ("scan", "tdoa", "fdoa")
SEED = 20240613
HERE = os.path.dirname(os.path.abspath(__file__))

JAC_TOL = mp.mpf("1e-20")
EQ_TOL = mp.mpf("1e-35")


def default_noise():
    return {
        "aoa": {"sigma_deg": 2.5, "reference_range": 50000, "range_exponent": 1.0},
        "scan": {"sigma_s": 0.01, "reference_range": 50000, "range_exponent": 1.0},
        "tdoa": {"sigma_s": 2e-08, "reference_range": 50000, "range_exponent": 1.0},
        "fdoa": {"sigma_hz": 1.0, "reference_range": 50000, "range_exponent": 1.0},
        "emitter_scan": {"period_s": 2.0, "direction": "ccw"},
        "emitter_carrier_hz": 1e9,
    }


# --------------------------------------------------------------------------
# measurement model (everything in mpmath; inputs are the exact doubles)
# --------------------------------------------------------------------------

def M(x):
    return mp.mpf(x)


def dist(p, r):
    return mp.sqrt((p[0] - r[0]) ** 2 + (p[1] - r[1]) ** 2)


def sigma_of(noise, kind, d):
    blk = noise[kind]
    if kind == "aoa":
        s_ref = M(blk["sigma_deg"]) * mp.pi / 180
    elif kind in ("scan", "tdoa"):
        s_ref = M(blk["sigma_s"])
    else:
        s_ref = M(blk["sigma_hz"])
    dd = d if d > 1000 else M(1000)
    return s_ref * (dd / M(blk["reference_range"])) ** M(blk["range_exponent"])


def scan_params(noise):
    omega = 2 * mp.pi / M(noise["emitter_scan"]["period_s"])
    s = M(1) if noise["emitter_scan"]["direction"] == "ccw" else M(-1)
    return omega, s


def raw_value(kind, noise, p, r, v):
    """Noise-free raw measurement of one UAV (nuisance t0 / t_e dropped)."""
    if kind == "aoa":
        return mp.atan2(p[1] - r[1], p[0] - r[0])
    if kind == "scan":
        omega, s = scan_params(noise)
        phi = mp.atan2(r[1] - p[1], r[0] - p[0])
        return s * phi / omega
    if kind == "tdoa":
        return dist(p, r) / C
    if kind == "fdoa":
        f0 = M(noise["emitter_carrier_hz"])
        ux, uy = r[0] - p[0], r[1] - p[1]
        d = mp.sqrt(ux * ux + uy * uy)
        ddot = (v[0] * ux + v[1] * uy) / d
        return -(f0 / C) * ddot
    raise ValueError(kind)


def raw_grad(kind, noise, p, r, v):
    """Analytic gradient of raw_value with respect to p = (px, py)."""
    ux, uy = r[0] - p[0], r[1] - p[1]          # u = r - p
    d2 = ux * ux + uy * uy
    d = mp.sqrt(d2)
    if kind == "aoa":
        # theta = atan2(py-ry, px-rx): grad = (-(py-ry), px-rx)/d^2 = (uy, -ux)/d^2
        return [uy / d2, -ux / d2]
    if kind == "scan":
        omega, s = scan_params(noise)
        # phi = atan2(uy, ux), du/dp = -I: grad phi = (uy, -ux)/d^2
        return [s * (uy / d2) / omega, s * (-ux / d2) / omega]
    if kind == "tdoa":
        # grad d = (p - r)/d = -u/d
        return [-ux / (d * C), -uy / (d * C)]
    if kind == "fdoa":
        f0 = M(noise["emitter_carrier_hz"])
        vu = v[0] * ux + v[1] * uy
        # d(ddot)/dp = -v/d + (v.u) u/d^3 ; f = -(f0/c) ddot
        k = f0 / C
        return [k * (v[0] / d - vu * ux / (d * d2)),
                k * (v[1] / d - vu * uy / (d * d2))]
    raise ValueError(kind)


def kind_uavs(sensors, kind):
    return [i for i, s in enumerate(sensors) if kind in s]


def build_system(kind, noise, p, uavs, vels, idx, ref):
    """Measurement function h(p), analytic J and covariance Sigma for one kind.

    idx: the UAV indices carrying the kind (index order); ref: the reference
    UAV (an element of idx) for a difference kind, ignored for aoa."""
    sig = [sigma_of(noise, kind, dist(p, uavs[i])) for i in idx]
    if kind == "aoa":
        rows = idx
        def h(px, py):
            q = (px, py)
            return [raw_value(kind, noise, q, uavs[i], vels[i]) for i in rows]
        J = mp.matrix([raw_grad(kind, noise, p, uavs[i], vels[i]) for i in rows])
        S = mp.diag([s ** 2 for s in sig])
        return h, J, S
    others = [i for i in idx if i != ref]
    def h(px, py):
        q = (px, py)
        h0 = raw_value(kind, noise, q, uavs[ref], vels[ref])
        return [raw_value(kind, noise, q, uavs[j], vels[j]) - h0 for j in others]
    g0 = raw_grad(kind, noise, p, uavs[ref], vels[ref])
    J = mp.matrix([[g[0] - g0[0], g[1] - g0[1]]
                   for g in (raw_grad(kind, noise, p, uavs[j], vels[j]) for j in others)])
    s_ref = sig[idx.index(ref)]
    n = len(others)
    S = mp.matrix(n, n)
    for a in range(n):
        for b in range(n):
            S[a, b] = s_ref ** 2
        S[a, a] += sigma_of(noise, kind, dist(p, uavs[others[a]])) ** 2
    return h, J, S


def check_jacobian(h, J, p):
    n = J.rows
    num = mp.matrix(n, 2)
    for col, order in ((0, (1, 0)), (1, (0, 1))):
        for a in range(n):
            num[a, col] = mp.diff(lambda x, y: h(x, y)[a], (p[0], p[1]), order)
    scale = max(abs(J[a, b]) for a in range(n) for b in range(2))
    err = max(abs(J[a, b] - num[a, b]) for a in range(n) for b in range(2))
    assert err <= JAC_TOL * scale, ("jacobian mismatch", err / scale)


def jsj(J, S):
    return J.T * mp.inverse(S) * J


def mat_close(A, B, tol=EQ_TOL):
    scale = max(abs(A[a, b]) for a in range(A.rows) for b in range(A.cols))
    err = max(abs(A[a, b] - B[a, b]) for a in range(A.rows) for b in range(A.cols))
    return err <= tol * scale


def kind_fim(kind, noise, p, uavs, vels, sensors, mrep, ref_choice):
    """FIM block of one kind (None if it contributes nothing)."""
    idx = kind_uavs(sensors, kind)
    if kind == "aoa":
        if not idx:
            return None
        h, J, S = build_system(kind, noise, p, uavs, vels, idx, None)
        check_jacobian(h, J, p)
        return mrep * jsj(J, S)
    if len(idx) < 2:
        return None
    ref = idx[0] if ref_choice == "first" else idx[-1]
    h, J, S = build_system(kind, noise, p, uavs, vels, idx, ref)
    check_jacobian(h, J, p)
    return mrep * jsj(J, S)


def cross_checks(kind, noise, p, uavs, vels, sensors, F):
    """Extra assertions on a difference kind's block F (computed with mrep=1)."""
    idx = kind_uavs(sensors, kind)
    # every reference gives the same FIM
    for ref in idx:
        _, J, S = build_system(kind, noise, p, uavs, vels, idx, ref)
        assert mat_close(jsj(J, S), F), (kind, "reference dependence", ref)
    # raw measurements with a common unknown offset, eliminated from the 3x3 FIM
    n = len(idx)
    Ja = mp.matrix(n, 3)
    Sa = mp.matrix(n, n)
    for a, i in enumerate(idx):
        g = raw_grad(kind, noise, p, uavs[i], vels[i])
        Ja[a, 0], Ja[a, 1], Ja[a, 2] = g[0], g[1], 1
        Sa[a, a] = sigma_of(noise, kind, dist(p, uavs[i])) ** 2
    Fa = jsj(Ja, Sa)
    Fe = mp.matrix(2, 2)
    for a in range(2):
        for b in range(2):
            Fe[a, b] = Fa[a, b] - Fa[a, 2] * Fa[b, 2] / Fa[2, 2]
    assert mat_close(Fe, F), (kind, "nuisance elimination")
    if kind == "scan":
        # angle form: phi_j - phi_0 with covariance omega^2 (sigma_0^2 11^T + diag)
        omega, s = scan_params(noise)
        _, J, S = build_system(kind, noise, p, uavs, vels, idx, idx[0])
        Fang = jsj(J * (s * omega), S * omega ** 2)
        assert mat_close(Fang, F), "scan angle form"


def epoch(noise, p, uavs, vels, sensors, mrep):
    """Returns fim, fim_other_reference, fim_by_kind (mpmath matrices)."""
    total = mp.matrix(2, 2)
    other = mp.matrix(2, 2)
    by_kind = {}
    for kind in KINDS:
        F = kind_fim(kind, noise, p, uavs, vels, sensors, mrep, "first")
        if F is None:
            continue
        Fo = kind_fim(kind, noise, p, uavs, vels, sensors, mrep, "last")
        assert mat_close(F, Fo), (kind, "first/last reference")
        if kind in DIFF_KINDS:
            cross_checks(kind, noise, p, uavs, vels, sensors, F / mrep)
        by_kind[kind] = F
        total += F
        other += Fo
    return total, other, by_kind


def check_spd(F):
    assert abs(F[0, 1] - F[1, 0]) <= EQ_TOL * abs(F[0, 1]), "asymmetric"
    assert F[0, 0] > 0 and F[1, 1] > 0 and mp.det(F) > 0, "not positive definite"


def cond(F):
    ev = mp.eigsy(F)[0]
    return max(ev) / min(ev)


# --------------------------------------------------------------------------
# output helpers
# --------------------------------------------------------------------------

def fl(x):
    return float(x)


def mat_out(A):
    return [[fl(A[a, b]) for b in range(A.cols)] for a in range(A.rows)]


def write_json(name, obj):
    path = os.path.join(HERE, name)
    with open(path, "w") as f:
        json.dump(obj, f, indent=1)
        f.write("\n")


# --------------------------------------------------------------------------
# epoch cases
# --------------------------------------------------------------------------

class Rng:
    """Only random.Random.random() is used, whose stream is stable."""

    def __init__(self, seed):
        self.r = random.Random(seed)

    def u(self, a, b):
        return a + (b - a) * self.r.random()

    def i(self, n):
        return min(int(self.r.random() * n), n - 1)


def random_sensors(rng, n):
    while True:
        sensors = []
        for _ in range(n):
            s = [k for k in KINDS if rng.r.random() < 0.5]
            if not s:
                s = [KINDS[rng.i(4)]]
            sensors.append(s)
        ok = all(len(kind_uavs(sensors, k)) != 1 for k in DIFF_KINDS)
        kinds_present = {k for s in sensors for k in s}
        if ok and len(kinds_present) >= 2:
            return sensors


MIXES = (
    # (name, sensors-per-UAV or None for random, number of cases, UAV count range)
    ("tdoa", ["tdoa"], 5, (3, 6)),
    ("fdoa", ["fdoa"], 5, (3, 6)),
    ("aoa+tdoa", ["aoa", "tdoa"], 5, (2, 6)),
    ("aoa+fdoa", ["aoa", "fdoa"], 5, (2, 6)),
    ("scan+tdoa", ["scan", "tdoa"], 5, (2, 6)),
    ("all", ["aoa", "scan", "tdoa", "fdoa"], 6, (2, 6)),
    ("random", None, 9, (2, 6)),
)


def well_posed(F, by_kind, crlb):
    """Reject cases a double-precision implementation could not match to
    1e-9 element-wise: ill-conditioned FIMs, near-zero off-diagonals."""
    if cond(F) > mp.mpf(1e5):
        return False
    for A in [F, crlb] + list(by_kind.values()):
        if abs(A[0, 1]) < mp.mpf("1e-3") * mp.sqrt(abs(A[0, 0] * A[1, 1])):
            return False
    return True


def make_case(rng, case_no, mix_sensors, nrange):
    while True:
        n = nrange[0] + rng.i(nrange[1] - nrange[0] + 1)
        emitter = [rng.u(-40000, 40000), rng.u(-40000, 40000)]
        uavs, vels = [], []
        for _ in range(n):
            rho, ang = rng.u(5000, 80000), rng.u(-math.pi, math.pi)
            uavs.append([emitter[0] + rho * math.cos(ang), emitter[1] + rho * math.sin(ang)])
            spd, hd = rng.u(10, 60), rng.u(-math.pi, math.pi)
            vels.append([spd * math.cos(hd), spd * math.sin(hd)])
        sensors = [list(mix_sensors) for _ in range(n)] if mix_sensors else random_sensors(rng, n)

        noise = default_noise()
        gam = float(case_no % 3)
        for k in KINDS:
            noise[k]["range_exponent"] = gam
        if mix_sensors is None:                       # per-kind exponents
            for k in KINDS:
                noise[k]["range_exponent"] = float(rng.i(3))
        noise["emitter_scan"]["direction"] = "ccw" if case_no % 2 == 0 else "cw"
        if case_no % 6 == 5:                          # non-default sigmas/carrier
            noise["aoa"]["sigma_deg"] = 1.75
            noise["aoa"]["reference_range"] = 30000
            noise["scan"]["sigma_s"] = 0.004
            noise["scan"]["reference_range"] = 40000
            noise["tdoa"]["sigma_s"] = 5e-08
            noise["tdoa"]["reference_range"] = 20000
            noise["fdoa"]["sigma_hz"] = 0.3
            noise["fdoa"]["reference_range"] = 60000
            noise["emitter_scan"]["period_s"] = 3.5
            noise["emitter_carrier_hz"] = 2.4e9
        mrep = 3 if case_no in (7, 26) else 1

        p = [M(emitter[0]), M(emitter[1])]
        R = [[M(a), M(b)] for a, b in uavs]
        V = [[M(a), M(b)] for a, b in vels]
        F, Fo, by_kind = epoch(noise, p, R, V, sensors, mrep)
        if mp.det(F) <= 0:
            continue
        crlb = mp.inverse(F)
        if not well_posed(F, by_kind, crlb):
            continue
        check_spd(F)
        check_spd(crlb)
        assert mat_close(crlb * F, mp.eye(2)), "CRLB*FIM != I"
        if mix_sensors == ["tdoa"] or mix_sensors == ["fdoa"]:
            assert n >= 3
        return {
            "mix": None,
            "sensors": sensors,
            "noise": noise,
            "measurements_per_waypoint": mrep,
            "emitter": emitter,
            "uav_positions": uavs,
            "uav_velocities": vels,
            "fim": mat_out(F),
            "fim_other_reference": mat_out(Fo),
            "crlb": mat_out(crlb),
            "log_det_fim": fl(mp.log(mp.det(F))),
            "fim_by_kind": {k: mat_out(A) for k, A in by_kind.items()},
        }


def rank_one_check():
    """Hand check: 2-UAV TDOA is rank 1 (one difference), and a single TDOA UAV
    contributes nothing."""
    noise = default_noise()
    p = [M(1234.5), M(-678.25)]
    R = [[M(30000), M(10000)], [M(-20000), M(45000)]]
    V = [[M(10), M(0)], [M(0), M(10)]]
    F, _, by = epoch(noise, p, R, V, [["tdoa"], ["tdoa"]], 1)
    assert abs(mp.det(F)) <= mp.mpf("1e-40") * (F[0, 0] * F[1, 1]), "2-UAV TDOA not rank 1"
    # by hand: J = grad t_1 - grad t_0, Sigma = sigma_0^2 + sigma_1^2 (scalar)
    g = [(p[k] - R[1][k]) / (dist(p, R[1]) * C) - (p[k] - R[0][k]) / (dist(p, R[0]) * C)
         for k in range(2)]
    s2 = sum(sigma_of(noise, "tdoa", dist(p, r)) ** 2 for r in R)
    for a in range(2):
        for b in range(2):
            assert abs(F[a, b] - g[a] * g[b] / s2) <= EQ_TOL * abs(F[a, a])
    F1, _, by1 = epoch(noise, p, R, V, [["tdoa"], ["aoa"]], 1)
    assert "tdoa" not in by1 and list(by1) == ["aoa"]


def epoch_cases():
    rng = Rng(SEED)
    cases = []
    case_no = 0
    for name, sensors, count, nrange in MIXES:
        for _ in range(count):
            c = make_case(rng, case_no, sensors, nrange)
            c["mix"] = name
            cases.append(c)
            case_no += 1
    return cases


# --------------------------------------------------------------------------
# path cases
# --------------------------------------------------------------------------

PATH_STARTS = [[-45000.0, 25000.0], [-42000.0, 30000.0], [-44000.0, 33000.0]]
PATH_HEADING_DEG = [0.0, 45.0, -30.0]
PATH_BASE_DEG = [-20.0, -10.0, 5.0]      # direction of the first move
PATH_TURN_DEG = [1.5, -1.0, -2.0]        # turn per step (gentle curve)
PATH_K = 20
STEP = 900
SPEED = 30


def path_geometry():
    pos = [[list(s) for s in PATH_STARTS]]
    for k in range(1, PATH_K):
        row = []
        for i, prev in enumerate(pos[-1]):
            a = (M(PATH_BASE_DEG[i]) + (k - 1) * M(PATH_TURN_DEG[i])) * mp.pi / 180
            row.append([fl(M(prev[0]) + STEP * mp.cos(a)), fl(M(prev[1]) + STEP * mp.sin(a))])
        pos.append(row)
    vel = []
    for k in range(PATH_K):
        row = []
        for i in range(len(PATH_STARTS)):
            if k == 0:
                h = M(PATH_HEADING_DEG[i]) * mp.pi / 180
                row.append([SPEED * mp.cos(h), SPEED * mp.sin(h)])
            else:
                dx = M(pos[k][i][0]) - M(pos[k - 1][i][0])
                dy = M(pos[k][i][1]) - M(pos[k - 1][i][1])
                n = mp.sqrt(dx * dx + dy * dy)
                assert n > 0
                row.append([SPEED * dx / n, SPEED * dy / n])
        vel.append(row)
    return pos, vel


def path_case(sensor_set):
    pos, vel = path_geometry()
    noise = default_noise()
    sensors = [list(sensor_set) for _ in PATH_STARTS]
    p = [M(0), M(0)]
    cum = mp.matrix(2, 2)
    crlbs, fims = [], []
    for k in range(PATH_K):
        R = [[M(a), M(b)] for a, b in pos[k]]
        F, Fo, _ = epoch(noise, p, R, vel[k], sensors, 1)
        for r in R:
            assert dist(p, r) > 5000
        cum += F
        assert mp.det(cum) > 0 and cond(cum) < mp.mpf(1e6), ("ill-conditioned", k)
        cr = mp.inverse(cum)
        check_spd(cr)
        crlbs.append(mat_out(cr))
        fims.append(mat_out(F))
    return {
        "sensors": sensors,
        "noise": noise,
        "measurements_per_waypoint": 1,
        "emitter": [0.0, 0.0],
        "speed": SPEED,
        "uav_heading_deg": PATH_HEADING_DEG,
        "uav_positions": pos,
        "uav_velocities": [[[fl(a), fl(b)] for a, b in row] for row in vel],
        "epoch_fim": fims,
        "crlb": crlbs,
    }


def main():
    rank_one_check()
    write_json("sensor_fim.json", epoch_cases())
    write_json("sensor_crlb_path.json",
               [path_case(["aoa", "scan", "tdoa", "fdoa"]), path_case(["tdoa"])])


if __name__ == "__main__":
    main()
