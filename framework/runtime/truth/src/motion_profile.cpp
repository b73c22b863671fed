#include <pntfuse/earth.hpp>
#include <pntfuse/runtime/motion_profile.hpp>
#include <pntfuse/runtime/output.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

namespace pntfuse::runtime {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Quintic ramp r(s) = 10s³ − 15s⁴ + 6s⁵ on [0, 1] and its integral ∫₀ˢ r.
double ramp(double s) { return s * s * s * (10.0 + s * (-15.0 + 6.0 * s)); }
double ramp_integral(double s) { return s * s * s * s * (2.5 + s * (-3.0 + s)); }

// Smooth trapezoid of unit height on [0, T] with ramps of length Tr: value and integral at τ.
void trapezoid(double tau, double T, double Tr, double& value, double& integral) {
  if (Tr <= 0.0) {
    value = 1.0;
    integral = tau;
  } else if (tau < Tr) {
    value = ramp(tau / Tr);
    integral = Tr * ramp_integral(tau / Tr);
  } else if (tau > T - Tr) {
    value = ramp((T - tau) / Tr);
    integral = (T - Tr) - Tr * ramp_integral((T - tau) / Tr);
  } else {
    value = 1.0;
    integral = 0.5 * Tr + (tau - Tr);
  }
}

std::string format_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

void require_keys(const ConfigNode& node, const std::set<std::string>& allowed) {
  if (!node.is_map()) throw ConfigError(node.location(), node.key_path(), "expected a map");
  for (const std::string& key : node.keys()) {
    if (allowed.count(key)) continue;
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
    node.fail(key, "unknown key; expected one of: " + list);
  }
}

// Exactly one of two alternative keys.
std::string one_of(const ConfigNode& node, const std::string& a, const std::string& b) {
  if (node.has(a) == node.has(b))
    node.fail(node.has(a) ? b : a, "give exactly one of '" + a + "' or '" + b + "'");
  return node.has(a) ? a : b;
}

Eigen::Vector3d velocity_ned(const MotionState& m) {
  const double ch = std::cos(m.flight_path_rad) * m.speed_m_s;
  return {ch * std::cos(m.heading_rad), ch * std::sin(m.heading_rad),
          -m.speed_m_s * std::sin(m.flight_path_rad)};
}

Eigen::Vector3d position_rates(const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  return {v.x() / (earth::meridian_radius_m(p.x()) + p.z()),
          v.y() / ((earth::transverse_radius_m(p.x()) + p.z()) * std::cos(p.x())), -v.z()};
}

}  // namespace

double MotionProfile::duration_s() const {
  double T = 0.0;
  for (const Maneuver& m : maneuvers) T += m.duration_s;
  return T;
}

