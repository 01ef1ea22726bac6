// chiaro CLI — each command registers its subcommand and returns its action, which
// returns -1 when its subcommand was not selected.
#pragma once

#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/context.h"
#include "chiaro/core/image.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/render/scene.h"
#include "chiaro/soften/params.h"

namespace chiaro::cli {

std::function<int()> register_pattern(CLI::App& app);
std::function<int()> register_soften(CLI::App& app);
std::function<int()> register_animate(CLI::App& app);
std::function<int()> register_render(CLI::App& app);
std::function<int()> register_lightview(CLI::App& app);
std::function<int()> register_shot(CLI::App& app);
std::function<int()> register_shade(CLI::App& app);
std::function<int()> register_paint(CLI::App& app);
std::function<int()> register_composite(CLI::App& app);
std::function<int()> register_studio(CLI::App& app);
std::function<int()> register_farm(CLI::App& app);
/// Registers every command on `app` (and refuse_empty_values); returns their actions.
std::vector<std::function<int()>> register_commands(CLI::App& app);

// Shared by pattern and soften (cmd_soften.cpp).
void require_image_extension(const std::string& path, const std::string& option);
void write_mask_image(const std::string& path, const Image& mask, int depth);
/// Checks that --layers-out DIR can be made (its parent exists and is writable); creates nothing.
void check_layers_out(const std::string& dir);
/// Creates --layers-out DIR (after every input was checked).
void prepare_layers_out(const std::string& dir);
/// The files --layers-out writes for `layers` layers of an `output` mask, as outputs.
std::vector<NamedPath> layer_files(const std::string& dir, std::size_t layers, const std::string& output);
/// --scene SCENE.toml: the source of the sun's angular diameter and the mask plane's width.
CLI::Option* add_scene_setup_option(CLI::App* cmd, std::string& scene);
/// The positional PATTERN.json of soften and animate (required).
CLI::Option* add_pattern_argument(CLI::App* cmd, std::string& pattern);
/// --mask-depth 8 or 16 (default 8), the bit depth of PNG/TIFF masks, with `help`.
CLI::Option* add_mask_depth_option(CLI::App* cmd, int& depth, const std::string& help = "PNG/TIFF bit depth");
/// Assigns missing layers/colours in `instances`, renders the soft mask and stages it
/// (and the layers) into `files`, on the command's context; `job` as soften_pattern's.
void render_soft_outputs(const SoftenParams& params, const Pattern& pattern, std::vector<ShapeInstance>& instances,
                         int width, int height, ExecutionContext& context, const std::string& output, int depth,
                         const std::string& layers_out, FileSet& files, const Job& job = {});

// Shared by render, lightview, shade and paint (cmd_render.cpp).
/// The files a scene reads (the scene file, meshes, textures, brightness, a single sun.mask).
std::vector<NamedPath> scene_inputs(const render::Scene& scene, const std::string& scene_file);
/// The camera --camera names (a missing one is the flag's error), else the scene's default.
const render::Camera& camera_of(const render::Scene& scene, const std::string& name);

}  // namespace chiaro::cli
