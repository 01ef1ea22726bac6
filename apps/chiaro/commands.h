// chiaro CLI — each command registers its subcommand and returns its action, which
// returns -1 when its subcommand was not selected.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "chiaro/pattern/pattern_file.h"
#include "chiaro/core/image.h"
#include "chiaro/soften/params.h"

namespace chiaro::cli {

std::function<int()> register_pattern(CLI::App& app);
std::function<int()> register_soften(CLI::App& app);
std::function<int()> register_animate(CLI::App& app);
std::function<int()> register_render(CLI::App& app);
std::function<int()> register_lightview(CLI::App& app);
std::function<int()> register_shade(CLI::App& app);
std::function<int()> register_paint(CLI::App& app);
std::function<int()> register_composite(CLI::App& app);

// Shared by pattern and soften (cmd_soften.cpp).
void require_image_extension(const std::string& path, const std::string& option);
void write_mask_image(const std::string& path, const Image& mask, int depth);
void prepare_layers_out(const std::string& dir);
/// Assigns missing layers/colours in `instances`, renders the soft mask and writes it.
void render_soft_outputs(const SoftenParams& params, const Pattern& pattern, std::vector<ShapeInstance>& instances,
                         int width, int height, int threads, const std::string& output, int depth,
                         const std::string& layers_out);

}  // namespace chiaro::cli
