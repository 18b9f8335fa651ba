#include "nav/odometry_ekf.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "nav/param_check.h"

namespace nav {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kChiMin = 0.5;
constexpr double kChiMax = 5.0;

double wrap(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

bool finite(double v) { return std::isfinite(v); }

}  // namespace

OdometryInput odometry_input_from_telemetry(const core::proto::Telemetry& prev, const core::proto::Telemetry& cur,
                                            int counts_per_rev) {
  if (counts_per_rev < 1) throw std::invalid_argument("counts_per_rev: must be at least 1");
  OdometryInput in;
  in.dt_s = static_cast<double>(static_cast<uint32_t>(cur.time_ms - prev.time_ms)) * 1e-3;
  const double rad_per_count = 2 * kPi / counts_per_rev;
  for (int s = 0; s < 2; ++s) {
    const int32_t d = static_cast<int32_t>(static_cast<uint32_t>(cur.encoder_counts[s]) -
                                           static_cast<uint32_t>(prev.encoder_counts[s]));
    in.wheel_delta_rad[static_cast<size_t>(s)] = d * rad_per_count;
    in.wheel_speed_radps[static_cast<size_t>(s)] = cur.wheel_speed_crad_s[s] * 0.01;
  }
  const auto na = core::proto::kNotAvailableI16;
  in.gyro_z_radps = cur.gyro_z_mrad_s == na ? NAN : cur.gyro_z_mrad_s * 1e-3;
  for (int k = 0; k < 3; ++k)
    in.accel_mps2[static_cast<size_t>(k)] = cur.accel_mm_s2[k] == na ? NAN : cur.accel_mm_s2[k] * 1e-3;
  return in;
}

std::string validate(const EkfParams& p) {
  const std::string e = first_out_of_range({
      {"wheel_radius_m", p.wheel_radius_m, 1e-3, 2},
      {"track_m", p.track_m, 1e-2, 10},
      {"slip.chi", p.slip.chi, kChiMin, kChiMax},
      {"slip.icr_offset_y_m", p.slip.icr_offset_y_m, -1, 1},
      {"slip.icr_x_m", p.slip.icr_x_m, -1, 1},
      {"wheel_noise_rad_per_rad", p.wheel_noise_rad_per_rad, 0, 1},
      {"wheel_noise_floor_rad", p.wheel_noise_floor_rad, 0, 1},
      {"wheel_yaw_noise_rad_per_m", p.wheel_yaw_noise_rad_per_m, 0, 100},
      {"yaw_random_walk_rad_per_sqrt_s", p.yaw_random_walk_rad_per_sqrt_s, 0, 10},
      {"half_axle_base_m", p.half_axle_base_m, 0, 5},
      {"slide_noise_per_scrub", p.slide_noise_per_scrub, 0, 10},
      {"slide_noise_per_scrub_per_slope", p.slide_noise_per_scrub_per_slope, 0, 1000},
      {"slide_per_scrub_per_slope", p.slide_per_scrub_per_slope, 0, 1000},
      {"tilt_filter_s", p.tilt_filter_s, 0, 100},
      {"tilt_deadband", p.tilt_deadband, 0, 1},
      {"slide_turn_angle_rad", p.slide_turn_angle_rad, -1.6, 1.6},
      {"slide_saturation_per_scrub", p.slide_saturation_per_scrub, 0, 100},
      {"slide_knee_slope", p.slide_knee_slope, 1e-4, 10},
      {"slide_tail_per_scrub_per_slope", p.slide_tail_per_scrub_per_slope, 0, 1000},
      {"tilt_steady_yaw_rate_radps", p.tilt_steady_yaw_rate_radps, 0, 100},
      {"tilt_steady_accel_mps2", p.tilt_steady_accel_mps2, 1e-4, 100},
      {"gyro_noise_radps", p.gyro_noise_radps, 1e-6, 10},
      {"bias_random_walk_radps_per_sqrt_s", p.bias_random_walk_radps_per_sqrt_s, 0, 1},
      {"initial_bias_radps", p.initial_bias_radps, -1, 1},
      {"initial_bias_sigma_radps", p.initial_bias_sigma_radps, 1e-6, 1},
      {"chi_random_walk_per_sqrt_s", p.chi_random_walk_per_sqrt_s, 0, 1},
      {"initial_chi_sigma", p.initial_chi_sigma, 1e-6, 5},
      {"still_wheel_speed_radps", p.still_wheel_speed_radps, 0, 10},
      {"still_accel_variance_m2ps4", p.still_accel_variance_m2ps4, 0, 100},
      {"still_window", static_cast<double>(p.still_window), 1, 64},
      {"pose_gate_chi2", p.pose_gate_chi2, 0.1, 1e9},
  });
  if (!e.empty()) return e;
  if (p.variant.estimate_chi && !p.variant.use_slip_model) return "variant.estimate_chi: needs use_slip_model";
  if (p.variant.use_slip_model &&
      p.slip.chi * p.track_m / 2 <= std::abs(p.slip.icr_offset_y_m))
    return "slip.icr_offset_y_m: the side ICRs must lie on either side of the centre (|d| < chi*C/2)";
  return {};
}

OdometryEkf::OdometryEkf(const EkfParams& params, double x_m, double y_m, double yaw_rad) : params_(params) {
  const std::string err = validate(params);
  if (!err.empty()) throw std::invalid_argument(err);
  if (!(finite(x_m) && finite(y_m) && finite(yaw_rad))) throw std::invalid_argument("initial pose: must be finite");
  n_ = 3;
  if (params_.variant.estimate_bias) bias_index_ = n_++;
  if (params_.variant.estimate_chi) chi_index_ = n_++;
  x_ = Vector::Zero(n_);
  P_ = Matrix::Zero(n_, n_);
  x_(0) = x_m;
  x_(1) = y_m;
  x_(2) = yaw_rad;
  // The start pose defines the odometry frame; a tiny variance keeps P positive definite.
  P_(0, 0) = P_(1, 1) = 1e-12;
  P_(2, 2) = 1e-12;
  if (bias_index_ >= 0) {
    x_(bias_index_) = params_.initial_bias_radps;
    P_(bias_index_, bias_index_) = params_.initial_bias_sigma_radps * params_.initial_bias_sigma_radps;
  }
  if (chi_index_ >= 0) {
    x_(chi_index_) = params_.slip.chi;
    P_(chi_index_, chi_index_) = params_.initial_chi_sigma * params_.initial_chi_sigma;
  }
}

double OdometryEkf::gyro_bias_radps() const {
  return bias_index_ >= 0 ? x_(bias_index_) : params_.initial_bias_radps;
}

double OdometryEkf::chi() const {
  if (chi_index_ >= 0) return x_(chi_index_);
  return params_.variant.use_slip_model ? params_.slip.chi : 1.0;
}

void OdometryEkf::update_still_detector(const OdometryInput& in) {
  const bool accel_ok = finite(in.accel_mps2[0]) && finite(in.accel_mps2[1]) && finite(in.accel_mps2[2]);
  const bool wheels_still = std::abs(in.wheel_speed_radps[0]) < params_.still_wheel_speed_radps &&
                            std::abs(in.wheel_speed_radps[1]) < params_.still_wheel_speed_radps &&
                            in.wheel_delta_rad[0] == 0 && in.wheel_delta_rad[1] == 0;
  still_ = false;
  if (!accel_ok || !wheels_still) {
    accel_count_ = 0;
    return;
  }
  const double norm = std::sqrt(in.accel_mps2[0] * in.accel_mps2[0] + in.accel_mps2[1] * in.accel_mps2[1] +
                                in.accel_mps2[2] * in.accel_mps2[2]);
  const int window = params_.still_window;
  accel_norm_[static_cast<size_t>(accel_head_)] = norm;
  accel_head_ = (accel_head_ + 1) % window;
  if (accel_count_ < window) ++accel_count_;
  if (accel_count_ < window) return;  // not still until a whole window was quiet
  double mean = 0;
  for (int i = 0; i < window; ++i) mean += accel_norm_[static_cast<size_t>(i)];
  mean /= window;
  double var = 0;
  for (int i = 0; i < window; ++i) {
    const double e = accel_norm_[static_cast<size_t>(i)] - mean;
    var += e * e;
  }
  still_ = var / window < params_.still_accel_variance_m2ps4;
}

bool OdometryEkf::predict(const OdometryInput& in) {
  if (!(in.dt_s > 0 && finite(in.dt_s) && finite(in.wheel_delta_rad[0]) && finite(in.wheel_delta_rad[1]) &&
        finite(in.wheel_speed_radps[0]) && finite(in.wheel_speed_radps[1])))
    return false;
  update_still_detector(in);
  const bool still = standing_still();
  const bool gyro_ok = params_.variant.use_gyro && finite(in.gyro_z_radps);
  const bool clone = gyro_ok && !still;

  // Augment with a clone of the yaw before the step, so that the gyro can be compared with the increment.
  const int n = n_;
  const int na = clone ? n + 1 : n;
  Vector xa(na);
  Matrix Pa(na, na);
  xa.head(n) = x_;
  Pa.topLeftCorner(n, n) = P_;
  if (clone) {
    xa(n) = x_(2);
    Pa.block(0, n, n, 1) = P_.col(2);
    Pa.block(n, 0, 1, n) = P_.row(2);
    Pa(n, n) = P_(2, 2);
  }

  // --- Prediction through the ICR kinematics ---
  const bool slip = params_.variant.use_slip_model;
  const double chi = chi_index_ >= 0 ? x_(chi_index_) : (slip ? params_.slip.chi : 1.0);
  const double d = slip ? params_.slip.icr_offset_y_m : 0.0;
  const double xv = slip ? params_.slip.icr_x_m : 0.0;
  const double R = params_.wheel_radius_m;
  const double C = params_.track_m;
  const double vl = R * in.wheel_delta_rad[0];
  const double vr = R * in.wheel_delta_rad[1];
  const double D = chi * C;
  const double dpsi = (vr - vl) / D;
  const double dsx = 0.5 * (vl + vr) + d * dpsi;
  const double dsy = -xv * dpsi;

  // Body displacement of the constant-twist arc.
  double dxb, dyb;
  if (std::abs(dpsi) < 1e-9) {
    dxb = dsx - 0.5 * dsy * dpsi;
    dyb = dsy + 0.5 * dsx * dpsi;
  } else {
    const double s = std::sin(dpsi), c1 = 1 - std::cos(dpsi);
    dxb = (dsx * s - dsy * c1) / dpsi;
    dyb = (dsx * c1 + dsy * s) / dpsi;
  }
  const double psi = x_(2);
  const double cp = std::cos(psi), sp = std::sin(psi);
  const double dxw = cp * dxb - sp * dyb;
  const double dyw = sp * dxb + cp * dyb;

  // Jacobians (mid-heading linearisation of the arc).
  const double m = psi + 0.5 * dpsi;
  const double cm = std::cos(m), sm = std::sin(m);
  Matrix F = Matrix::Identity(na, na);
  F(0, 2) = -dyw;
  F(1, 2) = dxw;
  if (chi_index_ >= 0) {
    const double ddpsi = -dpsi / chi;
    const double ddsx = d * ddpsi;
    const double ddsy = -xv * ddpsi;
    F(0, chi_index_) = cm * ddsx - sm * ddsy - dyw * 0.5 * ddpsi;
    F(1, chi_index_) = sm * ddsx + cm * ddsy + dxw * 0.5 * ddpsi;
    F(2, chi_index_) = ddpsi;
  }
  // Noise inputs: left and right wheel increments, extra yaw slip.
  Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxStates + 1, 3> G =
      Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxStates + 1, 3>::Zero(na, 3);
  const double dpsi_dvl = -1 / D, dpsi_dvr = 1 / D;
  const double dsx_dvl = 0.5 + d * dpsi_dvl, dsx_dvr = 0.5 + d * dpsi_dvr;
  const double dsy_dvl = -xv * dpsi_dvl, dsy_dvr = -xv * dpsi_dvr;
  G(0, 0) = R * (cm * dsx_dvl - sm * dsy_dvl - dyw * 0.5 * dpsi_dvl);
  G(1, 0) = R * (sm * dsx_dvl + cm * dsy_dvl + dxw * 0.5 * dpsi_dvl);
  G(2, 0) = R * dpsi_dvl;
  G(0, 1) = R * (cm * dsx_dvr - sm * dsy_dvr - dyw * 0.5 * dpsi_dvr);
  G(1, 1) = R * (sm * dsx_dvr + cm * dsy_dvr + dxw * 0.5 * dpsi_dvr);
  G(2, 1) = R * dpsi_dvr;
  G(0, 2) = -0.5 * dyw;
  G(1, 2) = 0.5 * dxw;
  G(2, 2) = 1;
  Eigen::Matrix3d Qu = Eigen::Matrix3d::Zero();
  for (int s = 0; s < 2; ++s) {
    const double a = std::abs(in.wheel_delta_rad[static_cast<size_t>(s)]);
    const double sigma = params_.wheel_noise_rad_per_rad * a;
    const double floor = a > 0 ? params_.wheel_noise_floor_rad : 0.0;
    Qu(s, s) = sigma * sigma + floor * floor;
  }
  const double sig_yaw = params_.wheel_yaw_noise_rad_per_m * std::abs(vr - vl);
  Qu(2, 2) = sig_yaw * sig_yaw;
  if (!still) Qu(2, 2) += params_.yaw_random_walk_rad_per_sqrt_s * params_.yaw_random_walk_rad_per_sqrt_s * in.dt_s;

  xa(0) += dxw;
  xa(1) += dyw;
  xa(2) += dpsi;
  Pa = F * Pa * F.transpose() + G * Qu * G.transpose();
  {
    // Sliding in a skid turn: the contacts' mean slip path this step (body frame, the ICR kinematics).
    const double a = params_.half_axle_base_m, b = 0.5 * C;
    double scrub = 0;
    for (int side = 0; side < 2; ++side) {
      const double y = side == 0 ? b : -b;
      const double rim = side == 0 ? vl : vr;
      const double sx = dsx - dpsi * y - rim;
      for (double x : {a, -a}) scrub += 0.25 * std::hypot(sx, dsy + dpsi * x);
    }
    // The mean slide needs a skid turn, and a skid turn is a turn: none while the gyro sees the body turn
    // slower than three standard deviations of its noise. The hill hold's pulses on a slope turn the sides
    // back and forth while the body stands: no mean slide then (the noise below keeps the scrub).
    double turn_seen = 1.0;
    if (gyro_ok) {
      const double bias = bias_index_ >= 0 ? xa(bias_index_) : params_.initial_bias_radps;
      if (std::abs(in.gyro_z_radps - bias) < 3.0 * params_.gyro_noise_radps) turn_seen = 0.0;
    }
    if (finite(in.accel_mps2[0]) && finite(in.accel_mps2[1]) && finite(in.accel_mps2[2])) {
      // Gravity alone: the centripetal part of the rover's own acceleration (v·ω across it) taken out of the
      // specific force; what is left of its accelerations along its track averages out in the low-pass.
      const double v = dsx / in.dt_s, w = dpsi / in.dt_s;
      const Eigen::Vector3d f(in.accel_mps2[0], in.accel_mps2[1] - v * w, in.accel_mps2[2]);
      const double u = params_.tilt_filter_s > 0 ? std::min(1.0, in.dt_s / params_.tilt_filter_s) : 1.0;
      if (params_.tilt_steady_yaw_rate_radps > 0) {
        const Eigen::Vector3d f_W(cp * f.x() - sp * f.y(), sp * f.x() + cp * f.y(), f.z());
        // The speed from the robot's measured wheel speeds (low-passed on the board: the increments of a
        // coarse encoder step by a count's worth from one telemetry frame to the next at a steady speed).
        const double speed = 0.5 * R * (in.wheel_speed_radps[0] + in.wheel_speed_radps[1]);
        const bool steady = std::abs(w) < params_.tilt_steady_yaw_rate_radps && finite(speed) &&
                            std::abs(speed - speed_prev_mps_) < params_.tilt_steady_accel_mps2 * in.dt_s;
        if (finite(speed)) speed_prev_mps_ = speed;
        if (!accel_lp_valid_) accel_world_lp_ = f_W;
        else if (steady) accel_world_lp_ += u * (f_W - accel_world_lp_);
        accel_lp_ = Eigen::Vector3d(cp * accel_world_lp_.x() + sp * accel_world_lp_.y(),
                                    -sp * accel_world_lp_.x() + cp * accel_world_lp_.y(), accel_world_lp_.z());
      } else {
        accel_lp_ = accel_lp_valid_ ? Eigen::Vector3d(accel_lp_ + u * (f - accel_lp_)) : f;
      }
      accel_lp_valid_ = true;
    }
    double tan_tilt = 0;
    if (accel_lp_valid_ && accel_lp_.z() > 0.1) {
      const double fh = std::hypot(accel_lp_.x(), accel_lp_.y());
      tan_tilt = std::clamp(fh / accel_lp_.z() - params_.tilt_deadband, 0.0, 1.0);
      double per_scrub = params_.slide_per_scrub_per_slope * tan_tilt;
      if (params_.slide_saturation_per_scrub > 0)
        per_scrub = std::max(per_scrub, params_.slide_saturation_per_scrub * (1.0 - std::exp(-tan_tilt / params_.slide_knee_slope)) +
                                            params_.slide_tail_per_scrub_per_slope * tan_tilt);
      if (fh > 1e-6 && per_scrub > 0) {
        // The specific force's ground-plane part points uphill (body frame); the slide goes the other way.
        const double k = per_scrub * scrub * turn_seen / fh;
        const double aenv = params_.slide_turn_angle_rad;
        const double turn = dpsi > 0 ? -aenv : (dpsi < 0 ? aenv : 0.0);
        const double ct = std::cos(turn), st = std::sin(turn);
        const double dx0 = -k * accel_lp_.x(), dy0 = -k * accel_lp_.y();
        const double bx = ct * dx0 - st * dy0, by = st * dx0 + ct * dy0;
        xa(0) += cp * bx - sp * by;
        xa(1) += sp * bx + cp * by;
      }
    }
    const double sig = scrub * (params_.slide_noise_per_scrub + params_.slide_noise_per_scrub_per_slope * tan_tilt);
    Pa(0, 0) += sig * sig;
    Pa(1, 1) += sig * sig;
  }
  if (bias_index_ >= 0) {
    const double q = params_.bias_random_walk_radps_per_sqrt_s;
    Pa(bias_index_, bias_index_) += q * q * in.dt_s;
  }
  if (chi_index_ >= 0) {
    const double q = params_.chi_random_walk_per_sqrt_s;
    Pa(chi_index_, chi_index_) += q * q * in.dt_s;
  }

  // --- Gyro: yaw increment of this interval (moving) or the bias alone (standing still) ---
  if (gyro_ok) {
    Vector H = Vector::Zero(na);
    const double bias = bias_index_ >= 0 ? xa(bias_index_) : params_.initial_bias_radps;
    double predicted;
    if (clone) {
      H(2) = 1 / in.dt_s;
      H(n) = -1 / in.dt_s;
      predicted = (xa(2) - xa(n)) / in.dt_s + bias;
    } else {
      predicted = bias;  // a standing rover does not turn
    }
    if (bias_index_ >= 0) H(bias_index_) = 1;
    const double r = params_.gyro_noise_radps * params_.gyro_noise_radps;
    const Vector PH = Pa * H;
    const double S = H.dot(PH) + r;
    if (S > 0 && finite(S)) {
      const Vector K = PH / S;
      const double innov = in.gyro_z_radps - predicted;
      xa += K * innov;
      // Joseph form keeps P symmetric positive definite.
      Matrix IKH = Matrix::Identity(na, na) - K * H.transpose();
      Pa = IKH * Pa * IKH.transpose() + (K * K.transpose()) * r;
    }
  }

  x_ = xa.head(n);
  P_ = Pa.topLeftCorner(n, n);
  if (chi_index_ >= 0) x_(chi_index_) = std::min(kChiMax, std::max(kChiMin, x_(chi_index_)));
  symmetrise();
  return true;
}

PoseUpdateResult OdometryEkf::update_pose(double x_m, double y_m, double yaw_rad, const Eigen::Matrix3d& cov,
                                          double gate_chi2) {
  PoseUpdateResult res;
  if (!(finite(x_m) && finite(y_m) && finite(yaw_rad)) || !cov.allFinite()) return res;
  Eigen::LLT<Eigen::Matrix3d> llt_r(cov);
  if (llt_r.info() != Eigen::Success) return res;
  Eigen::Vector3d innov(x_m - x_(0), y_m - x_(1), wrap(yaw_rad - x_(2)));
  const Eigen::Matrix3d S = P_.topLeftCorner<3, 3>() + cov;
  Eigen::LLT<Eigen::Matrix3d> llt(S);
  if (llt.info() != Eigen::Success) return res;
  res.mahalanobis2 = innov.dot(llt.solve(innov));
  if (!(res.mahalanobis2 <= (std::isnan(gate_chi2) ? params_.pose_gate_chi2 : gate_chi2))) return res;
  const int n = n_;
  Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxStates + 1, 3> PHt = P_.leftCols<3>();
  Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxStates + 1, 3> K = llt.solve(PHt.transpose()).transpose();
  x_ += K * innov;
  Matrix IKH = Matrix::Identity(n, n);
  IKH.leftCols<3>() -= K;
  P_ = IKH * P_ * IKH.transpose() + K * cov * K.transpose();
  if (chi_index_ >= 0) x_(chi_index_) = std::min(kChiMax, std::max(kChiMin, x_(chi_index_)));
  symmetrise();
  res.accepted = true;
  return res;
}

bool OdometryEkf::reset_pose(double x_m, double y_m, double yaw_rad, const Eigen::Matrix3d& cov) {
  if (!(finite(x_m) && finite(y_m) && finite(yaw_rad)) || !cov.allFinite()) return false;
  const Eigen::Matrix3d c = 0.5 * (cov + cov.transpose());
  Eigen::LLT<Eigen::Matrix3d> llt(c);
  if (llt.info() != Eigen::Success) return false;
  x_(0) = x_m;
  x_(1) = y_m;
  x_(2) += wrap(yaw_rad - x_(2));
  P_.topRows<3>().setZero();
  P_.leftCols<3>().setZero();
  P_.topLeftCorner<3, 3>() = c;
  return true;
}

PoseUpdateResult OdometryEkf::update_position(double x_m, double y_m, const Eigen::Matrix2d& cov, double gate_chi2) {
  PoseUpdateResult res;
  if (!(finite(x_m) && finite(y_m)) || !cov.allFinite()) return res;
  Eigen::LLT<Eigen::Matrix2d> llt_r(cov);
  if (llt_r.info() != Eigen::Success) return res;
  const Eigen::Vector2d innov(x_m - x_(0), y_m - x_(1));
  const Eigen::Matrix2d S = P_.topLeftCorner<2, 2>() + cov;
  Eigen::LLT<Eigen::Matrix2d> llt(S);
  if (llt.info() != Eigen::Success) return res;
  res.mahalanobis2 = innov.dot(llt.solve(innov));
  if (!(res.mahalanobis2 <= (std::isnan(gate_chi2) ? params_.pose_gate_chi2 : gate_chi2))) return res;
  const int n = n_;
  Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMaxStates + 1, 2> K = Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMaxStates + 1, 2>::Zero(n, 2);
  K.topRows<2>() = llt.solve(P_.topLeftCorner<2, 2>()).transpose();
  x_ += K * innov;
  Matrix IKH = Matrix::Identity(n, n);
  IKH.leftCols<2>() -= K;
  P_ = IKH * P_ * IKH.transpose() + K * cov * K.transpose();
  symmetrise();
  res.accepted = true;
  return res;
}

void OdometryEkf::symmetrise() { P_ = 0.5 * (P_ + P_.transpose()).eval(); }

}  // namespace nav
