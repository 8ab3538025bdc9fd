// Everything one problem carries from step to step (and from one integration phase to the next).
#pragma once

#include "kernels/model_traits.hpp"
#include "kernels/status.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

/// Which side of an event surface the trajectory is on.
enum EventSide : signed char {
  side_negative = -1,
  side_unknown = 0,   ///< on the surface at the start: the first clear side is adopted silently
  side_positive = 1,
  side_reentry = 2,   ///< on the surface after an affect: arriving on the triggering side fires
};

template <class Model>
struct ProblemState {
  static constexpr int N = Model::dimension;
  static constexpr int NE = event_count_v<Model>;

  double t = 0.0;
  double h = 0.0;  ///< the next step to try; carried over between phases
  Vec<N> y;
  Vec<N> f;  ///< f(t, y): the first stage of the next step
  long long accepted = 0;
  long long rejected = 0;
  long long attempts = 0;
  long long rhs_evaluations = 0;
  long long samples = 0;  ///< section samples taken since t0, the transient ones included
  Status status = Status::running;

  FixedArray<long long, NE> event_count;
  FixedArray<double, NE> event_value;       ///< g_e at (t, y)
  FixedArray<signed char, NE> event_side;   ///< an EventSide
  FixedArray<double, NE> last_event_time;
  FixedArray<int, NE> chatter_run;
};

}  // namespace odeatlas
