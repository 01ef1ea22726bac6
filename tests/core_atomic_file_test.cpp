// FileSet (all of a result's files or none) and file identity (an output is never an input).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>

#include <filesystem>
#include <functional>
#include <vector>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/image.h"
#include "chiaro/core/json_reader.h"
#include "chiaro/core/mesh.h"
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

// A device or a FIFO is not a file to read: it is refused before it is opened (/dev/zero
// was read forever; a FIFO without a writer blocked the open forever).
TEST(ReadTextFile, DevicesAndFifosAreRefusedBeforeTheyAreOpened) {
  try {
    (void)read_text_file("/dev/zero", std::size_t(1) << 20);
    FAIL() << "/dev/zero was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'/dev/zero': not a regular file (a character device)"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)parse_config_file("/dev/zero"), Error);
  test::TempDir dir;
  const std::string fifo = dir.file("in.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const auto& read : std::vector<std::function<void()>>{
           [&] { (void)read_text_file(fifo); }, [&] { (void)parse_config_file(fifo); },
           [&] { (void)read_json_file(fifo); }, [&] { (void)read_image(fifo); }, [&] { (void)load_mesh(fifo); }}) {
    const std::string e = test::error_of(read);
    EXPECT_NE(e.find("'" + fifo + "': not a regular file (a FIFO)"), std::string::npos) << e;
  }
  EXPECT_NE(test::error_of([&] { require_regular_file(dir.path().string()); }).find("is a directory"), std::string::npos);
  EXPECT_NE(test::error_of([&] { require_regular_file(dir.file("none")); }).find("no such file"), std::string::npos);
  test::write_file(dir.file("f.txt"), "x");
  EXPECT_NO_THROW(require_regular_file(dir.file("f.txt")));
}

// An output that exists and is not a regular file (a device, a FIFO) is refused: the
// temporary file renamed over it would replace it (this replaced a machine's /dev/full).
// A writer's message names the destination, never the temporary file.
TEST(WriteAtomically, SpecialFilesAreNotReplacedAndMessagesNameTheDestination) {
  test::TempDir dir;
  const std::string fifo = dir.file("out.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto refused = [&](const std::function<void()>& write) {
    const std::string e = test::error_of(write);
    EXPECT_NE(e.find("cannot write '" + fifo + "': not a regular file (a FIFO)"), std::string::npos) << e;
  };
  refused([&] { write_text_file(fifo, "x"); });
  refused([&] { require_writable(fifo); });
  refused([&] {
    FileSet files;
    files.stage_text(fifo, "x");
  });
  ASSERT_EQ(::mkfifo(dir.file("out.png").c_str(), 0600), 0);
  EXPECT_NE(test::error_of([&] { write_image(dir.file("out.png"), Image(2, 2, 1, 0.5f)); }).find("(a FIFO)"),
            std::string::npos);
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_TRUE(fs::is_fifo(dir.file("out.png")));
  EXPECT_EQ(test::entries_count(dir.path().string()), 2) << "a temporary file was left";
  EXPECT_NE(test::error_of([] { require_writable("/dev/null"); }).find("a character device"), std::string::npos);
  const std::string e = test::error_of([&] {
    write_atomically(dir.file("x.json"), [](const std::string& tmp) { throw Error("cannot write '" + tmp + "': no"); });
  });
  EXPECT_EQ(e, "cannot write '" + dir.file("x.json") + "': no");
}

TEST(ReadTextFile, ReadsAFileUpToTheCapExactly) {
  test::TempDir dir;
  const std::string text(100000, 'x');
  test::write_file(dir.file("a.txt"), text);
  EXPECT_EQ(read_text_file(dir.file("a.txt"), text.size()), text);
  EXPECT_THROW((void)read_text_file(dir.file("a.txt"), text.size() - 1), Error);
}

// A farm task killed between writing a frame's temporary file and renaming it leaves
// the temporary behind; the next run over the range removes it, never a live one.
TEST(StaleTemporaries, RemovesOnlyThoseOfDeadProcessesOrOldOnesOfOtherHosts) {
  test::TempDir dir;
  const std::string frame = dir.file("mask.0007.png");
  // This host's tag, as temporary_path_for writes it: ".mask.0007.tmp-<host>-<pid>-<n>.png".
  const std::string mine = fs::path(temporary_path_for(frame)).filename().string();
  const std::string pid = std::to_string(::getpid());
  const std::size_t at = mine.find("-" + pid + "-");
  ASSERT_NE(at, std::string::npos) << mine;
  const std::string host = mine.substr(std::string(".mask.0007.tmp-").size(), at - std::string(".mask.0007.tmp-").size());
  // A process that has exited (reaped): its pid runs nothing now.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const auto name = [&](const std::string& stem, const std::string& h, long p, const std::string& ext) {
    return dir.file("." + stem + ".tmp-" + h + "-" + std::to_string(p) + "-3" + ext);
  };
  const std::string dead = name("mask.0007", host, child, ".png");
  const std::string live_self = name("mask.0007", host, ::getpid(), ".png");
  const std::string live_parent = name("mask.0007", host, ::getppid(), ".png");
  const std::string other_old = name("mask.0007", "far_node", 12345, ".png");
  const std::string other_new = name("mask.0007", "far_node", 12346, ".png");
  const std::string other_frame = name("mask.0008", host, child, ".png");  // not asked for
  const std::string other_ext = name("mask.0007", host, child, ".exr");    // another output
  for (const std::string& p : {dead, live_self, live_parent, other_old, other_new, other_frame, other_ext}) {
    test::write_file(p, "partial");
  }
  fs::last_write_time(other_old, fs::file_time_type::clock::now() - std::chrono::seconds(kStaleTemporarySeconds + 60));
  test::write_file(frame, "done");
  EXPECT_EQ(remove_stale_temporaries({frame, dir.file("missing/mask.0001.png")}), 2u);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(other_old));
  for (const std::string& p : {live_self, live_parent, other_new, other_frame, other_ext, frame}) {
    EXPECT_TRUE(fs::exists(p)) << p;
  }
  EXPECT_EQ(remove_stale_temporaries({frame}), 0u);
}
