// Interoperability with the COLMAP 3.8 binary (skipped without it), hostile
// inputs and crash safety.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/database_test_util.h"

namespace dcslam {
namespace {

using namespace test;  // NOLINT: test helpers only.

TEST(Database, SchemaIdenticalToColmapBinary) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not found";
  TempDir dir;
  ASSERT_EQ(
      RunColmap("database_creator --database_path " + dir.File("colmap.db"),
                dir.File("log")),
      0);
  { Database db(dir.File("ours.db")); }
  // What `sqlite3 .schema` prints, in creation order, without our tables.
  const std::string sql =
      "SELECT type, name, tbl_name, quote(sql) FROM sqlite_master WHERE "
      "tbl_name NOT LIKE 'dcslam\\_%' ESCAPE '\\' ORDER BY rowid";
  RawDb colmap(dir.File("colmap.db"));
  RawDb ours(dir.File("ours.db"));
  EXPECT_EQ(ours.Query(sql), colmap.Query(sql));
  EXPECT_EQ(colmap.Query(sql).size(), 9u);
  for (const char* pragma : {"user_version", "auto_vacuum", "journal_mode",
                             "encoding", "page_size"}) {
    EXPECT_EQ(ours.One(std::string("PRAGMA ") + pragma),
              colmap.One(std::string("PRAGMA ") + pragma))
        << pragma;
  }
}

TEST(Database, ColmapCleanerWorksOnOurDatabase) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not found";
  TempDir dir;
  const std::string path = dir.File("db.db");
  {
    Database db(path);
    WriteDcslamSample(&db);
    db.WriteKeypoints(1, RandomKeypoints(10, 2));
    db.WriteMatches(2, 1, MakeMatches(4));
    db.WriteTwoViewGeometry(2, 1, MakeGeometry());
  }
  ASSERT_EQ(RunColmap("database_cleaner --type matches --database_path " + path,
                      dir.File("log")),
            0)
      << ReadFileBytes(dir.File("log"));
  {
    Database db(path, OpenMode::kReadOnly);
    EXPECT_EQ(db.NumMatchedPairs(), 0u);
    EXPECT_EQ(db.NumVerifiedPairs(), 0u);
    EXPECT_EQ(db.NumImages(), 3u);
    EXPECT_EQ(db.ReadAllLandmarkTracks().size(), 3u);
  }
  // Clearing everything cascades through our foreign keys instead of failing.
  ASSERT_EQ(RunColmap("database_cleaner --type all --database_path " + path,
                      dir.File("log")),
            0)
      << ReadFileBytes(dir.File("log"));
  Database db(path);
  EXPECT_EQ(db.NumImages(), 0u);
  EXPECT_TRUE(db.ReadAllImageTimes().empty());
  EXPECT_TRUE(db.ReadAllFragments().empty());
  ASSERT_EQ(db.ReadAllSensors().size(), 2u);
  EXPECT_EQ(db.ReadAllSensors()[0].camera_id, kInvalidCameraId);
}

