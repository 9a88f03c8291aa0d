#include "footfall/io/heightmap_io.hpp"

#include <fstream>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"

namespace footfall::io {
namespace {

constexpr int kFormatVersion = 1;

std::string layerName(const std::filesystem::path& yaml_path, const char* layer) {
  return yaml_path.stem().string() + "." + layer + ".tiff";
}

void writeImage(const std::filesystem::path& file, const cv::Mat& image) {
  try {
    if (!cv::imwrite(file.string(), image)) fail(ErrorCategory::Io, "cannot write '{}'", file.string());
  } catch (const cv::Exception& e) {
    fail(ErrorCategory::Io, "cannot write '{}': {}", file.string(), e.what());
  }
}

cv::Mat readImage(const std::filesystem::path& file, int expected_type, int rows, int cols) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) fail(ErrorCategory::Input, "heightmap layer '{}' does not exist", file.string());
  cv::Mat image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) fail(ErrorCategory::Input, "heightmap layer '{}' is not a readable image", file.string());
  if (image.type() != expected_type)
    fail(ErrorCategory::Input, "heightmap layer '{}' has OpenCV type {}, expected {}", file.string(), image.type(), expected_type);
  if (image.rows != rows || image.cols != cols)
    fail(ErrorCategory::Input, "heightmap layer '{}' is {} x {}, the sidecar says {} x {}", file.string(), image.rows, image.cols,
         rows, cols);
  return image;
}

template <class T>
T required(const YAML::Node& root, const char* key, const std::filesystem::path& file) {
  const YAML::Node n = root[key];
  if (!n) fail(ErrorCategory::Input, "{}: missing key '{}'", file.string(), key);
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    fail(ErrorCategory::Input, "{}:{}: '{}' has the wrong type", file.string(), n.Mark().line + 1, key);
  }
}

}  // namespace

void writeHeightmap(const std::filesystem::path& yaml_path, const Heightmap& map) {
  map.validate();
  std::error_code ec;
  if (std::filesystem::exists(yaml_path, ec)) {
    std::ifstream in(yaml_path);
    std::string first;
    std::getline(in, first);
    if (first.rfind("footfall_heightmap:", 0) != 0)
      fail(ErrorCategory::Io, "refusing to overwrite '{}': it is not a footfall heightmap", yaml_path.string());
  }
  if (yaml_path.has_parent_path()) std::filesystem::create_directories(yaml_path.parent_path(), ec);
  const auto dir = yaml_path.parent_path();
  const int rows = map.geometry.rows, cols = map.geometry.cols;

  cv::Mat height;
  cv::eigen2cv(map.height, height);
  writeImage(dir / layerName(yaml_path, "height"), height);

  std::ostringstream y;
  y << "footfall_heightmap: " << kFormatVersion << "\n";
  y << "frame: \"" << map.frame << "\"\n";
  y << "resolution_m: " << fmt::format("{}", map.geometry.resolution_m) << "\n";
  y << "origin_xy_m: [" << fmt::format("{}, {}", map.geometry.origin.x(), map.geometry.origin.y()) << "]\n";
  y << "rows: " << rows << "\ncols: " << cols << "\nlayers:\n";
  y << "  height: " << layerName(yaml_path, "height") << "\n";
  if (map.variance.size() > 0) {
    cv::Mat variance;
    cv::eigen2cv(map.variance, variance);
    writeImage(dir / layerName(yaml_path, "variance"), variance);
    y << "  variance: " << layerName(yaml_path, "variance") << "\n";
  }
  if (map.observations.size() > 0) {
    cv::Mat obs(rows, cols, CV_16UC1);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) obs.at<uint16_t>(r, c) = static_cast<uint16_t>(std::clamp(map.observations(r, c), 0, 65535));
    writeImage(dir / layerName(yaml_path, "observations"), obs);
    y << "  observations: " << layerName(yaml_path, "observations") << "\n";
  }
  // Normals as three single-channel layers: OpenCV's TIFF writer alters 3-channel float data.
  const std::pair<const char*, const GridLayer*> normals[] = {
      {"normal_x", &map.normal_x}, {"normal_y", &map.normal_y}, {"normal_z", &map.normal_z}};
  if (map.normal_z.size() > 0) {
    for (const auto& [name, layer] : normals) {
      cv::Mat image;
      cv::eigen2cv(*layer, image);
      writeImage(dir / layerName(yaml_path, name), image);
      y << "  " << name << ": " << layerName(yaml_path, name) << "\n";
    }
  }
  writeTextFileAtomic(yaml_path, y.str());
}

