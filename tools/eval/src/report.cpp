// The evaluation report (see report.hpp).
#include "report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

namespace marvel::eval {

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

namespace {

constexpr std::array<const char*, 8> kPalette{"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                              "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

/// A "nice" tick step for a span.
double tick_step(double span) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (raw <= m * mag) return m * mag;
  }
  return 10.0 * mag;
}

std::string tick_label(double v, double step) {
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
  return fixed(v, decimals);
}

}  // namespace

std::string svg_line_chart(const std::string& title, const ChartAxes& axes,
                           const std::vector<Series>& series, int width, int height) {
  double x_lo = axes.x_lo, x_hi = axes.x_hi, y_lo = axes.y_lo, y_hi = axes.y_hi;
  if (!(x_lo < x_hi) || !(y_lo < y_hi)) {
    double xl = std::numeric_limits<double>::max(), xh = -xl, yl = xl, yh = -xl;
    for (const auto& s : series) {
      for (const auto& [x, y] : s.points) {
        if (!std::isfinite(x) || !std::isfinite(y)) continue;
        xl = std::min(xl, x), xh = std::max(xh, x), yl = std::min(yl, y), yh = std::max(yh, y);
      }
    }
    if (xl > xh) xl = 0.0, xh = 1.0, yl = 0.0, yh = 1.0;
    if (!(x_lo < x_hi)) x_lo = xl, x_hi = xh > xl ? xh : xl + 1.0;
    if (!(y_lo < y_hi)) y_lo = std::min(0.0, yl), y_hi = yh > y_lo ? yh * 1.05 : y_lo + 1.0;
  }
  const double left = 56, right = 150, top = 28, bottom = 44;
  const double pw = width - left - right, ph = height - top - bottom;
  auto X = [&](double x) { return left + (x - x_lo) / (x_hi - x_lo) * pw; };
  auto Y = [&](double y) { return top + ph - (y - y_lo) / (y_hi - y_lo) * ph; };
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width) +
                  "\" height=\"" + std::to_string(height) + "\" viewBox=\"0 0 " +
                  std::to_string(width) + " " + std::to_string(height) +
                  "\" font-family=\"sans-serif\" font-size=\"11\">";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>";
  s += "<text x=\"" + fixed(left + pw / 2, 1) +
       "\" y=\"16\" text-anchor=\"middle\" font-size=\"13\">" + html_escape(title) + "</text>";
  // Grid and ticks.
  const double xs = tick_step(x_hi - x_lo), ys = tick_step(y_hi - y_lo);
  for (double x = std::ceil(x_lo / xs) * xs; x <= x_hi + 1e-9; x += xs) {
    s += "<line x1=\"" + fixed(X(x), 1) + "\" y1=\"" + fixed(top, 1) + "\" x2=\"" + fixed(X(x), 1) +
         "\" y2=\"" + fixed(top + ph, 1) + "\" stroke=\"#eee\"/>";
    s += "<text x=\"" + fixed(X(x), 1) + "\" y=\"" + fixed(top + ph + 14, 1) +
         "\" text-anchor=\"middle\">" + tick_label(x, xs) + "</text>";
  }
  for (double y = std::ceil(y_lo / ys) * ys; y <= y_hi + 1e-9; y += ys) {
    s += "<line x1=\"" + fixed(left, 1) + "\" y1=\"" + fixed(Y(y), 1) + "\" x2=\"" +
         fixed(left + pw, 1) + "\" y2=\"" + fixed(Y(y), 1) + "\" stroke=\"#eee\"/>";
    s += "<text x=\"" + fixed(left - 5, 1) + "\" y=\"" + fixed(Y(y) + 4, 1) +
         "\" text-anchor=\"end\">" + tick_label(y, ys) + "</text>";
  }
  s += "<rect x=\"" + fixed(left, 1) + "\" y=\"" + fixed(top, 1) + "\" width=\"" + fixed(pw, 1) +
       "\" height=\"" + fixed(ph, 1) + "\" fill=\"none\" stroke=\"#333\"/>";
  s += "<text x=\"" + fixed(left + pw / 2, 1) + "\" y=\"" + std::to_string(height - 8) +
       "\" text-anchor=\"middle\">" + html_escape(axes.x_label) + "</text>";
  s += "<text transform=\"translate(14," + fixed(top + ph / 2, 1) +
       ") rotate(-90)\" text-anchor=\"middle\">" + html_escape(axes.y_label) + "</text>";
  for (std::size_t i = 0; i < series.size(); ++i) {
    const Series& se = series[i];
    const std::string colour = se.colour.empty() ? kPalette[i % kPalette.size()] : se.colour;
    std::string path;
    for (const auto& [x, y] : se.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      path += (path.empty() ? "M" : " L") + fixed(X(x), 1) + "," + fixed(Y(y), 1);
    }
    if (!path.empty()) {
      s += "<path d=\"" + path + "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.6\"" +
           (se.dashed ? " stroke-dasharray=\"5,3\"" : "") + "/>";
    }
    for (const auto& [x, y] : se.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      s += "<circle cx=\"" + fixed(X(x), 1) + "\" cy=\"" + fixed(Y(y), 1) + "\" r=\"2.5\" fill=\"" +
           colour + "\"/>";
    }
    const double ly = top + 10 + 16.0 * static_cast<double>(i);
    s += "<line x1=\"" + fixed(left + pw + 10, 1) + "\" y1=\"" + fixed(ly, 1) + "\" x2=\"" +
         fixed(left + pw + 28, 1) + "\" y2=\"" + fixed(ly, 1) + "\" stroke=\"" + colour +
         "\" stroke-width=\"2\"" + (se.dashed ? " stroke-dasharray=\"5,3\"" : "") + "/>";
    s += "<text x=\"" + fixed(left + pw + 32, 1) + "\" y=\"" + fixed(ly + 4, 1) + "\">" +
         html_escape(se.name) + "</text>";
  }
  return s + "</svg>";
}

