#include "nav/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nav {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr uint8_t kStatusValid = 0;
constexpr uint8_t kStatusMinRangeFail = 3;
constexpr uint8_t kStatusPhaseFail = 4;  // core::kRangeStatusPhaseFail

bool finite(double x) { return std::isfinite(x); }

}  // namespace

void validate(const OccupancyParams& p) {
  if (!(finite(p.log_odds_hit) && p.log_odds_hit > 0)) throw std::invalid_argument("log_odds_hit: must be > 0");
  if (!(finite(p.log_odds_free) && p.log_odds_free < 0)) throw std::invalid_argument("log_odds_free: must be < 0");
  if (!(finite(p.log_odds_min) && p.log_odds_min < 0)) throw std::invalid_argument("log_odds_min: must be < 0");
  if (!(finite(p.log_odds_max) && p.log_odds_max > 0)) throw std::invalid_argument("log_odds_max: must be > 0");
  if (!(p.occupied_probability > 0.5 && p.occupied_probability < 1))
    throw std::invalid_argument("occupied_probability: must be in (0.5, 1)");
  if (!(p.free_probability > 0 && p.free_probability < 0.5))
    throw std::invalid_argument("free_probability: must be in (0, 0.5)");
}

void validate(const ConeBeamModel& m) {
  if (!(m.field_of_view_rad > 0 && m.field_of_view_rad <= kPi / 2))
    throw std::invalid_argument("field_of_view_rad: must be in (0, pi/2] rad");
  if (!(finite(m.max_range_m) && m.max_range_m > 0 && m.max_range_m <= 100))
    throw std::invalid_argument("max_range_m: must be in (0, 100] m");
  if (!(m.no_return_free_fraction >= 0 && m.no_return_free_fraction <= 1))
    throw std::invalid_argument("no_return_free_fraction: must be in [0, 1]");
  if (!(finite(m.hit_band_m) && m.hit_band_m > 0 && m.hit_band_m <= 10))
    throw std::invalid_argument("hit_band_m: must be in (0, 10] m");
  if (!(finite(m.axis_sigma_fraction) && m.axis_sigma_fraction > 0 && m.axis_sigma_fraction <= 100))
    throw std::invalid_argument("axis_sigma_fraction: must be in (0, 100]");
  if (!(m.no_return_core_fraction >= 0 && m.no_return_core_fraction <= 1))
    throw std::invalid_argument("no_return_core_fraction: must be in [0, 1]");
}

BeamKind classify_beam(const RangeBeam& b, const ConeBeamModel& m) {
  if (!finite(b.sensor_x_m) || !finite(b.sensor_y_m) || !finite(b.sensor_yaw_rad)) return BeamKind::kIgnored;
  if (b.status == kStatusPhaseFail) return BeamKind::kNoReturn;
  if (b.status != kStatusValid && b.status != kStatusMinRangeFail) return BeamKind::kIgnored;
  if (!finite(b.range_m) || b.range_m <= 0) return BeamKind::kIgnored;
  return b.range_m < m.max_range_m ? BeamKind::kHit : BeamKind::kNoReturn;
}

double cone_weight(const ConeBeamModel& m, double off_axis_rad) {
  const double half = 0.5 * m.field_of_view_rad;
  if (!(std::fabs(off_axis_rad) <= half)) return 0.0;
  const double sigma = m.axis_sigma_fraction * half;
  return std::exp(-off_axis_rad * off_axis_rad / (2.0 * sigma * sigma));
}

OccupancyGrid::OccupancyGrid(const GridGeometry& geometry, const OccupancyParams& params)
    : geometry_(make_grid(geometry.origin_x_m, geometry.origin_y_m, geometry.resolution_m, geometry.width_cells,
                          geometry.height_cells)),
      params_(params),
      occupied_log_odds_(0),
      free_log_odds_(0),
      log_odds_(geometry_.cell_count(), 0.0f) {
  validate(params_);
  occupied_log_odds_ = float(logit(params_.occupied_probability));
  free_log_odds_ = float(logit(params_.free_probability));
}

double OccupancyGrid::probability(int cx, int cy) const {
  return 1.0 / (1.0 + std::exp(-log_odds(cx, cy)));
}

void OccupancyGrid::add_clamped(std::size_t i, double delta) {
  const float before = log_odds_[i];
  const float l = float(std::clamp(double(before) + delta, params_.log_odds_min, params_.log_odds_max));
  log_odds_[i] = l;
  if (state_of(l) != state_of(before))
    changed_.include(int(i % std::size_t(geometry_.width_cells)), int(i / std::size_t(geometry_.width_cells)));
}

