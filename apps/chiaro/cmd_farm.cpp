// chiaro farm — a thin helper for render farms, not a scheduler (docs/farm.md):
// `farm slurm SHOT.toml` writes the Slurm scripts of a shot (a job array of frame chunks and
// a video job behind it) and, with --submit, submits them through sbatch; `farm status
// SHOT.toml` reads squeue, the frame files and the task logs. The logic is chiaro_farm's.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/farm/farm.h"
#include "chiaro/motion/video.h"
#include "cli_common.h"
#include "commands.h"

namespace chiaro::cli {

namespace {

namespace fs = std::filesystem;

struct FarmOptions {
  std::string shot, out_dir;
  int chunk = 0;
  bool submit = false;
};

// Runs a shell command line, returning its stdout; throws chiaro::Error (Io) on failure.
std::string run_command(const std::string& line, const std::string& what) {
  FILE* pipe = ::popen(line.c_str(), "r");
  if (!pipe) throw Error("cannot run " + what, ErrorKind::Io);
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  const int status = ::pclose(pipe);
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw Error(what + " failed (`" + line + "`); its message is above", ErrorKind::Io);
  }
  return out;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s.substr(0, s.find(';'));  // --parsable: "id" or "id;cluster"
}

int farm_slurm(const FarmOptions& o) {
  farm::Shot shot = farm::read_shot(o.shot);
  if (o.chunk > 0) shot.chunk = o.chunk;
  if (shot.chiaro.empty()) {  // the tasks run this very chiaro
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) shot.chiaro = self.string();
  }
  const auto chunks = farm::split_chunks(farm::shot_frames(shot), shot.chunk);
  const std::string frames_text = farm::frames_script(shot, chunks);
  const std::string video_text = shot.video.empty() ? std::string() : farm::video_script(shot);
  if (o.submit && !program_on_path("sbatch")) throw Error("--submit needs sbatch (Slurm) on PATH; it was not found");

  farm::check_shot_inputs(shot);
  const fs::path dir = o.out_dir.empty() ? fs::path(shot.dir) / "slurm" : fs::path(o.out_dir);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw Error(std::string(o.out_dir.empty() ? "the scripts' folder" : "-o") + " '" + dir.string() +
                "' is not a folder (it names an existing file)");
  }
  const std::string frames_file = (dir / (shot.name + "-frames.sbatch")).string();
  const std::string video_file = (dir / (shot.name + "-video.sbatch")).string();
  std::vector<NamedPath> inputs{{"the shot file", o.shot}};
  for (const std::string* p : {&shot.pattern, &shot.config, &shot.scene}) {
    if (!p->empty()) inputs.push_back({"the shot's input", fs::path(*p).is_absolute() ? *p : (fs::path(shot.dir) / *p).string()});
  }
  std::vector<NamedPath> outputs{{"the frames script", frames_file}};
  if (!video_text.empty()) outputs.push_back({"the video script", video_file});
  require_distinct_files(inputs, outputs);
  for (const NamedPath& out : outputs) require_output_replaceable(out.path);
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw Error("cannot create the scripts' folder '" + dir.string() + "'", ErrorKind::Io);
  fs::create_directories(fs::path(shot.dir) / shot.logs, ec);  // sbatch does not create its log folder
  FileSet files;
  files.stage_text(frames_file, frames_text);
  if (!video_text.empty()) files.stage_text(video_file, video_text);
  files.commit();
  std::printf("wrote %s (%zu tasks of up to %d frames)\n", frames_file.c_str(), chunks.size(), shot.chunk);
  if (!video_text.empty()) std::printf("wrote %s\n", video_file.c_str());
  const std::string dep = " --kill-on-invalid-dep=yes ";
  if (!o.submit) {
    std::printf("submit: JOB=$(sbatch --parsable %s)", farm::shell_quote(frames_file).c_str());
    if (!video_text.empty()) {
      std::printf(" && sbatch --dependency=afterok:$JOB%s%s", dep.c_str(), farm::shell_quote(video_file).c_str());
    }
    std::printf("\n");
    return kOk;
  }
  const std::string job = trimmed(run_command("sbatch --parsable " + farm::shell_quote(frames_file), "sbatch"));
  std::printf("submitted frames job %s (%s-frames)\n", job.c_str(), shot.name.c_str());
  if (!video_text.empty()) {
    const std::string video_job = trimmed(run_command(
        "sbatch --parsable --dependency=afterok:" + job + dep + farm::shell_quote(video_file), "sbatch"));
    std::printf("submitted video job %s (%s-video, after frames job %s)\n", video_job.c_str(), shot.name.c_str(),
                job.c_str());
  }
  std::fflush(stdout);
  return kOk;
}

int farm_status(const FarmOptions& o) {
  const farm::Shot shot = farm::read_shot(o.shot);
  std::vector<farm::QueueEntry> queue;
  if (program_on_path("squeue")) {
    try {
      queue = farm::parse_squeue(run_command("squeue -h -o '%i|%j|%T|%r'", "squeue"));
    } catch (const Error& e) {
      std::fprintf(stderr, "warning: %s: the queue is not shown\n", e.what());
    }
  } else {
    std::fprintf(stderr, "warning: squeue not found: the queue is not shown\n");
  }
  std::fputs(farm::format_status(shot, farm::shot_status(shot, queue), queue).c_str(), stdout);
  return kOk;
}

}  // namespace

std::function<int()> register_farm(CLI::App& app) {
  auto o = std::make_shared<FarmOptions>();
  CLI::App* cmd = app.add_subcommand("farm", "Render a shot on a farm: write and submit Slurm job arrays, show their state");
  cmd->require_subcommand(1);
  cmd->footer("SHOT.toml names the command, its inputs and outputs, the frames and the resources (docs/farm.md).");
  CLI::App* slurm = cmd->add_subcommand("slurm", "Write the shot's Slurm scripts (a job array of frame chunks, a video job after it)");
  slurm->add_option("shot", o->shot, "Shot file")->required()->type_name("SHOT.toml");
  slurm->add_option("--chunk", o->chunk, "Frames per array task (default: shot.chunk)")->check(int_range(1, 1000000));
  slurm->add_flag("--submit", o->submit, "Submit them through sbatch (the video job with --dependency=afterok)");
  slurm->add_option("-o,--output", o->out_dir, "Folder of the scripts (default: slurm/ next to the shot file)")->type_name("DIR");
  CLI::App* status = cmd->add_subcommand("status", "Which frames exist, which tasks run, wait or failed (squeue, frames, logs)");
  status->add_option("shot", o->shot, "Shot file")->required()->type_name("SHOT.toml");
  return command_action(cmd, [slurm, status, o] {
    if (slurm->parsed()) return farm_slurm(*o);
    if (status->parsed()) return farm_status(*o);
    return int(kBadInput);
  });
}

}  // namespace chiaro::cli
