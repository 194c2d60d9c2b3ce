// The SIMD lanes of the blocked coordinate kernels. Private to the kernels' .cpp files
// (mean_value_coordinates.cpp and green_coordinates.cpp): not part of semcage's interface, and
// to be included nowhere else.
//
// Each of those files includes it twice:
//   1. at file scope, with its other includes: the system headers the lanes need and
//      SEMCAGE_SIMD_X86 (1 where the x86 kernels are compiled);
//   2. inside its anonymous namespace in semcage, with SEMCAGE_SIMD_KERNEL_INC naming its kernel
//      .inc, after declaring what that kernel uses and RangeKernel (the type of compute_range).
//      That defines the constants of Cephes' arctangent, then namespaces portable, avx2 and
//      avx512, each with kLanes, the vector type Vd, its mask type Mask, the lane operations and
//      the kernel .inc compiled there (SEMCAGE_SIMD_OP and SEMCAGE_SIMD_KERNEL are the target
//      attributes of the kernel's inline helpers and of the kernel), and then cpu_has(kernel),
//      KernelChoice and kernel_for(kernel) for the file's kernel enum (huge pages: core/memory.h).
//
// The operations (a superset of what each kernel uses; see the kernels' .inc for theirs):
//   set1 load store storeu            (load/store: 64-byte aligned; storeu: any address)
//   add sub mul div sqrt rsqrt vmin vmax vabs  (div, sqrt and rsqrt may be off by an ulp or two)
//   fma(a, b, c) = a*b + c, fms(a, b, c) = a*b - c
//   exponent(x), mantissa(x)          (x = mantissa * 2^exponent, mantissa in [1, 2), x > 0 finite)
//   lt gt le mand mor                 (comparisons false on NaN; mask and, or)
//   select(m, a, b) = m ? a : b, masked_add(acc, m, a) = m ? acc + a : acc, bits(m) (lane bits)
// All arithmetic is double precision.

#ifndef SEMCAGE_SIMD_KERNEL_INC
// ---- 1. File scope ---------------------------------------------------------------------------
#ifndef SEMCAGE_CORE_SIMD_LANES_H
#define SEMCAGE_CORE_SIMD_LANES_H

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>
#define SEMCAGE_SIMD_X86 1
#else
#define SEMCAGE_SIMD_X86 0
#endif

#endif  // SEMCAGE_CORE_SIMD_LANES_H

#else
// ---- 2. Inside the including file's anonymous namespace -------------------------------------

// Cephes' arctangent (S. L. Moshier, atan.c): its rational approximation on |r| <= 0.66,
// P(z) / Q(z) with z = r^2 and Q monic.
constexpr double kAtanP[5] = {-8.750608600031904122785E-1, -1.615753718733365076637E1, -7.500855792314704667340E1,
                              -1.228866684490136173410E2, -6.485021904942025371773E1};
constexpr double kAtanQ[5] = {2.485846490142306297962E1, 1.650270098316988542046E2, 4.328810604912902668951E2,
                              4.853903996359136964868E2, 1.945506571482613964425E2};
constexpr double kPiO4 = 7.85398163397448309616E-1;
constexpr double kPiO2 = 1.57079632679489661923E0;

