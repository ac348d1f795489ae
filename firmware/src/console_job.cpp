// The console job (see console_job.hpp): the commands and the telemetry of a console session.
#include "console_job.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "console.hpp"
#include "devices.hpp"
#include "marvel/drivers/monotonic_clock.hpp"
#include "text.hpp"
#include "tour.hpp"

namespace marvel::firmware {

namespace {

constexpr std::size_t kMaxVisitsPerRun = 1000;
constexpr std::uint64_t kPollNs = 50'000'000;
constexpr std::uint64_t kNsPerS = 1'000'000'000;

/// A whole number in [lo, hi] from a console word.
std::optional<std::uint64_t> parse_count(std::string_view word, std::uint64_t lo,
                                         std::uint64_t hi) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc{} || end != word.data() + word.size() || v < lo || v > hi) {
    return std::nullopt;
  }
  return v;
}

double ms_of(std::uint64_t ns) { return static_cast<double>(ns) / 1e6; }

/// Where a session's visits come from: the recorded tour, or the board's own devices.
struct VisitSource {
  std::optional<TourPlayer> tour;
  std::unique_ptr<DeviceSet> devices;  ///< Live visits (and the CAN console's bus), or empty.
  std::optional<DeviceError> device_error;
  std::string tour_error;  ///< Why there is no tour (for a board without devices either).
  std::size_t live_visits = 0;
};

/// The session's state shared by the commands.
struct Session {
  const boards::BoardConfig& board;
  MissionContext& ctx;
  VisitSource& source;
  Console* console = nullptr;
  drivers::ServiceNotifier& service;
  hal::Clock& clock;
  std::uint64_t started_ns = 0;
  std::size_t visits_run = 0;
  std::string last_visit{};
  bool telemetry_on = false;
  std::uint64_t telemetry_period_ns = 5 * kNsPerS;
  std::uint64_t next_heartbeat_ns = 0;
  /// The visit running now (for Ctrl-T): set before it starts, updated by its progress check.
  struct Running {
    bool active = false;
    std::string label;
    std::size_t index = 0;  ///< Of the run (from 1).
    std::size_t count = 0;  ///< Visits the run asked for.
    std::uint64_t started_ns = 0;
    VisitProgress at{};
  } running{};
  std::array<char, 256> progress_text{};  ///< The Ctrl-T line, formatted without allocating.
};

std::string place_name(const Session& s, std::optional<std::uint32_t> id) {
  if (!id) return "none";
  const core::model::ModelRecord* m = s.ctx.mission.database().find(*id);
  return m ? std::string(m->name.view()) : printf_string("#%u", *id);
}

std::string visit_telemetry(const VisitReport& r) {
  std::uint64_t total_ns = 0;
  for (const std::uint64_t ns : r.stage_ns) total_ns += ns;
  std::string t = "visit label=" + r.label + " decision=" + std::string(to_string(r.decision));
  if (r.decision == Decision::failed || r.decision == Decision::aborted) {
    return t + " error=\"" + r.error + "\"";
  }
  t += " place=" + (r.model_name.empty() ? std::string("-") : r.model_name);
  if (r.decision == Decision::recognised) {
    t += printf_string(" x_ft=%.3f y_ft=%.3f heading_deg=%.2f data_pct=%.1f model_pct=%.1f",
                       r.pose.x_ft, r.pose.y_ft, r.pose.theta_rad * 180.0 / std::numbers::pi,
                       100.0 * r.data_fraction, 100.0 * r.model_fraction);
  }
  t += printf_string(" points=%u models=%u ms=%.1f", r.data_points, r.models, ms_of(total_ns));
  return t;
}

