#pragma once
/// \file fields.h
/// Environmental fields that the rover's sensors sample at a position p = (x, y, z) in W (m) and a time
/// t (s): gases (CH4, CO, H2S), oxygen, gamma dose rate, temperature, soil/water sample sites and ground
/// acceleration from seismic events and machinery. Every quantity is an analytic function of (p, t):
/// no state, no time stepping, cheap enough to call at every sensor sample. Noise, sensor response times
/// and Poisson counting belong to the sensors (sim/sensors*), not here.
///
/// Gas models (c is a volume fraction, reported in ppm = 10⁶·c; sources are emitted volumes of pure gas):
/// - Steady plume of a continuous point source, rate Q (m³/s), in a uniform horizontal wind U (m/s) with
///   eddy diffusivity D (m²/s) and an optional first-order removal rate k (1/s, e.g. dilution by
///   ventilation). It is the exact steady solution of U·∇c = D∇²c − k·c + Q·δ(p − p₀), with
///   β = sqrt(|U|²/(4D²) + k/D) and x = p − p₀:
///     3D:      c = Q/(4πD·r) · exp(U·x/(2D) − β·r),        r = |x|
///              (still air, k = 0: c = Q/(4πD·r); on the downwind axis, k = 0: the same value)
///     planar:  c = (Q/H)/(2πD) · exp(U·x/(2D)) · K₀(β·r),  r = horizontal distance; the gas is taken as
///              well mixed over a layer of height H (a gallery's height); needs |U| > 0 or k > 0.
///   In 3D an image source at (x₀, y₀, −z₀) makes the floor z = 0 impermeable (optional). Inside
///   min_distance_m of the source the value at min_distance_m (in the same direction) is returned.
/// - Gaussian puff: volume M (m³) released at t₀, centre drifting with the wind, σ² = σ₀² + 2D(t − t₀):
///     3D:      c = M/((2π)^{3/2} σ³) · exp(−|x − U(t − t₀)|²/(2σ²) − k(t − t₀))   (+ image source)
///     planar:  c = (M/H)/(2π σ²) · exp(−|x − U(t − t₀)|²/(2σ²) − k(t − t₀)),  zero before t₀.
/// - Concentrations are capped at pure gas (10⁶ ppm) and add to a background level.
/// - Out of scope: walls do not block, channel or reflect gas (a plume passes through a pillar); gases
///   are passive (no buoyancy of methane, no stratification).
///
/// Oxygen (vol %): O₂ = O₂,bg·(1 − x_emitted) − Σ depletion spots, where x_emitted is the volume fraction
/// of all emitted gas above background (CH4 + CO + H2S displace air), and a depletion spot (e.g. oxidising
/// coal, stagnant air) removes drop_vol_pct·exp(−r²/(2σ²)). Never below 0.
///
/// Radiation: dose rate (µSv/h) of a point source D(r) = D₁·(1 m / max(r, r_min))²·exp(−μ·r), with D₁ the
/// dose rate at 1 m and μ an optional linear attenuation coefficient (1/m, e.g. of the air/rock between),
/// plus a background.
///
/// Temperature (°C): T = T_ambient + G·(z_ref − z) + Σ ΔT·exp(−r²/(2σ²)) (geothermal gradient G in °C
/// per m of depth, typically 0.025–0.03; Gaussian hot spots).
///
/// Ground acceleration (m/s², excluding gravity):
/// - Seismic event: peak ground acceleration from an attenuation law of the published form
///   log10(PGA) = a + b·M − c·log10(R) (PGA in m/s², R = max(hypocentral distance, R_min) in m).
///   The default coefficients a = 0.5, b = 0.5, c = 1.0, R_min = 10 m are ASSUMPTIONS chosen to give
///   plausible magnitudes for small mining-induced events (M 1 at 10 m → 1 m/s²; M 2 at 100 m → 0.32 m/s²;
///   M 3 at 1 km → 0.1 m/s²); they are not fitted to any catalogue. Signal at p:
///   a(t) = PGA·exp(−(t − t_a)/τ)·sin(2πf(t − t_a))·ê for t ≥ t_a = t₀ + R/v (zero before), with ê the unit
///   vector from the hypocentre to p (motion along the ray, a simplification), v the wave speed.
/// - Machinery: a(t) = A₁·sqrt(1 m / max(r, r_min))·sin(2πf·t + φ)·ẑ while the machine runs (vertical,
///   Rayleigh-wave geometric spreading r^(−1/2), no material damping).
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

