#!/usr/bin/python3
"""Plots the tactile CoM agent's results like Figs. 3, 8 and 9 of the tactile CoM paper.

    plot_tactile.py RESULTS.json OUT_DIR [--prefix tactile_]

(shared/papers/tactile-com-exploration.md). Writes into OUT_DIR, skipping a figure whose data
are absent from the input (a note goes to stderr):

  <prefix>rho_vs_position.png  Fig. 3 style: rho_BC against the lifting position along the
                               object's main axis, every visited position of every trial, one
                               colour per object, with the threshold delta and the true CoM;
                               right panel (needs true_com_x): the same against the offset of the
                               lifting position from the true CoM, all objects on one axis.
  <prefix>search_paths.png     Fig. 8 style: one panel per object, lifting position against the
                               search step for each trial, the true CoM as a red line (the
                               paper's red region) and the object's ends; filled markers are
                               lifts with rho_BC >= delta, the triangle the final position.
  <prefix>kde_clusters.png     Fig. 9 style: the KDE density of the lambda_x features with the
                               split lines (local minima), the features as a rug coloured by
                               predicted cluster, and a second rug row marked by true object.

Input schema (JSON; units SI, positions in metres in the object frame: origin at the geometric
centre, x along the main axis, as the agent's lambda_x is measured along it):

  {
    "delta": 0.9,                    optional, torque-condition threshold (default 0.9)
    "bandwidth": 0.025,              optional, KDE bandwidth (default 0.025)
    "ari": 1.0,                      optional; recomputed from the labels when absent
    "trials": [                      required (a bare top-level list of trials is accepted too)
      {
        "object": "object_1",        required, object name
        "true_label": 0,             required, int, the object's identity
        "lambda_x": 0.927,           required, the trial's CoM feature in (0, 1]
        "predicted_label": 2,        optional, int; else derived from kde.splits (number of
                                     splits strictly below lambda_x, so cluster 0 = lowest)
        "true_com_x": 0.035,         optional, m, true CoM along the main axis
        "length": 0.40,              optional, m, object length along the main axis
        "steps": [                   optional, the lifts of the search in order
          {"position": 0.0, "rho_bc": 0.31},   position in m, rho_BC in [-1, 1]
          ...
        ]
      },
      ...
    ],
    "kde": {                         optional; computed here (same rules as
      "grid": [...],                 liftgym::agents::ClusterByKde) when absent
      "density": [...],
      "splits": [...]
    }
  }

Aliases accepted for hand-written files: "true_com" for "true_com_x", "x" for "position",
"rho" for "rho_bc". Needs numpy and matplotlib (Agg backend, no display).
"""

import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

DEFAULT_DELTA = 0.9
DEFAULT_BANDWIDTH = 0.025
DPI = 120


# ------------------------------------------------------------------------------- input


def _get(d, *keys, default=None):
    for k in keys:
        if k in d and d[k] is not None:
            return d[k]
    return default


def load_results(path):
    """Returns the results as a dict with a normalised "trials" list."""
    with open(path) as f:
        data = json.load(f)
    if isinstance(data, list):
        data = {"trials": data}
    if not isinstance(data, dict) or not isinstance(data.get("trials"), list):
        raise ValueError(f"{path}: expected an object with a 'trials' list (or a bare list)")
    trials = []
    for i, t in enumerate(data["trials"]):
        for key in ("object", "true_label", "lambda_x"):
            if key not in t:
                raise ValueError(f"{path}: trial {i} lacks '{key}'")
        steps = []
        for s in t.get("steps") or []:
            pos = _get(s, "position", "x")
            rho = _get(s, "rho_bc", "rho")
            if pos is None:
                continue
            steps.append((float(pos), None if rho is None else float(rho)))
        com = _get(t, "true_com_x", "true_com")
        trials.append({
            "object": str(t["object"]),
            "true_label": int(t["true_label"]),
            "lambda_x": float(t["lambda_x"]),
            "predicted_label": (None if t.get("predicted_label") is None
                                else int(t["predicted_label"])),
            "true_com_x": None if com is None else float(com),
            "length": None if t.get("length") is None else float(t["length"]),
            "steps": steps,
        })
    data["trials"] = trials
    return data


def objects_in_order(trials):
    """Object names ordered by true label, then first appearance."""
    seen = {}
    for t in trials:
        seen.setdefault(t["object"], t["true_label"])
    return sorted(seen, key=lambda name: (seen[name], list(seen).index(name)))


