// marvel-hil-mks-watch: what passes between the firmware and the MKS turntable drive on a CAN
// bus, read on a raw socket beside them (tests/hil/vm/mission-abort.sh). The bench's simulated
// drive obeys an emergency stop without reporting it; this shows the stop on the wire and where
// the table stood after it.
//
// Usage: marvel-hil-mks-watch --interface IF --node ID [--gear R] [--pulses-per-rev N]
//   --node            the drive's CAN id (the board's node_id, e.g. 80 = 0x50)
//   --gear            motor turns per table turn (the board's gear_ratio, 1)
//   --pulses-per-rev  pulses per motor turn of the 0xFE moves (the board's pulses_per_rev, 3200)
// It prints `mks-watch: listening on IF for node 0xID` once the socket is bound, then one line
// per homing, move, emergency stop and their replies (the position polls 0x30/0x31/0x32/0xF1
// are counted, not printed; the first position the drive sends after its reply to a stop is),
// each with the seconds since it started. At SIGTERM or SIGINT it prints the summary and exits 0:
//   mks-watch: summary: F frames; H homings, M moves (C complete), S emergency stops
//   mks-watch: stop K at T s during the move to A deg (from B deg): the table stood at P deg
//     after it, D deg short of the target; next command: home at T2 s
// ("during homing" / "while idle" when no move was running; "next command: none" when nothing
// followed). Angles are the table's, from the drive's axis (0x4000 counts per motor turn) over
// the gear ratio, relative to the zero homing sets. Exit status 2 on bad arguments or a socket
// error.
//
// Commands and replies share the drive's id; they are told apart by length and code: every
// command without parameters is 2 bytes, a move (0xF5, 0xFE) 8 bytes; status replies are 3 bytes,
// the encoder replies (0x30, 0x31) 8. The enable command and its reply (0xF3, 3 bytes each) look
// alike and are ignored.

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <optional>
#include <string>
#include <vector>

namespace {

constexpr std::uint8_t kReadCarry = 0x30;
constexpr std::uint8_t kReadAxis = 0x31;
constexpr std::uint8_t kReadSpeed = 0x32;
constexpr std::uint8_t kGoHome = 0x91;
constexpr std::uint8_t kSetZero = 0x92;
constexpr std::uint8_t kQueryStatus = 0xF1;
constexpr std::uint8_t kEnable = 0xF3;
constexpr std::uint8_t kAbsoluteAxis = 0xF5;
constexpr std::uint8_t kEmergencyStop = 0xF7;
constexpr std::uint8_t kAbsolutePulses = 0xFE;
constexpr double kAxisCountsPerRev = 16384.0;

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int /*signal*/) { g_stop = 1; }

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "marvel-hil-mks-watch: %s\n"
               "usage: marvel-hil-mks-watch --interface IF --node ID [--gear R] "
               "[--pulses-per-rev N]\n",
               why.c_str());
  std::exit(2);
}

[[noreturn]] void die_errno(const std::string& call) {
  const int e = errno;
  std::fprintf(stderr, "marvel-hil-mks-watch: %s: %s (errno %d)\n", call.c_str(), std::strerror(e),
               e);
  std::exit(2);
}

double now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) / 1e9;
}

struct Stop {
  double t = 0.0;
  std::string during;  ///< "the move to A deg (from B deg)", "homing" or empty (idle).
  std::optional<double> target_deg;
  std::optional<double> stood_deg;  ///< The first position read after it.
  std::string next;                 ///< The next command: "home at T s", "move to A deg at T s".
};

class Watch {
 public:
  Watch(std::uint16_t node, double gear, double pulses_per_rev)
      : node_(node), gear_(gear), pulses_per_rev_(pulses_per_rev), start_(now_s()) {}

  void frame(const can_frame& f) {
    ++frames_;
    if (f.len < 2) return;
    const std::uint8_t code = f.data[0];
    unsigned sum = node_;
    for (unsigned i = 0; i + 1 < f.len; ++i) sum += f.data[i];
    if ((sum & 0xFF) != f.data[f.len - 1]) {
      ++bad_checksum_;
      return;
    }
    const bool command =
        f.len == 2 || (f.len == 8 && (code == kAbsoluteAxis || code == kAbsolutePulses));
    if (code == kEnable) return;  // command and reply look alike
    if (command) {
      on_command(code, f);
    } else {
      on_reply(code, f);
    }
  }