/// Plays one visit from the session's source into `reply` and `report`; false when there is
/// none to play (the reply then holds the error).
bool play_one(Session& s, ConsoleReply& reply, std::map<std::string, std::size_t>& decided,
              VisitReport& report) {
  std::vector<std::string> lines;
  const auto start = [&s](std::string label) {
    s.running.active = true;
    s.running.label = std::move(label);
    s.running.started_ns = s.clock.now_ns();
    s.running.at = VisitProgress{};
  };
  if (s.source.tour) {
    TourPlayer& tour = *s.source.tour;
    if (tour.done()) {
      reply.error(
          printf_string("run: all %zu visits of the tour have been played", tour.visits().size()));
      return false;
    }
    start(tour.visits()[tour.next()].label);
    TourPlayer::Played p = tour.play_next(s.ctx.mission);
    report = std::move(p.report);
    lines = std::move(p.lines);  // none for an unreadable recording: the run's error names it
  } else if (s.source.devices) {
    DeviceSet& d = *s.source.devices;
    drivers::MonotonicClock wall;
    MissionDevices devices{d.camera(), d.turntable(), d.odometry(), d.clock(), wall};
    start("live-" + std::to_string(++s.source.live_visits));
    report = s.ctx.mission.run_visit(devices, s.running.label);
    append_visit_lines(report, "", {}, lines);
  } else if (s.source.device_error) {
    reply.error("run: " + s.source.device_error->describe());
    return false;
  } else {
    reply.error("run: " + s.source.tour_error);
    return false;
  }
  s.running.active = false;
  if (report.decision != Decision::aborted) {  // an aborted visit was not made
    ++s.visits_run;
    ++decided[std::string(to_string(report.decision))];
  }
  s.last_visit = lines.empty() ? report.label : lines.front();
  (void)s.service.status(s.last_visit);
  for (const std::string& l : lines) reply.line(l);
  if (s.telemetry_on && s.console) {
    // Sent ahead of the reply: a visit's telemetry goes out as soon as the visit ends.
    s.console->send(reply.text());
    reply.clear();
    s.console->telemetry(visit_telemetry(report));
  }
  return true;
}

