#include "helpers.h"
#include "chiaro/core/error.h"

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <random>
#include <sstream>

namespace chiaro::test {

ExecutionContext& context(int threads) {
  static std::mutex mutex;
  static std::map<int, std::unique_ptr<ExecutionContext>> contexts;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& c = contexts[threads];
  if (!c) c = std::make_unique<ExecutionContext>(threads);
  return *c;
}

int process_threads() {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task")) n += e.is_directory() ? 1 : 0;
  return n;
}


namespace fs = std::filesystem;

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  path_ = fs::temp_directory_path() /
          ("chiaro-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  fs::remove_all(path_);
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::vector<std::string> TempDir::entries() const {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(path_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
}

pid_t spawn_chiaro_to(const std::vector<std::string>& args, const std::string& out, const std::string& err,
                      std::size_t memory_bytes) {
  // Everything the child needs is made before fork(): the test process may have threads, so
  // the child only calls async-signal-safe functions until execve.
  std::string bin = CHIARO_BIN;
  std::vector<std::string> arg_copy = args;
  std::vector<char*> argv{bin.data()};
  for (auto& a : arg_copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_copy;
  for (char** e = environ; *e; ++e) env_copy.emplace_back(*e);
#ifdef __SANITIZE_ADDRESS__
  // LeakSanitizer's exit-time scan crashes ("Tracer caught signal 11") in a CLI process that
  // has dlopen()ed the image module and written an EXR (it walks the thread-local storage of
  // OpenEXR's libraries). The CLI's processes therefore run without the leak check; the
  // library code they run is leak-checked in-process by the unit tests. ASan's memory-error
  // checks stay on.
  bool found = false;
  for (std::string& e : env_copy) {
    if (e.rfind("ASAN_OPTIONS=", 0) == 0) {
      e += ":detect_leaks=0";
      found = true;
    }
  }
  if (!found) env_copy.emplace_back("ASAN_OPTIONS=detect_leaks=0");
#endif
  std::vector<char*> envp;
  for (auto& e : env_copy) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
#ifndef __SANITIZE_ADDRESS__  // AddressSanitizer reserves terabytes of address space for its shadow
    if (memory_bytes > 0) {
      const rlimit lim{memory_bytes, memory_bytes};
      ::setrlimit(RLIMIT_AS, &lim);
    }
#else
    (void)memory_bytes;
#endif
    const int fo = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fi = ::open("/dev/null", O_RDONLY);
    ::dup2(fo, 1);
    ::dup2(fe, 2);
    ::dup2(fi, 0);
    ::execve(bin.c_str(), argv.data(), envp.data());
    ::_exit(127);
  }
  return pid;
}

int wait_exit_code(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

RunResult run_chiaro(const std::vector<std::string>& args) {
  TempDir io;
  const std::string out = io.file("stdout"), err = io.file("stderr");
  RunResult r;
  r.exit_code = wait_exit_code(spawn_chiaro_to(args, out, err));
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

pid_t spawn_chiaro(const std::vector<std::string>& args, const TempDir& dir) {
  return spawn_chiaro_to(args, dir.file("spawn.stdout"), dir.file("spawn.stderr"));
}

std::string shared_data() {
  const fs::path p = CHIARO_SHARED_DATA;
  std::error_code ec;
  return fs::is_directory(p, ec) ? fs::weakly_canonical(p).string() : std::string();
}

int entries_count(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return 0;
  int n = 0;
  for (auto it = fs::directory_iterator(folder); it != fs::directory_iterator(); ++it) ++n;
  return n;
}

int line_count(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  if (!s.empty() && s.back() != '\n') ++n;
  return n;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string scene_toml(const std::string& sun, bool box, int width, int height, const std::string& more) {
  std::string t = "\n[render]\nsize = [" + std::to_string(width) + ", " + std::to_string(height) +
                  "]\nspp = 1\n\n[sun]\ndirection = [0.2, 1.0, 0.1]\n" + sun +
                  "\n\n[[object]]\nname = \"ground\"\nprimitive = \"plane\"\nscale = 20\n";
  if (box) t += "\n[[object]]\nname = \"box\"\nprimitive = \"box\"\ntranslate = [0, 0.5, 0]\n";
  return t + "\n[[camera]]\nname = \"main\"\nposition = [2, 3, 4]\nlook_at = [0, 0, 0]\n" + more;
}

}  // namespace chiaro::test