namespace portable {
constexpr int kLanes = 1;
using Vd = double;
using Mask = bool;
#define SEMCAGE_SIMD_OP inline
#define SEMCAGE_SIMD_KERNEL
SEMCAGE_SIMD_OP Vd set1(double a) { return a; }
SEMCAGE_SIMD_OP Vd load(const double* p) { return *p; }
SEMCAGE_SIMD_OP void store(double* p, Vd a) { *p = a; }
SEMCAGE_SIMD_OP void storeu(double* p, Vd a) { *p = a; }
SEMCAGE_SIMD_OP Vd add(Vd a, Vd b) { return a + b; }
SEMCAGE_SIMD_OP Vd sub(Vd a, Vd b) { return a - b; }
SEMCAGE_SIMD_OP Vd mul(Vd a, Vd b) { return a * b; }
SEMCAGE_SIMD_OP Vd div(Vd a, Vd b) { return a / b; }
SEMCAGE_SIMD_OP Vd fma(Vd a, Vd b, Vd c) { return a * b + c; }
SEMCAGE_SIMD_OP Vd fms(Vd a, Vd b, Vd c) { return a * b - c; }
SEMCAGE_SIMD_OP Vd sqrt(Vd a) { return std::sqrt(a); }
SEMCAGE_SIMD_OP Vd rsqrt(Vd a) { return 1.0 / std::sqrt(a); }
SEMCAGE_SIMD_OP Vd vmin(Vd a, Vd b) { return b < a ? b : a; }
SEMCAGE_SIMD_OP Vd vmax(Vd a, Vd b) { return b > a ? b : a; }
SEMCAGE_SIMD_OP Vd vabs(Vd a) { return std::abs(a); }
// As the AVX2 forms, from the bits (positive normal numbers; anything else is a flagged lane).
SEMCAGE_SIMD_OP Vd exponent(Vd a) {
  return static_cast<double>(static_cast<int>(std::bit_cast<std::uint64_t>(a) >> 52) - 1023);
}
SEMCAGE_SIMD_OP Vd mantissa(Vd a) {
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);
}
SEMCAGE_SIMD_OP Mask lt(Vd a, Vd b) { return a < b; }
SEMCAGE_SIMD_OP Mask gt(Vd a, Vd b) { return a > b; }
SEMCAGE_SIMD_OP Mask le(Vd a, Vd b) { return a <= b; }
SEMCAGE_SIMD_OP Mask mand(Mask a, Mask b) { return a && b; }
SEMCAGE_SIMD_OP Mask mor(Mask a, Mask b) { return a || b; }
SEMCAGE_SIMD_OP Vd select(Mask m, Vd a, Vd b) { return m ? a : b; }
SEMCAGE_SIMD_OP Vd masked_add(Vd acc, Mask m, Vd a) { return m ? acc + a : acc; }
SEMCAGE_SIMD_OP unsigned bits(Mask m) { return m ? 1u : 0u; }
#include SEMCAGE_SIMD_KERNEL_INC
#undef SEMCAGE_SIMD_OP
#undef SEMCAGE_SIMD_KERNEL
}  // namespace portable

