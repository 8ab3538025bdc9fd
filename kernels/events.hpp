// Event detection on an accepted step: sign changes of g along the continuous extension,
// direction filtering, root location, and the side bookkeeping that prevents re-detection.
#pragma once

#include "kernels/continuous_extension.hpp"
#include "kernels/model_traits.hpp"
#include "kernels/problem_state.hpp"
#include "kernels/root_finder.hpp"
#include "kernels/settings.hpp"

namespace odeatlas {

/// Does a crossing that ends on `arrival` (+1 / -1) trigger an event of direction `dir`?
ODEATLAS_HD bool triggers(int dir, int arrival) { return dir == 0 || dir == arrival; }

ODEATLAS_HD signed char sign_of(double g) { return g > 0 ? side_positive : side_negative; }

/// Rate of change of g_e along the flow at (t, y) with f = f(t, y), by a central difference
/// over a small fraction of the step h: tells which side a trajectory leaves a surface for.
template <class Model, int N>
ODEATLAS_HD double departure_rate(const Model& m, int e, double t, const Vec<N>& y, const Vec<N>& f,
                                  double h) {
  const double eps = 1e-6 * h;
  Vec<N> ya, yb;
  ODEATLAS_UNROLL
  for (int i = 0; i < N; ++i) {
    ya[i] = y[i] + eps * f[i];
    yb[i] = y[i] - eps * f[i];
  }
  return (m.event(e, t + eps, ya) - m.event(e, t - eps, yb)) / (2 * eps);
}

/// The side of surface e for the state (t, y): the sign of g when clearly off the surface;
/// on it (|g| <= surface_tolerance), the side the flow leaves for, or `undecided`.
template <class Model>
ODEATLAS_HD void classify_event(const Model& m, ProblemState<Model>& s, int e, const EventControl& c,
                                signed char undecided) {
  const double g = m.event(e, s.t, s.y);
  s.event_value[e] = g;
  if (abs_value(g) > c.surface_tolerance) {
    s.event_side[e] = sign_of(g);
    return;
  }
  const double rate = departure_rate(m, e, s.t, s.y, s.f, s.h);
  s.event_side[e] = (abs_value(rate) * s.h > c.surface_tolerance) ? sign_of(rate) : undecided;
}

/// g_e along the continuous extension, as a function of theta in [0, 1].
template <class Method, class Model, int N>
struct EventAlongStep {
  const Model& model;
  const ContinuousExtension<Method, N>& ext;
  double t0;
  double h;
  int e;
  ODEATLAS_HD double operator()(double theta) const {
    Vec<N> y;
    ext.eval(theta, y);
    return model.event(e, t0 + theta * h, y);
  }
};

/// The triggering crossings found within an accepted step: for each event, the fraction of
/// the step at which it happens (2 where it does not), and the earliest of them.
template <int NE>
struct EventHits {
  FixedArray<double, NE> theta;
  int first = -1;
  double first_theta = 2.0;
};

/// The interior extrema, in (0, 1), of the cubic in Bernstein form with control values
/// b0..b3; `out` gets up to two of them (2 where there is none).
ODEATLAS_HD void cubic_extrema(double b0, double b1, double b2, double b3, double& out0, double& out1) {
  out0 = out1 = 2.0;
  const double d0 = b1 - b0, d1 = b2 - b1, d2 = b3 - b2;  // the derivative's Bernstein values
  const double a = d0 - 2 * d1 + d2, b = 2 * (d1 - d0), c = d0;
  double r0 = 2.0, r1 = 2.0;
  if (abs_value(a) <= 1e-12 * (abs_value(b) + abs_value(c))) {
    if (b != 0.0) r0 = -c / b;
  } else {
    const double disc = b * b - 4 * a * c;
    if (disc >= 0.0) {
      const double q = -0.5 * (b + (b < 0 ? -sqrt(disc) : sqrt(disc)));
      r0 = q / a;
      if (q != 0.0) r1 = c / q;
    }
  }
  constexpr double margin = 1e-9;  // an extremum at an end is that end's business
  if (r0 > margin && r0 < 1 - margin) out0 = r0;
  if (r1 > margin && r1 < 1 - margin) out1 = r1;
}

/// Where an event surface could be crossed twice between probes (a dip of g through zero and
/// back): g at the Bernstein control points of the step's cubic Hermite interpolant,
/// (t0 + h/3, y0 + h f0 / 3) and (t0 + 2h/3, y1 - h f1 / 3), with g at the two ends, makes a
/// cubic in Bernstein form that equals g along the interpolant for events affine in (t, y)
/// and follows it to first order otherwise. The cubic lies within the hull of its four
/// values, so when they all share a sign no dip is possible (two evaluations a step); when
/// not, its interior extrema become extra points to check (`extra`, 2 where none). Events not
/// watched get none.
template <class Model, int N>
ODEATLAS_HD void dip_points(const Model& m, const ProblemState<Model>& s, const Vec<N>& y1, const Vec<N>& f1,
                            double h, const EventControl& c, const FixedArray<double, event_count_v<Model>>& g1,
                            FixedArray<double, 2 * event_count_v<Model>>& extra) {
  constexpr int NE = event_count_v<Model>;
  Vec<N> c1, c2;
  ODEATLAS_UNROLL
  for (int i = 0; i < N; ++i) {
    c1[i] = s.y[i] + (h / 3) * s.f[i];
    c2[i] = y1[i] - (h / 3) * f1[i];
  }
  ODEATLAS_UNROLL
  for (int e = 0; e < NE; ++e) {
    extra[2 * e] = extra[2 * e + 1] = 2.0;
    if (!c.watches(e)) continue;
    const double b0 = s.event_value[e], b3 = g1[e];
    const double b1 = m.event(e, s.t + h / 3, c1), b2 = m.event(e, s.t + 2 * h / 3, c2);
    const bool one_sign = (b0 > 0 && b1 > 0 && b2 > 0 && b3 > 0) || (b0 < 0 && b1 < 0 && b2 < 0 && b3 < 0);
    if (!one_sign) cubic_extrema(b0, b1, b2, b3, extra[2 * e], extra[2 * e + 1]);
  }
}

/// Scans the accepted step (t0, y0) -> (t0 + h, y1) for crossings at `probes` interior points
/// of the continuous extension, at the interior extrema of any event's cubic that could dip
/// through zero (dip_points), and at the end, up to the first interval that holds a
/// triggering crossing (every event's crossing in that interval is located). Non-triggering
/// crossings only flip the tracked side. g_end and side_end describe the end of the step
/// when nothing triggered. Events not watched (EventControl::watched) are not looked at.
template <class Method, class Model, int N>
ODEATLAS_HD EventHits<event_count_v<Model>> scan_events(const Model& m, const ProblemState<Model>& s,
                                 const ContinuousExtension<Method, N>& ext, const Vec<N>& y1,
                                 double h, const EventControl& c,
                                 FixedArray<double, event_count_v<Model>>& g_end,
                                 FixedArray<signed char, event_count_v<Model>>& side_end) {
  constexpr int NE = event_count_v<Model>;
  constexpr auto directions = event_directions<Model>();
  FixedArray<double, NE> g_left;
  FixedArray<double, NE> theta_left;
  ODEATLAS_UNROLL
  for (int e = 0; e < NE; ++e) {
    side_end[e] = s.event_side[e];
    g_end[e] = s.event_value[e];
    g_left[e] = s.event_value[e];
    theta_left[e] = 0.0;
  }
  EventHits<NE> hit;
  ODEATLAS_UNROLL
  for (int e = 0; e < NE; ++e) hit.theta[e] = 2.0;
  FixedArray<double, NE> g1;
  ODEATLAS_UNROLL
  for (int e = 0; e < NE; ++e) g1[e] = c.watches(e) ? m.event(e, s.t + h, y1) : 0.0;
  FixedArray<double, 2 * NE> extra;
  dip_points(m, s, y1, ext.f1, h, c, g1, extra);
  const int points = c.probes + 1;
  int j = 1;
  double theta_done = 0.0;
  while (j <= points && hit.first < 0) {
    // The next point: the next probe, or an earlier dip extremum not yet checked (the
    // extrema are compared in an unrolled loop, never indexed at run time: registers).
    const double probe = (j == points) ? 1.0 : double(j) / points;
    double theta = probe;
    ODEATLAS_UNROLL
    for (int k = 0; k < 2 * NE; ++k)
      if (extra[k] > theta_done && extra[k] < theta) theta = extra[k];
    if (theta == probe) ++j;
    theta_done = theta;
    const bool last = (theta == 1.0);
    Vec<N> yj;
    if (last) yj = y1;
    else ext.eval(theta, yj);
    ODEATLAS_UNROLL
    for (int e = 0; e < NE; ++e) {
      if (!c.watches(e)) continue;  // its value and side stay as they were: never read
      const double g = last ? g1[e] : m.event(e, s.t + theta * h, yj);
      if (last) g_end[e] = g;
      const signed char side = side_end[e];
      const bool on_surface = (side == side_unknown || side == side_reentry);
      // A crossing to locate between theta_left and theta, from g_from to g (one root-finder
      // call site per event: the kernel's code and registers stay smaller).
      bool locate = false;
      double g_from = g_left[e];
      if (on_surface && abs_value(g) <= c.surface_tolerance) {
        // still on the surface: a later crossing can only start from here
      } else if (on_surface) {
        const signed char arrival = sign_of(g);
        if (side == side_reentry && triggers(directions[e], arrival)) {
          locate = true;
          g_from = arrival > 0 ? -1e-300 : 1e-300;  // the surface, just before
        }
        side_end[e] = arrival;
      } else if (g != 0.0 && sign_of(g) != side) {
        const signed char arrival = sign_of(g);
        locate = triggers(directions[e], arrival);
        side_end[e] = arrival;
      }
      if (locate) {  // the width in theta here, not on every step: a division
        const double width = c.time_tolerance * max_value(1.0, abs_value(s.t)) / h;
        hit.theta[e] = locate_sign_change(EventAlongStep<Method, Model, N>{m, ext, s.t, h, e}, theta_left[e], theta,
                                          g_from, g, width);
      }
      g_left[e] = g;
      theta_left[e] = theta;
    }
    ODEATLAS_UNROLL
    for (int e = 0; e < NE; ++e) {
      if (hit.theta[e] < hit.first_theta) {
        hit.first_theta = hit.theta[e];
        hit.first = e;
      }
    }
  }
  return hit;
}

}  // namespace odeatlas
