// The per-problem integration loop: adaptive or fixed steps, exact section landings, events
// located on the continuous extension and handled in place, and every way a problem can end.
#pragma once

#include "kernels/continuous_extension.hpp"
#include "kernels/events.hpp"
#include "kernels/model_traits.hpp"
#include "kernels/problem_state.hpp"
#include "kernels/rk_engine.hpp"
#include "kernels/settings.hpp"
#include "kernels/step_control.hpp"
#include "kernels/tangent.hpp"
#include "kernels/tangent_substeps.hpp"

namespace odeatlas {

/// Puts a problem at (t0, y0): evaluates f, sets the first step and classifies every event
/// surface (a state that starts on a surface leaves it without firing).
template <class Method, class Model>
ODEATLAS_HD void start_problem(const Model& m, ProblemState<Model>& s, const Protocol& p,
                               const SolverSettings<Model::dimension>& cfg,
                               const Vec<Model::dimension>& y0) {
  s = ProblemState<Model>{};
  s.t = p.t0;
  s.y = y0;
  s.h = cfg.fixed_step > 0 ? cfg.fixed_step : cfg.control.initial_step;
  m.rhs(s.t, s.y, s.f);
  s.rhs_evaluations = 1;
  if (!all_finite(s.y) || !all_finite(s.f)) {
    s.status = Status::non_finite;
    return;
  }
  if constexpr (ProblemState<Model>::NE > 0) {
    ODEATLAS_UNROLL
    for (int e = 0; e < ProblemState<Model>::NE; ++e) {
      s.event_count[e] = 0;
      s.chatter_run[e] = 0;
      s.last_event_time[e] = s.t;
      classify_event(m, s, e, cfg.events, side_unknown);
    }
  }
}

namespace detail {

/// Handles the events that fire together at (s.t, s.y) (fires[e]; arrival[e] is the side
/// each arrived on): reports and counts them, applies the chatter rule and the models'
/// affects in event order, then decides on which side of each surface the trajectory now
/// is, and applies the stop-after-N rule. Returns false when the problem ends here.
template <class Model, class Observer>
ODEATLAS_HD bool handle_events(const Model& m, ProblemState<Model>& s,
                               const FixedArray<bool, event_count_v<Model>>& fires,
                               const FixedArray<signed char, event_count_v<Model>>& arrival,
                               const Protocol& p, const EventControl& c, Observer& obs) {
  constexpr int N = Model::dimension;
  constexpr int NE = event_count_v<Model>;
  const Vec<N> before = s.y;
  ODEATLAS_UNROLL
  for (int e = 0; e < NE; ++e) {
    if (!fires[e]) continue;
    obs.on_event(e, s.t, before);
    const double gap = s.t - s.last_event_time[e];
    const bool close = s.event_count[e] > 0 && gap < c.chatter_interval * max_value(1.0, abs_value(s.t));
    s.chatter_run[e] = close ? s.chatter_run[e] + 1 : 0;
    s.last_event_time[e] = s.t;
    ++s.event_count[e];
    if (s.chatter_run[e] >= c.chatter_count) s.status = Status::chatter;
  }
  if (s.status != Status::running) return false;
  ODEATLAS_UNROLL
  for (int e = 0; e < NE; ++e)
    if (fires[e]) m.affect(e, s.t, s.y);
  m.rhs(s.t, s.y, s.f);
  ++s.rhs_evaluations;
  if (!all_finite(s.y) || !all_finite(s.f)) {
    s.status = Status::non_finite;
    return false;
  }
  bool changed = false;
  ODEATLAS_UNROLL
  for (int i = 0; i < N; ++i) changed = changed || (s.y[i] != before[i]);
  ODEATLAS_UNROLL
  for (int k = 0; k < NE; ++k) {
    if (!fires[k]) {
      if (c.watches(k)) classify_event(m, s, k, c, side_unknown);
    } else if (!changed) {
      s.event_value[k] = m.event(k, s.t, s.y);  // a pure detection: the crossing goes on
      s.event_side[k] = arrival[k];
    } else {
      // An impact law. Moved off the surface (g changed): the side is plain. Left on it (the
      // located point is on it, whatever the residual of the root finder): unless the flow
      // leaves away from the side it arrived on, the next arrival there is a new occurrence
      // (and chatter counting ends Zeno sequences).
      const double g = m.event(k, s.t, s.y);
      const double g_before = m.event(k, s.t, before);
      s.event_value[k] = g;
      if (abs_value(g - g_before) > c.surface_tolerance) {
        s.event_side[k] = sign_of(g);
      } else {
        const double rate = departure_rate(m, k, s.t, s.y, s.f, s.h);
        const bool leaves = abs_value(rate) * s.h > c.surface_tolerance && sign_of(rate) != arrival[k];
        s.event_side[k] = leaves ? sign_of(rate) : static_cast<signed char>(side_reentry);
      }
    }
  }
  // Compared event by event, never indexed by p.stop_event: an array indexed at run time
  // lives in local memory on the GPU, and so would the whole problem state.
  bool stop = false;
  ODEATLAS_UNROLL
  for (int e = 0; e < NE; ++e) stop = stop || (e == p.stop_event && fires[e] && s.event_count[e] >= p.stop_count);
  if (stop) {
    s.status = Status::event_limit;
    return false;
  }
  return true;
}

/// The problem has landed on a section time: count the sample, report it past the transient.
template <class Model, class Observer>
ODEATLAS_HD void take_sample(ProblemState<Model>& s, const Protocol& p, Observer& obs) {
  ++s.samples;
  if (s.samples > p.transient_periods) obs.on_sample(int(s.samples - p.transient_periods - 1), s.t, s.y);
}

}  // namespace detail

/// An event found inside an accepted step, being landed on: the iterations after the step
/// attempt `h` from the step's start instead of a step of their own (first the located
/// fraction of the step, then, if needed, one Newton-corrected length), through the same
/// attempt as every other step. On the GPU a warp whose lanes meet events at different steps
/// thus runs one attempt an iteration, not a landing's two more beside every lane's step.
template <int NE>
struct Landing {
  enum Phase : signed char { none, located, corrected };
  Phase phase = none;
  int event = -1;      ///< the first event of the step
  double h = 0.0;      ///< the step to attempt from the step's start
  double step = 0.0;   ///< the step the event was found in
  FixedArray<bool, NE> fires;  ///< the events that happen together
};

/// What the time loop carries from turn to turn only while it passes w again over a
/// variational step (TangentPass): few turns use it, but held in the loop's own variables it
/// held registers through every turn (ptxas, the Keller-Miksis variational kernel: 172
/// registers uncapped against 194 with the pass and the stages held across turns). The caller
/// places it: on the GPU in shared memory, beside the observers. (An event landing's state
/// stays in the loop: in shared memory the valve's kernel spilled more.) Each call of
/// integrate starts it afresh.
template <class Model>
struct LoopScratch {
  TangentPassOf<Model> pass;
};

/// Integrates a started problem until it ends: at p.t_end (completed, or time_limit when a
/// stopping event was asked for), at the stopping event, or with a failure status. A problem
/// that completed one phase continues from where it stopped, with its step size, when called
/// again with a later t_end. Each turn of the loop makes one attempt of the method: a step of
/// the problem, an event landing's, or a substep of a variational run's TangentPass.
template <class Method, class Model, class Observer>
ODEATLAS_HD void integrate(const Model& m, ProblemState<Model>& s, const Protocol& p,
                           const SolverSettings<Model::dimension>& cfg, Observer& obs, LoopScratch<Model>& scratch) {
  constexpr int N = Model::dimension;
  constexpr int NE = ProblemState<Model>::NE;
  constexpr bool variational = is_tangent<Model>::value;
  constexpr bool adaptive_method = Method::adaptive;
  const bool adaptive = adaptive_method && !(cfg.fixed_step > 0);
  const StepControl& ctl = cfg.control;
  if (s.status == Status::completed) s.status = Status::running;

  scratch = LoopScratch<Model>{};
  Landing<NE> landing;
  TangentPassOf<Model>& pass = scratch.pass;
  while (s.status == Status::running) {
    const bool substep = adaptive_method && pass.active;  // a fixed-step method never passes w again
    const bool landing_now = NE > 0 && landing.phase != Landing<NE>::none;
    double target = p.t_end;
    bool sample_target = false;
    const double h_proposed = s.h;
    double h = h_proposed, t_attempt = s.t;
    bool clipped = false;
    // The stages live for one turn: no register holds them across turns (a TangentPass's first
    // stage of its next substep waits in w's part of s.f: TangentPass::first_stage).
    Stages<Method, N> st;
    if (substep) {
      if constexpr (variational) {
        h = pass.next_substep();
        t_attempt = s.t + pass.tau;  // from s.y, where w has reached t + tau
        st.k[0] = pass.first_stage(s.f);
      }
    } else {
      if (!landing_now) {
        if (!(s.t < p.t_end)) {
          s.status = p.stop_event >= 0 ? Status::time_limit : Status::completed;
          break;
        }
        if (s.attempts >= cfg.max_steps) {
          s.status = Status::max_steps;
          break;
        }
      }
      // Where this step must stop: the end, or the next section sample.
      if (p.section_period > 0) {
        const double ts = p.section_time(s.samples + 1);
        if (ts <= target) {
          target = ts;
          sample_target = true;
        }
      }
      if (landing_now) h = landing.h;
      // A step within a rounding error of the target lands on it (no sliver step after it).
      clipped = !landing_now && !(h * (1.0 + 1e-12) < target - s.t);
      if (clipped) h = target - s.t;
      st.k[0] = s.f;
      ++s.attempts;
    }

    Vec<N> y_new, err;
    const LoopRhs<Model> loop_rhs{m, s, pass, substep};
    s.rhs_evaluations += rk_attempt<Method>(loop_rhs, t_attempt, s.y, h, st, y_new, err);

    // The attempt judged: rejected (the loop turns again), or the point where f is needed next.
    double h_next = h_proposed, t_new = s.t + h, t_eval = t_new;
    bool evaluate = !Method::fsal, eval_along = false;
    if (substep) {
      if constexpr (variational) {
        const double es = tangent_error<Model>(s.y, y_new, err, tangent_tolerance<Model>(cfg.tolerances));
        if (!pass.template judge<Method>(es, ctl)) continue;
        pass.take(y_new, s.y);
        if (pass.last) {  // w has reached the step's end: f of the step's end, w's part new
          y_new = pass.end_state(s.y);
          t_eval = s.t + pass.h;
          evaluate = true;
        } else {  // the next substep's first stage
          t_eval = s.t + pass.tau;
          eval_along = true;
        }
      }
    } else {
      if (!landing_now) {
        if (adaptive) {
          // The system's own components only: a variational run's steps are the plain run's.
          const double norm = error_norm<N, system_dimension<Model>()>(s.y, y_new, err, cfg.tolerances);
          const bool finite = all_finite(y_new) && is_finite(norm);
          if (!finite || norm > 1.0) {
            ++s.rejected;
            s.h = h * (finite ? step_factor<Method::error_order>(norm, false, ctl) : ctl.min_growth);
            if (s.h < ctl.min_step) s.status = finite ? Status::step_underflow : Status::non_finite;
            continue;
          }
          const double grown = min_value(h * step_factor<Method::error_order>(norm, true, ctl), ctl.max_step);
          h_next = clipped ? min_value(max_value(grown, h_proposed), ctl.max_step) : grown;
        } else if (!all_finite(y_new)) {
          s.status = Status::non_finite;
          break;
        }
        if (!clipped && !(s.t + h > s.t)) {
          s.status = Status::step_underflow;
          break;
        }
      }
      t_new = clipped ? target : s.t + h;
      t_eval = t_new;
    }
    // One evaluation site for a step's end and a substep's: a warp's lanes share it.
    Vec<N> f_new;
    if (evaluate) {  // at y_new: the step's end, or the substep's
      const LoopRhs<Model> eval_rhs{m, s, pass, eval_along};
      eval_rhs.rhs(t_eval, y_new, f_new);
      ++s.rhs_evaluations;
    } else {
      f_new = st.k[Method::stages - 1];
    }
    bool sample_reached = sample_target && clipped;
    if constexpr (variational) {
      if (substep) {
        if (!pass.last) {
          pass.keep_first_stage(f_new, s.f);
          continue;
        }
        f_new = pass.end_derivative(f_new);
        t_new = pass.end_time(p, s.t, s.samples);
        h_next = s.h;
        sample_reached = pass.clipped && pass.sample_target;
        pass.active = false;
      } else if (adaptive) {
        const double e = tangent_error<Model>(s.y, y_new, err, tangent_tolerance<Model>(cfg.tolerances));
        if (e > 1.0) {  // w alone over this step again, in substeps taking turns with the loop's
          pass.template begin<Method>(h, y_new, f_new, clipped, sample_target, e, ctl);
          s.h = h_next;
          continue;
        }
      }
    }
    const bool recording = p.section_period > 0 ? s.samples >= p.transient_periods : true;

    if constexpr (NE > 0) {
      bool at_event = landing_now;
      if (landing_now) {
        if (landing.phase == Landing<NE>::located) {
          // One Newton correction on real steps: the interpolant's location error (O(h^4) for
          // the Hermite cubic) becomes second order in itself.
          const double g_event = m.event(landing.event, t_new, y_new);
          if (g_event != 0.0) {
            const double dt = -g_event / departure_rate(m, landing.event, t_new, y_new, f_new, h);
            if (is_finite(dt) && abs_value(dt) < 0.1 * h && h + dt <= landing.step) {
              landing.h = h + dt;
              landing.phase = Landing<NE>::corrected;
              continue;
            }
          }
        }
      } else {
        const ContinuousExtension<Method, N> ext{s.y, y_new, s.f, f_new, st, h};
        FixedArray<double, NE> g_end;
        FixedArray<signed char, NE> side_end;
        const EventHits<NE> hits = scan_events(m, s, ext, y_new, h, cfg.events, g_end, side_end);
        // The sides at the step's end, or, at an event, the sides the trajectory arrives on
        // (kept here while landing: the problem's own state holds what a landing needs).
        s.event_side = side_end;
        if (hits.first >= 0) {
          // Events located within the time tolerance of the first one happen together.
          const double theta = hits.first_theta;
          const double width = cfg.events.time_tolerance * max_value(1.0, abs_value(s.t)) / h;
          ODEATLAS_UNROLL
          for (int e = 0; e < NE; ++e) landing.fires[e] = hits.theta[e] <= theta + width;
          s.h = h_next;
          if (theta < 1.0) {
            // Land on the event with a real step of the method from the step's start, so the
            // state at the event has the method's accuracy, not the interpolant's.
            landing.phase = Landing<NE>::located;
            landing.event = hits.first;
            landing.h = theta * h;
            landing.step = h;
            continue;
          }
          at_event = true;  // at the step's end
        } else {
          s.event_value = g_end;
        }
      }
      if (at_event) {
        landing.phase = Landing<NE>::none;
        s.t = t_new;
        s.y = y_new;
        normalize_step_end(m, s.y, f_new);
        ++s.accepted;
        obs.on_step(s.t, s.y, f_new, recording);
        const FixedArray<signed char, NE> arrival = s.event_side;
        if (!detail::handle_events(m, s, landing.fires, arrival, p, cfg.events, obs)) break;
        if (sample_target && s.t == target) detail::take_sample(s, p, obs);
        continue;
      }
    }

    s.t = t_new;
    s.y = y_new;
    s.f = f_new;
    normalize_step_end(m, s.y, s.f);
    s.h = h_next;
    ++s.accepted;
    obs.on_step(s.t, s.y, s.f, recording);
    if (sample_reached) detail::take_sample(s, p, obs);
  }
  obs.on_end(s.status, s.t, s.y);
}

/// The same with the loop's scratch in the caller's frame (the CPU's, a trace's).
template <class Method, class Model, class Observer>
ODEATLAS_HD void integrate(const Model& m, ProblemState<Model>& s, const Protocol& p,
                           const SolverSettings<Model::dimension>& cfg, Observer& obs) {
  LoopScratch<Model> scratch;
  integrate<Method>(m, s, p, cfg, obs, scratch);
}

}  // namespace odeatlas
