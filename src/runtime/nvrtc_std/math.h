// NVRTC has no C library: its math functions are built in; the constants the kernels use.
#pragma once
#include <cuda/std/limits>
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#ifndef M_1_PI
#define M_1_PI 0.31830988618379067154
#endif
#ifndef HUGE_VAL
#define HUGE_VAL (::cuda::std::numeric_limits<double>::infinity())
#endif
#ifndef INFINITY
#define INFINITY (::cuda::std::numeric_limits<double>::infinity())
#endif
#ifndef NAN
#define NAN (::cuda::std::numeric_limits<double>::quiet_NaN())
#endif
