"""Helpers shared by the benchmark scripts (imported, not run)."""
import os
import shutil
import subprocess
import sys


def run(cmd, log):
    """Runs a command, appending it and its output to the log file."""
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, check=True)


def find_dcslam(path):
    """The dcslam binary: `path` if given, else build/dcslam or PATH."""
    if path:
        return path
    for candidate in ("build/dcslam", shutil.which("dcslam")):
        if candidate and os.path.exists(candidate):
            return candidate
    sys.exit("ERROR: dcslam not found (build it with scripts/build.sh or "
             "pass --dcslam)")


def simulate_survey(dcslam, args, scene, seed, dataset, log):
    """Renders a survey unless it is there (rendering is deterministic):
    args.preset, the localization camera at args.loc_config (WxH@FPS) and
    args.simulator_args."""
    if os.path.exists(os.path.join(dataset, "groundtruth", "truth.yaml")):
        return
    width, rest = args.loc_config.split("x")
    height, fps = rest.split("@")
    run([dcslam, "simulate_survey", "--output_path", dataset, "--preset",
         args.preset, "--scene", scene, "--seed", str(seed), "--overwrite", "1",
         "--Rig.loc_width", width, "--Rig.loc_height", height,
         "--Rig.loc_rate_hz", fps] + args.simulator_args, log)


def offset_prior(dataset):
    """time_offset_prior_s of the dataset's cam2/sensor.yaml."""
    with open(os.path.join(dataset, "cam2", "sensor.yaml")) as f:
        for line in f:
            if line.startswith("time_offset_prior_s:"):
                return float(line.split(":")[1].split("#")[0])
    sys.exit("ERROR: %s/cam2/sensor.yaml has no time_offset_prior_s" %
             dataset)
