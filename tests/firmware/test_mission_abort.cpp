// The mission's progress check in-process, over the recorded tour: a visit stopped before its
// floor grid or before its recognition changes nothing and saves nothing, and is played again.
#include <catch2/catch.hpp>

#include <filesystem>
#include <sstream>
#include <string>

#include "marvel/boards/board_loader.hpp"
#include "recorded_tour.hpp"
#include "tour.hpp"

namespace fs = std::filesystem;
using namespace marvel;

TEST_CASE("a visit stopped before its floor grid or its recognition keeps nothing",
          "[firmware][mission]") {
  const fs::path tour = test::recorded_tour_or_skip();
  const fs::path root = fs::temp_directory_path() / "marvel-mission-abort-test";
  fs::remove_all(root);
  fs::create_directories(root / "boards" / "host-sim");
  fs::copy_file(fs::path(MARVEL_SOURCE_DIR) / "boards" / "host-sim" / "board.toml",
                root / "boards" / "host-sim" / "board.toml");
  const fs::path saved = root / "var" / "host-sim" / "models.mdb";
  auto board = boards::load_board(root / "boards" / "host-sim");
  REQUIRE(board.has_value());
  auto visits = firmware::board_tour(*board, tour, 2);
  REQUIRE(visits.has_value());

  std::ostringstream out, err;
  const int code =
      firmware::with_mission(*board, true, out, err, [&](firmware::MissionContext& ctx) {
        firmware::TourPlayer player(*board, std::move(*visits));
        firmware::VisitPhase stop_before = firmware::VisitPhase::floor_grid;
        bool stopping = true;
        int asked = 0;
        const auto check = [&](const firmware::VisitProgress& at) {
          ++asked;
          return !(stopping && at.phase == stop_before);
        };
        ctx.mission.set_progress_check(check);
        for (const auto& [phase, where] :
             {std::pair{firmware::VisitPhase::floor_grid, "before the floor grid"},
              std::pair{firmware::VisitPhase::recognition, "before recognition"}}) {
          INFO(where);
          stop_before = phase;
          const firmware::TourPlayer::Played p = player.play_next(ctx.mission);
          CHECK(p.report.decision == firmware::Decision::aborted);
          CHECK(p.report.error == where);
          CHECK(p.report.views == 8);  // the views were acquired and processed
          CHECK(player.next() == 0);   // not made: the same visit comes next
          CHECK(ctx.mission.database().size() == 0);
          CHECK(ctx.mission.map().size() == 0);
          CHECK_FALSE(ctx.mission.current_place().has_value());
          CHECK_FALSE(fs::exists(saved));
          REQUIRE_FALSE(p.lines.empty());
          CHECK(
              p.lines.front().starts_with("visit 913/visit-01   aborted    " + std::string(where)));
        }
        CHECK(asked > 8 * 2);  // every poll of the moves, each capture and processing, both visits
        // Let through, the same visit makes the first place and saves it.
        stopping = false;
        const firmware::TourPlayer::Played made = player.play_next(ctx.mission);
        CHECK(made.report.decision == firmware::Decision::new_place);
        CHECK(made.report.label == "913/visit-01");
        CHECK(ctx.mission.database().size() == 1);
        CHECK(fs::exists(saved));
        CHECK(player.next() == 1);
        return 0;
      });
  INFO(out.str() << err.str());
  CHECK(code == 0);
  fs::remove_all(root);
}
