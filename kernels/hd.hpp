// The one place that decorates single-source code for nvcc and g++ alike.
#pragma once

#if defined(__CUDACC__)
#  define ODEATLAS_HD __host__ __device__ __forceinline__
#  define ODEATLAS_HD_OUT_OF_LINE __host__ __device__ __noinline__
#  define ODEATLAS_UNROLL _Pragma("unroll")
#else
#  define ODEATLAS_HD inline
#  define ODEATLAS_HD_OUT_OF_LINE inline
#  define ODEATLAS_UNROLL _Pragma("GCC unroll 16")
#endif
