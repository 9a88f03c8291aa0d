#include "footfall/io/stereo_dataset.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"

namespace footfall::io {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

void requireFile(const std::filesystem::path& file, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) fail(ErrorCategory::Input, "{} '{}' does not exist", what, file.string());
}

double parseNumber(const std::string& text, const std::filesystem::path& file, const std::string& key) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (trim(text.substr(used)).empty() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  fail(ErrorCategory::Input, "{}: '{}' is not a number: '{}'", file.string(), key, text);
}

Eigen::Matrix3d parseMatrix(const std::string& text, const std::filesystem::path& file, const std::string& key) {
  // "[ f 0 cx ; 0 f cy ; 0 0 1 ]"
  std::string t = text;
  for (char& c : t)
    if (c == '[' || c == ']' || c == ';') c = ' ';
  std::istringstream in(t);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) v.push_back(parseNumber(tok, file, key));
  if (v.size() != 9) fail(ErrorCategory::Input, "{}: '{}' must hold 9 numbers, has {}", file.string(), key, v.size());
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = v[static_cast<std::size_t>(i)];
  return m;
}

}  // namespace

cv::Mat readPfm(const std::filesystem::path& file) {
  requireFile(file, "PFM file");
  std::ifstream in(file, std::ios::binary);
  std::string magic;
  in >> magic;
  if (magic == "PF") fail(ErrorCategory::Input, "'{}' is a colour PFM; a single-channel disparity map is expected", file.string());
  if (magic != "Pf") fail(ErrorCategory::Input, "'{}' is not a PFM file (magic '{}')", file.string(), magic);
  long width = 0, height = 0;
  double scale = 0;
  in >> width >> height >> scale;
  if (!in || width <= 0 || height <= 0 || width > 100000 || height > 100000 || scale == 0)
    fail(ErrorCategory::Input, "'{}': malformed PFM header", file.string());
  in.get();  // the single whitespace byte after the scale
  const bool little = scale < 0;
  cv::Mat image(static_cast<int>(height), static_cast<int>(width), CV_32F);
  const std::size_t row_bytes = static_cast<std::size_t>(width) * sizeof(float);
  std::vector<char> row(row_bytes);
  const bool swap = little != (std::endian::native == std::endian::little);
  for (int r = 0; r < image.rows; ++r) {
    if (!in.read(row.data(), static_cast<std::streamsize>(row_bytes)))
      fail(ErrorCategory::Input, "'{}': PFM payload is shorter than {} x {} floats", file.string(), width, height);
    if (swap)
      for (std::size_t i = 0; i < row_bytes; i += 4) {
        std::swap(row[i], row[i + 3]);
        std::swap(row[i + 1], row[i + 2]);
      }
    // PFM rows run bottom to top.
    std::memcpy(image.ptr<float>(image.rows - 1 - r), row.data(), row_bytes);
  }
  return image;
}

void writePfm(const std::filesystem::path& file, const cv::Mat& image) {
  if (image.empty() || image.type() != CV_32FC1) fail(ErrorCategory::Input, "writePfm: need a non-empty CV_32FC1 image");
  std::string data = fmt::format("Pf\n{} {}\n-1\n", image.cols, image.rows);
  const std::size_t header = data.size();
  const std::size_t row_bytes = static_cast<std::size_t>(image.cols) * sizeof(float);
  data.resize(header + row_bytes * static_cast<std::size_t>(image.rows));
  for (int r = 0; r < image.rows; ++r) {
    char* dst = data.data() + header + row_bytes * static_cast<std::size_t>(image.rows - 1 - r);
    std::memcpy(dst, image.ptr<float>(r), row_bytes);
    if constexpr (std::endian::native != std::endian::little)
      for (std::size_t i = 0; i < row_bytes; i += 4) {
        std::swap(dst[i], dst[i + 3]);
        std::swap(dst[i + 1], dst[i + 2]);
      }
  }
  writeTextFileAtomic(file, data);
}

