// chiaro-studio — the studio app: a window over the studio's model (src/studio). See
// README.md ("Studio") and docs/studio.md.
#include <GLFW/glfw3.h>
#include <GL/gl.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <deque>
#include <optional>
#include <sstream>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "app.h"
#include "chiaro/core/atomic_file.h"
#include "chiaro/core/context.h"
#include "chiaro/core/error.h"
#include "chiaro/studio/studio.h"
#include "gl_util.h"

namespace {

using chiaro::Error;
using chiaro::ErrorKind;
using nlohmann::json;
namespace fs = std::filesystem;

constexpr int kWidth = 1280, kHeight = 800;

struct Options {
  std::string project = "studio-project";
  std::string replay, screenshot, frame_stats;
  bool quit = false, headless = false, bench_start = false;
  double bench_seconds = 0.0;
  std::string bench_tab, bench_view;
  std::vector<std::string> test_drags;
  int threads = 2;
};

std::string resolve(const std::string& project, const std::string& path) {
  const fs::path p(path);
  return p.is_absolute() ? path : (fs::path(project) / p).string();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5));
  return v[i];
}

/// The frame-time figures (--frame-stats): every frame's work (events to swap) and the
/// interval between frames, over the frames drawn while an optimisation ran.
struct FrameStats {
  std::vector<double> work_ms, interval_ms, all_work_ms;
  std::vector<double> refresh_ms, build_ms;  ///< snapshot + textures; ImGui frame built (the rest: GL draw + swap)
  double breeze_fps = 0.0;  ///< the last figure while the breeze played
  std::vector<int> breeze_frames;  ///< the breeze frame numbers shown, in order
  std::uint64_t shot_mask_uploads = 0;  ///< masks the Shot tab uploaded (each one re-lit the shot)
  void write(const std::string& path, double iterations_per_s, int threads) const {
    json j{{"frames", all_work_ms.size()},
           {"running_frames", work_ms.size()},
           {"work_median_ms", percentile(work_ms, 0.5)},
           {"work_p99_ms", percentile(work_ms, 0.99)},
           {"refresh_median_ms", percentile(refresh_ms, 0.5)},
           {"build_median_ms", percentile(build_ms, 0.5)},
           {"interval_median_ms", percentile(interval_ms, 0.5)},
           {"interval_p99_ms", percentile(interval_ms, 0.99)},
           {"interval_max_ms", interval_ms.empty() ? 0.0 : *std::max_element(interval_ms.begin(), interval_ms.end())},
           {"iterations_per_s", iterations_per_s},
           {"breeze_fps", breeze_fps},
           {"breeze_frames", breeze_frames},
           {"shot_mask_uploads", shot_mask_uploads},
           {"threads", threads}};
    chiaro::write_text_file(path, j.dump(2) + "\n");
  }
};

int run_headless(const Options& o, chiaro::ExecutionContext& ctx) {
  chiaro::studio::Studio studio(o.project, ctx, chiaro::studio::Studio::Mode::Replay);
  studio.replay(o.replay, [](const json& a) {
    if (a.value("do", "") == "screenshot")
      throw Error("studio: a \"screenshot\" action needs a window: replay without --headless (under xvfb-run)");
  });
  chiaro::studio::Document doc;
  studio.snapshot(doc);
  if (!doc.message.empty()) std::cerr << "chiaro-studio: " << doc.message << "\n";
  return 0;
}

struct Glfw {
  Glfw() {
    glfwSetErrorCallback([](int code, const char* what) { std::fprintf(stderr, "glfw error %d: %s\n", code, what); });
    if (!glfwInit())
      throw Error("studio: cannot open a window (no display?); run under xvfb-run, or replay with --headless",
                  ErrorKind::Io);
  }
  ~Glfw() { glfwTerminate(); }
};

/// The studio's window: 1280x800, OpenGL 3.3 core, not resizable; vsync unless replaying.
GLFWwindow* open_window(const Options& o) {
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  GLFWwindow* window = glfwCreateWindow(kWidth, kHeight, "chiaro studio", nullptr, nullptr);
  if (window == nullptr) throw Error("studio: cannot create a 1280x800 OpenGL 3.3 core window", ErrorKind::Io);
  glfwMakeContextCurrent(window);
  glfwSwapInterval(o.replay.empty() ? 1 : 0);
  return window;
}

