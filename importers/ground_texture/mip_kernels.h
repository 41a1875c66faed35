// Per-pixel sampling kernels of MipTexture (internal; included by
// mip_texture.cc only). A texel is 4 bytes (R, G, B, 0) of sqrt codes;
// code^2 (<= 65025) is computed exactly in 16-bit lanes, weighted in float
// and scaled by 1 / 65025 once per sample.
//
// One trilinear tap handles x and y of both levels in one SSE register;
// sub-texel positions are 8-bit fixed point (as on GPUs). Wrap modes:
// kClampMode clamps to the edge texels, kPow2Mode wraps power-of-two
// levels with a mask, kGeneralMode wraps any size with a float modulo.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstring>

#include "importers/ground_texture/mip_texture.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dcslam {
namespace mip_detail {

enum WrapMode { kClampMode = 0, kPow2Mode = 1, kGeneralMode = 2 };

// floor() for |x| < 2^62 without a libm call (baseline x86-64 has no
// roundsd).
inline double FloorFast(double x) {
  const double t = static_cast<double>(static_cast<int64_t>(x));
  return t > x ? t - 1.0 : t;
}

// Wraps u into [0, n] (period n); NaN and huge values go to 0.
inline double WrapCoord(double u, double n, double inv_n) {
  if (!(std::abs(u) < 1e15)) return 0.0;
  return u - FloorFast(u * inv_n) * n;
}

// Bounded double -> float (the kernels clamp again; NaN stays NaN).
inline float ToFloat(double x) {
  return static_cast<float>(x > 1e7 ? 1e7 : (x < -1e7 ? -1e7 : x));
}

// log2 for the level of detail: exponent plus a quartic for ln of the
// mantissa (error < 1e-4 levels; libm's log2f is several times slower).
inline float FastLog2(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, 4);
  const int exponent = static_cast<int>((bits >> 23) & 255) - 127;
  bits = (bits & 0x7FFFFFu) | 0x3F800000u;
  float m;
  std::memcpy(&m, &bits, 4);  // [1, 2)
  const float ln_m =
      -1.7417939f +
      (2.8212026f + (-1.4699568f + (0.44717955f - 0.056570851f * m) * m) * m) *
          m;
  return exponent + 1.44269504f * ln_m;
}

// The two levels of a trilinear sample and their weights.
struct LevelPair {
  const Level* a;
  const Level* b;
  float wa, wb;  // wb == 0: level a only
};
inline LevelPair PickLevels(const Level* levels, int num_levels, float lod) {
  const int last = num_levels - 1;
  lod = lod > 0.0f ? lod : 0.0f;  // NaN -> 0
  lod = lod < last ? lod : static_cast<float>(last);
  const int l0 = static_cast<int>(lod);
  const float f = lod - l0;
  if (f < 1e-3f || l0 >= last) return {&levels[l0], &levels[l0], 1.0f, 0.0f};
  return {&levels[l0], &levels[l0 + 1], 1.0f - f, f};
}

#if defined(__SSE2__)

using Acc = __m128;
inline Acc AccZero() { return _mm_setzero_ps(); }
inline Eigen::Vector3f AccResult(Acc acc) {
  alignas(16) float v[4];
  _mm_store_ps(v, _mm_mul_ps(acc, _mm_set1_ps(1.0f / 65025.0f)));
  return Eigen::Vector3f(v[0], v[1], v[2]);
}

inline __m128i Load32(const uint8_t* p) {
  int32_t word;
  std::memcpy(&word, p, 4);
  return _mm_cvtsi32_si128(word);
}

inline void Blend4(const uint8_t* t00, const uint8_t* t10, const uint8_t* t01,
                   const uint8_t* t11, float w00, float w10, float w01,
                   float w11, Acc* acc) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i all =
      _mm_unpacklo_epi64(_mm_unpacklo_epi32(Load32(t00), Load32(t10)),
                         _mm_unpacklo_epi32(Load32(t01), Load32(t11)));
  __m128i lo = _mm_unpacklo_epi8(all, zero);  // t00, t10 as 16-bit
  __m128i hi = _mm_unpackhi_epi8(all, zero);  // t01, t11
  lo = _mm_mullo_epi16(lo, lo);
  hi = _mm_mullo_epi16(hi, hi);
  __m128 sum = _mm_mul_ps(_mm_cvtepi32_ps(_mm_unpacklo_epi16(lo, zero)),
                          _mm_set1_ps(w00));
  sum =
      _mm_add_ps(sum, _mm_mul_ps(_mm_cvtepi32_ps(_mm_unpackhi_epi16(lo, zero)),
                                 _mm_set1_ps(w10)));
  sum =
      _mm_add_ps(sum, _mm_mul_ps(_mm_cvtepi32_ps(_mm_unpacklo_epi16(hi, zero)),
                                 _mm_set1_ps(w01)));
  sum =
      _mm_add_ps(sum, _mm_mul_ps(_mm_cvtepi32_ps(_mm_unpackhi_epi16(hi, zero)),
                                 _mm_set1_ps(w11)));
  *acc = _mm_add_ps(*acc, sum);
}

