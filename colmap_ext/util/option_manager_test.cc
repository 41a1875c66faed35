#include "colmap_ext/util/option_manager.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"

namespace dcslam {
namespace {

struct TestOptions {
  std::string path;
  int num = 3;
  double ratio = 0.5;
  bool flag = false;
};

void Register(OptionManager* om, TestOptions* o) {
  om->AddRequiredOption("dataset_path", &o->path);
  om->AddDefaultOption("Section.num", &o->num);
  om->AddDefaultOption("Section.ratio", &o->ratio);
  om->AddDefaultOption("Other.flag", &o->flag);
}

TEST(OptionManager, ParsesSectionedOptions) {
  TestOptions o;
  OptionManager om("test");
  Register(&om, &o);
  ASSERT_TRUE(om.Parse(
      {"--dataset_path", "/d", "--Section.num", "7", "--Other.flag", "1"}));
  EXPECT_EQ(o.path, "/d");
  EXPECT_EQ(o.num, 7);
  EXPECT_EQ(o.ratio, 0.5);
  EXPECT_TRUE(o.flag);
}

TEST(OptionManager, ErrorsAreClear) {
  TestOptions o;
  OptionManager om("test");
  Register(&om, &o);
  try {
    om.Parse({"--dataset_path", "/d", "--Section.nmu", "7"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Section.nmu"), std::string::npos);
  }
  TestOptions o2;
  OptionManager om2("test");
  Register(&om2, &o2);
  EXPECT_THROW(om2.Parse({"--Section.num", "7"}), Error);  // Missing required.
  TestOptions o3;
  OptionManager om3("test");
  Register(&om3, &o3);
  EXPECT_THROW(om3.Parse({"--dataset_path", "d", "--Section.num", "x"}), Error);
}

TEST(OptionManager, IniRoundTripAndCommandLinePrecedence) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / "dcslam_om_test").string();
  CreateDirs(dir);
  const std::string ini = JoinPaths(dir, "project.ini");
  {
    TestOptions o;
    o.path = "/data/x";
    o.num = 11;
    o.ratio = 0.125;
    o.flag = true;
    OptionManager om("test");
    Register(&om, &o);
    om.WriteIni(ini);
  }
  TestOptions o;
  OptionManager om("test");
  Register(&om, &o);
  ASSERT_TRUE(om.Parse({"--project_path", ini, "--Section.num", "5"}));
  EXPECT_EQ(o.path, "/data/x");
  EXPECT_EQ(o.num, 5);  // The command line wins.
  EXPECT_EQ(o.ratio, 0.125);
  EXPECT_TRUE(o.flag);
}

TEST(OptionManager, HelpReturnsFalse) {
  TestOptions o;
  OptionManager om("test");
  Register(&om, &o);
  testing::internal::CaptureStdout();
  EXPECT_FALSE(om.Parse({"-h"}));
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("--Section.ratio"), std::string::npos);
}

TEST(OptionManager, MissingProjectFileNamesIt) {
  TestOptions o;
  OptionManager om("test");
  Register(&om, &o);
  try {
    om.Parse({"--project_path", "/nonexistent/p.ini"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/p.ini"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace dcslam