void OccupancyGrid::add_log_odds(int cx, int cy, double delta) {
  if (geometry_.contains(cx, cy) && finite(delta)) add_clamped(geometry_.index(cx, cy), delta);
}

BeamKind OccupancyGrid::update(const RangeBeam& b, const ConeBeamModel& m) {
  const BeamKind kind = classify_beam(b, m);
  if (kind == BeamKind::kIgnored) return kind;
  const bool hit = kind == BeamKind::kHit;
  const double free_end_m = hit ? b.range_m - 0.5 * m.hit_band_m : m.no_return_free_fraction * m.max_range_m;
  const double outer_m = hit ? b.range_m + 0.5 * m.hit_band_m : free_end_m;
  if (outer_m <= 0) return kind;

  const double half = (hit ? 1.0 : m.no_return_core_fraction) * 0.5 * m.field_of_view_rad;  // the marked sector
  const double c = std::cos(b.sensor_yaw_rad), s = std::sin(b.sensor_yaw_rad);
  const double tan_half = std::tan(half);
  const double sigma = m.axis_sigma_fraction * 0.5 * m.field_of_view_rad;
  const double inv_two_sigma2 = 1.0 / (2.0 * sigma * sigma);

  // Bounding box of the sector: the apex, the arc's ends and middle, and the arc's extreme points where
  // it crosses a cardinal direction.
  double min_x = b.sensor_x_m, max_x = b.sensor_x_m, min_y = b.sensor_y_m, max_y = b.sensor_y_m;
  auto extend = [&](double angle) {
    const double x = b.sensor_x_m + outer_m * std::cos(angle), y = b.sensor_y_m + outer_m * std::sin(angle);
    min_x = std::min(min_x, x); max_x = std::max(max_x, x);
    min_y = std::min(min_y, y); max_y = std::max(max_y, y);
  };
  extend(b.sensor_yaw_rad - half);
  extend(b.sensor_yaw_rad + half);
  extend(b.sensor_yaw_rad);
  for (int k = -4; k <= 4; ++k) {
    const double cardinal = k * 0.5 * kPi;
    const double off = std::remainder(cardinal - b.sensor_yaw_rad, 2.0 * kPi);
    if (std::fabs(off) <= half) extend(cardinal);
  }
  const GridGeometry& g = geometry_;
  const CellXY lo = g.cell_at(min_x, min_y), hi = g.cell_at(max_x, max_y);
  const int x0 = std::max(lo.cx, 0), y0 = std::max(lo.cy, 0);
  const int x1 = std::min(hi.cx, g.width_cells - 1), y1 = std::min(hi.cy, g.height_cells - 1);

  // The cell of the axis point at range r gets the full hit, and only that.
  long axis_index = -1;
  if (hit) {
    CellXY a;
    if (g.cell_of(b.sensor_x_m + b.range_m * c, b.sensor_y_m + b.range_m * s, a)) axis_index = long(g.index(a.cx, a.cy));
  }

  for (int cy = y0; cy <= y1; ++cy) {
    const double dy = g.origin_y_m + (cy + 0.5) * g.resolution_m - b.sensor_y_m;
    for (int cx = x0; cx <= x1; ++cx) {
      const double dx = g.origin_x_m + (cx + 0.5) * g.resolution_m - b.sensor_x_m;
      const double along = dx * c + dy * s;
      if (along <= 0) continue;
      const double across = -dx * s + dy * c;
      if (std::fabs(across) > along * tan_half) continue;
      const double d = std::sqrt(along * along + across * across);
      if (d > outer_m) continue;
      const std::size_t i = g.index(cx, cy);
      if (long(i) == axis_index) continue;
      const double phi = std::atan(across / along);
      const double w = std::exp(-phi * phi * inv_two_sigma2);
      if (d < free_end_m) {
        // A no-return does not clear a surface the map holds: a wall seen at a glancing angle returns too little
        // light (docs/sensors.md: a wall at 75° incidence is seen to 1.25 m only), so it says nothing about it.
        if (!hit && log_odds_[i] >= occupied_log_odds_) continue;
        add_clamped(i, w * params_.log_odds_free);
      } else if (hit) {
        add_clamped(i, w * params_.log_odds_hit);
      }
    }
  }
  if (axis_index >= 0) add_clamped(std::size_t(axis_index), params_.log_odds_hit);
  return kind;
}

void OccupancyGrid::update(const std::vector<RangeBeam>& beams, const ConeBeamModel& model) {
  for (const RangeBeam& b : beams) update(b, model);
}

}  // namespace nav
