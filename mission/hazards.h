#pragma once
/// \file hazards.h
/// The mission's hazard survey: every reading is placed where it was taken (the gas readings at the pose of
/// t − the lag compensator's delay, from the pose history), accumulated in a kernel mean/variance layer per
/// quantity (survey/kernel_map.h), and the Geiger counts kept for the radiation source fit
/// (survey/radiation_fit.h). report() turns the layers into hazards with position, peak, unit and a 1σ
/// uncertainty radius:
///  - methane, CO, H2S, temperature: the layer's maximum, reported when it stands out of the layer's
///    background (the median of the confident cells) by more than min_excess of its kind and by three
///    standard errors;
///  - oxygen: the minimum, when it lies min_excess below the background and three standard errors;
///  - radiation: the maximum-likelihood point source, when its likelihood ratio passes the detection
///    threshold;
///  - slope: the place of the smallest tip-over margin measured, when it is below the warning margin;
///  - seismic: each trigger, at the rover's position (one sensor cannot place the hypocentre: its uncertainty
///    is reported as infinite).
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "nav/grid.h"
#include "survey/field_fit.h"
#include "survey/plume_fit.h"
#include "survey/kernel_map.h"
#include "survey/radiation_fit.h"

namespace mission {

/// Poses by time, for placing a delayed reading.
class PoseHistory {
 public:
  /// Adds a pose (times increasing; older times are ignored). Keeps horizon_s of history.
  void add(double t_s, double x_m, double y_m);
  /// The pose at t (linear interpolation; the nearest end outside the history). False when empty.
  bool at(double t_s, double& x_m, double& y_m) const;
  double horizon_s = 120.0;

 private:
  struct Pose {
    double t_s, x_m, y_m;
  };
  std::deque<Pose> poses_;
};

enum class HazardKind : uint8_t { kMethane, kCo, kH2s, kOxygen, kRadiation, kTemperature, kSeismic, kSlope };
/// "methane", "co", "h2s", "oxygen", "radiation", "temperature", "seismic", "slope".
const char* to_string(HazardKind k);

struct Hazard {
  HazardKind kind = HazardKind::kMethane;
  double x_m = 0.0, y_m = 0.0;   ///< estimated position in the map frame (m)
  double peak = 0.0;             ///< peak value (unit)
  std::string unit;              ///< "ppm", "%vol", "uSv/h at 1 m", "C", "rad", "m/s2"
  double uncertainty_m = 0.0;    ///< 1σ radius (m); inf when the position cannot be estimated
  double t_s = 0.0;              ///< when it was seen (seismic) or last measured
  std::string note;              ///< e.g. "likelihood ratio 812"
};

struct HazardSurveyParams {
  survey::KernelMapParams gas_kernel;      ///< the gas layers' kernel
  survey::KernelMapParams field_kernel;    ///< temperature and oxygen
  survey::RadiationFitParams radiation;
  double min_confidence = 0.5;             ///< cells used for peaks and backgrounds
  double methane_min_excess_ppm = 200.0;   ///< a methane peak must exceed the background by this (ppm) ...
  /// ... or (for methane and CO) be gas_min_ratio times max(background, the sensor's detection floor): a
  /// criterion that holds when the sensor's R0 and so the layer's scale are off (calibrated in air that was not
  /// clean). Floors 0: only the excess counts.
  double gas_min_ratio = 3.0;
  double methane_floor_ppm = 0.0, co_floor_ppm = 0.0;
  double co_min_excess_ppm = 5.0;
  double h2s_min_excess_ppm = 1.0;
  double oxygen_min_drop_vol_pct = 0.5;
  double temperature_min_excess_c = 3.0;
  double slope_warn_margin_rad = 0.45;     ///< a slope hazard when the measured margin is below this (rad)
  double gas_delay_s = 3.0;                ///< the lag compensator's delay: gas readings are placed at t − this (s)
  double temperature_delay_s = 0.0;        ///< temperature readings are placed at t − this (s)
  double oxygen_delay_s = 0.0;             ///< oxygen readings at t − this (s)
  double h2s_delay_s = 0.0;                ///< H2S readings at t − this (s)
  /// Readings kept for the source fit: at most one per this per quantity (s), > 0.
  double fit_sample_period_s = 0.5;
  /// The radiation fit is recomputed when this many count samples arrived since the last one (-), ≥ 1.
  int radiation_refit_samples = 15;
  bool fit_sources = true;                 ///< refine each field's extremum by survey::fit_field_source
  survey::FieldFitParams fit;              ///< (sign and min_amplitude are set per quantity)
  /// Gases (methane, CO, H2S): also fit the plume of a point source in a draught (survey/plume_fit.h) and
  /// report it when it explains the readings better than the bump (BIC).
  bool fit_plumes = true;
  survey::PlumeFitParams plume;
  int plume_refit_samples = 20;            ///< a gas's plume is refitted when this many readings were kept since (-), ≥ 1
  double plume_refit_move_m = 0.5;         ///< ... or when its start (the bump's centre) moved farther than this (m)
};

class HazardSurvey {
 public:
  /// grid: the area the layers cover (usually the occupancy grid's geometry, coarser cells are fine).
  HazardSurvey(const nav::GridGeometry& grid, const HazardSurveyParams& params = HazardSurveyParams{});
  /// The pose estimate at t (call every telemetry).
  void add_pose(double t_s, double x_m, double y_m);
  /// Compensated gas concentrations measured at t (NaN: no reading); placed at t − gas_delay_s.
  void add_gas(double t_s, double methane_ppm, double co_ppm, double h2s_ppm);
  /// H2S from the electrochemical cell, placed at t − h2s_delay_s (oxygen and temperature likewise).
  void add_h2s(double t_s, double h2s_ppm);
  void add_oxygen(double t_s, double oxygen_vol_pct);
  void add_temperature(double t_s, double temperature_c);
  /// Geiger pulses counted over (t − duration, t].
  void add_counts(double t_s, double duration_s, double counts);
  /// A tip-over margin measured at the current pose.
  void add_tip_margin(double t_s, double margin_rad);
  /// A seismic trigger at t with its peak acceleration.
  void add_seismic(double t_s, double peak_mps2);

