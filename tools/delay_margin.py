#!/usr/bin/python3
"""Delay margin of the task-space impedance, axis by axis: the method behind the default gains.

The decoupled tool-tip task is the closed loop Lambda_1 x'' = -K x - D x' (6 coordinates, eq. 18
linearised at rest), with the force computed from the state sampled every dt and applied,
zero-order held, `delay` periods later (FRI latency). The sampled system is exact (ZOH of a
double integrator); the script prints the spectral radius of its closed-loop matrix for each
delay and K_D scale, and the largest stable delay (rho < 1; the smaller, the better damped).

Usage: /usr/bin/python3 tools/delay_margin.py [--k 6 values] [--kd 6 values]
"""
import argparse

import numpy as np

DT = 1e-3
# Lambda_1 = (J1 M^-1 J1^T)^-1 at the default bent pose q_deg = [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]
# (E axes, linear first; kg, kg m, kg m^2), from the model's CRBA and body Jacobian. Its
# off-diagonal x-ry and y-rx terms make the MIMO margin smaller than the per-axis one.
LAMBDA1 = np.array([
    [8.53339, 0.06813, 0.25351, 0.01335, -1.57158, 0.0],
    [0.06813, 3.75825, -0.02031, 0.63001, -0.01349, 0.0048],
    [0.25351, -0.02031, 3.33239, -0.00399, -0.05499, 0.0],
    [0.01335, 0.63001, -0.00399, 0.12815, -0.00264, 0.00048],
    [-1.57158, -0.01349, -0.05499, -0.00264, 0.30120, 0.0],
    [0.0, 0.0048, 0.0, 0.00048, 0.0, 0.0007374]])


def spectral_radius(Lambda, K, D, delay, dt=DT):
    """Closed loop Lambda x'' = -K x - D x' (x: 6 task coordinates), the force computed from
    the sampled state and applied, zero-order held, `delay` periods later."""
    n = Lambda.shape[0]
    Li = np.linalg.inv(Lambda)
    Ad = np.block([[np.eye(n), dt * np.eye(n)], [np.zeros((n, n)), np.eye(n)]])
    Bd = np.vstack([0.5 * dt * dt * Li, dt * Li])
    G = -np.hstack([K, D])  # u = G [x; v]
    size = 2 * n + n * delay
    A = np.zeros((size, size))
    if delay == 0:
        A[:2 * n, :2 * n] = Ad + Bd @ G
    else:
        A[:2 * n, :2 * n] = Ad
        A[:2 * n, size - n:] = Bd  # the oldest command in the pipe acts
        A[2 * n:3 * n, :2 * n] = G  # the newest enters it
        for i in range(1, delay):
            A[2 * n + i * n:3 * n + i * n, 2 * n + (i - 1) * n:3 * n + (i - 1) * n] = np.eye(n)
    return max(abs(np.linalg.eigvals(A)))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--k", type=float, nargs=6, default=[1000, 1000, 1000, 60, 60, 60],
                        help="K_P (3) and K_O (3) diagonals")
    parser.add_argument("--kd", type=float, nargs=6, default=[120, 90, 100, 6, 8, 0.3],
                        help="K_D diagonal")
    parser.add_argument("--max-delay", type=int, default=6)
    args = parser.parse_args()
    K = np.diag(args.k)
    print("K =", args.k, " K_D =", args.kd)
    print("K_D scale  rho(delay = 0 .. %d periods)            largest stable delay" % args.max_delay)
    for scale in [0.25, 0.5, 0.75, 1.0, 1.5, 2.0]:
        D = np.diag(args.kd) * scale
        rho = [spectral_radius(LAMBDA1, K, D, n) for n in range(args.max_delay + 1)]
        margin = -1
        for n, r in enumerate(rho):
            if r >= 1.0:
                break
            margin = n
        print(f"{scale:8.2f}   " + " ".join(f"{r:.4f}" for r in rho) + f"   {margin}")


if __name__ == "__main__":
    main()
