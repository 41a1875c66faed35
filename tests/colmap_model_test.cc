// Our model files against the real colmap binary (COLMAP 3.8): conversion,
// analysis, mapping from our database, triangulation into our model, and
// the GUI. Skips when colmap is not installed.
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <sstream>

#include "colmap_ext/geometry/alignment.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/scene/synthetic.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"

namespace dcslam {
namespace {

#define SKIP_WITHOUT_COLMAP() \
  if (!HasColmap()) GTEST_SKIP() << "colmap binary not found on PATH"

// A scene with one camera of every model COLMAP 3.8 knows (ids 0-10).
Reconstruction AllModelsScene() {
  SyntheticSceneOptions options;
  options.num_images = 11;
  options.num_passes = 2;
  Reconstruction rec = SynthesizeScene(options);
  rec.cameras.clear();
  camera_t next = 1;
  for (auto& [id, image] : rec.images) {
    const auto model = static_cast<CameraModelId>(next - 1);
    Camera cam = Camera::CreateFromModelId(next, model, 500.0 + next, 640, 480);
    for (size_t idx : CameraModelExtraParamsIdxs(model)) {
      cam.params[idx] = 0.001 * (idx + 1);
    }
    rec.cameras[next] = cam;
    image.camera_id = next++;
  }
  return rec;
}

// Header lines in order, then the data records sorted.
std::string CanonicalText(const std::string& text, int lines_per_record) {
  std::istringstream in(text);
  std::string line, header;
  std::vector<std::string> records;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') {
      header += line + "\n";
      continue;
    }
    std::string record = line;
    for (int k = 1; k < lines_per_record && std::getline(in, line); ++k) {
      record += "\n" + line;
    }
    records.push_back(record);
  }
  std::sort(records.begin(), records.end());
  std::string out = header;
  for (const std::string& r : records) out += r + "\n";
  return out;
}

int64_t FindCount(const std::string& text, const std::string& label) {
  const std::regex re(label + ":\\s*([0-9]+)");
  std::smatch m;
  return std::regex_search(text, m, re) ? std::stoll(m[1]) : -1;
}

TEST(ColmapModel, ModelConverterTextEqualsOurTextWriter) {
  SKIP_WITHOUT_COLMAP();
  const std::string dir = CreateTestDir();
  const Reconstruction rec = AllModelsScene();
  const std::string bin = JoinPaths(dir, "bin");
  const std::string ours = JoinPaths(dir, "ours_txt");
  const std::string theirs = JoinPaths(dir, "colmap_txt");
  for (const auto& d : {bin, ours, theirs}) CreateDirs(d);
  WriteModel(rec, bin);
  ModelWriteOptions text;
  text.format = ModelFormat::kText;
  WriteModel(rec, ours, text);
  std::string log;
  ASSERT_EQ(RunShell("colmap model_converter --input_path " + bin +
                         " --output_path " + theirs + " --output_type TXT",
                     &log),
            0)
      << log;
  // COLMAP 3.8 iterates hash maps, so record order differs; every header
  // line and every record (number formatting included) must be identical.
  for (const char* file : {"cameras.txt", "images.txt", "points3D.txt"}) {
    const int lines_per_record = std::string(file) == "images.txt" ? 2 : 1;
    EXPECT_EQ(
        CanonicalText(ReadTextFile(JoinPaths(ours, file)), lines_per_record),
        CanonicalText(ReadTextFile(JoinPaths(theirs, file)), lines_per_record))
        << file;
  }
  // COLMAP reads our text model and writes binary that reads back equal.
  const std::string rebin = JoinPaths(dir, "colmap_bin");
  CreateDirs(rebin);
  ASSERT_EQ(RunShell("colmap model_converter --input_path " + ours +
                         " --output_path " + rebin + " --output_type BIN",
                     &log),
            0)
      << log;
  const std::string ours_again = JoinPaths(dir, "ours_again");
  CreateDirs(ours_again);
  WriteModel(ReadModel(rebin), ours_again, text);
  for (const char* file : {"cameras.txt", "images.txt", "points3D.txt"}) {
    const int lines_per_record = std::string(file) == "images.txt" ? 2 : 1;
    EXPECT_EQ(
        CanonicalText(ReadTextFile(JoinPaths(ours, file)), lines_per_record),
        CanonicalText(ReadTextFile(JoinPaths(ours_again, file)),
                      lines_per_record))
        << file;
  }
}