#if SEMCAGE_SIMD_X86
namespace avx2 {
constexpr int kLanes = 4;
using Vd = __m256d;
using Mask = __m256d;
#define SEMCAGE_SIMD_OP __attribute__((always_inline, target("avx2,fma"))) inline
#define SEMCAGE_SIMD_KERNEL __attribute__((target("avx2,fma")))
SEMCAGE_SIMD_OP Vd set1(double a) { return _mm256_set1_pd(a); }
SEMCAGE_SIMD_OP Vd load(const double* p) { return _mm256_load_pd(p); }
SEMCAGE_SIMD_OP void store(double* p, Vd a) { _mm256_store_pd(p, a); }
SEMCAGE_SIMD_OP void storeu(double* p, Vd a) { _mm256_storeu_pd(p, a); }
SEMCAGE_SIMD_OP Vd add(Vd a, Vd b) { return _mm256_add_pd(a, b); }
SEMCAGE_SIMD_OP Vd sub(Vd a, Vd b) { return _mm256_sub_pd(a, b); }
SEMCAGE_SIMD_OP Vd mul(Vd a, Vd b) { return _mm256_mul_pd(a, b); }
SEMCAGE_SIMD_OP Vd div(Vd a, Vd b) { return _mm256_div_pd(a, b); }
SEMCAGE_SIMD_OP Vd fma(Vd a, Vd b, Vd c) { return _mm256_fmadd_pd(a, b, c); }
SEMCAGE_SIMD_OP Vd fms(Vd a, Vd b, Vd c) { return _mm256_fmsub_pd(a, b, c); }
SEMCAGE_SIMD_OP Vd sqrt(Vd a) { return _mm256_sqrt_pd(a); }
SEMCAGE_SIMD_OP Vd rsqrt(Vd a) { return _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_sqrt_pd(a)); }
SEMCAGE_SIMD_OP Vd vmin(Vd a, Vd b) { return _mm256_min_pd(a, b); }
SEMCAGE_SIMD_OP Vd vmax(Vd a, Vd b) { return _mm256_max_pd(a, b); }
SEMCAGE_SIMD_OP Vd vabs(Vd a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
// For positive normal numbers, from the bits: the biased exponent as a double through 2^52, and
// the significand with the exponent of 1. (Zero, denormals, infinities and NaN: flagged lanes.)
SEMCAGE_SIMD_OP Vd exponent(Vd a) {
  const __m256i e = _mm256_srli_epi64(_mm256_castpd_si256(a), 52);
  const __m256d two52 = _mm256_set1_pd(4503599627370496.0);
  return _mm256_sub_pd(_mm256_or_pd(_mm256_castsi256_pd(e), two52), _mm256_set1_pd(4503599627370496.0 + 1023.0));
}
SEMCAGE_SIMD_OP Vd mantissa(Vd a) {
  const __m256d fraction = _mm256_castsi256_pd(_mm256_set1_epi64x(0x000FFFFFFFFFFFFFLL));
  return _mm256_or_pd(_mm256_and_pd(a, fraction), _mm256_set1_pd(1.0));
}
SEMCAGE_SIMD_OP Mask lt(Vd a, Vd b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
SEMCAGE_SIMD_OP Mask gt(Vd a, Vd b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
SEMCAGE_SIMD_OP Mask le(Vd a, Vd b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
SEMCAGE_SIMD_OP Mask mand(Mask a, Mask b) { return _mm256_and_pd(a, b); }
SEMCAGE_SIMD_OP Mask mor(Mask a, Mask b) { return _mm256_or_pd(a, b); }
SEMCAGE_SIMD_OP Vd select(Mask m, Vd a, Vd b) { return _mm256_blendv_pd(b, a, m); }
SEMCAGE_SIMD_OP Vd masked_add(Vd acc, Mask m, Vd a) { return _mm256_add_pd(acc, _mm256_and_pd(m, a)); }
SEMCAGE_SIMD_OP unsigned bits(Mask m) { return static_cast<unsigned>(_mm256_movemask_pd(m)); }
#include SEMCAGE_SIMD_KERNEL_INC
#undef SEMCAGE_SIMD_OP
#undef SEMCAGE_SIMD_KERNEL
}  // namespace avx2

namespace avx512 {
constexpr int kLanes = 8;
using Vd = __m512d;
using Mask = __mmask8;
#define SEMCAGE_SIMD_OP __attribute__((always_inline, target("avx512f"))) inline
#define SEMCAGE_SIMD_KERNEL __attribute__((target("avx512f")))
SEMCAGE_SIMD_OP Vd set1(double a) { return _mm512_set1_pd(a); }
SEMCAGE_SIMD_OP Vd load(const double* p) { return _mm512_load_pd(p); }
SEMCAGE_SIMD_OP void store(double* p, Vd a) { _mm512_store_pd(p, a); }
SEMCAGE_SIMD_OP void storeu(double* p, Vd a) { _mm512_storeu_pd(p, a); }
SEMCAGE_SIMD_OP Vd add(Vd a, Vd b) { return _mm512_add_pd(a, b); }
SEMCAGE_SIMD_OP Vd sub(Vd a, Vd b) { return _mm512_sub_pd(a, b); }
SEMCAGE_SIMD_OP Vd mul(Vd a, Vd b) { return _mm512_mul_pd(a, b); }
SEMCAGE_SIMD_OP Vd fma(Vd a, Vd b, Vd c) { return _mm512_fmadd_pd(a, b, c); }
SEMCAGE_SIMD_OP Vd fms(Vd a, Vd b, Vd c) { return _mm512_fmsub_pd(a, b, c); }
SEMCAGE_SIMD_OP Vd fnma(Vd a, Vd b, Vd c) { return _mm512_fnmadd_pd(a, b, c); }  // c - a*b
// Division and square roots from the 14-bit estimates (vrcp14pd, vrsqrt14pd) and Newton steps on
// the FMA units, which keep up with the rest of the kernels where vdivpd and vsqrtpd do not;
// within an ulp or two of the correctly rounded result. Zero gives NaN (a flagged lane) in div
// and rsqrt, and 0 in sqrt.
SEMCAGE_SIMD_OP Vd div(Vd a, Vd b) {
  Vd r = _mm512_mask_rcp14_pd(b, 0xff, b);
  r = fma(r, fnma(b, r, _mm512_set1_pd(1.0)), r);  // 28 bits
  const Vd q = _mm512_mul_pd(a, r);
  return fma(r, fnma(b, q, a), q);  // q + r (a - b q)
}
SEMCAGE_SIMD_OP Vd rsqrt(Vd a) {
  const Vd h = _mm512_mul_pd(_mm512_set1_pd(0.5), a), three_halves = _mm512_set1_pd(1.5);
  Vd y = _mm512_mask_rsqrt14_pd(a, 0xff, a);
  y = _mm512_mul_pd(y, fnma(_mm512_mul_pd(h, y), y, three_halves));  // 28 bits
  return _mm512_mul_pd(y, fnma(_mm512_mul_pd(h, y), y, three_halves));
}
SEMCAGE_SIMD_OP Vd sqrt(Vd a) {
  Vd y = _mm512_mask_rsqrt14_pd(a, 0xff, a);
  y = _mm512_mul_pd(y, fnma(_mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(0.5), a), y), y, _mm512_set1_pd(1.5)));
  const Vd s = _mm512_mul_pd(a, y);
  const Vd r = fma(_mm512_mul_pd(_mm512_set1_pd(0.5), y), fnma(s, s, a), s);  // s + (a - s^2) / (2 sqrt a)
  return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(a, _mm512_setzero_pd(), _CMP_GT_OQ), r);
}
// The _mask forms with an all-ones mask: GCC 12's plain forms start from _mm512_undefined_pd and
// warn (-Wmaybe-uninitialized, GCC bug 105593); the code generated is the same.
SEMCAGE_SIMD_OP Vd vmin(Vd a, Vd b) { return _mm512_mask_min_pd(a, 0xff, a, b); }
SEMCAGE_SIMD_OP Vd vmax(Vd a, Vd b) { return _mm512_mask_max_pd(a, 0xff, a, b); }
SEMCAGE_SIMD_OP Vd vabs(Vd a) { return _mm512_abs_pd(a); }
SEMCAGE_SIMD_OP Vd exponent(Vd a) { return _mm512_mask_getexp_pd(a, 0xff, a); }
SEMCAGE_SIMD_OP Vd mantissa(Vd a) { return _mm512_mask_getmant_pd(a, 0xff, a, _MM_MANT_NORM_1_2, _MM_MANT_SIGN_zero); }
SEMCAGE_SIMD_OP Mask lt(Vd a, Vd b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
SEMCAGE_SIMD_OP Mask gt(Vd a, Vd b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
SEMCAGE_SIMD_OP Mask le(Vd a, Vd b) { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
SEMCAGE_SIMD_OP Mask mand(Mask a, Mask b) { return static_cast<Mask>(a & b); }
SEMCAGE_SIMD_OP Mask mor(Mask a, Mask b) { return static_cast<Mask>(a | b); }
SEMCAGE_SIMD_OP Vd select(Mask m, Vd a, Vd b) { return _mm512_mask_blend_pd(m, b, a); }
SEMCAGE_SIMD_OP Vd masked_add(Vd acc, Mask m, Vd a) { return _mm512_mask_add_pd(acc, m, acc, a); }
SEMCAGE_SIMD_OP unsigned bits(Mask m) { return static_cast<unsigned>(m); }
#include SEMCAGE_SIMD_KERNEL_INC
#undef SEMCAGE_SIMD_OP
#undef SEMCAGE_SIMD_KERNEL
}  // namespace avx512
#endif

// Whether this CPU runs the kernel (Kernel: MvcKernel or GreenKernel, with avx2 and avx512).
template <class Kernel>
bool cpu_has(Kernel kernel) {
#if SEMCAGE_SIMD_X86
  switch (kernel) {
    case Kernel::avx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Kernel::avx512:
      return __builtin_cpu_supports("avx512f");
    default:
      return true;
  }
#else
  return kernel != Kernel::avx2 && kernel != Kernel::avx512;
#endif
}

struct KernelChoice {
  RangeKernel run;
  int lanes;
};

template <class Kernel>
KernelChoice kernel_for(Kernel kernel) {
#if SEMCAGE_SIMD_X86
  if (kernel == Kernel::avx512) return {avx512::compute_range, avx512::kLanes};
  if (kernel == Kernel::avx2) return {avx2::compute_range, avx2::kLanes};
#else
  (void)kernel;
#endif
  return {portable::compute_range, portable::kLanes};
}

#endif  // SEMCAGE_SIMD_KERNEL_INC