  void summary() const {
    std::printf(
        "mks-watch: summary: %u frames; %u homings, %u moves (%u complete), %zu emergency "
        "stops; %u position polls, %u bad checksums\n",
        frames_, homings_, moves_, completes_, stops_.size(), polls_, bad_checksum_);
    for (std::size_t i = 0; i < stops_.size(); ++i) {
      const Stop& s = stops_[i];
      std::string text = "mks-watch: stop " + std::to_string(i + 1) + " at " + fixed(s.t, 2) +
                         " s " + (s.during.empty() ? "while idle" : "during " + s.during) + ": ";
      if (s.stood_deg) {
        text += "the table stood at " + fixed(*s.stood_deg, 2) + " deg after it";
        if (s.target_deg) {
          text +=
              ", " + fixed(distance(*s.stood_deg, *s.target_deg), 2) + " deg short of the target";
        }
      } else {
        text += "no position read after it";
      }
      text += "; next command: " + (s.next.empty() ? std::string("none") : s.next);
      std::printf("%s\n", text.c_str());
    }
    std::fflush(stdout);
  }

 private:
  enum class Doing { idle, homing, moving };

  static std::string fixed(double v, int decimals) {
    char b[48];
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
    return b;
  }
  static double distance(double a, double b) {
    double d = std::fmod(std::fabs(a - b), 360.0);
    return d > 180.0 ? 360.0 - d : d;
  }
  [[nodiscard]] double elapsed() const { return now_s() - start_; }
  [[nodiscard]] double axis_deg(double axis) const {
    return axis / kAxisCountsPerRev / gear_ * 360.0;
  }
  void say(const std::string& what) const {
    std::printf("mks-watch: %.3f s %s\n", elapsed(), what.c_str());
    std::fflush(stdout);
  }
  void note_next(const std::string& what) {
    if (!stops_.empty() && stops_.back().next.empty()) {
      stops_.back().next = what + " at " + fixed(elapsed(), 2) + " s";
    }
  }

  void on_command(std::uint8_t code, const can_frame& f) {
    switch (code) {
      case kReadCarry:
      case kReadAxis:
      case kReadSpeed:
      case kQueryStatus: ++polls_; return;
      case kGoHome:
        ++homings_;
        doing_ = Doing::homing;
        note_next("home");
        say("command: home (0x91)");
        return;
      case kSetZero: say("command: set zero (0x92)"); return;
      case kEmergencyStop: {
        Stop s;
        s.t = elapsed();
        if (doing_ == Doing::moving) {
          s.during = "the move to " + fixed(target_deg_, 2) + " deg (from " + fixed(from_deg_, 2) +
                     " deg)";
          s.target_deg = target_deg_;
        } else if (doing_ == Doing::homing) {
          s.during = "homing";
        }
        note_next("emergency stop");
        stops_.push_back(s);
        doing_ = Doing::idle;
        say("command: emergency stop (0xF7)" + (s.during.empty() ? "" : " during " + s.during));
        return;
      }
      case kAbsoluteAxis:
      case kAbsolutePulses: {
        std::int32_t raw = (f.data[4] << 16) | (f.data[5] << 8) | f.data[6];
        if ((raw & 0x800000) != 0) raw -= 0x1000000;
        const double counts = code == kAbsoluteAxis
                                  ? static_cast<double>(raw)
                                  : static_cast<double>(raw) * kAxisCountsPerRev / pulses_per_rev_;
        ++moves_;
        from_deg_ = last_deg_;
        target_deg_ = axis_deg(counts);
        doing_ = Doing::moving;
        note_next("move to " + fixed(target_deg_, 2) + " deg");
        say("command: move to " + fixed(target_deg_, 2) + " deg (0x" +
            (code == kAbsoluteAxis ? std::string("F5, axis ") : std::string("FE, pulses ")) +
            std::to_string(raw) + ")");
        return;
      }
      default: say("command: 0x" + hex(code)); return;
    }
  }

