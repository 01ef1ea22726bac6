// chiaro pattern — the stochastic optimisation of a shape pattern against a guide (docs/algorithms.md §1).
//
// Goal z = sum |V(I) - V(I')| / N. Difference image R = D(I) - D(I') with D = 1 - V, so
// R > 0 where the guide wants shadow the pattern lacks. Difference index of a cell
// g = sum_cell R / N_cell. Evaluation lattice: a fixed tiling by cells of side
// cell_pixels() = max(2, round(cell_size * width)) px (cell_size is a fraction of the plane
// width, so the cells, like the shapes, keep their size on the plane at any resolution;
// clipped at the image border); instance cells: one centred on each instance.
//
// Each iteration: cells and g are computed once for the reference solution (and reused
// while iterations are rejected; after an accept only the tiles it changed and the cells
// meeting them are summed again, with the same integers as a full recompute); K candidates are made from it with independent random
// streams (seed, iteration, k) and evaluated in parallel; the best replaces the
// reference only if its z is lower. The guide is quantised to 16 bits, so every z is an
// exact integer sum: the result is the same bytes for any thread count.
//
// Merging (params.merge, the default; it converges faster, most on black-and-white guides): a
// candidate's changes (deletions, modifications, creations) fall into *parts*, the connected
// groups of changes whose touched 16-px tiles overlap (the soft objective: whose 8-px soft
// tiles, grown by every layer's kernel, overlap: a superset of where the change moves the
// blur). A tile's cost depends on its own pixels only, so a part's delta (the sum of its
// tiles' cost changes) is exact and independent of every other part with disjoint tiles. The new
// reference takes every improving part of the best candidate, then the other candidates'
// improving parts, lowest delta first (ties: candidate index, then the part's first
// change), each only if none of its tiles and none of its instances is taken yet; it is
// accepted when the sum is negative. So the reference's z is never above the best
// candidate's (z_reference <= z_min after an accepted iteration), no worsening part of a
// candidate is kept, and the improvements of all K candidates count, not those of one:
// on a converged pattern most of a candidate's ~20 changes are independent local moves.
// With merging and the sharp objective, perturbation is also aimed: an instance whose pixel
// boxes hold the error e (sum |V - V'| over them) is perturbed with probability
// perturb_fraction * (e + mean / 4) / (1.25 mean), mean over the reference's instances (so
// the expected share stays about perturb_fraction; at most 1; perturb_fraction where the mean is 0):
// the leaves at the light's edge and next to gaps move, those inside a filled shadow rarely.
// All of it is a function of the candidates' integers: the same bytes for any thread count.
//
// Stopping inside an iteration: step(job, deadline) and run() poll the job's cancellation and
// the clock inside the iteration (while candidates are made, rasterized and scored, every
// few thousand instances or cells, and while parts are merged; the pool's workers share
// one atomic flag), so a stop takes effect within milliseconds at any size, the first,
// creating iteration included. A stopped iteration is abandoned before anything of the
// optimiser's state changes: the reference, z, the iteration count (hence the next
// iteration's random streams) stay as they were, so a later step() or run() goes on with
// exactly the bytes it would have made had the stop not happened. The accept first
// rasterises the accepted placements (in parallel, stoppable: a stop there abandons the
// iteration too; the soft objective's: and scatters their blur changes into a worker's copy,
// polled as a candidate's are); only its commit (adding them to the reference's counts, the changed
// tiles' costs and the workers' copies, in parallel, a cost that follows the changed pixels)
// is never cut short. Without a stop,
// nothing of this changes a draw or a byte.
//
// Speed: a candidate is evaluated incrementally. Only the instances it changes are
// rasterized (removed and re-added into a per-thread copy of the reference coverage), and
// z is updated from the 16x16 tiles they touched.
//
// Region optimisation (the studio's "re-optimise here"): with a region set, the optimiser
// changes the pattern only inside it. The region is a set of pixels of the optimisation
// size: a rectangle, or a grey mask whose pixels with a value > 0 are inside (any nonzero
// value; a soft edge counts as inside). Definitions:
//  - an instance's *footprint* is the set of pixels it covers (coverage.h), and it is
//    *inside* when its centre's pixel (floor(x * width), floor(y * height), clamped to the
//    image) and every pixel of its footprint are in the region;
//  - an instance that is not inside is *frozen*: no candidate deletes, grows, shrinks or
//    perturbs it;
//  - a change's footprint is the pixels the changed instance covers before and after the
//    change (a deletion: before; a creation: after); a change is allowed only when the
//    instance is inside both before and after (so its footprint lies in the region);
//  - creation draws centres only in the part of each lattice cell within the region's
//    bounding box, and keeps only creations that are inside.
// A candidate is made of allowed changes only: a change that would leave the region is
// dropped from the candidate before it is evaluated, so no evaluated (hence no accepted)
// candidate changes a pixel outside the region, and the reference mask outside it stays
// the same bytes. z and the cells' g stay those of the whole image (pixels outside cannot
// change, so z falls exactly as fast as z_in_region() does). Without a region nothing of
// this runs: the result is the same bytes as before regions existed. Regions change the
// random draws, but deterministically: the same seed, region and calls give the same
// bytes for any thread count.
//
// Locked instances (ShapeInstance::locked, the studio's "lock leaves"): a locked instance is
// frozen as one outside a region is: no candidate deletes, grows, shrinks or perturbs it, and
// it stays in the reference bit-identical and in its order among the others (its index
// decreases when instances before it are deleted). Created instances are never locked; new instances may
// still overlap a locked one. Locks work with or without a region (frozen = locked, or not
// inside the region). Without a locked instance and without a region the result is the same
// bytes as before locks existed.
//
// Set-up: the constructor quantises the guide (on the pool) and makes the lattice; the
// full-size tables (the guide's shadow sums, the cells' tables, the reference's coverage,
// counts and tile costs, the workers' copies) are made when first needed: by the first
// iteration of this optimiser's own size, inside step()'s (and run()'s) clock, or by a
// reader (z(), reference_mask(), ...). So a coarse-to-fine run makes them only at the
// hand-over, and set_instances (the hand-over's) returns at once. Made inside an iteration,
// they are polled like the rest of it: a stop abandons the iteration, and what was not
// complete is made again next time. The tables' integers are those made in sequence.
//
// Continuing (a saved pattern, or an edit between iterations): the next iteration depends
// only on the seed, the parameters, the guide, the shapes, the region, the reference
// instances and the iteration count: nothing else carries over from one iteration to the
// next (the cells and g are recomputed from the reference; scratch is scratch). So an
// optimiser that ran to iteration n and was then given instances P by set_instances, and a
// fresh one given set_instances(P) and set_iterations(n), go on with the same bytes. Only
// the elapsed time (and so time_limit) counts from each optimiser's own first iteration.
//
// Weights (set_weight, docs/algorithms.md §1.3): a per-pixel weight map W >= 0 of the
// optimisation size says where the match matters. z = sum W |V - V'| / sum W, the cells'
// difference index g = sum_cell W R / sum_cell W (0 where a cell's sum W is 0: such a cell
// never asks for a creation and such an instance cell never for a deletion or a scaling),
// the aimed perturbation's error sum W |V - V'|, and the soft objective's z alike. A change
// that only moves pixels of weight 0 has delta 0, so it is never accepted (an accept needs a
// negative delta) but never penalised either: where W = 0 the pattern is free, and neither
// the guide nor the pattern there changes a byte of what happens elsewhere. The weights are
// quantised (quantise_weight): w = round(W / max W * kWeightLevels), at least 1 where W > 0,
// so that every integer sum fits its type (a 16-px tile's cost, 256 * 65535 * 255 < 2^32;
// a tile's sum of w, 256 * 255 < 2^16; the total cost at 8192^2 < 2^51). No map, or one
// whose quantised weights are all equal (a constant map), runs the unweighted code: the same
// bytes as before weights existed. The coarse stage of coarse to fine gets the weight
// averaged over the same areas as the guide, and the guide averaged with those weights
// (sum w V / sum w; where sum w = 0 the unweighted average). Set between iterations; the
// same seed, weight and calls give the same bytes for any thread count.
//
// The soft objective (params.objective = "soft"): z = sum |V(I) - M| / N with M
// the soft mask of `soften` (soften.h): per layer l the coverage C_l of its instances
// (ShapeInstance::layer), blurred B_l = K_l * C_l with the edge rule of the SoftModel, and
// M = prod_l (1 - B_l). The kernels are quantised to integer weights summing to exactly
// 2^24, so every B_l is an exact integer; each pixel's cost is |V - M| rounded to units of
// 2^-24, computed in integers (M = prod (2^24 - B_l) in units of 2^-48, V from the 16-bit
// guide in the same units), so z is again an exact integer sum: the same bytes for any
// thread count. A candidate is evaluated incrementally: the pixels whose C_l it changes
// scatter +-K_l into a per-thread copy of B_l, and z is updated over the 8-px tiles they
// reach (each layer's changed pixels grown by its kernel's radius; those tiles alone are
// restored after the candidate); nothing is convolved over the whole frame. The
// lattice and instance cells' g measure the soft mask. Instances without a valid layer
// get one when set (set_instances, the initial pattern) as soften's "random" assignment
// would (LayerShares::assign of soft_layers.h, soften's own); created instances draw a
// layer by the shares, and a perturbed instance moves to another layer with probability
// kLayerMoveProbability: the shares are the starting assignment, not a constraint. An
// iteration whose reference is empty (the first, from no initial instances) scores its
// candidates, which only create, by the sharp z (the same lattice g, as no light is blurred
// yet): a creation-heavy soft evaluation costs about as much as 100 later iterations, and
// the best of K random creations differs little by either z. Its IterationStats::z_min and
// z_max are then sharp z; z_reference is always the soft z. The sharp objective is
// unchanged: none of this runs, no random number is drawn for it.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/params.h"
#include "chiaro/pattern/shape.h"
#include "chiaro/pattern/soft_layers.h"

