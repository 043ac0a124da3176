// A first-order dual number in time, x(t) = a + b t, over any scalar T (double or an
// Eigen::AutoDiffScalar). Evaluating the velocity kinematics at (q + t q', q' + t q'') gives
// the accelerations in the t-part: d/dt [J(q) q'] = J(q) q'' + (dJ/dt) q'. Only the operations
// the kinematics needs are defined.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <type_traits>

namespace bikestab::multibody {

template <class T>
struct TimeDual {
  T a;  // value
  T b;  // d/dt

  TimeDual() : a(0.0), b(0.0) {}
  TimeDual(double x) : a(x), b(0.0) {}  // NOLINT: constants convert implicitly, as doubles do
  TimeDual(const T& x, const T& dx) : a(x), b(dx) {}
  template <class U, class = std::enable_if_t<!std::is_same_v<U, double> && std::is_convertible_v<U, T>>>
  TimeDual(const U& x) : a(T(x)), b(0.0) {}  // NOLINT

  TimeDual& operator+=(const TimeDual& y) {
    a = T(a + y.a);
    b = T(b + y.b);
    return *this;
  }
  TimeDual& operator-=(const TimeDual& y) {
    a = T(a - y.a);
    b = T(b - y.b);
    return *this;
  }
  TimeDual& operator*=(const TimeDual& y) {
    *this = *this * y;
    return *this;
  }
  TimeDual& operator/=(const TimeDual& y) {
    *this = *this / y;
    return *this;
  }

  friend TimeDual operator+(const TimeDual& x, const TimeDual& y) { return {T(x.a + y.a), T(x.b + y.b)}; }
  friend TimeDual operator-(const TimeDual& x, const TimeDual& y) { return {T(x.a - y.a), T(x.b - y.b)}; }
  friend TimeDual operator-(const TimeDual& x) { return {T(-x.a), T(-x.b)}; }
  friend TimeDual operator*(const TimeDual& x, const TimeDual& y) { return {T(x.a * y.a), T(x.a * y.b + x.b * y.a)}; }
  friend TimeDual operator/(const TimeDual& x, const TimeDual& y) {
    const T q = T(x.a / y.a);
    return {q, T((x.b - q * y.b) / y.a)};
  }
  friend TimeDual operator*(double s, const TimeDual& x) { return {T(s * x.a), T(s * x.b)}; }
  friend TimeDual operator*(const TimeDual& x, double s) { return {T(s * x.a), T(s * x.b)}; }
  friend bool operator==(const TimeDual& x, const TimeDual& y) { return x.a == y.a && x.b == y.b; }
  friend bool operator!=(const TimeDual& x, const TimeDual& y) { return !(x == y); }
  // Ordering compares values only (Eigen's pivoting; never used to branch in the kinematics).
  friend bool operator<(const TimeDual& x, const TimeDual& y) { return x.a < y.a; }
  friend bool operator>(const TimeDual& x, const TimeDual& y) { return x.a > y.a; }
  friend bool operator<=(const TimeDual& x, const TimeDual& y) { return x.a <= y.a; }
  friend bool operator>=(const TimeDual& x, const TimeDual& y) { return x.a >= y.a; }

  friend TimeDual sin(const TimeDual& x) {
    using std::cos;
    using std::sin;
    return {T(sin(x.a)), T(cos(x.a) * x.b)};
  }
  friend TimeDual cos(const TimeDual& x) {
    using std::cos;
    using std::sin;
    return {T(cos(x.a)), T(-sin(x.a) * x.b)};
  }
  friend TimeDual sqrt(const TimeDual& x) {
    using std::sqrt;
    const T r = T(sqrt(x.a));
    return {r, T(x.b / (2.0 * r))};
  }
};

template <class T>
struct IsTimeDual : std::false_type {};
template <class T>
struct IsTimeDual<TimeDual<T>> : std::true_type {};

// The plain value of a scalar: a double, a TimeDual, or an AD scalar with .value().
template <class T>
double value_of(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return static_cast<double>(x);
  } else if constexpr (IsTimeDual<T>::value) {
    return value_of(x.a);
  } else {
    return value_of(x.value());
  }
}

}  // namespace bikestab::multibody

namespace Eigen {
template <class T>
struct NumTraits<bikestab::multibody::TimeDual<T>> : NumTraits<double> {
  using Real = bikestab::multibody::TimeDual<T>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = Real;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2 * NumTraits<T>::ReadCost,
    AddCost = 2 * NumTraits<T>::AddCost,
    MulCost = 3 * NumTraits<T>::MulCost + NumTraits<T>::AddCost
  };
};
}  // namespace Eigen
