// chiaro animate — the softened light mask of a pattern moving in a breeze, as frames
// (and optionally an H.264 video), frame-range safe for render farms (docs/algorithms.md §3).
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <memory>
#include <sstream>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/frames.h"
#include "chiaro/core/guide.h"
#include "chiaro/motion/animation.h"
#include "chiaro/motion/video.h"
#include "chiaro/motion/breeze.h"
#include "chiaro/pattern/assembly.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/soften/soften.h"
#include "cli_common.h"
#include "commands.h"
#include "interrupt.h"
#include "progress.h"

namespace chiaro::cli {

namespace {

struct AnimateOptions {
  std::string pattern, config, scene, frames, output, video, trajectories, excitations, log, size, path_for_tests;
  double fps = 0;
  int threads = 0, mask_depth = 8;
  bool overwrite = false, quiet = false, frames_given = false;
};

std::string csv_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

int animate(const AnimateOptions& o) {
  if (o.output.empty()) throw Error("-o 'out/mask.####.png' is required");
  check_frame_template(o.output);
  require_image_extension(frame_path(o.output, 0), "-o");
  if (!o.video.empty()) require_video_path(o.video, "--video");
  for (const std::string* p : {&o.video, &o.trajectories, &o.excitations, &o.log}) {
    if (!p->empty()) require_writable(*p);
  }
  if (!o.video.empty() && !program_on_path("ffmpeg", o.path_for_tests)) {
    throw Error("--video needs the ffmpeg command (Debian package ffmpeg); it was not found on PATH");
  }
  MotionParams motion;
  const ProjectConfig config = open_project_config(o.config);
  Pattern pattern = load_pattern(o.pattern);
  SoftenSetupInputs setup = config.soften_inputs();
  // The scene is the source of the sun's angular diameter and the mask plane's width, unless
  // the pattern records its own plane (a shot fit's).
  setup.scene_file = o.scene;
  setup.recorded_view = &pattern.view;
  setup.recorded_file = o.pattern;
  const SoftenParams soften = soften_setup(setup);
  if (config.given()) read_motion_params(*config.table(), config.file, motion);
  if (o.fps > 0) {  // checked by its flag: finite, in (0, 1000]
    motion.fps = o.fps;
    motion.validate();
  }
  const auto [w, h] = size_or(o.size, pattern.params.width, pattern.params.height, PatternParams::kMaxSize);
  const int last = motion.shot_length();
  const std::vector<int> frames = parse_frame_spec(o.frames_given ? o.frames : "1-" + std::to_string(last), 1, last, "--frames");

  // Every input is checked and no output is an input before anything is created; a folder
  // at a frame's path is an error (it is no finished frame).
  std::vector<NamedPath> inputs{{"the pattern", o.pattern}, {"--config", o.config}, {"--scene", o.scene}};
  if (!o.log.empty() && pattern.guide.source != kBuiltinGuide) inputs.push_back({"the guide", pattern.guide.source});
  std::vector<NamedPath> outputs{{"--video", o.video}, {"--trajectories", o.trajectories},
                                 {"--excitations", o.excitations}, {"--log", o.log}};
  for (int f : frames) {
    const std::string path = frame_path(o.output, f);
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
      throw Error("-o: the path of frame " + std::to_string(f) + ", '" + path + "', is a folder, not a frame file");
    }
    outputs.push_back({"-o", path});
  }
  require_distinct_files(inputs, outputs);
  const auto folder = std::filesystem::path(frame_path(o.output, 0)).parent_path();
  if (!folder.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);  // frames go into a folder of their own
  }
  require_writable(frame_path(o.output, 0));
  {  // the temporaries a task killed mid-frame left over this range (docs/farm.md)
    std::vector<std::string> paths;
    for (int f : frames) paths.push_back(frame_path(o.output, f));
    remove_stale_temporaries(paths);
  }

  ExecutionContext context(o.threads, ProcessThreads::Limit);
  PatternAnimation animation(pattern, motion, soften, w, h, context);
  const std::vector<ShapeInstance>& base = animation.base();
  // The guide, for the z of every frame (the seed notes animation loses detail).
  Image guide;
  if (!o.log.empty()) {
    // The log's z is optional: a guide file that is gone is a warning here (the CLI's
    // choice); resolve_guide itself refuses a missing file.
    if (pattern.guide.source != kBuiltinGuide && !std::filesystem::exists(pattern.guide.source)) {
      std::fprintf(stderr, "warning: guide '%s' not found: the log has no z\n", pattern.guide.source.c_str());
    } else {
      guide = resolve_guide(pattern.guide.source, w, h).image;
    }
  }
  std::unique_ptr<VideoEncoder> video;
  if (!o.video.empty()) video = std::make_unique<VideoEncoder>(o.video, w, h, soften.colour() ? 3 : 1, motion.fps);

  std::string traj = "frame", exc = "frame", log = "frame,z\n";
  for (std::size_t i = 0; i < base.size(); ++i) {
    for (const char* k : {"x", "y", "rot_x", "rot_y", "rot_z"}) traj += ",inst" + std::to_string(i) + "_" + k;
  }
  for (const std::string& n : animation.signal_names()) exc += "," + n;
  traj += "\n";
  exc += "\n";

