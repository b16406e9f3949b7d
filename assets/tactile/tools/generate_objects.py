#!/usr/bin/python3
"""Writes the tactile cell's object catalogue: assets/tactile/objects/*.json and CATALOGUE.md.

Usage:  /usr/bin/python3 assets/tactile/tools/generate_objects.py   (from anywhere; no arguments)

The objects are those of Yao, Kaboli, Cheng, "Tactile-based Object Center of Mass Exploration and
Discrimination" (shared/papers/tactile-com-exploration.md):
  * object01 .. object12: Fig. 4, with the CoM feature lambda_x of Table I;
  * tableII_a .. tableII_c: the three manufactured objects of Fig. 7 / Table II, identical
    outside (same size, shell, mass, stiffness +, texture -, colour), different inside.

From the paper: the S/T/C class labels, the lambda_x values, and the size of object 1
(400 x 38 x 60 mm; the text prints mm, its own error figure L x 2^-6 = 6.25 mm needs L = 400 mm,
so the sizes are read as cm). Chosen here (the paper gives none of them): the sizes of objects
2-12 and of the Table II objects, all masses, the insert sizes and which side of the centre the
CoM lies on. Friction and contact stiffness are NOT written: the files carry the class labels
and env/tactile/object_description.h maps them to numbers (kTextureClassTable,
kStiffnessClassTable), so that mapping lives in one place.

How the CoM is placed. Each object is a uniform shell (the whole outer box, shell_mass) plus one
steel insert centred on the main axis (y = z = 0, so lambda_y = lambda_z = 1). Eq. 8 with the
object frame at the geometric centre: a CoM at c on an edge of length L splits it into
L/2 - |c| and L/2 + |c|, so lambda = (L/2 - |c|) / (L/2 + |c|), i.e.

    |c| = (L/2) (1 - lambda) / (1 + lambda).

The shell's own CoM is the centre, so c = m_insert x_insert / M and the insert goes to

    x_insert = c M / m_insert,

computed in double precision and written with Python's shortest round-trip float repr, so the
C++ side recomputes lambda_x to the last bit or two. The script re-derives lambda_x from the
written numbers and refuses to write anything if it differs from the published value by more
than 1e-12, or if an insert would not fit inside its bar with a wall of at least 5 mm.

Insert mass is the mass the insert ADDS over the shell material it displaces (the description's
convention); it is sized for steel (7.85 g/cm^3) minus the shell's density, as close to a cube as
a 6 mm wall around its cross section allows, edges rounded to 0.1 mm.
"""

import json
import math
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
OUT_DIR = os.path.normpath(os.path.join(HERE, "..", "objects"))

STEEL_DENSITY = 7850.0  # kg/m^3
WALL = 0.006            # m, shell wall around the insert's cross section
MIN_END_WALL = 0.005    # m, shell left between the insert and the bar's end
PAPER = "Yao, Kaboli, Cheng, Tactile-based Object Center of Mass Exploration and Discrimination"

# Fig. 4 objects. lambda_x from Table I; S, T, C labels from Fig. 4. Everything else chosen:
# size (mm) length x width x height, total mass (g), insert excess mass (g), CoM side (+1/-1).
# Hard (S +, ++) bars are wood/plastic-dense, soft (S -) bars foam-light; the insert mass is
# picked so that the insert sits at roughly 0.5-0.85 of the half length (near the centre for
# object 7, whose lambda_x = 0.998 is practically a centred CoM).
FIG4 = [
    # n, lambda_x, S, T, C, size mm, mass g, insert g, side, rgba
    (1, 0.784, "+", "-", "+", (400, 38, 60), 300, 60, +1, (0.80, 0.62, 0.40, 1.0)),
    (2, 0.865, "++", "-", "+", (300, 40, 40), 450, 60, -1, (0.55, 0.57, 0.60, 1.0)),
    (3, 0.897, "+", "++", "+", (350, 45, 50), 400, 40, +1, (0.62, 0.45, 0.28, 1.0)),
    (4, 0.579, "++", "-", "+", (250, 35, 50), 500, 200, -1, (0.20, 0.35, 0.65, 1.0)),
    (5, 0.600, "++", "++", "+", (320, 50, 40), 550, 200, +1, (0.25, 0.25, 0.25, 1.0)),
    (6, 0.428, "+", "-", "++", (380, 40, 55), 350, 200, -1, (0.90, 0.85, 0.70, 1.0)),
    (7, 0.998, "-", "-", "0", (300, 50, 50), 200, 40, +1, (0.95, 0.85, 0.20, 1.0)),
    (8, 0.291, "-", "-", "++", (280, 45, 60), 300, 210, -1, (0.90, 0.45, 0.15, 1.0)),
    (9, 0.833, "-", "+", "+", (330, 55, 45), 280, 40, +1, (0.30, 0.65, 0.30, 1.0)),
    (10, 0.909, "-", "++", "0", (260, 50, 50), 200, 40, -1, (0.75, 0.20, 0.20, 1.0)),
    (11, 0.218, "-", "+", "++", (360, 40, 50), 320, 240, +1, (0.55, 0.30, 0.65, 1.0)),
    (12, 0.769, "-", "++", "+", (240, 60, 45), 260, 60, -1, (0.20, 0.60, 0.65, 1.0)),
]