TEST(Database, ColmapMergerReadsEveryTable) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not found";
  TempDir dir;
  const TwoViewGeometry geometry = MakeGeometry();
  const FeatureKeypointsBlob kp2 = RandomKeypoints(30, 2);
  const FeatureKeypointsBlob kp6 = RandomKeypoints(30, 6);
  const FeatureDescriptorsBlob desc = RandomDescriptors(30, 128);
  for (const char* name : {"a.db", "b.db"}) {
    Database db(dir.File(name));
    const camera_t camera_id = db.WriteCamera(MakeCamera(500));
    DatabaseImage image = MakeImage(std::string(name) + "_0", camera_id);
    image.prior_tvec = Eigen::Vector3d(1, 2, 3);
    const image_t id1 = db.WriteImage(image);
    const image_t id2 =
        db.WriteImage(MakeImage(std::string(name) + "_1", camera_id));
    db.WriteKeypoints(id1, kp2);
    db.WriteKeypoints(id2, kp6);
    db.WriteDescriptors(id1, desc);
    db.WriteDescriptors(id2, desc);
    db.WriteMatches(id2, id1, MakeMatches(7));
    db.WriteTwoViewGeometry(id2, id1, geometry);
  }
  ASSERT_EQ(RunColmap("database_merger --database_path1 " + dir.File("a.db") +
                          " --database_path2 " + dir.File("b.db") +
                          " --merged_database_path " + dir.File("m.db"),
                      dir.File("log")),
            0)
      << ReadFileBytes(dir.File("log"));

  Database merged(dir.File("m.db"), OpenMode::kReadOnly);
  ASSERT_EQ(merged.NumCameras(), 2u);
  EXPECT_EQ(merged.ReadCamera(2).params, MakeCamera(500).params);
  ASSERT_EQ(merged.NumImages(), 4u);
  EXPECT_EQ(merged.NumVerifiedPairs(), 2u);
  for (const char* name : {"a.db", "b.db"}) {
    const DatabaseImage i1 = merged.ReadImageWithName(std::string(name) + "_0");
    const DatabaseImage i2 = merged.ReadImageWithName(std::string(name) + "_1");
    EXPECT_EQ(i1.prior_tvec, Eigen::Vector3d(1, 2, 3));
    // COLMAP converts 2-column keypoints to its 6-column form.
    const FeatureKeypointsBlob k1 = merged.ReadKeypoints(i1.image_id);
    ASSERT_EQ(k1.cols(), 6);
    EXPECT_EQ(FeatureKeypointsBlob(k1.leftCols(2)), kp2);
    EXPECT_EQ(merged.ReadKeypoints(i2.image_id), kp6);
    EXPECT_EQ(merged.ReadDescriptors(i2.image_id), desc);
    EXPECT_EQ(merged.ReadMatches(i2.image_id, i1.image_id), MakeMatches(7));
    ExpectSameGeometry(merged.ReadTwoViewGeometry(i2.image_id, i1.image_id),
                       geometry, 1e-9);
  }
  // COLMAP also opened a.db read-write; our tables survive that.
  Database a(dir.File("a.db"));
  EXPECT_EQ(a.ReadMetadata("creator"), "DC-SLAM");
}

TEST(Database, OpensColmapCreatedDatabase) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not found";
  TempDir dir;
  const std::string path = dir.File("colmap.db");
  ASSERT_EQ(
      RunColmap("database_creator --database_path " + path, dir.File("log")),
      0);
  {
    Database db(path, OpenMode::kReadOnly);
    EXPECT_EQ(db.NumImages(), 0u);
    EXPECT_TRUE(db.ReadAllSensors().empty());  // No dcslam tables yet.
    EXPECT_FALSE(db.ExistsTable("dcslam_sensors"));
    EXPECT_NE(ErrorOf([&] { db.WriteCamera(MakeCamera(1)); }).find("readonly"),
              std::string::npos);
  }
  {
    Database db(path);
    EXPECT_TRUE(db.ExistsTable("dcslam_sensors"));
    db.WriteCamera(MakeCamera(500));
  }
  EXPECT_EQ(RunColmap("database_cleaner --type matches --database_path " + path,
                      dir.File("log")),
            0);
  EXPECT_EQ(Database(path, OpenMode::kReadOnly).NumCameras(), 1u);
}

