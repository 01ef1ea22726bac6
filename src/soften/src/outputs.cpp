#include "chiaro/soften/outputs.h"

#include <filesystem>

#include "chiaro/core/error.h"
#include "chiaro/core/image_write.h"

namespace chiaro {

std::vector<std::string> layer_output_paths(const std::string& dir, std::size_t layers, const std::string& output) {
  std::vector<std::string> files;
  if (dir.empty()) return files;
  const std::string ext = std::filesystem::path(output).extension().string();
  for (std::size_t l = 0; l < layers; ++l) {
    const std::string base = (std::filesystem::path(dir) / ("layer" + std::to_string(l))).string();
    files.push_back(base + "_sharp" + ext);
    files.push_back(base + "_soft" + ext);
  }
  return files;
}

SoftMask soften_pattern(const SoftenParams& params, const Pattern& pattern, std::vector<ShapeInstance>& instances,
                        int width, int height, ExecutionContext& context, bool keep_layers, const Job& job) {
  Softener softener(params, width, height, context, job);
  return soften_pattern(softener, pattern, instances, keep_layers, job);
}

SoftMask soften_pattern(Softener& softener, const Pattern& pattern, std::vector<ShapeInstance>& instances,
                        bool keep_layers, const Job& job) {
  assign_layers_and_colours(instances, softener.params(), pattern.params.seed);
  return softener.render(pattern.shapes, instances, pattern.params.shape_size, keep_layers, job);
}

void stage_soft_outputs(FileSet& files, const SoftMask& soft, const std::string& output, const std::string& layers_dir,
                        PixelDepth depth, const Job& job) {
  files.stage(output, [&](const std::string& tmp) { write_image(tmp, soft.mask, depth, job); });
  if (layers_dir.empty()) return;
  CHIARO_CHECK(soft.sharp.size() == soft.soft.size() && !soft.sharp.empty());
  const std::vector<std::string> paths = layer_output_paths(layers_dir, soft.sharp.size(), output);
  for (std::size_t l = 0; l < soft.sharp.size(); ++l) {
    files.stage(paths[2 * l], [&](const std::string& tmp) { write_image(tmp, soft.sharp[l], depth, job); });
    files.stage(paths[2 * l + 1], [&](const std::string& tmp) { write_image(tmp, soft.soft[l], depth, job); });
  }
}

}  // namespace chiaro