  /// Multiplies every methane (or CO) reading so far by f (its sensor's R0 was corrected).
  void rescale_gas(HazardKind kind, double f);
  /// The hazards found so far (see the file comment). The radiation fit runs here: call it at a slow rate.
  /// `where` (optional) rejects cells a field's extremum cannot lie in (survey::CellFilter).
  std::vector<Hazard> report(const survey::CellFilter& where = {}) const;
  /// The radiation fit on the counts so far.
  survey::RadiationFit radiation_fit() const;

  const survey::KernelMap& layer(HazardKind k) const;
  const PoseHistory& poses() const { return poses_; }
  std::size_t count_samples() const { return counts_.size(); }

 private:
  bool pose_at(double t_s, double& x, double& y) const { return poses_.at(t_s, x, y); }

  HazardSurveyParams p_;
  PoseHistory poses_;
  survey::KernelMap methane_, co_, h2s_, oxygen_, temperature_;
  void keep(int k, double t_s, double x, double y, double v);
  std::vector<survey::CountSample> counts_;
  mutable survey::RadiationFit radiation_cache_;
  // The last plume fit per gas, the readings it had and where it started (refit when plume_refit_samples more
  // arrived or the start moved by more than plume_refit_move_m).
  mutable survey::PlumeFit plume_cache_[3];
  mutable std::size_t plume_cache_n_[3] = {0, 0, 0};
  mutable double plume_cache_x_[3] = {0, 0, 0}, plume_cache_y_[3] = {0, 0, 0};
  mutable std::size_t radiation_cache_n_ = 0;
  // Readings for the source fits, per field quantity (methane, co, h2s, oxygen, temperature).
  std::vector<survey::FieldSample> fit_samples_[5];
  double fit_last_t_[5] = {-1e300, -1e300, -1e300, -1e300, -1e300};
  double worst_margin_rad_ = 1e9, worst_margin_x_ = 0, worst_margin_y_ = 0, worst_margin_t_ = 0;
  std::vector<Hazard> seismic_;
};

}  // namespace mission
