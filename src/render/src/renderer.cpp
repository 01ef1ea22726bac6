#include "chiaro/core/math.h"
#include "chiaro/render/renderer.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cmath>
#include <limits>
#include <mutex>

#include "chiaro/core/colour.h"
#include "chiaro/core/error.h"
#include "chiaro/core/exr.h"
#include "chiaro/core/hash.h"
#include "chiaro/core/thread_pool.h"
#include "chiaro/core/rng.h"
#include "chiaro/core/sun.h"
#include "chiaro/material/brightness.h"

namespace chiaro::render {

namespace {

// The renderer's Rng stream; each pixel is its own substream, so a pixel's samples depend
// on (seed, pixel) only, whatever thread renders it.
constexpr std::uint64_t kPixelStream = 0x72656e646572ULL;  // "render"

// Shirley–Chiu concentric map of [0,1)^2 onto the unit disk.
void concentric_disk(float a, float b, float& x, float& y) {
  const float sx = 2 * a - 1, sy = 2 * b - 1;
  if (sx == 0 && sy == 0) {
    x = y = 0;
    return;
  }
  float r, phi;
  if (std::abs(sx) > std::abs(sy)) {
    r = sx;
    phi = (kPiF / 4) * (sy / sx);
  } else {
    r = sy;
    phi = kPiF / 2 - (kPiF / 4) * (sx / sy);
  }
  x = r * std::cos(phi);
  y = r * std::sin(phi);
}

// A ray from o along d, up to tfar, seeing every geometry.
void make_ray(RTCRay& r, Vec3 o, Vec3 d, float tfar = std::numeric_limits<float>::infinity()) {
  r.org_x = o.x;
  r.org_y = o.y;
  r.org_z = o.z;
  r.dir_x = d.x;
  r.dir_y = d.y;
  r.dir_z = d.z;
  r.tnear = 0.0f;
  r.tfar = tfar;
  r.time = 0.0f;
  r.mask = 0xffffffffu;
  r.id = 0;
  r.flags = 0;
}

// The primary ray of `view` through continuous image position (px, py) of a W x H image.
void make_view_ray(RTCRay& r, const View& view, int W, int H, float px, float py) {
  const float sx = (2.0f * px / float(W) - 1.0f) * (view.half_height * view.aspect);
  const float sy = (1.0f - 2.0f * py / float(H)) * view.half_height;
  if (view.orthographic) {
    make_ray(r, view.position + view.right * sx + view.up * sy, view.forward);
  } else {
    make_ray(r, view.position, normalize(view.forward + view.right * sx + view.up * sy));
  }
}

void embree_error(void* user, RTCError code, const char* message) {
  auto* last = static_cast<std::string*>(user);
  if (code != RTC_ERROR_NONE && last->empty()) last->assign(message ? message : "unknown error");
}

}  // namespace

std::vector<std::string> aov_channel_names() {
  return {"beauty.R", "beauty.G", "beauty.B", "beauty.A", "sun.R",    "sun.G",    "sun.B",    "sun_unmasked.R",
          "sun_unmasked.G", "sun_unmasked.B", "ambient.R", "ambient.G", "ambient.B", "mask.R", "mask.G", "mask.B",
          "albedo.R", "albedo.G", "albedo.B", "N.X", "N.Y", "N.Z", "Z", "s.Y", "s.A", "gobo_uv.R", "gobo_uv.G", "gobo_uv.B"};
}

namespace {

// Channels per AOV group, in AovGroups bit order.
constexpr int kGroups = 10;
constexpr int kGroupChannels[kGroups] = {4, 3, 3, 3, 3, 3, 3, 1, 2, 3};

// Each group's first channel in an image of `groups` (-1: not chosen); returns the count.
int group_offsets(unsigned groups, int offsets[kGroups]) {
  int at = 0;
  for (int g = 0; g < kGroups; ++g) {
    offsets[g] = (groups >> g) & 1u ? at : -1;
    if (offsets[g] >= 0) at += kGroupChannels[g];
  }
  return at;
}

// What a default brightness was computed from (Renderer: the cache's key).
struct BrightnessInputs {
  Vec3 sun;
  std::vector<BrightnessLight> lights;
  bool masked = false;
  std::uint64_t mask = 0;
  std::vector<CurvePoint> curve;
  std::size_t samples = 0;
  std::uint64_t layout = 0;  ///< the samples' face resolutions and placed mesh
};

bool same_v3(Vec3 a, Vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

bool same_inputs(const BrightnessInputs& a, const BrightnessInputs& b) {
  if (!same_v3(a.sun, b.sun) || a.masked != b.masked || a.mask != b.mask || a.curve != b.curve ||
      a.samples != b.samples || a.layout != b.layout || a.lights.size() != b.lights.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.lights.size(); ++i) {
    const BrightnessLight &p = a.lights[i], &q = b.lights[i];
    if (p.point != q.point || !same_v3(p.direction, q.direction) || !same_v3(p.position, q.position) ||
        p.intensity != q.intensity || p.inverse_square != q.inverse_square) {
      return false;
    }
  }
  return true;
}

BrightnessInputs inputs_of(const Scene& scene, const InterpolativeMaterial& im, const LightMask* mask) {
  BrightnessInputs in;
  in.sun = scene.sun.direction;
  in.lights = scene.lights;
  in.masked = mask != nullptr;
  in.mask = mask ? mask->fingerprint() : 0;
  in.curve = im.curve.points();
  in.samples = im.samples.sample_count();
  const auto& res = im.samples.face_resolutions();
  in.layout = fnv1a64(std::string_view(reinterpret_cast<const char*>(res.data()), res.size() * sizeof(res[0])),
                      im.samples.fingerprint().hash);
  return in;
}

}  // namespace

std::vector<std::string> aov_channel_names(unsigned groups) {
  const std::vector<std::string> all = aov_channel_names();
  std::vector<std::string> out;
  int at = 0;
  for (int g = 0; g < kGroups; ++g) {
    if ((groups >> g) & 1u) out.insert(out.end(), all.begin() + at, all.begin() + at + kGroupChannels[g]);
    at += kGroupChannels[g];
  }
  return out;
}

View camera_view(const Camera& camera, int width, int height) {
  View v;
  v.orthographic = camera.orthographic;
  v.position = camera.position;
  v.forward = normalize(camera.forward);
  if (!camera_basis(v.forward, camera.up, v.right, v.up)) {
    throw Error("camera '" + camera.name + "': up is parallel to the view direction");
  }
  v.aspect = float(width) / float(height);
  v.half_height = camera.orthographic ? 0.5f * camera.width / v.aspect
                                      : std::tan(0.5f * camera.fov * kPiF / 180.0f);
  return v;
}

View light_view(const MaskFrame& frame, float lift) {
  View v;
  v.orthographic = true;
  v.forward = frame.forward;
  v.right = frame.right;
  v.up = frame.up;
  v.position = frame.centre - frame.forward * lift;
  v.half_height = 0.5f * frame.height;
  v.aspect = frame.width / frame.height;
  return v;
}

/// The default brightness f_s per interpolative object and what it was computed from.
struct BrightnessCache {
  struct Entry {
    bool valid = false;
    BrightnessInputs from;
    MeshColors values;  ///< the material's layout holding f_s
  };
  std::vector<Entry> objects;  ///< by object index
  std::uint64_t computations = 0;
};

struct Renderer::Impl {
  const Scene* scene = nullptr;
  BrightnessCache brightness;
  RTCDevice device = nullptr;
  RTCScene rtc = nullptr;
  std::string embree_message;
  ExecutionContext& context;
  ThreadPool& pool;  ///< context.pool()
  Vec3 lo{}, hi{};
  float epsilon = 1e-4f;

