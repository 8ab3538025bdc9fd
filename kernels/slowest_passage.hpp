// The slowest passage of a trajectory: the least phase-space speed |f(t, y)| (Euclidean norm
// of the model's own components) over the accepted steps of the recorded part. It tends to 0
// exactly for trajectories that run into an equilibrium, such as the orbits from the focal
// points of grazing lines, which run into a saddle-focus (founding paper, Sect. 7).
#pragma once

#include <math.h>

#include "kernels/hd.hpp"
#include "kernels/observers.hpp"
#include "kernels/tangent.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

template <class Model>
struct SlowestPassage : ObserverBase {
  static constexpr int N = Model::dimension;
  bool enabled = true;  ///< in a batch: min_speed is recorded (start)
  double speed = INFINITY;
  ODEATLAS_HD void on_step(double, const Vec<N>&, const Vec<N>& f, bool recording) {
    if (!enabled || !recording) return;
    constexpr int M = system_dimension<Model>();
    double s = 0;
    ODEATLAS_UNROLL
    for (int i = 0; i < M; ++i) s += f[i] * f[i];
    speed = fmin(speed, sqrt(s));
  }
  ODEATLAS_HD void start(const BatchView& v, long long, const Protocol&) { enabled = v.get<Output::min_speed>() != nullptr; }
  template <class M>
  ODEATLAS_HD void store(const BatchView& v, long long i, const ProblemState<M>&, const Protocol&) const {
    if (double* out = v.get<Output::min_speed>()) out[i] = speed < INFINITY ? speed : NAN;
  }
};

}  // namespace odeatlas
