// chiaro — render-farm helpers (docs/farm.md): a shot file, its frames split into chunks,
// the Slurm batch scripts that run the chunks and encode the video, and the reading of a
// shot's state (the queue, the frame files, the task logs). Pure functions over text and
// files: nothing here runs a program, submits a job or talks to a scheduler (the CLI's
// `chiaro farm` does, through sbatch and squeue). Every function is thread-safe.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace chiaro::farm {

/// A SHOT.toml: which chiaro command renders the shot's frames, its inputs and outputs,
/// the frames, and the resources of one array task. Relative paths in the file are taken
/// relative to `dir` (the shot file's folder, where the tasks run).
struct Shot {
  std::string file;       ///< the shot file as given
  std::string dir;        ///< its folder, absolute: the tasks' working folder
  std::string name;       ///< shot.name: the job names are "<name>-frames" and "<name>-video"
  std::string command;    ///< shot.command: "animate" or "render"
  std::string chiaro;     ///< shot.chiaro: the program the tasks run ("" = "chiaro" on PATH)
  std::string frames;     ///< shot.frames: a frame spec (core/frames.h), e.g. "1-240"
  int chunk = 10;         ///< shot.chunk: frames per array task
  // [animate] / [render]
  std::string pattern, config, scene, mask, output, size;
  std::vector<std::string> args;  ///< extra arguments, passed as given
  // [video]
  std::string video;      ///< video.output ("" = no video job)
  double fps = 30;        ///< video.fps
  // [resources]
  int cpus = 2;           ///< resources.cpus: --cpus-per-task and the tasks' --threads
  std::string mem, time, partition;  ///< sbatch --mem / --time / --partition ("" = the cluster's)
  int retries = 2;        ///< resources.retries: how often a task retries after exit 3
  int retry_delay = 10;   ///< resources.retry_delay: seconds before retry n, times n
  std::string logs = "logs";  ///< resources.logs: the task logs' folder (relative to dir)
};

/// The longest shot.name: the script files are "<name>-frames.sbatch" in a folder, whose
/// temporary names add some 40 characters, within a file name's 255.
inline constexpr std::size_t kMaxShotName = 128;

/// Reads SHOT.toml; throws chiaro::Error naming file:line:key (unknown keys are errors;
/// so are an empty path, a name longer than kMaxShotName, and a video.output that is the
/// shot file, one of its inputs or a frame template).
Shot read_shot(const std::string& path);

/// Throws chiaro::Error (Input) naming the key unless every input file of the shot
/// (pattern, config, scene; relative to shot.dir) is an existing regular file: a shot
/// whose every task would fail is refused before its scripts are written.
void check_shot_inputs(const Shot& shot);

/// The frames of the shot (its spec within [0, kMaxFrameNumber]), sorted.
std::vector<int> shot_frames(const Shot& shot);

/// Consecutive chunks of at most `chunk` frames of `frames` (sorted), in order.
std::vector<std::vector<int>> split_chunks(const std::vector<int>& frames, int chunk);

/// The shortest spec ("1-40", "1-9x2,12") that parse_frame_spec reads back as `frames`.
std::string frame_spec(const std::vector<int>& frames);

/// A word quoted for bash (single quotes; "'" as '\''); plain words are left as they are.
std::string shell_quote(const std::string& word);

/// `tmpl` with its frame marker ("####", "%04d") as printf's "%0Nd", for ffmpeg.
std::string ffmpeg_pattern(const std::string& tmpl);

/// The array job's script: task i renders chunk i (`chunks` from split_chunks), retrying
/// after exit 3 (an I/O error) up to shot.retries times; any other failure ends the task
/// with its code (2: bad input, never retried). Retry n waits n * shot.retry_delay seconds. Logs go to <logs>/<name>-frames_<job>_<task>.log.
std::string frames_script(const Shot& shot, const std::vector<std::vector<int>>& chunks);

/// The video job's script (ffmpeg over the frame files into shot.video, written through a
/// temporary file). The caller submits it with --dependency=afterok:<array job>
/// --kill-on-invalid-dep=yes: a failed task cancels it instead of leaving it waiting.
/// Throws chiaro::Error when the shot has no video or its frames are not consecutive.
std::string video_script(const Shot& shot);

/// One line of `squeue -h -o '%i|%j|%T|%r'`.
struct QueueEntry {
  std::string id;      ///< "123_4", "123_[5-9]" (pending tasks), "124"
  std::string name, state, reason;
};
/// Parses squeue's lines; lines that are not four '|'-separated fields are skipped.
std::vector<QueueEntry> parse_squeue(const std::string& text);

/// What a task's log says: the frames script prints "chiaro-farm: exit N" after each try.
struct TaskLog {
  int tries = 0;       ///< "chiaro-farm: exit" lines
  int last_exit = -1;  ///< the code of the last one (-1: none yet)
};
TaskLog parse_task_log(const std::string& text);

/// A chunk's state, from the queue, its frames and its logs.
struct TaskStatus {
  int task = 0;
  std::string frames;       ///< its frame spec
  int existing = 0, total = 0;
  std::string state;        ///< "done", "running", "pending", "failed (exit N)", "incomplete", "not started"
};

/// The state of every chunk of `shot`: the queue entries of its "<name>-frames" job
/// (the newest job id when there are several), the frame files on disk, and the logs in
/// <dir>/<logs> of that job (or of the newest job with logs when none is queued).
std::vector<TaskStatus> shot_status(const Shot& shot, const std::vector<QueueEntry>& queue);

/// The report `chiaro farm status` prints.
std::string format_status(const Shot& shot, const std::vector<TaskStatus>& tasks,
                          const std::vector<QueueEntry>& queue);

}  // namespace chiaro::farm
