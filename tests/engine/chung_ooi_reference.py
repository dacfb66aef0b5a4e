#!/usr/bin/env python3
"""Reference values of Chung & Ooi (2011) Test 4 for tests/engine/chung_ooi_test.cpp, computed
here independently of the engine (standard library only, no pipeflow code).

Test 4: an Al oxide sphere (E = 3.8e11 Pa, nu = 0.23, rho = 4000 kg/m^3, R = 2.5 mm) hits a rigid
plane at |v| = 3.9 m/s, theta = 5...85 deg from the normal, without spin; mu = 0.092, e = 0.98;
the law of LIGGGHTS `pair gran model hertz tangential history` (limitForce off), from its
published equations (§1c and §2 of the project's contact reference notes, docs/validation.md):
  normal      F_n = k xi^1.5 + gamma_n dxi/dt,  k = 4/3 E* sqrt(R*),
              gamma_n = 2 sqrt(5/6) |beta| sqrt(S_n m*),  S_n = 2 E* sqrt(R* xi)   (attraction allowed)
  tangential  s += v_c dt (total spring), k_t = 8 G* sqrt(R* xi);
              k_t |s| > mu |F_n|: F_t = -mu |F_n| sgn(s), s = -F_t / k_t (no damping);
              else F_t = -k_t s - gamma_t v_c,  gamma_t = 2 sqrt(5/6) |beta| sqrt(k_t m*)
  beta = ln e / sqrt(ln^2 e + pi^2); rigid plane: E* = E/(1-nu^2), G* = G/(2-nu), R* = R, m* = m.
A sphere on a plane reduces exactly to two equations of the contact point: m xi'' = -F_n and
(2m/7) v_c' = F_t (I = 2/5 m R^2, no rolling resistance). After the contact, with
J_t = (2m/7)(v_c' - v_t): e_t = 1 + J_t/(m v_t), omega' = (5/2) J_t/(m R) [rad/s], and the rebound
angle at the contact point atan2(v_c', e_n v_n) [deg].

Integration: velocity Verlet with N steps per Hertz contact time t_c(v_n), Richardson-extrapolated
for a first-order error (2 f(2N) - f(N)) at N = 10000, 20000 and 40000; the range of those three
estimates (stick-slip jitter: up to about 0.005 rad/s and 0.0005 deg) is what the values are known
to. The rows are printed at the precision of the test's table: e_t to 1e-5, omega' to 0.01 rad/s,
the angle to 0.001 deg (the estimate at N = 10000 alone, --levels 1, gives the test's rows digit
for digit).

usage: chung_ooi_reference.py [--check tests/engine/chung_ooi_test.cpp] [--steps N] [--levels K]
  --check: also compare with the rows of that file's Test 4 table; exit 1 if a row differs from
  the values computed here by more than half its last digit plus the range of the estimates."""

import argparse
import math
import re
import sys

E, NU, RHO, R = 3.8e11, 0.23, 4000.0, 0.0025
V, MU, E_IN = 3.9, 0.092, 0.98
ANGLES = [5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 60, 70, 80, 85]
SQ56 = math.sqrt(5.0 / 6.0)


def impact(theta_deg, n_steps):
    """(e_n, e_t, omega' [rad/s], rebound angle [deg]) with n_steps steps per t_c."""
    m = RHO * 4.0 / 3.0 * math.pi * R ** 3
    g = E / (2.0 * (1.0 + NU))
    e_star, g_star, r_star = E / (1.0 - NU * NU), g / (2.0 - NU), R
    m_n, m_t = m, 2.0 * m / 7.0
    th = math.radians(theta_deg)
    vn, vt = V * math.cos(th), V * math.sin(th)
    k = 4.0 / 3.0 * e_star * math.sqrt(r_star)
    t_c = 2.868266 * (m_n ** 2 / (r_star * e_star ** 2 * vn)) ** 0.2  # Hertz, elastic
    h = t_c / n_steps
    ln_e = math.log(E_IN)
    c = 2.0 * SQ56 * abs(ln_e / math.sqrt(ln_e * ln_e + math.pi * math.pi))
    x, xd, vc, s, a_n, a_t = 0.0, vn, vt, 0.0, 0.0, 0.0  # xi, dxi/dt (> 0 approaching), v_c, spring
    for _ in range(40 * n_steps):
        xdh, vch = xd + 0.5 * h * a_n, vc + 0.5 * h * a_t
        x += h * xdh
        if x <= 0.0:  # separated: the velocities of this step are the rebound
            xd, vc = xdh, vch
            break
        sq = math.sqrt(r_star * x)
        kt = 8.0 * g_star * sq
        fn = k * x ** 1.5 + c * math.sqrt(2.0 * e_star * sq * m_n) * xdh
        s += vch * h
        cap = MU * abs(fn)
        if kt * abs(s) > cap:
            ft = -cap * math.copysign(1.0, s)
            s = -ft / kt
        else:
            ft = -kt * s - c * math.sqrt(kt * m_n) * vch
        a_n, a_t = -fn / m_n, ft / m_t
        xd, vc = xdh + 0.5 * h * a_n, vch + 0.5 * h * a_t
    else:
        raise RuntimeError(f"theta {theta_deg}: no separation within 40 t_c")
    e_n = -xd / vn
    j_t = m_t * (vc - vt)
    return e_n, 1.0 + j_t / (m * vt), 2.5 * j_t / (m * R), math.degrees(math.atan2(vc, e_n * vn))