// [a0, a1, b0, b1]
inline __m128 Pair(const float* a, const float* b) {
  const __m128 lo =
      _mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(a));
  return _mm_loadh_pi(lo, reinterpret_cast<const __m64*>(b));
}
inline __m128i PairI(const int32_t* a, const int32_t* b) {
  return _mm_unpacklo_epi64(
      _mm_loadl_epi64(reinterpret_cast<const __m128i*>(a)),
      _mm_loadl_epi64(reinterpret_cast<const __m128i*>(b)));
}
inline __m128 FloorPs(__m128 x) {  // for |x| < 2^31
  const __m128 t = _mm_cvtepi32_ps(_mm_cvttps_epi32(x));
  return _mm_sub_ps(t, _mm_and_ps(_mm_cmpgt_ps(t, x), _mm_set1_ps(1.0f)));
}

// Adds weight * trilinear sample at (u, v) (level-0 texels; for the wrap
// modes within a few periods of [0, width)).
template <int kMode>
inline void Tap(const LevelPair& p, float u, float v, float weight, Acc* acc) {
  const Level& a = *p.a;
  const Level& b = *p.b;
  const __m128 x =
      _mm_sub_ps(_mm_mul_ps(_mm_setr_ps(u, v, u, v), Pair(a.fscale, b.fscale)),
                 _mm_set1_ps(0.5f));
  __m128i i0, i1;
  __m128 frac;
  if (kMode == kGeneralMode) {
    const __m128 n = Pair(a.fsize, b.fsize);
    const __m128 xc = _mm_max_ps(_mm_min_ps(x, _mm_set1_ps(4e6f)),
                                 _mm_set1_ps(-4e6f));  // NaN -> bound
    const __m128 fl = FloorPs(xc);
    frac = _mm_sub_ps(xc, fl);
    __m128 f0 = _mm_sub_ps(
        fl, _mm_mul_ps(FloorPs(_mm_mul_ps(fl, Pair(a.finv, b.finv))), n));
    f0 = _mm_sub_ps(f0, _mm_and_ps(_mm_cmpge_ps(f0, n), n));
    f0 = _mm_add_ps(f0, _mm_and_ps(_mm_cmplt_ps(f0, _mm_setzero_ps()), n));
    __m128 f1 = _mm_add_ps(f0, _mm_set1_ps(1.0f));
    f1 = _mm_sub_ps(f1, _mm_and_ps(_mm_cmpge_ps(f1, n), n));
    i0 = _mm_cvttps_epi32(f0);
    i1 = _mm_cvttps_epi32(f1);
  } else {
    __m128 xc;
    if (kMode == kClampMode) {
      xc = _mm_min_ps(_mm_max_ps(x, _mm_setzero_ps()), Pair(a.fmax, b.fmax));
    } else {
      xc = _mm_max_ps(_mm_min_ps(x, _mm_set1_ps(4e6f)), _mm_set1_ps(-4e6f));
    }
    const __m128i fixed = _mm_cvtps_epi32(_mm_mul_ps(xc, _mm_set1_ps(256.0f)));
    const __m128i fl = _mm_srai_epi32(fixed, 8);  // floor, also below 0
    frac =
        _mm_mul_ps(_mm_cvtepi32_ps(_mm_and_si128(fixed, _mm_set1_epi32(255))),
                   _mm_set1_ps(1.0f / 256.0f));
    const __m128i next = _mm_add_epi32(fl, _mm_set1_epi32(1));
    if (kMode == kClampMode) {
      i0 = fl;
      // next - 1 where next > n - 1 (the compare is -1 there).
      i1 = _mm_add_epi32(next, _mm_cmpgt_epi32(next, PairI(a.imax, b.imax)));
    } else {
      const __m128i mask = PairI(a.imax, b.imax);  // n - 1 = mask
      i0 = _mm_and_si128(fl, mask);
      i1 = _mm_and_si128(next, mask);
    }
  }
  alignas(16) int32_t c0[4], c1[4];
  alignas(16) float fr[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(c0), i0);
  _mm_store_si128(reinterpret_cast<__m128i*>(c1), i1);
  _mm_store_ps(fr, frac);
  const auto blend = [&](const Level& level, int k, float w) {
    const uint8_t* base = level.texels.data();
    const size_t stride = static_cast<size_t>(level.width) * 4;
    const uint8_t* r0 = base + c0[k + 1] * stride;
    const uint8_t* r1 = base + c1[k + 1] * stride;
    const float ax = fr[k], ay = fr[k + 1], bx = 1.0f - ax, by = 1.0f - ay;
    Blend4(r0 + c0[k] * 4, r0 + c1[k] * 4, r1 + c0[k] * 4, r1 + c1[k] * 4,
           w * bx * by, w * ax * by, w * bx * ay, w * ax * ay, acc);
  };
  blend(a, 0, weight * p.wa);
  if (p.wb > 0.0f) blend(b, 2, weight * p.wb);
}

