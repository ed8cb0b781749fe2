"""
The source's PD+G sine run (section 7.2, Figures 9, 10) as a python-control user writes it.

The baseline that benchmarks/bench_startup.py runs as a whole process beside `arm-control`.

    python benchmarks/pc_pdg_sine.py [--duration 20]

The arm of section 7.1 written out in numpy (D, C q', F, G of docs/DESIGN.md section 1), the
law eq. 40 with eq. 38's gains (zeta = 1, wn = 12, Jp = (0.0263, 0.0236)) saturated to
1.18 N m and evaluated continuously (no zero-order hold), one continuous `nlsys` of the closed
loop whose input is the reference q_d = sin t, q_d' = cos t given at 1 kHz points, and
`input_output_response` over those points (solve_ivp, RK45, its default tolerances). Prints the
max |e| of each joint over t >= 2 s as JSON, as `arm-control simulate --json` prints it.
"""

import argparse
import json

import control as ct
import numpy as np

L1, m1, m2, I1, I2, b1, b2, g, tau_max = 0.095, 0.095, 0.37, 2.27e-2, 2.27e-2, 0.24, 0.16, \
    9.81, 1.18
lc1, lc2 = L1 / 2, 0.1 / 2
Jp, zeta, wn = np.array([0.0263, 0.0236]), 1.0, 12.0
Kp, Kd = Jp * wn**2, 2 * zeta * wn * Jp      # eq. 38, B = 0, K = 1


def gravity(q):
    g12 = m2 * lc2 * g * np.cos(q[0] + q[1])
    return np.array([(m1 * lc1 + m2 * L1) * g * np.cos(q[0]) + g12, g12])


def closed_loop(t, x, u, params):
    """Step the arm under the saturated PD+G torque: x = (q, q'), u = (q_d, q_d')."""
    q, dq = x[:2], x[2:]
    tau = np.clip(Kd * (u[2:] - dq) + Kp * (u[:2] - q) + gravity(q), -tau_max, tau_max)
    c2, h = np.cos(q[1]), -m2 * L1 * lc2 * np.sin(q[1])
    d11 = m1 * lc1**2 + m2 * (L1**2 + lc2**2 + 2 * L1 * lc2 * c2) + I1 + I2
    d12 = m2 * (lc2**2 + L1 * lc2 * c2) + I2
    D = np.array([[d11, d12], [d12, m2 * lc2**2 + I2]])
    V = np.array([h * (2 * dq[0] * dq[1] + dq[1]**2) + b1 * dq[0], -h * dq[0]**2 + b2 * dq[1]])
    return np.concatenate([dq, np.linalg.solve(D, tau - V - gravity(q))])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--duration', type=float, default=20.0)
    args = ap.parse_args()
    arm = ct.nlsys(closed_loop, lambda t, x, u, params: x[:2], inputs=4, outputs=2, states=4,
                   name='pdg_arm')
    T = np.linspace(0.0, args.duration, int(round(args.duration * 1000)) + 1)
    U = np.vstack([np.sin(T), np.sin(T), np.cos(T), np.cos(T)])
    response = ct.input_output_response(arm, T, U, np.zeros(4))
    e = U[:2] - response.outputs
    print(json.dumps({'max_abs_error': np.max(np.abs(e[:, T >= 2.0]), axis=1).tolist()}))


if __name__ == '__main__':
    main()
