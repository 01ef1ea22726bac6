// chiaro motion — the ffmpeg video encoder (video.h).
#include "chiaro/motion/video.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"

extern char** environ;

namespace chiaro {

bool program_on_path(const std::string& program, const std::string& path_list) {
  if (program.find('/') != std::string::npos) return ::access(program.c_str(), X_OK) == 0;
  const char* env = std::getenv("PATH");
  std::stringstream ss(path_list.empty() ? (env ? env : "") : path_list);
  for (std::string dir; std::getline(ss, dir, ':');) {
    if (!dir.empty() && ::access((std::filesystem::path(dir) / program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

void require_video_path(const std::string& path, const std::string& what) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".mp4") {
    throw Error(what + " '" + path + "': the name must end in .mp4 (chiaro writes an H.264 MP4 video)",
                ErrorKind::Input);
  }
}

namespace {

/// Blocks SIGPIPE on this thread while alive; on destruction discards a SIGPIPE that became
/// pending meanwhile (one our write caused) and restores the thread's mask.
class SigpipeGuard {
 public:
  SigpipeGuard() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    sigset_t pending;
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_, &old_);
  }
  ~SigpipeGuard() {
    if (!was_pending_) {
      sigset_t pending;
      sigpending(&pending);
      if (sigismember(&pending, SIGPIPE) == 1) {
        const timespec zero{0, 0};
        sigtimedwait(&pipe_, nullptr, &zero);
      }
    }
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }

 private:
  sigset_t pipe_, old_;
  bool was_pending_ = false;
};

}  // namespace

VideoEncoder::VideoEncoder(const std::string& path, int width, int height, int channels, double fps,
                           const std::string& ffmpeg)
    : path_(path), tmp_(temporary_path_for(path)), width_(width), height_(height), channels_(channels) {
  if (width < 1 || height < 1 || (channels != 1 && channels != 3) || !(fps > 0) || !std::isfinite(fps)) {
    throw Error("video '" + path + "': frames must be at least 1x1 with 1 or 3 channels at fps > 0", ErrorKind::Input);
  }
  require_video_path(path);
  require_output_replaceable(path);
  char size[32], rate[32];
  std::snprintf(size, sizeof size, "%dx%d", width, height);
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  std::vector<std::string> args = {ffmpeg, "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt",
                                   channels == 3 ? "rgb24" : "gray", "-s", size, "-r", rate, "-i", "-",
                                   "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt",
                                   "yuv420p", "-f", "mp4", tmp_};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Error("video '" + path + "': cannot make a pipe to ffmpeg", ErrorKind::Io);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], 0);  // dup2 clears close-on-exec on stdin
  const int rc = posix_spawnp(&child_, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (rc != 0) {
    ::close(fds[1]);
    child_ = -1;
    throw Error("video '" + path + "': cannot start " + ffmpeg + ": " + std::strerror(rc), ErrorKind::Io);
  }
  fd_ = fds[1];
}

void VideoEncoder::stop_child() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (child_ > 0) {
    int status = 0;
    while (::waitpid(child_, &status, 0) < 0 && errno == EINTR) {
    }
  }
  child_ = -1;
}

VideoEncoder::~VideoEncoder() {
  if (!done_ && child_ > 0) ::kill(child_, SIGTERM);
  stop_child();
  if (!done_) {
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void VideoEncoder::frame(const Image& img) {
  if (img.width != width_ || img.height != height_ || img.channels != channels_) {
    throw Error("video '" + path_ + "': a frame is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                    " with " + std::to_string(img.channels) + " channel(s), not the video's " +
                    std::to_string(width_) + "x" + std::to_string(height_) + " with " + std::to_string(channels_),
                ErrorKind::Input);
  }
  if (fd_ < 0) throw Error("video '" + path_ + "': the video is finished", ErrorKind::Input);
  bytes_.resize(img.pixels.size());
  for (std::size_t i = 0; i < bytes_.size(); ++i) {
    bytes_[i] = static_cast<unsigned char>(std::lround(std::clamp(img.pixels[i], 0.0f, 1.0f) * 255.0f));
  }
  SigpipeGuard guard;
  std::size_t done = 0;
  while (done < bytes_.size()) {
    const ssize_t n = ::write(fd_, bytes_.data() + done, bytes_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw Error("video '" + path_ + "': ffmpeg stopped accepting frames", ErrorKind::Io);
    done += std::size_t(n);
  }
}

void VideoEncoder::finish() {
  ::close(fd_);
  fd_ = -1;
  int status = 0;
  while (::waitpid(child_, &status, 0) < 0 && errno == EINTR) {
  }
  child_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw Error("video '" + path_ + "': ffmpeg failed (status " + std::to_string(status) + ")", ErrorKind::Io);
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) throw Error("cannot write '" + path_ + "'", ErrorKind::Io);
  done_ = true;
}

}  // namespace chiaro
