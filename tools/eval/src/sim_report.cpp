// Report sections of the simulated-world protocol. See sim_report.hpp.
#include "sim_report.hpp"

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace marvel::eval {
namespace {

constexpr double kModel = 0.5;
constexpr double kData = 0.8;

std::string pct(double fraction) { return fixed(100.0 * fraction, 1) + " %"; }
std::string pass(bool ok) { return ok ? "pass" : "FAIL"; }

/// The thesis' false-negative percentages of Fig. 8-2 that its text gives (8.2).
const std::vector<std::pair<double, double>> kThesisFnPct = {
    {1, 27.0}, {2, 23.0}, {5, 10.0}, {9, 11.0}};
const std::vector<std::pair<double, double>> kThesisFnCount = {{1, 9.0}, {2, 7.0}};

Series per_model_series(const std::vector<TrialCounts>& counts, const std::string& name, int what) {
  Series s;
  s.name = name;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    const auto& c = counts[k];
    double y = 0.0;
    switch (what) {
      case 0: y = c.false_negatives; break;
      case 1: y = 100.0 * c.fn_rate_same(); break;
      case 2: y = 100.0 * c.fn_rate_all(); break;
      default: y = c.false_positives; break;
    }
    if (what == 1 && c.same_room == 0) continue;
    s.points.emplace_back(static_cast<double>(k + 1), y);
  }
  return s;
}

Series thesis_series(const std::vector<std::pair<double, double>>& points) {
  Series s;
  s.name = "thesis (values given in 8.2)";
  s.points = points;
  s.colour = "#888888";
  s.dashed = true;
  return s;
}

std::vector<PicturePoint> model_points(const std::vector<core::model::ModelPoint>& model) {
  std::vector<PicturePoint> out;
  out.reserve(model.size());
  for (const auto& m : model) out.push_back({m.x_ft, m.y_ft, m.weight});
  return out;
}

std::vector<PicturePoint> footprint_points(const std::vector<core::features::DataPoint>& poly) {
  std::vector<PicturePoint> out;
  for (const auto& p : poly) out.push_back({p.x_ft, p.y_ft, 1.0});
  return out;
}

/// A model with a data set overlaid by the trial's estimated pose (Figs. 5-6, 6-3).
std::string overlay(const SimProtocolResult& r, const SimGridRun& run, const Trial& t,
                    const std::string& title) {
  const auto& rm = run.rooms[t.model_room];
  Picture p;
  p.title = title;
  p.grid_size_ft = run.grid_size_ft;
  p.model = model_points(rm.models[static_cast<std::size_t>(t.model_number - 1)]);
  for (const auto& d : run.data[t.data_visit]) {
    const auto q = core::recognition::apply(t.robot_pose, {d.x_ft, d.y_ft});
    p.data.push_back({q.x_ft, q.y_ft, 1.0});
  }
  p.has_robot = t.has_transform;
  p.robot_x_ft = t.robot_pose.x_ft;
  p.robot_y_ft = t.robot_pose.y_ft;
  p.robot_heading_rad = t.robot_pose.theta_rad;
  (void)r;
  return svg_picture(p, 320);
}

std::string trial_caption(const SimProtocolResult& r, const SimGridRun& run, const Trial& t) {
  const auto& v = r.visits[t.data_visit];
  std::string s = "Room " + run.rooms[t.model_room].room + " Model " +
                  std::to_string(t.model_number) + " vs Room " + v.room + " data set " +
                  std::to_string(v.visit) + ": model " + pct(t.model_fraction) + ", data " +
                  pct(t.data_fraction) + (t.recognised ? ", recognised" : ", not recognised");
  if (t.same_room && t.has_transform) {
    s += "; pose error " + fixed(t.position_error_ft, 2) + " ft, " + fixed(t.heading_error_deg, 1) +
         " deg";
  }
  return s;
}

void summary_section(HtmlReport& report, const SimProtocolResult& r) {
  const SimSummary& s = r.summary;
  report.heading("Summary: the bars", 3);
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"No false positive in the " + std::to_string(s.trials) + " trials",
                  std::to_string(s.false_positives) + " false positives", "0 in 1059",
                  pass(s.bar_no_false_positive)});
  rows.push_back({"False negatives, Model 1 trials <= 14 %", pct(s.fn_rate_model1),
                  "27 % (9 of 33)", pass(s.bar_fn_model1)});
  rows.push_back(
      {"False negatives, every model number from 5 on <= 5 %",
       "worst " + pct(s.max_fn_rate_from_model5) + ", pooled " + pct(s.fn_rate_from_model5),
       "10 % at Model 5, below 10 % after except 11 % at Model 9", pass(s.bar_fn_from_model5)});
  rows.push_back({"Localisation median within 0.5 ft and 3 deg",
                  fixed(s.localisation.median_ft, 2) + " ft, " +
                      fixed(s.localisation.median_deg, 1) + " deg (" +
                      std::to_string(s.localisation.accepted) + " accepted)",
                  "not given", pass(s.bar_localisation_median)});
  rows.push_back({"Every accepted trial within 1 ft and 10 deg",
                  "max " + fixed(s.localisation.max_ft, 2) + " ft, " +
                      fixed(s.localisation.max_deg, 1) + " deg",
                  "within 1 ft and 10 deg", pass(s.bar_localisation_max)});
  rows.push_back({"Lowest model threshold without false positive (data 80 %)",
                  std::to_string(s.lowest_model_threshold_pct) + " %", "37 %", "-"});
  rows.push_back({"Lowest data threshold without false positive (model 50 %)",
                  std::to_string(s.lowest_data_threshold_pct) + " %", "69 %", "-"});
  rows.push_back({"Model updates that used the true transform (recognition failed)",
                  std::to_string(s.truth_fallbacks), "-", "-"});
  rows.push_back({"Run time (data sets / everything)",
                  fixed(s.seconds_data_sets, 1) + " s / " + fixed(s.seconds_total, 1) + " s",
                  "84 s per recognition trial (Symbolics 3600)", "-"});
  report.table({"Bar", "Ours (" + fixed(s.grid_size_ft, 1) + " ft grid)", "Thesis", "Result"}, rows,
               kSimSummaryTableId);
}