MotionProfile parse_motion_profile(const ConfigNode& root) {
  require_keys(root, {"rate_hz", "start", "ramps", "segments"});
  MotionProfile p;
  p.rate_hz = root.positive("rate_hz", 10.0);

  const ConfigNode start = root.child("start");
  require_keys(start, {"lat_deg", "lon_deg", "alt", "heading_deg", "speed"});
  const double lat_deg = start.number("lat_deg");
  if (std::abs(lat_deg) > 89.0) start.fail("lat_deg", "expected a latitude within ±89°");
  p.lat_rad = lat_deg * kDegToRad;
  p.lon_rad = start.number("lon_deg") * kDegToRad;
  p.alt_m = start.number("alt");
  p.heading_rad = start.number("heading_deg") * kDegToRad;
  p.speed_m_s = start.non_negative("speed");

  double turn_ramp_s = 5.0, pitch_ramp_s = 5.0, speed_ramp_s = 3.0;
  if (root.has("ramps")) {
    const ConfigNode ramps = root.child("ramps");
    require_keys(ramps, {"turn", "pitch", "speed"});
    turn_ramp_s = ramps.positive("turn", turn_ramp_s);
    pitch_ramp_s = ramps.positive("pitch", pitch_ramp_s);
    speed_ramp_s = ramps.positive("speed", speed_ramp_s);
  }

  const ConfigNode segments = root.child("segments");
  if (!segments.is_sequence() || segments.size() == 0)
    throw ConfigError(segments.location(), segments.key_path(), "expected a non-empty list of segments");
  double speed = p.speed_m_s, alt_m = p.alt_m;  // at the current segment's start
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const ConfigNode seg = segments.element(i);
    if (!seg.is_map()) throw ConfigError(seg.location(), seg.key_path(), "expected a map with a 'type'");
    const std::string type = seg.string("type");
    Maneuver m;
    // Time the control spends at its hold value, ramps excluded.
    auto check_hold = [&](double hold_s, const std::string& key) {
      if (hold_s < 0.0)
        seg.fail(key, "too small for the two " + format_number(m.ramp_s) +
                          " s ramps of this segment (shorten 'ramp' or increase the change)");
    };
    if (type == "straight") {
      require_keys(seg, {"type", "duration"});
      m.kind = Maneuver::Kind::straight;
      m.duration_s = seg.positive("duration");
    } else if (type == "turn") {
      require_keys(seg, {"type", "heading_change_deg", "bank_deg", "turn_rate_deg_s", "ramp"});
      m.kind = Maneuver::Kind::turn;
      m.ramp_s = seg.positive("ramp", turn_ramp_s);
      const double change_rad = seg.number("heading_change_deg") * kDegToRad;
      if (change_rad == 0.0) seg.fail("heading_change_deg", "expected a non-zero heading change");
      double rate = 0.0;
      if (one_of(seg, "bank_deg", "turn_rate_deg_s") == "bank_deg") {
        const double bank_deg = seg.positive("bank_deg");
        if (bank_deg >= 80.0) seg.fail("bank_deg", "expected a bank angle below 80°");
        if (speed <= 0.0) seg.fail("bank_deg", "a banked turn needs a positive speed");
        rate = earth::gravity_ned(p.lat_rad, alt_m).z() * std::tan(bank_deg * kDegToRad) / speed;
      } else {
        rate = seg.positive("turn_rate_deg_s") * kDegToRad;
      }
      m.peak = std::copysign(rate, change_rad);
      const double hold = std::abs(change_rad) / rate - m.ramp_s;
      check_hold(hold, "heading_change_deg");
      m.duration_s = hold + 2.0 * m.ramp_s;
    } else if (type == "climb" || type == "descent") {
      require_keys(seg, {"type", "altitude_change", "vertical_speed", "flight_path_deg", "ramp"});
      m.kind = Maneuver::Kind::climb;
      m.ramp_s = seg.positive("ramp", pitch_ramp_s);
      const double dh = seg.positive("altitude_change");
      if (speed <= 0.0) seg.fail("type", "a climb or descent needs a positive speed");
      double gamma = 0.0;
      if (one_of(seg, "vertical_speed", "flight_path_deg") == "vertical_speed") {
        const double w = seg.positive("vertical_speed");
        if (w >= 0.5 * speed) seg.fail("vertical_speed", "expected less than half the speed (γ < 30°)");
        gamma = std::asin(w / speed);
      } else {
        gamma = seg.positive("flight_path_deg") * kDegToRad;
        if (gamma >= 30.0 * kDegToRad) seg.fail("flight_path_deg", "expected less than 30°");
      }
      // Height gained on one ramp: Tr·V·∫₀¹ sin(γ r(s)) ds (composite Simpson, 400 panels).
      const int n = 400;
      double J = 0.0;
      for (int j = 0; j <= n; ++j)
        J += (j == 0 || j == n ? 1.0 : (j % 2 ? 4.0 : 2.0)) * std::sin(gamma * ramp(double(j) / n));
      J /= 3.0 * n;
      const double hold = (dh - 2.0 * m.ramp_s * speed * J) / (speed * std::sin(gamma));
      check_hold(hold, "altitude_change");
      m.duration_s = hold + 2.0 * m.ramp_s;
      m.peak = type == "climb" ? gamma : -gamma;
      alt_m += type == "climb" ? dh : -dh;
    } else if (type == "accelerate") {
      require_keys(seg, {"type", "speed_change", "acceleration", "ramp"});
      m.kind = Maneuver::Kind::accelerate;
      m.ramp_s = seg.positive("ramp", speed_ramp_s);
      const double dv = seg.number("speed_change");
      const double a = seg.positive("acceleration");
      if (dv == 0.0) seg.fail("speed_change", "expected a non-zero speed change");
      if (speed + dv <= 0.0) seg.fail("speed_change", "the speed must stay positive");
      const double hold = std::abs(dv) / a - m.ramp_s;
      check_hold(hold, "speed_change");
      m.duration_s = hold + 2.0 * m.ramp_s;
      m.peak = std::copysign(a, dv);
      speed += dv;
    } else {
      seg.fail("type", "unknown segment type '" + type + "'; expected straight, turn, climb, descent or accelerate");
    }
    p.maneuvers.push_back(m);
  }
  return p;
}