# ------------------------------------------------------------------------------- KDE, ARI


def gaussian_kde(samples, grid, h):
    samples = np.asarray(samples, dtype=float)
    grid = np.asarray(grid, dtype=float)
    if samples.size == 0:
        return np.zeros_like(grid)
    u = (grid[:, None] - samples[None, :]) / h
    return np.exp(-0.5 * u * u).sum(axis=1) / (samples.size * h * math.sqrt(2.0 * math.pi))


def local_minima(grid, density, rel_tol=1e-12):
    """Interior minima; a plateau after a fall and before a rise counts once, at its midpoint."""
    tol = rel_tol * (float(np.max(np.abs(density))) if len(density) else 0.0)
    minima, after_fall, fall_end = [], False, 0
    for i in range(len(density) - 1):
        diff = density[i + 1] - density[i]
        if diff < -tol:
            after_fall, fall_end = True, i + 1
        elif diff > tol:
            if after_fall:
                minima.append(0.5 * (grid[fall_end] + grid[i]))
            after_fall = False
    return minima


def cluster_by_kde(features, h):
    """Mirror of liftgym::agents::ClusterByKde: returns (grid, density, splits)."""
    if not features:
        return [], [], []
    lo, hi = min(features) - 4 * h, max(features) + 4 * h
    step = h / 50.0
    n = int(math.ceil((hi - lo) / step - 1e-9)) + 1
    grid = lo + step * np.arange(n)
    density = gaussian_kde(features, grid, h)
    xs = sorted(features)
    splits = []
    for m in local_minima(grid, density):
        prev = splits[-1] if splits else -math.inf
        between = sum(1 for x in xs if prev < x <= m)
        above = sum(1 for x in xs if x > m)
        if between and above:
            splits.append(m)
    return list(grid), list(density), splits


def assign_labels(features, splits):
    return [sum(1 for s in splits if s < f) for f in features]


def adjusted_rand_index(truth, predicted):
    """Hubert & Arabie's ARI; 1.0 in the degenerate case (identical trivial partitions)."""
    n = len(truth)
    if n != len(predicted):
        raise ValueError("label lists differ in length")

    def pairs(k):
        return k * (k - 1) / 2.0

    cells, rows, cols = {}, {}, {}
    for a, b in zip(truth, predicted):
        cells[(a, b)] = cells.get((a, b), 0) + 1
        rows[a] = rows.get(a, 0) + 1
        cols[b] = cols.get(b, 0) + 1
    total = pairs(n)
    if total == 0:
        return 1.0
    index = sum(pairs(c) for c in cells.values())
    sa = sum(pairs(c) for c in rows.values())
    sb = sum(pairs(c) for c in cols.values())
    expected = sa * sb / total
    denominator = 0.5 * (sa + sb) - expected
    if abs(denominator) <= 1e-12 * max(1.0, 0.5 * (sa + sb)):
        return 1.0
    return (index - expected) / denominator


# ------------------------------------------------------------------------------- figures


def object_colors(names):
    cmap = plt.get_cmap("tab10" if len(names) <= 10 else "tab20")
    return {name: cmap(i % cmap.N) for i, name in enumerate(names)}


