#!/usr/bin/env python3
"""Helper of bench/lammps_pairs.sh.

  lammps_pairs.py ours E_SS E_SC        our restitutions at LAMMPS's alpha for its tsuji E's
  lammps_pairs.py compare SENS CSV TEND leading-pulse peaks of both traces, side by side
"""
import csv
import math
import sys


def lammps_alpha(e):
    """LAMMPS's pair granular, damping tsuji: Tsuji's polynomial fit of alpha(e)."""
    return (1.2728 - 4.2783 * e + 11.087 * e**2 - 22.348 * e**3 + 27.467 * e**4
            - 18.022 * e**5 + 4.8218 * e**6)


def restitution(alpha, h=2e-5):
    """The clamped Hertz-Tsuji collision in scaled units: x'' = -max(0, x^1.5 + alpha x^0.25 x'),
    x(0) = 0, x'(0) = 1, RK4 until x returns to 0 (the end interpolated linearly); e = -x'(end)."""
    def acc(x, v):
        if x <= 0.0:
            return 0.0
        return -max(0.0, x**1.5 + alpha * x**0.25 * v)

    x, v = 0.0, 1.0
    while True:
        k1x, k1v = v, acc(x, v)
        k2x, k2v = v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v)
        k3x, k3v = v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v)
        k4x, k4v = v + h * k3v, acc(x + h * k3x, v + h * k3v)
        nx = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        nv = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if nx <= 0.0 and v < 0.0:
            f = x / (x - nx)
            return -(v + f * (nv - v))
        x, v = nx, nv


def peak(t, a):
    """The paper's leading pulse: the first local maximum of |a| reaching half the record's
    largest, refined by a parabola through three samples: (time, peak)."""
    top = max(a)
    for i in range(1, len(a) - 1):
        if a[i] >= 0.5 * top and a[i] >= a[i - 1] and a[i] > a[i + 1]:
            y0, y1, y2 = a[i - 1], a[i], a[i + 1]
            d = y0 - 2 * y1 + y2
            p = 0.5 * (y0 - y2) / d if d != 0 else 0.0
            return t[i] + p * (t[i + 1] - t[i]), y1 - 0.25 * (y0 - y2) * p
    raise SystemExit("no leading pulse")


def compare(sens, ours, tend):
    names = ["X8Y10", "X8Y7", "X8Y4", "X8Y14", "X12Y10", "X16Y10", "X8Y11", "X4Y8", "X6Y6"]
    dt = None
    lt, la = [], {n: [] for n in names}
    with open(sens) as f:
        for line in f:
            if line.startswith("#"):
                continue
            cols = line.split()
            lt.append(int(cols[0]))
            for k, n in enumerate(names):
                ax, ay = float(cols[1 + 2 * k]), float(cols[2 + 2 * k])
                la[n].append(math.hypot(ax, ay))
    ot, oa = [], {n: [] for n in names}
    with open(ours) as f:
        for row in csv.DictReader(f):
            t = float(row["t_s"])
            if t > tend:
                break
            ot.append(t)
            for n in names:
                oa[n].append(math.hypot(float(row[n + "_ax"]), float(row[n + "_ay"])))
    dt = ot[1] - ot[0]
    lt = [s * dt for s in lt]
    print(f"dt {dt:.3e} s, {len(lt)} LAMMPS samples, {len(ot)} ours, up to {tend} s")
    print("sensor   LAMMPS peak (m/s^2)   ours (m/s^2)   ours/LAMMPS - 1   peak time ours - LAMMPS (s)")
    worst = 0.0
    for n in names:
        (tl, pl), (to, po) = peak(lt, la[n]), peak(ot, oa[n])
        worst = max(worst, abs(po / pl - 1))
        print(f"{n:8s} {pl:18.6f} {po:16.6f} {po / pl - 1:16.3e} {to - tl:18.3e}")
    print(f"largest |ours/LAMMPS - 1| over the sensors: {worst:.3e}")


if __name__ == "__main__":
    if sys.argv[1] == "ours":
        # Self-check against docs/dissipation.md: LAMMPS e = 0.8 measures 0.857743, our scaled
        # collision at its alpha 0.857737.
        check = restitution(lammps_alpha(0.8))
        assert abs(check - 0.857737) < 2e-5, check
        print(" ".join(f"{restitution(lammps_alpha(float(e))):.7f}" for e in sys.argv[2:4]))
    elif sys.argv[1] == "compare":
        compare(sys.argv[2], sys.argv[3], float(sys.argv[4]))
