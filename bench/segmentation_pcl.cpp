// The paper's segmentation pipeline in PCL (Sect. II-A: normals from a 5 cm neighbourhood, a
// normal filter, Euclidean cluster extraction, a convex hull per cluster), side by side with
// this project's segmentation on the same 4 x 4 m map at 1 cm, both judged against the analytic
// ground truth by the same evaluation. Built only when PCL is found.
//
//   bench_segmentation_pcl [--json FILE] [--repeats N] [--threads N]
//
// `footfall bench segmentation` runs this executable when it is present.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include <pcl/features/normal_3d_omp.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/surface/convex_hull.h>

#include <fmt/format.h>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/plane.hpp"
#include "footfall/core/robot.hpp"
#include "footfall/terrain/benchmark.hpp"
#include "footfall/terrain/regions.hpp"
#include "footfall/terrain/segmentation.hpp"
#include "footfall/core/memory.hpp"

using namespace footfall;
using namespace footfall::terrain;

namespace {

/// Heightmap -> regions the way the paper's code lineage did it, with the same thresholds as
/// this project's configuration where the two share one (slope, segment size, floor removal,
/// foot shrinkage over the heading interval).
RegionSet pclSegmentation(const Heightmap& map, const TerrainConfig& config, int threads) {
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  const double res = map.geometry.resolution_m;
  Cloud::Ptr cloud(new Cloud);
  cloud->reserve(static_cast<std::size_t>(map.height.size()));
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      const float z = map.height(r, c);
      if (!std::isfinite(z)) continue;
      const Eigen::Vector2d xy = map.geometry.cellCenter(r, c);
      cloud->push_back(pcl::PointXYZ(static_cast<float>(xy.x()), static_cast<float>(xy.y()), z));
    }

  // Normals from a 5 cm radius.
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(static_cast<unsigned>(threads));
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(config.normal_radius_m);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);

  // Normal filter: near-horizontal surfaces only.
  const double cos_max_slope = std::cos(degToRad(config.max_slope_deg));
  Cloud::Ptr flat(new Cloud);
  flat->reserve(cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (std::isfinite(normals[i].normal_z) && std::abs(normals[i].normal_z) >= cos_max_slope) flat->push_back((*cloud)[i]);

  // Euclidean clusters: 1.5 cells, so diagonal neighbours join and a height difference of
  // more than ~1 cm between neighbouring cells separates.
  pcl::search::KdTree<pcl::PointXYZ>::Ptr flat_tree(new pcl::search::KdTree<pcl::PointXYZ>);
  flat_tree->setInputCloud(flat);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(1.5 * res);
  ec.setMinClusterSize(std::max(3, static_cast<int>(config.min_segment_area_m2 / (res * res))));
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(flat_tree);
  ec.setInputCloud(flat);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);

  // Per cluster: plane, floor removal, convex hull in xy, foot shrinkage.
  RegionSet out;
  out.frame = map.frame;
  const ConvexPolygon2 patch = contactPatch(FootConfig{});
  const double h = config.course_heading_rad, w = config.yaw_half_range_rad;
  for (const auto& cluster : clusters) {
    std::vector<Eigen::Vector3d> points;
    points.reserve(cluster.indices.size());
    for (int i : cluster.indices) points.push_back((*flat)[static_cast<std::size_t>(i)].getVector3fMap().cast<double>());
    PlaneFit fit;
    try {
      fit = fitPlane(points);
    } catch (const Error&) {
      continue;  // collinear cluster
    }
    double mean_z = 0.0;
    for (const auto& p : points) mean_z += p.z();
    mean_z /= static_cast<double>(points.size());
    if (config.remove_ground && std::abs(mean_z - config.ground_height_m) <= config.ground_tolerance_m &&
        fit.plane.tiltRad() <= degToRad(5.0))
      continue;
    Cloud::Ptr projected(new Cloud);
    projected->reserve(points.size());
    for (const auto& p : points) projected->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.0f));
    pcl::ConvexHull<pcl::PointXYZ> hull;
    hull.setInputCloud(projected);
    hull.setDimension(2);
    Cloud vertices;
    hull.reconstruct(vertices);
    std::vector<Eigen::Vector2d> xy;
    for (const auto& v : vertices) xy.emplace_back(v.x, v.y);
    const ConvexPolygon2 poly = ConvexPolygon2::fromVertices(xy);
    if (poly.empty() || poly.area() < config.min_region_area_m2) continue;
    const FootHalfspaces fh = shrinkForFoot(poly, patch, h - w, h + w);
    if (footCentreSet(fh, h).empty()) continue;
    SafeRegion region;
    region.id = static_cast<int>(out.regions.size());
    region.plane = fit.plane;
    region.polygon = poly;
    region.A = fh.A;
    region.b = fh.b;
    region.yaw_min_rad = h - w;
    region.yaw_max_rad = h + w;
    region.area_m2 = poly.area();
    region.mean_observations = 0.0;
    out.regions.push_back(std::move(region));
  }
  return out;
}

int run(int argc, char** argv) {
  SegmentationBenchOptions options;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail(ErrorCategory::Input, "{} needs a value", arg);
      return argv[++i];
    };
    if (arg == "--json") json_path = value();
    else if (arg == "--repeats") options.repeats = std::stoi(value());
    else if (arg == "--threads") options.threads = std::stoi(value());
    else fail(ErrorCategory::Input, "unknown argument '{}' (usage: bench_segmentation_pcl [--json F] [--repeats N] [--threads N])", arg);
  }
  const SegmentationBenchScene scene = segmentationBenchScene(options);
  // Interleaved runs, so both pipelines see the same machine load.
  PipelineFigures ours, pcl;
  ours.name = "footfall";
  pcl.name = "pcl";
  SegmentationResult ours_last;
  RegionSet pcl_last;
  for (int i = 0; i < options.repeats; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    ours_last = segmentTerrain(scene.map, scene.config, FootConfig{});
    ours.run_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    t0 = std::chrono::steady_clock::now();
    pcl_last = pclSegmentation(scene.map, scene.config, options.threads);
    pcl.run_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  evaluatePipeline(ours, ours_last.regions, scene, options);
  evaluatePipeline(pcl, pcl_last, scene, options);
  const auto j = segmentationBenchJson(scene, options, ours, &pcl);
  std::cout << fmt::format("{:<10} {:>10} {:>8} {:>16} {:>13} {:>9}\n", "pipeline", "ms_p50", "regions", "unsupported_m2", "unsupported", "coverage");
  for (const PipelineFigures* f : {&ours, &pcl})
    std::cout << fmt::format("{:<10} {:10.2f} {:8d} {:16.4f} {:13.4f} {:9.3f}\n", f->name, f->ms_p50, f->regions, f->unsupported_area_m2,
                             f->unsupported_fraction, f->coverage);
  std::cout << fmt::format("speedup (pcl / footfall): {:.1f}x on a {} x {} map, {} threads\n", pcl.ms_p50 / ours.ms_p50,
                           scene.map.geometry.rows, scene.map.geometry.cols, options.threads);
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << j.dump(2) << "\n";
    if (!f) fail(ErrorCategory::Io, "cannot write '{}'", json_path);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  footfall::retainFreedHeapMemory();  // the same allocator settings as the footfall side
  try {
    return run(argc, argv);
  } catch (const Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return e.category() == ErrorCategory::Input || e.category() == ErrorCategory::Config ? 2 : 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