/// ImGui on the window, for the lifetime of this object (which then destroys the window).
struct ImGuiSession {
  GLFWwindow* w;
  explicit ImGuiSession(GLFWwindow* window) : w(window) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // fixed layout: nothing to remember
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 330");
  }
  ~ImGuiSession() {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(w);
  }
  ImGuiSession(const ImGuiSession&) = delete;
  ImGuiSession& operator=(const ImGuiSession&) = delete;
};

// Synthetic input (--test-drag): one step a frame, applied over GLFW's mouse state.
struct Step {
  json view;  ///< a view to apply, or null for a mouse step
  double x = 0, y = 0;
  bool down = false;
  bool close = false;   ///< press the window's close button
  std::string widget;   ///< the mouse over this widget (App::widget_position), not at x, y
};

/// The steps of the --test-drag specs, in order.
std::deque<Step> test_steps(const std::vector<std::string>& test_drags) {
  std::deque<Step> steps;
  auto mouse_at = [](double x, double y, bool down) {
    Step st;
    st.x = x;
    st.y = y;
    st.down = down;
    return st;
  };
  for (const std::string& spec : test_drags) {
    std::istringstream in(spec);
    std::string head, tok;
    in >> head;
    if (head == "close") {  // "close save|discard|cancel": the close button, then that button of the dialog
      std::string choice;
      in >> choice;
      if (choice != "save" && choice != "discard" && choice != "cancel")
        throw Error("--test-drag: \"close " + choice + "\": save, discard or cancel");
      Step close;
      close.close = true;
      steps.push_back(close);
      for (bool down : {false, false, true, false, false}) {  // hover, press, release
        Step click;
        click.widget = "close/" + choice;
        click.down = down;
        steps.push_back(click);
      }
      continue;
    }
    json view{{"tab", head.substr(0, head.find('/'))}};
    if (head.find('/') != std::string::npos) view["tool"] = head.substr(head.find('/') + 1);
    Step show;
    show.view = view;
    steps.push_back(show);
    std::vector<std::array<double, 2>> pts;
    while (in >> tok) {
      const auto comma = tok.find(',');
      if (comma == std::string::npos) throw Error("--test-drag: \"" + tok + "\" is not x,y");
      pts.push_back({std::stod(tok.substr(0, comma)), std::stod(tok.substr(comma + 1))});
    }
    if (pts.empty()) throw Error("--test-drag: no points in \"" + spec + "\"");
    steps.push_back(mouse_at(pts[0][0], pts[0][1], false));
    for (const auto& p : pts) steps.push_back(mouse_at(p[0], p[1], true));
    steps.push_back(mouse_at(pts.back()[0], pts.back()[1], false));
    steps.push_back(mouse_at(pts.back()[0], pts.back()[1], false));
  }
  return steps;
}

/// Draws the app's frames into the window (the caller swaps), with a synthetic mouse step
/// over GLFW's mouse state when one is set.
struct Painter {
  GLFWwindow* window;
  chiaro::studio_app::App& app;
  std::optional<Step> mouse;
  double refresh_ms = 0, build_ms = 0;  // the last frame's parts (--frame-stats)

  Painter(GLFWwindow* w, chiaro::studio_app::App& a) : window(w), app(a) {}

  void draw() {
    const double t0 = glfwGetTime();
    app.refresh();
    const double t1 = glfwGetTime();
    refresh_ms = (t1 - t0) * 1e3;
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    if (mouse) {
      float sx = 0, sy = 0;
      if (mouse->widget.empty() ? app.guide_to_screen(mouse->x, mouse->y, sx, sy)
                                : app.widget_position(mouse->widget, sx, sy)) {
        ImGui::GetIO().MousePos = ImVec2(sx, sy);
        ImGui::GetIO().MouseDown[0] = mouse->down;
      }
    }
    ImGui::NewFrame();
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    app.frame(fw, fh);
    ImGui::Render();
    build_ms = (glfwGetTime() - t1) * 1e3;
    glViewport(0, 0, fw, fh);
    glClearColor(38 / 255.0f, 38 / 255.0f, 42 / 255.0f, 1.0f);  // the canvas's background (app.cpp)
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }

  void screenshot(const std::string& path) {
    app.settle(30.0);
    for (int i = 0; i < 3; ++i) {  // layout settles (tab switches take a frame)
      glfwPollEvents();
      draw();
      if (i == 2) {
        int fw = 0, fh = 0;
        glfwGetFramebufferSize(window, &fw, &fh);
        const fs::path parent = fs::path(path).parent_path();
        if (!parent.empty()) fs::create_directories(parent);
        chiaro::studio_app::write_screenshot(path, fw, fh);
      }
      glfwSwapBuffers(window);
    }
  }
};

/// The interactive frames until the app exits (or the test steps, or --bench-seconds, end);
/// their times for --frame-stats.
FrameStats run_frames(const Options& o, chiaro::studio::Studio& studio, chiaro::studio_app::App& app, Painter& painter,
                      std::deque<Step>& steps) {
  GLFWwindow* window = painter.window;
  FrameStats stats;
  const double t_begin = glfwGetTime();
  double t_prev = t_begin;
  const bool testing = !steps.empty();
  int frames = 0, idle_frames = 0;
  while (!app.should_exit()) {
    painter.mouse.reset();
    if (testing && ++frames > 3) {  // the canvas is placed after the first frames
      if (!steps.empty()) {
        Step st = steps.front();
        steps.pop_front();
        if (!st.view.is_null()) app.apply_view(st.view);
        else if (st.close) glfwSetWindowShouldClose(window, GLFW_TRUE);
        else painter.mouse = st;
      } else if (++idle_frames > 5) {
        studio.wait_idle();
        break;
      }
    }
    if (app.animating() || testing)
      glfwPollEvents();
    else
      glfwWaitEventsTimeout(0.1);
    const double t0 = glfwGetTime();
    if (glfwWindowShouldClose(window)) {
      glfwSetWindowShouldClose(window, GLFW_FALSE);
      app.request_close();
    }
    painter.draw();
    glfwSwapBuffers(window);
    const double t1 = glfwGetTime();
    const bool running = app.document().run == chiaro::studio::RunState::Running;
    stats.all_work_ms.push_back((t1 - t0) * 1e3);
    if (running) {
      stats.work_ms.push_back((t1 - t0) * 1e3);
      stats.refresh_ms.push_back(painter.refresh_ms);
      stats.build_ms.push_back(painter.build_ms);
      stats.interval_ms.push_back((t1 - t_prev) * 1e3);
    }
    t_prev = t1;
    if (app.breeze_fps() > 0) stats.breeze_fps = app.breeze_fps();
    if (o.bench_seconds > 0 && t1 - t_begin >= o.bench_seconds) break;
    if (app.animating()) {  // at most 60 frames/s: leave the cores to the workers
      const double wait = 1.0 / 60.0 - (glfwGetTime() - t0);
      if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    }
  }
  return stats;
}

