# boards: board files (boards/<name>/board.toml) and marvel_boards, which reads one into a typed,
# validated BoardConfig. toml++ stays private: no public header includes it.
marvel_library(marvel_boards
  SOURCES
    src/board_config.cpp
    src/board_error.cpp
    src/board_loader.cpp
    src/schema.cpp
  PUBLIC_DEPS marvel_core marvel_hal
  PRIVATE_DEPS marvel_drivers marvel_config)