void recognition_section(HtmlReport& report, const SimGridRun& run) {
  report.heading("Recognition performance per model number (8.2)", 3);
  const auto per = counts_per_model(run.trials, kModel, kData);
  std::vector<std::vector<std::string>> rows;
  for (std::size_t k = 0; k < per.size(); ++k) {
    const auto& c = per[k];
    rows.push_back({std::to_string(k + 1), std::to_string(c.trials), std::to_string(c.same_room),
                    std::to_string(c.false_negatives), pct(c.fn_rate_same()), pct(c.fn_rate_all()),
                    std::to_string(c.false_positives)});
  }
  report.table(
      {"Model", "Trials", "Same room", "False neg.", "FN of same room", "FN of all", "False pos."},
      rows, "sim-per-model");
  ChartAxes axes{"model number", "false negatives", 1, 11, 0, 0};
  const std::string f1 =
      svg_line_chart("Fig. 8-1: false negatives", axes,
                     {per_model_series(per, "ours", 0), thesis_series(kThesisFnCount)});
  axes.y_label = "% of same-room trials";
  const std::string f2 =
      svg_line_chart("Fig. 8-2: false-negative rate (same room)", axes,
                     {per_model_series(per, "ours", 1), thesis_series(kThesisFnPct)});
  axes.y_label = "% of all trials";
  const std::string f7 = svg_line_chart("Fig. 8-7: false-negative rate (all trials)", axes,
                                        {per_model_series(per, "ours", 2)});
  report.figures({{f1, "Fig. 8-1: false negatives per model number (thesis: 9, 7, ...)."},
                  {f2, "Fig. 8-2: per cent of the same-room trials."},
                  {f7, "Fig. 8-7: per cent of all trials (thesis: 2-3 %)."}});

  report.heading("Threshold sweeps (Figs. 8-3 to 8-6)", 3);
  std::vector<Series> m_pct, m_num, d_pct, d_num;
  std::vector<std::vector<std::string>> sweep_rows;
  for (const double m : {0.4, 0.5, 0.6}) {
    const auto c = counts_per_model(run.trials, m, kData);
    m_pct.push_back(per_model_series(c, "model " + pct(m), 1));
    m_num.push_back(per_model_series(c, "model " + pct(m), 0));
    const auto all = count_trials(run.trials, m, kData);
    sweep_rows.push_back({"model " + pct(m) + ", data 80 %", std::to_string(all.false_negatives),
                          pct(all.fn_rate_same()), std::to_string(all.false_positives)});
  }
  for (const double d : {0.7, 0.8, 0.9}) {
    const auto c = counts_per_model(run.trials, kModel, d);
    d_pct.push_back(per_model_series(c, "data " + pct(d), 1));
    d_num.push_back(per_model_series(c, "data " + pct(d), 0));
    const auto all = count_trials(run.trials, kModel, d);
    sweep_rows.push_back({"model 50 %, data " + pct(d), std::to_string(all.false_negatives),
                          pct(all.fn_rate_same()), std::to_string(all.false_positives)});
  }
  report.table({"Thresholds", "False neg.", "FN of same room", "False pos."}, sweep_rows,
               "sim-sweeps");
  ChartAxes a{"model number", "% of same-room trials", 1, 11, 0, 0};
  ChartAxes n{"model number", "false negatives", 1, 11, 0, 0};
  report.figures({{svg_line_chart("Fig. 8-3: model threshold (data 80 %)", a, m_pct),
                   "Fig. 8-3: FN rate at model thresholds 40, 50, 60 %."},
                  {svg_line_chart("Fig. 8-4: data threshold (model 50 %)", a, d_pct),
                   "Fig. 8-4: FN rate at data thresholds 70, 80, 90 %."}});
  report.figures({{svg_line_chart("Fig. 8-5: model threshold (data 80 %)", n, m_num),
                   "Fig. 8-5: false negatives at model thresholds 40, 50, 60 %."},
                  {svg_line_chart("Fig. 8-6: data threshold (model 50 %)", n, d_num),
                   "Fig. 8-6: false negatives at data thresholds 70, 80, 90 %."}});
}