std::string svg_picture(const Picture& p, int size_px) {
  double lo_x = -5, hi_x = 5, lo_y = -5, hi_y = 5;
  auto grow = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x), lo_y = std::min(lo_y, y),
    hi_y = std::max(hi_y, y);
  };
  for (const auto& q : p.model) grow(q.x_ft, q.y_ft);
  for (const auto& q : p.data) grow(q.x_ft, q.y_ft);
  if (p.has_robot) grow(p.robot_x_ft, p.robot_y_ft);
  const double g = p.grid_size_ft > 0 ? p.grid_size_ft : 1.0;
  lo_x -= g, hi_x += g, lo_y -= g, hi_y += g;
  const double span = std::max(hi_x - lo_x, hi_y - lo_y);
  const double cx = (lo_x + hi_x) / 2, cy = (lo_y + hi_y) / 2;
  const double top = 20;
  const double scale = (size_px - 8) / span;
  auto X = [&](double x) { return 4 + (x - (cx - span / 2)) * scale; };
  auto Y = [&](double y) { return top + (cy + span / 2 - y) * scale; };
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(size_px) +
                  "\" height=\"" + std::to_string(size_px + 20) +
                  "\" font-family=\"sans-serif\" font-size=\"11\">";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"white\" stroke=\"#ccc\"/>";
  s += "<text x=\"4\" y=\"13\">" + html_escape(p.title) + "</text>";
  const double side = g * scale;
  for (const auto& q : p.model) {
    const double w = std::clamp(q.weight, 0.0, 1.0);
    const int shade = static_cast<int>(std::lround(235.0 - 235.0 * w));
    s += "<rect x=\"" + fixed(X(q.x_ft - g / 2), 1) + "\" y=\"" + fixed(Y(q.y_ft + g / 2), 1) +
         "\" width=\"" + fixed(side, 1) + "\" height=\"" + fixed(side, 1) + "\" fill=\"rgb(" +
         std::to_string(shade) + "," + std::to_string(shade) + "," + std::to_string(shade) +
         ")\"/>";
  }
  for (const auto& q : p.data) {
    s += "<circle cx=\"" + fixed(X(q.x_ft), 1) + "\" cy=\"" + fixed(Y(q.y_ft), 1) + "\" r=\"" +
         fixed(std::max(1.5, side * 0.3), 1) + "\" fill=\"none\" stroke=\"#d62728\"/>";
  }
  if (p.has_robot) {
    const double hx = -std::sin(p.robot_heading_rad), hy = std::cos(p.robot_heading_rad);
    const double len = 2.0;
    s += "<line x1=\"" + fixed(X(p.robot_x_ft), 1) + "\" y1=\"" + fixed(Y(p.robot_y_ft), 1) +
         "\" x2=\"" + fixed(X(p.robot_x_ft + hx * len), 1) + "\" y2=\"" +
         fixed(Y(p.robot_y_ft + hy * len), 1) + "\" stroke=\"#1f77b4\" stroke-width=\"2\"/>";
    s += "<circle cx=\"" + fixed(X(p.robot_x_ft), 1) + "\" cy=\"" + fixed(Y(p.robot_y_ft), 1) +
         "\" r=\"4\" fill=\"#1f77b4\"/>";
  }
  return s + "</svg>";
}

