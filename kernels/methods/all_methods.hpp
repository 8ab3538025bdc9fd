// The integration methods a job or the command line can name.
#pragma once

#include "kernels/methods/cash_karp45.hpp"
#include "kernels/methods/dormand_prince54.hpp"
#include "kernels/methods/rk4.hpp"
#include "kernels/type_list.hpp"

namespace odeatlas {

using AllMethods = TypeList<Rk4, CashKarp45, DormandPrince54>;

}  // namespace odeatlas