  explicit Impl(ExecutionContext& c) : context(c), pool(c.pool()) {}
  ~Impl() {
    if (rtc) rtcReleaseScene(rtc);
    if (device) rtcReleaseDevice(device);
  }
  Lighting lighting(const LightMask* mask) const;
  /// Recomputes object g's f_s if its inputs changed; returns the cached samples.
  const MeshColors& refresh_brightness(std::size_t g, const LightMask* mask, const Job& job = {});
  /// Object g's cached f_s was computed from the inputs it has now.
  bool brightness_current(std::size_t g, const LightMask* mask) const;
  void check(const char* what) {
    if (!embree_message.empty()) throw Error(std::string("Embree: ") + what + ": " + embree_message, ErrorKind::Io);
  }
};

Renderer::Renderer(const Scene& scene, ExecutionContext& context) : impl_(std::make_unique<Impl>(context)) {
  Impl& m = *impl_;
  m.scene = &scene;
  // Debian's Embree tasks on TBB. Its device arena reserves `user_threads` slots for the
  // threads that join a commit (clamped to the arena's size): reserving them all leaves no
  // slot for TBB's worker threads, so the BVH is built by the threads that call
  // rtcJoinCommitScene (the context's, below) and TBB starts none. `threads=N` would make
  // Embree set TBB's process-wide limit (a tbb::global_control): only on request.
  std::string config = "user_threads=" + std::to_string(ThreadPool::kMaxThreads);
  if (context.process_threads() == ProcessThreads::Limit) config += ",threads=" + std::to_string(m.pool.size());
  m.device = rtcNewDevice(config.c_str());
  if (!m.device) throw Error("Embree: cannot create a device", ErrorKind::Io);
  rtcSetDeviceErrorFunction(m.device, embree_error, &m.embree_message);
  m.rtc = rtcNewScene(m.device);
  rtcSetSceneFlags(m.rtc, RTC_SCENE_FLAG_ROBUST);
  m.lo = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(), std::numeric_limits<float>::max()};
  m.hi = -m.lo;
  for (std::size_t g = 0; g < scene.objects.size(); ++g) {
    const TriangleMesh& mesh = scene.objects[g].mesh;
    RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.vertices.size()));
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), mesh.triangles.size()));
    m.check("allocating geometry");
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        v[3 * i + k] = mesh.vertices[i][k];
        m.lo = {std::min(m.lo.x, mesh.vertices[i][0]), std::min(m.lo.y, mesh.vertices[i][1]),
                std::min(m.lo.z, mesh.vertices[i][2])};
        m.hi = {std::max(m.hi.x, mesh.vertices[i][0]), std::max(m.hi.y, mesh.vertices[i][1]),
                std::max(m.hi.z, mesh.vertices[i][2])};
      }
    }
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      for (int k = 0; k < 3; ++k) t[3 * i + k] = mesh.triangles[i][k];
    }
    rtcCommitGeometry(geom);
    const unsigned id = rtcAttachGeometry(m.rtc, geom);
    rtcReleaseGeometry(geom);
    CHIARO_CHECK_OP(id, ==, unsigned(g));
  }
  // Every thread of the context joins the build (a call nested in one of the pool's jobs
  // runs inline: that thread builds alone). A thread that arrives after the build ended
  // returns at once.
  RTCScene rtc = m.rtc;
  m.pool.parallel_for(std::size_t(m.pool.size()), [rtc](std::size_t, int) { rtcJoinCommitScene(rtc); });
  m.check("building the scene");
  m.epsilon = 2e-5f * std::max(1.0f, length(m.hi - m.lo));
}

