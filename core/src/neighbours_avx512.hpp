#pragma once
// The AVX-512 paths of the neighbour search, for neighbours.cpp only (built, like it, without FP
// contraction): one row of select() and one cell of build(), eight candidates at a time, each
// giving bit for bit what the scalar loop there gives. Without AVX-512 (kAvailable false) the
// functions are never called, and neighbours.cpp runs its scalar loops.
#include <meniscus/types.hpp>

#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>

namespace meniscus::avx512 {

inline constexpr bool kAvailable = true;

// GCC 12 warns that _mm512_sqrt_pd's own undefined pass-through operand "may be used uninitialized".
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// What every row of a chunk shares, broadcast once per chunk: the box's minimum-image constants and
// the radii. (Passed as the domain, they were reloaded and broadcast again for every row: the
// stores to the list might alias it.)
template <int D>
struct SelectConsts {
  __m512d len[D], half[D], nhalf[D], r2m, r2in;
  SelectConsts(const Domain<D>& dom, double r2_max, double r2_in) {
    for (int q = 0; q < D; ++q) {
      const double L = dom.hi[q] - dom.lo[q];
      len[q] = _mm512_set1_pd(L);
      half[q] = _mm512_set1_pd(0.5 * L);
      nhalf[q] = _mm512_set1_pd(-0.5 * L);
    }
    r2m = _mm512_set1_pd(r2_max);
    r2in = _mm512_set1_pd(r2_in);
  }
};

// One row of select(), eight candidates at a time: x_j gathered, r^2 summed in the scalar loop's
// order (d0^2 + d1^2 [+ d2^2], no FMA: this file is built without contraction) and the minimum
// image applied as the scalar Domain::separation does, so the pairs and r are bit-identical to it.
// The pairs inside the radius are compressed in a register and stored full width, as the scalar
// loop writes every candidate: the slots past them are overwritten by the next store or lie in the
// row's unused room. Near the end of the chunk's room (`limit`, where the next chunk's rows start,
// written by another thread) the store is masked to exactly the pairs (a compress straight to memory
// is slow on some CPUs: docs/performance-notes.md).
//
// `vtotal` is the Verlet list's size: every entry below it is a particle index (build() leaves no
// gaps), so eight indices read from k on are safe to load positions with while k + 8 <= vtotal.
//
// Banded: the pairs closer than sqrt(r2_in) go to the row (oj, orr at w), the others inside the
// radius to the thread's buffer (bj, br at *o, 8 slots of slack), for the caller to append.
template <int D, bool Banded = false>
[[gnu::always_inline]] static inline Index select_row(const Vec<D>* x, const Vec<D>& xi, const Index* vj, Index kb, Index ke, unsigned wrap_axes,
                                      const SelectConsts<D>& cs, Index* oj, double* orr, Index w,
                                      Index limit, Index vtotal, Index* bj = nullptr, double* br = nullptr,
                                      Index* o = nullptr) {
  static_assert(sizeof(Vec<D>) == D * sizeof(double), "positions must be D packed doubles");
  const double* const xb = x[0].data();
  __m512d xiv[D];
  bool per[D];
  for (int q = 0; q < D; ++q) {
    xiv[q] = _mm512_set1_pd(xi[q]);
    per[q] = (wrap_axes >> q & 1u) != 0;  // NeighbourList::wrap: only periodic axes are set
  }
  for (Index k = kb; k < ke; k += 8) {
    const Index left = ke - k;
    const __mmask8 valid = left >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
    // The Verlet list streams from L3 or memory (the passes between two selects evict it): fetch 1 kB ahead.
    _mm_prefetch(reinterpret_cast<const char*>(vj + k + 256), _MM_HINT_T0);
    const __m256i jj = _mm256_maskz_loadu_epi32(valid, vj + k);
    __m512d xs[D];
    // Eight plain loads of one position each, then the lanes sorted into x, y (, z): plain loads keep
    // more misses in flight than a gather. The indices are read from the list itself: lanes past the
    // row read the next row's particles, masked off below; only the list's last eight entries go
    // through the masked copy (its zero lanes read x[0]). This loop waits on the positions, not on the
    // index stream (docs/performance-notes.md).
    alignas(32) Index jv[8];
    const Index* jp = vj + k;
    if (k + 8 > vtotal) {
      _mm256_store_si256(reinterpret_cast<__m256i*>(jv), jj);
      jp = jv;
    }
    if constexpr (D == 2) {
      auto quad = [&](int b) {
        __m512d a = _mm512_zextpd128_pd512(_mm_loadu_pd(xb + 2 * static_cast<std::ptrdiff_t>(jp[b])));
        a = _mm512_insertf64x2(a, _mm_loadu_pd(xb + 2 * static_cast<std::ptrdiff_t>(jp[b + 1])), 1);
        a = _mm512_insertf64x2(a, _mm_loadu_pd(xb + 2 * static_cast<std::ptrdiff_t>(jp[b + 2])), 2);
        return _mm512_insertf64x2(a, _mm_loadu_pd(xb + 2 * static_cast<std::ptrdiff_t>(jp[b + 3])), 3);
      };
      const __m512d lo4 = quad(0), hi4 = quad(4);
      xs[0] = _mm512_permutex2var_pd(lo4, _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), hi4);
      xs[1] = _mm512_permutex2var_pd(lo4, _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15), hi4);
    } else {
      // x, y, z of two particles per register ([x y z 0 | x y z 0]; the masked load reads no byte
      // past the position, so the last particle's is safe), then x, y of four in one register and
      // z of four in another, then the two halves joined.
      auto pair = [&](int b) {
        const __m256d a = _mm256_maskz_loadu_pd(0x7, xb + 3 * static_cast<std::ptrdiff_t>(jp[b]));
        const __m256d c = _mm256_maskz_loadu_pd(0x7, xb + 3 * static_cast<std::ptrdiff_t>(jp[b + 1]));
        return _mm512_insertf64x4(_mm512_castpd256_pd512(a), c, 1);
      };
      const __m512d p01 = pair(0), p23 = pair(2), p45 = pair(4), p67 = pair(6);
      const __m512i ixy = _mm512_setr_epi64(0, 4, 8, 12, 1, 5, 9, 13), iz = _mm512_setr_epi64(2, 6, 10, 14, 2, 6, 10, 14);
      const __m512d xy0 = _mm512_permutex2var_pd(p01, ixy, p23), xy1 = _mm512_permutex2var_pd(p45, ixy, p67);
      const __m512d z0 = _mm512_permutex2var_pd(p01, iz, p23), z1 = _mm512_permutex2var_pd(p45, iz, p67);
      xs[0] = _mm512_shuffle_f64x2(xy0, xy1, 0x44);
      xs[1] = _mm512_shuffle_f64x2(xy0, xy1, 0xEE);
      xs[2] = _mm512_shuffle_f64x2(z0, z1, 0x44);
    }
    __m512d r2 = _mm512_setzero_pd();
    for (int q = 0; q < D; ++q) {
      __m512d d = _mm512_sub_pd(xiv[q], xs[q]);
      if (per[q]) {
        const __mmask8 above = _mm512_cmp_pd_mask(d, cs.half[q], _CMP_GT_OQ);
        const __mmask8 below = _mm512_cmp_pd_mask(d, cs.nhalf[q], _CMP_LT_OQ);
        d = _mm512_mask_sub_pd(d, above, d, cs.len[q]);
        d = _mm512_mask_add_pd(d, below, d, cs.len[q]);
      }
      r2 = q == 0 ? _mm512_mul_pd(d, d) : _mm512_add_pd(r2, _mm512_mul_pd(d, d));
    }
    __mmask8 in = _mm512_cmp_pd_mask(r2, cs.r2m, _CMP_LT_OQ) & valid;
    if constexpr (Banded) {
      const __mmask8 inner = _mm512_cmp_pd_mask(r2, cs.r2in, _CMP_LT_OQ) & in;
      const __mmask8 outer = in & static_cast<__mmask8>(~inner);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(bj + *o), _mm256_maskz_compress_epi32(outer, jj));
      _mm512_storeu_pd(br + *o, _mm512_sqrt_pd(_mm512_maskz_compress_pd(outer, r2)));
      *o += static_cast<Index>(__builtin_popcount(outer));
      in = inner;
    }
    const unsigned c = static_cast<unsigned>(__builtin_popcount(in));
    const __mmask8 head = static_cast<__mmask8>((1u << c) - 1u);
    const __m256i jin = _mm256_maskz_compress_epi32(in, jj);
    // r itself (the square root is exact-rounded, the same as the scalar sweep's): taken here, while
    // the vector is in a register, it saves the sweep's second pass over the pairs; the alternatives
    // tried were slower (docs/performance-notes.md).
    const __m512d r2in = _mm512_sqrt_pd(_mm512_maskz_compress_pd(in, r2));
    if (w + 8 <= limit) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(oj + w), jin);
      _mm512_storeu_pd(orr + w, r2in);
    } else {
      _mm256_mask_storeu_epi32(oj + w, head, jin);
      _mm512_mask_storeu_pd(orr + w, head, r2in);
    }
    w += static_cast<Index>(c);
  }
  return w;
}