std::vector<ConsoleCommand> session_commands(Session& s) {
  std::vector<ConsoleCommand> c;
  c.push_back({"version", "version", "firmware version and board", 0, 0,
               [&s](std::span<const std::string_view>, ConsoleReply& r) {
                 r.ok(printf_string("marvel %s, board %s, profile %s", MARVEL_VERSION,
                                    s.board.board.name.c_str(),
                                    std::string(s.board.capacity->name).c_str()));
               }});
  c.push_back(
      {"status", "status", "what the robot is doing, its places, counters", 0, 0,
       [&s](std::span<const std::string_view>, ConsoleReply& r) {
         const Mission& m = s.ctx.mission;
         r.line(printf_string("uptime %.1f s",
                              static_cast<double>(s.clock.now_ns() - s.started_ns) / 1e9));
         if (s.source.tour) {
           r.line(printf_string("visits: %zu run; tour %s: %zu of %zu played", s.visits_run,
                                s.source.tour->directory().string().c_str(), s.source.tour->next(),
                                s.source.tour->visits().size()));
         } else if (s.source.devices) {
           r.line(printf_string("visits: %zu run from the board's devices", s.visits_run));
           for (const std::string& d : s.source.devices->descriptions()) {
             std::string l = "device ";
             l += d;
             r.line(l);
           }
         } else {
           r.line("visits: none can run: " + (s.source.device_error
                                                  ? s.source.device_error->describe()
                                                  : s.source.tour_error));
         }
         r.line(printf_string("places %zu, map connections %zu, current place %s",
                              m.database().size(), m.map().size(),
                              place_name(s, m.current_place()).c_str()));
         r.line("last visit: " + (s.last_visit.empty() ? std::string("none") : s.last_visit));
         r.line(printf_string("stage overruns %llu",
                              static_cast<unsigned long long>(s.ctx.perf.total_overruns())));
         if (s.console) {
           const ConsoleCounters& k = s.console->counters();
           r.line(
               printf_string("console: %llu lines, %llu commands, %llu errors, %llu telemetry "
                             "lines, %llu bytes sent, %llu dropped, %llu aborts",
                             static_cast<unsigned long long>(k.lines),
                             static_cast<unsigned long long>(k.commands),
                             static_cast<unsigned long long>(k.errors),
                             static_cast<unsigned long long>(k.telemetry_lines),
                             static_cast<unsigned long long>(k.bytes_sent),
                             static_cast<unsigned long long>(k.bytes_dropped),
                             static_cast<unsigned long long>(k.aborts)));
         }
         r.ok(s.telemetry_on ? printf_string("telemetry every %.0f s",
                                             static_cast<double>(s.telemetry_period_ns) / 1e9)
                             : std::string("telemetry off"));
       }});
  c.push_back({"places", "places", "the models of the database", 0, 0,
               [&s](std::span<const std::string_view>, ConsoleReply& r) {
                 const auto& db = s.ctx.mission.database();
                 for (const core::model::ModelRecord& m : db.models()) {
                   r.line(printf_string("%u %.*s: %u points, %u data sets, grid %.2f ft", m.id,
                                        static_cast<int>(m.name.size()), m.name.view().data(),
                                        m.point_count, m.data_sets, m.grid_size_ft));
                 }
                 r.ok(printf_string("%zu places", db.size()));
               }});
  c.push_back({"map", "map", "the topological map's connections", 0, 0,
               [&s](std::span<const std::string_view>, ConsoleReply& r) {
                 const auto& map = s.ctx.mission.map();
                 for (const core::model::MapEdge& e : map.edges()) {
                   r.line(printf_string("%s -> %s: %u traversals", place_name(s, e.from).c_str(),
                                        place_name(s, e.to).c_str(), e.traversals));
                 }
                 r.ok(printf_string("%zu connections", map.size()));
               }});
  c.push_back({"visits", "visits", "the recorded tour's visits (> marks the next)", 0, 0,
               [&s](std::span<const std::string_view>, ConsoleReply& r) {
                 if (!s.source.tour) {
                   r.error("visits: no recorded tour; run acquires visits from the devices");
                   return;
                 }
                 const TourPlayer& t = *s.source.tour;
                 for (std::size_t i = 0; i < t.visits().size(); ++i) {
                   r.line(printf_string("%c %3zu %s", i == t.next() ? '>' : ' ', i + 1,
                                        t.visits()[i].label.c_str()));
                 }
                 r.ok(printf_string("%zu of %zu played", t.next(), t.visits().size()));
               }});
  c.push_back(
      {"run", "run [N|all]", "run the next visit (or N, or all left): recognise, update, save", 0,
       1, [&s](std::span<const std::string_view> args, ConsoleReply& r) {
         std::size_t n = 1;
         if (!args.empty()) {
           if (args[0] == "all" && s.source.tour) {
             n = s.source.tour->visits().size() - s.source.tour->next();
             if (n == 0) n = 1;  // reports that the tour is over
           } else if (const auto v = parse_count(args[0], 1, kMaxVisitsPerRun)) {
             n = static_cast<std::size_t>(*v);
           } else {
             r.error("run: \"" + std::string(args[0]) + "\" is not a visit count (1.." +
                     std::to_string(kMaxVisitsPerRun) + (s.source.tour ? " or all)" : ")"));
             return;
           }
         }
         std::map<std::string, std::size_t> decided;
         std::size_t played = 0;
         for (std::size_t i = 0; i < n; ++i) {
           if (s.source.tour && s.source.tour->done() && played > 0) break;
           s.running.index = i + 1;
           s.running.count = n;
           VisitReport report;
           if (!play_one(s, r, decided, report)) return;
           if (report.decision == Decision::aborted) {
             r.error(printf_string(
                 "run: aborted by the operator: visit %s stopped %s; nothing of it was kept "
                 "(%zu of %zu visits ran)",
                 report.label.c_str(), report.error.c_str(), played, n));
             return;
           }
           ++played;
           // A visit that failed (a device, a stage, an unreadable recording) or whose result
           // could not be saved ends the run: the next one would most likely fail the same way.
           if (report.decision == Decision::failed || !report.error.empty()) {
             r.error(printf_string("run: visit %s %s: %s (%zu of %zu visits ran)",
                                   report.label.c_str(),
                                   report.decision == Decision::failed ? "failed" : "was not saved",
                                   report.error.c_str(), played, n));
             return;
           }
         }
         std::string summary = std::to_string(played) + (played == 1 ? " visit:" : " visits:");
         for (const auto& [name, count] : decided) {
           summary += " " + name + " " + std::to_string(count) + ";";
         }
         summary.pop_back();
         r.ok(summary);
       }});
  c.push_back({"lost", "lost", "forget the current place: the next visit tests every model", 0, 0,
               [&s](std::span<const std::string_view>, ConsoleReply& r) {
                 const std::string was = place_name(s, s.ctx.mission.current_place());
                 s.ctx.mission.set_lost();
                 r.ok("the next visit tests every model (current place was " + was + ")");
               }});
  c.push_back({"perf", "perf", "per-stage times and budget overruns", 0, 0,
               [&s](std::span<const std::string_view>, ConsoleReply& r) {
                 for (std::size_t i = 0; i < core::kStageCount; ++i) {
                   const auto stage = static_cast<core::Stage>(i);
                   const core::StageStats& st = s.ctx.perf.stats(stage);
                   std::string l =
                       printf_string("%-15s %llu runs", std::string(to_string(stage)).c_str(),
                                     static_cast<unsigned long long>(st.samples));
                   if (st.samples > 0) {
                     l += printf_string(", mean %.2f ms, min %.2f, max %.2f, last %.2f",
                                        ms_of(st.mean_ns()), ms_of(st.min_ns), ms_of(st.max_ns),
                                        ms_of(st.last_ns));
                   }
                   if (st.budget_ns > 0) {
                     l += printf_string("; budget %.1f ms, %llu overruns", ms_of(st.budget_ns),
                                        static_cast<unsigned long long>(st.overruns));
                   }
                   r.line(l);
                 }
                 r.ok(printf_string("%llu overruns",
                                    static_cast<unsigned long long>(s.ctx.perf.total_overruns())));
               }});
  c.push_back({"telemetry", "telemetry [on [SECONDS]|off]",
               "tlm lines: a status line every SECONDS (default 5) and one per visit", 0, 2,
               [&s](std::span<const std::string_view> args, ConsoleReply& r) {
                 if (args.empty()) {
                   // Report only.
                 } else if (args[0] == "off" && args.size() == 1) {
                   s.telemetry_on = false;
                 } else if (args[0] == "on") {
                   std::uint64_t period_s = 5;
                   if (args.size() == 2) {
                     const auto v = parse_count(args[1], 1, 3600);
                     if (!v) {
                       r.error("telemetry: \"" + std::string(args[1]) +
                               "\" is not a period in seconds (1..3600)");
                       return;
                     }
                     period_s = *v;
                   }
                   s.telemetry_on = true;
                   s.telemetry_period_ns = period_s * kNsPerS;
                   s.next_heartbeat_ns = s.clock.now_ns() + s.telemetry_period_ns;
                 } else {
                   r.error("telemetry: usage: telemetry [on [SECONDS]|off]");
                   return;
                 }
                 r.ok(s.telemetry_on ? printf_string("telemetry every %llu s",
                                                     static_cast<unsigned long long>(
                                                         s.telemetry_period_ns / kNsPerS))
                                     : std::string("telemetry off"));
               }});
  return c;
}