int run_window(const Options& o, chiaro::ExecutionContext& ctx) {
  Glfw glfw;
  GLFWwindow* window = open_window(o);
  const ImGuiSession imgui(window);

  const bool replay = !o.replay.empty();
  chiaro::studio::Studio studio(o.project, ctx,
                                replay ? chiaro::studio::Studio::Mode::Replay : chiaro::studio::Studio::Mode::Interactive);
  chiaro::studio_app::App app(studio, ctx, replay);

  std::deque<Step> steps = test_steps(o.test_drags);
  Painter painter(window, app);

  // While replaying, the pointer (wherever the display left it) must not hover or click:
  // screenshots show the replayed state only.
  if (replay || !o.screenshot.empty()) ImGui::GetIO().ConfigFlags |= ImGuiConfigFlags_NoMouse;
  if (replay) {
    studio.replay(o.replay, [&](const json& a) {
      const std::string what = a.value("do", "");
      if (what == "view") {
        app.apply_view(a);
      } else if (what == "screenshot") {
        if (!a.contains("path") || !a["path"].is_string())
          throw Error(o.replay + ": a \"screenshot\" action needs \"path\" (a string)");
        painter.screenshot(resolve(o.project, a["path"].get<std::string>()));
      }
    });
  }
  if (!o.screenshot.empty()) painter.screenshot(o.screenshot);
  ImGui::GetIO().ConfigFlags &= ~ImGuiConfigFlags_NoMouse;
  if (o.quit) {
    app.refresh();
    if (!app.document().message.empty()) std::cerr << "chiaro-studio: " << app.document().message << "\n";
    return 0;
  }

  if (!o.bench_tab.empty()) app.apply_view(json{{"tab", o.bench_tab}});
  if (!o.bench_view.empty()) app.apply_view(json::parse(o.bench_view));
  if (o.bench_start) {
    studio.submit(json{{"do", "load_guide"}, {"path", "builtin:ellipse"}});
    studio.submit(json{{"do", "set"}, {"key", "pattern.max_iterations"}, {"value", 0}});
    studio.submit(json{{"do", "start"}, {"fresh", true}, {"region", false}});
  }
  FrameStats stats = run_frames(o, studio, app, painter, steps);
  stats.breeze_frames = app.breeze_frames_shown();
  stats.shot_mask_uploads = app.shot_mask_uploads();
  if (!o.frame_stats.empty()) stats.write(o.frame_stats, app.document().iterations_per_s, ctx.threads());
  // The worker applies what is queued (a Save or Discard of the close dialog) before the
  // Studio goes: stop a run, then wait for the queue.
  app.refresh();
  if (app.document().run != chiaro::studio::RunState::Idle) studio.submit(json{{"do", "stop"}});
  studio.wait_idle();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App cli{
      "chiaro-studio: paint a guide, watch the pattern optimise live, touch up leaves, preview the soft mask and the "
      "breeze.\nA project is a folder of the files the chiaro CLI reads and writes (docs/studio.md); every action "
      "is logged to PROJECT/actions.json and can be replayed."};
  cli.add_option("PROJECT", o.project, "the project folder (created when missing or empty)")
      ->capture_default_str();
  cli.add_option("--replay", o.replay, "replay an action log (JSON) into PROJECT, each action at its recorded iteration");
  cli.add_option("--screenshot", o.screenshot, "after the replay, write the window to this PNG");
  cli.add_flag("--quit", o.quit, "exit after the replay (and --screenshot) instead of staying open");
  cli.add_flag("--headless", o.headless, "replay without a window or OpenGL (needs --replay; no screenshots)");
  cli.add_option("--threads", o.threads, "threads of the execution context, the UI's included (0 = all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, chiaro::ThreadPool::kMaxThreads));
  // Benchmark hooks (bench/studio_frames.sh), hidden from --help.
  cli.add_option("--frame-stats", o.frame_stats, "write frame-time figures (JSON) at exit")->group("");
  cli.add_flag("--bench-start", o.bench_start, "start an unbounded optimisation at once")->group("");
  cli.add_option("--bench-seconds", o.bench_seconds, "exit after this many seconds, discarding changes")->group("");
  cli.add_option("--test-drag", o.test_drags,
                 "synthetic input, then exit: a drag on the canvas \"TAB[/TOOL] x,y x,y ...\" (guide pixels), or "
                 "\"close save|discard|cancel\" (the close button, then that button of the dialog)")
      ->group("");
  cli.add_option("--bench-tab", o.bench_tab, "show this tab (as a \"view\" action's tab)")->group("");
  cli.add_option("--bench-view", o.bench_view, "apply this \"view\" action (JSON object) at the start")->group("");
  CLI11_PARSE(cli, argc, argv);
  try {
    if (o.headless && o.replay.empty()) throw Error("--headless needs --replay LOG");
    if (o.headless && !o.screenshot.empty()) throw Error("--screenshot needs a window: drop --headless");
    chiaro::ExecutionContext ctx(o.threads);
    return o.headless ? run_headless(o, ctx) : run_window(o, ctx);
  } catch (const Error& e) {
    std::cerr << "chiaro-studio: error: " << e.what() << "\n";
    return e.kind() == ErrorKind::Io ? 3 : e.kind() == ErrorKind::Interrupted ? 130 : 2;
  } catch (const std::exception& e) {
    std::cerr << "chiaro-studio: error: " << e.what() << "\n";
    return 1;
  }
}