Renderer::~Renderer() = default;

int Renderer::threads() const { return impl_->pool.size(); }
ExecutionContext& Renderer::context() const { return impl_->context; }
const Scene& Renderer::scene() const { return *impl_->scene; }

float Renderer::light_view_lift(const MaskFrame& frame) const {
  const Impl& m = *impl_;
  float lift = 0;
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner{(c & 1) ? m.hi.x : m.lo.x, (c & 2) ? m.hi.y : m.lo.y, (c & 4) ? m.hi.z : m.lo.z};
    lift = std::max(lift, dot(corner - frame.centre, -frame.forward));
  }
  return lift + 0.01f * length(m.hi - m.lo) + 1e-3f;
}

namespace {

// What a sample's primary hit contributes, before its shadow ray is answered.
struct Shaded {
  Vec3 direct, amb, mask, albedo, normal, position;
  float depth, s;
  float mu, mv;        ///< where the sun's term looked the mask up (LightMask::lookup_position)
  bool interpolative;
  bool looked_up;      ///< the sun's term goes through the mask (if not shadowed): mu, mv are set
  int shadow;  ///< index of its shadow ray, -1 = none (faces away); -2 = no hit
};
struct Scratch {
  std::vector<RTCRayHit> rays;
  std::vector<RTCRay> shadow_rays;
  std::vector<Shaded> shaded;
  std::vector<std::uint32_t> perm;
  std::vector<float> sun_u, sun_v;  ///< each sample's point on the sun's disk
};

/// One frame, a row at a time: what every row reads (the scene, the view, the sun's frame
/// and sampling, the AOV layout) and writes (the image, the rays traced per row).
struct FrameRenderer {
  const Scene& scene;
  const View& view;
  const RenderOptions& options;
  const LightMask* mask;
  const std::vector<const MeshColors*>& shown;  ///< per object: the brightness shown, null = Lambert
  RTCScene rtc;
  float epsilon;
  int W, H, spp;
  Vec3 sun_dir, sun_right, sun_up;
  float sun_radius;
  Vec3 irradiance;
  int nx, ny;
  const int* offset;  ///< [kGroups]: each AOV group's first channel, -1 = not computed
  int channels;
  Image& out;
  std::vector<std::uint64_t>& primary;
  std::vector<std::uint64_t>& shadow;
  /// sun_samples(): each row's sunlit samples (no pixels written; interpolative hits not shaded).
  std::vector<std::vector<Renderer::SunSample>>* collect;

  /// One row: all its primary rays traced as one coherent stream, then all its shadow rays.
  void render_row(int y, Scratch& sc) const {
    const std::size_t n = std::size_t(W) * std::size_t(spp);
    make_primary_rays(y, sc);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect1M(rtc, &context, sc.rays.data(), unsigned(n), sizeof(RTCRayHit));

    for (std::size_t k = 0; k < n; ++k) {
      shade(k, sc);
    }
    if (!sc.shadow_rays.empty()) {
      rtcOccluded1M(rtc, &context, sc.shadow_rays.data(), unsigned(sc.shadow_rays.size()), sizeof(RTCRay));
    }

    if (collect) {
      collect_samples(y, sc);
    } else {
      write_pixels(y, sc);
    }
    primary[std::size_t(y)] = n;
    shadow[std::size_t(y)] = sc.shadow_rays.size();
  }

  /// Row y's primary rays, spp per pixel (stratified, the sun's disk points shuffled against
  /// the pixel's), and their points on the sun's disk.
  void make_primary_rays(int y, Scratch& sc) const {
    const std::size_t n = std::size_t(W) * std::size_t(spp);
    sc.rays.resize(n);
    sc.shaded.resize(n);
    sc.shadow_rays.clear();
    sc.perm.resize(std::size_t(spp));
    sc.sun_u.resize(n);
    sc.sun_v.resize(n);
    float* sun_u = sc.sun_u.data();
    float* sun_v = sc.sun_v.data();
    for (int x = 0; x < W; ++x) {
      Rng rng(options.seed, kPixelStream, std::uint64_t(y) * std::uint64_t(W) + std::uint64_t(x));
      for (int i = 0; i < spp; ++i) sc.perm[std::size_t(i)] = std::uint32_t(i);
      for (int i = spp - 1; i > 0; --i) std::swap(sc.perm[std::size_t(i)], sc.perm[rng.uniform_int(std::uint64_t(i + 1))]);
      for (int i = 0; i < spp; ++i) {
        const std::size_t k = std::size_t(x) * std::size_t(spp) + std::size_t(i);
        float jx = 0.5f, jy = 0.5f, su = 0.5f, sv = 0.5f;
        if (spp > 1) {
          jx = (float(i % nx) + rng.uniform_float()) / float(nx);
          jy = (float(i / nx) + rng.uniform_float()) / float(ny);
          const int p = int(sc.perm[std::size_t(i)]);
          su = (float(p % nx) + rng.uniform_float()) / float(nx);
          sv = (float(p / nx) + rng.uniform_float()) / float(ny);
        }
        sun_u[k] = su;
        sun_v[k] = sv;
        make_view_ray(sc.rays[k].ray, view, W, H, float(x) + jx, float(y) + jy);
        sc.rays[k].hit.geomID = RTC_INVALID_GEOMETRY_ID;
        sc.rays[k].hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      }
    }
  }

