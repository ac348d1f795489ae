// The evaluation report: a self-contained HTML page with inline SVG plots and model pictures.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace marvel::eval {

/// Escapes &, <, >, " and ' for HTML text and attributes.
[[nodiscard]] std::string html_escape(const std::string& text);

/// One line of a chart: (x, y) points in order.
struct Series {
  std::string name;
  std::vector<std::pair<double, double>> points;
  std::string colour;  ///< CSS colour; empty picks one from a fixed palette.
  bool dashed = false;
};

/// Axis ranges; a range with lo >= hi is taken from the data.
struct ChartAxes {
  std::string x_label;
  std::string y_label;
  double x_lo = 0.0, x_hi = 0.0;
  double y_lo = 0.0, y_hi = 0.0;
};

/// A line chart with markers, axes, ticks and a legend (inline SVG).
[[nodiscard]] std::string svg_line_chart(const std::string& title, const ChartAxes& axes,
                                         const std::vector<Series>& series, int width = 520,
                                         int height = 300);

/// A weighted point of a picture (feet).
struct PicturePoint {
  double x_ft = 0.0;
  double y_ft = 0.0;
  double weight = 1.0;
};

/// A top view of a model (squares shaded by weight, as in the thesis' Appendices C-H), with an
/// optional overlay of data points (circles, as in Figs. 5-6 and 6-3) and the robot's pose in
/// the model frame (an arrow: x right, y forward, heading counter-clockwise from +y).
struct Picture {
  std::string title;
  double grid_size_ft = 1.0;
  std::vector<PicturePoint> model;
  std::vector<PicturePoint> data;
  bool has_robot = false;
  double robot_x_ft = 0.0, robot_y_ft = 0.0, robot_heading_rad = 0.0;
};
[[nodiscard]] std::string svg_picture(const Picture& picture, int size_px = 260);

/// A page built section by section and written in one go.
class HtmlReport {
 public:
  explicit HtmlReport(std::string title);
  void heading(const std::string& text, int level = 2);
  void paragraph(const std::string& text);  ///< Escaped.
  void raw(const std::string& html);        ///< Not escaped (SVG, lists built by the caller).
  /// A table; cells are escaped. `id` (optional) lets tests and screenshots find it;
  /// `row_classes` (optional, one per row, empty for none) are CSS classes of the rows: "met" and
  /// "not-met" colour the last cell green or red.
  void table(const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows, const std::string& id = {},
             const std::vector<std::string>& row_classes = {});
  /// Figures side by side, each with a caption.
  void figures(const std::vector<std::pair<std::string, std::string>>& svg_and_caption);
  [[nodiscard]] std::string html() const;
  /// Writes the page to `path` (replacing it via a temporary file). False on I/O failure.
  [[nodiscard]] bool write(const std::string& path) const;

 private:
  std::string title_;
  std::string body_;
};

/// "12.3" style fixed formatting.
[[nodiscard]] std::string fixed(double v, int decimals);

}  // namespace marvel::eval