namespace chiaro {

class Rng;

/// One iteration's figures (the data of the seed's Figure 3.10).
struct IterationStats {
  int iteration = 0;       ///< 1-based
  double elapsed_s = 0.0;  ///< since the optimisation started
  double z_reference = 0;  ///< z of the reference after this iteration
  double z_min = 0, z_max = 0;  ///< lowest and highest z among the K candidates
  bool accepted = false;   ///< the reference changed (the best candidate, or with merging its merged parts: z_reference <= z_min)
  std::size_t instances = 0;    ///< instances in the reference after this iteration
};

enum class StopReason { None, TargetZ, TimeLimit, MaxIterations, Interrupted };
const char* to_string(StopReason r);

/// The seed's rule probabilities: p_cre = (g - l_cre) / (1 - l_cre) for g > l_cre,
/// p_del = (g - l_del) / (-1 - l_del) for g < l_del; 0 otherwise.
double create_probability(double g, double lambda_create);
double delete_probability(double g, double lambda_delete);

/// The weights' quantisation levels: a weight map's largest value becomes kWeightLevels.
inline constexpr int kWeightLevels = 255;
/// A weight map (1 channel, finite, >= 0, not all 0) quantised as the optimiser uses it:
/// w = lround(W / max W * kWeightLevels), at least 1 where W > 0, 0 where W = 0. `scale`
/// (if given) receives max W / kWeightLevels, so that w * scale approximates W. Throws
/// chiaro::Error naming `what` (e.g. "the weight map") and the pixel for a negative or
/// non-finite value, and for a map that is all 0.
std::vector<std::uint8_t> quantise_weight(const Image& weight, const std::string& what = "the weight map",
                                          double* scale = nullptr);

/// A candidate, as its changes to the reference (indices ascending).
struct CandidateChanges {
  std::vector<std::uint32_t> deleted;
  std::vector<std::pair<std::uint32_t, ShapeInstance>> modified;
  std::vector<ShapeInstance> created;
};

/// A rectangle of pixels [x0, x1) x [y0, y1).
struct EvaluationCell {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int pixels() const { return (x1 - x0) * (y1 - y0); }
};

/// The soft objective's model: what `soften` blurs each layer by. Made from [soften] by
/// soften's soft_model() (soften/soften.h); the pattern library only reads it.
struct SoftModel {
  enum class Edges { Open, Mirror, Wrap };  ///< soften's edge "open", "mirror", tile = true
  std::vector<Image> kernels;  ///< per layer (1 to 4): 1 channel, odd sizes, sum 1, centre = origin
  std::vector<double> shares;  ///< per layer, > 0: the starting assignment of unassigned instances
  Edges edges = Edges::Mirror;
};

/// Probability that a perturbed instance also moves to another layer (soft objective).
inline constexpr double kLayerMoveProbability = 0.2;

/// Thread safety: one optimiser is used by one thread at a time (no member may run
/// concurrently with another on the same object, const ones included: they share scratch).
/// Different optimisers may run at the same time from different threads, on one context or
/// several: their parallel parts take turns on a shared context's pool.
class PatternOptimizer {
 public:
  /// `guide`: 1 channel, already at the rendering size (params.width x params.height
  /// must match it). The optimiser keeps a reference to `context` (its thread pool): the
  /// context must outlive the optimiser. The result does not depend on the context's
  /// thread count. Throws chiaro::Error on invalid params. `soft`: the model of the soft
  /// objective, required when params.objective is "soft" (else an error), ignored when
  /// "sharp". Its kernels must fit the image (width and height at most the guide's) and its
  /// edges must be Wrap exactly when params.wrap is set.
  PatternOptimizer(Image guide, std::vector<ElementalShape> shapes, PatternParams params, ExecutionContext& context,
                   SoftModel soft = {});
  ~PatternOptimizer();