  install_interrupt_handlers();
  Progress progress("animate", long(frames.size()), o.quiet);
  long done = 0, skipped = 0;
  bool exists = false;  // of the frame being made: with_mask is called before on_frame
  const auto with_mask = [&](int f) {
    exists = std::filesystem::exists(frame_path(o.output, f));
    return !exists || o.overwrite || video != nullptr;
  };
  // A frame's file is written (atomically, as before) on a second thread while the next
  // frame renders; its error, if any, surfaces at the next frame or at the end.
  std::future<void> writing;
  const auto wait_writing = [&] {
    if (writing.valid()) writing.get();
  };
  const auto on_frame = [&](AnimationFrame& frame) {
    const int f = frame.number;
    const std::vector<ShapeInstance>& now = frame.instances;
    if (!frame.mask.empty()) {
      if (video) video->frame(frame.mask);
      if (!exists || o.overwrite) {
        wait_writing();
        writing = std::async(std::launch::async, [path = frame_path(o.output, f), mask = std::move(frame.mask),
                                                  depth = o.mask_depth] { write_mask_image(path, mask, depth); });
      }
    }
    if (exists && !o.overwrite) ++skipped;
    if (!o.trajectories.empty()) {
      traj += std::to_string(f);
      for (const ShapeInstance& s : now) {
        for (double v : {s.x, s.y, s.rot_x, s.rot_y, s.rot_z}) traj += "," + csv_number(v);
      }
      traj += "\n";
    }
    if (!o.excitations.empty()) {
      exc += std::to_string(f);
      for (float v : frame.excitations) exc += "," + csv_number(v);
      exc += "\n";
    }
    if (!guide.empty()) {
      const Image sharp = render_mask(pattern.shapes, now, PlaneFrame{w, h, pattern.params.shape_size, pattern.params.wrap});
      double z = 0;
      for (std::size_t i = 0; i < sharp.pixels.size(); ++i) z += std::abs(guide.pixels[i] - sharp.pixels[i]);
      log += std::to_string(f) + "," + csv_number(z / double(sharp.pixels.size())) + "\n";
    }
    ++done;
    progress.update(done, "frame " + std::to_string(f));
  };
  // Ctrl-C stops between frames: every frame written is complete.
  const bool interrupted = animate_frames(animation, frames, on_frame, with_mask, interrupt_job()) < frames.size();
  wait_writing();  // the last frame's file: complete before the run reports or commits
  progress.finish("(" + std::to_string(done) + " frames, " + std::to_string(skipped) + " existing skipped)");
  // The CSVs of the run are written together (with the video, when it completes).
  FileSet files;
  if (!o.trajectories.empty()) files.stage_text(o.trajectories, traj);
  if (!o.excitations.empty()) files.stage_text(o.excitations, exc);
  if (!o.log.empty()) files.stage_text(o.log, log);
  if (interrupted) {
    files.commit();
    std::fprintf(stderr, "animate: interrupted; %ld complete frames written\n", done);
    return kInterrupted;  // the video's temporary file is removed, no partial video
  }
  if (video) video->finish();
  files.commit();
  return kOk;
}

}  // namespace

std::function<int()> register_animate(CLI::App& app) {
  auto o = std::make_shared<AnimateOptions>();
  CLI::App* cmd = app.add_subcommand("animate", "Animate a pattern in a breeze and write the soft mask of every frame");
  cmd->footer(
      "Settings: [motion] and [soften] in --config (see docs/parameters.md). Frames are numbered 1..length;\n"
      "frame f is the same bytes whichever range a run renders, so a farm can split a shot (docs/farm.md).\n"
      "Existing frames are skipped unless --overwrite. Exit codes: 0 ok, 2 bad arguments, 3 I/O error, 130 interrupted.");
  add_pattern_argument(cmd, o->pattern);
  cmd->add_option("--config", o->config, "TOML file with [motion] and [soften]")->type_name("FILE.toml");
  add_scene_setup_option(cmd, o->scene);
  cmd->add_option("--frames", o->frames, "Frames to write, e.g. 1-240, 1-240x2,300 (default: the whole shot)")->type_name("SPEC");
  cmd->add_option("--fps", o->fps, "Frames per second, in (0, 1000] (default: motion.fps)")
      ->type_name("K")
      ->check(finite_range(0, 1000, true));
  cmd->add_option("--size", o->size, "Mask size (default: the pattern's size)")->type_name("WxH");
  cmd->add_option("-o,--output", o->output, "Frame files: a template with #### or %04d, .png/.exr/.tif")->type_name("'mask.####.png'");
  cmd->add_option("--video", o->video, "Also encode an H.264 MP4 of the frames (needs ffmpeg)")->type_name("OUT.mp4");
  cmd->add_option("--trajectories", o->trajectories, "CSV of every instance's x, y, rot_x, rot_y, rot_z per frame")->type_name("FILE.csv");
  cmd->add_option("--excitations", o->excitations, "CSV of the raw excitation signals per frame")->type_name("FILE.csv");
  cmd->add_option("--log", o->log, "CSV of each frame's z against the pattern's guide")->type_name("FILE.csv");
  add_mask_depth_option(cmd, o->mask_depth);
  add_threads_option(cmd, o->threads, "Threads, 0 to 256; 0 = all cores (the result does not depend on it)");
  cmd->add_flag("--overwrite", o->overwrite, "Write frames that exist already");
  cmd->add_option("--path-for-tests", o->path_for_tests, "")->group("");  // hidden: where to look for ffmpeg
  cmd->add_flag("-q,--quiet", o->quiet, "No progress output");
  return command_action(cmd, [cmd, o] {
    o->frames_given = given(cmd, "--frames");
    return animate(*o);
  });
}

}  // namespace chiaro::cli
