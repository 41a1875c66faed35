#include "importers/video/video_importer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/json.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/progress.h"
#include "colmap_ext/util/timer.h"
#include "colmap_ext/util/timestamp.h"
#include "importers/video/camera_output.h"
#include "importers/video/video_metadata.h"
#include "importers/video/video_reader.h"

namespace dcslam {
namespace {

namespace fs = std::filesystem;
constexpr char kCommand[] = "video_importer";

// ---- Outputs and their state records -------------------------------------

struct Output {
  CameraFolder folder;
  std::string part;  // "full", "left" or "right" of each frame.
  Json state;
  std::vector<ImageEntry> entries;
  std::ofstream csv;
};

std::string StatePath(const Output& o) {
  return o.folder.ReportPath(kCommand, ".state.json");
}

// The keys that must match for a run to continue another's output.
bool SameRun(const Json& old_state, const Json& state, std::string* diff) {
  for (const char* key : {"video_fingerprint", "part", "cameras", "target_fps",
                          "image_format", "jpeg_quality", "start_time_ns"}) {
    const std::string a =
        old_state.contains(key) ? old_state.at(key).Dump(0) : "(missing)";
    const std::string b = state.at(key).Dump(0);
    if (a != b) {
      *diff = std::string(key) + " " + a + " there, " + b + " now";
      return false;
    }
  }
  return true;
}

// Rows whose files are complete; refuses rows that video_importer cannot
// have written.
void LoadExistingEntries(const std::string& extension, Output* o) {
  o->entries = ReadPartialDataCsv(o->folder.CsvPath());
  for (const ImageEntry& e : o->entries) {
    DCSLAM_CHECK(e.filename == std::to_string(e.timestamp_ns) + extension &&
                     ExistsFile(JoinPaths(o->folder.DataDir(), e.filename)),
                 o->folder.CsvPath()
                     << ": lists " << e.filename
                     << ", which this run would not have written or which "
                        "is missing (--overwrite 1 starts over)");
  }
  // The last image may have been cut short by disk trouble; it is redone.
  if (!o->entries.empty() &&
      cv::imread(JoinPaths(o->folder.DataDir(), o->entries.back().filename),
                 cv::IMREAD_UNCHANGED)
          .empty()) {
    o->entries.pop_back();
  }
}

// Keeps the rows up to `last_ns` and exactly their files.
void TruncateOutput(int64_t last_ns, Output* o) {
  while (!o->entries.empty() && o->entries.back().timestamp_ns > last_ns) {
    o->entries.pop_back();
  }
  WriteDataCsv(o->folder.CsvPath(), o->entries);
  std::vector<std::string> keep;
  for (const ImageEntry& e : o->entries) keep.push_back(e.filename);
  std::sort(keep.begin(), keep.end());
  for (const std::string& path : ListFiles(o->folder.DataDir())) {
    const std::string name = fs::path(path).filename().string();
    if (!std::binary_search(keep.begin(), keep.end(), name)) {
      fs::remove(path);
    }
  }
}

// Checks what the outputs hold and clears or trims them. Returns the
// timestamp of the last frame every output holds when resuming.
std::optional<int64_t> PrepareOutputs(const VideoImporterOptions& options,
                                      const std::string& extension,
                                      std::vector<Output>* outputs) {
  bool all_have_data = true;
  for (Output& o : *outputs) {
    const bool has_data = HasCameraData(o.folder);
    all_have_data &= has_data;
    if (!has_data || options.overwrite) continue;
    DCSLAM_CHECK(ExistsFile(StatePath(o)),
                 o.folder.path << ": already holds images that are not from "
                                  "an unfinished video_importer run "
                                  "(--overwrite 1 replaces them)");
    const Json old_state = ReadJsonFile(StatePath(o));
    DCSLAM_CHECK(old_state.contains("status") &&
                     old_state.at("status").AsString() != "finished",
                 o.folder.path << ": already imported from "
                               << old_state.at("video_path").AsString()
                               << " (--overwrite 1 imports again)");
    std::string diff;
    DCSLAM_CHECK(SameRun(old_state, o.state, &diff),
                 o.folder.path
                     << ": holds an unfinished import of another video or "
                        "with other options ("
                     << diff
                     << "); rerun it as before to resume, or --overwrite 1 "
                        "to start over");
  }
  std::optional<int64_t> resume_ns;
  if (all_have_data && !options.overwrite) {
    for (Output& o : *outputs) {
      LoadExistingEntries(extension, &o);
      if (o.entries.empty()) {
        resume_ns.reset();
        break;
      }
      const int64_t last = o.entries.back().timestamp_ns;
      resume_ns = resume_ns ? std::min(*resume_ns, last) : last;
    }
  }
  for (Output& o : *outputs) {
    if (!resume_ns) {
      ClearCameraData(o.folder);
      o.entries.clear();
    }
    CreateCameraDirs(o.folder);
    TruncateOutput(resume_ns.value_or(-1), &o);
  }
  for (const Output& o : *outputs) {
    DCSLAM_CHECK(o.entries.size() == outputs->front().entries.size(),
                 o.folder.path << ": holds " << o.entries.size() << " frames, "
                               << outputs->front().folder.path << " "
                               << outputs->front().entries.size()
                               << " (--overwrite 1 starts over)");
  }
  return resume_ns;
}

void WriteState(const std::string& status, Output* o) {
  o->state["status"] = status;
  WriteFileAtomic(StatePath(*o), o->state.Dump());
}

// ---- The run --------------------------------------------------------------

struct RunCounts {
  int64_t decoded = 0;
  int64_t written = 0;
  int64_t skipped_non_increasing = 0;
  bool stopped = false;
};

class FrameWriter {
 public:
  FrameWriter(const VideoImporterOptions& options, int64_t start_ns,
              std::vector<Output>* outputs)
      : options_(options), start_ns_(start_ns), outputs_(outputs) {
    extension_ = "." + options.image_format;
    if (options.image_format == "jpg") {
      params_ = {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality};
    }
    for (Output& o : *outputs_) {
      o.csv.open(o.folder.CsvPath(), std::ios::app);
      DCSLAM_CHECK(o.csv.is_open(), o.folder.CsvPath() << ": cannot append");
    }
  }