# Table II / Fig. 7: identical outside (S +, T -, same size, shell and colour), one steel insert
# of the same mass moved along the main axis. Labels C from Fig. 7. Chosen: 300 x 40 x 60 mm,
# 400 g total (160 g shell, a 3D-printed-like density; 240 g insert), CoM on +x for all three.
TABLE2 = [
    ("a", 1, 0.927, "0"),
    ("b", 2, 0.784, "+"),
    ("c", 3, 0.346, "++"),
]
TABLE2_SIZE_MM = (300, 40, 60)
TABLE2_MASS_G = 400
TABLE2_INSERT_G = 240
TABLE2_RGBA = (0.35, 0.55, 0.85, 1.0)


def com_offset(length, lam):
    """|c| from Eq. 8 with the origin at the geometric centre."""
    return 0.5 * length * (1.0 - lam) / (1.0 + lam)


def lambda_of(length, c):
    toward_minus = length / 2 + c
    toward_plus = length / 2 - c
    return min(toward_minus, toward_plus) / max(toward_minus, toward_plus)


def build(name, lam, s_class, t_class, c_class, size_mm, mass_g, insert_g, side, rgba,
          source, material):
    length, width, height = (v / 1000.0 for v in size_mm)
    total = mass_g / 1000.0
    insert_mass = insert_g / 1000.0
    shell_mass = round(total - insert_mass, 6)
    c = side * com_offset(length, lam)
    x_insert = c * total / insert_mass

    shell_density = shell_mass / (length * width * height)
    # A steel block as close to a cube as the cross section allows (walls of WALL around it).
    volume = insert_mass / (STEEL_DENSITY - shell_density)
    cube = volume ** (1.0 / 3.0)
    cross_w = round(min(cube, width - 2 * WALL), 4)
    cross_h = round(min(cube, height - 2 * WALL), 4)
    insert_length = round(volume / (cross_w * cross_h), 4)
    end_wall = length / 2 - (abs(x_insert) + insert_length / 2)
    if end_wall < MIN_END_WALL:
        sys.exit(f"{name}: insert does not fit (end wall {end_wall * 1000:.1f} mm)")

    # Re-derive lambda_x from the numbers as written (the C++ side does the same sum).
    com_back = (insert_mass * x_insert) / (shell_mass + insert_mass)
    lam_back = lambda_of(length, com_back)
    if abs(lam_back - lam) > 1e-12:
        sys.exit(f"{name}: lambda_x {lam_back!r} != published {lam}")

    obj = {
        "name": name,
        "source": source,
        "note": (
            f"Generated by assets/tactile/tools/generate_objects.py; edit the script, not this "
            f"file. {material} shell {shell_density / 1000:.3f} g/cm^3; steel insert "
            f"{insert_length * 1000:.1f} x {cross_w * 1000:.1f} x {cross_h * 1000:.1f} mm "
            f"adding {insert_g} g at x = {x_insert * 1000:.2f} mm; CoM at x = {c * 1000:.2f} mm "
            f"(lambda_x = {lam}); friction and contact stiffness from the class tables in "
            f"env/tactile/object_description.h."
        ),
        "size": [length, width, height],
        "shell_mass": shell_mass,
        "inserts": {
            "steel_insert": {
                "centre": [x_insert, 0.0, 0.0],
                "size": [insert_length, cross_w, cross_h],
                "mass": insert_mass,
                "note": "steel block, mass in excess of the shell material it replaces",
            }
        },
        "stiffness_class": s_class,
        "texture_class": t_class,
        "com_class": c_class,
        "rgba": list(rgba),
    }
    row = (name, size_mm, mass_g, shell_mass * 1000, shell_density / 1000, insert_g,
           insert_length * 1000, x_insert * 1000, c * 1000, lam, s_class, t_class, c_class)
    return obj, row