  /// Shades sample k's primary hit, queueing its shadow ray when the sun may light it.
  void shade(std::size_t k, Scratch& sc) const {
    const RTCRayHit& rh = sc.rays[k];
    Shaded& sh = sc.shaded[k];
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
      sh.shadow = -2;
      return;
    }
    const Vec3 dir{rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z};
    const SceneObject& obj = scene.objects[rh.hit.geomID];
    const auto& tri = obj.mesh.triangles[rh.hit.primID];
    const float b1 = rh.hit.u, b2 = rh.hit.v, b0 = 1.0f - b1 - b2;
    const Vec3 p0 = obj.mesh.vertices[tri[0]], p1 = obj.mesh.vertices[tri[1]], p2 = obj.mesh.vertices[tri[2]];
    const Vec3 P = p0 * b0 + p1 * b1 + p2 * b2;
    Vec3 ng = normalize(cross(p1 - p0, p2 - p0));
    if (dot(ng, dir) > 0) ng = -ng;
    Vec3 ns = normalize(obj.mesh.normals[tri[0]] * b0 + obj.mesh.normals[tri[1]] * b1 + obj.mesh.normals[tri[2]] * b2);
    if (!(length(ns) > 0.5f)) ns = ng;
    if (dot(ns, ng) < 0) ns = -ns;
    float tu = 0, tv = 0;
    if (obj.mesh.has_uvs()) {
      const auto& uv0 = obj.mesh.uvs[tri[0]];
      const auto& uv1 = obj.mesh.uvs[tri[1]];
      const auto& uv2 = obj.mesh.uvs[tri[2]];
      tu = uv0[0] * b0 + uv1[0] * b1 + uv2[0] * b2;
      tv = uv0[1] * b0 + uv1[1] * b1 + uv2[1] * b2;
    }
    const InterpolativeMaterial* im = obj.material.interpolative ? &*obj.material.interpolative : nullptr;
    sh.interpolative = false;
    sh.looked_up = false;
    Vec3 albedo = obj.material.albedo;
    if (im) {
      // Lambert view: the moderate colour as albedo, lit as usual.
      const Rgb mid = im->colour(0.5f, tu, tv);
      albedo = {srgb_to_linear(mid[0]), srgb_to_linear(mid[1]), srgb_to_linear(mid[2])};
    } else if (!obj.material.texture.empty()) {
      albedo = albedo * sample_texture(obj.material.texture, tu, tv);
    }
    if (collect && im && options.brightness != BrightnessView::Lambert) {  // no sun term
      sh.shadow = -1;
      sh.direct = Vec3{};
      sh.interpolative = true;
      return;
    }
    sh.position = P;
    sh.mask = mask ? mask->at(P) : Vec3{1, 1, 1};
    sh.depth = dot(P - view.position, view.forward);
    sh.normal = ns;
    sh.s = 0;
    if (im && options.brightness != BrightnessView::Lambert) {
      // Brightness, not light: the colour between the three textures, no lighting.
      const MeshColors& mc = *shown[rh.hit.geomID];
      sh.s = std::clamp(mc.lookup_uv(rh.hit.primID, b1, b2), 0.0f, 1.0f);
      const Rgb c = im->colour(sh.s, tu, tv);
      sh.albedo = {srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2])};
      sh.amb = sh.albedo;  // the whole colour, as "ambient": no sun term
      sh.direct = Vec3{};
      sh.shadow = -1;
      sh.interpolative = true;
      return;
    }
    const float t_sky = 0.5f * (1.0f + ns.y);
    sh.amb = albedo * (scene.ambient.ground * (1 - t_sky) + scene.ambient.sky * t_sky);
    sh.albedo = albedo;
    sh.shadow = -1;
    sh.direct = Vec3{};
    float dx = 0, dy = 0;
    if (sun_radius > 0) concentric_disk(sc.sun_u[k], sc.sun_v[k], dx, dy);
    const Vec3 l = sun_radius > 0 ? normalize(sun_dir + (sun_right * dx + sun_up * dy) * sun_radius) : sun_dir;
    const float cos_l = dot(ns, l);
    if (cos_l > 0 && dot(ng, l) > 0) {
      sh.direct = albedo * irradiance * (cos_l / kPiF);
      sh.shadow = int(sc.shadow_rays.size());
      sc.shadow_rays.emplace_back();
      make_ray(sc.shadow_rays.back(), P + ng * epsilon, l);
      if (mask && offset[9] >= 0) {
        mask->lookup_position(P, sh.mu, sh.mv);
        sh.looked_up = true;
      }
    }
  }

  /// Row y's sunlit samples (Renderer::sun_samples).
  void collect_samples(int y, const Scratch& sc) const {
    std::vector<Renderer::SunSample>& row = (*collect)[std::size_t(y)];
    row.clear();
    for (int x = 0; x < W; ++x) {
      for (int i = 0; i < spp; ++i) {
        const Shaded& sh = sc.shaded[std::size_t(x) * std::size_t(spp) + std::size_t(i)];
        if (sh.shadow < 0 || sc.shadow_rays[std::size_t(sh.shadow)].tfar < 0) continue;
        if (!(sh.direct.x > 0 || sh.direct.y > 0 || sh.direct.z > 0)) continue;
        row.push_back({std::uint32_t(y) * std::uint32_t(W) + std::uint32_t(x), sh.position});
      }
    }
  }

  /// Row y's pixels: each AOV the mean of its samples.
  void write_pixels(int y, const Scratch& sc) const {
    const float inf = std::numeric_limits<float>::infinity();
    for (int x = 0; x < W; ++x) {
      Vec3 beauty{}, sun{}, sun_unmasked{}, ambient{}, mask_seen{}, albedo_sum{}, normal_sum{};
      float hits = 0, depth = inf, s_sum = 0, s_hits = 0, u_sum = 0, v_sum = 0, lookups = 0;
      for (int i = 0; i < spp; ++i) {
        const Shaded& sh = sc.shaded[std::size_t(x) * std::size_t(spp) + std::size_t(i)];
        if (sh.shadow == -2) {
          beauty += scene.render.background;
          continue;
        }
        const bool lit = sh.shadow >= 0 && sc.shadow_rays[std::size_t(sh.shadow)].tfar >= 0;
        const Vec3 direct = lit ? sh.direct : Vec3{};
        const Vec3 masked = direct * sh.mask;
        beauty += masked + sh.amb;
        sun += masked;
        sun_unmasked += direct;
        if (lit && sh.looked_up) {
          u_sum += sh.mu;
          v_sum += 1.0f - sh.mv;
          lookups += 1;
        }
        ambient += sh.amb;
        mask_seen += sh.mask;
        albedo_sum += sh.albedo;
        normal_sum += sh.normal;
        hits += 1;
        depth = std::min(depth, sh.depth);
        if (sh.interpolative) {
          s_sum += sh.s;
          s_hits += 1;
        }
      }
      const float k = 1.0f / float(spp);
      float* px = &out.pixels[(std::size_t(y) * W + x) * std::size_t(channels)];
      const Vec3 nrm = offset[6] >= 0 ? normalize(normal_sum) : Vec3{};
      const Vec3 values[] = {beauty * k, sun * k, sun_unmasked * k, ambient * k, mask_seen * k, albedo_sum * k, nrm};
      for (int a = 0; a < 7; ++a) {  // the colour groups and N, in AovGroups order
        if (offset[a] < 0) continue;
        px[offset[a]] = values[a].x;
        px[offset[a] + 1] = values[a].y;
        px[offset[a] + 2] = values[a].z;
      }
      if (offset[0] >= 0) px[offset[0] + 3] = hits * k;  // beauty.A
      if (offset[7] >= 0) px[offset[7]] = depth;
      if (offset[8] >= 0) {
        px[offset[8]] = s_sum * k;
        px[offset[8] + 1] = s_hits * k;
      }
      if (offset[9] >= 0) {
        px[offset[9]] = lookups > 0 ? u_sum / lookups : 0.0f;
        px[offset[9] + 1] = lookups > 0 ? v_sum / lookups : 0.0f;
        px[offset[9] + 2] = lookups * k;
      }
    }
  }
};

