#include "exporters/workspace/workspace.h"

#include <gtest/gtest.h>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/option_manager.h"
#include "colmap_ext/util/testing.h"

namespace dcslam {
namespace {

TEST(Workspace, LayoutAndReports) {
  const std::string dir = CreateTestDir();
  const Workspace ws(JoinPaths(dir, "ws"), false);
  EXPECT_TRUE(ExistsDir(ws.ReportsDir()));
  EXPECT_EQ(ws.UnifiedModelDir(), JoinPaths(dir, "ws/sparse/0"));
  EXPECT_EQ(ws.FragmentDir(3), JoinPaths(dir, "ws/fragments/3"));
  int value = 5;
  OptionManager options("test_command");
  options.AddDefaultOption("Section.value", &value);
  Json report;
  report["num_images"] = 12;
  ws.WriteReport("test_command", report, &options);
  const Json back = Json::Parse(ReadTextFile(ws.ReportPath("test_command")));
  EXPECT_EQ(back.at("command").AsString(), "test_command");
  EXPECT_EQ(back.at("num_images").AsInt(), 12);
  EXPECT_NE(ReadTextFile(JoinPaths(ws.ReportsDir(), "test_command.ini"))
                .find("[Section]\nvalue=5"),
            std::string::npos);
}

TEST(Workspace, RefusesToReplaceOutputsWithoutOverwrite) {
  const std::string dir = CreateTestDir();
  const Workspace ws(dir, false);
  CreateDirs(ws.UnifiedModelDir());
  EXPECT_NO_THROW(ws.ClaimOutputs("x", {"fragments"}));
  try {
    ws.ClaimOutputs("dual_mapper", {"sparse/0"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--overwrite"), std::string::npos);
  }
  const Workspace ws_overwrite(dir, true);
  EXPECT_NO_THROW(ws_overwrite.ClaimOutputs("dual_mapper", {"sparse/0"}));
}

TEST(Workspace, RefusesWorkspaceInsideDataset) {
  const std::string dir = CreateTestDir();
  const Workspace inside(JoinPaths(dir, "dataset/ws"), false);
  EXPECT_THROW(inside.CheckOutsideDataset(JoinPaths(dir, "dataset")), Error);
  const Workspace outside(JoinPaths(dir, "ws"), false);
  EXPECT_NO_THROW(outside.CheckOutsideDataset(JoinPaths(dir, "dataset")));
  WriteFileAtomic(JoinPaths(dir, "file"), "x");
  EXPECT_THROW(Workspace(JoinPaths(dir, "file"), false), Error);
}

}  // namespace
}  // namespace dcslam