  /// Runs one iteration (never cut short).
  IterationStats step();
  /// Runs one iteration unless `job` is cancelled or the clock reaches `deadline` first:
  /// both are polled before and inside the iteration (see "Stopping inside an iteration"
  /// above), and an iteration they stop is abandoned: nothing changes and std::nullopt is
  /// returned. (job.progress is not called.) Both step()s run the coarse-to-fine stages
  /// (see run()).
  using Clock = std::chrono::steady_clock;
  std::optional<IterationStats> step(const Job& job, Clock::time_point deadline = Clock::time_point::max());

  /// Iterates until a stop criterion holds (target z, time limit, iteration limit) or
  /// `job` is cancelled. The time limit and the cancellation are polled before and inside
  /// every iteration: either stops the run within milliseconds (an iteration it stops is
  /// abandoned, as by step(job, deadline)); a cancellation returns StopReason::Interrupted
  /// (it never throws for it). The reference is always complete: interrupting loses
  /// nothing, and run() may be called again to go on. `on_iteration` is called after every
  /// completed iteration, on the calling thread. Progress
  /// (job.progress, after every iteration, "iteration N z=Z") is the largest of
  /// iterations / max_iterations and elapsed / time_limit (of those that are set; 0 while
  /// only target_z or nothing bounds the run), and exactly 1 last when a stop criterion
  /// ends the run (not when interrupted).
  ///
  /// Coarse to fine (docs/algorithms.md §1.9), a stage of the stepping state, so that run(),
  /// step() and every driver of step() (Python, the studio) get it alike: a fresh optimiser
  /// (iteration 0 at its first step, no region, no locked instance, the sharp objective, an
  /// iteration, time or z limit in params) above params.working_size on the longer side
  /// first steps a coarse optimiser at the working size (the guide resampled, the same
  /// aspect) until its share is spent: 90 % of max_iterations (int(0.9 max) iterations), 80 %
  /// of time_limit (of active_s(), the time spent in step()), or z < target_z. Right after the
  /// step that spends it (or at the next step, for time spent between steps) it hands its
  /// instances and iteration count to this optimiser, which goes on at the full size, the
  /// random streams continuing. So repeated step()s under an iteration budget give the same
  /// bytes as run(). The iterations are numbered on through both stages and on_iteration
  /// sees them all (the coarse ones with the working size's z); during the coarse stage
  /// instances(), z(), iterations() and reference_mask() show the coarse pattern. run()
  /// returns with the full-size reference (a stop in the coarse stage hands over, as
  /// end_stage()); after an abandoned step() the coarse stage goes on.
  StopReason run(const std::function<void(const IterationStats&)>& on_iteration = {}, const Job& job = {});
  /// Whether the coarse stage runs (see run()).
  bool coarse_stage() const { return coarse_ != nullptr; }
  /// Ends the coarse stage now, if it runs: its pattern and iteration count go on at the full
  /// size (what a driver calls when its run ends, so that z() is the full size's). Also done
  /// by set_iterations, set_region and clear_region; set_instances ends it with the given
  /// instances (the iteration count the coarse stage's).
  void end_stage();
  /// Seconds spent in step() (the coarse stage's time share counts these, so that a paused
  /// driver's pause does not).
  double active_s() const { return double(active_ns_) * 1e-9; }