// The render options' size and samples checked (Renderer::render and sun_samples).
void check_size(const RenderOptions& options) {
  const int W = options.width, H = options.height, spp = options.spp;
  if (W < 1 || H < 1 || W > kMaxRenderSize || H > kMaxRenderSize) {
    throw Error("render size " + std::to_string(W) + "x" + std::to_string(H) + ": width and height must be in [1, " +
                std::to_string(kMaxRenderSize) + "]");
  }
  if (spp < 1 || spp > kMaxSpp) {
    throw Error("spp " + std::to_string(spp) + " is out of range [1, " + std::to_string(kMaxSpp) + "]");
  }
}

// What every camera sample of a frame shares: the sun's basis and disk, its irradiance and
// the nx x ny strata of a pixel's spp samples.
struct SunSampling {
  Vec3 dir, right, up;
  float radius = 0;  ///< 0 at 1 spp (no disk); core/sun.h
  Vec3 irradiance;
  int nx = 1, ny = 1;
};

SunSampling sun_sampling(const Scene& scene, int spp) {
  SunSampling s;
  s.dir = normalize(scene.sun.direction);
  camera_basis(s.dir, std::abs(s.dir.y) < 0.9f ? Vec3{0, 1, 0} : Vec3{1, 0, 0}, s.right, s.up);
  s.radius = spp > 1 ? sun_disk_radius(scene.sun.angular_diameter) : 0.0f;
  s.irradiance = scene.sun.colour * scene.sun.intensity;
  s.nx = int(std::ceil(std::sqrt(double(spp))));
  s.ny = (spp + s.nx - 1) / s.nx;
  return s;
}

}  // namespace

