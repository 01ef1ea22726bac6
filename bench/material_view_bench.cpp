// The material workspace's figures (Issue 14, bench/RESULTS.md): on a scene opened by
// mat_open in a fresh studio project (Mode::Replay: every action applied on this thread),
// with the app's viewport (apps/studio/material_view.cpp) drawing into its framebuffer:
//   redraw     one view of W x H, draw calls to glFinish (software GL under Xvfb), as the
//              app draws it (level of detail, automatic culling); alternately also at full
//              detail, two-sided (redraw_full_detail) and with every back face culled
//              (redraw_culled); *_cpu: process CPU time.
//              lod_difference: how the default frame differs from the full-detail one
//              (CHIARO_BENCH_SHOTS=DIR writes both as DIR/full.png and DIR/lod.png)
//   dab        the library's dab alone: render::paint_strokes of one position (pick + apply_dab)
//   dab_action Studio::submit of a one-position mat_stroke (the dab, the undo copy, the
//              published copy of the brightness, the log rewrite)
//   dab_screen dab_action + the view's refresh (snapshot, display values uploaded) + a redraw
//   curve      Studio::submit of a mat_curve move + refresh + redraw (a curve-drag step)
// Prints one JSON object.
//   material_view_bench SCENE [OBJECT] [W=1280] [H=800] [FRAMES=60]
#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"
#include "chiaro/render/paint.h"
#include "chiaro/studio/studio.h"
#include "material_view.h"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

/// CPU time of the whole process (every thread: llvmpipe's rasteriser thread included), ms:
/// on a loaded machine it shows the work, where the wall clock also shows the waiting.
double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

