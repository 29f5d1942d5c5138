#!/usr/bin/python3
"""make_fit_examples.py: write the synthetic measurement files of examples/fit/.

Each file is what experimental system 1 of the proposal (section 3.5.2) would record on an
apple (E = 3.0 MPa, nu = 0.35: published 0.8-3.05 MPa, Selcuk J. Agric. Food Sci. 2(3), 1992;
contact radius 40 mm), computed here from the closed-form laws below (Hertz, Cattaneo-Mindlin:
Johnson, Contact Mechanics, 1985), independently of the
C++ code that fits them, plus Gaussian noise from a fixed seed (so the files are reproducible):

  apple_plate.csv       rigid plate, onset at 0.8 mm, Hertz P = (4/3) E* sqrt(R) d^(3/2), 0.05 N noise
  apple_indenter.csv    rigid hemisphere R = 5 mm on the apple: 1/R = 1/0.005 + 1/0.040
  apple_yield.csv       as apple_plate but the flesh yields 0.6 mm into contact (slope 10 % of Hertz's)
  apple_tangential.csv  10 N preload, then tangential motion; Cattaneo-Mindlin partial slip,
                        mu_s = 0.45, then sliding at mu_k = 0.40
  apple_path.csv        normal, tangential, oblique, tangential-back, unloading segments; the
                        incremental Mindlin law with Coulomb's bound (the model of `fit path`)
  fingertip.csv         Dragon Skin 30 hemisphere (R = 12.5 mm, E = 0.9 MPa, nu = 0.49) on a plate:
                        a = (3 N R / (4 E*))^(1/3), 2 % noise on the radius

Usage: /usr/bin/python3 tools/make_fit_examples.py [OUTDIR]   (default: examples/fit)
"""
import math
import os
import random
import sys

E, NU, R = 3.0e6, 0.35, 0.040
E_STAR = E / (1 - NU * NU)                       # rigid counter-body
G = E / (2 * (1 + NU))
G_STAR = G / (2 - NU)


def hertz_force(d, radius=R):
    return 4.0 / 3.0 * E_STAR * math.sqrt(radius) * d ** 1.5 if d > 0 else 0.0


def write(path, header, rows):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join("%.9g" % v for v in r) + "\n")
    os.replace(tmp, path)


def plate(rng, radius, d0, dmax, n=200, noise=0.05):
    rows = []
    for i in range(n):
        d = dmax * i / (n - 1)
        rows.append((d, hertz_force(d - d0, radius) + rng.gauss(0, noise)))
    return rows


def yield_curve(rng, d0=0.8e-3, dy=0.6e-3, dmax=1.8e-3, n=200, noise=0.05):
    Fy = hertz_force(dy)
    ky = 0.1 * 1.5 * Fy / dy                      # 10 % of the Hertz tangent stiffness at yield
    rows = []
    for i in range(n):
        d = dmax * i / (n - 1)
        x = d - d0
        F = hertz_force(x) if x <= dy else Fy + ky * (x - dy)
        rows.append((d, F + rng.gauss(0, noise)))
    return rows


def tangential(rng, P=10.0, mu_s=0.45, mu_k=0.40, n=150, noise=0.02):
    dn = (3 * P / (4 * E_STAR * math.sqrt(R))) ** (2.0 / 3.0)
    a = math.sqrt(R * dn)
    dmax = 3 * mu_s * P / (16 * G_STAR * a)     # Cattaneo-Mindlin: full slip at this displacement
    rows = []
    for i in range(n):
        x = 2.0 * dmax * i / (n - 1)
        if x < dmax:
            Q = mu_s * P * (1 - (1 - x / dmax) ** 1.5)
        else:                                    # static -> kinetic over 10 % of dmax
            Q = mu_k * P + (mu_s - mu_k) * P * math.exp(-(x - dmax) / (0.1 * dmax))
        rows.append((0.01 * i, dn, P + rng.gauss(0, noise), x, Q + rng.gauss(0, noise)))
    return rows


def path(rng, mu=0.45, noise=0.03):
    # Waypoints (delta_n, delta_t) [m], 40 rows per leg.
    pts = [(0.0, 0.0), (0.5e-3, 0.0), (0.5e-3, 0.06e-3), (0.8e-3, 0.12e-3), (0.8e-3, 0.0), (0.3e-3, 0.0)]
    rows, q, prev_t = [], 0.0, 0.0
    t = 0.0
    for k in range(len(pts) - 1):
        (n0, t0), (n1, t1) = pts[k], pts[k + 1]
        for j in range(0 if k == 0 else 1, 41):
            s = j / 40.0
            dn, dt = n0 + s * (n1 - n0), t0 + s * (t1 - t0)
            P = hertz_force(dn)
            if P > 0:
                q += 8 * G_STAR * math.sqrt(R * dn) * (dt - prev_t)   # Mindlin no-slip increment
            cap = mu * P
            if abs(q) >= cap:
                q = math.copysign(cap, q)
            prev_t = dt
            rows.append((t, dn, dt, P + rng.gauss(0, noise), q + rng.gauss(0, noise)))
            t += 0.02
    return rows


def fingertip(rng, n=25):
    Rf, Ef, nuf = 0.0125, 0.9e6, 0.49
    Es = Ef / (1 - nuf * nuf)
    rows = []
    for i in range(n):
        N = 0.2 * (50.0 ** (i / (n - 1)))        # 0.2 N to 10 N, log-spaced
        a = (3 * N * Rf / (4 * Es)) ** (1.0 / 3.0)
        rows.append((a * (1 + rng.gauss(0, 0.02)), N))
    return rows


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "examples", "fit")
    os.makedirs(out, exist_ok=True)
    rng = random.Random(20261213)
    write(os.path.join(out, "apple_plate.csv"), ["displacement_m", "force_N"], plate(rng, R, 0.8e-3, 1.7e-3))
    write(os.path.join(out, "apple_indenter.csv"), ["displacement_m", "force_N"],
          plate(rng, 1 / (1 / 0.005 + 1 / R), 0.5e-3, 2.5e-3))
    write(os.path.join(out, "apple_yield.csv"), ["displacement_m", "force_N"], yield_curve(rng))
    write(os.path.join(out, "apple_tangential.csv"),
          ["t_s", "normal_displacement_m", "normal_force_N", "tangential_displacement_m", "tangential_force_N"],
          tangential(rng))
    write(os.path.join(out, "apple_path.csv"),
          ["t_s", "normal_displacement_m", "tangential_displacement_m", "normal_force_N", "tangential_force_N"], path(rng))
    write(os.path.join(out, "fingertip.csv"), ["contact_radius_m", "normal_force_N"], fingertip(rng))


if __name__ == "__main__":
    main()
