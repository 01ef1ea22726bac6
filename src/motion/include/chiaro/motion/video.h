// chiaro motion — an H.264 MP4 of mask frames, encoded by the ffmpeg program (Debian's ffmpeg
// package): what `chiaro animate --video` and the studio's video export write.
//
// The encoder starts one ffmpeg child process (posix_spawn; no shell) that reads raw 8-bit
// frames from a pipe and writes the MP4 to a temporary file next to `path`; finish() waits for
// it and renames the file into place, so a video is complete or absent. Destroyed unfinished
// (an error, a cancellation), it stops ffmpeg and removes the temporary file.
//
// Process-wide state is left alone: no signal handler is installed. A dead ffmpeg would
// raise SIGPIPE on a write; the encoder blocks SIGPIPE on the calling thread for the duration
// of each write and discards one it caused, so the write fails with EPIPE (an Error) instead.
// The pipe's write end is close-on-exec, so other children of the host do not inherit it.
// One thread at a time per encoder.
#pragma once

#include <string>
#include <sys/types.h>
#include <vector>

#include "chiaro/core/image.h"

namespace chiaro {

/// Whether `program` is an executable file in one of the folders of `path_list` (a PATH-style
/// list; empty = the PATH environment variable).
bool program_on_path(const std::string& program, const std::string& path_list = "");

/// Throws chiaro::Error (Input) naming `path` unless its extension is .mp4 (any case): the
/// encoder writes an MP4 container, and a file's name should say what it holds.
void require_video_path(const std::string& path, const std::string& what = "video");

class VideoEncoder {
 public:
  /// Frames are width x height with 1 (grey) or 3 (RGB) channels, values in [0, 1] (clamped;
  /// 8-bit like the PNG frames); odd sizes are padded to even ones (H.264 needs them).
  /// `ffmpeg`: the program to run (a name looked up on PATH, or a path). Throws chiaro::Error
  /// (Io) when it cannot be started, (Input) when `path` does not end in .mp4
  /// (require_video_path) or exists and is not a regular file (require_output_replaceable).
  VideoEncoder(const std::string& path, int width, int height, int channels, double fps,
               const std::string& ffmpeg = "ffmpeg");
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  /// Appends a frame (its size and channels must be the encoder's). Throws chiaro::Error (Io)
  /// naming the video when ffmpeg stopped accepting frames.
  void frame(const Image& image);
  /// Ends the stream, waits for ffmpeg and moves the video into place. Throws chiaro::Error
  /// (Io) when ffmpeg failed.
  void finish();

 private:
  void stop_child();

  std::string path_, tmp_;
  int width_, height_, channels_;
  int fd_ = -1;
  pid_t child_ = -1;
  std::vector<unsigned char> bytes_;
  bool done_ = false;
};

}  // namespace chiaro
