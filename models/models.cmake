# The built-in models: adding a model is one header in models/ and one line here (its name, as
# in jobs; its header; its C++ type). Each model's entry points are compiled in translation
# units of their own (cmake/model_units.cmake), one for the CPU and one for CUDA.
set(ODEATLAS_MODELS
    "harmonic|models/harmonic.hpp|models::Harmonic"
    "lorenz|models/lorenz.hpp|models::Lorenz"
    "duffing|models/duffing.hpp|models::Duffing"
    "bouncing_ball|models/bouncing_ball.hpp|models::BouncingBall"
    "pressure_relief_valve|models/pressure_relief_valve.hpp|models::PressureReliefValve"
    "keller_miksis|models/keller_miksis.hpp|models::KellerMiksis")