def rows(n_steps, levels=3):
    """Per angle: the Richardson estimates 2 f(2N) - f(N) at N = n_steps, 2 n_steps, ...
    (`levels` of them): (theta, finest estimate, max - min of the estimates). The stick-slip
    switching makes the estimates jitter with N (the onset of sliding falls between steps
    differently), so their range, not the step to the last one, is what the values are known to."""
    out = []
    for a in ANGLES:
        f = [impact(a, n_steps * 2 ** k) for k in range(levels + 1)]
        est = [[2 * b - c for b, c in zip(f[k + 1], f[k])] for k in range(levels)]
        out.append((a, est[-1], [max(col) - min(col) for col in zip(*est)]))
    return out


def table_of(path):
    """{theta: (e_t, omega, angle)} of the first `rows = {...}` table of Test 4 in path."""
    text = open(path).read()
    body = text[text.index("TEST(ChungOoi, Test4ObliqueImpactOnRigidPlane)"):]
    body = body[body.index("rows = {"):]
    body = body[:body.index("};")]
    num = r"(-?[0-9.]+)"
    return {float(t): tuple(map(float, v)) for t, *v in
            re.findall(r"\{" + r",\s*".join([num] * 4) + r"\}", body)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", metavar="CPP")
    ap.add_argument("--steps", type=int, default=10000, help="the coarsest N (default 10000)")
    ap.add_argument("--levels", type=int, default=3, help="Richardson estimates at N, 2N, 4N, ... (default 3)")
    a = ap.parse_args()
    computed = rows(a.steps, a.levels)
    ns = ", ".join(str(a.steps * 2 ** k) for k in range(a.levels))
    print(f"# Chung & Ooi Test 4, LIGGGHTS hertz + history; Richardson estimates 2 f(2N) - f(N) at N = {ns} "
          f"steps per t_c; the finest shown")
    print("# theta, e_t, omega' [rad/s], rebound angle [deg]   (e_n; range of the estimates: e_t, omega', angle)")
    for t, (e_n, e_t, w, ang), (_, de, dw, da) in computed:
        print(f"{{{t}, {e_t:.5f}, {w:.2f}, {ang:.3f}}},   // e_n {e_n:.6f}; range {de:.1e}, {dw:.1e}, {da:.1e}")
    if not a.check:
        return 0
    table = table_of(a.check)
    bad = 0
    if sorted(table) != [float(t) for t in ANGLES]:
        print(f"FAIL: {a.check}: angles {sorted(table)}, expected {ANGLES}")
        return 1
    for t, (_, e_t, w, ang), (_, de, dw, da) in computed:
        want = table[float(t)]
        # half a unit of the table's last digit, plus the range of the estimates
        for name, got, have, tol in (("e_t", e_t, want[0], 0.5e-5 + de), ("omega'", w, want[1], 0.005 + dw),
                                     ("angle", ang, want[2], 0.0005 + da)):
            if abs(got - have) > tol:
                bad += 1
                print(f"FAIL: theta {t}: {name} in {a.check} is {have}, computed {got:.6f} (tolerance {tol:.1e})")
    print(f"{len(ANGLES)} rows compared with {a.check}: {'all agree' if not bad else f'{bad} values differ'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