// The candidates s0..s1 (one cell, positions in cell order) of particle `self` at xi, eight at a
// time, as the scalar loop in build() computes them: d = (x_i - x_s) - shift, r^2 summed in order,
// kept when r^2 < R2 and not self. Stored full width: the row's room has 8 slots of slack.
template <int D>
[[gnu::always_inline]] static inline Index build_cell(const Vec<D>* sx, const Index* items, Index s0, Index s1, const Vec<D>& xi,
                                                             const Vec<D>& sh, double R2, Index self, Index* bj, double* br, Index w) {
  const double* const xb = sx[0].data();
  __m512d xiv[D], shv[D];
  for (int q = 0; q < D; ++q) {
    xiv[q] = _mm512_set1_pd(xi[q]);
    shv[q] = _mm512_set1_pd(sh[q]);
  }
  const __m512d r2m = _mm512_set1_pd(R2);
  const __m256i me = _mm256_set1_epi32(self);
  for (Index s = s0; s < s1; s += 8) {
    const Index left = s1 - s;
    const __mmask8 valid = left >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
    __m512d xs[D];
    if constexpr (D == 2) {
      // Eight consecutive particles are 16 doubles: two loads, then even / odd lanes.
      const __mmask8 mlo = left >= 4 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << (2 * left)) - 1u);
      const __mmask8 mhi = left >= 8 ? static_cast<__mmask8>(0xFF)
                                     : (left <= 4 ? static_cast<__mmask8>(0) : static_cast<__mmask8>((1u << (2 * (left - 4))) - 1u));
      const __m512d a = _mm512_maskz_loadu_pd(mlo, xb + 2 * static_cast<std::ptrdiff_t>(s));
      const __m512d b = _mm512_maskz_loadu_pd(mhi, xb + 2 * static_cast<std::ptrdiff_t>(s) + 8);
      xs[0] = _mm512_permutex2var_pd(a, _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), b);
      xs[1] = _mm512_permutex2var_pd(a, _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15), b);
    } else {
      // 24 consecutive doubles in three loads (masked to the 3 x left that exist), then every third
      // lane: x from lanes 0, 3, .., 21, y from 1, 4, .., 22, z from 2, 5, .., 23 (not gathers, as in select()).
      const double* const p = xb + 3 * static_cast<std::ptrdiff_t>(s);
      const unsigned m = left >= 8 ? 0xFFFFFFu : (1u << (3 * left)) - 1u;
      const __m512d a = _mm512_maskz_loadu_pd(static_cast<__mmask8>(m), p);
      const __m512d b = _mm512_maskz_loadu_pd(static_cast<__mmask8>(m >> 8), p + 8);
      const __m512d c = _mm512_maskz_loadu_pd(static_cast<__mmask8>(m >> 16), p + 16);
      xs[0] = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(a, _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), b), 0xC0,
                                         _mm512_setr_epi64(0, 0, 0, 0, 0, 0, 2, 5), c);
      xs[1] = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(a, _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), b), 0xE0,
                                         _mm512_setr_epi64(0, 0, 0, 0, 0, 0, 3, 6), c);
      xs[2] = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(a, _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), b), 0xE0,
                                         _mm512_setr_epi64(0, 0, 0, 0, 0, 1, 4, 7), c);
    }
    const __m256i jj = _mm256_maskz_loadu_epi32(valid, items + s);
    __m512d r2 = _mm512_setzero_pd();
    for (int q = 0; q < D; ++q) {
      const __m512d d = _mm512_sub_pd(_mm512_sub_pd(xiv[q], xs[q]), shv[q]);
      r2 = q == 0 ? _mm512_mul_pd(d, d) : _mm512_add_pd(r2, _mm512_mul_pd(d, d));
    }
    const __mmask8 in = _mm512_cmp_pd_mask(r2, r2m, _CMP_LT_OQ) & _mm256_cmpneq_epi32_mask(jj, me) & valid;
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(bj + w), _mm256_maskz_compress_epi32(in, jj));
    if (br) _mm512_storeu_pd(br + w, _mm512_maskz_compress_pd(in, r2));
    w += static_cast<Index>(__builtin_popcount(in));
  }
  return w;
}
#pragma GCC diagnostic pop

}  // namespace meniscus::avx512

#else

namespace meniscus::avx512 {

inline constexpr bool kAvailable = false;

template <int D>
struct SelectConsts {
  SelectConsts(const Domain<D>&, double, double) {}
};
template <int D, bool Banded = false>
inline Index select_row(const Vec<D>*, const Vec<D>&, const Index*, Index, Index, unsigned, const SelectConsts<D>&, Index*, double*,
                        Index w, Index, Index, Index* = nullptr, double* = nullptr, Index* = nullptr) {
  return w;
}
template <int D>
inline Index build_cell(const Vec<D>*, const Index*, Index, Index, const Vec<D>&, const Vec<D>&, double, Index, Index*, double*, Index w) {
  return w;
}

}  // namespace meniscus::avx512

#endif
