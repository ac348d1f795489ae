// The main job as the README runs it: marvel on the host-sim board over the recorded tour. The
// board is copied into a temporary directory so the model database goes there, not into var/.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "notify_socket.hpp"
#include "recorded_tour.hpp"
#include "run_program.hpp"

namespace fs = std::filesystem;

namespace {

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("marvel runs the mission over the tour, saves the database and reloads it",
          "[firmware][main]") {
  const fs::path tour = marvel::test::recorded_tour_or_skip();
  const fs::path root = fs::temp_directory_path() / "marvel-main-job-test";
  fs::remove_all(root);
  fs::create_directories(root / "boards" / "host-sim");
  fs::copy_file(fs::path(MARVEL_SOURCE_DIR) / "boards" / "host-sim" / "board.toml",
                root / "boards" / "host-sim" / "board.toml");
  const std::string board = (root / "boards" / "host-sim").string();

  const auto first =
      marvel::test::run_program(MARVEL_EXE, {"--board", board, "--tour", tour.string(), "--fresh"});
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  // One decision line per visit, 37 in all, each with its stage times.
  const std::size_t visits = count_of(first.output, "\nvisit ");
  CHECK(visits == 37);
  CHECK(count_of(first.output, "times ms: matching") == 37);
  CHECK(first.output.find("summary: 37 visits;") != std::string::npos);
  // The first visit of every room is a new place; the tour recognises some later visits.
  CHECK(first.output.find("visit 913/visit-01   new") != std::string::npos);
  const std::size_t recognised = count_of(first.output, " recognised place-");
  CHECK(recognised >= 10);
  // Against the recordings' truth, no recognition names the wrong room.
  CHECK(first.output.find("WRONG") == std::string::npos);
  // "truth: N of M recognitions are the right room", with N == M.
  const std::size_t at = first.output.rfind("\ntruth: ");
  REQUIRE(at != std::string::npos);
  std::istringstream truth(first.output.substr(at + 8));
  std::size_t right = 0, of_all = 0;
  std::string of_word;
  truth >> right >> of_word >> of_all;
  CHECK(of_word == "of");
  CHECK(of_all == recognised);
  CHECK(right == of_all);
  // The database survives: a second run loads it (and recognises the first visits).
  const fs::path db = root / "var" / "host-sim" / "models.mdb";
  REQUIRE(fs::exists(db));
  CHECK(fs::file_size(db) > 64);
  // Run as a service (NOTIFY_SOCKET set, as systemd's Type=notify does): ready once the
  // database is loaded, each visit's line as its status, and stopping at the end.
  marvel::test::NotifySocket manager("marvel-main-notify");
  manager.collect();
  const auto second = marvel::test::run_program(
      "/usr/bin/env", {"NOTIFY_SOCKET=" + manager.name(), "WATCHDOG_USEC=1000000", MARVEL_EXE,
                       "--board", board, "--tour", tour.string(), "--visits", "3"});
  INFO(second.output);
  REQUIRE(second.exit_code == 0);
  const std::vector<std::string> told = manager.received();
  REQUIRE(told.size() >= 6);
  CHECK(told[0] == "READY=1\nSTATUS=tour of 3 visits");
  CHECK(told[1] == "WATCHDOG=1");  // the first keep-alive goes out at once
  CHECK(told[2].starts_with("STATUS=visit 913/visit-01   recognised"));
  CHECK(told.back() == "STOPPING=1");
  CHECK(second.output.find("models: 0 loaded") == std::string::npos);
  const std::size_t loaded_at = second.output.find("\nmodels: ");
  REQUIRE(loaded_at != std::string::npos);
  std::istringstream loaded(second.output.substr(loaded_at + 9));
  std::size_t models = 0;
  std::string loaded_word;
  loaded >> models >> loaded_word;
  CHECK(models >= 1);
  CHECK(loaded_word == "loaded");
  CHECK(second.output.find("visit 913/visit-01   recognised") != std::string::npos);

  // A corrupt database is reported, kept, and the mission does not start.
  {
    std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(80);
    f.put('\x5a');
  }
  const auto broken =
      marvel::test::run_program(MARVEL_EXE, {"--board", board, "--tour", tour.string()});
  INFO(broken.output);
  CHECK(broken.exit_code == 1);
  CHECK(broken.output.find("models.mdb") != std::string::npos);
  CHECK(broken.output.find("--fresh") != std::string::npos);
  CHECK(fs::exists(db));
  fs::remove_all(root);
}