  const std::vector<ShapeInstance>& instances() const { return coarse_ ? coarse_->instances() : reference_; }
  const std::vector<ElementalShape>& shapes() const { return shapes_; }
  const PatternParams& params() const { return params_; }
  double z() const;
  int iterations() const { return coarse_ ? coarse_->iterations() : iteration_; }
  double elapsed_s() const;
  PlaneFrame frame() const { return frame_; }
  int threads() const { return pool_.size(); }
  ExecutionContext& context() const { return context_; }

  /// The current reference rendered at the optimisation size (0 = shadow, 1 = light).
  Image reference_mask() const;
  /// Writes reference_mask() as an 8-bit .png or .tif at `path` (write_image_rows8: 0 or
  /// 255, a strip of rows at a time, no float image): the bytes of write_image(path,
  /// reference_mask(), PixelDepth::UInt8).
  void write_reference_mask8(const std::string& path) const;
  /// Whether z is the soft objective's.
  bool soft() const { return !soft_layers_.empty(); }
  /// The soft objective: the reference's soft mask M (1 channel; what soften renders, from
  /// the quantised kernels). An empty Image with the sharp objective.
  Image soft_mask() const;

  /// Replaces the reference (e.g. to continue from a saved pattern). Instances whose
  /// shape index is out of range throw chiaro::Error. Their layer, colour and locked
  /// fields are kept (and carried by modified instances).
  void set_instances(std::vector<ShapeInstance> instances);
  /// Sets the iteration count from which the next step() continues: it runs iteration
  /// n + 1, with the random streams (seed, n + 1, k), and max_iterations counts the total
  /// including these n (see "Continuing" above). n >= 0, else chiaro::Error.
  void set_iterations(int n);