/// The `tlm progress` line that answers Ctrl-T, in the session's fixed buffer: during a visit it
/// is formatted without allocating (the visit's loop is running).
std::string_view progress_text(Session& s) {
  auto& b = s.progress_text;
  int n = 0;
  if (s.running.active) {
    const VisitProgress& p = s.running.at;
    n = std::snprintf(
        b.data(), b.size(),
        "progress state=visit label=%s run=%zu/%zu phase=%.*s view=%d/%d angle_deg=%.1f "
        "elapsed_s=%.2f",
        s.running.label.c_str(), s.running.index, s.running.count,
        static_cast<int>(to_string(p.phase).size()), to_string(p.phase).data(), p.view + 1, p.views,
        p.angle_deg, static_cast<double>(s.clock.now_ns() - s.running.started_ns) / 1e9);
  } else {
    const std::string current = place_name(s, s.ctx.mission.current_place());
    n = std::snprintf(b.data(), b.size(), "progress state=idle visits=%zu places=%zu current=%s",
                      s.visits_run, s.ctx.mission.database().size(), current.c_str());
  }
  return {b.data(), std::min(static_cast<std::size_t>(std::max(n, 0)), b.size() - 1)};
}

/// The periodic telemetry status line.
std::string heartbeat(const Session& s) {
  const Mission& m = s.ctx.mission;
  const ConsoleCounters& k = s.console->counters();
  return printf_string(
      "status uptime_s=%.1f visits=%zu places=%zu connections=%zu "
      "current=%s overruns=%llu lines=%llu errors=%llu",
      static_cast<double>(s.clock.now_ns() - s.started_ns) / 1e9, s.visits_run, m.database().size(),
      m.map().size(), place_name(s, m.current_place()).c_str(),
      static_cast<unsigned long long>(s.ctx.perf.total_overruns()),
      static_cast<unsigned long long>(k.lines), static_cast<unsigned long long>(k.errors));
}

}  // namespace

