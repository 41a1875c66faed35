#!/usr/bin/env python3
"""Unit tests of benchmarks/sfm (run by CTest as compare_sfm_unit_test):
the COLMAP model reader against a model dcslam wrote, the scaling
extrapolation against hand-computed values, and dataset cropping."""
import os
import struct
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
sys.path.insert(0, os.path.join(ROOT, "benchmarks", "sfm"))
import colmap_runs  # noqa: E402
import scaling  # noqa: E402
import scoring  # noqa: E402

SURVEY = os.environ.get("DCSLAM_TINY_SURVEY", "")
MAPPED = os.environ.get("DCSLAM_TINY_DUAL_WORKSPACE", "")


def write_images_bin(path, names):
    """A COLMAP images.bin with one 2D point per image."""
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(names)))
        for i, name in enumerate(names):
            f.write(struct.pack("<I7dI", i + 1, 1, 0, 0, 0, 0, 0, 0, 1))
            f.write(name.encode() + b"\0")
            f.write(struct.pack("<Q", 1))
            f.write(struct.pack("<ddq", 1.5, 2.5, -1))


class ModelReader(unittest.TestCase):
    def test_binary(self):
        with tempfile.TemporaryDirectory() as d:
            write_images_bin(os.path.join(d, "images.bin"),
                             ["cam2/data/a.jpg", "cam2/data/b.jpg"])
            self.assertEqual(scoring.read_image_names(d),
                             ["cam2/data/a.jpg", "cam2/data/b.jpg"])

    def test_text_with_an_image_without_points(self):
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "images.txt"), "w") as f:
                f.write("# Image list with two lines of data per image:\n"
                        "1 1 0 0 0 0 0 0 1 a.jpg\n"
                        "\n"  # No 2D points.
                        "2 1 0 0 0 0 0 0 1 b.jpg\n"
                        "1.5 2.5 -1\n")
            self.assertEqual(scoring.read_image_names(d), ["a.jpg", "b.jpg"])

    @unittest.skipUnless(os.path.isdir(os.path.join(MAPPED, "sparse", "0")),
                         "no dual-mapped tiny survey (fixture tiny_dual)")
    def test_model_dcslam_wrote(self):
        names = scoring.read_image_names(os.path.join(MAPPED, "sparse", "0"))
        self.assertEqual(sorted(names),
                         sorted(colmap_runs.documentation_images(SURVEY)))


class Extrapolation(unittest.TestCase):
    def row(self, method, steps):
        return {"method": method, "num_images": 10,
                "steps": {k: {"wall_s": v} for k, v in steps.items()},
                "wall_time_s": sum(steps.values())}

    def test_exhaustive_grows_with_pairs(self):
        # 45 pairs at 1 s; twice the images: 190 pairs, extraction and
        # mapper doubled.
        r = self.row("colmap_exhaustive",
                     {"feature_extractor": 5, "matcher": 45, "mapper": 20})
        self.assertAlmostEqual(scaling.extrapolate(r, 2), 10 + 190 + 40)

    def test_sequential_and_dcslam_are_linear_per_image(self):
        # 10 images: 10 x (9 + log2 10) = 123.22 pairs; 40 images:
        # 40 x (10 + log2 40) = 612.88 pairs, at 10 s / 123.22 pairs.
        r = self.row("colmap_sequential",
                     {"feature_extractor": 5, "matcher": 10, "mapper": 20})
        self.assertAlmostEqual(scaling.extrapolate(r, 4),
                               20 + 10 * 612.8771 / 123.2193 + 80, places=3)
        d = self.row("dcslam", {"dual_mapper": 30})
        self.assertAlmostEqual(scaling.extrapolate(d, 3), 90)


class Measuring(unittest.TestCase):
    def test_cpu_time_of_a_busy_child(self):
        with tempfile.TemporaryDirectory() as d:
            log = os.path.join(d, "log.txt")
            step = colmap_runs.run_measured(
                [sys.executable, "-c",
                 "import time\nt = time.process_time()\n"
                 "while time.process_time() - t < 0.3: pass"], log)
            self.assertGreaterEqual(step["cpu_s"], 0.25)
            self.assertGreaterEqual(step["wall_s"], step["cpu_s"] * 0.9)
            self.assertGreater(step["peak_rss_mb"], 1)
            with self.assertRaises(colmap_runs.subprocess.CalledProcessError):
                colmap_runs.run_measured([sys.executable, "-c", "exit(3)"],
                                         log)


class Databases(unittest.TestCase):
    def test_a_rerun_removes_what_a_killed_colmap_left(self):
        with tempfile.TemporaryDirectory() as d:
            database = os.path.join(d, "database.db")
            left = [database + suffix
                    for suffix in ("", "-wal", "-shm", "-journal")]
            for path in left:
                with open(path, "w") as f:
                    f.write("stale")
            other = os.path.join(d, "other.db-wal")
            with open(other, "w") as f:
                f.write("keep")
            colmap_runs.remove_database(database)
            self.assertEqual([p for p in left if os.path.exists(p)], [])
            self.assertTrue(os.path.exists(other))
            colmap_runs.remove_database(database)  # nothing there: no error


@unittest.skipUnless(os.path.isdir(os.path.join(SURVEY, "cam2")),
                     "no tiny survey (fixture tiny_survey)")
class Cropping(unittest.TestCase):
    def test_first_half(self):
        with tempfile.TemporaryDirectory() as d:
            out = scaling.crop_dataset(SURVEY, 0.5, os.path.join(d, "half"))
            full = colmap_runs.documentation_images(SURVEY)
            half = colmap_runs.documentation_images(out)
            self.assertGreater(len(half), 0.4 * len(full))
            self.assertLess(len(half), 0.6 * len(full))
            self.assertEqual(half, full[:len(half)])
            for cam in ("cam0", "cam1", "cam2"):
                self.assertTrue(os.path.exists(
                    os.path.join(out, cam, "sensor.yaml")))
            self.assertTrue(os.path.exists(
                os.path.join(out, half[-1])))  # Images are linked.


if __name__ == "__main__":
    unittest.main()