  // --- region optimisation (see the header comment); set and clear between iterations ---
  /// Restricts the optimisation to the pixel rectangle [x0, x1) x [y0, y1) of the
  /// optimisation size, clipped to the image. Throws chiaro::Error if the clipped
  /// rectangle is empty.
  void set_region(int x0, int y0, int x1, int y1);
  /// Restricts the optimisation to the pixels of `mask` with a value > 0. `mask`: 1
  /// channel, the optimisation size (width() x height()), finite values in [0, 1]; throws
  /// chiaro::Error otherwise, or when no pixel is inside. The mask is copied.
  void set_region(const Image& mask);
  /// Optimises the whole image again.
  void clear_region();
  bool has_region() const { return !region_.empty(); }
  /// The region as a 1-channel image of the optimisation size, 1 inside and 0 outside;
  /// an empty Image when there is none.
  Image region() const;
  /// Whether an instance is inside the region (always true without a region).
  bool inside_region(const ShapeInstance& instance) const;
  /// z over the region's pixels only (the whole image's z without a region).
  double z_in_region() const;

  // --- weights (see the header comment); set and clear between iterations ---
  /// Weighs the pixels: `weight` 1 channel, the optimisation size (width() x height()),
  /// finite values >= 0, not all 0 (else chiaro::Error). It is quantised (quantise_weight);
  /// a map whose quantised weights are all equal is no weight (has_weight() false). May be
  /// combined with a region. Ends the coarse stage (as set_region does); the reference stays.
  void set_weight(const Image& weight);
  /// Weighs every pixel alike again (today's code path).
  void clear_weight();
  bool has_weight() const { return !weight_q_.empty(); }
  /// The weight as used (the quantised weights times max W / kWeightLevels; 1 channel, the
  /// optimisation size); an empty Image when there is none.
  Image weight() const;
  int width() const { return width_; }
  int height() const { return height_; }
  /// The side of the evaluation cells, pixels: params().cell_pixels(width()).
  int cell_pixels() const { return cell_px_; }

