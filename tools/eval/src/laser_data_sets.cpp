// MARVEL data sets from laser logs (see laser_data_sets.hpp).
#include "laser_data_sets.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>

namespace marvel::eval {

namespace {

constexpr double kFtPerM = 1.0 / 0.3048;

}  // namespace

core::Transform2 marvel_frame_in_world(const WorldPose& frame) noexcept {
  return {frame.x_m * kFtPerM, frame.y_m * kFtPerM, frame.theta_rad - std::numbers::pi / 2};
}

core::features::DataPoint world_to_marvel(const WorldPose& frame, double x_m, double y_m) noexcept {
  const core::Point2 p =
      core::apply(core::inverse(marvel_frame_in_world(frame)), {x_m * kFtPerM, y_m * kFtPerM});
  return {.x_ft = p.x_ft, .y_ft = p.y_ft, .weight = 1.0};
}

core::Transform2 true_transform(const WorldPose& data, const WorldPose& model) noexcept {
  core::Transform2 t =
      core::compose(core::inverse(marvel_frame_in_world(model)), marvel_frame_in_world(data));
  t.theta_rad = core::wrap_angle(t.theta_rad);
  return t;
}

std::vector<LaserDataSet> make_laser_data_sets(const std::vector<LaserScan>& scans,
                                               const LaserDataSetParams& p) {
  std::vector<LaserDataSet> out;
  if (scans.empty() || !(p.grid_size_ft > 0.0)) return out;
  // Path length at each scan.
  std::vector<double> s(scans.size(), 0.0);
  for (std::size_t i = 1; i < scans.size(); ++i) {
    s[i] = s[i - 1] + std::hypot(scans[i].x_m - scans[i - 1].x_m, scans[i].y_m - scans[i - 1].y_m);
  }
  // Data-set poses: every spacing_m of path or turn_spacing_rad of heading change.
  std::vector<std::size_t> centres;
  centres.push_back(0);
  for (std::size_t i = 1; i < scans.size(); ++i) {
    const std::size_t last = centres.back();
    if (s[i] - s[last] >= p.spacing_m ||
        std::fabs(core::wrap_angle(scans[i].theta_rad - scans[last].theta_rad)) >=
            p.turn_spacing_rad) {
      centres.push_back(i);
    }
  }
  const double g = p.grid_size_ft;
  const std::uint32_t stride = std::max<std::uint32_t>(p.beam_stride, 1);
  for (std::size_t c : centres) {
    LaserDataSet d;
    d.index = static_cast<std::uint32_t>(out.size());
    d.centre_scan = c;
    d.pose = {scans[c].x_m, scans[c].y_m, scans[c].theta_rad};
    d.timestamp_s = scans[c].timestamp_s;
    std::size_t lo = c;
    while (lo > 0 && s[c] - s[lo - 1] <= p.window_m) --lo;
    std::size_t hi = c;
    while (hi + 1 < scans.size() && s[hi + 1] - s[c] <= p.window_m) ++hi;
    d.first_scan = lo;
    d.last_scan = hi;
    struct Hits {
      std::uint32_t n = 0;
      std::uint32_t scans = 0;
      std::size_t last_scan = static_cast<std::size_t>(-1);
      double sum_x = 0.0;
      double sum_y = 0.0;
    };
    std::map<std::pair<long, long>, Hits> hits;
    for (std::size_t k = lo; k <= hi; ++k) {
      const LaserScan& sc = scans[k];
      for (std::size_t b = 0; b < sc.ranges_m.size(); b += stride) {
        const double r = sc.ranges_m[b];
        if (!(r >= p.min_range_m) || !(r <= p.max_range_m)) continue;
        const double a =
            sc.theta_rad + sc.first_angle_rad + sc.angle_step_rad * static_cast<double>(b);
        const core::features::DataPoint q =
            world_to_marvel(d.pose, sc.x_m + r * std::cos(a), sc.y_m + r * std::sin(a));
        Hits& h = hits[{static_cast<long>(std::floor(q.x_ft / g)),
                        static_cast<long>(std::floor(q.y_ft / g))}];
        ++h.n;
        if (h.last_scan != k) {
          h.last_scan = k;
          ++h.scans;
        }
        h.sum_x += q.x_ft;
        h.sum_y += q.y_ft;
      }
    }
    std::vector<std::pair<std::pair<long, long>, Hits>> cells;
    for (const auto& [cell, h] : hits) {
      if (h.n >= p.min_hits && h.scans >= p.min_scans) cells.emplace_back(cell, h);
    }
    d.occupied = static_cast<std::uint32_t>(cells.size());
    std::stable_sort(cells.begin(), cells.end(),
                     [](const auto& a, const auto& b) { return a.second.n > b.second.n; });
    if (cells.size() > p.max_points) cells.resize(p.max_points);
    // (x, y) square order: deterministic output.
    std::sort(cells.begin(), cells.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [cell, h] : cells) {
      d.endpoints += h.n;
      const double n = static_cast<double>(h.n);
      d.points.push_back(
          {.x_ft = p.endpoint_mean ? h.sum_x / n : (static_cast<double>(cell.first) + 0.5) * g,
           .y_ft = p.endpoint_mean ? h.sum_y / n : (static_cast<double>(cell.second) + 0.5) * g,
           .weight = 1.0});
    }
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace marvel::eval
