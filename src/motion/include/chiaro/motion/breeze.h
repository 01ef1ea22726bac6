// chiaro motion — foliage in a breeze (docs/algorithms.md §3, stage 2).
//
// Instances are grouped by fuzzy c-means of their centres and assigned to a group by
// drawing against their memberships. Each group moves in the plane by two oscillators
// (along and across the wind, rotated to the wind direction) driven by 1/f^beta_group
// excitations; each instance adds five oscillators (tilts about x and y, in-plane
// rotation, two translations) driven by 1/f^beta_instance excitations. Responses are
// confined to their ranges. Frame f's instance = base + group offset + instance offset.
//
// Units: translations in fractions of the plane width (as ShapeInstance::x), angles in
// degrees. Excitations have N frames and wrap around (frame t uses t mod N); the
// oscillators start at rest at frame 0 and run continuously, so frame f depends only on
// the seed and parameters: a render farm can split a shot into frame ranges.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/parameters.h"
#include "chiaro/core/toml_fwd.h"
#include "chiaro/motion/oscillator.h"
#include "chiaro/pattern/shape.h"

namespace chiaro {

struct MotionParams {
  int frames = 2000;              ///< N, excitation length [2, 10^5] (a longer shot repeats it)
  int length = 0;                 ///< frames in the shot; 0 = N [0, 10^7]
  double fps = 30.0;              ///< k (0, 1000]
  double beta_group = 2.0;        ///< (0, 10]; magnitudes fall as f^-beta, power as f^-2beta
  double beta_instance = 1.0;     ///< (0, 10]
  double deviation = 0.1;         ///< m, spread of the excitation magnitudes [0, 1]
  double wind_direction = 0.0;    ///< degrees in the plane, 0 = +x (to the right), 90 = up
  int instances_per_group = 20;   ///< groups = round(instances / this) [1, 10^6]
  double fuzzifier = 2.0;         ///< FCM m (1, 10]
  double group_hz = 0.4;          ///< natural frequency of group oscillators (0, 100]
  double group_damping = 0.15;    ///< (0, 1)
  double instance_hz = 1.2;       ///< (0, 100]
  double instance_damping = 0.2;  ///< (0, 1)
  double group_along = 0.008;     ///< excitation magnitude along the wind, plane widths [0, 1]
  double group_across = 0.003;    ///< across the wind [0, 1]
  double group_range = 0.02;      ///< |group offset| <= this, plane widths [0, 1]
  double instance_translate = 0.0015;  ///< magnitude of instance translations [0, 1]
  double instance_translate_range = 0.004;
  double instance_rotate = 6.0;   ///< magnitude of the in-plane rotation, degrees [0, 180]
  double instance_rotate_range = 15.0;
  double instance_tilt = 8.0;     ///< magnitude of the tilts, degrees [0, 90]
  double instance_tilt_range = 20.0;

  int shot_length() const { return length > 0 ? length : frames; }
  /// Throws chiaro::Error naming the key.
  void validate() const;
};

/// The table of [motion]'s keys (the one declaration of each: name, range, unit, doc; the
/// defaults are MotionParams' initialisers) and its description, as hosts show it.
const ParamTable<MotionParams>& motion_parameter_table();
std::span<const ParamSpec> motion_parameters();

/// Reads [motion] (unknown keys and bad values throw, naming "file: motion.key").
void read_motion_params(const toml::table& root, const std::string& file, MotionParams& params);

/// The most excitation samples a breeze holds: (2 x groups + 5 x instances) signals of
/// motion.frames floats each, made before the first frame (2^27 floats, 512 MiB).
inline constexpr std::size_t kMaxExcitationSamples = std::size_t(1) << 27;

class BreezeMotion {
 public:
  /// `aspect` = plane width / height (y offsets scale by it). Throws chiaro::Error, also
  /// when the signals would exceed kMaxExcitationSamples (naming motion.frames) before
  /// anything is allocated for them. `pool` (optional) makes the excitation signals in
  /// parallel: each from its own random stream, so the same values for any pool.
  BreezeMotion(std::vector<ShapeInstance> base, double aspect, const MotionParams& params, std::uint64_t seed,
               ThreadPool* pool = nullptr);

  /// Frame index of the current state (starts at 0: at rest, the base pattern).
  int frame() const { return frame_; }
  /// Advances to the next frame.
  void advance();
  /// Advances (never back) to frame f. `job` is polled every few frames (progress: the
  /// fraction of the way to f): when it is cancelled, chiaro::Error (Interrupted) and the
  /// motion stays at the frame reached.
  void seek(int f, const Job& job = {});
  /// The instances at the current frame.
  std::vector<ShapeInstance> instances() const;

  const std::vector<int>& groups() const { return group_of_; }
  int group_count() const { return int(group_signals_.size() / 2); }
  /// Names of all excitation signals (group0_along, group0_across, inst12_rot_z, ...),
  /// their raw values (before scaling) at the current frame, and the current offsets.
  std::vector<std::string> signal_names() const;
  std::vector<float> signal_values() const;
  /// Group offsets (dx, dy per group) and instance offsets (5 per instance), current frame.
  const std::vector<double>& group_offsets() const { return group_offset_; }
  const std::vector<double>& instance_offsets() const { return instance_offset_; }

 private:
  MotionParams params_;
  std::vector<ShapeInstance> base_;
  double aspect_;
  std::vector<int> group_of_;
  std::vector<std::vector<float>> group_signals_;     ///< 2 per group: along, across
  std::vector<std::vector<float>> instance_signals_;  ///< 5 per instance: rot_x, rot_y, rot_z, x, y
  Oscillator group_osc_, instance_osc_;
  std::vector<Oscillator::State> group_state_, instance_state_;
  std::vector<double> group_offset_, instance_offset_;
  int frame_ = 0;
};

}  // namespace chiaro