  // --- exposed for tests -------------------------------------------------------------
  const std::vector<EvaluationCell>& lattice() const { return lattice_; }
  /// Difference index of the lattice cells / instance cells of the current reference
  /// (computed on demand, cached until the reference changes).
  const std::vector<double>& lattice_g();
  const std::vector<double>& instance_g();
  EvaluationCell instance_cell(const ShapeInstance& inst) const;
  /// Candidate k of the next iteration, made (with its random stream) but not evaluated.
  CandidateChanges propose(std::size_t k);
  /// How many times the cells and g have been (re)computed.
  int cell_computations() const { return cell_computations_; }
  /// Called at every stop poll inside an iteration of step(job, deadline) or run(job) (on
  /// the pool's threads, concurrently: it must be thread-safe), before the poll reads the
  /// job and the clock: lets a test cancel or pass the deadline from inside an iteration.
  /// Empty: none. `every` > 0 polls every that many changes rasterized and parts merged
  /// instead of the default spacing (so that a small test stops inside those loops too).
  void set_stop_hook(std::function<void()> hook, std::size_t every = 0);
  /// The lattice and instance cells' g computed from scratch (full-frame sums, one
  /// thread), for checking the ones compute_cells keeps.
  std::pair<std::vector<double>, std::vector<double>> cells_from_scratch() const;
  /// z computed from scratch by re-rendering the reference (for checking the incremental
  /// sums; the soft objective's: each layer rendered and blurred directly).
  double z_from_scratch() const;

 private:
  struct Candidate;
  struct Worker;