HtmlReport::HtmlReport(std::string title) : title_(std::move(title)) {}

void HtmlReport::heading(const std::string& text, int level) {
  const std::string l = std::to_string(std::clamp(level, 1, 4));
  body_ += "<h" + l + ">" + html_escape(text) + "</h" + l + ">\n";
}
void HtmlReport::paragraph(const std::string& text) {
  body_ += "<p>" + html_escape(text) + "</p>\n";
}
void HtmlReport::raw(const std::string& html) { body_ += html + "\n"; }

void HtmlReport::table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows, const std::string& id,
                       const std::vector<std::string>& row_classes) {
  body_ += id.empty() ? "<table>" : "<table id=\"" + html_escape(id) + "\">";
  body_ += "<tr>";
  for (const auto& h : header) body_ += "<th>" + html_escape(h) + "</th>";
  body_ += "</tr>";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const bool classed = i < row_classes.size() && !row_classes[i].empty();
    body_ += classed ? "<tr class=\"" + html_escape(row_classes[i]) + "\">" : "<tr>";
    for (const auto& c : r) body_ += "<td>" + html_escape(c) + "</td>";
    body_ += "</tr>";
  }
  body_ += "</table>\n";
}

void HtmlReport::figures(const std::vector<std::pair<std::string, std::string>>& items) {
  body_ += "<div class=\"figs\">";
  for (const auto& [svg, caption] : items) {
    body_ += "<figure>" + svg + "<figcaption>" + html_escape(caption) + "</figcaption></figure>";
  }
  body_ += "</div>\n";
}

std::string HtmlReport::html() const {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
         html_escape(title_) +
         "</title><style>body{font-family:sans-serif;max-width:1180px;margin:1em auto;padding:0 "
         "1em;color:#222}table{border-collapse:collapse;margin:.5em 0;font-size:14px}td,th{border:"
         "1px solid #bbb;padding:2px 8px;text-align:right}th{background:#f0f0f0}td:first-child{"
         "text-align:left}.figs{display:flex;flex-wrap:wrap;gap:8px}figure{margin:4px}figcaption{"
         "font-size:12px;max-width:520px}.pass,tr.met td:last-child{color:#080;font-weight:bold}"
         ".fail,tr.not-met td:last-child{color:#b00;font-weight:bold}#goals-summary "
         "td,#goals-summary th{"
         "text-align:left;white-space:pre-line;vertical-align:top}#goals-summary "
         "td:nth-child(n+2){white-space:pre}#laser-summary td,#laser-details "
         "td{white-space:nowrap}</style></head>"
         "<body>\n<h1>" +
         html_escape(title_) + "</h1>\n" + body_ + "</body></html>\n";
}

bool HtmlReport::write(const std::string& path) const {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    const std::string page = html();
    out.write(page.data(), static_cast<std::streamsize>(page.size()));
    if (!out) return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  return !ec;
}

}  // namespace marvel::eval
