// AVX-512 build of the per-subtile kernels of Step 3 (rendering) and Step 4 (rendering BP); the
// baseline build lives in raster_render.cpp, which dispatches at run time (the AVX2 build in
// raster_kernels_avx2.cpp). No FMA is enabled, so all builds perform the same IEEE operations
// in the same order and give bit-identical results.
#include "raster_kernels.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f,avx512dq,avx512bw,avx512vl"))), apply_to = function)
#pragma clang fp contract(off)
#else
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512bw,avx512vl")
#pragma GCC optimize("fp-contract=off")
#endif

namespace rtgs::golden::detail {
namespace avx512 {
#define RTGS_KERNEL_VB 64
#include "raster_kernels.inl"
#undef RTGS_KERNEL_VB
}  // namespace avx512

void forward_kernel_avx512(const KernelFwdArgs<float>& a) { avx512::forward_kernel(a); }
void forward_kernel_avx512(const KernelFwdArgs<double>& a) { avx512::forward_kernel(a); }
bool backward_kernel_avx512(const KernelBwdArgs<float>& a) { return avx512::backward_kernel(a); }
bool backward_kernel_avx512(const KernelBwdArgs<double>& a) { return avx512::backward_kernel(a); }
}  // namespace rtgs::golden::detail

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

namespace rtgs::golden::detail {
bool avx512_kernels_compiled() { return true; }
}  // namespace rtgs::golden::detail

#else  // not x86-64 GCC/Clang: baseline kernels only

namespace rtgs::golden::detail {
bool avx512_kernels_compiled() { return false; }
void forward_kernel_avx512(const KernelFwdArgs<float>&) {}
void forward_kernel_avx512(const KernelFwdArgs<double>&) {}
bool backward_kernel_avx512(const KernelBwdArgs<float>&) { return false; }
bool backward_kernel_avx512(const KernelBwdArgs<double>&) { return false; }
}  // namespace rtgs::golden::detail

#endif