Image Renderer::render(const View& view, const RenderOptions& options, const LightMask* mask, RenderStats* stats,
                       const Job& job) {
  check_size(options);
  const int W = options.width, H = options.height, spp = options.spp;
  // The brightness each interpolative object shows (null: Lambert), f_s brought up to date.
  std::vector<const MeshColors*> shown(impl_->scene->objects.size(), nullptr);
  if (options.brightness != BrightnessView::Lambert) {
    for (std::size_t g = 0; g < shown.size(); ++g) {
      const auto& im = impl_->scene->objects[g].material.interpolative;
      if (!im) continue;
      shown[g] = options.brightness == BrightnessView::Edited && im->has_edits ? &im->samples
                                                                              : &impl_->refresh_brightness(g, mask);
    }
  }
  const Impl& m = *impl_;
  const Scene& scene = *m.scene;
  if ((options.aovs & kAovsAll) == 0 || (options.aovs & ~unsigned(kAovsAll)) != 0) {
    throw Error("render: the AOV selection " + std::to_string(options.aovs) + " names no AOV group or unknown ones");
  }
  int offset[kGroups];
  const int channels = group_offsets(options.aovs, offset);
  Image out(W, H, channels);
  out.channel_names = aov_channel_names(options.aovs);

  const SunSampling sun = sun_sampling(scene, spp);

  std::vector<std::uint64_t> primary(std::size_t(H), 0), shadow(std::size_t(H), 0);
  std::vector<Scratch> scratch(std::size_t(m.pool.size()));

  const FrameRenderer frame{scene, view, options, mask, shown, m.rtc, m.epsilon, W, H, spp, sun.dir, sun.right,
                            sun.up, sun.radius, sun.irradiance, sun.nx, sun.ny, offset, channels, out, primary, shadow, nullptr};

  // Bands of rows; the token is polled before every row, so a cancellation stops each
  // thread within one row. Rows done are then a prefix [0, rows_done) plus, in the last
  // band, some rows after it: those are cleared, so the image is exactly the prefix.
  const int band = std::max(1, m.pool.size() * 4);
  std::vector<unsigned char> row_done(std::size_t(H), 0);
  int rows_done = 0;
  bool cancelled = false;
  for (int y0 = 0; y0 < H && !cancelled; y0 += band) {
    const int rows = std::min(band, H - y0);
    impl_->pool.parallel_for(std::size_t(rows), [&](std::size_t i, int worker) {
      if (job.cancelled()) return;
      frame.render_row(y0 + int(i), scratch[std::size_t(worker)]);
      row_done[std::size_t(y0) + i] = 1;
    });
    while (rows_done < H && row_done[std::size_t(rows_done)]) ++rows_done;
    if (rows_done < y0 + rows) {
      cancelled = true;
      const std::size_t row_floats = std::size_t(W) * std::size_t(channels);  // the image's channels (options.aovs)
      std::fill(out.pixels.begin() + std::ptrdiff_t(std::size_t(rows_done) * row_floats), out.pixels.end(), 0.0f);
    } else {
      job.report(double(rows_done) / double(H), "row " + std::to_string(rows_done) + "/" + std::to_string(H));
    }
  }
  if (stats) {
    for (int y = 0; y < rows_done; ++y) {
      stats->primary_rays += primary[std::size_t(y)];
      stats->shadow_rays += shadow[std::size_t(y)];
    }
    stats->rows_done = rows_done;
    stats->complete = rows_done == H;
  }
  return out;
}

std::vector<Renderer::SunSample> Renderer::sun_samples(const View& view, const RenderOptions& options,
                                                       RenderStats* stats, const Job& job) {
  check_size(options);
  const int W = options.width, H = options.height, spp = options.spp;
  const Impl& m = *impl_;
  const Scene& scene = *m.scene;
  const std::vector<const MeshColors*> shown(scene.objects.size(), nullptr);  // not looked up
  int offset[kGroups];
  const int channels = group_offsets(kAovsSun, offset);
  Image out;  // no pixels are written
  const SunSampling sun = sun_sampling(scene, spp);
  std::vector<std::uint64_t> primary(std::size_t(H), 0), shadow(std::size_t(H), 0);
  std::vector<Scratch> scratch(std::size_t(m.pool.size()));
  std::vector<std::vector<SunSample>> rows(static_cast<std::size_t>(H));
  const FrameRenderer frame{scene, view, options, nullptr, shown, m.rtc, m.epsilon, W, H, spp, sun.dir, sun.right,
                            sun.up, sun.radius, sun.irradiance, sun.nx, sun.ny, offset, channels, out, primary, shadow, &rows};
  const int band = std::max(1, m.pool.size() * 4);
  for (int y0 = 0; y0 < H; y0 += band) {
    const int count = std::min(band, H - y0);
    m.pool.parallel_for(std::size_t(count), [&](std::size_t i, int worker) {
      if (job.cancelled()) return;
      frame.render_row(y0 + int(i), scratch[std::size_t(worker)]);
    });
    if (job.cancelled()) throw Error("interrupted: the camera's samples were not all traced", ErrorKind::Interrupted);
    job.report(double(y0 + count) / double(H), "row " + std::to_string(y0 + count) + "/" + std::to_string(H));
  }
  std::size_t total = 0;
  for (const auto& r : rows) total += r.size();
  std::vector<SunSample> samples;
  samples.reserve(total);
  for (auto& r : rows) {
    samples.insert(samples.end(), r.begin(), r.end());
    std::vector<SunSample>().swap(r);
  }
  if (stats) {
    for (int y = 0; y < H; ++y) {
      stats->primary_rays += primary[std::size_t(y)];
      stats->shadow_rays += shadow[std::size_t(y)];
    }
    stats->rows_done = H;
    stats->complete = true;
  }
  return samples;
}