void localisation_section(HtmlReport& report, const SimGridRun& run) {
  report.heading("Localisation (8.3)", 3);
  const auto per = counts_per_model(run.trials, kModel, kData);
  std::vector<std::vector<std::string>> rows;
  Series med_ft{"median ft", {}, "", false}, max_ft{"max ft", {}, "", true};
  Series med_deg{"median deg", {}, "", false}, max_deg{"max deg", {}, "", true};
  for (std::size_t k = 1; k <= per.size(); ++k) {
    std::vector<Trial> of_k;
    for (const auto& t : run.trials) {
      if (t.model_number == static_cast<int>(k)) of_k.push_back(t);
    }
    const auto s = localisation_stats(of_k, kModel, kData);
    rows.push_back({std::to_string(k), std::to_string(s.accepted), fixed(s.median_ft, 2),
                    fixed(s.max_ft, 2), fixed(s.median_deg, 1), fixed(s.max_deg, 1)});
    if (s.accepted == 0) continue;
    const double x = static_cast<double>(k);
    med_ft.points.emplace_back(x, s.median_ft);
    max_ft.points.emplace_back(x, s.max_ft);
    med_deg.points.emplace_back(x, s.median_deg);
    max_deg.points.emplace_back(x, s.max_deg);
  }
  report.table({"Model", "Accepted same-room", "Median ft", "Max ft", "Median deg", "Max deg"},
               rows, "sim-localisation");
  report.figures(
      {{svg_line_chart("Position error", {"model number", "ft", 1, 11, 0, 0}, {med_ft, max_ft}),
        "Position error of accepted same-room trials (thesis: within 1 ft)."},
       {svg_line_chart("Heading error", {"model number", "deg", 1, 11, 0, 0}, {med_deg, max_deg}),
        "Heading error of accepted same-room trials (thesis: within 10 deg)."}});
}

