"""Running commands with wall time and peak memory, and stock COLMAP SfM
(feature_extractor, a matcher, mapper) on a dataset's documentation images."""
import os
import shutil
import subprocess
import time

# COLMAP's defaults except these (issue "Side-by-side benchmark"): CPU SIFT,
# one shared OPENCV camera, 1024 features per image. COLMAP's default finds
# ~12,700 features per rendered 1280x720 lawn image, which makes exhaustive
# matching days long on 2 cores.
DEFAULT_SETTINGS = {
    "ImageReader.single_camera": 1,
    "ImageReader.camera_model": "OPENCV",
    "SiftExtraction.use_gpu": 0,
    "SiftExtraction.max_num_features": 1024,
    "SiftMatching.use_gpu": 0,
    "Mapper.min_model_size": 10,  # COLMAP 3.8's default, stated.
}
EXTRACTION_KEYS = ("ImageReader.", "SiftExtraction.")
MATCHING_KEYS = ("SiftMatching.", "SequentialMatching.", "ExhaustiveMatching.")
MAPPER_KEYS = ("Mapper.",)


def run_measured(cmd, log):
    """Runs cmd (output appended to log); returns the step's {wall_s,
    cpu_s, peak_rss_mb}. CPU seconds (user + system) are reported because
    wall time on a shared machine overstates a run's own cost. Raises
    CalledProcessError on failure."""
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        start = time.time()
        proc = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.time() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise subprocess.CalledProcessError(proc.returncode, cmd)
    return {"wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime,
            "peak_rss_mb": usage.ru_maxrss / 1024.0}  # Linux reports KiB.


def options_for(settings, prefixes):
    args = []
    for key, value in sorted(settings.items()):
        if key.startswith(prefixes):
            args += ["--" + key, str(value)]
    return args


def documentation_images(dataset):
    """Names relative to the dataset (as our models name them) of the
    images listed in cam2/data.csv, in order."""
    names = []
    with open(os.path.join(dataset, "cam2", "data.csv")) as f:
        for line in f:
            line = line.strip()
            if line and not line.startswith("#"):
                names.append("cam2/data/" + line.split(",")[1].strip())
    return names


def remove_database(database):
    """Removes a database with the -wal/-shm/-journal files a killed COLMAP
    leaves beside it; SQLite would replay a stale -wal into a new file."""
    for path in (database, database + "-wal", database + "-shm",
                 database + "-journal"):
        if os.path.exists(path):
            os.remove(path)


def extract(dataset, images, work, settings, log):
    """feature_extractor into work/database.db (replaced); returns the
    step's measurements (run_measured)."""
    os.makedirs(work, exist_ok=True)
    database = os.path.join(work, "database.db")
    remove_database(database)
    image_list = os.path.join(work, "image_list.txt")
    with open(image_list, "w") as f:
        f.writelines(name + "\n" for name in images)
    return run_measured(
        ["colmap", "feature_extractor", "--database_path", database,
         "--image_path", dataset, "--image_list_path", image_list] +
        options_for(settings, EXTRACTION_KEYS), log)


def match_and_map(dataset, extracted_database, work, matcher, settings, log):
    """Copies the extracted database into work/, runs `matcher` (exhaustive
    or sequential) and mapper into work/sparse; returns the steps' times."""
    os.makedirs(work, exist_ok=True)
    database = os.path.join(work, "database.db")
    if os.path.abspath(database) != os.path.abspath(extracted_database):
        remove_database(database)
        shutil.copyfile(extracted_database, database)
    sparse = os.path.join(work, "sparse")
    if os.path.exists(sparse):
        shutil.rmtree(sparse)
    os.makedirs(sparse)
    steps = {}
    steps["matcher"] = run_measured(
        ["colmap", matcher + "_matcher", "--database_path", database] +
        options_for(settings, MATCHING_KEYS), log)
    steps["mapper"] = run_measured(
        ["colmap", "mapper", "--database_path", database, "--image_path",
         dataset, "--output_path", sparse] +
        options_for(settings, MAPPER_KEYS), log)
    return steps


def model_dirs(sparse):
    """The model folders COLMAP's mapper wrote (0, 1, ...), in order."""
    if not os.path.isdir(sparse):
        return []
    names = [n for n in os.listdir(sparse)
             if n.isdigit() and os.path.isdir(os.path.join(sparse, n))]
    return [os.path.join(sparse, n) for n in sorted(names, key=int)]
