#include "chiaro/core/atomic_file.h"

#include <sys/stat.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "chiaro/core/error.h"

namespace fs = std::filesystem;

namespace chiaro {

namespace {

// Replaces every occurrence of `from` in `text` by `to`.
std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  if (from.empty()) return text;
  for (std::size_t p = text.find(from); p != std::string::npos; p = text.find(from, p + to.size())) {
    text.replace(p, from.size(), to);
  }
  return text;
}

// This machine's short host name, with every character but [A-Za-z0-9_] written as '_'.
const std::string& host_tag() {
  static const std::string tag = [] {
    char buf[256] = {};
    if (::gethostname(buf, sizeof buf - 1) != 0) return std::string("host");
    std::string h(buf);
    h = h.substr(0, h.find('.'));
    for (char& c : h) {
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
    return h.empty() ? std::string("host") : h;
  }();
  return tag;
}

// What a special file is, for messages.
const char* special_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "is a directory";
  if (S_ISFIFO(mode)) return "not a regular file (a FIFO)";
  if (S_ISCHR(mode)) return "not a regular file (a character device)";
  if (S_ISBLK(mode)) return "not a regular file (a block device)";
  if (S_ISSOCK(mode)) return "not a regular file (a socket)";
  return "not a regular file";
}

}  // namespace

void require_regular_file(const std::string& path, const std::string& what) {
  const std::string name = "cannot read " + (what.empty() ? std::string() : what + " ") + "'" + path + "': ";
  if (path.empty()) throw Error("cannot read " + (what.empty() ? std::string("a file") : what) + ": the path is empty");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) throw Error(name + "no such file");
    throw Error(name + std::strerror(errno), errno == EACCES ? ErrorKind::Input : ErrorKind::Io);
  }
  if (!S_ISREG(st.st_mode)) throw Error(name + special_kind(st.st_mode));
}

void require_output_replaceable(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return;
  throw Error("cannot write '" + path + "': " + special_kind(st.st_mode) +
              (S_ISDIR(st.st_mode) ? std::string() : "; chiaro replaces only regular files"));
}

std::string temporary_path_for(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  fs::path p(path);
  std::string name = "." + p.stem().string() + ".tmp-" + host_tag() + "-" + std::to_string(::getpid()) + "-" +
                     std::to_string(counter++) + p.extension().string();
  return (p.parent_path() / name).string();
}

std::size_t remove_stale_temporaries(const std::vector<std::string>& paths) {
  // folder -> (".stem.tmp-" -> the extensions of the destinations with that stem)
  std::map<fs::path, std::map<std::string, std::set<std::string>>> wanted;
  for (const std::string& path : paths) {
    const fs::path p(path);
    const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    wanted[dir]["." + p.stem().string() + ".tmp-"].insert(p.extension().string());
  }
  const auto now = fs::file_time_type::clock::now();
  std::size_t removed = 0;
  for (const auto& [dir, prefixes] : wanted) {
    std::error_code ec;
    fs::directory_iterator it(dir, ec);
    if (ec) continue;
    for (; it != fs::directory_iterator(); it.increment(ec)) {
      if (ec) break;
      const std::string name = it->path().filename().string();
      const std::size_t mark = name.find(".tmp-");
      if (name.empty() || name[0] != '.' || mark == std::string::npos) continue;
      const auto entry = prefixes.find(name.substr(0, mark + 5));
      if (entry == prefixes.end()) continue;
      const std::string ext = it->path().extension().string();
      if (!entry->second.count(ext)) continue;
      // "<host>-<pid>-<n>" between ".tmp-" and the extension.
      const std::string id = name.substr(mark + 5, name.size() - mark - 5 - ext.size());
      const std::size_t dash_n = id.rfind('-');
      if (dash_n == std::string::npos || dash_n == 0) continue;
      const std::size_t dash_pid = id.rfind('-', dash_n - 1);
      if (dash_pid == std::string::npos) continue;
      const std::string host = id.substr(0, dash_pid), pid_text = id.substr(dash_pid + 1, dash_n - dash_pid - 1);
      if (pid_text.empty() || pid_text.size() > 9 ||
          pid_text.find_first_not_of("0123456789") != std::string::npos) {
        continue;
      }
      bool stale = false;
      if (host == host_tag()) {
        const pid_t pid = pid_t(std::stol(pid_text));
        stale = pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH;
      } else {
        std::error_code tec;
        const auto modified = fs::last_write_time(it->path(), tec);
        stale = !tec && now - modified > std::chrono::seconds(kStaleTemporarySeconds);
      }
      std::error_code rec;
      if (stale && it->is_regular_file(rec) && fs::remove(it->path(), rec)) ++removed;
    }
  }
  return removed;
}

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  require_output_replaceable(path);
  const std::string tmp = temporary_path_for(path);
  try {
    write(tmp);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
      throw Error("cannot write '" + path + "': " + std::strerror(errno), ErrorKind::Io);
    }
  } catch (const Error& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error(replace_all(e.what(), tmp, path), e.kind());  // messages name the path given, not the temporary
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_text_file(const std::string& path, const std::string& content) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error("cannot write '" + path + "': " + std::strerror(errno), ErrorKind::Io);
    out.write(content.data(), std::streamsize(content.size()));
    out.close();
    if (!out) throw Error("cannot write '" + path + "': write failed", ErrorKind::Io);
  });
}