TEST(ColmapModel, ModelAnalyzerReportsOurCounts) {
  SKIP_WITHOUT_COLMAP();
  const std::string dir = CreateTestDir();
  const Reconstruction rec = AllModelsScene();
  WriteModel(rec, dir);
  std::string log;
  ASSERT_EQ(RunShell("colmap model_analyzer --path " + dir, &log), 0) << log;
  EXPECT_EQ(FindCount(log, "Cameras"),
            static_cast<int64_t>(rec.cameras.size()));
  EXPECT_EQ(FindCount(log, "Registered images"),
            static_cast<int64_t>(rec.images.size()));
  EXPECT_EQ(FindCount(log, "Points"),
            static_cast<int64_t>(rec.points3D.size()));
  EXPECT_EQ(FindCount(log, "Observations"),
            static_cast<int64_t>(rec.NumObservations()));
}

TEST(ColmapModel, RigsAndFramesDoNotBreakColmap38) {
  SKIP_WITHOUT_COLMAP();
  const std::string dir = CreateTestDir();
  Reconstruction rec = AllModelsScene();
  Rig rig;
  rig.rig_id = 1;
  rig.ref_sensor = {SensorType::kCamera, 1, false, Rigid3d()};
  rig.sensors.push_back({SensorType::kCamera, 2, true, Rigid3d()});
  rec.rigs[1] = rig;
  Frame frame;
  frame.frame_id = 1;
  frame.rig_id = 1;
  frame.data = {{SensorType::kCamera, 1, 1}};
  rec.frames[1] = frame;
  WriteModel(rec, dir);
  ASSERT_TRUE(ExistsFile(JoinPaths(dir, "rigs.bin")));
  std::string log;
  ASSERT_EQ(RunShell("colmap model_analyzer --path " + dir, &log), 0) << log;
  EXPECT_EQ(FindCount(log, "Registered images"),
            static_cast<int64_t>(rec.images.size()));
}

struct MappedScene {
  Reconstruction truth;
  std::string workspace;
};

MappedScene WriteSyntheticWorkspace(const std::string& dir) {
  MappedScene scene;
  scene.workspace = dir;
  SyntheticSceneOptions options;
  options.keypoint_noise_px = 0.3;
  scene.truth = SynthesizeScene(options);
  Database db(JoinPaths(dir, "database.db"));
  WriteSyntheticDatabase(scene.truth, options, &db);
  CreateDirs(JoinPaths(dir, "images"));
  return scene;
}

TEST(ColmapModel, MapperRegistersEveryImageOfOurDatabase) {
  SKIP_WITHOUT_COLMAP();
  const std::string dir = CreateTestDir();
  const MappedScene scene = WriteSyntheticWorkspace(dir);
  const std::string sparse = JoinPaths(dir, "sparse");
  CreateDirs(sparse);
  std::string log;
  ASSERT_EQ(RunShell("colmap mapper --database_path " + dir +
                         "/database.db --image_path " + dir +
                         "/images --output_path " + sparse,
                     &log),
            0)
      << log;
  const Reconstruction mapped = ReadModel(JoinPaths(sparse, "0"));
  EXPECT_EQ(mapped.images.size(), scene.truth.images.size());
  EXPECT_FALSE(IsModelDir(JoinPaths(sparse, "1")));
  // Align camera centres to the truth and bound the error.
  std::vector<Eigen::Vector3d> src, dst;
  for (const auto& [id, image] : mapped.images) {
    src.push_back(image.ProjectionCenter());
    dst.push_back(scene.truth.images.at(id).ProjectionCenter());
  }
  Sim3d truth_from_mapped;
  ASSERT_TRUE(EstimateAlignment(AlignmentModel::kSim3, src, dst, {},
                                &truth_from_mapped));
  double max_error = 0.0;
  for (size_t i = 0; i < src.size(); ++i) {
    max_error =
        std::max(max_error, (truth_from_mapped * src[i] - dst[i]).norm());
  }
  EXPECT_LT(max_error, 0.005);  // 5 mm on a 1.6 m patch with 0.3 px noise.
}

