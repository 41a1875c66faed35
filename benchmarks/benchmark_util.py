"""Helpers shared by the benchmark scripts (imported, not run)."""
import argparse
import json
import math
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


def surveys(args, dcslam, dataset_root):
    """Yields (scene, seed, tag, dataset, log) for every scene and seed of
    the arguments, rendering the survey first if it is not there."""
    for scene in args.scenes.split(","):
        for seed in [int(s) for s in args.seeds.split(",")]:
            tag = "%s_%s_%d%s" % (args.preset, scene, seed, args.tag_suffix)
            dataset = os.path.join(dataset_root, tag)
            log = os.path.join(args.output_path, tag + ".log")
            print("== %s" % tag, flush=True)
            simulate_survey(dcslam, args, scene, seed, dataset, log)
            yield scene, seed, tag, dataset, log


def map_localization_once(dcslam, dataset, base, log):
    """`dcslam localization_mapper` into `base` unless it finished there
    before; returns its wall time (s) from its report."""
    report_path = os.path.join(base, "reports", "localization_mapper.json")
    if not os.path.exists(report_path):
        if os.path.exists(base):
            shutil.rmtree(base)
        run([dcslam, "localization_mapper", "--dataset_path", dataset,
             "--workspace_path", base], log)
    with open(report_path) as f:
        return json.load(f)["wall_time_s"]


def truth_scalar(dataset, key):
    """The text of a top-level `key: value` line of a simulated survey's
    groundtruth/truth.yaml (no YAML module needed), or None if the file or
    the key is missing."""
    path = os.path.join(dataset, "groundtruth", "truth.yaml")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        for line in f:
            if line.startswith(key + ":"):
                return line.split(":", 1)[1].split("#")[0].strip()
    return None


def read_truth(dataset):
    """time_offset_s and the T_BS_cam2 rows (4x4, row-major lists) of a
    simulated survey's groundtruth/truth.yaml (no YAML module needed)."""
    path = os.path.join(dataset, "groundtruth", "truth.yaml")
    if not os.path.exists(path):
        sys.exit("ERROR: %s: missing (not a simulated survey)" % path)
    with open(path) as f:
        text = f.read()
    offset = float(truth_scalar(dataset, "time_offset_s"))
    block = text[text.index("T_BS_cam2:"):]
    data = block[block.index("[") + 1:block.index("]")]
    values = [float(v) for v in data.replace("\n", " ").split(",")]
    return offset, [values[4 * r:4 * r + 4] for r in range(4)]


def matrix_from_report(node):
    """A report's EuRoC {cols, rows, data} matrix as 4 row lists."""
    d = node["data"]
    return [d[4 * r:4 * r + 4] for r in range(4)]


def extrinsic_error(truth, estimate):
    """Translation (m) and rotation (deg) of truth^-1 * estimate."""
    dt = math.sqrt(sum((truth[r][3] - estimate[r][3]) ** 2 for r in range(3)))
    trace = sum(truth[k][r] * estimate[k][r] for r in range(3) for k in range(3))
    angle = math.degrees(math.acos(max(-1.0, min(1.0, (trace - 1) / 2))))
    return dt, angle
