"""Helpers shared by the benchmark scripts (imported, not run)."""
import argparse
import os
import shlex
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


def survey_argument_parser(description, mapper):
    """The options the survey benchmarks share: where to write and render,
    which surveys (preset, scenes, seeds, localization camera, extra
    simulator options, a name suffix), the dcslam binary, and extra options
    for `mapper`, the command they benchmark."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--output_path", required=True)
    parser.add_argument("--preset", default="small")
    parser.add_argument("--scenes", default="lawn,marsh")
    parser.add_argument("--seeds", default="1")
    parser.add_argument("--loc_config", default="640x360@20",
                        help="localization camera WIDTHxHEIGHT@FPS")
    parser.add_argument("--dataset_root", default="",
                        help="where datasets are rendered (default OUTPUT)")
    parser.add_argument("--dcslam", default="")
    parser.add_argument("--simulator_args", default="",
                        help="extra simulate_survey options, one string")
    parser.add_argument("--mapper_args", default="",
                        help="extra %s options, one string" % mapper)
    parser.add_argument("--tag_suffix", default="",
                        help="appended to dataset/run names, e.g. _docfail")
    return parser


def parse_survey_arguments(parser):
    """Parses, splits the option strings, creates OUTPUT; returns (args,
    dcslam binary, dataset root)."""
    args = parser.parse_args()
    args.simulator_args = shlex.split(args.simulator_args)
    args.mapper_args = shlex.split(args.mapper_args)
    dcslam = find_dcslam(args.dcslam)
    os.makedirs(args.output_path, exist_ok=True)
    return args, dcslam, args.dataset_root or args.output_path