TEST(ColmapModel, PointTriangulatorAcceptsOurModelAndDatabase) {
  SKIP_WITHOUT_COLMAP();
  const std::string dir = CreateTestDir();
  const MappedScene scene = WriteSyntheticWorkspace(dir);
  // Known poses, no points: COLMAP triangulates from our matches.
  Reconstruction poses = scene.truth;
  while (!poses.points3D.empty())
    poses.DeletePoint3D(poses.points3D.begin()->first);
  const std::string input = JoinPaths(dir, "poses");
  const std::string output = JoinPaths(dir, "triangulated");
  CreateDirs(input);
  CreateDirs(output);
  WriteModel(poses, input);
  std::string log;
  ASSERT_EQ(
      RunShell("colmap point_triangulator --database_path " + dir +
                   "/database.db --image_path " + dir +
                   "/images --input_path " + input + " --output_path " + output,
               &log),
      0)
      << log;
  const Reconstruction tri = ReadModel(output);
  // Points seen at small angles or in weakly matched pairs are not
  // triangulated.
  EXPECT_GT(tri.points3D.size(), scene.truth.points3D.size() * 6 / 10);
  // Triangulated points lie on the true ones (same metric frame).
  double worst = 0.0;
  for (const auto& [id, point] : tri.points3D) {
    const TrackElement& el = point.track.front();
    const point3D_t true_id =
        scene.truth.images.at(el.image_id).points2D[el.point2D_idx].point3D_id;
    ASSERT_NE(true_id, kInvalidPoint3DId);
    worst = std::max(worst,
                     (point.xyz - scene.truth.points3D.at(true_id).xyz).norm());
  }
  EXPECT_LT(worst, 0.02);
  // The bundle adjuster accepts it too.
  const std::string ba = JoinPaths(dir, "ba");
  CreateDirs(ba);
  ASSERT_EQ(RunShell("colmap bundle_adjuster --input_path " + output +
                         " --output_path " + ba,
                     &log),
            0)
      << log;
  EXPECT_TRUE(IsModelDir(ba));
}

TEST(ColmapModel, GuiLoadsOurModelUnderXvfb) {
  SKIP_WITHOUT_COLMAP();
  std::string log;
  if (RunShell("command -v xvfb-run", &log) != 0) {
    GTEST_SKIP() << "xvfb-run not found";
  }
  const std::string dir = CreateTestDir();
  const MappedScene scene = WriteSyntheticWorkspace(dir);
  const std::string model = JoinPaths(dir, "model");
  CreateDirs(model);
  WriteModel(scene.truth, model);
  // The GUI runs until killed: surviving 8 s with the model imported, and no
  // error in its log, is the pass condition.
  const int code = RunShell(
      "timeout 8 xvfb-run -a -s '-screen 0 1280x800x24' colmap gui "
      "--database_path " +
          dir + "/database.db --image_path " + dir + "/images --import_path " +
          model,
      &log);
  EXPECT_EQ(code, 124) << log;
  EXPECT_EQ(log.find("ERROR"), std::string::npos) << log;
  EXPECT_EQ(log.find("Check failed"), std::string::npos) << log;
}

}  // namespace
}  // namespace dcslam
