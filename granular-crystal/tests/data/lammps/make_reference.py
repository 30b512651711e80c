#!/usr/bin/env python3
"""Absolute reference numbers for the ideal crystals and the chain, computed by LAMMPS.

The test `granular-crystal/tests/absolute_reference.rs` compares this code's results with the CSV files
written here. Nothing of this code enters them: LAMMPS (Debian's `lammps`, 29 Sep 2021,
`pair_style granular` hertz, `fix nve`) integrates the motion from the peer's own data files
(`../shared/peers/lammps`: its own copy of Table I, the contact constants of
`../shared/docs/physics.md`), and the leading-pulse analysis below is a separate Python
implementation of the definitions in `dem-core/src/pulse.rs` (first local maximum reaching half
of the record's largest value, parabolic refinement, arrival at 10 % on the rising edge).

Run from the repository root (takes about two minutes on 2 cores):

    apt-get install -y lammps
    python3 granular-crystal/tests/data/lammps/make_reference.py [--peer ../shared/peers/lammps] [--dt 2.5e-8]

Writes granular-crystal/tests/data/lammps/crystal_reference.csv and chain_reference.csv, and prints the
largest change of every quantity when the step is doubled (the reference's own error).
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
N = 20
T_END = 2.0e-3  # s after impact: the crystal records
CHAIN_N = 50


def profile_positions(n=N):
    """The app's sensors (Fig. 1) and its three profile lines (X8 column, mid row, 45° line)."""
    paper = [(8, 10), (8, 7), (8, 4), (8, 14), (12, 10), (16, 10), (8, 11), (4, 10), (4, 11), (4, 8), (6, 6)]
    col = [(8, y) for y in range(1, n + 1)]
    row = [(x, n // 2) for x in range(1, n + 1)]
    diag = [(2 + k, n // 2 - k) for k in range(n) if 2 + k <= n and n // 2 - k >= 1]
    out = []
    for p in paper + col + row + diag:
        if p not in out:
            out.append(p)
    return out


def leading_pulse(t, m):
    """First local maximum >= half the record's largest value; parabola; 10 % arrival."""
    n = len(m)
    g = max(m)
    if not (g > 0.0 and math.isfinite(g)) or n < 3:
        return None
    level = 0.5 * g
    for i in range(1, n - 1):
        if m[i] >= level and m[i] >= m[i - 1] and m[i] > m[i + 1]:
            return refine(t, m, i)
    return None


def refine(t, m, i):
    a, b, c = m[i - 1], m[i], m[i + 1]
    h = t[i + 1] - t[i]
    denom = a - 2.0 * b + c
    if denom < 0.0:
        s = 0.5 * (a - c) / denom
        peak = b - 0.25 * (a - c) * s
    else:
        s, peak = 0.0, b
    peak_time = t[i] + s * h
    thr = 0.1 * peak
    arrival = t[0]
    for j in range(i - 1, -1, -1):
        if m[j] < thr:
            f = (thr - m[j]) / (m[j + 1] - m[j])
            arrival = t[j] + f * (t[j + 1] - t[j])
            break
    return peak, peak_time, arrival


def read_ave_time(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            rows.append([float(x) for x in line.split()])
    return rows


def lmp(work, args):
    r = subprocess.run(["lmp", "-log", "none", "-screen", "none"] + args, cwd=work,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        sys.exit(f"lmp {' '.join(args)} failed:\n{r.stdout[-3000:]}")


def crystal(work, system, dt, every):
    sys.path.insert(0, work)
    import gen_data as G  # the peer's generator, from the copied folder
    G.gen_crystal(system)
    pos = profile_positions()
    names = []
    with open(os.path.join(work, "data", "sensors_crystal.in"), "w") as f:
        for (X, Y) in pos:
            i = G.sphere_id(X, Y, N)
            f.write(f"variable ax_X{X}Y{Y} equal fx[{i}]/mass[{i}]\n")
            f.write(f"variable ay_X{X}Y{Y} equal fy[{i}]/mass[{i}]\n")
            names += [f"v_ax_X{X}Y{Y}", f"v_ay_X{X}Y{Y}"]
        f.write(f"variable striker_id equal {N * N + (N - 1) ** 2 + 1}\n")
        f.write(f"variable sensor_list string \"{' '.join(names)}\"\n")
    out = f"work/sens_{system}_{dt:g}.txt"
    lmp(work, ["-in", "in.crystal", "-var", "sys", system, "-var", "dt", repr(dt),
               "-var", "tend", repr(T_END), "-var", "se", str(every), "-var", "sensfile", out,
               "-var", "thermo_n", "100000"])
    rows = read_ave_time(os.path.join(work, out))
    # The record starts at the impact (t = 0, all accelerations zero) like the app's.
    t = [0.0] + [r[0] * dt for r in rows]
    res = {}
    for k, (X, Y) in enumerate(pos):
        m = [0.0] + [math.hypot(r[1 + 2 * k], r[2 + 2 * k]) for r in rows]
        res[f"X{X}Y{Y}"] = leading_pulse(t, m)
    return res


def chain(work, material, system, dt):
    """A chain of CHAIN_N spheres of `material` struck by an identical sphere; contact force
    histories F_c = sum of fx over the spheres beyond contact c (exact for a free chain)."""
    sys.path.insert(0, work)
    import gen_data as G
    import params as P
    p = P.system_params(system)
    R = P.R
    n = CHAIN_N
    atoms = [(i, 1, 2 * R, G.eff_density(p["m_s"], R), (i - 1) * 2 * R, 0.0) for i in range(1, n + 1)]
    atoms.append((n + 1, 1, 2 * R, G.eff_density(p["m_s"], R), -2 * R, 0.0))
    v = P.STRIKER_V[material]
    G.write_data(os.path.join(work, "data", f"chain_{material}.data"), atoms, {n + 1: (v, 0.0)}, 2, "chain")
    G.write_coeffs(system)
    c1, c2 = n // 3, 2 * n // 3
    lines = [
        "units si", "dimension 2", "boundary f f p", "atom_style sphere", "atom_modify map array",
        "comm_modify vel yes", "newton on", f"read_data data/chain_{material}.data", "pair_style granular",
        f"include data/coeffs_{system}.in", "neighbor 0.001 bin", "neigh_modify every 1 delay 0 check yes",
        "fix integ all nve", "fix e2d all enforce2d",
    ]
    names = []
    for c in range(c1, c2 + 1):
        lines.append(f"variable F{c} equal " + "+".join(f"fx[{j}]" for j in range(c + 1, n + 1)))
        names.append(f"v_F{c}")
    out = f"work/chain_{material}_{dt:g}.txt"
    # Long enough for the pulse to pass contact c2 at well under the long-wave speed.
    t_end = 4.0e-3 if material == "steel" else 1.2e-2
    lines += [f"timestep {dt!r}", f"fix f all ave/time 1 1 1 {' '.join(names)} file {out} format ' %.12e'",
              "thermo 1000000", f"run {round(t_end / dt)}"]
    with open(os.path.join(work, f"in.chain_{material}"), "w") as f:
        f.write("\n".join(lines) + "\n")
    lmp(work, ["-in", f"in.chain_{material}"])
    rows = read_ave_time(os.path.join(work, out))
    t = [0.0] + [r[0] * dt for r in rows]
    pulses = [leading_pulse(t, [0.0] + [r[1 + k] for r in rows]) for k in range(c2 - c1 + 1)]
    peaks = [q[0] for q in pulses]
    speed = 2 * R * (c2 - c1) / (pulses[-1][1] - pulses[0][1])
    return {"wave_speed_m_s": speed, "peak_force_n": sum(peaks) / len(peaks)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--peer", default=os.path.join(HERE, "../../../../../shared/peers/lammps"))
    ap.add_argument("--dt", type=float, default=2.5e-8)
    a = ap.parse_args()
    systems = ["steel-ptfe", "delrin-ptfe", "steel-steel", "delrin-steel"]
    chains = [("steel", "steel-steel"), ("delrin", "delrin-ptfe")]
    results = {}
    for dt in (a.dt, 2 * a.dt):
        work = tempfile.mkdtemp(prefix="lammps-ref-")
        shutil.copytree(a.peer, work, dirs_exist_ok=True)
        os.makedirs(os.path.join(work, "work"), exist_ok=True)
        for mod in ("gen_data", "params"):
            sys.modules.pop(mod, None)
        every = max(1, round(1e-7 / dt / 2))  # 5e-8 s between samples at either step
        results[dt] = {
            "crystal": {s: crystal(work, s, dt, every) for s in systems},
            "chain": {m: chain(work, m, s, dt) for m, s in chains},
        }
        shutil.rmtree(work)
    fine, coarse = results[a.dt], results[2 * a.dt]
    with open(os.path.join(HERE, "crystal_reference.csv"), "w") as f:
        f.write("system,sensor,peak_m_s2,peak_time_s,arrival_time_s\n")
        worst = [0.0, 0.0, 0.0]
        for s in systems:
            for name, p in fine["crystal"][s].items():
                q = coarse["crystal"][s][name]
                if p is None:
                    continue
                f.write(f"{s},{name},{p[0]:.9e},{p[1]:.9e},{p[2]:.9e}\n")
                for k in range(3):
                    worst[k] = max(worst[k], abs(q[k] / p[k] - 1))
        print(f"crystal: largest relative change at 2 dt: peak {worst[0]:.2e}, "
              f"peak time {worst[1]:.2e}, arrival {worst[2]:.2e}")
    with open(os.path.join(HERE, "chain_reference.csv"), "w") as f:
        f.write("material,n,striker_speed_m_s,wave_speed_m_s,peak_force_n\n")
        for m, _ in chains:
            p, q = fine["chain"][m], coarse["chain"][m]
            v = {"steel": 0.73, "delrin": 0.92}[m]
            f.write(f"{m},{CHAIN_N},{v},{p['wave_speed_m_s']:.9e},{p['peak_force_n']:.9e}\n")
            print(f"chain {m}: relative change at 2 dt: speed "
                  f"{abs(q['wave_speed_m_s'] / p['wave_speed_m_s'] - 1):.2e}, "
                  f"force {abs(q['peak_force_n'] / p['peak_force_n'] - 1):.2e}")


if __name__ == "__main__":
    main()