MotionState motion_state(const MotionProfile& profile, double t_s) {
  MotionState s{profile.heading_rad, 0.0, 0.0, profile.speed_m_s};
  double t0 = 0.0;
  for (std::size_t i = 0; i < profile.maneuvers.size(); ++i) {
    const Maneuver& m = profile.maneuvers[i];
    const bool last = i + 1 == profile.maneuvers.size();
    const double tau = std::min(t_s - t0, m.duration_s);
    double value = 0.0, integral = 0.0;
    trapezoid(std::max(tau, 0.0), m.duration_s, m.ramp_s, value, integral);
    const bool inside = t_s < t0 + m.duration_s || last;
    switch (m.kind) {
      case Maneuver::Kind::turn:
        s.heading_rad += m.peak * integral;
        if (inside) s.heading_rate_rad_s = m.peak * value;
        break;
      case Maneuver::Kind::climb:
        if (inside) s.flight_path_rad = m.peak * value;
        break;
      case Maneuver::Kind::accelerate:
        s.speed_m_s += m.peak * integral;
        break;
      case Maneuver::Kind::straight:
        break;
    }
    if (inside) break;
    t0 += m.duration_s;
  }
  return s;
}

std::vector<TrajectorySample> generate_trajectory(const MotionProfile& profile) {
  const double T = profile.duration_s();
  const long n_out = static_cast<long>(std::floor(T * profile.rate_hz + 1e-9));
  const double dt_out = 1.0 / profile.rate_hz;
  const int n_sub = static_cast<int>(std::ceil(dt_out / 0.01 - 1e-9));
  std::vector<TrajectorySample> out;
  out.reserve(n_out + 1);
  Eigen::Vector3d p(profile.lat_rad, profile.lon_rad, profile.alt_m);  // lat, lon, alt
  auto rates = [&](const Eigen::Vector3d& pos, double t) {
    return position_rates(pos, velocity_ned(motion_state(profile, t)));
  };
  for (long k = 0; k <= n_out; ++k) {
    const double t = static_cast<double>(k) / profile.rate_hz;
    if (k > 0) {
      // RK4 from the previous output time to t in n_sub equal steps.
      const double t_prev = static_cast<double>(k - 1) / profile.rate_hz;
      const double h = (t - t_prev) / n_sub;
      for (int j = 0; j < n_sub; ++j) {
        const double ts = t_prev + j * h;
        const Eigen::Vector3d k1 = rates(p, ts);
        const Eigen::Vector3d k2 = rates(p + 0.5 * h * k1, ts + 0.5 * h);
        const Eigen::Vector3d k3 = rates(p + 0.5 * h * k2, ts + 0.5 * h);
        const Eigen::Vector3d k4 = rates(p + h * k3, ts + h);
        p += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
    }
    const MotionState m = motion_state(profile, t);
    const double g = earth::gravity_ned(p.x(), p.z()).z();
    const double roll = std::atan(m.speed_m_s * std::cos(m.flight_path_rad) * m.heading_rate_rad_s / g);
    out.push_back({t, p.x(), std::remainder(p.y(), 2 * M_PI), p.z(), velocity_ned(m),
                   Eigen::Vector3d(roll, m.flight_path_rad, std::remainder(m.heading_rad, 2 * M_PI))});
  }
  return out;
}

void write_truth_csv(const std::filesystem::path& file, const std::vector<TrajectorySample>& samples) {
  AtomicFile out(file);
  out.stream() << "t,lat_deg,lon_deg,alt_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg\n";
  constexpr double r2d = 180.0 / M_PI;
  char line[320];
  for (const TrajectorySample& s : samples) {
    // + 0.0 turns −0 into 0. %.10g keeps t exact for k / rate with rates like 1, 10, 100 Hz and shortens integers.
    const int n = std::snprintf(line, sizeof line, "%.10g,%.12f,%.12f,%.6f,%.8f,%.8f,%.8f,%.9f,%.9f,%.9f\n", s.t_s,
                                s.lat_rad * r2d, s.lon_rad * r2d, s.alt_m, s.v_ned.x() + 0.0, s.v_ned.y() + 0.0,
                                s.v_ned.z() + 0.0, s.rpy_rad.x() * r2d + 0.0, s.rpy_rad.y() * r2d + 0.0,
                                s.rpy_rad.z() * r2d + 0.0);
    out.stream().write(line, std::min<std::streamsize>(n, sizeof line - 1));
  }
  out.commit();
}

}  // namespace pntfuse::runtime
