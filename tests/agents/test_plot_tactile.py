#!/usr/bin/python3
"""Tests for agents/plot_tactile.py on synthetic results JSON written into a temp dir.

    /usr/bin/python3 -m unittest tests/agents/test_plot_tactile.py    (from the project root)
    /usr/bin/python3 tests/agents/test_plot_tactile.py

Three objects with the Table II means (0.927, 0.784, 0.346), 20 trials each, a simulated binary
search along a 400 mm bar with a smooth rho_BC(offset) model. Checks that the script writes the
three PNGs, that they are real, non-blank images, that figures without data are skipped, and the
script's KDE clustering and adjusted Rand index on hand-computed cases.
"""

import importlib.util
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import unittest

sys.dont_write_bytecode = True  # keep the source tree free of __pycache__

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.normpath(os.path.join(HERE, "..", "..", "agents", "plot_tactile.py"))
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
NAMES = ("rho_vs_position", "search_paths", "kde_clusters")


def load_module():
    spec = importlib.util.spec_from_file_location("plot_tactile", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def synthetic_results(seed=1, with_steps=True, with_kde=False, trials_per_object=20):
    """Results of a fake agent: binary search until rho_BC >= 0.9 or range < 10 mm."""
    rng = random.Random(seed)
    length = 0.40
    means = (0.927, 0.784, 0.346)
    trials = []
    for label, lam in enumerate(means):
        # lambda = (L/2 - c) / (L/2 + c) for a CoM at +c.
        com = 0.5 * length * (1.0 - lam) / (1.0 + lam)
        for _ in range(trials_per_object):
            lo, hi, steps = -0.5 * length, 0.5 * length, []
            while True:
                pos = 0.5 * (lo + hi)
                offset = pos - com
                rho = max(-0.95, min(0.999, 1.0 - 2.0 * (offset / 0.03) ** 2 + rng.gauss(0, 0.01)))
                steps.append({"position": pos, "rho_bc": rho})
                if rho >= 0.9 or hi - lo < 0.010:
                    break
                if offset < 0:
                    lo = pos
                else:
                    hi = pos
            trial = {
                "object": f"object_{label + 1}",
                "true_label": label,
                "lambda_x": min(1.0, lam + rng.gauss(0, 0.01)),
                "true_com_x": com,
                "length": length,
            }
            if with_steps:
                trial["steps"] = steps
            trials.append(trial)
    data = {"delta": 0.9, "bandwidth": 0.025, "trials": trials}
    if with_kde:
        module = load_module()
        grid, density, splits = module.cluster_by_kde([t["lambda_x"] for t in trials], 0.025)
        data["kde"] = {"grid": [float(g) for g in grid], "density": [float(d) for d in density],
                       "splits": splits}
        for t in trials:
            t["predicted_label"] = sum(1 for s in splits if s < t["lambda_x"])
    return data


class PlotTactileScriptTest(unittest.TestCase):
    def run_script(self, data, out_dir):
        path = os.path.join(out_dir, "results.json")
        with open(path, "w") as f:
            json.dump(data, f)
        return subprocess.run([sys.executable, SCRIPT, path, out_dir], capture_output=True,
                              text=True, timeout=120)

    def assert_real_png(self, path):
        self.assertTrue(os.path.isfile(path), path)
        self.assertGreater(os.path.getsize(path), 20_000, path)  # not a blank canvas
        with open(path, "rb") as f:
            self.assertEqual(f.read(8), PNG_MAGIC)
        import matplotlib.image as mpimg
        img = mpimg.imread(path)
        self.assertGreater(img.shape[0], 300)
        self.assertGreater(img.shape[1], 500)
        self.assertGreater(float(img[..., :3].std()), 0.05, f"{path} looks uniform")

    def test_full_results_write_three_pngs(self):
        with tempfile.TemporaryDirectory() as tmp:
            proc = self.run_script(synthetic_results(), tmp)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            for name in NAMES:
                self.assert_real_png(os.path.join(tmp, f"tactile_{name}.png"))

    def test_kde_block_from_the_agent_is_used(self):
        with tempfile.TemporaryDirectory() as tmp:
            proc = self.run_script(synthetic_results(seed=2, with_kde=True), tmp)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            self.assert_real_png(os.path.join(tmp, "tactile_kde_clusters.png"))

    def test_features_only_give_only_the_kde_figure(self):
        with tempfile.TemporaryDirectory() as tmp:
            data = synthetic_results(seed=3, with_steps=False)
            data = data["trials"]  # a bare list is accepted too
            proc = self.run_script(data, tmp)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            self.assert_real_png(os.path.join(tmp, "tactile_kde_clusters.png"))
            self.assertFalse(os.path.exists(os.path.join(tmp, "tactile_search_paths.png")))
            self.assertFalse(os.path.exists(os.path.join(tmp, "tactile_rho_vs_position.png")))
            self.assertIn("skipped", proc.stderr)

    def test_missing_required_key_fails(self):
        with tempfile.TemporaryDirectory() as tmp:
            proc = self.run_script({"trials": [{"object": "a", "true_label": 0}]}, tmp)
            self.assertNotEqual(proc.returncode, 0)
            self.assertIn("lambda_x", proc.stderr)


class PlotTactileFunctionsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.m = load_module()

    def test_ari_hand_computed(self):
        # See tests/agents/discrimination_test.cc for the contingency tables.
        self.assertAlmostEqual(self.m.adjusted_rand_index([0, 0, 0, 1, 1, 1], [0, 0, 1, 1, 2, 2]),
                               8.0 / 33.0, places=12)
        self.assertAlmostEqual(self.m.adjusted_rand_index([0, 0, 1, 1], [0, 1, 0, 1]), -0.5,
                               places=12)
        self.assertEqual(self.m.adjusted_rand_index([1, 1, 2], [5, 5, 0]), 1.0)
        self.assertEqual(self.m.adjusted_rand_index([3, 3], [1, 1]), 1.0)  # degenerate

    def test_table_two_features_give_three_clusters(self):
        data = synthetic_results(seed=4, with_steps=False)
        feats = [t["lambda_x"] for t in data["trials"]]
        grid, density, splits = self.m.cluster_by_kde(feats, 0.025)
        self.assertEqual(len(splits), 2)
        labels = self.m.assign_labels(feats, splits)
        truth = [t["true_label"] for t in data["trials"]]
        self.assertEqual(self.m.adjusted_rand_index(truth, labels), 1.0)
        step = grid[1] - grid[0]
        integral = sum(0.5 * (density[i] + density[i + 1]) * step for i in range(len(grid) - 1))
        self.assertAlmostEqual(integral, 1.0, delta=1e-4)
        self.assertTrue(all(lab == 2 - tr for lab, tr in zip(labels, truth)))

    def test_plateau_between_far_groups(self):
        grid, density, splits = self.m.cluster_by_kde([0.1, 0.101, 0.9, 0.899], 0.005)
        self.assertEqual(len(splits), 1)
        self.assertTrue(math.isclose(splits[0], 0.5, abs_tol=0.01))


if __name__ == "__main__":
    unittest.main()
