"""Baseline only: the closed loop written the way a Python user would without quadsmc —
plain NumPy, one Python iteration per step, the same equations (docs/theory.md#paper-model, theory.md#dual-loop, theory.md#gftsmc) and the
same default GFTSMC gains. Never imported by the library; benchmarks/run.py times it and checks
that it follows the same trajectory as quadsmc.simulate, so the comparison is like for like.
"""

from __future__ import annotations

import math

import numpy as np


def gftsmc(g, e, de):
    ae = np.abs(e)
    m1 = ae ** (g["gamma1"] - 1)
    sig1 = np.sign(e) * m1 * ae
    outside = ae > g["eps"]
    l1 = (2 - g["gamma2"]) * g["eps"] ** (g["gamma2"] - 1)
    l2 = (g["gamma2"] - 1) * g["eps"] ** (g["gamma2"] - 2)
    psi = np.where(outside, np.sign(e) * ae ** g["gamma2"], l1 * e + l2 * e * ae)
    dpsi = np.where(outside, g["gamma2"] * np.where(ae > 0, ae, 1.0) ** (g["gamma2"] - 1), l1 + 2 * l2 * ae)
    s = de + g["alpha"] * sig1 + g["beta"] * psi
    a_s = np.abs(s)
    # the paper's reaching law: only the switching term is smoothed (docs/theory.md#gftsmc)
    reach = np.sign(s) * (g["k1"] * a_s ** g["rho1"] + g["k2"] * a_s ** g["rho2"]) + g["eta"] * np.clip(s / g["phi"], -1, 1)
    v = -g["alpha"] * g["gamma1"] * m1 * de - g["beta"] * dpsi * de - reach
    return v, s


def derivative(x, U, Wr, d, p):
    phi, th, psi = x[3], x[4], x[5]
    cf, sf, ct, st, cp, sp = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th), math.cos(psi), math.sin(psi)
    r1, r2, r3 = x[9], x[10], x[11]
    a = U[0] / p["mass"]
    return np.array([
        x[6], x[7], x[8], r1, r2, r3,
        (cf * st * cp + sf * sp) * a + d[0], (cf * st * sp - sf * cp) * a + d[1], cf * ct * a - p["gravity"] + d[2],
        r2 * r3 * (p["Iyy"] - p["Izz"]) / p["Ixx"] - p["rotor_inertia"] / p["Ixx"] * r2 * Wr + p["arm_length"] / p["Ixx"] * U[1] + d[3],
        r1 * r3 * (p["Izz"] - p["Ixx"]) / p["Iyy"] + p["rotor_inertia"] / p["Iyy"] * r1 * Wr + p["arm_length"] / p["Iyy"] * U[2] + d[4],
        r1 * r2 * (p["Ixx"] - p["Iyy"]) / p["Izz"] + U[3] / p["Izz"] + d[5],
    ])


def run(steps: int, dt: float, pos: dict, att: dict, p: dict, disturbance) -> np.ndarray:
    """`disturbance(t)` -> (6,); returns the state after `steps` steps. Wind, reference, inversion,
    command filter (trapezoidal, as the library), attitude law and mixing as in docs/theory.md."""
    x = np.zeros(12)
    eta_c, eta_c_rate, started = np.zeros(2), np.zeros(2), False
    wn, z, g = 100.0, 0.9, p["gravity"]
    Wr_prev = 0.0
    for k in range(steps):
        t = k * dt
        ref_p = np.array([math.sin(t), math.cos(t), 0.5 * t])
        ref_v = np.array([math.cos(t), -math.sin(t), 0.5])
        ref_a = np.array([-math.sin(t), -math.cos(t), 0.0])
        v_p, _ = gftsmc(pos, x[:3] - ref_p, x[6:9] - ref_v)
        u = ref_a + v_p
        a_z = max(u[2] + g, 0.2 * g)
        U1 = p["mass"] * math.sqrt(u[0] ** 2 + u[1] ** 2 + a_z ** 2)
        psi_d = 0.5
        phi_d = math.asin(min(1.0, max(-1.0, p["mass"] * (u[0] * math.sin(psi_d) - u[1] * math.cos(psi_d)) / U1)))
        theta_d = math.atan2(u[0] * math.cos(psi_d) + u[1] * math.sin(psi_d), a_z)
        if abs(phi_d) > 0.6 or abs(theta_d) > 0.6:
            phi_d, theta_d = min(0.6, max(-0.6, phi_d)), min(0.6, max(-0.6, theta_d))
            U1 = p["mass"] * a_z / (math.cos(phi_d) * math.cos(theta_d))
        cmd = np.array([phi_d, theta_d])
        if not started:
            eta_c, eta_c_rate, acc, started = cmd.copy(), np.zeros(2), np.zeros(2), True
        else:
            h = dt / 2
            a0 = wn * wn * (cmd - eta_c) - 2 * z * wn * eta_c_rate
            v_next = (eta_c_rate + h * a0 + h * wn * wn * (cmd - eta_c - h * eta_c_rate)) / (1 + h * h * wn * wn + 2 * z * wn * h)
            eta_c = eta_c + h * (eta_c_rate + v_next)
            eta_c_rate = v_next
            acc = wn * wn * (cmd - eta_c) - 2 * z * wn * eta_c_rate
        ec = np.array([eta_c[0], eta_c[1], psi_d])
        v_a, _ = gftsmc(att, x[3:6] - ec, x[9:12] - np.array([eta_c_rate[0], eta_c_rate[1], 0.0]))
        d1, d2, d3 = x[9], x[10], x[11]
        Jr = p["rotor_inertia"]
        f = [d2 * d3 * (p["Iyy"] - p["Izz"]) / p["Ixx"] - Jr / p["Ixx"] * d2 * Wr_prev,
             d1 * d3 * (p["Izz"] - p["Ixx"]) / p["Iyy"] + Jr / p["Iyy"] * d1 * Wr_prev, d1 * d2 * (p["Ixx"] - p["Iyy"]) / p["Izz"]]
        U = np.array([U1, p["Ixx"] / p["arm_length"] * (acc[0] + v_a[0] - f[0]),
                      p["Iyy"] / p["arm_length"] * (acc[1] + v_a[1] - f[1]), p["Izz"] * (0.0 + v_a[2] - f[2])])
        b, dd = p["thrust_coeff"], p["drag_coeff"]
        w2 = np.array([U[0] / (4 * b) - U[2] / (2 * b) + U[3] / (4 * dd), U[0] / (4 * b) + U[1] / (2 * b) - U[3] / (4 * dd),
                       U[0] / (4 * b) + U[2] / (2 * b) + U[3] / (4 * dd), U[0] / (4 * b) - U[1] / (2 * b) - U[3] / (4 * dd)])
        w = np.sqrt(np.maximum(w2, 0.0))
        Wr = w[1] + w[3] - w[0] - w[2]
        Wr_prev = Wr
        dist = disturbance(t)
        k1 = derivative(x, U, Wr, dist, p)
        k2 = derivative(x + dt / 2 * k1, U, Wr, dist, p)
        k3 = derivative(x + dt / 2 * k2, U, Wr, dist, p)
        k4 = derivative(x + dt * k3, U, Wr, dist, p)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x