  /// Makes the frame's tables (once) and the reference's coverage, counts, costs and the
  /// workers' copies (after set_instances) not made yet; false when a stop came first ("Set-up").
  bool build();
  void ready() const;  ///< build()'s part for a reader: the coverage, counts and costs only
  void compute_cells();
  void weigh_shadow(int y0, int y1);  ///< loc_shadow_ (and loc_weight_) of rows [y0, y1), by build()
  void reweigh();  ///< after the weights changed: their total, and the tables made again
  /// sum W over the whole image (width * height without weights): z's denominator, / kOne.
  double weight_sum() const { return has_weight() ? double(weight_total_) : double(width_) * double(height_); }
  void apply_coverages(const std::vector<InstanceCoverage>& coverages, std::uint16_t* counts);
  bool prepare_accept(const Candidate& c);
  bool cells_fill(const std::vector<std::uint32_t>& tiles, bool all);
  bool pending_in(int x0, int y0, int x1, int y1) const;
  /// One iteration at this optimiser's own size (step(job, deadline) without the stages).
  std::optional<IterationStats> step_here(const Job& job, Clock::time_point deadline);
  struct StopRequest;  ///< the stop request stopping() polls, while it lives
  /// z for run()'s target_z check: the stage's sums, when not made yet (after a hand-over or
  /// set_instances), made under the run's stop request like an iteration's set-up; none when
  /// a stop came first.
  std::optional<double> polled_z(const Job& job, Clock::time_point deadline);
  // Coarse to fine (coarse_to_fine.cpp).
  bool coarse_to_fine() const;
  void update_stage();       ///< starts the coarse stage at the first step, ends it when spent
  bool coarse_spent() const;
  void drop_stage();         ///< ends the coarse stage without handing its pattern over
  /// Whether the iteration in progress is to be abandoned: polls the stop request (any thread).
  bool stopping() const;
  void make_candidate(std::size_t k, Candidate& c) const;
  void restrict_candidate(Candidate& c, Worker& w) const;
  bool coverage_inside(const InstanceCoverage& cov) const;
  bool centre_inside(const ShapeInstance& s) const;
  void update_frozen();
  void evaluate_candidate(Candidate& c, Worker& w) const;
  void accept(const Candidate& c);
  bool merging() const { return params_.merge; }
  void merge_parts(std::size_t best);
  ShapeInstance random_instance(Rng& rng, double px0, double py0, double px1, double py1) const;
  void perturb(Rng& rng, ShapeInstance& s) const;
  std::uint64_t tile_cost(const std::uint16_t* counts, std::uint32_t tile) const;
  EvaluationCell tile_rect(std::uint32_t tile) const;
  EvaluationCell soft_rect(std::uint32_t tile) const;  ///< a tile of the soft objective's (finer) grid
  void copy_tile(const std::uint16_t* from, std::uint16_t* to, std::uint32_t tile) const;
  double g_of(const EvaluationCell& cell) const;
  // The soft objective.
  struct SoftLayer;
  bool soft_init();  ///< ready()'s part for the soft objective; false when a stop came first
  void soft_shade(std::uint32_t tile);
  /// The blur of `counts` into `out`, polled row by row: false when a stop came first.
  bool soft_blur(const std::vector<std::uint16_t>& counts, const SoftLayer& layer, std::vector<std::int32_t>& out) const;
  std::uint64_t soft_pixel_cost(std::size_t i, const std::int32_t* const* blurs) const;
  double soft_pixel_value(std::size_t i, const std::int32_t* const* blurs) const;
  std::uint64_t soft_tile_cost(const std::int32_t* const* blurs, std::uint32_t tile) const;
  void soft_apply(const Candidate& c, Worker& w, bool parts = false) const;
  void soft_scatter(const SoftLayer& layer, int qx, int qy, int sign, std::int32_t* blur) const;
  void soft_scatter_run(const SoftLayer& layer, int x0, int x1, int qy, int sign, std::int32_t* blur) const;
  void soft_mark(const SoftLayer& layer, int x0, int y0, int x1, int y1, TileSet& dirty) const;
  void soft_restore(Worker& w) const;

  PatternParams params_;
  std::vector<ElementalShape> shapes_;
  PlaneFrame frame_;
  int width_, height_;
  int cell_px_ = 8;  ///< the evaluation cells' side, pixels (params_.cell_pixels(width_))
  std::vector<std::uint16_t> guide_q_;         ///< V quantised to [0, 65535]
  // The weights (empty: none): per pixel w in [0, kWeightLevels] (quantise_weight), their
  // local prefix sums per 16-px tile (as loc_shadow_'s), their total and weight()'s scale.
  std::vector<std::uint8_t> weight_q_;
  std::vector<std::uint16_t> loc_weight_;
  std::int64_t weight_total_ = 0;
  double weight_scale_ = 1.0;
  // The cells' sums (compute_cells): per-pixel tables of *local* prefix sums, each restarting
  // at every 16-px tile (the tiles_ grid): entry (x, y) = the sum over the tile's pixels
  // up to and including x and y. A rectangle's sum adds its tiles' parts; an accept
  // changes only the tables of the tiles whose pixels it changed (pending_).
  std::vector<std::uint32_t> loc_shadow_;      ///< of D(I) (the guide's shadow, quantised)
  std::vector<std::uint16_t> loc_cover_;       ///< of the reference's coverage (sharp)
  bool frame_built_ = false;  ///< the frame's tables and the workers' copies are made (build())
  bool built_ = false;        ///< the reference's coverage, counts and costs are made (ready())
  std::vector<EvaluationCell> lattice_;
  std::vector<double> lattice_g_, instance_g_;
  bool cells_valid_ = false;
  bool cells_full_ = true;  ///< the next compute_cells rebuilds everything (else only what pending_ marks)
  TileSet pending_;         ///< 16-px tiles whose pixels changed since the cells were last complete
  std::vector<std::int32_t> pending_sat_;      ///< summed-area table of pending_'s tiles (compute_cells)
  std::vector<std::uint8_t> instance_stale_;   ///< per reference instance: moved or new since then
  int cell_computations_ = 0;