  void on_reply(std::uint8_t code, const can_frame& f) {
    if ((code == kReadAxis || code == kReadCarry) && f.len == 8) {
      std::int64_t v = 0;
      for (unsigned i = 1; i <= 6; ++i) v = (v << 8) | f.data[i];
      if (code == kReadAxis) {
        if ((v & (std::int64_t{1} << 47)) != 0) v -= std::int64_t{1} << 48;
      } else {  // carry int32, value uint16
        auto carry = static_cast<std::int32_t>(static_cast<std::uint32_t>(v >> 16));
        v = static_cast<std::int64_t>(carry) * 0x4000 + (v & 0xFFFF);
      }
      last_deg_ = axis_deg(static_cast<double>(v));
      if (awaiting_stop_position_) {
        awaiting_stop_position_ = false;
        stops_.back().stood_deg = last_deg_;
        say("reply: position after the stop " + fixed(last_deg_, 2) + " deg");
      }
      return;
    }
    if (f.len != 3) {
      if (code != kReadSpeed)
        say("reply: 0x" + hex(code) + " of " + std::to_string(f.len) + " bytes");
      return;
    }
    const unsigned value = f.data[1];
    switch (code) {
      case kQueryStatus: return;
      case kGoHome:
        if (value == 2) doing_ = Doing::idle;
        say("reply: home " + std::string(value == 1   ? "started"
                                         : value == 2 ? "complete"
                                                      : "failed"));
        return;
      case kAbsoluteAxis:
      case kAbsolutePulses:
        if (value == 2) {
          ++completes_;
          doing_ = Doing::idle;
        }
        if (value != 1) {
          say("reply: move " +
              std::string(value == 2 ? "complete" : "status " + std::to_string(value)));
        }
        return;
      case kEmergencyStop:
        // The drive answers in order: the next position it sends is read after the stop.
        awaiting_stop_position_ = !stops_.empty() && !stops_.back().stood_deg;
        say("reply: emergency stop " + std::string(value == 1 ? "done" : "failed"));
        return;
      case kSetZero: return;
      default: say("reply: 0x" + hex(code) + " " + std::to_string(value)); return;
    }
  }

  static std::string hex(unsigned v) {
    char b[8];
    std::snprintf(b, sizeof b, "%02X", v);
    return b;
  }

  std::uint16_t node_;
  double gear_;
  double pulses_per_rev_;
  double start_;
  unsigned frames_ = 0;
  unsigned bad_checksum_ = 0;
  unsigned homings_ = 0;
  unsigned moves_ = 0;
  unsigned completes_ = 0;
  unsigned polls_ = 0;
  Doing doing_ = Doing::idle;
  double target_deg_ = 0.0;
  double from_deg_ = 0.0;
  double last_deg_ = 0.0;
  bool awaiting_stop_position_ = false;
  std::vector<Stop> stops_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string interface;
  long node = -1;
  double gear = 1.0;
  double pulses_per_rev = 3200.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage("option " + a + " needs a value");
    const char* v = argv[++i];
    char* end = nullptr;
    if (a == "--interface") {
      interface = v;
    } else if (a == "--node") {
      node = std::strtol(v, &end, 0);
      if (end == v || *end != '\0' || node < 1 || node > 0x7FF) usage("--node: 1..0x7FF");
    } else if (a == "--gear") {
      gear = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(gear > 0.0)) usage("--gear: a positive number");
    } else if (a == "--pulses-per-rev") {
      pulses_per_rev = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(pulses_per_rev > 0.0)) {
        usage("--pulses-per-rev: a positive number");
      }
    } else {
      usage("unknown option " + a);
    }
  }
  if (interface.empty() || node < 0) usage("--interface and --node are required");

  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) die_errno("socket(PF_CAN, SOCK_RAW)");
  const can_filter filter{static_cast<canid_t>(node), CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter) < 0) {
    die_errno("setsockopt(CAN_RAW_FILTER)");
  }
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", interface.c_str());
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) die_errno("SIOCGIFINDEX " + interface);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) die_errno("bind");

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGINT, &sa, nullptr);

  Watch watch(static_cast<std::uint16_t>(node), gear, pulses_per_rev);
  std::printf("mks-watch: listening on %s for node 0x%lX (gear %g, %g pulses per motor turn)\n",
              interface.c_str(), static_cast<unsigned long>(node), gear, pulses_per_rev);
  std::fflush(stdout);
  while (g_stop == 0) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 200);
    if (r < 0 && errno != EINTR) die_errno("poll");
    if (r <= 0) continue;
    can_frame f{};
    const ssize_t n = ::read(fd, &f, sizeof f);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      if (errno == ENETDOWN) continue;  // the interface went down for a moment
      die_errno("read");
    }
    if (n != static_cast<ssize_t>(sizeof f) || (f.can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG)) != 0) {
      continue;
    }
    watch.frame(f);
  }
  watch.summary();
  ::close(fd);
  return 0;
}