MiddleburyCalib readMiddleburyCalib(const std::filesystem::path& file) {
  requireFile(file, "Middlebury calib file");
  std::ifstream in(file);
  std::map<std::string, std::string> values;
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (trim(line).empty()) continue;
    if (eq == std::string::npos) fail(ErrorCategory::Input, "{}: line without '=': '{}'", file.string(), trim(line));
    values[trim(line.substr(0, eq))] = trim(line.substr(eq + 1));
  }
  auto get = [&](const std::string& key) -> const std::string& {
    const auto it = values.find(key);
    if (it == values.end()) fail(ErrorCategory::Input, "{}: missing key '{}'", file.string(), key);
    return it->second;
  };
  auto getInt = [&](const std::string& key) {
    const double v = parseNumber(get(key), file, key);
    if (v != std::floor(v)) fail(ErrorCategory::Input, "{}: '{}' must be an integer, got {}", file.string(), key, v);
    return static_cast<int>(v);
  };
  MiddleburyCalib c;
  c.cam0 = parseMatrix(get("cam0"), file, "cam0");
  c.cam1 = parseMatrix(get("cam1"), file, "cam1");
  c.doffs_px = parseNumber(get("doffs"), file, "doffs");
  c.baseline_mm = parseNumber(get("baseline"), file, "baseline");
  c.width = getInt("width");
  c.height = getInt("height");
  c.ndisp = getInt("ndisp");
  if (values.count("vmin")) c.vmin = getInt("vmin");
  if (values.count("vmax")) c.vmax = getInt("vmax");
  if (c.width <= 0 || c.height <= 0) fail(ErrorCategory::Input, "{}: image size must be positive", file.string());
  if (c.ndisp <= 0) fail(ErrorCategory::Input, "{}: ndisp must be positive, got {}", file.string(), c.ndisp);
  if (!(c.baseline_mm > 0)) fail(ErrorCategory::Input, "{}: baseline must be positive", file.string());
  return c;
}

std::vector<EurocFrame> readEurocCameraCsv(const std::filesystem::path& csv_file, bool existing_only) {
  requireFile(csv_file, "EuRoC camera csv");
  std::ifstream in(csv_file);
  std::vector<EurocFrame> frames;
  std::string line;
  int line_no = 0;
  const auto data_dir = csv_file.parent_path() / "data";
  while (std::getline(in, line)) {
    ++line_no;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const auto comma = line.find(',');
    if (comma == std::string::npos) fail(ErrorCategory::Input, "{}:{}: expected 'timestamp,filename'", csv_file.string(), line_no);
    EurocFrame f;
    try {
      std::size_t used = 0;
      f.timestamp_ns = std::stoll(line.substr(0, comma), &used);
      if (used != comma) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      fail(ErrorCategory::Input, "{}:{}: bad timestamp '{}'", csv_file.string(), line_no, line.substr(0, comma));
    }
    f.image = data_dir / trim(line.substr(comma + 1));
    std::error_code ec;
    if (existing_only && !std::filesystem::is_regular_file(f.image, ec)) continue;
    frames.push_back(std::move(f));
  }
  return frames;
}

std::vector<EurocStereoFrame> readEurocStereoFrames(const std::filesystem::path& mav0_dir) {
  const auto csv0 = mav0_dir / "cam0" / "data.csv", csv1 = mav0_dir / "cam1" / "data.csv";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(csv0, ec) || !std::filesystem::is_regular_file(csv1, ec))
    fail(ErrorCategory::Input, "'{}' is not a EuRoC mav0 folder (cam0/data.csv and cam1/data.csv expected)", mav0_dir.string());
  const auto left = readEurocCameraCsv(csv0), right = readEurocCameraCsv(csv1);
  std::map<std::int64_t, std::filesystem::path> right_by_time;
  for (const auto& f : right) right_by_time[f.timestamp_ns] = f.image;
  std::vector<EurocStereoFrame> pairs;
  for (const auto& f : left)
    if (const auto it = right_by_time.find(f.timestamp_ns); it != right_by_time.end())
      pairs.push_back({f.timestamp_ns, f.image, it->second});
  return pairs;
}

std::vector<std::pair<double, Eigen::Isometry3d>> readEurocGroundTruthCsv(const std::filesystem::path& csv_file) {
  std::ifstream in(csv_file);
  if (!in) fail(ErrorCategory::Input, "cannot read EuRoC ground truth '{}'", csv_file.string());
  std::vector<std::pair<double, Eigen::Isometry3d>> poses;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream row(line);
    std::int64_t t_ns = 0;
    double v[7];
    if (!(row >> t_ns)) fail(ErrorCategory::Input, "{}:{}: expected a timestamp in ns", csv_file.string(), line_no);
    for (double& x : v)
      if (!(row >> x) || !std::isfinite(x)) fail(ErrorCategory::Input, "{}:{}: expected p_x p_y p_z q_w q_x q_y q_z", csv_file.string(), line_no);
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) fail(ErrorCategory::Input, "{}:{}: quaternion of norm {:.4f}", csv_file.string(), line_no, q.norm());
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    poses.emplace_back(static_cast<double>(t_ns) * 1e-9, T);
  }
  return poses;
}

}  // namespace footfall::io