  // The image file first, then its row: data.csv only ever lists complete
  // files.
  void Write(const cv::Mat& frame, int64_t pts_ns) {
    const Timer timer;
    DCSLAM_CHECK(pts_ns <= std::numeric_limits<int64_t>::max() - start_ns_ &&
                     start_ns_ + pts_ns >= 0,
                 options_.input_path << ": frame time " << pts_ns
                                     << " ns plus the start time is out of "
                                        "range");
    const int64_t timestamp_ns = start_ns_ + pts_ns;
    const std::string name = std::to_string(timestamp_ns) + extension_;
    const int half = frame.cols / 2;
    for (Output& o : *outputs_) {
      const cv::Mat view = o.part == "full"
                               ? frame
                               : frame(cv::Rect(o.part == "left" ? 0 : half, 0,
                                                half, frame.rows));
      std::vector<unsigned char> bytes;
      DCSLAM_CHECK(cv::imencode(extension_, view, bytes, params_),
                   o.folder.path << ": cannot encode " << name);
      WriteFrameFile(o.folder, name, bytes);
      o.csv << timestamp_ns << "," << name << "\n";
      o.csv.flush();
      DCSLAM_CHECK(o.csv.good(), o.folder.CsvPath() << ": write error");
      o.entries.push_back({timestamp_ns, name});
    }
    encode_s_ += timer.ElapsedSeconds();
  }

  double encode_s() const { return encode_s_; }

