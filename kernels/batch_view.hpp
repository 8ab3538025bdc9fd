// Device- or host-resident structure-of-arrays storage of a batch: element (row, problem) of an
// array lives at [row * count + problem]. Outputs (kernels/outputs.hpp) may be null: not recorded.
#pragma once

#include "kernels/outputs.hpp"

namespace odeatlas {

struct BatchView {
  long long count = 0;
  const double* y0 = nullptr;      ///< [component][problem]
  const double* params = nullptr;  ///< [coefficient][problem]: the model's constructor values (host_coefficients)
  const double* section_periods = nullptr;  ///< per problem; null: the protocol's
  OutputPointers out;              ///< [row][problem] per output (output_table's rows)
  int sample_capacity = 0;         ///< slots of the section ring (recorded sample j is in slot j % capacity)
  int max_period = 6;              ///< the period output looks for 1..max_period
  double period_tolerance = 1e-6;
  double winding_hysteresis = 1e-6;
  double* convergence = nullptr;   ///< [slot][component][problem]: transient section points (early stop; work space)

  template <Output O>
  ODEATLAS_HD output_element_t<O>* get() const {
    return out.get<O>();
  }
};

}  // namespace odeatlas
