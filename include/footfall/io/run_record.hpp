#pragma once
// The record of one closed-loop run (the `walk` output folder, docs/formats.md "Run record"):
//   metrics.json                 summary figures (RunMetrics)
//   plans.jsonl                  one JSON object per replanning (ReplanRecord), one per line
//   footsteps.json               executed steps with their safety check (ExecutedStep)
//   heightmap.yaml (+ TIFFs)     the final fused heightmap
//   ground_truth_heightmap.yaml  optional: the course sampled on the same grid
//   lidar_heightmap.yaml         optional: the simulated LIDAR heightmap
//   regions.json                 the final safe-region set
//   trajectory.txt               body pose over time, TUM style (t x y z qx qy qz qw)
//   camera_trajectory.txt        optional: camera pose over time, same format
// Plain value structs; readers throw Error(Input) naming the file (and line for the
// line-oriented files) of the first bad value.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "footfall/core/footstep.hpp"
#include "footfall/core/heightmap.hpp"
#include "footfall/core/json.hpp"
#include "footfall/core/region.hpp"

namespace footfall::io {

/// p50 / p95 / max of a latency distribution, milliseconds.
struct LatencySummary {
  double p50_ms = 0.0;
  double p95_ms = 0.0;
  double max_ms = 0.0;
};

/// Height error of a map against ground truth inside the footstep regions (metres).
struct MapErrorSummary {
  double mean_m = 0.0;   ///< signed mean (map - ground truth)
  double std_m = 0.0;
  double p95_m = 0.0;    ///< 95th percentile of |error|
  double coverage = 0.0; ///< fraction of mask cells with a known map height
  std::size_t cells = 0; ///< cells that entered the statistics
};

struct RunMetrics {
  std::string course;
  std::string perception;  ///< "stereo", "lidar" or "gt"
  long long seed = 0;
  bool completed = false;
  int steps = 0;
  int unsafe_steps = 0;
  int stops = 0;
  int late_plans = 0;
  double distance_m = 0.0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double mean_speed_mps = 0.0;
  LatencySummary latency_ms;                      ///< liftoff -> validated plan
  std::map<std::string, LatencySummary> stage_ms; ///< per pipeline stage
  std::optional<MapErrorSummary> map_error_m;     ///< perception map vs ground truth
  std::optional<MapErrorSummary> lidar_map_error_m;
  double state_drift_m = 0.0;
  /// Horizontal and vertical field of view of the head camera (drawn as a frustum).
  double camera_fov_x_deg = 80.0;
  double camera_fov_y_deg = 80.0;
  /// Any further keys found in (or to be written to) metrics.json, kept verbatim.
  Json extra = Json::object();
};

struct SolverStats {
  std::string solver;     ///< e.g. "miqp-bnb", "lattice-astar"
  std::string status;     ///< e.g. "optimal", "feasible", "infeasible", "timeout"
  int nodes = 0;          ///< branch-and-bound nodes (0 when not applicable)
  double gap = 0.0;       ///< relative optimality gap at termination
};

/// One replanning at a foot liftoff (paper Algorithm 1).
struct ReplanRecord {
  int index = 0;
  double time_s = 0.0;                     ///< simulated time of the liftoff
  Side swing_side = Side::Left;            ///< the foot that lifted off
  std::vector<Footstep> predicted_stance;  ///< stance predicted at the next double support
  std::optional<Eigen::Vector3d> goal;     ///< navigation goal used
  RegionSet regions;                       ///< regions the planner saw
  FootstepPlan plan;                       ///< the plan (cost, optimality, solve time inside)
  SolverStats solver;
  double latency_ms = 0.0;                 ///< liftoff -> validated plan
  std::map<std::string, double> stage_ms;  ///< e.g. "segmentation", "planning"
  bool accepted = false;                   ///< valid and in time: it replaced the queue
  bool late = false;                       ///< finished after the swing foot landed
  bool vantage = false;                    ///< planned towards a point behind (backing away from a dead end)
  bool used_footholds = false;             ///< the plan failed on the regions and was retried with stance footholds
  std::optional<Eigen::Isometry3d> T_world_camera;  ///< camera pose at the snapshot
};

/// Safety of one executed step against ground truth (DESIGN.md §7).
struct StepSafety {
  double supported_fraction = 1.0;  ///< fraction of the sole area on the surface
  double height_error_m = 0.0;      ///< planned vs true surface height at the sole centre
  double normal_error_deg = 0.0;    ///< planned vs true surface normal
  bool safe = true;
};

struct ExecutedStep {
  int index = 0;
  double time_s = 0.0;   ///< touchdown time
  Footstep step;         ///< where the foot landed, in the world (the true face's normal)
  /// The step as planned and commanded, in the humanoid frame (the state estimate's, which
  /// drifts from the world): what the safety check compares with the truth under `step`.
  std::optional<Footstep> commanded;
  int plan_index = -1;   ///< replanning that produced it (-1: initial stance)
  StepSafety safety;
};

struct TrajectorySample {
  double time_s = 0.0;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
};

struct RunRecord {
  RunMetrics metrics;
  std::vector<ReplanRecord> replans;
  std::vector<ExecutedStep> steps;
  Heightmap heightmap;
  std::optional<Heightmap> ground_truth;
  std::optional<Heightmap> lidar;
  RegionSet regions;
  std::vector<TrajectorySample> trajectory;
  std::vector<TrajectorySample> camera_trajectory;  ///< empty = not recorded
};

// File names inside a run folder.
inline constexpr const char* kMetricsFile = "metrics.json";
inline constexpr const char* kPlansFile = "plans.jsonl";
inline constexpr const char* kFootstepsFile = "footsteps.json";
inline constexpr const char* kHeightmapFile = "heightmap.yaml";
inline constexpr const char* kGroundTruthHeightmapFile = "ground_truth_heightmap.yaml";
inline constexpr const char* kLidarHeightmapFile = "lidar_heightmap.yaml";
inline constexpr const char* kRegionsFile = "regions.json";
inline constexpr const char* kTrajectoryFile = "trajectory.txt";
inline constexpr const char* kCameraTrajectoryFile = "camera_trajectory.txt";

// JSON of the pieces (the `source` strings name the file and line in error messages).
Json footstepToJson(const Footstep& step);
Footstep footstepFromJson(const Json& j, const std::string& where);
Json metricsToJson(const RunMetrics& metrics);
RunMetrics metricsFromJson(const Json& j, const std::string& source = kMetricsFile);
Json replanToJson(const ReplanRecord& replan);
ReplanRecord replanFromJson(const Json& j, const std::string& source);
Json footstepsToJson(const std::vector<ExecutedStep>& steps);
std::vector<ExecutedStep> footstepsFromJson(const Json& j, const std::string& source = kFootstepsFile);

// Single files. Writers are atomic (temporary + rename) and create the folder.
void writeMetrics(const std::filesystem::path& file, const RunMetrics& metrics);
RunMetrics readMetrics(const std::filesystem::path& file);
void writePlans(const std::filesystem::path& file, const std::vector<ReplanRecord>& replans);
/// Errors name "<file>:<line>".
std::vector<ReplanRecord> readPlans(const std::filesystem::path& file);
void writeFootsteps(const std::filesystem::path& file, const std::vector<ExecutedStep>& steps);
std::vector<ExecutedStep> readFootsteps(const std::filesystem::path& file);
void writeTrajectory(const std::filesystem::path& file, const std::vector<TrajectorySample>& samples);
/// TUM format; '#' lines and blank lines are skipped; errors name "<file>:<line>".
std::vector<TrajectorySample> readTrajectory(const std::filesystem::path& file);

/// Writes every file of the record into `dir` (created if needed). The optional heightmaps and
/// the camera trajectory are written only when present.
void writeRunRecord(const std::filesystem::path& dir, const RunRecord& record);
/// Reads a run folder. metrics.json, heightmap.yaml and regions.json are required; the other
/// files are optional (an absent plans.jsonl / footsteps.json / trajectory.txt reads as empty).
RunRecord readRunRecord(const std::filesystem::path& dir);

}  // namespace footfall::io