int run_console(const boards::BoardConfig& board, const ConsoleOptions& options, std::ostream& out,
                std::ostream& err) {
  VisitSource source;
  auto tour = board_tour(board, options.tour, options.max_visits);
  if (tour) {
    source.tour.emplace(board, std::move(*tour));
  } else {
    source.tour_error = tour.error();
    if (!std::holds_alternative<boards::ReplayCamera>(board.devices.camera)) {
      auto opened = open_devices(board);
      if (opened) {
        source.devices = std::move(*opened);
      } else {
        source.device_error = opened.error();
      }
    }
  }
  // With nothing to run visits with, the console still starts (status, places) and says why.
  // A CAN console shares the drives' bus when they are open, else it opens its own.
  drivers::MonotonicClock clock;
  DeviceSet own_bus;
  auto link = open_console(board, source.devices ? *source.devices : own_bus, clock);
  if (!link) {
    err << "marvel: " << link.error().describe() << '\n';
    return 2;
  }
  out.flush();  // the boot report, before a stdio console takes the descriptors

  std::ostringstream setup;
  const int code = with_mission(board, options.fresh, setup, err, [&](MissionContext& ctx) {
    drivers::ServiceNotifier none;
    drivers::ServiceNotifier& service = options.service ? *options.service : none;
    Session session{
        .board = board, .ctx = ctx, .source = source, .service = service, .clock = clock};
    session.started_ns = clock.now_ns();
    Console console(**link, clock, session_commands(session));
    session.console = &console;
    console.set_progress_text([&session] { return progress_text(session); });
    // While a visit runs, the operator can stop it (Ctrl-C) or ask where it is (Ctrl-T).
    const auto check = [&](const VisitProgress& at) {
      session.running.at = at;
      (void)service.keep_alive(clock.now_ns());
      return console.poll_while_busy();
    };
    ctx.mission.set_progress_check(check);
    std::string banner = "marvel " + std::string(MARVEL_VERSION) + " console, board " +
                         board.board.name + "; help lists the commands\r\n";
    std::istringstream lines(setup.str());
    for (std::string l; std::getline(lines, l);) banner += l + "\r\n";
    if (source.tour) {
      banner += printf_string("tour: %zu visits from %s\r\n", source.tour->visits().size(),
                              source.tour->directory().string().c_str());
    } else if (source.devices) {
      banner += "visits: from the board's devices\r\n";
      for (const std::string& d : source.devices->descriptions()) {
        banner += "device ";
        banner += d;
        banner += "\r\n";
      }
    } else {
      banner += "visits: none can run: " +
                (source.device_error ? source.device_error->describe() : source.tour_error) +
                "\r\n";
    }
    if (!console.send(banner)) return 1;
    (void)service.ready(printf_string("console ready; %zu places; visits from %s",
                                      ctx.mission.database().size(),
                                      source.tour      ? "the recorded tour"
                                      : source.devices ? "the board's devices"
                                                       : "nowhere (see status)"));
    return console.serve(kPollNs, [&] {
      (void)service.keep_alive(clock.now_ns());
      if (session.telemetry_on && clock.now_ns() >= session.next_heartbeat_ns) {
        session.next_heartbeat_ns = clock.now_ns() + session.telemetry_period_ns;
        if (!console.telemetry(heartbeat(session))) return false;
      }
      return true;
    });
  });
  return code;
}

}  // namespace marvel::firmware
