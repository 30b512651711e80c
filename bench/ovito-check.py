#!/usr/bin/env python3
"""OVITO reads both trajectory formats, with every column.

    python bench/ovito-check.py FILE...      (trajectory.xyz and/or trajectory.dump)

For each file, parses the text independently (the header's column names, every particle line of
every frame), imports the file with OVITO (`ovito.io.import_file`), and checks, frame by frame:
the frame count; the particle count; Particle Type (the names sphere, cylinder, striker);
Position and Velocity (x, y, z); Radius; and the custom properties compressive_force, lattice_x,
lattice_y, ax, ay, az: every particle's value equal to the file's (Radius: OVITO stores it as a
32-bit float, so to float32 rounding; lattice indices: the integers exactly; the reals within
2 ulp, 4.5e-16 relative: OVITO 3.17's number parser is not correctly rounded, it reads
0.11430000000000001, the shortest round-trip form of that double, as 0.1143, 1 ulp off), and
the Time / Step (Timestep) attributes; then selects sphere X8Y10 by an expression on
ParticleType, lattice_x and lattice_y (exactly one particle). Exits 1 naming the first mismatch, 0 with one line per
file. `bench/ovito-check.sh` installs OVITO in a venv and runs this on a fresh crystal run.
"""
import sys

import numpy as np
from ovito.io import import_file
from ovito.modifiers import ExpressionSelectionModifier

REAL = ["x", "y", "z", "vx", "vy", "vz", "radius", "compressive_force", "ax", "ay", "az"]
CUSTOM = ["compressive_force", "lattice_x", "lattice_y", "ax", "ay", "az"]
TYPES = {"sphere", "cylinder", "striker"}


def parse_xyz(path):
    """Frames as dicts of column -> list, the comment's Time and Step, from the text."""
    frames, lines = [], open(path).read().splitlines()
    i = 0
    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        n = int(lines[i])
        comment = lines[i + 1]
        props = comment.split("Properties=")[1].split()[0].split(":")
        cols = []
        for name, kind, count in zip(props[0::3], props[1::3], props[2::3]):
            if int(count) == 1:
                cols.append(name)
            else:
                cols += {"pos": ["x", "y", "z"], "velo": ["vx", "vy", "vz"]}[name]
        kv = dict(t.split("=", 1) for t in comment.split() if "=" in t and '"' not in t)
        rows = [lines[i + 2 + k].split() for k in range(n)]
        frames.append(table(cols, rows, float(kv["Time"]), int(kv["Step"])))
        i += 2 + n
    return frames


def parse_dump(path):
    frames, lines = [], open(path).read().splitlines()
    i, time, step, n = 0, None, None, 0
    while i < len(lines):
        l = lines[i].strip()
        if l == "ITEM: TIME":
            time, i = float(lines[i + 1]), i + 2
        elif l == "ITEM: TIMESTEP":
            step, i = int(lines[i + 1]), i + 2
        elif l == "ITEM: NUMBER OF ATOMS":
            n, i = int(lines[i + 1]), i + 2
        elif l.startswith("ITEM: BOX BOUNDS"):
            i += 4
        elif l.startswith("ITEM: ATOMS"):
            cols = l.split()[2:]
            rows = [lines[i + 1 + k].split() for k in range(n)]
            frames.append(table(cols, rows, time, step))
            i += 1 + n
        else:
            raise SystemExit(f"{path}: line {i + 1}: unexpected {l!r}")
    return frames


def table(cols, rows, time, step):
    t = {"time": time, "step": step}
    for k, c in enumerate(cols):
        vals = [r[k] for r in rows]
        name = {"species": "type"}.get(c, c)
        t[name] = vals if name == "type" else np.array(vals, dtype=float)
    return t


def same(got, want):
    """Equal within 2 ulp (OVITO's parser is not correctly rounded; see the module's note)."""
    got = np.asarray(got, dtype=float)
    return got.shape == want.shape and bool(np.all(np.abs(got - want) <= 4.5e-16 * np.abs(want)))


def fail(path, frame, what):
    sys.exit(f"FAIL {path}: frame {frame}: {what}")


def check(path):
    text = parse_dump(path) if path.endswith(".dump") else parse_xyz(path)
    missing = [c for c in REAL + ["lattice_x", "lattice_y", "type"] if c not in text[0]]
    if missing:
        fail(path, 0, f"the file has no column(s) {missing} (written before this release?)")
    pipeline = import_file(path)
    if pipeline.source.num_frames != len(text):
        fail(path, "-", f"OVITO sees {pipeline.source.num_frames} frames, the file has {len(text)}")
    for f, want in enumerate(text):
        d = pipeline.compute(f)
        p = d.particles
        if p.count != len(want["x"]):
            fail(path, f, f"OVITO sees {p.count} particles, the file {len(want['x'])}")
        types = p.particle_types
        names = [types.type_by_id(t).name for t in types[...]]
        if names != want["type"] or not set(names) <= TYPES:
            fail(path, f, "Particle Type differs from the type column")
        for prop, cols in [("Position", ["x", "y", "z"]), ("Velocity", ["vx", "vy", "vz"])]:
            got = np.asarray(p[prop][...])
            for k, c in enumerate(cols):
                if not same(got[:, k], want[c]):
                    fail(path, f, f"{prop}.{'XYZ'[k]} differs from column {c}")
        if not np.array_equal(np.asarray(p["Radius"][...]), want["radius"].astype(np.float32)):
            fail(path, f, "Radius differs from the radius column (beyond float32 rounding)")
        for c in CUSTOM:
            if c not in p:
                fail(path, f, f"OVITO has no property {c} (has {list(p.keys())})")
            exact = c.startswith("lattice_")
            got = np.asarray(p[c][...], dtype=float)
            if not (np.array_equal(got, want[c]) if exact else same(got, want[c])):
                fail(path, f, f"property {c} differs from the file's column")
        time = d.attributes.get("Time")
        step = d.attributes.get("Step", d.attributes.get("Timestep"))
        if time is None or float(time) != want["time"] or int(step) != want["step"]:
            fail(path, f, f"Time/Step {time}/{step}, the file {want['time']}/{want['step']}")
    # A sensor picked as a user would: the sphere X8Y10 by its lattice indices, exactly one.
    d = pipeline.compute(0)
    sphere = [t.id for t in d.particles.particle_types.types if t.name == "sphere"][0]
    pipeline.modifiers.append(ExpressionSelectionModifier(
        expression=f"ParticleType == {sphere} && lattice_x == 8 && lattice_y == 10"))
    picked = pipeline.compute(0).attributes["ExpressionSelection.count"]
    if picked != 1:
        fail(path, 0, f"selecting sphere X8Y10 by lattice_x, lattice_y picks {picked} particles")
    kinds = sorted(set(text[0]["type"]))
    print(
        f"ok {path}: {len(text)} frames x {len(text[0]['x'])} particles ({', '.join(kinds)}); "
        f"Particle Type, Position, Velocity, Radius (float32), {', '.join(CUSTOM)}, Time, Step; "
        f"sphere X8Y10 selected by its indices"
    )


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for a in sys.argv[1:]:
        check(a)
