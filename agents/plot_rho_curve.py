#!/usr/bin/python3
"""Plots a tactile_rho_curve CSV like Fig. 3 of the tactile centre-of-mass paper.

    plot_rho_curve.py CURVE.csv OUT.png

Top panel: rho_BC (Pearson correlation of fingers B and C's lifting forces over the lift) against
the lifting position along the object's main axis, with the paper's threshold delta = 0.9, the
true centre of mass and the zone |r| < d/2 in which the statics of a freely hanging bar load both
B and C. Bottom panel: the mean lifting forces of A, B and C during the hold against the same
positions, next to the statics of the hanging bar (f_A = m g / 2, f_B - f_C = m g r / d with r the
CoM's offset from the grasp toward B). Filled markers: the object rose by at least 80% of the lift
height; open markers: it did not (it tilted onto the table or slipped).

Reads the '#' metadata line the C++ tool writes (object, mass_kg, com_x_m, half_bc_m, delta, ...).
Needs only the standard library and matplotlib (Agg backend, no display).
"""

import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)

GRAVITY = 9.81


def read_curve(path):
    """Returns (metadata dict, list of row dicts) from a tactile_rho_curve CSV."""
    meta = {}
    lines = []
    with open(path, newline="") as f:
        for line in f:
            if line.startswith("#"):
                for item in line[1:].split():
                    key, _, value = item.partition("=")
                    meta[key] = value
            elif line.strip():
                lines.append(line)
    rows = list(csv.DictReader(lines))
    if not rows:
        raise SystemExit(f"{path}: no data rows")
    return meta, rows


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def main(argv):
    if len(argv) != 3:
        raise SystemExit("usage: plot_rho_curve.py CURVE.csv OUT.png")
    meta, rows = read_curve(argv[1])
    name = meta.get("object", "object")
    delta = number(meta.get("delta", "0.9"))
    com_mm = number(meta.get("com_x_m", "nan")) * 1e3
    d_mm = number(meta.get("half_bc_m", "nan")) * 1e3
    mass = number(meta.get("mass_kg", "nan"))
    grasp = number(meta.get("grasp_force_n", "nan"))

    pos = [number(r["position_m"]) * 1e3 for r in rows]
    if math.isnan(com_mm):  # older files: the CoM follows from the two position columns
        com_mm = pos[0] - number(rows[0]["position_from_com_m"]) * 1e3
    rho = [number(r["rho_bc"]) for r in rows]
    rho_sensed = [number(r.get("rho_bc_sensed")) for r in rows]
    lifted = [r["reached_height"].strip() == "1" for r in rows]
    forces = {k: [number(r[f"lift_force_{k.lower()}_n"]) for r in rows] for k in "ABC"}

    fig, (ax, axf) = plt.subplots(2, 1, figsize=(12.5, 7.5), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 2]})
    lo, hi = min(pos), max(pos)
    pad = 0.03 * (hi - lo if hi > lo else 1.0)

    # --- rho_BC ---
    if not math.isnan(d_mm):
        ax.axvspan(com_mm - d_mm / 2, com_mm + d_mm / 2, color="tab:green", alpha=0.12,
                   label=f"|r| < d/2 = {d_mm / 2:.0f} mm (statics: B and C both carry load)")
    ax.axhline(delta, color="black", linestyle="--", linewidth=1.2, label=f"δ = {delta:g}")
    ax.axvline(com_mm, color="tab:red", linewidth=2, label=f"true CoM ({com_mm:+.1f} mm)")
    ax.axvline(0.0, color="grey", linestyle=":", linewidth=1, label="geometric centre")
    if any(not math.isnan(v) for v in rho_sensed):
        ax.plot(pos, rho_sensed, color="tab:orange", linewidth=1, alpha=0.8, marker=".",
                label="ρ_BC from the simulated OptoForce readings")
    ax.plot(pos, rho, color="tab:blue", linewidth=1.5, zorder=3)
    ax.scatter([p for p, ok in zip(pos, lifted) if ok], [v for v, ok in zip(rho, lifted) if ok],
               color="tab:blue", zorder=4, label="ρ_BC (contact forces), object lifted")
    ax.scatter([p for p, ok in zip(pos, lifted) if not ok],
               [v for v, ok in zip(rho, lifted) if not ok], facecolors="white",
               edgecolors="tab:blue", zorder=4, label="ρ_BC, object not lifted 80% of dh")
    ax.set_ylim(-1.08, 1.08)
    ax.set_ylabel("ρ_BC")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
    title = f"{name}: ρ_BC vs lifting position along the main axis"
    if not math.isnan(grasp):
        title += f" (grasp {grasp:.1f} N, lift 30 mm)"
    ax.set_title(title)
    top = ax.secondary_xaxis("top", functions=(lambda x: x - com_mm, lambda x: x + com_mm))
    top.set_xlabel("lifting position from the true CoM (mm)")

    # --- hold forces ---
    colours = {"A": "tab:purple", "B": "tab:blue", "C": "tab:cyan"}
    for k in "ABC":
        axf.plot(pos, forces[k], marker="o", markersize=3, color=colours[k], label=f"f_{k}")
    if not (math.isnan(mass) or math.isnan(d_mm)):
        mg = mass * GRAVITY
        fine = [lo + (hi - lo) * i / 200 for i in range(201)]
        # r = CoM offset from the grasp toward B (+x): B carries m g / 4 + m g r / (2 d).
        axf.plot(fine, [mg / 2] * len(fine), color=colours["A"], linestyle="--", linewidth=0.8)
        axf.plot(fine, [mg / 4 + mg * (com_mm - s) / (2 * d_mm) for s in fine],
                 color=colours["B"], linestyle="--", linewidth=0.8)
        axf.plot(fine, [mg / 4 - mg * (com_mm - s) / (2 * d_mm) for s in fine],
                 color=colours["C"], linestyle="--", linewidth=0.8,
                 label="statics, freely hanging bar")
        measured = [v for k in "ABC" for v in forces[k] if not math.isnan(v)]
        span = max(measured + [mg / 2]) - min(measured + [0.0])
        axf.set_ylim(min(measured + [0.0]) - 0.15 * span, max(measured + [mg / 2]) + 0.15 * span)
    axf.axvline(com_mm, color="tab:red", linewidth=2)
    axf.axhline(0.0, color="grey", linewidth=0.8)
    axf.set_xlim(lo - pad, hi + pad)
    axf.set_xlabel("lifting position from the geometric centre (mm)")
    axf.set_ylabel("mean lifting force in the hold (N)")
    axf.grid(True, alpha=0.3)
    axf.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)

    fig.tight_layout()
    fig.savefig(argv[2], dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