def plot_rho_vs_position(data, out_path):
    trials = [t for t in data["trials"] if any(r is not None for _, r in t["steps"])]
    if not trials:
        return False
    delta = float(data.get("delta", DEFAULT_DELTA))
    names = objects_in_order(trials)
    colors = object_colors(names)
    have_com = any(t["true_com_x"] is not None for t in trials)
    fig, axes = plt.subplots(1, 2 if have_com else 1, figsize=(13 if have_com else 7.5, 5),
                             squeeze=False)
    ax = axes[0][0]
    coms_drawn = set()
    for name in names:
        xs, ys = [], []
        for t in trials:
            if t["object"] != name:
                continue
            for pos, rho in t["steps"]:
                if rho is not None:
                    xs.append(pos * 1e3)
                    ys.append(rho)
            if t["true_com_x"] is not None and name not in coms_drawn:
                ax.axvline(t["true_com_x"] * 1e3, color=colors[name], ls=":", lw=1.5)
                coms_drawn.add(name)
        ax.scatter(xs, ys, color=colors[name], s=28, alpha=0.75, edgecolor="k", lw=0.3,
                   label=f"{name} ({len(xs)} lifts)")
    ax.axhline(delta, color="crimson", ls="--", lw=1.2, label=f"threshold δ = {delta:g}")
    if coms_drawn:
        ax.plot([], [], color="gray", ls=":", label="true CoM (object colour)")
    ax.set_xlabel("lifting position along main axis x_O [mm] (0 = geometric centre)")
    ax.set_ylabel("ρ_BC (correlation of lifting forces B, C)")
    ax.set_title("ρ_BC vs lifting position")
    ax.set_ylim(-1.05, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")

    if have_com:
        ax = axes[0][1]
        for name in names:
            xs, ys = [], []
            for t in trials:
                if t["object"] != name or t["true_com_x"] is None:
                    continue
                for pos, rho in t["steps"]:
                    if rho is not None:
                        xs.append((pos - t["true_com_x"]) * 1e3)
                        ys.append(rho)
            ax.scatter(xs, ys, color=colors[name], s=28, alpha=0.75, edgecolor="k", lw=0.3,
                       label=name)
        ax.axhline(delta, color="crimson", ls="--", lw=1.2, label=f"δ = {delta:g}")
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel("lifting position − true CoM [mm]")
        ax.set_ylabel("ρ_BC")
        ax.set_title("ρ_BC vs offset from the true CoM (all objects)")
        ax.set_ylim(-1.05, 1.05)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle("Torque condition along the main axis (cf. paper Fig. 3)")
    fig.tight_layout()
    fig.savefig(out_path, dpi=DPI)
    plt.close(fig)
    return True


def plot_search_paths(data, out_path):
    trials = [t for t in data["trials"] if t["steps"]]
    if not trials:
        return False
    delta = float(data.get("delta", DEFAULT_DELTA))
    names = objects_in_order(trials)
    ncols = min(len(names), 3)
    nrows = int(math.ceil(len(names) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols, 4.0 * nrows), squeeze=False)
    cmap = plt.get_cmap("viridis")
    for k, name in enumerate(names):
        ax = axes[k // ncols][k % ncols]
        mine = [t for t in trials if t["object"] == name]
        max_steps = max(len(t["steps"]) for t in mine)
        for j, t in enumerate(mine):
            c = cmap(j / max(1, len(mine) - 1) * 0.85)
            steps = np.arange(1, len(t["steps"]) + 1)
            pos = [p * 1e3 for p, _ in t["steps"]]
            ax.plot(steps, pos, color=c, lw=1.0, alpha=0.6)
            for s, (p, rho) in zip(steps, t["steps"]):
                ok = rho is not None and rho >= delta
                ax.plot(s, p * 1e3, "o", ms=5, color=c, mfc=c if ok else "white", alpha=0.8)
            ax.plot(steps[-1], pos[-1], "^", ms=10, color="gold", mec="k", zorder=5)
        com = next((t["true_com_x"] for t in mine if t["true_com_x"] is not None), None)
        if com is not None:
            ax.axhline(com * 1e3, color="red", lw=2.5, alpha=0.7)
        length = next((t["length"] for t in mine if t["length"] is not None), None)
        if length is not None:
            for end in (-0.5 * length, 0.5 * length):
                ax.axhline(end * 1e3, color="gray", ls="--", lw=1)
        lams = [t["lambda_x"] for t in mine]
        ax.set_title(f"{name}: {len(mine)} trial(s), mean λx = {np.mean(lams):.3f}", fontsize=10)
        ax.set_xlabel("search step")
        ax.set_ylabel("lifting position x_O [mm]")
        ax.set_xticks(range(1, max_steps + 1))
        ax.grid(alpha=0.3)
    for k in range(len(names), nrows * ncols):
        axes[k // ncols][k % ncols].set_visible(False)
    # One shared legend with proxy artists.
    handles = [
        plt.Line2D([], [], color="red", lw=2.5, alpha=0.7, label="true CoM"),
        plt.Line2D([], [], color="gray", ls="--", label="object ends"),
        plt.Line2D([], [], marker="o", ls="", color="k", label=f"lift with ρ_BC ≥ {delta:g}"),
        plt.Line2D([], [], marker="o", ls="", color="k", mfc="white",
                   label=f"lift with ρ_BC < {delta:g}"),
        plt.Line2D([], [], marker="^", ls="", ms=10, color="gold", mec="k",
                   label="final lifting position"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=9,
               frameon=False)
    fig.suptitle("Binary search for the CoM along the main axis (cf. paper Fig. 8)")
    fig.tight_layout(rect=(0, 0.06, 1, 0.96))
    fig.savefig(out_path, dpi=DPI)
    plt.close(fig)
    return True


def plot_kde_clusters(data, out_path):
    trials = data["trials"]
    if not trials:
        return False
    h = float(data.get("bandwidth", DEFAULT_BANDWIDTH))
    features = [t["lambda_x"] for t in trials]
    kde = data.get("kde") or {}
    if kde.get("grid") and kde.get("density"):
        grid = np.asarray(kde["grid"], dtype=float)
        density = np.asarray(kde["density"], dtype=float)
        splits = [float(s) for s in kde.get("splits", [])]
        source = "from the agent"
    else:
        grid, density, splits = cluster_by_kde(features, h)
        grid, density = np.asarray(grid), np.asarray(density)
        source = "recomputed"
    if any(t["predicted_label"] is None for t in trials):
        predicted = assign_labels(features, splits)
    else:
        predicted = [t["predicted_label"] for t in trials]
    truth = [t["true_label"] for t in trials]
    ari = data.get("ari")
    if ari is None:
        ari = adjusted_rand_index(truth, predicted)
    clusters = sorted(set(predicted))
    names = objects_in_order(trials)

    fig, ax = plt.subplots(figsize=(13, 5))
    ax.plot(grid, density, color="k", lw=1.6, label=f"Gaussian KDE, h = {h:g} ({source})")
    ax.fill_between(grid, density, color="0.85")
    for i, s in enumerate(splits):
        ax.axvline(s, color="crimson", ls="--", lw=1.3,
                   label="split (local minimum)" if i == 0 else None)
    top = float(np.max(density)) if len(density) else 1.0
    ccmap = plt.get_cmap("tab10")
    # Rug 1: predicted cluster (colour), jittered slightly so repeated values stay visible.
    rng = np.random.default_rng(0)
    for c in clusters:
        xs = [f for f, p in zip(features, predicted) if p == c]
        y = -0.06 * top + rng.uniform(-0.012, 0.012, len(xs)) * top
        ax.scatter(xs, y, marker="|", s=140, color=ccmap(c % 10), lw=1.5,
                   label=f"cluster {c}: {len(xs)} trials, mean λx {np.mean(xs):.3f}")
    # Rug 2: true object (marker shape).
    markers = "osD^vP*Xph"
    for k, name in enumerate(names):
        xs = [t["lambda_x"] for t in trials if t["object"] == name]
        ax.scatter(xs, np.full(len(xs), -0.16 * top), marker=markers[k % len(markers)], s=22,
                   facecolor="none", edgecolor="0.25", lw=0.8,
                   label=f"true {name}: mean λx {np.mean(xs):.3f}")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_ylim(-0.24 * top, 1.12 * top)
    ax.set_yticks([y for y in ax.get_yticks() if 0.0 <= y <= 1.12 * top])  # no negative density
    ax.set_xlabel("CoM feature λx")
    ax.set_ylabel("density")
    ax.set_title(f"KDE clustering of {len(features)} CoM features: {len(clusters)} cluster(s), "
                 f"adjusted Rand index = {ari:.3f}  (cf. paper Fig. 9)", fontsize=11)
    ax.text(0.005, 0.02, "rugs: top = predicted cluster, bottom = true object", fontsize=8,
            color="0.3", transform=ax.transAxes)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    fig.tight_layout()
    fig.savefig(out_path, dpi=DPI)
    plt.close(fig)
    return True


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", help="results JSON written by tactile_com_agent")
    parser.add_argument("out_dir", help="directory for the PNGs (created if missing)")
    parser.add_argument("--prefix", default="tactile_", help="file name prefix")
    args = parser.parse_args(argv)
    data = load_results(args.results)
    os.makedirs(args.out_dir, exist_ok=True)
    written = 0
    for suffix, plot in (("rho_vs_position", plot_rho_vs_position),
                         ("search_paths", plot_search_paths),
                         ("kde_clusters", plot_kde_clusters)):
        path = os.path.join(args.out_dir, f"{args.prefix}{suffix}.png")
        if plot(data, path):
            print(path)
            written += 1
        else:
            print(f"plot_tactile: no data for {suffix}, skipped", file=sys.stderr)
    return 0 if written else 1


if __name__ == "__main__":
    sys.exit(main())
