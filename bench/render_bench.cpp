// Renderer throughput: million rays per second (primary + shadow) and seconds per frame
// on a scene of two copies of the lion statue of ../shared/data (126,678 triangles with
// the ground), lit through a light mask.
//
// With the interpolative material on the lions (about 1 M mesh-color samples): brightness
// initialisation with Embree shadows, one brush dab through a camera pick, and a shade
// render of the same frame.
//
//   render_bench [--data DIR] [--size N] [--spp N] [--threads N] [--frames N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "chiaro/core/error.h"
#include "chiaro/core/rng.h"
#include "chiaro/render/paint.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"

using namespace chiaro;
using namespace chiaro::render;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

Scene lion_scene(const std::string& data) {
  Scene s = builtin_scene();
  s.objects.resize(1);  // the ground
  const std::string lion = data + "/meshes/odedstein_lionstatue.obj";
  for (int k = 0; k < 2; ++k) {
    SceneObject o;
    o.name = "lion" + std::to_string(k);
    o.source = lion;
    o.mesh = load_mesh(lion);
    for (auto& v : o.mesh.vertices) v[0] += k == 0 ? -0.6f : 0.6f;
    o.material.albedo = {0.6f, 0.55f, 0.5f};
    s.objects.push_back(std::move(o));
  }
  Camera& c = s.cameras.front();
  c.position = {0.0f, 1.6f, 4.2f};
  c.forward = normalize(Vec3{0.0f, 0.8f, -0.2f} - c.position);
  c.fov = 40.0f;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = CHIARO_SHARED_DATA;
  int size = 1024, spp = 4, threads = 0, frames = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--data")) data = argv[i + 1];
    else if (!std::strcmp(argv[i], "--size")) size = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--spp")) spp = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
  }
  try {
    const bool real = std::filesystem::exists(data + "/meshes/odedstein_lionstatue.obj");
    if (!real) std::printf("note: %s not found; using the built-in scene instead\n", data.c_str());
    const Scene scene = real ? lion_scene(data) : builtin_scene();
    std::size_t triangles = 0;
    for (const auto& o : scene.objects) triangles += o.mesh.triangles.size();
    // A dappled mask: random grey cells, bilinearly filtered.
    Image m(256, 256, 1);
    Rng rng(7);
    for (float& v : m.pixels) v = float(rng.uniform());
    const LightMask mask(m, mask_frame(scene.sun, 1.0), scene.sun.gobo, "random");

    ExecutionContext context(threads);
    const auto t0 = std::chrono::steady_clock::now();
    Renderer renderer(scene, context);
    const double build = seconds_since(t0);
    RenderOptions o;
    o.width = o.height = size;
    o.spp = spp;
    const View view = camera_view(scene.cameras.front(), size, size);
    double best = 1e30;
    RenderStats stats;
    for (int f = 0; f < frames; ++f) {
      RenderStats s;
      const auto a = std::chrono::steady_clock::now();
      renderer.render(view, o, &mask, &s);
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
      if (t < best) {
        best = t;
        stats = s;
      }
    }
    const double rays = double(stats.primary_rays + stats.shadow_rays);
    std::printf("scene: %zu triangles (%s), BVH build %.3f s, %d threads\n", triangles,
                real ? "two lion statues + ground" : "built-in", build, renderer.threads());
    std::printf("frame %dx%d at %d spp: best of %d = %.3f s; %.2f M primary + %.2f M shadow rays; %.2f M rays/s\n", size,
                size, spp, frames, best, double(stats.primary_rays) / 1e6, double(stats.shadow_rays) / 1e6, rays / best / 1e6);

    // The interpolative material on both lions.
    Scene shaded = scene;
    std::size_t samples = 0;
    auto t = std::chrono::steady_clock::now();
    for (std::size_t i = 1; i < shaded.objects.size(); ++i) {
      InterpolativeMaterial im;
      im.spacing = real ? 5.02e-3f : 0.0f;
      prepare_interpolative(im, shaded.objects[i].mesh, "bench");
      samples += im.samples.sample_count();
      shaded.objects[i].material.interpolative = std::move(im);
    }
    const double build_samples = seconds_since(t);
    Renderer shader(shaded, context);
    double init = 1e30;
    const Vec3 sun = shaded.sun.direction;
    for (int f = 0; f < frames; ++f) {
      // The renderer recomputes f_s only when its inputs change: move the sun a little.
      shaded.sun.direction = f % 2 ? normalize(sun + Vec3{1e-3f, 0, 0}) : sun;
      t = std::chrono::steady_clock::now();
      shader.initialise_brightness(&mask);
      init = std::min(init, seconds_since(t));
    }
    shaded.sun.direction = sun;
    shader.initialise_brightness(&mask);
    std::printf("brightness: %zu samples (mesh colors built in %.3f s); initialisation with shadows and mask: best of %d = %.1f ms\n",
                samples, build_samples, frames, init * 1e3);
    // One dab through the camera: the pick ray and the brush.
    Stroke st;
    st.camera = shaded.cameras.front().name;
    st.width = st.height = size;
    st.radius = 0.05f;
    st.amount = 0.3f;
    st.alpha = 0.5f;
    const std::size_t target = 1;  // the first lion (or the built-in statue)
    std::size_t changed = 0, dabs = 0;
    double dab = 1e30;
    for (int k = 0; k < 50; ++k) {
      st.path = {{float(size) * (0.3f + 0.004f * float(k)), float(size) * 0.55f}};
      t = std::chrono::steady_clock::now();
      const PaintResult r = paint_strokes(shader, shaded, target, {st}, &mask);
      const double d = seconds_since(t);
      if (r.dabs) {
        dab = std::min(dab, d);
        changed += r.samples_changed;
        ++dabs;
      }
    }
    std::printf("dab: radius %.2f, %zu of 50 hit, %.0f samples changed per dab, best %.3f ms (pick + brush)\n", st.radius,
                dabs, dabs ? double(changed) / double(dabs) : 0.0, dab * 1e3);
    double shade = 1e30;
    for (int f = 0; f < frames; ++f) {
      t = std::chrono::steady_clock::now();
      shader.render(view, o, &mask);
      shade = std::min(shade, seconds_since(t));
    }
    std::printf("shade %dx%d at %d spp (edited view): best of %d = %.3f s\n", size, size, spp, frames, shade);
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