Heightmap readHeightmap(const std::filesystem::path& yaml_path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(yaml_path, ec))
    fail(ErrorCategory::Input, "heightmap '{}' does not exist", yaml_path.string());
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path.string());
  } catch (const YAML::Exception& e) {
    fail(ErrorCategory::Input, "{}:{}: malformed YAML: {}", yaml_path.string(), e.mark.line + 1, e.msg);
  }
  if (!root.IsMap() || !root["footfall_heightmap"])
    fail(ErrorCategory::Input, "{}: not a footfall heightmap (no 'footfall_heightmap' key)", yaml_path.string());
  const int version = required<int>(root, "footfall_heightmap", yaml_path);
  if (version != kFormatVersion)
    fail(ErrorCategory::Input, "{}: heightmap format version {} is not supported (expected {})", yaml_path.string(), version,
         kFormatVersion);
  GridGeometry g;
  g.resolution_m = required<double>(root, "resolution_m", yaml_path);
  const auto origin = required<std::vector<double>>(root, "origin_xy_m", yaml_path);
  if (origin.size() != 2) fail(ErrorCategory::Input, "{}: origin_xy_m must have 2 entries", yaml_path.string());
  g.origin = Eigen::Vector2d(origin[0], origin[1]);
  g.rows = required<int>(root, "rows", yaml_path);
  g.cols = required<int>(root, "cols", yaml_path);
  try {
    g.validate();
  } catch (const Error& e) {
    fail(ErrorCategory::Input, "{}: {}", yaml_path.string(), e.what());
  }
  Heightmap map = Heightmap::allocate(g, root["frame"] ? root["frame"].as<std::string>() : "humanoid");
  const YAML::Node layers = root["layers"];
  if (!layers || !layers.IsMap() || !layers["height"])
    fail(ErrorCategory::Input, "{}: 'layers' must name at least the height layer", yaml_path.string());
  for (const auto& kv : layers) {
    const std::string key = kv.first.as<std::string>();
    if (key != "height" && key != "variance" && key != "observations" && key != "normal_x" && key != "normal_y" &&
        key != "normal_z")
      fail(ErrorCategory::Input, "{}:{}: unknown layer '{}'", yaml_path.string(), kv.first.Mark().line + 1, key);
  }
  const auto dir = yaml_path.parent_path();
  auto file = [&](const char* key) { return dir / layers[key].as<std::string>(); };
  cv::cv2eigen(readImage(file("height"), CV_32FC1, g.rows, g.cols), map.height);
  if (layers["variance"]) cv::cv2eigen(readImage(file("variance"), CV_32FC1, g.rows, g.cols), map.variance);
  if (layers["observations"]) {
    const cv::Mat obs = readImage(file("observations"), CV_16UC1, g.rows, g.cols);
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c) map.observations(r, c) = obs.at<uint16_t>(r, c);
  }
  const std::pair<const char*, GridLayer*> normals[] = {
      {"normal_x", &map.normal_x}, {"normal_y", &map.normal_y}, {"normal_z", &map.normal_z}};
  const int normal_layers = (layers["normal_x"] ? 1 : 0) + (layers["normal_y"] ? 1 : 0) + (layers["normal_z"] ? 1 : 0);
  if (normal_layers != 0 && normal_layers != 3)
    fail(ErrorCategory::Input, "{}: normals need all three layers normal_x, normal_y, normal_z", yaml_path.string());
  for (const auto& [name, layer] : normals)
    if (layers[name]) cv::cv2eigen(readImage(file(name), CV_32FC1, g.rows, g.cols), *layer);
  return map;
}

}  // namespace footfall::io
