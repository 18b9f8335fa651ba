#include "sim/sensors/sensor_encoder.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sim {
namespace {
constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kMaxCount = 4.0e18;  // < 2^62, so differences of counts never overflow int64
}  // namespace

int64_t wheel_counts_per_rev(double motor_cpr, double gear_ratio) {
  require_positive(motor_cpr, "wheel_counts_per_rev", "motor_cpr");
  require_positive(gear_ratio, "wheel_counts_per_rev", "gear_ratio");
  const double c = std::round(motor_cpr * gear_ratio);
  if (c > kMaxCount) throw std::invalid_argument("wheel_counts_per_rev: counts per revolution too large");
  return c < 1.0 ? 1 : static_cast<int64_t>(c);
}

int64_t encoder_count_from_angle(double angle_rad, int64_t counts_per_rev) {
  require_finite(angle_rad, "encoder_count_from_angle", "angle_rad");
  if (counts_per_rev < 1) throw std::invalid_argument("encoder_count_from_angle: counts_per_rev must be >= 1");
  const double c = std::floor(angle_rad * static_cast<double>(counts_per_rev) / kTwoPi);
  if (!(std::fabs(c) < kMaxCount)) {
    std::ostringstream os;
    os << "encoder_count_from_angle: angle " << angle_rad << " rad gives a count beyond 4e18";
    throw std::invalid_argument(os.str());
  }
  return static_cast<int64_t>(c);
}

QuadratureLevels quadrature_levels(int64_t count) {
  // Euclidean modulo: the phase of −1 is 3.
  const int64_t phase = ((count % 4) + 4) % 4;
  static const QuadratureLevels kGray[4] = {{false, false}, {true, false}, {true, true}, {false, true}};
  return kGray[phase];
}

int quadrature_decode(QuadratureLevels previous, QuadratureLevels current) {
  auto phase = [](QuadratureLevels l) { return l.a ? (l.b ? 2 : 1) : (l.b ? 3 : 0); };
  const int d = (phase(current) - phase(previous) + 4) % 4;
  if (d == 0) return 0;
  if (d == 1) return +1;
  if (d == 3) return -1;
  return kQuadratureError;
}

void validate(const EncoderParams& p) {
  if (p.counts_per_rev < 1) throw std::invalid_argument("EncoderParams: counts_per_rev must be >= 1");
  require_positive(p.rate_hz, "EncoderParams", "rate_hz");
  require_probability(p.missed_count_probability, "EncoderParams", "missed_count_probability");
  validate(p.faults, "EncoderParams");
  if (p.faults.spike_magnitude > 1e9) throw std::invalid_argument("EncoderParams: faults.spike_magnitude must be <= 1e9 counts");
}

WheelEncoder::WheelEncoder(const EncoderParams& p, uint64_t scenario_seed, uint64_t sensor_id)
    : p_((validate(p), p)),
      clock_(p.rate_hz),
      noise_(sensor_seed(scenario_seed, sensor_id, RngStream::kNoise)),
      faults_(p.faults, sensor_seed(scenario_seed, sensor_id, RngStream::kFaults), 1, "EncoderParams") {}

bool WheelEncoder::step(double t_s, const EncoderTruth& truth) {
  // Check the input before the clock so that a bad angle never leaves a half-updated state.
  const int64_t now = encoder_count_from_angle(truth.wheel_angle_rad, p_.counts_per_rev);
  if (!clock_.step(t_s)) return false;
  const FaultFlags f = faults_.decide(t_s);
  FaultFlags logged = f & (kFaultDropout | kFaultStuck | kFaultSpike);

  if (!started_) {
    // Power-up: the firmware's counter starts at the current count (as if zeroed at that angle and
    // offset by it), so that reported and true counts agree until something is lost.
    reading_.count = now;
    started_ = true;
  } else {
    int64_t delta = now - true_count_;
    if (f & (kFaultDropout | kFaultStuck)) {
      lost_ += delta;
      delta = 0;
    } else if (p_.missed_count_probability > 0.0 && delta != 0) {
      const int64_t edges = delta < 0 ? -delta : delta;
      int64_t missed = 0;
      if (edges <= 100000) {
        for (int64_t i = 0; i < edges; ++i) missed += noise_.bernoulli(p_.missed_count_probability) ? 1 : 0;
      } else {
        // Normal approximation to the binomial for absurdly fast wheels (keeps a step bounded in time).
        const double q = p_.missed_count_probability;
        const double mean = static_cast<double>(edges) * q;
        const double m = std::round(mean + noise_.gaussian(std::sqrt(mean * (1.0 - q))));
        missed = static_cast<int64_t>(std::fmin(std::fmax(m, 0.0), static_cast<double>(edges)));
      }
      if (missed > 0) logged |= kFaultMissedCount;
      const int64_t signed_missed = delta < 0 ? -missed : missed;
      delta -= signed_missed;
      lost_ += signed_missed;
    }
    reading_.count += delta;
  }
  if (f & kFaultSpike) {
    const int64_t glitch = static_cast<int64_t>(std::llround(faults_.config().spike_magnitude));
    const int64_t signed_glitch = faults_.spike_sign(0) < 0 ? -glitch : glitch;
    reading_.count += signed_glitch;
    lost_ -= signed_glitch;
  }
  true_count_ = now;
  reading_.t_s = t_s;
  reading_.valid = (f & kFaultDropout) == 0;
  faults_active_ = logged;
  return true;
}

}  // namespace sim