Lighting Renderer::Impl::lighting(const LightMask* mask) const {
  Lighting lighting;
  DirectionalLight sun;
  const Vec3 d = normalize(scene->sun.direction);
  sun.direction = {-d.x, -d.y, -d.z};
  sun.intensity = 1.0f;
  if (mask) {
    sun.mask = [mask](const Vec3& p) {
      const Vec3 v = mask->at({p[0], p[1], p[2]});
      return (v.x + v.y + v.z) / 3.0f;
    };
  }
  lighting.directional.push_back(sun);
  for (const BrightnessLight& l : scene->lights) {
    if (l.point) {
      PointLight p;
      p.position = {l.position.x, l.position.y, l.position.z};
      p.intensity = l.intensity;
      p.inverse_square = l.inverse_square;
      lighting.points.push_back(p);
    } else {
      DirectionalLight dl;
      dl.direction = {-l.direction.x, -l.direction.y, -l.direction.z};
      dl.intensity = l.intensity;
      lighting.directional.push_back(dl);
    }
  }
  lighting.ray_offset = epsilon;
  lighting.two_sided = true;  // shadow rays decide: the far side of a closed surface is occluded
  RTCScene scene_bvh = rtc;
  lighting.visibility = [scene_bvh](const Vec3& o, const Vec3& dir, float max_distance) {
    RTCIntersectContext ray_context;
    rtcInitIntersectContext(&ray_context);
    RTCRay r;
    make_ray(r, {o[0], o[1], o[2]}, {dir[0], dir[1], dir[2]}, max_distance);
    rtcOccluded1(scene_bvh, &ray_context, &r);
    return r.tfar >= 0 ? 1.0f : 0.0f;
  };
  return lighting;
}

const MeshColors& Renderer::Impl::refresh_brightness(std::size_t g, const LightMask* mask, const Job& job) {
  CHIARO_CHECK_OP(g, <, scene->objects.size());
  const auto& im = scene->objects[g].material.interpolative;
  if (!im) throw Error("object '" + scene->objects[g].name + "' does not have the interpolative material");
  if (im->samples.face_count() == 0) {
    throw Error("object '" + scene->objects[g].name + "': its interpolative material has no samples (prepare_interpolative)");
  }
  if (brightness.objects.size() < scene->objects.size()) brightness.objects.resize(scene->objects.size());
  BrightnessCache::Entry& entry = brightness.objects[g];
  BrightnessInputs in = inputs_of(*scene, *im, mask);
  if (entry.valid && same_inputs(entry.from, in)) return entry.values;
  const Lighting light = lighting(mask);
  if (!entry.valid || entry.from.layout != in.layout || entry.from.samples != in.samples) entry.values = im->samples;
  entry.valid = false;  // until the values are in (an exception leaves it invalid)
  entry.values.set_values(chiaro::initialise_brightness(im->samples, im->curve, light, pool, job));
  entry.from = std::move(in);
  entry.valid = true;
  ++brightness.computations;
  return entry.values;
}

bool Renderer::Impl::brightness_current(std::size_t g, const LightMask* mask) const {
  if (g >= brightness.objects.size() || !brightness.objects[g].valid) return false;
  const auto& im = scene->objects[g].material.interpolative;
  return im && same_inputs(brightness.objects[g].from, inputs_of(*scene, *im, mask));
}

void Renderer::initialise_brightness(const LightMask* mask, const Job& job) {
  // Progress over the samples of the objects whose f_s is out of date.
  Impl& m = *impl_;
  std::vector<std::size_t> stale;
  double total = 0.0, before = 0.0;
  for (std::size_t g = 0; g < m.scene->objects.size(); ++g) {
    if (!m.scene->objects[g].material.interpolative || m.brightness_current(g, mask)) continue;
    stale.push_back(g);
    total += double(m.scene->objects[g].material.interpolative->samples.sample_count());
  }
  for (std::size_t g : stale) {
    const double count = double(m.scene->objects[g].material.interpolative->samples.sample_count());
    m.refresh_brightness(g, mask, total > 0.0 ? job.part(before / total, (before + count) / total) : job);
    before += count;
  }
  if (total == 0.0) job.report(1.0, "no interpolative samples");
}

const std::vector<float>& Renderer::default_brightness(std::size_t object, const LightMask* mask) {
  if (object >= impl_->scene->objects.size()) {
    throw Error("default brightness: object " + std::to_string(object) + " is not in the scene (" +
                std::to_string(impl_->scene->objects.size()) + " objects)");
  }
  return impl_->refresh_brightness(object, mask).values();
}

