// FileSet (all of a result's files or none) and file identity (issue 11, class 5).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "helpers.h"

using namespace chiaro;
namespace fs = std::filesystem;

TEST(FileSet, CommitsEveryFileOrNone) {
  test::TempDir dir;
  {
    FileSet files;
    files.stage_text(dir.file("a.txt"), "a");
    EXPECT_THROW(files.stage(dir.file("b.txt"),
                             [](const std::string& tmp) {
                               test::write_file(tmp, "partial");
                               throw Error("cannot write '" + tmp + "': disk full", ErrorKind::Io);
                             }),
                 Error);
  }  // destroyed uncommitted: the staged a.txt and the partial b.txt are removed
  EXPECT_TRUE(dir.entries().empty());
  FileSet files;
  files.stage_text(dir.file("a.txt"), "a");
  files.stage_text(dir.file("b.txt"), "b");
  EXPECT_EQ(dir.entries().size(), 2u);  // two temporary files, no destination yet
  EXPECT_FALSE(fs::exists(dir.file("a.txt")));
  files.commit();
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.txt", "b.txt"}));
  EXPECT_EQ(test::read_file(dir.file("b.txt")), "b");
}

TEST(FileSet, AnErrorNamesTheDestinationNotTheTemporaryFile) {
  test::TempDir dir;
  FileSet files;
  try {
    files.stage(dir.file("x.png"), [](const std::string& tmp) { throw Error("cannot write '" + tmp + "'", ErrorKind::Io); });
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write '" + dir.file("x.png") + "'");
    EXPECT_EQ(e.kind(), ErrorKind::Io);
  }
}

TEST(FileIdentity, SameFileByIdentityNotByName) {
  test::TempDir dir;
  test::write_file(dir.file("a.png"), "x");
  fs::create_directories(dir.path() / "sub");
  ASSERT_EQ(::link(dir.file("a.png").c_str(), dir.file("hard.png").c_str()), 0);
  fs::create_symlink(dir.file("a.png"), dir.file("soft.png"));
  EXPECT_TRUE(same_file(dir.file("a.png"), dir.file("sub/../a.png")));
  EXPECT_TRUE(same_file(dir.file("a.png"), dir.file("hard.png")));
  EXPECT_TRUE(same_file(dir.file("a.png"), dir.file("soft.png")));
  EXPECT_TRUE(same_file(dir.file("new.png"), dir.file("sub/../new.png")));  // neither exists yet
  EXPECT_FALSE(same_file(dir.file("a.png"), dir.file("new.png")));
  EXPECT_THROW(require_distinct_files({{"--mask", dir.file("a.png")}}, {{"-o", dir.file("hard.png")}}), Error);
  EXPECT_THROW(require_distinct_files({}, {{"-o", dir.file("n.png")}, {"--log", dir.file("sub/../n.png")}}), Error);
  EXPECT_NO_THROW(require_distinct_files({{"--mask", dir.file("a.png")}, {"--config", ""}},
                                         {{"-o", dir.file("b.png")}, {"--log", ""}}));
}

// A device has no size: reading must stop at the cap with an error naming the file
// (it read /dev/zero forever, growing without bound).
TEST(ReadTextFile, ADeviceWithoutEndIsRefusedAtTheCap) {
  try {
    (void)read_text_file("/dev/zero", std::size_t(1) << 20);
    FAIL() << "/dev/zero was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'/dev/zero': larger than 1 MiB"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)parse_config_file("/dev/zero"), Error);
}

TEST(ReadTextFile, ReadsAFileUpToTheCapExactly) {
  test::TempDir dir;
  const std::string text(100000, 'x');
  test::write_file(dir.file("a.txt"), text);
  EXPECT_EQ(read_text_file(dir.file("a.txt"), text.size()), text);
  EXPECT_THROW((void)read_text_file(dir.file("a.txt"), text.size() - 1), Error);
}