 private:
  const VideoImporterOptions& options_;
  int64_t start_ns_;
  std::vector<Output>* outputs_;
  std::string extension_;
  std::vector<int> params_;
  double encode_s_ = 0.0;
};

// Decodes from the frame in `frame` (at `pts_ns`, the first frame or the
// one resumed from) to the end, writing the frames decimation keeps after
// `resume_pts_ns`. A frame is decided once the next one is known.
RunCounts DecodeAndWrite(const VideoImporterOptions& options,
                         int64_t first_pts_ns,
                         std::optional<int64_t> resume_pts_ns,
                         VideoReader* reader, cv::Mat frame, int64_t pts_ns,
                         FrameWriter* writer) {
  RunCounts counts;
  ProgressReporter progress(kCommand, reader->FrameCountEstimate());
  std::optional<int64_t> before_ns;
  auto decide = [&](const std::optional<int64_t>& after_ns) {
    if (resume_pts_ns && pts_ns <= *resume_pts_ns) return;
    if (options.target_fps > 0.0 &&
        !IsNearestFrameToTick(first_pts_ns, options.target_fps, before_ns,
                              pts_ns, after_ns)) {
      return;
    }
    writer->Write(frame, pts_ns);
    ++counts.written;
    counts.stopped = options.max_frames_per_run > 0 &&
                     counts.written >= options.max_frames_per_run;
  };
  cv::Mat next;
  int64_t next_ns = 0;
  while (!counts.stopped && reader->Read(&next, &next_ns)) {
    ++counts.decoded;
    progress.Increment();
    // A frame that does not advance the clock cannot get its own timestamp.
    if (next_ns <= pts_ns) {
      ++counts.skipped_non_increasing;
      continue;
    }
    decide(next_ns);
    before_ns = pts_ns;
    std::swap(frame, next);
    pts_ns = next_ns;
  }
  if (!counts.stopped) decide(std::nullopt);
  progress.Finish();
  return counts;
}

Json MakeState(const VideoImporterOptions& options, int64_t start_ns,
               const std::vector<Output>& outputs) {
  Json state = Json::Object();
  state["command"] = kCommand;
  state["status"] = "running";
  state["video_path"] = fs::absolute(options.input_path).string();
  state["video_fingerprint"] = VideoFingerprint(options.input_path);
  Json cameras = Json::Array();
  for (const Output& o : outputs) cameras.push_back(o.folder.name);
  state["cameras"] = cameras;
  state["target_fps"] = options.target_fps;
  state["image_format"] = options.image_format;
  state["jpeg_quality"] = options.jpeg_quality;
  state["start_time_ns"] = start_ns;
  return state;
}

}  // namespace

void VideoImporterOptions::Check() const {
  DCSLAM_CHECK(!input_path.empty(), "input_path: required (a video file)");
  MakeCameraFolder(output_path, "output_path");
  if (!right_output_path.empty()) {
    CheckStereoOutputs(output_path, right_output_path,
                       "VideoImporter.right_output_path");
  }
  DCSLAM_CHECK(
      std::isfinite(target_fps) && target_fps >= 0.0,
      "VideoImporter.target_fps: " << target_fps << " must be >= 0 (0: all)");
  DCSLAM_CHECK(image_format == "png" || image_format == "jpg",
               "VideoImporter.image_format: '" << image_format
                                               << "' must be png or jpg");
  DCSLAM_CHECK(
      jpeg_quality >= 1 && jpeg_quality <= 100,
      "VideoImporter.jpeg_quality: " << jpeg_quality << " must be in 1..100");
  DCSLAM_CHECK(max_frames_per_run >= 0,
               "VideoImporter.max_frames_per_run: must be >= 0");
}

bool IsNearestFrameToTick(int64_t first_ns, double target_fps,
                          const std::optional<int64_t>& before_ns,
                          int64_t time_ns,
                          const std::optional<int64_t>& after_ns) {
  const double period_ns = 1e9 / target_fps;
  auto tick = [&](int64_t k) {
    return first_ns + std::llround(static_cast<double>(k) * period_ns);
  };
  // The frame owns the ticks in (midpoint to before, midpoint to after],
  // compared doubled to stay in integers; the last frame owns none later
  // than itself.
  int64_t k = 0;
  if (before_ns) {
    const int64_t low2 = *before_ns + time_ns;
    k = std::max<int64_t>(
        0, static_cast<int64_t>(std::floor(
               (0.5 * static_cast<double>(low2) - first_ns) / period_ns)));
    while (2 * tick(k) <= low2) ++k;
    while (k > 0 && 2 * tick(k - 1) > low2) --k;
  }
  const int64_t high2 = after_ns ? time_ns + *after_ns : 2 * time_ns;
  return 2 * tick(k) <= high2;
}

namespace {

// What every output's report shares.
Json RunReport(const VideoImporterOptions& options, int64_t start_ns,
               const std::optional<int64_t>& creation_ns,
               const std::optional<int64_t>& resume_ns, const RunCounts& counts,
               Json video) {
  Json report = Json::Object();
  report["command"] = kCommand;
  report["input_path"] = options.input_path;
  report["status"] = counts.stopped ? "stopped" : "finished";
  Json opts = Json::Object();
  opts["target_fps"] = options.target_fps;
  opts["image_format"] = options.image_format;
  opts["jpeg_quality"] = options.jpeg_quality;
  opts["start_time"] = options.start_time;
  opts["max_frames_per_run"] = options.max_frames_per_run;
  opts["overwrite"] = options.overwrite;
  report["options"] = opts;
  report["start_time_ns"] = start_ns;
  report["start_time_utc"] = FormatIso8601Ns(start_ns);
  report["start_time_source"] = !options.start_time.empty() ? "option"
                                : creation_ns               ? "container"
                                                            : "zero";
  video["creation_time_ns"] = creation_ns ? Json(*creation_ns) : Json();
  report["video"] = video;
  report["resumed"] = resume_ns.has_value();
  report["resumed_after_ns"] = resume_ns ? Json(*resume_ns) : Json();
  report["num_frames_decoded"] = counts.decoded + 1;
  report["num_frames_written"] = counts.written;
  report["num_frames_skipped_non_increasing"] = counts.skipped_non_increasing;
  return report;
}

}  // namespace

namespace {

// Refuses a video inside an output camera folder (e.g. camN/data/), which
// clearing or trimming the output would delete.
void CheckVideoOutsideOutputs(const VideoImporterOptions& options) {
  CheckInputOutsideOutput(options.input_path, "input_path",
                          MakeCameraFolder(options.output_path, "output_path"),
                          "output_path");
  if (!options.right_output_path.empty()) {
    CheckInputOutsideOutput(options.input_path, "input_path",
                            MakeCameraFolder(options.right_output_path,
                                             "VideoImporter.right_output_path"),
                            "VideoImporter.right_output_path");
  }
}

// The first decoded frame and the time of the video's time 0.
struct VideoStart {
  cv::Mat frame;
  int64_t pts_ns = 0;
  std::optional<int64_t> creation_ns;
  int64_t start_ns = 0;
};

VideoStart ReadVideoStart(const VideoImporterOptions& options,
                          VideoReader* reader) {
  VideoStart start;
  DCSLAM_CHECK(reader->Read(&start.frame, &start.pts_ns),
               options.input_path << ": no frames could be decoded");
  DCSLAM_CHECK(options.right_output_path.empty() || start.frame.cols % 2 == 0,
               options.input_path << ": side-by-side frames must have an "
                                     "even width, not "
                                  << start.frame.cols);
  start.creation_ns = ReadVideoCreationTimeNs(options.input_path);
  start.start_ns = ResolveStartTimeNs(options.start_time, start.creation_ns,
                                      "VideoImporter.start_time");
  return start;
}

// One output per camera folder (the halves of side-by-side frames), each
// with the state record a resumed run must match.
std::vector<Output> MakeOutputs(const VideoImporterOptions& options,
                                int64_t start_ns) {
  const bool stereo = !options.right_output_path.empty();
  std::vector<Output> outputs(stereo ? 2 : 1);
  outputs[0].folder = MakeCameraFolder(options.output_path, "output_path");
  outputs[0].part = stereo ? "left" : "full";
  if (stereo) {
    outputs[1].folder = MakeCameraFolder(options.right_output_path,
                                         "VideoImporter.right_output_path");
    outputs[1].part = "right";
  }
  for (Output& o : outputs) {
    o.state = MakeState(options, start_ns, outputs);
    o.state["part"] = o.part;
  }
  return outputs;
}

// The final data.csv, report and state of every output; returns the first
// output's report.
Json FinishOutputs(const Json& report, const RunCounts& counts,
                   std::vector<Output>* outputs) {
  Json first_report;
  for (Output& o : *outputs) {
    o.csv.close();
    WriteDataCsv(o.folder.CsvPath(), o.entries);
    Json r = report;
    r["output_path"] = o.folder.path;
    r["part"] = o.part;
    r["num_images"] = static_cast<int64_t>(o.entries.size());
    AddTimeRange(o.entries, &r);
    WriteFileAtomic(o.folder.ReportPath(kCommand), r.Dump());
    WriteState(counts.stopped ? "running" : "finished", &o);
    if (first_report.is_null()) first_report = r;
  }
  return first_report;
}

}  // namespace

Json ImportVideo(const VideoImporterOptions& options) {
  const Timer total_timer;
  options.Check();
  CheckVideoOutsideOutputs(options);
  DCSLAM_CHECK(ExistsFile(options.input_path),
               options.input_path << ": no such video file");
  VideoReader reader(options.input_path);
  const VideoStart start = ReadVideoStart(options, &reader);
  std::vector<Output> outputs = MakeOutputs(options, start.start_ns);
  const std::optional<int64_t> resume_ns =
      PrepareOutputs(options, "." + options.image_format, &outputs);
  for (Output& o : outputs) WriteState("running", &o);

  cv::Mat frame = start.frame;
  int64_t pts_ns = start.pts_ns;
  std::optional<int64_t> resume_pts_ns;
  if (resume_ns) {
    resume_pts_ns = *resume_ns - start.start_ns;
    DCSLAM_LOG(INFO) << options.input_path << ": resuming after "
                     << outputs[0].entries.size() << " frames";
    reader.ReadThrough(*resume_pts_ns, &frame, &pts_ns);
  }
  FrameWriter writer(options, start.start_ns, &outputs);
  const Timer decode_timer;
  const RunCounts counts = DecodeAndWrite(options, start.pts_ns, resume_pts_ns,
                                          &reader, frame, pts_ns, &writer);
  const double decode_s = decode_timer.ElapsedSeconds() - writer.encode_s();
  DCSLAM_CHECK(!outputs[0].entries.empty(),
               options.input_path << ": no frames were written");

  Json report = RunReport(options, start.start_ns, start.creation_ns, resume_ns,
                          counts, reader.Info());
  report["num_frames_timed_by_interval"] = reader.num_timed_by_interval();
  Json timings = Json::Object();
  timings["decode_s"] = decode_s;
  timings["encode_write_s"] = writer.encode_s();
  timings["total_s"] = total_timer.ElapsedSeconds();
  report["timings_s"] = timings;
  return FinishOutputs(report, counts, &outputs);
}

}  // namespace dcslam
