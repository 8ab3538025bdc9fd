// Test-only models with known solutions, and a host recorder for single trajectories.
#pragma once

#include <cmath>
#include <vector>

#include "kernels/batch.hpp"
#include "kernels/methods/all_methods.hpp"

namespace odeatlas::testing {

/// x'' = -x with three events on the level x = c (one per direction); no affects.
/// From (x, v) = (cos a, -sin a)... the solution is known in closed form.
struct LevelCrossings {
  static constexpr const char* name = "level_crossings";
  static constexpr int dimension = 2;
  static constexpr ParameterSpec parameters[] = {{"level", 0.0, "1", "the level c"}};
  static constexpr EventSpec events[] = {
      {"down", Direction::falling, "x falls through c", false, true},
      {"up", Direction::rising, "x rises through c", false, true},
      {"any", Direction::both, "x crosses c", false, true},
  };
  double level;
  ODEATLAS_HD explicit LevelCrossings(const double* p) : level(p[0]) {}
  ODEATLAS_HD void rhs(double, const Vec<2>& y, Vec<2>& dy) const {
    dy[0] = y[1];
    dy[1] = -y[0];
  }
  ODEATLAS_HD double event(int, double, const Vec<2>& y) const { return y[0] - level; }
  ODEATLAS_HD void affect(int, double, Vec<2>&) const {}
};

/// y' = y^2: blows up at t = 1/y0.
struct Blowup {
  static constexpr const char* name = "blowup";
  static constexpr int dimension = 1;
  static constexpr ParameterSpec parameters[] = {{"unused", 0.0, "1", ""}};
  ODEATLAS_HD explicit Blowup(const double*) {}
  ODEATLAS_HD void rhs(double, const Vec<1>& y, Vec<1>& dy) const { dy[0] = y[0] * y[0]; }
};

/// y' = 1 while y < 1, NaN beyond: the right-hand side fails at a point in time.
struct NanBeyondOne {
  static constexpr const char* name = "nan_beyond_one";
  static constexpr int dimension = 1;
  static constexpr ParameterSpec parameters[] = {{"unused", 0.0, "1", ""}};
  ODEATLAS_HD explicit NanBeyondOne(const double*) {}
  ODEATLAS_HD void rhs(double, const Vec<1>& y, Vec<1>& dy) const { dy[0] = y[0] < 1.0 ? 1.0 : NAN; }
};

struct Row {
  int kind;
  double t;
  std::vector<double> y;
};

/// Host observer keeping every row (tests only; the backends use TraceRecorder).
template <int N>
struct RowLog : ObserverBase {
  std::vector<Row> rows;
  bool steps = false;
  void put(int k, double t, const Vec<N>& y) { rows.push_back({k, t, std::vector<double>(y.v, y.v + N)}); }
  void on_step(double t, const Vec<N>& y, const Vec<N>&, bool) {
    if (steps) put(trace_step, t, y);
  }
  void on_event(int e, double t, const Vec<N>& y) { put(e, t, y); }
  void on_sample(int, double t, const Vec<N>& y) { put(trace_section, t, y); }
  void on_end(Status, double t, const Vec<N>& y) { put(trace_end, t, y); }
  std::vector<Row> of_kind(int k) const {
    std::vector<Row> r;
    for (const Row& row : rows)
      if (row.kind == k) r.push_back(row);
    return r;
  }
};

template <int N>
SolverSettings<N> tolerances(double rtol, double atol) {
  SolverSettings<N> s;
  for (int i = 0; i < N; ++i) {
    s.tolerances.rtol[i] = rtol;
    s.tolerances.atol[i] = atol;
  }
  return s;
}

template <class Model, class Method>
struct Run {
  ProblemState<Model> state;
  RowLog<Model::dimension> log;
};

/// Integrates one problem on the host and keeps its rows.
template <class Method, class Model>
Run<Model, Method> run(std::vector<double> params, std::vector<double> y0, const Protocol& p,
                       const SolverSettings<Model::dimension>& cfg, bool steps = false) {
  Run<Model, Method> r;
  r.log.steps = steps;
  const Model m = make_model<Model>(params.data());
  Vec<Model::dimension> y;
  for (int i = 0; i < Model::dimension; ++i) y[i] = y0[static_cast<std::size_t>(i)];
  start_problem<Method>(m, r.state, p, cfg, y);
  if (r.state.status == Status::running) integrate<Method>(m, r.state, p, cfg, r.log);
  return r;
}

}  // namespace odeatlas::testing
