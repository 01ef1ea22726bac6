#include "cli_common.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <fstream>
#include <sstream>
#include <string>

#include "chiaro/core/error.h"
#include "chiaro/core/thread_pool.h"
#include "chiaro/render/renderer.h"

namespace chiaro::cli {

namespace {

// Parses the decimal digits of text[pos...] up to a non-digit; -1 if none or too long.
int parse_digits(const std::string& text, std::size_t& pos) {
  const std::size_t start = pos;
  long value = 0;
  while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9' && pos - start < 7) {
    value = value * 10 + (text[pos++] - '0');
  }
  return pos == start || (pos < text.size() && text[pos] >= '0' && text[pos] <= '9') ? -1 : int(value);
}

// What one sample of a row costs each worker thread in Renderer::render: the primary ray
// and hit (RTCRayHit, 80 bytes), the shadow ray (RTCRay, 48), the shaded sample (84, with
// its mask position for gobo_uv), its point on the sun's disk (8); rounded up.
constexpr std::uint64_t kBytesPerRowSample = 224;

std::string gb_text(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f GB", bytes / double(1ull << 30));
  return buf;
}

// When static initialisation ran: process_seconds()'s fallback.
const std::chrono::steady_clock::time_point g_initialised = std::chrono::steady_clock::now();

// The process's start in seconds after boot (CLOCK_BOOTTIME), or a negative value.
double process_start_boottime() {
  std::ifstream stat("/proc/self/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  // Field 2 (the name) is in parentheses and may hold spaces: count from the last ')'.
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream in(text.substr(close + 1));
  std::string field;
  // Fields 3.. follow; the start time is field 22.
  for (int i = 3; i < 22 && in >> field; ++i) {
  }
  unsigned long long ticks = 0;
  const long hz = ::sysconf(_SC_CLK_TCK);
  if (!(in >> ticks) || hz <= 0) return -1;
  return double(ticks) / double(hz);
}

}  // namespace

double process_seconds() {
  static const double start = process_start_boottime();
  timespec now{};
  if (start >= 0 && ::clock_gettime(CLOCK_BOOTTIME, &now) == 0) {
    const double s = double(now.tv_sec) + double(now.tv_nsec) * 1e-9 - start;
    if (s >= 0) return s;
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - g_initialised).count();
}

Size parse_size(const std::string& text, const std::string& option, int max) {
  std::size_t pos = 0;
  const int w = parse_digits(text, pos);
  const bool has_x = pos < text.size() && (text[pos] == 'x' || text[pos] == 'X');
  if (has_x) ++pos;
  const int h = has_x ? parse_digits(text, pos) : -1;
  if (w < 0 || h < 0 || pos != text.size()) {
    throw Error(option + " '" + text + "': expected WIDTHxHEIGHT, e.g. 512x512");
  }
  if (w < 1 || h < 1 || w > max || h > max) {
    throw Error(option + " '" + text + "': width and height must be in [1, " + std::to_string(max) + "]");
  }
  return {w, h};
}

Size size_or(const std::string& text, int width, int height, int max) {
  return text.empty() ? Size{width, height} : parse_size(text, "--size", max);
}

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    switch (e.kind()) {
      case ErrorKind::Input: return kBadInput;
      case ErrorKind::Io: return kIoError;
      case ErrorKind::Interrupted: return kInterrupted;
    }
    return kBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory\n");
    return kFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kFailure;
  }
}

void configure_app(CLI::App& app) {
  app.option_defaults()->always_capture_default();
  auto fmt = std::make_shared<CLI::Formatter>();
  fmt->column_width(34);
  app.formatter(fmt);
}

void refuse_empty_values(CLI::App& app) {
  const CLI::Validator non_empty(
      [](std::string& text) -> std::string {
        return text.empty() ? "an empty value is not allowed (give a value or leave the flag out)" : std::string();
      },
      "");
  for (CLI::Option* opt : app.get_options()) {
    // Flags take no value (their expected count is 0); every other option, positionals too.
    if (opt->get_expected_min() > 0) opt->check(non_empty);
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) refuse_empty_values(*sub);
}

CLI::Validator finite_range(double lo, double hi, bool lo_open) {
  const std::string range = std::string(lo_open ? "(" : "[") + to_text(lo) + ", " + to_text(hi) + "]";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const char* begin = text.c_str();
        char* end = nullptr;
        const double v = std::strtod(begin, &end);
        if (text.empty() || end != begin + text.size()) return "'" + text + "' is not a number";
        if (!std::isfinite(v) || v < lo || v > hi || (lo_open && v == lo)) return "'" + text + "' is out of range " + range;
        return {};
      },
      "in " + range);
}

