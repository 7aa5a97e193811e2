// The 16-lane primitives shared by code compiled for AVX-512: the packet walk's 16 lanes
// (renderer.cpp, pk16) and the line test's (pel.cpp, pel16). Included inside each one's
// namespace, after <immintrin.h>, in a part compiled with AVX-512 enabled. Floats (vf), ints
// (vi) and masks (vm, one bit per lane); the IEEE operations one for one, so that code written
// in them computes what the scalar code it mirrors does.
using vf = __m512;
using vi = __m512i;
using vm = __mmask16;
inline vf c(float f) { return _mm512_set1_ps(f); }
inline vi ci(int i) { return _mm512_set1_epi32(i); }
inline vf mul(vf a, vf b) { return _mm512_mul_ps(a, b); }
inline vf add(vf a, vf b) { return _mm512_add_ps(a, b); }
inline vf sub(vf a, vf b) { return _mm512_sub_ps(a, b); }
inline vf div(vf a, vf b) { return _mm512_div_ps(a, b); }
inline vf blend(vm m, vf a, vf b) { return _mm512_mask_blend_ps(m, a, b); }  // b where m
inline vi blendi(vm m, vi a, vi b) { return _mm512_mask_blend_epi32(m, a, b); }
inline vf neg(vf a) { return _mm512_xor_ps(a, c(-0.0f)); }
// std::max(a, b) and std::min(a, b) as the scalar code has them: (a < b) ? b : a and (b < a) ? b : a.
inline vf smax(vf a, vf b) { return _mm512_max_ps(b, a); }
inline vf smin(vf a, vf b) { return _mm512_min_ps(b, a); }
template <int kPred>
inline vm cmp(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, kPred); }
inline vm ieq(vi a, vi b) { return _mm512_cmpeq_epi32_mask(a, b); }
inline vm igt(vi a, vi b) { return _mm512_cmpgt_epi32_mask(a, b); }
inline vf ld(const float* p) { return _mm512_load_ps(p); }
inline vi ldi(const int32_t* p) { return _mm512_load_si512(p); }
inline void store(float* p, vf v) { _mm512_store_ps(p, v); }
inline void storei(int32_t* p, vi v) { _mm512_store_si512(p, v); }

// Loads of 16 lanes' records by rows and transposes. Gathers are slow on the AMD cores this
// runs on (4 vpgatherdd of 8 lanes took 30-35 ns here, 8 row loads and a transpose 16 ns):
// lane i's words by one load each, transposed.

// Four registers, each holding four lanes' rows of 4 words (lanes i, i + 4, i + 8, i + 12 in
// its 128-bit quarters, i = 0-3), transposed: out[k] holds word k of lanes 0-15.
inline void transposeRows(__m512 t0, __m512 t1, __m512 t2, __m512 t3, __m512 out[4]) {
  const __m512d u0 = _mm512_castps_pd(_mm512_unpacklo_ps(t0, t1)), u1 = _mm512_castps_pd(_mm512_unpackhi_ps(t0, t1));
  const __m512d u2 = _mm512_castps_pd(_mm512_unpacklo_ps(t2, t3)), u3 = _mm512_castps_pd(_mm512_unpackhi_ps(t2, t3));
  out[0] = _mm512_castpd_ps(_mm512_unpacklo_pd(u0, u2));
  out[1] = _mm512_castpd_ps(_mm512_unpackhi_pd(u0, u2));
  out[2] = _mm512_castpd_ps(_mm512_unpacklo_pd(u1, u3));
  out[3] = _mm512_castpd_ps(_mm512_unpackhi_pd(u1, u3));
}
// Lane i's 4 words at base + off[i] by one 16-byte load each, transposed: out[k] holds word
// k of every lane.
inline void loadRows(const float* base, const int32_t off[16], __m512 out[4]) {
  auto quad = [&](int i) {
    __m512 r = _mm512_castps128_ps512(_mm_loadu_ps(base + off[i]));
    r = _mm512_insertf32x4(r, _mm_loadu_ps(base + off[i + 4]), 1);
    r = _mm512_insertf32x4(r, _mm_loadu_ps(base + off[i + 8]), 2);
    return _mm512_insertf32x4(r, _mm_loadu_ps(base + off[i + 12]), 3);
  };
  transposeRows(quad(0), quad(1), quad(2), quad(3), out);
}
// The same for 32-byte records: lo[k] word k, hi[k] word 4 + k of lane i's record at
// base + off[i].
inline void loadRecords(const int32_t* base, const int32_t off[16], __m512i lo[4], __m512i hi[4]) {
  auto rec = [&](int i) { return _mm256_loadu_ps(reinterpret_cast<const float*>(base + off[i])); };
  __m512 l[4], h[4], lw[4], hw[4];
  for (int i = 0; i < 4; ++i) {
    // Records i and i + 4 in one register, i + 8 and i + 12 in another; then their low
    // halves (lanes i, i + 4, i + 8, i + 12 by quarter) and their high halves.
    const __m512 a = _mm512_insertf32x8(_mm512_castps256_ps512(rec(i)), rec(i + 4), 1);
    const __m512 b = _mm512_insertf32x8(_mm512_castps256_ps512(rec(i + 8)), rec(i + 12), 1);
    l[i] = _mm512_shuffle_f32x4(a, b, _MM_SHUFFLE(2, 0, 2, 0));
    h[i] = _mm512_shuffle_f32x4(a, b, _MM_SHUFFLE(3, 1, 3, 1));
  }
  transposeRows(l[0], l[1], l[2], l[3], lw);
  transposeRows(h[0], h[1], h[2], h[3], hw);
  for (int k = 0; k < 4; ++k) {
    lo[k] = _mm512_castps_si512(lw[k]);
    hi[k] = _mm512_castps_si512(hw[k]);
  }
}
