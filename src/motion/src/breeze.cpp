#include "chiaro/core/math.h"
#include "chiaro/motion/breeze.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "chiaro/core/config.h"
#include "chiaro/core/parameters_read.h"
#include "chiaro/core/error.h"
#include "chiaro/core/rng.h"
#include "chiaro/motion/excitation.h"
#include "chiaro/motion/fcm.h"

namespace chiaro {

namespace {

constexpr std::uint64_t kGroupingStream = 0xB4EE2E0001ULL;
constexpr std::uint64_t kGroupSignalStream = 0xB4EE2E0002ULL;
constexpr std::uint64_t kInstanceSignalStream = 0xB4EE2E0003ULL;
const char* const kInstanceSignal[5] = {"rot_x", "rot_y", "rot_z", "x", "y"};

}  // namespace

namespace {

using MotionTable = ParamTable<MotionParams>;

// Every key of [motion], declared once (docs/algorithms.md §3 explains the model).
const MotionTable& motion_table() {
  using T = MotionTable;
  using R = ParamRange;
  static const T t(
      "motion",
      {
          T::integer("frames", &MotionParams::frames, R::closed(2, 1e5), "frames", "N, the excitation's length"),
          T::integer("length", &MotionParams::length, R::closed(0, 1e7), "frames",
                     "frames in the shot; 0 = frames (longer shots repeat the excitation)"),
          T::real("fps", &MotionParams::fps, R::above(0, 1000), "frames/s", "k, the shot's frame rate"),
          T::real("beta_group", &MotionParams::beta_group, R::open(0, 10), "",
                  "β of the groups' excitation: magnitudes fall as f^−β (power as f^−2β)"),
          T::real("beta_instance", &MotionParams::beta_instance, R::open(0, 10), "", "β of the instances' excitation"),
          T::real("deviation", &MotionParams::deviation, R::closed(0, 1), "", "m, the spread of the excitation magnitudes"),
          T::real("wind_direction", &MotionParams::wind_direction, R::closed(-360, 360), "degrees",
                  "the wind's direction in the plane: 0 = +x (to the right), 90 = up"),
          T::integer("instances_per_group", &MotionParams::instances_per_group, R::closed(1, 1e6), "",
                     "groups = round(instances / this)"),
          T::real("fuzzifier", &MotionParams::fuzzifier, R::open(1, 10), "", "the fuzzy c-means exponent m"),
          T::real("group_hz", &MotionParams::group_hz, R::open(0, 100), "Hz", "natural frequency of the group oscillators"),
          T::real("group_damping", &MotionParams::group_damping, R::open(0, 1), "", "damping ratio of the group oscillators"),
          T::real("instance_hz", &MotionParams::instance_hz, R::open(0, 100), "Hz",
                  "natural frequency of the instance oscillators"),
          T::real("instance_damping", &MotionParams::instance_damping, R::open(0, 1), "",
                  "damping ratio of the instance oscillators"),
          T::real("group_along", &MotionParams::group_along, R::closed(0, 1), "plane widths",
                  "excitation magnitude of a group along the wind"),
          T::real("group_across", &MotionParams::group_across, R::closed(0, 1), "plane widths",
                  "excitation magnitude of a group across the wind"),
          T::real("group_range", &MotionParams::group_range, R::closed(0, 1), "plane widths",
                  "a group's offset stays within this"),
          T::real("instance_translate", &MotionParams::instance_translate, R::closed(0, 1), "plane widths",
                  "magnitude of an instance's translation"),
          T::real("instance_translate_range", &MotionParams::instance_translate_range, R::closed(0, 1), "plane widths",
                  "an instance's translation stays within this"),
          T::real("instance_rotate", &MotionParams::instance_rotate, R::closed(0, 180), "degrees",
                  "magnitude of an instance's in-plane rotation"),
          T::real("instance_rotate_range", &MotionParams::instance_rotate_range, R::closed(0, 180), "degrees",
                  "an instance's in-plane rotation stays within this"),
          T::real("instance_tilt", &MotionParams::instance_tilt, R::closed(0, 90), "degrees",
                  "magnitude of an instance's tilts"),
          T::real("instance_tilt_range", &MotionParams::instance_tilt_range, R::closed(0, 90), "degrees",
                  "an instance's tilts stay within this"),
      });
  return t;
}

}  // namespace

const ParamTable<MotionParams>& motion_parameter_table() { return motion_table(); }
std::span<const ParamSpec> motion_parameters() { return motion_table().specs(); }

void MotionParams::validate() const { motion_table().validate(*this); }

void read_motion_params(const toml::table& root, const std::string& file, MotionParams& p) {
  ConfigSection s(root["motion"].as_table(), "motion", file);
  motion_table().read(s, p);
  s.finish();
  try {
    p.validate();
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
}

BreezeMotion::BreezeMotion(std::vector<ShapeInstance> base, double aspect, const MotionParams& params,
                           std::uint64_t seed, ThreadPool* pool)
    : params_(params), base_(std::move(base)), aspect_(aspect),
      group_osc_(params.group_hz, params.group_damping, 1.0 / params.fps),
      instance_osc_(params.instance_hz, params.instance_damping, 1.0 / params.fps) {
  params_.validate();
  if (!(aspect > 0)) throw Error("motion: the plane's aspect ratio must be positive");
  const std::size_t n = base_.size();
  if (n > 0) {
    std::vector<Point2> centres(n);
    for (std::size_t i = 0; i < n; ++i) centres[i] = {base_[i].x, base_[i].y / aspect_};  // in plane widths
    const int c = std::clamp(int(std::lround(double(n) / params_.instances_per_group)), 1, int(n));
    const std::size_t signals = 2 * std::size_t(c) + 5 * n;  // checked before any work (the clustering too)
    if (signals * std::size_t(params_.frames) > kMaxExcitationSamples) {
      char mib[32];
      std::snprintf(mib, sizeof mib, "%.0f MiB", double(signals) * params_.frames * 4.0 / double(1 << 20));
      throw Error("motion.frames = " + std::to_string(params_.frames) + ": the breeze of " + std::to_string(n) +
                  " leaves needs " + std::to_string(signals) + " excitation signals of that many frames (" + mib +
                  "), more than the " + std::to_string((kMaxExcitationSamples * sizeof(float)) >> 20) +
                  " MiB a breeze may hold; lower motion.frames (a longer shot repeats the excitation: motion.length)");
    }
    Rng init(seed, kGroupingStream, 0), draw(seed, kGroupingStream, 1);
    const FuzzyClusters fcm = fuzzy_c_means(centres, c, params_.fuzzifier, init, 100, 1e-5, pool);
    group_of_ = assign_by_membership(fcm, draw);
    // Each signal from its own stream (the same values in any order), in chunks over the pool.
    const auto make_all = [&](std::vector<std::vector<float>>& out, std::size_t count, double beta, std::uint64_t stream) {
      const ExcitationMaker maker(ExcitationParams{params_.frames, params_.fps, beta, params_.deviation});
      out.resize(count);
      constexpr std::size_t kChunk = 64;
      const auto chunk = [&](std::size_t k, int) {
        for (std::size_t i = k * kChunk; i < std::min(count, (k + 1) * kChunk); ++i) {
          Rng rng(seed, stream, std::uint64_t(i));
          out[i] = maker.make(rng);
        }
      };
      const std::size_t chunks = (count + kChunk - 1) / kChunk;
      if (pool) {
        pool->parallel_for(chunks, chunk);
      } else {
        for (std::size_t k = 0; k < chunks; ++k) chunk(k, 0);
      }
    };
    make_all(group_signals_, 2 * std::size_t(c), params_.beta_group, kGroupSignalStream);
    make_all(instance_signals_, 5 * n, params_.beta_instance, kInstanceSignalStream);
  }
  group_state_.assign(group_signals_.size(), {});
  instance_state_.assign(instance_signals_.size(), {});
  group_offset_.assign(group_signals_.size(), 0.0);
  instance_offset_.assign(instance_signals_.size(), 0.0);
}

void BreezeMotion::advance() {
  const int n = params_.frames;
  const int t0 = frame_ % n, t1 = (frame_ + 1) % n;
  const double th = params_.wind_direction * kPi / 180.0;
  for (std::size_t g = 0; g + 1 < group_signals_.size(); g += 2) {
    const auto &along = group_signals_[g], &across = group_signals_[g + 1];
    const double ua = group_osc_.step(group_state_[g], along[std::size_t(t0)] * params_.group_along,
                                      along[std::size_t(t1)] * params_.group_along);
    const double uc = group_osc_.step(group_state_[g + 1], across[std::size_t(t0)] * params_.group_across,
                                      across[std::size_t(t1)] * params_.group_across);
    double dx = ua * std::cos(th) - uc * std::sin(th);
    double dy = -(ua * std::sin(th) + uc * std::cos(th));  // image y points down
    const double r = std::hypot(dx, dy);
    if (r > params_.group_range) {  // confined to a disk of radius group_range
      dx *= params_.group_range / r;
      dy *= params_.group_range / r;
    }
    group_offset_[g] = dx;
    group_offset_[g + 1] = dy;
  }
  const double magnitude[5] = {params_.instance_tilt, params_.instance_tilt, params_.instance_rotate,
                               params_.instance_translate, params_.instance_translate};
  const double range[5] = {params_.instance_tilt_range, params_.instance_tilt_range, params_.instance_rotate_range,
                           params_.instance_translate_range, params_.instance_translate_range};
  for (std::size_t s = 0; s < instance_signals_.size(); ++s) {
    const auto& x = instance_signals_[s];
    const std::size_t k = s % 5;
    const double u = instance_osc_.step(instance_state_[s], x[std::size_t(t0)] * magnitude[k], x[std::size_t(t1)] * magnitude[k]);
    instance_offset_[s] = std::clamp(u, -range[k], range[k]);
  }
  ++frame_;
}

void BreezeMotion::seek(int f, const Job& job) {
  if (f < frame_) throw Error("motion: cannot seek back from frame " + std::to_string(frame_) + " to " + std::to_string(f));
  const int start = frame_;
  while (frame_ < f) {
    if ((frame_ - start) % 64 == 0 && frame_ > start) {  // a few ms between polls at any pattern size
      job.throw_if_cancelled("animate");
      job.report(double(frame_ - start) / double(f - start), "frame " + std::to_string(frame_));
      job.throw_if_cancelled("animate");
    }
    advance();
  }
}

std::vector<ShapeInstance> BreezeMotion::instances() const {
  std::vector<ShapeInstance> out = base_;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::size_t g = 2 * std::size_t(group_of_[i]);
    const double* o = &instance_offset_[5 * i];
    ShapeInstance& s = out[i];
    s.rot_x += o[0];
    s.rot_y += o[1];
    s.rot_z += o[2];
    s.x += group_offset_[g] + o[3];
    s.y += (group_offset_[g + 1] + o[4]) * aspect_;
  }
  return out;
}

std::vector<std::string> BreezeMotion::signal_names() const {
  std::vector<std::string> names;
  for (std::size_t g = 0; g < group_signals_.size() / 2; ++g) {
    names.push_back("group" + std::to_string(g) + "_along");
    names.push_back("group" + std::to_string(g) + "_across");
  }
  for (std::size_t s = 0; s < instance_signals_.size(); ++s) {
    names.push_back("inst" + std::to_string(s / 5) + "_" + kInstanceSignal[s % 5]);
  }
  return names;
}

std::vector<float> BreezeMotion::signal_values() const {
  std::vector<float> v;
  const std::size_t t = std::size_t(frame_ % params_.frames);
  for (const auto& s : group_signals_) v.push_back(s[t]);
  for (const auto& s : instance_signals_) v.push_back(s[t]);
  return v;
}

}  // namespace chiaro
