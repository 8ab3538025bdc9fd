// The list of models odeatlas knows: adding a model is one header and one line here.
#pragma once

#include "models/bouncing_ball.hpp"
#include "models/duffing.hpp"
#include "models/harmonic.hpp"
#include "models/keller_miksis.hpp"
#include "models/lorenz.hpp"
#include "models/pressure_relief_valve.hpp"
#include "kernels/type_list.hpp"

namespace odeatlas {

using AllModels =
    TypeList<models::Harmonic, models::Lorenz, models::Duffing, models::BouncingBall, models::PressureReliefValve,
             models::KellerMiksis>;

}  // namespace odeatlas