def material_of(s_class):
    return {"-": "foam-like", "+": "wood-like", "++": "dense hardwood/plastic-like"}[s_class]


def main():
    os.makedirs(OUT_DIR, exist_ok=True)
    rows = []
    for n, lam, s, t, c, size_mm, mass_g, insert_g, side, rgba in FIG4:
        name = f"object{n:02d}"
        chosen = "size, " if n != 1 else ""
        size_note = ("size 400 x 38 x 60 mm from Sec. IV-A (printed as mm, read as cm: see "
                     "reference/paper-results.md); " if n == 1 else "")
        source = (
            f"{PAPER}: Fig. 4 object {n} (S {s}, T {t}, C {c}), Table I lambda_x = {lam}; "
            f"{size_note}chosen here: {chosen}mass {mass_g} g, the insert and the CoM side "
            f"({'+' if side > 0 else '-'}x)."
        )
        obj, row = build(name, lam, s, t, c, size_mm, mass_g, insert_g, side, rgba, source,
                         material_of(s))
        write(name, obj)
        rows.append(row)
    for letter, n, lam, c in TABLE2:
        name = f"tableII_{letter}"
        source = (
            f"{PAPER}: Fig. 7 / Table II object {n} (S +, T -, C {c}), Table II lambda_x = {lam} "
            f"(mean of 20 trials); identical outside to the other two Table II objects. Chosen "
            f"here: size, mass {TABLE2_MASS_G} g, colour, the insert and the CoM side (+x)."
        )
        obj, row = build(name, lam, "+", "-", c, TABLE2_SIZE_MM, TABLE2_MASS_G,
                         TABLE2_INSERT_G, +1, TABLE2_RGBA, source, "3D-print-like")
        write(name, obj)
        rows.append(row)
    write_catalogue(rows)


def write(name, obj):
    path = os.path.join(OUT_DIR, name + ".json")
    text = json.dumps(obj, indent=2)
    # Vectors on one line: "[\n  0.4,\n  0.038\n]" -> "[0.4, 0.038]".
    text = re.sub(r"\[\s+([^\[\]{}]*?)\s+\]",
                  lambda m: "[" + re.sub(r",\s+", ", ", m.group(1)) + "]", text)
    if json.loads(text) != obj:
        sys.exit(f"{name}: compacting the JSON changed it")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text + "\n")
    print("wrote", os.path.relpath(path, os.path.join(HERE, "..", "..", "..")))


def write_catalogue(rows):
    lines = [
        "# Tactile object catalogue",
        "",
        "Generated by `assets/tactile/tools/generate_objects.py`; do not edit by hand.",
        "lambda_x and the S/T/C labels are the paper's (Table I, Table II, Fig. 4, Fig. 7);",
        "object01's size is the paper's; everything else was chosen (see ../README.md).",
        "Insert = steel block on the main axis; mass = mass added over the shell it replaces.",
        "",
        "| object | L x W x H (mm) | mass (g) | shell (g) | shell g/cm^3 | insert (g) "
        "| insert length (mm) | insert x (mm) | CoM x (mm) | lambda_x | S | T | C |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (name, size_mm, mass_g, shell_g, rho, insert_g, ins_len, x_ins, c, lam, s, t,
         cc) in rows:
        lines.append(
            f"| {name} | {size_mm[0]} x {size_mm[1]} x {size_mm[2]} | {mass_g} | {shell_g:.0f} "
            f"| {rho:.3f} | {insert_g} | {ins_len:.1f} | {x_ins:.2f} | {c:.2f} | {lam} "
            f"| {s} | {t} | {cc} |"
        )
    path = os.path.join(OUT_DIR, "CATALOGUE.md")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote", os.path.relpath(path, os.path.join(HERE, "..", "..", "..")))


if __name__ == "__main__":
    main()