  std::vector<ShapeInstance> reference_;
  std::vector<InstanceCoverage> reference_cov_;  ///< coverage of each reference instance
  std::vector<std::uint16_t> counts_;          ///< reference coverage counts
  std::vector<std::uint32_t> tile_cost_;       ///< reference cost per tile
  std::uint64_t cost_ = 0;                     ///< reference total cost (z * N * 65535; soft: z * N * 2^24)
  std::uint64_t sharp_cost_ = 0;               ///< the reference's sharp cost (= cost_ with the sharp objective)
  TileSet tiles_;

  int iteration_ = 0;
  std::int64_t start_ns_ = -1;
  std::unique_ptr<PatternOptimizer> coarse_;  ///< the coarse stage, while it runs
  bool staged_ = false;        ///< whether the first step decided on the coarse stage
  int coarse_iterations_ = 0;  ///< the coarse stage's share of max_iterations (0: none)
  std::int64_t active_ns_ = 0;  ///< time spent in step()
  std::size_t hook_every_ = 0;  ///< set_stop_hook's `every` (handed to the coarse stage)
  // The stop request of the iteration in progress (step(job, deadline)): its token, its
  // deadline (steady clock ns; max: none) and the flag the first poll that sees it sets.
  const CancelToken* stop_token_ = nullptr;
  std::int64_t stop_deadline_ns_ = std::numeric_limits<std::int64_t>::max();
  mutable std::atomic<bool> stop_{false};
  std::function<void()> stop_hook_;
  std::size_t poll_instances_, poll_changes_, poll_parts_;  ///< the polls' spacing (set_stop_hook)
  ExecutionContext& context_;
  ThreadPool& pool_;  ///< context_.pool()
  std::vector<std::unique_ptr<Candidate>> candidates_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::unique_ptr<Candidate> merged_;  ///< the sharp objective's merged parts (merge_parts)
  std::vector<std::uint8_t> taken_tiles_, taken_instances_;
  std::vector<std::uint32_t> loc_err_;  ///< merging, sharp: local prefix sums of the reference's |V - V'|
  std::vector<double> instance_err_;   ///< per reference instance its boxes' error (empty: not aiming)
  double err_mean_ = 0;
  std::vector<InstanceCoverage> accept_cov_;  ///< prepare_accept's coverage of the accepted placements

  // The region: empty = none. region_ holds 1 inside, 0 outside (width * height);
  // outside_prefix_ per row the count of outside pixels left of x ((width + 1) per row);
  // region_box_ the bounding box of the inside pixels; frozen_[i] for reference_[i].
  std::vector<std::uint8_t> region_;
  std::vector<std::int32_t> outside_prefix_;
  EvaluationCell region_box_;
  std::vector<std::uint8_t> frozen_;

  // The soft objective (empty = sharp): per layer its quantised kernel, the reference's
  // coverage counts and blur (B_l in units of 2^-24); the cost per tile (units of 2^-24),
  // the cumulative shares and the soft shadow's summed-area table (for g).
  std::vector<SoftLayer> soft_layers_;
  SoftModel::Edges soft_edges_ = SoftModel::Edges::Mirror;
  std::optional<LayerShares> soft_shares_;     ///< the layers' shares (soft_layers.h)
  std::vector<std::uint64_t> soft_tile_cost_;  ///< per tile of the soft grid (soft_rect)
  int soft_tiles_x_ = 0;
  std::vector<std::uint32_t> loc_soft_;  ///< local prefix sums of soft_shadow_
  std::vector<std::uint16_t> soft_shadow_;  ///< the reference's D(I') = 1 - M per pixel, quantised to 1/65535
  std::vector<std::int64_t> guide48_;  ///< V in units of 2^-48 (the soft cost's integers)
};

}  // namespace chiaro
