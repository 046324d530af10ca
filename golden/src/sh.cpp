// Spherical-harmonics colour and its backward (Step 1 colour, Step 5 colour/direction gradient).
#include "rtgs/golden/sh.hpp"

namespace rtgs::golden {

template <class S> void sh_basis(int degree, const Vec3<S>& d, S* Y) {
  const S x = d.x(), y = d.y(), z = d.z();
  Y[0] = S(kSH_C0);
  if (degree < 1) return;
  Y[1] = -S(kSH_C1) * y;
  Y[2] = S(kSH_C1) * z;
  Y[3] = -S(kSH_C1) * x;
  if (degree < 2) return;
  const S xx = x * x, yy = y * y, zz = z * z, xy = x * y, yz = y * z, xz = x * z;
  Y[4] = S(kSH_C2[0]) * xy;
  Y[5] = S(kSH_C2[1]) * yz;
  Y[6] = S(kSH_C2[2]) * (S(2) * zz - xx - yy);
  Y[7] = S(kSH_C2[3]) * xz;
  Y[8] = S(kSH_C2[4]) * (xx - yy);
  if (degree < 3) return;
  Y[9] = S(kSH_C3[0]) * y * (S(3) * xx - yy);
  Y[10] = S(kSH_C3[1]) * xy * z;
  Y[11] = S(kSH_C3[2]) * y * (S(4) * zz - xx - yy);
  Y[12] = S(kSH_C3[3]) * z * (S(2) * zz - S(3) * xx - S(3) * yy);
  Y[13] = S(kSH_C3[4]) * x * (S(4) * zz - xx - yy);
  Y[14] = S(kSH_C3[5]) * z * (xx - yy);
  Y[15] = S(kSH_C3[6]) * x * (xx - S(3) * yy);
}

namespace {
template <class S> const S* coeff(int k, const S* f_dc, const S* f_rest) {
  return k == 0 ? f_dc : f_rest + 3 * (k - 1);
}
}  // namespace

template <class S>
void sh_to_rgb(int degree, const S* f_dc, const S* f_rest, const Vec3<S>& dir, S rgb[3], uint8_t clamped[3]) {
  S Y[16];
  Vec3<S> d(S(0), S(0), S(1));
  if (degree > 0) {
    const S n = dir.norm();
    d = dir / n;
  }
  sh_basis(degree, d, Y);
  const int nk = (degree + 1) * (degree + 1);
  S acc[3] = {S(0), S(0), S(0)};
  for (int k = 0; k < nk; ++k) {
    const S* f = coeff(k, f_dc, f_rest);
    for (int ch = 0; ch < 3; ++ch) acc[ch] += Y[k] * f[ch];
  }
  for (int ch = 0; ch < 3; ++ch) {
    const S v = acc[ch] + S(0.5);
    clamped[ch] = v < S(0) ? 1 : 0;
    rgb[ch] = v < S(0) ? S(0) : v;
  }
}

template <class S>
Vec3<S> sh_to_rgb_backward(int degree, const S* f_dc, const S* f_rest, const Vec3<S>& dir, const S dL_drgb[3],
                           const uint8_t clamped[3], S* dL_dfdc, S* dL_dfrest) {
  S Y[16];
  Vec3<S> d(S(0), S(0), S(1));
  S n = S(1);
  if (degree > 0) {
    n = dir.norm();
    d = dir / n;
  }
  sh_basis(degree, d, Y);
  const int nk = (degree + 1) * (degree + 1);
  uint8_t own[3];
  if (clamped == nullptr) {  // the forward's clamp, recomputed as sh_to_rgb does (same sums)
    S acc[3] = {S(0), S(0), S(0)};
    for (int k = 0; k < nk; ++k) {
      const S* f = coeff(k, f_dc, f_rest);
      for (int ch = 0; ch < 3; ++ch) acc[ch] += Y[k] * f[ch];
    }
    for (int ch = 0; ch < 3; ++ch) own[ch] = acc[ch] + S(0.5) < S(0) ? 1 : 0;
    clamped = own;
  }
  const S g[3] = {clamped[0] ? S(0) : dL_drgb[0], clamped[1] ? S(0) : dL_drgb[1], clamped[2] ? S(0) : dL_drgb[2]};
  if (dL_dfdc)
    for (int ch = 0; ch < 3; ++ch) dL_dfdc[ch] = Y[0] * g[ch];
  if (dL_dfrest)
    for (int k = 1; k < nk; ++k)
      for (int ch = 0; ch < 3; ++ch) dL_dfrest[3 * (k - 1) + ch] = Y[k] * g[ch];
  if (degree < 1) return Vec3<S>::Zero();

  // h_k = sum_ch f_k,ch * g_ch; dL/dd = sum_k h_k * dY_k/dd (x, y, z treated as independent).
  S h[16];
  for (int k = 1; k < nk; ++k) {
    const S* f = coeff(k, f_dc, f_rest);
    h[k] = f[0] * g[0] + f[1] * g[1] + f[2] * g[2];
  }
  const S x = d.x(), y = d.y(), z = d.z();
  const S C1 = S(kSH_C1);
  Vec3<S> gd(-C1 * h[3], -C1 * h[1], C1 * h[2]);
  if (degree >= 2) {
    const S c0 = S(kSH_C2[0]), c1 = S(kSH_C2[1]), c2 = S(kSH_C2[2]), c3 = S(kSH_C2[3]), c4 = S(kSH_C2[4]);
    gd.x() += c0 * y * h[4] - S(2) * c2 * x * h[6] + c3 * z * h[7] + S(2) * c4 * x * h[8];
    gd.y() += c0 * x * h[4] + c1 * z * h[5] - S(2) * c2 * y * h[6] - S(2) * c4 * y * h[8];
    gd.z() += c1 * y * h[5] + S(4) * c2 * z * h[6] + c3 * x * h[7];
  }
  if (degree >= 3) {
    const S xx = x * x, yy = y * y, zz = z * z;
    S c[7];
    for (int i = 0; i < 7; ++i) c[i] = S(kSH_C3[i]);
    gd.x() += S(6) * c[0] * x * y * h[9] + c[1] * y * z * h[10] - S(2) * c[2] * x * y * h[11] -
              S(6) * c[3] * x * z * h[12] + c[4] * (S(4) * zz - S(3) * xx - yy) * h[13] +
              S(2) * c[5] * x * z * h[14] + S(3) * c[6] * (xx - yy) * h[15];
    gd.y() += S(3) * c[0] * (xx - yy) * h[9] + c[1] * x * z * h[10] + c[2] * (S(4) * zz - xx - S(3) * yy) * h[11] -
              S(6) * c[3] * y * z * h[12] - S(2) * c[4] * x * y * h[13] - S(2) * c[5] * y * z * h[14] -
              S(6) * c[6] * x * y * h[15];
    gd.z() += c[1] * x * y * h[10] + S(8) * c[2] * y * z * h[11] + c[3] * (S(6) * zz - S(3) * xx - S(3) * yy) * h[12] +
              S(8) * c[4] * x * z * h[13] + c[5] * (xx - yy) * h[14];
  }
  // Normalisation Jacobian of d = dir/|dir|.
  return (gd - d * d.dot(gd)) / n;
}

#define RTGS_SH_INSTANTIATE(S)                                                                               \
  template void sh_basis<S>(int, const Vec3<S>&, S*);                                                        \
  template void sh_to_rgb<S>(int, const S*, const S*, const Vec3<S>&, S[3], uint8_t[3]);                     \
  template Vec3<S> sh_to_rgb_backward<S>(int, const S*, const S*, const Vec3<S>&, const S[3], const uint8_t[3], \
                                         S*, S*);
RTGS_SH_INSTANTIATE(float)
RTGS_SH_INSTANTIATE(double)
#undef RTGS_SH_INSTANTIATE

}  // namespace rtgs::golden