std::string read_text_file(const std::string& path, std::size_t max_bytes) {
  require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read '" + path + "': " + std::strerror(errno));
  // Read in bounded chunks, not by the file's size: the file may grow while it is read.
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    if (text.size() + std::size_t(in.gcount()) > max_bytes) {
      throw Error("cannot read '" + path + "': larger than " + std::to_string(max_bytes >> 20) + " MiB");
    }
    text.append(buffer, std::size_t(in.gcount()));
  }
  if (in.bad()) throw Error("cannot read '" + path + "': read failed", ErrorKind::Io);
  return text;
}

void require_writable(const std::string& path) {
  if (path.empty()) throw Error("output path is empty");
  fs::path p(path);
  std::error_code ec;
  require_output_replaceable(path);
  fs::path dir = p.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec)) {
    throw Error("cannot write '" + path + "': folder '" + dir.string() + "' does not exist");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw Error("cannot write '" + path + "': folder '" + dir.string() + "' is not writable");
  }
}

namespace {

// What identifies a file: "dev:ino" of an existing one, else its normalised absolute path.
std::string file_identity(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) return "i" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (ec) p = path;
  const fs::path canonical = fs::weakly_canonical(p, ec);
  return "p" + (ec ? p.lexically_normal() : canonical).string();
}

}  // namespace

FileSet::~FileSet() {
  for (const auto& [path, tmp] : staged_) {
    std::error_code ec;
    fs::remove(tmp, ec);
  }
}

void FileSet::stage(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
  require_output_replaceable(path);
  const std::string tmp = temporary_path_for(path);
  staged_.emplace_back(path, tmp);  // removed by the destructor if anything below fails
  try {
    write(tmp);
  } catch (const Error& e) {
    throw Error(replace_all(e.what(), tmp, path), e.kind());
  }
}

void FileSet::stage_text(const std::string& path, const std::string& content) {
  stage(path, [&](const std::string& tmp) { write_text_file(tmp, content); });
}

void FileSet::commit() {
  while (!staged_.empty()) {
    const auto [path, tmp] = staged_.front();
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
      throw Error("cannot write '" + path + "': " + std::strerror(errno), ErrorKind::Io);
    }
    staged_.erase(staged_.begin());
  }
}

bool same_file(const std::string& a, const std::string& b) { return file_identity(a) == file_identity(b); }

void require_distinct_files(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  struct Seen {
    const NamedPath* path;
    bool input;
  };
  std::unordered_map<std::string, Seen> seen;  // identity -> the first input or output of it
  for (const NamedPath& in : inputs) {
    if (!in.path.empty()) seen.emplace(file_identity(in.path), Seen{&in, true});
  }
  for (const NamedPath& out : outputs) {
    if (out.path.empty()) continue;
    const auto [it, fresh] = seen.emplace(file_identity(out.path), Seen{&out, false});
    if (fresh) continue;
    const NamedPath& other = *it->second.path;
    if (it->second.input) {
      throw Error(out.what + " '" + out.path + "' is the input " + other.what + " '" + other.path +
                  "': refusing to overwrite an input (write to another file)");
    }
    throw Error(out.what + " '" + out.path + "' and " + other.what + " '" + other.path +
                "' are the same file: give each output its own file");
  }
}

}  // namespace chiaro