std::uint64_t Renderer::brightness_computations() const { return impl_->brightness.computations; }

Renderer::Pick Renderer::pick(const View& view, int width, int height, float x, float y) const {
  const Impl& m = *impl_;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  make_view_ray(rh.ray, view, width, height, x, y);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(m.rtc, &context, &rh);
  Pick p;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return p;
  p.hit = true;
  p.object = rh.hit.geomID;
  p.triangle = rh.hit.primID;
  p.u = rh.hit.u;
  p.v = rh.hit.v;
  const TriangleMesh& mesh = m.scene->objects[p.object].mesh;
  const auto& t = mesh.triangles[p.triangle];
  p.position = mesh.vertices[t[0]] * (1 - p.u - p.v) + mesh.vertices[t[1]] * p.u + mesh.vertices[t[2]] * p.v;
  return p;
}

std::vector<int> Renderer::object_ids(const View& view, int width, int height) const {
  std::vector<int> ids(std::size_t(width) * std::size_t(height), 0);
  impl_->pool.parallel_for(std::size_t(height), [&](std::size_t y, int) {
    for (int x = 0; x < width; ++x) {
      const Pick p = pick(view, width, height, float(x) + 0.5f, float(y) + 0.5f);
      ids[y * std::size_t(width) + std::size_t(x)] = p.hit ? int(p.object) + 1 : 0;
    }
  });
  return ids;
}

std::string id_colour(std::size_t object) {
  static const char* kFirst[] = {"#ff0000", "#00ff00", "#0000ff", "#ffff00", "#ff00ff", "#00ffff", "#ffffff"};
  if (object < 7) return kFirst[object];
  // Further objects: hues by the golden angle, full saturation, value 0.6.
  const double hue = std::fmod(double(object - 7) * 137.50776, 360.0) / 60.0;
  const int sector = int(hue) % 6;
  const double f = hue - std::floor(hue), v = 0.6;
  const double rgb[6][3] = {{v, v * f, 0}, {v * (1 - f), v, 0}, {0, v, v * f}, {0, v * (1 - f), v}, {v * f, 0, v}, {v, 0, v * (1 - f)}};
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", int(std::lround(rgb[sector][0] * 255)), int(std::lround(rgb[sector][1] * 255)),
                int(std::lround(rgb[sector][2] * 255)));
  return buf;
}

Image id_mask(const std::vector<int>& ids, int width, int height) {
  Image out(width, height, 3, 0.0f);
  std::vector<Rgb> colours;
  for (std::size_t p = 0; p < ids.size(); ++p) {
    if (ids[p] == 0) continue;
    const std::size_t k = std::size_t(ids[p] - 1);
    while (colours.size() <= k) colours.push_back(parse_colour(id_colour(colours.size()), "id colour"));
    for (int c = 0; c < 3; ++c) out.pixels[p * 3 + c] = colours[k][std::size_t(c)];
  }
  return out;
}

Image beauty_srgb(const Image& aovs) {
  // beauty.R/G/B are the first channels of every image that holds them (AovGroups).
  CHIARO_CHECK(aovs.channels >= 4 && !aovs.channel_names.empty() && aovs.channel_names[0] == "beauty.R");
  const std::size_t stride = std::size_t(aovs.channels);
  Image out(aovs.width, aovs.height, 3);
  for (std::size_t p = 0; p < std::size_t(aovs.width) * aovs.height; ++p) {
    for (int k = 0; k < 3; ++k) out.pixels[p * 3 + k] = linear_to_srgb(aovs.pixels[p * stride + kBeauty + k]);
  }
  return out;
}

std::vector<std::string> exr_channel_names() {
  std::vector<std::string> names{"R", "G", "B", "A"};
  for (std::string& n : aov_channel_names()) names.push_back(std::move(n));
  return names;
}

Image exr_image(const Image& aovs) {
  CHIARO_CHECK_OP(aovs.channels, ==, int(kAovChannels));
  constexpr int kOut = 4 + kAovChannels;
  Image out(aovs.width, aovs.height, kOut);
  out.channel_names = exr_channel_names();
  for (std::size_t p = 0; p < std::size_t(aovs.width) * aovs.height; ++p) {
    const float* in = &aovs.pixels[p * kAovChannels];
    float* o = &out.pixels[p * kOut];
    for (int k = 0; k < 4; ++k) o[k] = in[kBeauty + k];  // beauty.R/G/B/A are channels 0-3
    std::copy(in, in + kAovChannels, o + 4);
  }
  return out;
}

void write_aov_exr(const std::string& path, const Image& aovs, bool half) {
  const Image exr = exr_image(aovs);
  std::vector<bool> types(exr.channel_names.size(), half);
  for (std::size_t c = 0; c < types.size(); ++c) {
    const std::string& n = exr.channel_names[c];
    if (n == "Z" || n.rfind("N.", 0) == 0 || n.rfind("gobo_uv.", 0) == 0) types[c] = false;
  }
  write_exr(path, exr, types);
}

void write_render_image(const std::string& path, const Image& aovs, bool half) {
  if (lower_extension(path) == ".exr") {
    write_aov_exr(path, aovs, half);
  } else {
    write_image(path, beauty_srgb(aovs));
  }
}

}  // namespace chiaro::render
