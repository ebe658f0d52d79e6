// sin and cos of one angle together, for the particle filter's per-particle loops (motion,
// scan scoring, circular mean), where libm's sincos was a fifth of an update at 30 beams.
// Range reduction to [-pi/4, pi/4] by multiples of pi/2 in two parts (fdlibm's constants),
// then Taylor series to degree 17 / 16: within a few 1e-16 of libm for |x| < 1e5 (angles);
// larger or non-finite arguments go to libm.
#pragma once

#include <cmath>

namespace mbot::slam::detail {

inline void sinCos(double x, double* s, double* c) {
  if (!(std::abs(x) < 1e5)) {
    *s = std::sin(x);
    *c = std::cos(x);
    return;
  }
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPiOver2Hi = 1.57079632673412561417e+00;  // first 33 bits of pi / 2
  constexpr double kPiOver2Lo = 6.07710050650619224932e-11;  // pi / 2 - kPiOver2Hi
  const double k = std::nearbyint(x * kTwoOverPi);
  const double r = (x - k * kPiOver2Hi) - k * kPiOver2Lo;
  const double r2 = r * r;
  // Horner in r^2; |r| <= pi/4 + tiny, so the first omitted terms are below 2e-17.
  const double sr =
      r *
      (1.0 +
       r2 * (-1.0 / 6 +
             r2 * (1.0 / 120 +
                   r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 +
                                             r2 * (-1.0 / 39916800 +
                                                   r2 * (1.0 / 6227020800 +
                                                         r2 * (-1.0 / 1307674368000 +
                                                               r2 * (1.0 / 355687428096000)))))))));
  const double cr =
      1.0 +
      r2 * (-0.5 +
            r2 * (1.0 / 24 +
                  r2 * (-1.0 / 720 +
                        r2 * (1.0 / 40320 +
                              r2 * (-1.0 / 3628800 + r2 * (1.0 / 479001600 +
                                                           r2 * (-1.0 / 87178291200 +
                                                                 r2 * (1.0 / 20922789888000))))))));
  switch (static_cast<long>(k) & 3) {
    case 0:
      *s = sr;
      *c = cr;
      break;
    case 1:
      *s = cr;
      *c = -sr;
      break;
    case 2:
      *s = -sr;
      *c = -cr;
      break;
    default:
      *s = -cr;
      *c = sr;
      break;
  }
}

}  // namespace mbot::slam::detail
