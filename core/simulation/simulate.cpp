#include "core/simulation/simulate.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <functional>
#include <memory>
#include <stdexcept>

#include "core/multibody/dynamics.h"
#include "core/multibody/equilibrium.h"

namespace bikestab::simulation {

namespace mb = bikestab::multibody;
namespace odeint = boost::numeric::odeint;

double Profile::at(double t) const {
  switch (shape) {
    case Shape::none:
      return 0;
    case Shape::constant:
      return magnitude;
    case Shape::step:
      return t >= start ? magnitude : 0;
    case Shape::pulse:
      return (t >= start && t < start + length) ? magnitude : 0;
  }
  return 0;
}

std::vector<double> Profile::breaks() const {
  switch (shape) {
    case Shape::step:
      return {start};
    case Shape::pulse:
      return {start, start + length};
    default:
      return {};
  }
}

namespace {

// y = [lean, steer, lean', steer', rear spin, yaw, x, y], multibody convention.
constexpr int kN = 8;
using Y = std::array<double, kN>;

struct Loads {
  double steer_torque = 0;   // multibody steer axis (= -T_delta)
  double lateral_force = 0;  // along the heading frame's -y (benchmark +y, to the right)
};

struct Evaluation {
  mb::Motion<double> mo;
  Eigen::Vector3d bias;  // Q at u' = 0 minus the applied generalised forces
  Eigen::Matrix3d mass;
  Eigen::Vector3d uacc;  // [lean'', steer'', spin']
  double drive = 0;      // constant speed: the rear-wheel torque
};

// The model and where the lateral force acts (frame 3 coordinates).
struct Model {
  const mb::Whipple& m;
  double pitch0;
  Eigen::Vector3d force_point;  // frame 3, from the rear wheel centre
  // The linear model's generalised forces of a unit lateral force at the point: the partial
  // velocities at the upright equilibrium (benchmark convention [T_phi, T_delta]; T_phi is the
  // height above the ground, T_delta comes from the yaw rate that a steer rate causes through
  // the trail, x_P c cos(lam) / w for the benchmark).
  Eigen::Vector2d force_linear = Eigen::Vector2d::Zero();
};

Eigen::Matrix3d lateral_partials(const mb::Motion<double>& mo, const Eigen::Vector3d& point) {
  mb::Jacobian<double> Jp = mo.kin.Jv[mb::kRearWheel];
  mb::add_cross_columns<double>(Jp, mo.kin.Jw[mb::kRearFrame], Eigen::Vector3d(mo.kin.R[mb::kRearFrame] * point));
  return Jp * mo.partial;
}

Model make_model(const mb::Whipple& m, const Push& push) {
  const double pitch0 = mb::equilibrium_pitch(m);
  Eigen::Vector3d r3 = m.rear_frame.com;
  if (push.point_x && push.point_z) {
    const Eigen::Vector3d world(*push.point_x, 0.0, -*push.point_z);  // multibody axes, from the contact
    r3 = mb::rot_y(pitch0).transpose() * (world - Eigen::Vector3d(0, 0, m.rear_wheel.r));
  }
  Model md{m, pitch0, r3};
  const mb::Motion<double> up = mb::motion(m, mb::State<double>{}, pitch0);
  const Eigen::Vector3d q = lateral_partials(up, r3).transpose() * Eigen::Vector3d(0.0, -1.0, 0.0);
  md.force_linear = Eigen::Vector2d(q(0), -q(1));
  return md;
}

Evaluation evaluate(const Model& md, const Y& y, Setting setting, const Loads& loads, double& pitch_guess) {
  const mb::Whipple& m = md.m;
  mb::State<double> x;
  x.q = Eigen::Vector2d(y[0], y[1]);
  x.qd = Eigen::Vector2d(y[2], y[3]);
  x.spin = y[4];
  Evaluation e;
  e.mo = mb::motion(m, x, pitch_guess);
  pitch_guess = e.mo.pose.pitch;
  const mb::GeneralisedForces<double> Q = mb::generalised_forces(m, e.mo);
  e.bias = Q.inertial + m.g * Q.gravity;
  e.mass.setZero();
  for (int b = 0; b < mb::kBodies; ++b) {
    const Eigen::Matrix3d V = e.mo.kin.Jv[b] * e.mo.partial;
    const Eigen::Matrix3d W = e.mo.kin.Jw[b] * e.mo.partial;
    const Eigen::Matrix3d I = mb::world_inertia(m, e.mo, b);
    e.mass.noalias() += mb::body_mass(m, b) * V.transpose() * V + W.transpose() * I * W;
  }
  // Applied: the steer torque on the steer coordinate, the lateral force through the partial
  // velocities of its point of the rear frame.
  e.bias(1) -= loads.steer_torque;
  if (loads.lateral_force != 0) {
    const Eigen::Matrix3d Vp = lateral_partials(e.mo, md.force_point);
    const Eigen::Vector3d f(0.0, -loads.lateral_force, 0.0);
    e.bias -= Vp.transpose() * f;
  }
  if (setting == Setting::free_rolling) {
    e.uacc = e.mass.ldlt().solve(Eigen::Vector3d(-e.bias));
  } else {
    const Eigen::Vector2d qdd = e.mass.topLeftCorner<2, 2>().ldlt().solve(Eigen::Vector2d(-e.bias.head<2>()));
    e.uacc = Eigen::Vector3d(qdd(0), qdd(1), 0.0);
    e.drive = e.bias(2) + e.mass.row(2).head<2>().dot(qdd);
  }
  return e;
}

void derivative(const Evaluation& e, const Y& y, Y& dy) {
  const double yaw = y[5];
  const double c = std::cos(yaw), s = std::sin(yaw);
  const auto& r = e.mo.rates;
  dy[0] = y[2];
  dy[1] = y[3];
  dy[2] = e.uacc(0);
  dy[3] = e.uacc(1);
  dy[4] = e.uacc(2);
  dy[5] = r(mb::kYaw);
  dy[6] = c * r(mb::kX) - s * r(mb::kY);
  dy[7] = s * r(mb::kX) + c * r(mb::kY);
}

// The nonlinear equations as an odeint system. Loads are those of the current segment
// (piecewise constant between the profiles' breaks).
struct Nonlinear {
  const Model* md;
  Setting setting;
  Loads loads;
  double pitch_guess;
  long evaluations = 0;
  void operator()(const Y& y, Y& dy, double /*t*/) {
    ++evaluations;
    derivative(evaluate(*md, y, setting, loads, pitch_guess), y, dy);
  }
};

using Z = std::array<double, 4>;  // linear: [phi, delta, phi', delta'], benchmark convention

struct Linear {
  Eigen::Matrix2d Minv, C, K;  // C = v C1, K = g K0 + v^2 K2
  Eigen::Vector2d force = Eigen::Vector2d::Zero();
  void operator()(const Z& z, Z& dz, double /*t*/) const {
    const Eigen::Vector2d q(z[0], z[1]), qd(z[2], z[3]);
    const Eigen::Vector2d qdd = Minv * (force - C * qd - K * q);
    dz = {z[2], z[3], qdd(0), qdd(1)};
  }
};

Loads loads_at(const Push& p, double t) { return {-p.steer_torque.at(t), p.lateral_force.at(t)}; }

// Segment boundaries: 0, the loads' breaks inside (0, T), T.
std::vector<double> segments(const Push& p, double T) {
  std::vector<double> b = {0.0, T};
  for (const Profile* prof : {&p.steer_torque, &p.lateral_force})
    for (double t : prof->breaks())
      if (t > 0 && t < T) b.push_back(t);
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

Sample to_sample(const Model& md, const Evaluation& e, const Y& y, double t) {
  const mb::Whipple& m = md.m;
  Sample s{};
  s.t = t;
  s.roll = y[0];
  s.steer = -y[1];
  s.roll_rate = y[2];
  s.steer_rate = -y[3];
  s.pitch = -(e.mo.pose.pitch - md.pitch0);
  s.yaw = -y[5];
  s.x = y[6];
  s.y = -y[7];
  const double c = std::cos(y[5]), sn = std::sin(y[5]);
  const Eigen::Vector3d& fc = e.mo.kin.front_contact;
  s.xf = y[6] + c * fc.x() - sn * fc.y();
  s.yf = -(y[7] + sn * fc.x() + c * fc.y());
  s.speed = y[4] * m.rear_wheel.r;
  s.energy = mb::energy(m, e.mo);
  return s;
}

}  // namespace

Result simulate(const mb::Whipple& m, const Request& r, const Canonical* linear) {
  mb::check_model(m);
  const Model md = make_model(m, r.push);
  Result out;
  out.setting = r.setting;
  Y y = {r.initial.roll, -r.initial.steer, r.initial.roll_rate, -r.initial.steer_rate,
         r.initial.speed / m.rear_wheel.r, 0.0, 0.0, 0.0};
  Nonlinear sys{&md, r.setting, loads_at(r.push, 0.0), md.pitch0};
  {
    double guess = md.pitch0;
    const Evaluation e0 = evaluate(md, y, r.setting, sys.loads, guess);  // throws: no contact
    out.samples.push_back(to_sample(md, e0, y, 0.0));
    sys.pitch_guess = guess;
  }
  const auto n_samples = static_cast<long>(std::floor(r.duration / r.interval + 1e-9));
  long next = 1;
  const std::vector<double> seg = segments(r.push, r.duration);
  double dt = std::min(r.interval, 1e-3);
  auto stepper = odeint::make_dense_output(r.tolerance, r.tolerance, odeint::runge_kutta_dopri5<Y>());
  auto sample_at = [&](double t, const Y& ys) {
    double guess = sys.pitch_guess;
    const Evaluation e = evaluate(md, ys, r.setting, sys.loads, guess);
    out.samples.push_back(to_sample(md, e, ys, t));
  };
  bool stop = false;
  for (std::size_t k = 0; k + 1 < seg.size() && !stop; ++k) {
    const double t0 = seg[k], t1 = seg[k + 1];
    sys.loads = loads_at(r.push, 0.5 * (t0 + t1));
    stepper.initialize(y, t0, dt);
    while (!stop) {
      if (r.max_evaluations > 0 && sys.evaluations >= r.max_evaluations) {
        out.stopped = true;
        stop = true;
        break;
      }
      try {
        stepper.do_step(std::ref(sys));
      } catch (const std::domain_error&) {
        out.fell = true;
        out.fall_time = stepper.current_time();
        out.fall_reason = "front wheel contact lost";
        stop = true;
        break;
      }
      ++out.steps;
      const double ta = stepper.previous_time();
      const double tb = std::min(stepper.current_time(), t1);
      Y yb;
      stepper.calc_state(tb, yb);
      std::optional<double> t_fall;
      if (std::abs(yb[0]) >= r.roll_limit) {
        double lo = ta, hi = tb;  // |roll| < limit at lo, >= at hi
        for (int it = 0; it < 60 && hi - lo > 1e-12 * (1 + hi); ++it) {
          const double mid = 0.5 * (lo + hi);
          Y ym;
          stepper.calc_state(mid, ym);
          (std::abs(ym[0]) >= r.roll_limit ? hi : lo) = mid;
        }
        t_fall = hi;
      }
      const double until = t_fall ? *t_fall : tb;
      try {
        while (next <= n_samples && static_cast<double>(next) * r.interval <= until + 1e-12) {
          const double ts = std::min(static_cast<double>(next) * r.interval, until);
          Y ys;
          stepper.calc_state(ts, ys);
          sample_at(static_cast<double>(next) * r.interval, ys);
          ++next;
        }
        if (t_fall) {
          Y yf;
          stepper.calc_state(*t_fall, yf);
          sample_at(*t_fall, yf);
          out.fell = true;
          out.fall_time = t_fall;
          out.fall_reason = "roll limit";
          stop = true;
          break;
        }
      } catch (const std::domain_error&) {
        out.fell = true;
        out.fall_time = ta;
        out.fall_reason = "front wheel contact lost";
        stop = true;
        break;
      }
      if (stepper.current_time() >= t1 - 1e-12 * (1 + t1)) {
        y = yb;
        dt = stepper.current_time_step();
        break;
      }
    }
  }
  out.rhs_evaluations = sys.evaluations;

  if (linear && r.linear) {
    const double v = r.initial.speed;
    Linear lin;
    lin.Minv = linear->M.inverse();
    lin.C = v * linear->C1;
    lin.K = linear->g * linear->K0 + v * v * linear->K2;
    Z z = {r.initial.roll, r.initial.steer, r.initial.roll_rate, r.initial.steer_rate};
    out.linear.push_back({z[0], z[1], z[2], z[3]});
    auto lstep = odeint::make_dense_output(r.tolerance, r.tolerance, odeint::runge_kutta_dopri5<Z>());
    long ln = 1;
    const auto last = static_cast<long>(out.samples.size()) - 1;
    double ldt = std::min(r.interval, 1e-3);
    for (std::size_t k = 0; k + 1 < seg.size(); ++k) {
      const double t0 = seg[k], t1 = seg[k + 1];
      const Loads l = loads_at(r.push, 0.5 * (t0 + t1));
      lin.force = md.force_linear * l.lateral_force + Eigen::Vector2d(0.0, -l.steer_torque);
      lstep.initialize(z, t0, ldt);
      for (;;) {
        lstep.do_step(std::cref(lin));
        const double tb = std::min(lstep.current_time(), t1);
        while (ln <= last && out.samples[static_cast<std::size_t>(ln)].t <= tb + 1e-12) {
          Z zs;
          lstep.calc_state(out.samples[static_cast<std::size_t>(ln)].t, zs);
          out.linear.push_back({zs[0], zs[1], zs[2], zs[3]});
          ++ln;
        }
        if (lstep.current_time() >= t1 - 1e-12 * (1 + t1)) {
          lstep.calc_state(t1, z);
          ldt = lstep.current_time_step();
          break;
        }
      }
    }
  }
  return out;
}

std::function<void(const StateVector&, StateVector&)> right_hand_side(const mb::Whipple& m, Setting s) {
  mb::check_model(m);
  auto md = std::make_shared<Model>(make_model(m, Push{}));
  auto sys = std::make_shared<Nonlinear>(Nonlinear{md.get(), s, Loads{}, md->pitch0});
  return [md, sys](const StateVector& y, StateVector& dy) { (*sys)(y, dy, 0.0); };
}

std::array<double, 2> lateral_force_coefficients(const mb::Whipple& m, const Push& push) {
  mb::check_model(m);
  const Model md = make_model(m, push);
  return {md.force_linear(0), md.force_linear(1)};
}

MultibodyAccelerations multibody_accelerations(const mb::Whipple& m, double lean, double steer, double lean_rate,
                                               double steer_rate, double spin) {
  mb::check_model(m);
  const Model md = make_model(m, Push{});
  double guess = md.pitch0;
  const Y y = {lean, steer, lean_rate, steer_rate, spin, 0.0, 0.0, 0.0};
  const Evaluation e = evaluate(md, y, Setting::free_rolling, Loads{}, guess);
  const auto& rt = e.mo.rates;
  return {e.uacc(0),     e.uacc(1),     e.uacc(2),      e.mo.pose.pitch, rt(mb::kPitch),
          rt(mb::kYaw), rt(mb::kX), rt(mb::kY), rt(mb::kFrontSpin)};
}

Accelerations accelerations(const mb::Whipple& m, const Initial& x, Setting s, double steer_torque) {
  mb::check_model(m);
  const Model md = make_model(m, Push{});
  double guess = md.pitch0;
  const Y y = {x.roll, -x.steer, x.roll_rate, -x.steer_rate, x.speed / m.rear_wheel.r, 0.0, 0.0, 0.0};
  const Evaluation e = evaluate(md, y, s, Loads{-steer_torque, 0.0}, guess);
  const auto& rt = e.mo.rates;
  Accelerations a;
  a.roll_acc = e.uacc(0);
  a.steer_acc = -e.uacc(1);
  a.spin_acc = e.uacc(2);
  a.speed_acc = e.uacc(2) * m.rear_wheel.r;
  a.pitch = -(e.mo.pose.pitch - md.pitch0);
  a.pitch_rate = -rt(mb::kPitch);
  a.yaw_rate = -rt(mb::kYaw);
  a.x_rate = rt(mb::kX);
  a.y_rate = -rt(mb::kY);
  a.front_spin_rate = rt(mb::kFrontSpin);
  a.drive_torque = e.drive;
  a.energy = mb::energy(m, e.mo);
  return a;
}

}  // namespace bikestab::simulation