void grid_section(HtmlReport& report, const SimProtocolResult& r) {
  report.heading("Effect of grid size (8.5)", 3);
  std::vector<std::vector<std::string>> rows;
  std::vector<Series> fn;
  for (const auto& g : r.grids) {
    const auto all = count_trials(g.trials, kModel, kData);
    const auto loc = localisation_stats(g.trials, kModel, kData);
    int fallbacks = 0;
    for (const auto& rm : g.rooms) fallbacks += static_cast<int>(rm.truth_fallbacks.size());
    rows.push_back({fixed(g.grid_size_ft, 1) + " ft", std::to_string(all.trials),
                    std::to_string(all.false_positives), std::to_string(all.false_negatives),
                    pct(all.fn_rate_same()), fixed(loc.median_ft, 2) + " / " + fixed(loc.max_ft, 2),
                    fixed(loc.median_deg, 1) + " / " + fixed(loc.max_deg, 1),
                    std::to_string(fallbacks), fixed(g.seconds, 1) + " s"});
    fn.push_back(per_model_series(counts_per_model(g.trials, kModel, kData),
                                  fixed(g.grid_size_ft, 1) + " ft", 1));
  }
  report.table({"Grid", "Trials", "False pos.", "False neg.", "FN of same room",
                "Position median / max ft", "Heading median / max deg", "Truth fallbacks", "Time"},
               rows, "sim-grid-sizes");
  report.paragraph(
      "Thesis 8.5: the 1/2 ft grid had roughly the same false-negative rate as 1 ft; at 2 ft "
      "the false-negative rate rose to about 30 % and localisation to about 2 ft and 20 deg; "
      "the 3 ft grid was unusable.");
  report.figures({{svg_line_chart("FN rate per grid size",
                                  {"model number", "% of same-room trials", 1, 11, 0, 0}, fn),
                   "False-negative rate per model number at each grid size."}});
}

void crate_section(HtmlReport& report, const SimProtocolResult& r) {
  report.heading("Room 914's crate: build-up and fade-out (8.6)", 3);
  const CrateStudy& c = r.crate;
  if (!c.available) {
    report.paragraph("Not available: " + c.note);
    return;
  }
  report.paragraph("The crate appears at visit " + std::to_string(c.appears_at_visit) +
                   " and is moved at visit " + std::to_string(c.moved_at_visit) + "; " + c.note +
                   ". Its footprints are brought into the model frame by the true poses.");
  Series ow{"old position: summed weight", {}, "", false};
  Series nw{"new position: summed weight", {}, "", false};
  Series op{"old position: points", {}, "", true};
  Series np{"new position: points", {}, "", true};
  for (std::size_t k = 0; k < c.old_weight.size(); ++k) {
    const double x = static_cast<double>(k + 1);
    ow.points.emplace_back(x, c.old_weight[k]);
    nw.points.emplace_back(x, c.new_weight[k]);
    op.points.emplace_back(x, c.old_points[k]);
    np.points.emplace_back(x, c.new_points[k]);
  }
  report.figures({{svg_line_chart("Crate model weight",
                                  {"model number", "weight / points", 1,
                                   static_cast<double>(c.old_weight.size()), 0, 0},
                                  {ow, nw, op, np}),
                   "Summed weight and number of model points in the crate's footprints."}});
  const SimGridRun& run = r.grids.front();
  const auto room = std::find_if(run.rooms.begin(), run.rooms.end(),
                                 [](const RoomModels& m) { return m.room == "914"; });
  if (room == run.rooms.end()) return;
  std::vector<std::pair<std::string, std::string>> pics;
  for (std::size_t k = 0; k < room->models.size(); ++k) {
    Picture p;
    p.title = "914 Model " + std::to_string(k + 1);
    p.grid_size_ft = run.grid_size_ft;
    p.model = model_points(room->models[k]);
    p.data = footprint_points(static_cast<int>(k + 1) >= c.moved_at_visit ? c.new_footprint
                                                                          : c.old_footprint);
    pics.emplace_back(svg_picture(p, 200), p.title);
    if (pics.size() == 4 || k + 1 == room->models.size()) {
      report.figures(pics);
      pics.clear();
    }
  }
  report.paragraph("Circles: the corners of the crate's footprint (old position before visit " +
                   std::to_string(c.moved_at_visit) + ", new from it on).");
}

void update_section(HtmlReport& report, const SimProtocolResult& r) {
  report.heading("Variations of the model update (8.7, App. G-H): Room 914 Model 12", 3);
  if (r.update_variants.empty()) {
    report.paragraph("Not available: no Room 914 in the tour.");
    return;
  }
  const double grid = r.grids.front().grid_size_ft;
  for (const auto fn :
       {core::model::WeightFunction::linear, core::model::WeightFunction::exponential}) {
    report.paragraph(fn == core::model::WeightFunction::linear
                         ? "Linear weight function (Eq. 7.1, App. G); rows: hysteresis, "
                           "columns: rise time."
                         : "Exponential weight function (Eq. 7.2, App. H); rows: hysteresis, "
                           "columns: rise time.");
    std::uint32_t row_h = 0;
    std::vector<std::pair<std::string, std::string>> row;
    for (const auto& v : r.update_variants) {
      if (v.params.weight_function != fn) continue;
      if (!row.empty() && v.params.hysteresis != row_h) {
        report.figures(row);
        row.clear();
      }
      row_h = v.params.hysteresis;
      Picture p;
      p.title =
          "tr " + std::to_string(v.params.rise_time) + " h " + std::to_string(v.params.hysteresis);
      p.grid_size_ft = grid;
      p.model = model_points(v.final_model);
      row.emplace_back(svg_picture(p, 110),
                       p.title + " (" + std::to_string(v.final_model.size()) + " pts)");
    }
    if (!row.empty()) report.figures(row);
  }
}

