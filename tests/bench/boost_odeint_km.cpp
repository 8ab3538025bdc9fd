// CPU per-core throughput against Boost.odeint (the GPU-speed issue's CPU target): the same
// sample of benchmark 1 (Keller-Miksis, one frequency, pa1 = 1.5 bar, omega_r1 log-spaced over
// 20-1000 kHz, from (1, 0)) integrated over the same forcing periods at rtol = atol = 1e-10 by
// Boost's controlled Cash-Karp 5(4) stepper and by odeatlas's CPU backend on one thread, with the
// same right-hand side (the model's own). Each side runs REPEATS times, alternating, and its
// best time counts (one run of either varies by about 5 % on a busy machine). Prints both rates
// and their ratio.
// usage: bench_boost_odeint [PROBLEMS=64] [PERIODS=40] [REPEATS=3]
#include <omp.h>

#include <algorithm>
#include <array>
#include <boost/numeric/odeint.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "kernels/model_traits.hpp"
#include "models/keller_miksis.hpp"
#include "src/backends/backend.hpp"

using odeatlas::models::KellerMiksis;

int main(int argc, char** argv) {
  const int problems = argc > 1 ? std::atoi(argv[1]) : 64, periods = argc > 2 ? std::atoi(argv[2]) : 40;
  const int repeats = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
  std::vector<std::vector<double>> params;
  for (int i = 0; i < problems; ++i) {
    std::vector<double> p;
    for (const auto& s : KellerMiksis::parameters) p.push_back(s.default_value);
    p[0] = 1.5;  // pa1 [bar]
    p[1] = 0.0;  // pa2
    p[2] = std::pow(10.0, -1.2293641268503577 + (0.4696058774856612 + 1.2293641268503577) * i / std::max(1, problems - 1));
    params.push_back(p);
  }

  // Boost.odeint: controlled Cash-Karp 5(4), one problem after the other, one thread.
  using State = std::array<double, 2>;
  namespace ode = boost::numeric::odeint;
  long long boost_steps = 0;
  std::vector<double> boost_y1;
  auto run_boost = [&] {
    boost_steps = 0;
    boost_y1.clear();
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& p : params) {
      const KellerMiksis m = odeatlas::make_model<KellerMiksis>(p.data());
      auto rhs = [&](const State& x, State& dx, double t) {
        odeatlas::Vec<2> y, dy;
        y[0] = x[0];
        y[1] = x[1];
        m.rhs(t, y, dy);
        dx[0] = dy[0];
        dx[1] = dy[1];
      };
      State x{1.0, 0.0};
      boost_steps += static_cast<long long>(ode::integrate_adaptive(
          ode::make_controlled(1e-10, 1e-10, ode::runge_kutta_cash_karp54<State>()), rhs, x, 0.0, double(periods), 1e-3));
      boost_y1.push_back(x[0]);
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };

  // odeatlas's CPU backend on one thread: the same problems and periods.
  omp_set_num_threads(1);
  odeatlas::BatchRequest rq;
  rq.model = "keller_miksis";
  rq.solver.method = "rkck45";
  rq.solver.rtol = {1e-10};
  rq.solver.atol = {1e-10};
  rq.protocol.section_period = 1.0;
  rq.protocol.transient_periods = periods;
  rq.protocol.recorded_periods = 0;
  rq.protocol.t_end = periods;
  rq.count = problems;
  for (std::size_t k = 0; k < params[0].size(); ++k)
    for (const auto& p : params) rq.params.push_back(p[k]);
  rq.y0.assign(static_cast<std::size_t>(problems), 1.0);
  rq.y0.resize(2 * static_cast<std::size_t>(problems), 0.0);
  odeatlas::BatchResult r;
  auto backend = odeatlas::make_cpu_backend(1);
  double boost_s = HUGE_VAL, odeatlas_s = HUGE_VAL;
  for (int k = 0; k < repeats; ++k) {
    boost_s = std::fmin(boost_s, run_boost());
    r = odeatlas::BatchResult{};
    backend->run(rq, r);
    odeatlas_s = std::fmin(odeatlas_s, r.kernel_seconds);
  }
  long long steps = 0;
  int agree = 0;  // final radii within 1e-6: the rest are chaotic orbits that separate
  for (int i = 0; i < problems; ++i) {
    steps += r.get<odeatlas::Output::accepted>()[static_cast<std::size_t>(i)];
    const double a = r.get<odeatlas::Output::final_state>()[static_cast<std::size_t>(i)], b = boost_y1[static_cast<std::size_t>(i)];
    agree += std::fabs(a - b) <= 1e-6 * std::fmax(1.0, std::fabs(b));
  }
  const double pp = double(problems) * periods;
  std::printf("sample: %d problems x %d forcing periods, rtol = atol = 1e-10, one core, best of %d runs each\n", problems,
              periods, repeats);
  std::printf("Boost.odeint controlled runge_kutta_cash_karp54: %.3f s, %.4g problem-periods/s, %.1f steps per period\n",
              boost_s, pp / boost_s, double(boost_steps) / pp);
  std::printf("odeatlas CPU backend rkck45 (1 thread):          %.3f s, %.4g problem-periods/s, %.1f steps per period\n",
              odeatlas_s, pp / odeatlas_s, double(steps) / pp);
  std::printf("ratio odeatlas / Boost (problem-periods/s): %.2f   (final y1 agrees to 1e-6 for %d of %d problems)\n",
              boost_s / odeatlas_s, agree, problems);
  return 0;
}