json figures(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto q = [&](double p) { return v.empty() ? 0.0 : v[std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5))]; };
  return json{{"n", v.size()}, {"median_ms", q(0.5)}, {"p99_ms", q(0.99)}, {"max_ms", v.empty() ? 0.0 : v.back()}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: material_view_bench SCENE [OBJECT] [W] [H] [FRAMES]\n");
    return 2;
  }
  const std::string scene = std::filesystem::absolute(argv[1]).string();
  const std::string object = argc > 2 ? argv[2] : "";
  const int w = argc > 3 ? std::stoi(argv[3]) : 1280, h = argc > 4 ? std::stoi(argv[4]) : 800;
  const int frames = argc > 5 ? std::stoi(argv[5]) : 60;
  try {
    if (!glfwInit()) throw std::runtime_error("no display (run under xvfb-run)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    GLFWwindow* window = glfwCreateWindow(w, h, "bench", nullptr, nullptr);
    if (!window) throw std::runtime_error("no GL 3.3 context");
    glfwMakeContextCurrent(window);
    const std::string dir = (std::filesystem::temp_directory_path() / ("chiaro_matbench_" + std::to_string(::getpid()))).string();
    std::filesystem::remove_all(dir);
    json out;
    {
      chiaro::ExecutionContext ctx(2);
      chiaro::studio::Studio studio(dir, ctx, chiaro::studio::Studio::Mode::Replay);
      const auto t_open = Clock::now();
      json open{{"do", "mat_open"}, {"scene", scene}};
      if (!object.empty()) open["object"] = object;
      studio.submit(open);
      out["open_ms"] = ms_since(t_open);
      chiaro::studio_app::MaterialView view(studio, [&](const json& a) { studio.submit(a); });
      const auto t_build = Clock::now();
      view.refresh();
      out["view_build_ms"] = ms_since(t_build);
      const auto& doc = view.document();
      out["samples"] = doc.geometry->samples.sample_count();
      std::size_t tris = 0;
      for (const auto& o : doc.geometry->objects) {
        tris += o.indices.size() / 3;
        out["objects"].push_back({{"name", o.name}, {"vertices", o.positions.size() / 3}, {"triangles", o.indices.size() / 3}});
      }
      out["scene_triangles"] = tris;
      out["size"] = {w, h};
      // What the level of detail changes: the frame at full detail against the default.
      {
        int iw = 0, ih = 0;
        view.set_lod(false);
        view.set_auto_cull(false);
        view.draw_timed(w, h);
        out["display_triangles_full"] = view.display_triangles();
        const std::vector<unsigned char> full = view.read_pixels(iw, ih);
        view.set_lod(true);
        view.set_auto_cull(true);
        view.draw_timed(w, h);
        out["display_triangles"] = view.display_triangles();
        const std::vector<unsigned char> lod = view.read_pixels(iw, ih);
        std::size_t over = 0;
        double sum = 0;
        int worst = 0;
        for (std::size_t p = 0; p < full.size() / 3; ++p) {
          int d = 0;
          for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(full[3 * p + std::size_t(c)]) - int(lod[3 * p + std::size_t(c)])));
          over += d > 8;
          sum += d;
          worst = std::max(worst, d);
        }
        out["lod_difference"] = {{"pixels_over_8_of_255", double(over) / double(full.size() / 3)},
                                 {"mean_of_255", sum / double(full.size() / 3)}, {"max_of_255", worst}};
        if (const char* shots = std::getenv("CHIARO_BENCH_SHOTS")) {
          for (const auto& [name, px] : {std::pair{"full", &full}, std::pair{"lod", &lod}}) {
            chiaro::Image im(iw, ih, 3);
            for (std::size_t q = 0; q < px->size(); ++q) im.pixels[q] = float((*px)[q]) / 255.0f;
            chiaro::write_image(std::string(shots) + "/" + name + ".png", im);
          }
        }
      }
      for (int i = 0; i < 3; ++i) view.draw_timed(w, h);  // warm
      // A B C A B C: the default view (level of detail), full detail, back-face culling.
      std::vector<double> redraw, redraw_cpu, full, full_cpu, culled, culled_cpu;
      for (int i = 0; i < 3 * frames; ++i) {
        const int variant = i % 3;
        view.set_lod(variant != 1);
        view.set_auto_cull(variant != 1);
        view.set_cull(variant == 2);
        const double c0 = cpu_ms();
        const double ms = view.draw_timed(w, h);
        (variant == 0 ? redraw : variant == 1 ? full : culled).push_back(ms);
        (variant == 0 ? redraw_cpu : variant == 1 ? full_cpu : culled_cpu).push_back(cpu_ms() - c0);
      }
      view.set_cull(false);
      view.set_lod(true);
      view.set_auto_cull(true);
      out["redraw"] = figures(redraw);
      out["redraw_cpu"] = figures(redraw_cpu);
      out["redraw_full_detail"] = figures(full);
      out["redraw_full_detail_cpu"] = figures(full_cpu);
      out["redraw_culled"] = figures(culled);
      out["redraw_culled_cpu"] = figures(culled_cpu);

      // Positions on the painted object: a grid over the view, kept where the pick hits it.
      std::vector<chiaro::Vec2> on;
      for (int y = 1; y < 40 && on.size() < 200; ++y)
        for (int x = 1; x < 40; ++x) {
          const float px = float(w) * float(x) / 40.0f, py = float(h) * float(y) / 40.0f;
          const auto p = studio.material().pick(px, py, w, h);
          if (p.hit && p.object == doc.geometry->painted) on.push_back({px, py});
        }
      out["positions_on_object"] = on.size();
      if (on.empty()) throw std::runtime_error("the painted object is not in view");
      const float radius = 0.02f * chiaro::length(doc.geometry->hi - doc.geometry->lo);
      studio.submit({{"do", "mat_brush"}, {"mode", "increase"}, {"radius", radius}, {"amount", 0.1}, {"alpha", 0.5}});
      // The library's dab alone, on a copy of the scene with its own renderer.
      {
        chiaro::render::Scene sc = *studio.material().scene();
        chiaro::render::Renderer rr(sc, ctx);
        chiaro::render::Stroke s;
        s.camera = "bench";
        chiaro::render::Camera cam = doc.camera;
        cam.name = "bench";
        sc.cameras.push_back(cam);
        s.width = w;
        s.height = h;
        s.radius = radius;
        s.amount = 0.1f;
        s.alpha = 0.5f;
        const std::size_t obj = doc.geometry->painted;
        (void)chiaro::render::paint_strokes(rr, sc, obj, {}, nullptr);  // f_s computed once
        std::vector<double> dab;
        for (std::size_t i = 0; i < on.size(); ++i) {
          s.path = {on[i]};
          const auto t = Clock::now();
          chiaro::render::paint_strokes(rr, sc, obj, {s}, nullptr);
          dab.push_back(ms_since(t));
        }
        out["dab"] = figures(dab);
      }
      std::vector<double> action, screen, refresh, screen_cpu;
      for (std::size_t i = 0; i < std::min<std::size_t>(on.size(), 100); ++i) {
        const auto t0 = Clock::now();
        const double c0 = cpu_ms();
        studio.submit({{"do", "mat_stroke"}, {"size", {w, h}}, {"path", {{on[i][0], on[i][1]}}}});
        action.push_back(ms_since(t0));
        const auto t1 = Clock::now();
        view.refresh();
        refresh.push_back(ms_since(t1));
        view.draw_timed(w, h);
        screen.push_back(ms_since(t0));
        screen_cpu.push_back(cpu_ms() - c0);
      }
      out["dab_screen_cpu"] = figures(screen_cpu);
      out["dab_action"] = figures(action);
      out["refresh_after_dab"] = figures(refresh);
      out["dab_screen"] = figures(screen);
      std::vector<double> curve;
      const int index = int(doc.curve.size() / 2);
      for (int i = 0; i < 60; ++i) {
        const auto t0 = Clock::now();
        studio.submit({{"do", "mat_curve"}, {"op", "move"}, {"index", index}, {"y", 0.3 + 0.4 * double(i % 10) / 10.0}});
        view.refresh();
        view.draw_timed(w, h);
        curve.push_back(ms_since(t0));
      }
      out["curve_step"] = figures(curve);
    }
    std::filesystem::remove_all(dir);
    glfwDestroyWindow(window);
    glfwTerminate();
    std::printf("%s\n", out.dump(1).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "material_view_bench: %s\n", e.what());
    return 1;
  }
}