// Texel indices and fractions of one axis for 4 taps of one level.
template <int kMode>
inline void Axis4(__m128 x, const Level& level, int axis, __m128i* i0,
                  __m128i* i1, __m128* frac) {
  if (kMode == kGeneralMode) {
    const __m128 n = _mm_set1_ps(level.fsize[axis]);
    x = _mm_max_ps(_mm_min_ps(x, _mm_set1_ps(4e6f)), _mm_set1_ps(-4e6f));
    const __m128 fl = FloorPs(x);
    *frac = _mm_sub_ps(x, fl);
    __m128 f0 = _mm_sub_ps(
        fl,
        _mm_mul_ps(FloorPs(_mm_mul_ps(fl, _mm_set1_ps(level.finv[axis]))), n));
    f0 = _mm_sub_ps(f0, _mm_and_ps(_mm_cmpge_ps(f0, n), n));
    f0 = _mm_add_ps(f0, _mm_and_ps(_mm_cmplt_ps(f0, _mm_setzero_ps()), n));
    __m128 f1 = _mm_add_ps(f0, _mm_set1_ps(1.0f));
    f1 = _mm_sub_ps(f1, _mm_and_ps(_mm_cmpge_ps(f1, n), n));
    *i0 = _mm_cvttps_epi32(f0);
    *i1 = _mm_cvttps_epi32(f1);
    return;
  }
  if (kMode == kClampMode) {
    x = _mm_min_ps(_mm_max_ps(x, _mm_setzero_ps()),
                   _mm_set1_ps(level.fmax[axis]));
  } else {
    x = _mm_max_ps(_mm_min_ps(x, _mm_set1_ps(4e6f)), _mm_set1_ps(-4e6f));
  }
  const __m128i fixed = _mm_cvtps_epi32(_mm_mul_ps(x, _mm_set1_ps(256.0f)));
  const __m128i fl = _mm_srai_epi32(fixed, 8);
  *frac = _mm_mul_ps(_mm_cvtepi32_ps(_mm_and_si128(fixed, _mm_set1_epi32(255))),
                     _mm_set1_ps(1.0f / 256.0f));
  const __m128i next = _mm_add_epi32(fl, _mm_set1_epi32(1));
  const __m128i imax = _mm_set1_epi32(level.imax[axis]);
  if (kMode == kClampMode) {
    *i0 = fl;
    *i1 = _mm_add_epi32(next, _mm_cmpgt_epi32(next, imax));
  } else {
    *i0 = _mm_and_si128(fl, imax);
    *i1 = _mm_and_si128(next, imax);
  }
}

