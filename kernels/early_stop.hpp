// A section protocol whose transient ends as soon as the attractor is reached: the transient is
// integrated one section period at a time, its section points kept in a ring, and once the last
// `window` of them repeat with a period p (detect_period, the same test the period field uses),
// the recording starts; it lasts long enough for the diagnostics (EarlyStop::recorded periods,
// at least the kept section points and 2 p, at most the fixed protocol's recorded periods, then
// rounded up by less than p) and ends at the fixed protocol's phase of
// the orbit, so the last kept section points are the fixed protocol's in the same order.
// Problems whose points never repeat (chaos, quasi-periodicity, long periods, slow transients)
// run the full protocol. With the Lyapunov exponent recorded, the exponent must have settled as
// well: either the Floquet exponent from the tangent vectors (floquet.hpp) agrees between disjoint
// parts of the window, and is then the exponent recorded (exact for the converged orbit), or the
// tangent's growth per period has settled (the vector aligned with one Floquet direction).
#pragma once

#include "kernels/floquet.hpp"
#include "kernels/integrator.hpp"
#include "kernels/periodicity.hpp"
#include "kernels/sample_ring.hpp"
#include "kernels/tangent.hpp"

namespace odeatlas {

/// Values per transient section point in the ring: the system's components, and for a
/// variational run the tangent's direction (unit vector) and log growth after them.
template <class Model>
constexpr int ring_slots() {
  return is_tangent<Model>::value ? 2 * system_dimension<Model>() + 1 : system_dimension<Model>();
}

/// Where a problem's transient section points go: its last `window` of them, ring_slots values each.
template <class Model>
using ConvergenceRing = SampleRing<ring_slots<Model>()>;

/// For a variational run: whether the Lyapunov exponent has settled too. Over the ring's window,
/// the exponents of each run of p section periods, (G_k - G_(k-p)) / (p T) from the tangent's log
/// growth G, must lie within `tol` of each other: w aligns with the dominant Floquet direction at
/// its own rate, which can be slower than the orbit's convergence, and for a complex pair of
/// multipliers it never aligns, so the per-period exponents oscillate; within tol, the exponent
/// over any later whole recording is within tol as well.
template <int Slots>
ODEATLAS_HD bool growth_settled(const SampleRing<Slots>& ring, int count, int p, double section_period, double tol) {
  auto growth = [&](int k) { return ring.at(k, Slots - 1); };
  const int first = count - ring.capacity;
  if (first + p >= count) return false;
  double low = INFINITY, high = -INFINITY;
  for (int k = first + p; k < count; ++k) {
    const double e = (growth(k) - growth(k - p)) / (p * section_period);
    low = e < low ? e : low;
    high = e > high ? e : high;
  }
  return high - low <= tol;
}

/// For a variational run whose points repeat with period p: the Floquet exponent over the
/// ring's window, when two estimates from disjoint samples agree to `tol` (the orbit, and with it
/// the monodromy matrix, has settled): for p = 1 the two halves of the window, for longer periods
/// the orbit seen from its last two section phases (their monodromy matrices are conjugate: the
/// same multipliers). NaN otherwise, or when the vectors span too few directions.
template <int M, int Slots>
ODEATLAS_HD double settled_floquet_exponent(const SampleRing<Slots>& ring, int count, int p, double section_period,
                                            double tol) {
  auto direction = [&](long long k, int c) { return ring.at(static_cast<int>(k), M + c); };
  auto growth = [&](long long k) { return ring.at(static_cast<int>(k), Slots - 1); };
  auto exponent = [&](long long first, long long last) {
    return floquet_exponent<M>(direction, growth, first, last, p, section_period);
  };
  const int window = ring.capacity;
  const int first = count - window, middle = first + window / 2;
  const double a = p == 1 ? exponent(first, middle - 1) : exponent(first, count - 2);
  const double b = p == 1 ? exponent(middle, count - 1) : exponent(first, count - 1);
  if (!(abs_value(a - b) <= tol)) return NAN;
  return p == 1 ? exponent(first, count - 1) : b;  // the whole window's
}

/// What integrate_with_early_stop ran: the protocol (transient_periods: where the transient
/// ended), and for a variational run ended by a settled Floquet exponent, that exponent.
struct EarlyStopRun {
  Protocol protocol;
  double exponent = NAN;  ///< the settled Floquet exponent (NaN: none)
};

/// The recorded periods after a transient that converged with period p at sample `ended`:
/// at least `needed`, and ending at the fixed protocol's phase (transient + recorded mod p).
ODEATLAS_HD int shortened_recording(const Protocol& fixed, long long ended, int period, int needed) {
  const long long fixed_end = static_cast<long long>(fixed.transient_periods) + fixed.recorded_periods;
  const long long shift = ((fixed_end - ended - needed) % period + period) % period;
  return static_cast<int>(needed + shift);
}

/// Runs the section protocol `p` on a started problem with the early end of its transient;
/// returns what it ran. `ring`: the problem's last p.early_stop.window transient points (its
/// capacity is that window); `kept`: section points the recording keeps; `period_needed`: the
/// period field is recorded; `scratch`: the time loop's (integrator.hpp).
template <class Method, class Model, class Observer>
ODEATLAS_HD EarlyStopRun integrate_with_early_stop(const Model& m, ProblemState<Model>& s, const Protocol& p,
                                               const SolverSettings<Model::dimension>& cfg, Observer& obs,
                                               const ConvergenceRing<Model>& ring, int kept, bool period_needed,
                                               LoopScratch<Model>& scratch) {
  constexpr int M = system_dimension<Model>();
  constexpr bool variational = is_tangent<Model>::value;
  const EarlyStop& e = p.early_stop;
  EarlyStopRun result{p};
  Protocol& run = result.protocol;
  // One call of the time loop (on the GPU each inlined copy costs registers and spills), one
  // section period a call, deciding or not: a warp's lanes then leave it together once a
  // period. With the rest of the run in one call, a deciding lane waited at the call's end
  // for its neighbours' whole recordings, every period (on an H100 the campaign sample's
  // kernel took 4.2x the fixed protocol's time per step at 64 + 32 periods, docs/performance.md).
  // The calls end where one call's steps land on section times anyway: the same steps.
  bool deciding = true;
  for (;;) {
    deciding = deciding && s.samples < p.transient_periods;
    Protocol leg = deciding ? p : run;
    const long long end = static_cast<long long>(leg.transient_periods) + leg.recorded_periods;
    if (!deciding && s.samples >= end) break;
    leg.t_end = leg.section_time(s.samples + 1);
    integrate<Method>(m, s, leg, cfg, obs, scratch);
    if (s.status != Status::completed) return result;  // failed: as the fixed protocol
    if (!deciding) continue;
    const int count = static_cast<int>(s.samples), k = count - 1;
    ODEATLAS_UNROLL
    for (int c = 0; c < M; ++c) ring.at(k, c) = s.y[c];
    if constexpr (variational) {
      const double length = sqrt(Model::norm2(s.y));
      ODEATLAS_UNROLL
      for (int c = 0; c < M; ++c) ring.at(k, M + c) = s.y[M + c] / length;
      ring.at(k, 2 * M) = Model::log_growth(s.y);
    }
    if (count < ring.capacity || count >= p.transient_periods) continue;
    int period = detect_period<M>(ring, count, e.max_period, e.tolerance);
    if constexpr (variational)
      if (period > 0) {
        result.exponent =
            settled_floquet_exponent<M>(ring, count, period, p.section_period, e.lyapunov_tolerance);
        if (!is_finite(result.exponent) && !growth_settled(ring, count, period, p.section_period, e.lyapunov_tolerance))
          period = 0;
      }
    if (period > 0) {
      int needed = e.recorded > kept ? e.recorded : kept;
      if (period_needed && needed < 2 * period) needed = 2 * period;
      if (needed > p.recorded_periods) needed = p.recorded_periods;  // never longer than the fixed recording
      run.transient_periods = count;
      run.recorded_periods = shortened_recording(p, count, period, needed);
      run.t_end = run.section_time(static_cast<long long>(run.transient_periods) + run.recorded_periods);
      deciding = false;
    }
  }
  return result;
}

}  // namespace odeatlas
