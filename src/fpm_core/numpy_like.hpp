// Scalar forms of the numpy and Python operations the reference uses, with
// their exact semantics: the kernels give the numpy code's results bit for bit
// only because every operation here rounds, orders and treats NaN and signed
// zeros as its numpy (or Python) original does. Built without fused
// multiply-add (-ffp-contract=off) and without -ffast-math (setup.py).
#pragma once

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace fpm {

constexpr double kPi = 3.141592653589793;  // math.pi, np.pi
constexpr double kTwoPi = 2.0 * kPi;       // 2.0 * math.pi (exact)
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// np.minimum / np.maximum elementwise (SIMD and scalar loops alike, measured):
// NaN in either operand propagates; between equal operands (+0 and -0) the
// second is returned. The reductions along an axis of up to four
// (``x.min(axis=1)``) and ``np.minimum.at`` fold with the same operation;
// over a longer one which of two equal zeros comes out is numpy's own.
inline double np_minimum(double a, double b) { return (a < b || std::isnan(a)) ? a : b; }
inline double np_maximum(double a, double b) { return (a > b || std::isnan(a)) ? a : b; }

// np.fmin / np.fmax: NaN is ignored unless both are NaN (which zero of two
// equal zeros comes out differs between numpy's SIMD and scalar loops; the
// kernels use these only where the sign of a zero cannot reach a result).
inline double np_fmin(double a, double b) {
  if (std::isnan(b)) return a;
  if (std::isnan(a)) return b;
  return b < a ? b : a;
}
inline double np_fmax(double a, double b) {
  if (std::isnan(b)) return a;
  if (std::isnan(a)) return b;
  return b > a ? b : a;
}

// np.minimum(np.maximum(x, low), high), as the reference writes a clip.
inline double np_clip(double x, double low, double high) {
  return np_minimum(np_maximum(x, low), high);
}

// Python's built-in min(a, b) / max(a, b) on floats: the first unless the
// second compares smaller (larger).
inline double py_min(double a, double b) { return b < a ? b : a; }
inline double py_max(double a, double b) { return b > a ? b : a; }

// Python's float % and np.remainder (npy_divmod) for a divisor b != 0.
inline double py_mod(double a, double b) {
  double mod = std::fmod(a, b);
  if (mod != 0.0) {  // NaN too: it stays NaN
    if ((b < 0.0) != (mod < 0.0)) mod += b;
  } else {
    mod = std::copysign(0.0, b);
  }
  return mod;
}

// fpm_drake.fpm.directions.wrap_angle (its scalar and array forms agree).
inline double wrap_angle(double angle) {
  const double wrapped = kPi - py_mod(kPi - angle, kTwoPi);
  return wrapped <= -kPi ? kPi : wrapped;
}

// Python's round(x) for a float (ties to even), as a double; the default
// rounding mode of nearbyint is to nearest, ties to even.
inline double py_round(double x) { return std::nearbyint(x); }

// The length of np.arange(start, stop, step) for step > 0, as a double (0 if
// empty; the caller bounds it before it counts with it).
inline double np_arange_count(double start, double stop, double step) {
  const double length = std::ceil((stop - start) / step);
  return length > 0.0 ? length : 0.0;
}

// Python's floor modulo of an integer (held exactly in a double) by n > 0.
inline long floor_mod(double integral, long n) {
  double m = std::fmod(integral, static_cast<double>(n));
  if (m < 0.0) m += static_cast<double>(n);
  return static_cast<long>(m);
}

// Python's (index + offset) % n for an index in [0, n) (integer division
// only for offsets of a turn or more).
inline long wrap_index(long index, long offset, long n) {
  long wrapped = index + offset;
  if (offset <= -n || offset >= n) {
    wrapped %= n;
    return wrapped < 0 ? wrapped + n : wrapped;
  }
  if (wrapped < 0) wrapped += n;
  if (wrapped >= n) wrapped -= n;
  return wrapped;
}

// directions.grid_index: round((angle + π)·N / 2π) % N; angle finite.
inline long grid_index(double angle, long n) {
  return floor_mod(py_round((angle + kPi) * static_cast<double>(n) / kTwoPi), n);
}

// directions._offsets: max(1, int(round(half_width·N / 2π))).
inline long neighbourhood_half(double half_width, long n) {
  const double half = py_round(half_width * static_cast<double>(n) / kTwoPi);
  return half < 1.0 ? 1 : static_cast<long>(half);
}

// directions.direction_grid: ψ_k = (2k − N)·(π/N).
inline void direction_grid(long n, double* out) {
  const double step = kPi / static_cast<double>(n);
  for (long k = 0; k < n; ++k) out[k] = (2.0 * static_cast<double>(k) - static_cast<double>(n)) * step;
}

// The grid of n directions, made once per size (per thread) and kept.
const double* cached_grid(long n);

// A buffer of n doubles left uninitialised (every kernel writes before it reads).
using Buffer = std::unique_ptr<double[]>;
inline Buffer buffer(size_t n) { return Buffer(new double[n]); }

// The order numpy's sorts use for floats: NaN after everything, NaNs equal.
inline bool npy_less(double a, double b) { return a < b || (b != b && a == a); }

// np.searchsorted(values[:n], v, side="left" / "right") for sorted
// ``values`` in npy_less order (bisect.bisect_left / bisect_right on finite
// values); a NaN ``v`` sorts after everything.
inline long np_search_left(const double* values, long n, double v) {
  return static_cast<long>(std::lower_bound(values, values + n, v, npy_less) - values);
}

inline long np_search_right(const double* values, long n, double v) {
  return static_cast<long>(std::upper_bound(values, values + n, v, npy_less) - values);
}

// np.argmax / np.argmin: the first extreme; the first NaN if there is one.
inline long np_argmax(const double* v, long n) {
  long best = 0;
  if (std::isnan(v[0])) return 0;
  for (long i = 1; i < n; ++i) {
    if (std::isnan(v[i])) return i;
    if (v[i] > v[best]) best = i;
  }
  return best;
}

inline long np_argmin(const double* v, long n) {
  long best = 0;
  if (std::isnan(v[0])) return 0;
  for (long i = 1; i < n; ++i) {
    if (std::isnan(v[i])) return i;
    if (v[i] < v[best]) best = i;
  }
  return best;
}

// The reductions ``x.max()`` / ``x.min()`` over a whole array: NaN
// propagates (which of two equal zeros is returned is not specified by
// numpy, and the kernels only compare these values).
inline double np_max(const double* v, size_t n) {
  double m = v[0];
  for (size_t i = 1; i < n; ++i) {
    if (std::isnan(v[i])) return v[i];
    if (v[i] > m) m = v[i];
  }
  return m;
}

// ``ndarray.astype(np.int64)`` of one value on x86-64: the integer
// indefinite (INT64_MIN) for NaN and for what int64 does not hold.
inline long long np_as_int64(double v) {
  if (!(v >= -9223372036854775808.0 && v < 9223372036854775808.0)) return LLONG_MIN;
  return static_cast<long long>(v);
}

inline bool all_finite(const double* v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace fpm
