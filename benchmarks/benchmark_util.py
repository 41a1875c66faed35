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