TEST(Database, RejectsForeignFilesWithoutTouchingThem) {
  TempDir dir;
  const std::string text = dir.File("notes.txt");
  std::ofstream(text) << "this is not an SQLite database, just some text\n"
                      << std::string(5000, 'x');
  const std::string text_bytes = ReadFileBytes(text);
  for (OpenMode mode : {OpenMode::kReadWrite, OpenMode::kReadOnly}) {
    const std::string error = ErrorOf([&] { Database db(text, mode); });
    EXPECT_EQ(error.rfind(text + ": ", 0), 0u) << error;
    EXPECT_NE(
        error.find("not a COLMAP database: the file is not an SQLite database"),
        std::string::npos)
        << error;
  }
  EXPECT_EQ(ReadFileBytes(text), text_bytes);

  const std::string foreign = dir.File("foreign.sqlite");
  {
    RawDb raw(foreign);
    raw.Exec("CREATE TABLE cameras(id INTEGER); CREATE TABLE songs(x TEXT)");
  }
  const std::string foreign_bytes = ReadFileBytes(foreign);
  const std::string error = ErrorOf([&] { Database db(foreign); });
  EXPECT_NE(error.find(foreign + ": not a COLMAP database: table 'images'"),
            std::string::npos)
      << error;
  EXPECT_EQ(ReadFileBytes(foreign), foreign_bytes);
  RawDb check(foreign);
  EXPECT_EQ(check.One("SELECT COUNT(*) FROM sqlite_master"), "2");

  // A COLMAP >= 3.10 file lacks the prior columns our statements need.
  const std::string newer = dir.File("newer.db");
  { Database db(newer); }
  {
    RawDb raw(newer);
    raw.Exec("ALTER TABLE images DROP COLUMN prior_qw");
  }
  EXPECT_NE(ErrorOf([&] { Database db(newer); }).find("images.prior_qw"),
            std::string::npos);

  const std::string missing = dir.File("missing.db");
  const std::string missing_error =
      ErrorOf([&] { Database db(missing, OpenMode::kReadOnly); });
  EXPECT_NE(missing_error.find(missing + ": no such file"), std::string::npos);
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_NE(ErrorOf([&] {
              Database db(dir.File("no/such/dir.db"));
            }).find("unable to open"),
            std::string::npos);
}

// Child: writes inside a transaction forever after signalling the parent.
[[noreturn]] void WriteUntilKilled(const std::string& path, int signal_fd,
                                   bool commit_first, bool exit_early) {
  try {
    Database db(path);
    if (commit_first) {
      DatabaseTransaction transaction(&db);
      for (int i = 0; i < 10; ++i) {
        db.WriteImage(MakeImage("committed" + std::to_string(i), 1));
      }
      transaction.Commit();
    }
    db.BeginTransaction();
    for (int i = 0;; ++i) {
      const image_t id =
          db.WriteImage(MakeImage("pending" + std::to_string(i), 1));
      db.WriteKeypoints(id, RandomKeypoints(500, 6));
      if (i == 200) {
        if (exit_early) _exit(0);
        (void)!write(signal_fd, "x", 1);
      }
    }
  } catch (...) {
    _exit(3);
  }
}

void KillMidTransaction(bool commit_first, bool exit_early) {
  TempDir dir;
  const std::string path = dir.File("db.db");
  {
    Database db(path);
    db.WriteCamera(MakeCamera(500));
    db.WriteImage(MakeImage("baseline", 1));
  }
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    WriteUntilKilled(path, fds[1], commit_first, exit_early);
  }
  close(fds[1]);
  char byte;
  if (!exit_early) {
    ASSERT_EQ(read(fds[0], &byte, 1), 1);
    kill(child, SIGKILL);
  }
  int status = 0;
  waitpid(child, &status, 0);
  close(fds[0]);
  if (exit_early) {
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  } else {
    EXPECT_TRUE(WIFSIGNALED(status));
  }
  RawDb raw(path);
  EXPECT_EQ(raw.One("PRAGMA integrity_check"), "ok");
  Database db(path);
  EXPECT_EQ(db.NumImages(), commit_first ? 11u : 1u);
  EXPECT_EQ(db.NumKeypoints(), 0u);
  EXPECT_TRUE(db.ExistsImageWithName("baseline"));
  db.WriteImage(MakeImage("after_recovery", 1));
}

TEST(DatabaseCrash, KillDuringTransactionLeavesLastCommit) {
  KillMidTransaction(/*commit_first=*/false, /*exit_early=*/false);
  KillMidTransaction(/*commit_first=*/true, /*exit_early=*/false);
}

TEST(DatabaseCrash, ExitDuringTransactionLeavesLastCommit) {
  KillMidTransaction(/*commit_first=*/true, /*exit_early=*/true);
}

}  // namespace
}  // namespace dcslam