// n <= 4 trilinear taps at (u[k], v[k]), each weighted `weight`, with the
// coordinate arithmetic of all taps in the SSE lanes.
template <int kMode>
inline void Taps4(const LevelPair& p, const float* u, const float* v, int n,
                  float weight, Acc* acc) {
  const __m128 uu = _mm_loadu_ps(u), vv = _mm_loadu_ps(v);
  const auto level_taps = [&](const Level& level, float w) {
    __m128i x0, x1, y0, y1;
    __m128 fx, fy;
    Axis4<kMode>(_mm_sub_ps(_mm_mul_ps(uu, _mm_set1_ps(level.fscale[0])),
                            _mm_set1_ps(0.5f)),
                 level, 0, &x0, &x1, &fx);
    Axis4<kMode>(_mm_sub_ps(_mm_mul_ps(vv, _mm_set1_ps(level.fscale[1])),
                            _mm_set1_ps(0.5f)),
                 level, 1, &y0, &y1, &fy);
    const __m128 ww = _mm_set1_ps(w);
    const __m128 gx = _mm_sub_ps(_mm_set1_ps(1.0f), fx);
    const __m128 gy = _mm_mul_ps(_mm_sub_ps(_mm_set1_ps(1.0f), fy), ww);
    fy = _mm_mul_ps(fy, ww);
    alignas(16) float w00[4], w10[4], w01[4], w11[4];
    alignas(16) int32_t ix0[4], ix1[4], iy0[4], iy1[4];
    _mm_store_ps(w00, _mm_mul_ps(gx, gy));
    _mm_store_ps(w10, _mm_mul_ps(fx, gy));
    _mm_store_ps(w01, _mm_mul_ps(gx, fy));
    _mm_store_ps(w11, _mm_mul_ps(fx, fy));
    _mm_store_si128(reinterpret_cast<__m128i*>(ix0), x0);
    _mm_store_si128(reinterpret_cast<__m128i*>(ix1), x1);
    _mm_store_si128(reinterpret_cast<__m128i*>(iy0), y0);
    _mm_store_si128(reinterpret_cast<__m128i*>(iy1), y1);
    const uint8_t* base = level.texels.data();
    const size_t stride = static_cast<size_t>(level.width) * 4;
    for (int k = 0; k < n; ++k) {
      const uint8_t* r0 = base + iy0[k] * stride;
      const uint8_t* r1 = base + iy1[k] * stride;
      Blend4(r0 + ix0[k] * 4, r0 + ix1[k] * 4, r1 + ix0[k] * 4, r1 + ix1[k] * 4,
             w00[k], w10[k], w01[k], w11[k], acc);
    }
  };
  level_taps(*p.a, weight * p.wa);
  if (p.wb > 0.0f) level_taps(*p.b, weight * p.wb);
}

#else  // Portable scalar version of the same arithmetic.

struct Acc {
  float v[4];
};
inline Acc AccZero() { return Acc{{0, 0, 0, 0}}; }
inline Eigen::Vector3f AccResult(const Acc& acc) {
  return Eigen::Vector3f(acc.v[0], acc.v[1], acc.v[2]) * (1.0f / 65025.0f);
}

inline void Axis(float x, int n, int mode, int* i0, int* i1, float* frac) {
  x = x > -4e6f ? x : -4e6f;  // NaN -> bound
  x = x < 4e6f ? x : 4e6f;
  if (mode == kClampMode) x = std::min(std::max(x, 0.0f), n - 1.0f);
  const float fl = std::floor(x);
  *frac = x - fl;
  const int64_t i = static_cast<int64_t>(fl);
  if (mode == kClampMode) {
    *i0 = static_cast<int>(i);
    *i1 = static_cast<int>(std::min<int64_t>(i + 1, n - 1));
  } else {
    *i0 = static_cast<int>(((i % n) + n) % n);
    *i1 = (*i0 + 1) % n;
  }
}

template <int kMode>
inline void Tap(const LevelPair& p, float u, float v, float weight, Acc* acc) {
  const auto blend = [&](const Level& level, float w) {
    int x0, x1, y0, y1;
    float ax, ay;
    Axis(u * level.fscale[0] - 0.5f, level.width, kMode, &x0, &x1, &ax);
    Axis(v * level.fscale[1] - 0.5f, level.height, kMode, &y0, &y1, &ay);
    const uint8_t* base = level.texels.data();
    const size_t stride = static_cast<size_t>(level.width) * 4;
    const uint8_t* t[4] = {
        base + y0 * stride + x0 * 4, base + y0 * stride + x1 * 4,
        base + y1 * stride + x0 * 4, base + y1 * stride + x1 * 4};
    const float wt[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay,
                         ax * ay};
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 4; ++k) {
        const float code = t[k][c];
        acc->v[c] += w * wt[k] * code * code;
      }
    }
  };
  blend(*p.a, weight * p.wa);
  if (p.wb > 0.0f) blend(*p.b, weight * p.wb);
}

template <int kMode>
inline void Taps4(const LevelPair& p, const float* u, const float* v, int n,
                  float weight, Acc* acc) {
  for (int k = 0; k < n; ++k) Tap<kMode>(p, u[k], v[k], weight, acc);
}

#endif

}  // namespace mip_detail
}  // namespace dcslam