namespace sim {

/// A gas the rover measures.
enum class Gas : int { kMethane = 0, kCarbonMonoxide = 1, kHydrogenSulfide = 2 };
/// Number of gases in Gas.
constexpr int kGasCount = 3;
/// Chemical formula: "CH4", "CO", "H2S".
const char* gas_name(Gas gas);

/// A continuous point source (steady plume). See the file comment for the formula.
struct GasPlume {
  Gas gas = Gas::kMethane;
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();  ///< source position (m)
  double emission_m3_s = 1e-4;     ///< pure-gas volume rate Q (m³/s), ≥ 0 (1e-4 m³/s = 6 L/min)
  double diffusivity_m2_s = 0.05;  ///< eddy diffusivity D (m²/s), > 0 (still air indoors ~0.01–0.1)
  Eigen::Vector2d wind_W_mps = Eigen::Vector2d::Zero();  ///< uniform horizontal wind U (m/s)
  double removal_rate_per_s = 0.0;                       ///< first-order removal k (1/s), ≥ 0
  bool planar = false;                                   ///< true: 2D layer model (z ignored), false: 3D
  double mixing_height_m = 3.0;                          ///< layer height H for the planar model (m), > 0
  bool ground_reflection = true;                         ///< 3D only: the floor z = 0 is impermeable (image source)
  double min_distance_m = 0.05;                          ///< radius inside which the value is held (m), > 0
};

/// An instantaneous release (Gaussian puff). See the file comment for the formula.
struct GasPuff {
  Gas gas = Gas::kMethane;
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();  ///< release position (m)
  double released_m3 = 0.01;                               ///< pure-gas volume M (m³), ≥ 0
  double t0_s = 0.0;                                       ///< release time (s)
  double diffusivity_m2_s = 0.05;                          ///< eddy diffusivity D (m²/s), > 0
  double initial_sigma_m = 0.0;                            ///< σ₀ at release (m), ≥ 0 (0: a true point release)
  Eigen::Vector2d wind_W_mps = Eigen::Vector2d::Zero();    ///< uniform horizontal wind (m/s)
  double removal_rate_per_s = 0.0;                         ///< first-order removal k (1/s), ≥ 0
  bool planar = false;                                     ///< true: 2D layer model (z ignored)
  double mixing_height_m = 3.0;                            ///< layer height H for the planar model (m), > 0
  bool ground_reflection = true;                           ///< 3D only: image source below the floor
};

/// A region of depleted oxygen (Gaussian).
struct OxygenDepletion {
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();  ///< centre (m)
  double drop_vol_pct = 3.0;                               ///< O₂ removed at the centre (vol %), ≥ 0
  double sigma_m = 2.0;                                    ///< standard deviation (m), > 0
};

/// A gamma point source.
struct RadiationSource {
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();  ///< (m)
  double dose_rate_at_1m_usv_h = 10.0;  ///< D₁: dose rate at 1 m without attenuation (µSv/h), ≥ 0
  double min_distance_m = 0.1;          ///< r_min (m), > 0: the source's own size
  double attenuation_per_m = 0.0;       ///< linear attenuation μ (1/m), ≥ 0
};

/// A Gaussian hot spot.
struct HotSpot {
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();  ///< (m)
  double excess_c = 20.0;  ///< temperature rise at the centre (°C); negative for a cold spot
  double sigma_m = 1.0;    ///< standard deviation (m), > 0
};

/// What kind of sample a site offers.
enum class SiteKind : int { kSoil = 0, kWater = 1 };

/// A place where the rover can take a soil or water sample, with the values a probe would read.
struct SampleSite {
  std::string name;  ///< for reports
  SiteKind kind = SiteKind::kSoil;
  Eigen::Vector2d position_W_m = Eigen::Vector2d::Zero();  ///< centre (m)
  double radius_m = 0.5;                                   ///< size of the site (m), ≥ 0
  double ph = 7.0;                                         ///< pH (-), 0…14
  double moisture_pct = 20.0;                              ///< moisture (volumetric %), 0…100
  double conductivity_us_cm = 500.0;                       ///< electrical conductivity (µS/cm), ≥ 0
  double temperature_c = 15.0;                             ///< sample temperature (°C)
};

/// A seismic event (e.g. a rock burst).
struct SeismicEvent {
  double t0_s = 0.0;                                            ///< origin time (s)
  Eigen::Vector3d hypocentre_W_m = Eigen::Vector3d(0, 0, -50);  ///< (m), z < 0 underground
  double magnitude = 2.0;                                       ///< local magnitude M (-)
  double frequency_hz = 10.0;                                   ///< dominant frequency (Hz), > 0
  double decay_time_s = 1.0;                                    ///< envelope time constant τ (s), > 0
  double wave_speed_mps = 3000.0;  ///< propagation speed v (m/s), > 0 (S waves in rock ≈ 3000)
};

/// Coefficients of log10(PGA_mps2) = a + b·M − c·log10(max(R_m, min_distance_m)). Assumptions (see file).
struct SeismicLaw {
  double a = 0.5;                ///< (-)
  double b = 0.5;                ///< per magnitude unit (-), ≥ 0
  double c = 1.0;                ///< geometric attenuation (-), ≥ 0
  double min_distance_m = 10.0;  ///< R_min (m), > 0: near-field saturation
};

/// A running machine (fan, drill, pump) that shakes the ground.
struct VibrationSource {
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();     ///< (m)
  double accel_at_1m_mps2 = 0.5;                              ///< amplitude at 1 m (m/s²), ≥ 0
  double frequency_hz = 50.0;                                 ///< (Hz), > 0
  double phase_rad = 0.0;                                     ///< (rad)
  double min_distance_m = 0.5;                                ///< (m), > 0
  double start_s = -std::numeric_limits<double>::infinity();  ///< runs from (s)
  double stop_s = std::numeric_limits<double>::infinity();    ///< until (s)
};

/// Backgrounds and global laws.
struct FieldsParams {
  double methane_background_ppm = 1.9;       ///< (ppm), ≥ 0 (outdoor air ≈ 1.9)
  double co_background_ppm = 0.1;            ///< (ppm), ≥ 0
  double h2s_background_ppm = 0.0;           ///< (ppm), ≥ 0
  double oxygen_background_vol_pct = 20.9;   ///< (vol %), 0…100
  double dose_background_usv_h = 0.1;        ///< (µSv/h), ≥ 0
  double ambient_temperature_c = 15.0;       ///< at z_ref (°C)
  double geothermal_gradient_c_per_m = 0.0;  ///< warming per m below z_ref (°C/m)
  double geothermal_reference_z_m = 0.0;     ///< z_ref (m)
  SeismicLaw seismic;                        ///< attenuation law for all events
};

/// Everything the fields give at one position and time.
struct FieldSample {
  double methane_ppm = 0.0;                                     ///< CH4 (ppm)
  double co_ppm = 0.0;                                          ///< CO (ppm)
  double h2s_ppm = 0.0;                                         ///< H2S (ppm)
  double oxygen_vol_pct = 20.9;                                 ///< O₂ (vol %)
  double dose_rate_usv_h = 0.0;                                 ///< gamma dose rate (µSv/h)
  double temperature_c = 15.0;                                  ///< (°C)
  Eigen::Vector3d ground_accel_mps2 = Eigen::Vector3d::Zero();  ///< ground acceleration in W, no gravity
};

// --- The formulas, one source at a time (pure; preconditions as validated by Fields::add_*). -----------

/// Steady plume volume fraction (-) at p (without background), capped at 1.
double plume_fraction(const GasPlume& plume, const Eigen::Vector3d& p_W_m);
/// Puff volume fraction (-) at p and t (0 for t ≤ t₀ when σ₀ = 0), capped at 1.
double puff_fraction(const GasPuff& puff, const Eigen::Vector3d& p_W_m, double t_s);
/// Dose rate of one source at p (µSv/h).
double point_dose_rate_usv_h(const RadiationSource& source, const Eigen::Vector3d& p_W_m);
/// Expected Geiger count rate λ (counts/s) for a dose rate, a tube sensitivity (counts/s per µSv/h, e.g.
/// about 2.5–3 for an SBM-20 on Cs-137) and an optional non-paralysable dead time (s): λ = n/(1 + n·τ) with
/// n = sensitivity·dose. Negative inputs are treated as 0.
double geiger_expected_cps(double dose_rate_usv_h, double sensitivity_cps_per_usv_h, double dead_time_s = 0.0);
/// Peak ground acceleration (m/s²) of a magnitude-M event at hypocentral distance R (m).
double seismic_pga_mps2(const SeismicLaw& law, double magnitude, double distance_m);
/// Arrival time t₀ + R/v at p (s).
double seismic_arrival_s(const SeismicEvent& event, const Eigen::Vector3d& p_W_m);
/// Envelope amplitude PGA·exp(−(t − t_a)/τ) at p, t (m/s²); 0 before arrival.
double seismic_envelope_mps2(const SeismicEvent& event, const SeismicLaw& law, const Eigen::Vector3d& p_W_m,
                             double t_s);
/// Ground acceleration vector of one event at p, t (m/s²).
Eigen::Vector3d seismic_accel_mps2(const SeismicEvent& event, const SeismicLaw& law, const Eigen::Vector3d& p_W_m,
                                   double t_s);
/// Ground acceleration vector of one machine at p, t (m/s²).
Eigen::Vector3d vibration_accel_mps2(const VibrationSource& source, const Eigen::Vector3d& p_W_m, double t_s);

/// All sources of a scenario. add_* validate and throw std::invalid_argument("<kind>: <field> …") for bad
/// parameters; the queries never throw.
class Fields {
 public:
  /// Throws std::invalid_argument for a negative background or an oxygen level outside 0…100 %.
  explicit Fields(const FieldsParams& params = FieldsParams{});

