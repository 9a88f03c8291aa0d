#pragma once
// The full footstep MIQP of docs/planner.md in solver-neutral form (binaries for regions, rotation
// segments and trimmed steps; big-M constraints), for the oracle backends.

#include <string>
#include <utility>
#include <vector>

#include "formulation.hpp"

namespace footfall::planning::detail {

struct SparseLin {
  std::vector<std::pair<int, double>> terms;
  double constant = 0;
};

struct MinlpModel {
  // variables
  std::vector<double> lower, upper;
  std::vector<char> binary;
  // rows: lo <= a . v <= hi
  std::vector<SparseLin> rows;
  std::vector<double> row_lo, row_hi;
  // objective: sum w_i (lin_i)^2 + linear . v + constant
  std::vector<std::pair<double, SparseLin>> squares;
  std::vector<std::pair<int, double>> linear;
  double constant = 0;

  // variable indices
  int M = 0, R = 0, K = 0;
  int x(int k) const { return 10 * (k - 1); }
  int y(int k) const { return 10 * (k - 1) + 1; }
  int z(int k) const { return 10 * (k - 1) + 2; }
  int yaw(int k) const { return 10 * (k - 1) + 3; }
  int c(int k) const { return 10 * (k - 1) + 4; }
  int s(int k) const { return 10 * (k - 1) + 5; }
  int e(int k, int axis) const { return 10 * (k - 1) + 6 + axis; }
  int region(int k, int r) const { return 10 * M + (k - 1) * R + r; }
  int segment(int k, int q) const { return 10 * M + M * R + (k - 1) * K + q; }
  int trim(int k) const { return 10 * M + M * R + M * K + (k - 1); }
  int size() const { return 10 * M + M * R + M * K + M; }

  int addVariable(double lo, double hi, bool is_binary);
  void addRow(SparseLin lin, double lo, double hi);
  double objective(const std::vector<double>& v) const;
};

MinlpModel buildMinlp(const Formulation& f);

/// The plan encoded in a model solution (untrimmed steps).
std::vector<Footstep> minlpSteps(const Formulation& f, const MinlpModel& m, const std::vector<double>& v);

}  // namespace footfall::planning::detail