void overlay_section(HtmlReport& report, const SimProtocolResult& r) {
  report.heading("Model and data overlays (Figs. 5-6, 6-3)", 3);
  const SimGridRun& run = r.grids.front();
  std::optional<Trial> good, bad;
  for (const auto& t : run.trials) {
    if (!good && t.same_room && t.recognised && t.model_number >= 4) good = t;
    if (t.same_room && !t.recognised && t.has_transform && !bad) bad = t;
  }
  if (!bad) {  // no false negative: the different-room trial closest to passing
    for (const auto& t : run.trials) {
      if (t.same_room || !t.has_transform) continue;
      if (!bad || t.model_fraction > bad->model_fraction) bad = t;
    }
  }
  std::vector<std::pair<std::string, std::string>> figs;
  if (good) figs.emplace_back(overlay(r, run, *good, "recognised"), trial_caption(r, run, *good));
  if (bad) figs.emplace_back(overlay(r, run, *bad, "rejected"), trial_caption(r, run, *bad));
  if (figs.empty()) {
    report.paragraph("No trial with a transform.");
    return;
  }
  report.figures(figs);
  report.paragraph(
      "Squares: model points shaded by weight; circles: the data set placed by the best "
      "transform; arrow: the robot's estimated pose.");
}

}  // namespace

void add_sim_protocol_sections(HtmlReport& report, const SimProtocolResult& result) {
  report.heading("Thesis protocol on the simulated world (Ch. 8)");
  if (result.grids.empty()) {
    report.paragraph("No trials were run.");
    return;
  }
  report.paragraph(
      "The rendered tour's " + std::to_string(result.visits.size()) +
      " visits are turned into data sets (stereo matching, vertical edges, floor grid, with "
      "each view's reported angle as its heading; one point per occupied square, " +
      std::string(result.point_position == core::pipeline::PointPosition::feature_mean
                      ? "at the mean position of the edges in it"
                      : "at the square's centre") +
      (result.max_position_uncertainty_ft > 0.0
           ? "; edges whose position is uncertain over more than " +
                 fixed(result.max_position_uncertainty_ft, 0) + " ft left out"
           : std::string("; every edge kept")) +
      "). Refinement stops: delta_1 = " + fixed(result.recognition.variance_small_squares2, 3) +
      ", delta_2 = " + fixed(result.recognition.variance_change_squares2, 3) +
      " squared squares (thesis: 1 and 0.1); transform and recognition tests at " +
      fixed(result.recognition.recognition_radius_squares, 2) +
      " squares (thesis: 1, the smallest search radius). For Rooms 913, 914 and 915 Model 1 is the "
      "first data set and Model k the update of Model k-1 with data set k, brought into the "
      "model frame by recognising it against Model k-1; when that recognition fails the true "
      "transform from the manifests' ground truth is used instead (counted below), so the "
      "model sequence is the thesis' one (its data sets were all of known rooms). 9PR has one "
      "model. Every model is tested against every data set not used to build it: Models 1-11 "
      "of each room and 9PR's model, " +
      std::to_string(result.summary.trials) +
      " trials. Thresholds: model 50 %, data 80 % (6.1); the sweeps re-apply the test to the "
      "kept fractions of the best transforms. Pose errors compare the recognised robot pose "
      "with the true pose of the data set's frame in the frame of the model's first visit.");
  summary_section(report, result);
  recognition_section(report, result.grids.front());
  localisation_section(report, result.grids.front());
  grid_section(report, result);
  crate_section(report, result);
  update_section(report, result);
  overlay_section(report, result);
}

}  // namespace marvel::eval