CLI::Validator int_range(long lo, long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const char* begin = text.c_str();
        char* end = nullptr;
        errno = 0;
        const long v = std::strtol(begin, &end, 10);
        if (text.empty() || end != begin + text.size()) return "'" + text + "' is not an integer";
        if (errno == ERANGE || v < lo || v > hi) return "'" + text + "' is out of range " + range;
        return {};
      },
      "in " + range);
}

CLI::Validator seed_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        errno = 0;
        if (digits) (void)std::strtoull(text.c_str(), nullptr, 10);
        if (!digits || errno == ERANGE) return "'" + text + "' is not a seed: an integer in [0, 18446744073709551615]";
        return {};
      },
      "in [0, 2^64-1]");
}

std::function<int()> command_action(const CLI::App* cmd, std::function<int()> run) {
  return [cmd, run = std::move(run)]() -> int { return cmd->parsed() ? run() : -1; };
}

bool given(const CLI::App* cmd, const std::string& name) { return cmd->get_option(name)->count() > 0; }

CLI::Option* add_scene_argument(CLI::App* cmd, std::string& scene) {
  return cmd->add_option("scene", scene, "Scene file (TOML); default: the built-in scene")->type_name("SCENE.toml");
}

CLI::Option* add_camera_option(CLI::App* cmd, std::string& camera) {
  return cmd->add_option("--camera", camera, "Camera name (default: render.camera, else the first)")->type_name("NAME");
}

CLI::Option* add_spp_option(CLI::App* cmd, int& spp) {
  return cmd->add_option("--spp", spp, "Samples per pixel, 1 to " + std::to_string(render::kMaxSpp))
      ->type_name("N")
      ->check(int_range(1, render::kMaxSpp))
      ->default_str("render.spp");
}

CLI::Option* add_threads_option(CLI::App* cmd, int& threads, const std::string& help) {
  return cmd->add_option("--threads", threads, help)->check(int_range(0, ThreadPool::kMaxThreads))->default_val(0);
}

CLI::Option* add_max_memory_option(CLI::App* cmd, double& gb, const std::string& help,
                                   std::optional<double> default_gb) {
  CLI::Option* o =
      cmd->add_option("--max-memory", gb,
                      help.empty() ? "Refuse a render whose image buffers would need more than GB (units of 2^30 bytes)" : help)
          ->type_name("GB")
          ->check(finite_range(0, kMaxMaxMemoryGb, true));
  if (default_gb) o->default_val(*default_gb);
  return o;
}

std::uint64_t render_buffer_bytes(const RenderBuffers& b) {
  // What Renderer::render allocates (src/render/src/renderer.cpp): the AOV image of
  // kAovChannels floats a pixel, and per worker thread one row's samples (width x spp,
  // kBytesPerRowSample each). Writing PNG/TIFF adds the sRGB beauty (3 floats a pixel);
  // an ID mask adds the object IDs (an int a pixel) and its RGB image (3 floats).
  const std::uint64_t pixels = std::uint64_t(b.width) * std::uint64_t(b.height);
  const std::uint64_t row_samples = std::uint64_t(b.width) * std::uint64_t(b.spp);
  const int threads = b.threads > 0 ? b.threads : std::min(ThreadPool::hardware_threads(), ThreadPool::kMaxThreads);
  std::uint64_t bytes = pixels * std::uint64_t(render::kAovChannels) * sizeof(float);
  bytes += std::uint64_t(threads) * row_samples * kBytesPerRowSample;
  if (b.srgb_output) bytes += pixels * 3 * sizeof(float);
  if (b.id_mask) bytes += pixels * (sizeof(int) + 3 * sizeof(float));
  return bytes;
}

void check_render_memory(const RenderBuffers& b, double max_gb) {
  const std::uint64_t bytes = render_buffer_bytes(b);
  const double budget = max_gb * double(1ull << 30);
  if (double(bytes) <= budget) return;
  throw Error("a " + std::to_string(b.width) + "x" + std::to_string(b.height) + " image at " + std::to_string(b.spp) +
              " spp needs about " + gb_text(double(bytes)) + " of image buffers (" + std::to_string(bytes) +
              " bytes), more than the memory budget of " + gb_text(budget) +
              ": lower --size or --spp, or raise --max-memory GB");
}

}  // namespace chiaro::cli