  void add_plume(const GasPlume& plume);
  void add_puff(const GasPuff& puff);
  void add_oxygen_depletion(const OxygenDepletion& spot);
  void add_radiation(const RadiationSource& source);
  void add_hot_spot(const HotSpot& spot);
  void add_sample_site(const SampleSite& site);
  void add_seismic_event(const SeismicEvent& event);
  void add_vibration(const VibrationSource& source);

  const FieldsParams& params() const { return params_; }
  const std::vector<GasPlume>& plumes() const { return plumes_; }
  const std::vector<GasPuff>& puffs() const { return puffs_; }
  const std::vector<OxygenDepletion>& oxygen_depletions() const { return depletions_; }
  const std::vector<RadiationSource>& radiation_sources() const { return radiation_; }
  const std::vector<HotSpot>& hot_spots() const { return hot_spots_; }
  const std::vector<SampleSite>& sample_sites() const { return sites_; }
  const std::vector<SeismicEvent>& seismic_events() const { return events_; }
  const std::vector<VibrationSource>& vibration_sources() const { return vibration_; }

  /// All quantities at p, t.
  FieldSample sample(const Eigen::Vector3d& p_W_m, double t_s) const;

  /// Concentration of one gas including background (ppm).
  double gas_ppm(Gas gas, const Eigen::Vector3d& p_W_m, double t_s) const;
  double methane_ppm(const Eigen::Vector3d& p_W_m, double t_s) const { return gas_ppm(Gas::kMethane, p_W_m, t_s); }
  double co_ppm(const Eigen::Vector3d& p_W_m, double t_s) const { return gas_ppm(Gas::kCarbonMonoxide, p_W_m, t_s); }
  double h2s_ppm(const Eigen::Vector3d& p_W_m, double t_s) const { return gas_ppm(Gas::kHydrogenSulfide, p_W_m, t_s); }
  /// Oxygen (vol %).
  double oxygen_vol_pct(const Eigen::Vector3d& p_W_m, double t_s) const;
  /// Gamma dose rate including background (µSv/h).
  double dose_rate_usv_h(const Eigen::Vector3d& p_W_m) const;
  /// Expected Geiger count rate at p (counts/s) — see geiger_expected_cps.
  double geiger_expected_cps_at(const Eigen::Vector3d& p_W_m, double sensitivity_cps_per_usv_h,
                                double dead_time_s = 0.0) const;
  /// Temperature (°C).
  double temperature_c(const Eigen::Vector3d& p_W_m) const;
  /// Ground acceleration from all seismic events and machines (m/s², W, no gravity).
  Eigen::Vector3d ground_accel_mps2(const Eigen::Vector3d& p_W_m, double t_s) const;
  /// The nearest site whose edge is within reach_m of (x, y) (distance to centre ≤ radius + reach), or
  /// nullptr. The pointer is valid until the next add_sample_site.
  const SampleSite* site_within_reach(double x_m, double y_m, double reach_m = 0.0) const;

 private:
  // Emitted gas above background (volume fraction) for each gas.
  void emitted_fractions(const Eigen::Vector3d& p_W_m, double t_s, double out[kGasCount]) const;
  double background_ppm(Gas gas) const;
  FieldSample assemble(const Eigen::Vector3d& p_W_m, double t_s, const double fractions[kGasCount]) const;

  FieldsParams params_;
  std::vector<GasPlume> plumes_;
  std::vector<GasPuff> puffs_;
  std::vector<OxygenDepletion> depletions_;
  std::vector<RadiationSource> radiation_;
  std::vector<HotSpot> hot_spots_;
  std::vector<SampleSite> sites_;
  std::vector<SeismicEvent> events_;
  std::vector<VibrationSource> vibration_;
};

}  // namespace sim
