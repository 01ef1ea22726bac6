// chiaro CLI — shared plumbing: exit codes, size parsing, flag checks, the render memory
// budget, the error boundary.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace chiaro::cli {

/// Exit codes, the same for every command.
enum ExitCode : int {
  kOk = 0,
  kFailure = 1,      ///< internal error
  kBadInput = 2,     ///< bad argument, parameter or input file
  kIoError = 3,      ///< reading or writing failed on a valid path
  kInterrupted = 130 ///< Ctrl-C / SIGTERM; complete outputs were written
};

struct Size {
  int width = 0, height = 0;
};

/// Parses "WxH" (both in [1, max]); throws chiaro::Error naming `option`.
Size parse_size(const std::string& text, const std::string& option, int max);

/// parse_size(text) when `text` is given, else {width, height}.
Size size_or(const std::string& text, int width, int height, int max);

/// Seconds since this process started (exec included: /proc/self/stat's start time against
/// CLOCK_BOOTTIME, 10-ms ticks; where that cannot be read, since the program's static
/// initialisation).
double process_seconds();

/// Runs `body` and turns exceptions into "error: ..." on stderr and an exit code.
int guarded(const std::function<int()>& body);

/// A CLI11 formatter that shows every option's default.
void configure_app(CLI::App& app);

/// Refuses an empty value ("--size ''", "--mask=") for every option that takes a value, of
/// `app` and of all its subcommands, positionals included: "error: --size: an empty value
/// is not allowed (give a value or leave the flag out)", exit 2. Call once, after every
/// command registered its options; an empty value never silently becomes the default.
void refuse_empty_values(CLI::App& app);

// Flag checks, run by CLI11 on a flag's text before it is converted: a failure is the one
// line "error: --flag: 'text' is out of range [lo, hi]", exit 2. Unlike CLI::Range they
// refuse NaN and the infinities.

/// A finite number in [lo, hi] ((lo, hi] when `lo_open`).
CLI::Validator finite_range(double lo, double hi, bool lo_open = false);
/// An integer in [lo, hi].
CLI::Validator int_range(long lo, long hi);
/// A seed: a non-negative 64-bit integer (digits only, at most 2^64 - 1).
CLI::Validator seed_check();

/// A command's action (commands.h): -1 when `cmd` is not the subcommand given, else run().
std::function<int()> command_action(const CLI::App* cmd, std::function<int()> run);

/// Whether the option `name` ("--spp") of `cmd` was given on the command line.
bool given(const CLI::App* cmd, const std::string& name);

/// The positional SCENE.toml of the scene commands (render, lightview, shot, shade, paint);
/// left empty: the built-in scene.
CLI::Option* add_scene_argument(CLI::App* cmd, std::string& scene);
/// --camera NAME; left empty: render.camera, else the first (camera_of).
CLI::Option* add_camera_option(CLI::App* cmd, std::string& camera);
/// --spp N in [1, render::kMaxSpp]; its default is the scene's render.spp (given(cmd, "--spp")).
CLI::Option* add_spp_option(CLI::App* cmd, int& spp);

/// --threads T in [0, ThreadPool::kMaxThreads]; 0 = all cores (at most kMaxThreads).
CLI::Option* add_threads_option(CLI::App* cmd, int& threads, const std::string& help);

/// The memory budget of render, lightview and shade (docs/scene.md, "Render limits").
constexpr double kDefaultMaxMemoryGb = 8.0;
constexpr double kMaxMaxMemoryGb = 1000000.0;
/// --max-memory GB, in (0, kMaxMaxMemoryGb], default kDefaultMaxMemoryGb (render's help).
/// `help` empty: render's; `default_gb` nullopt: no default (`gb` keeps its value, e.g. 0
/// for "the machine's available memory", which the range would refuse as a value).
CLI::Option* add_max_memory_option(CLI::App* cmd, double& gb, const std::string& help = "",
                                   std::optional<double> default_gb = kDefaultMaxMemoryGb);

/// What one render allocates for its image buffers (render_buffer_bytes).
struct RenderBuffers {
  int width = 0, height = 0, spp = 1;
  int threads = 0;           ///< worker threads as given (0 = all cores)
  bool srgb_output = false;  ///< PNG/TIFF: the sRGB beauty is made before writing
  bool id_mask = false;      ///< render --id-mask
};

/// The estimated bytes of one render's buffers (not the scene's meshes, BVH or textures,
/// which do not grow with the image).
std::uint64_t render_buffer_bytes(const RenderBuffers& b);

/// Throws chiaro::Error naming the size, the estimate and --max-memory when the buffers
/// would exceed `max_gb` GiB.
void check_render_memory(const RenderBuffers& b, double max_gb);

}  // namespace chiaro::cli
