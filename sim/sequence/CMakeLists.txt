# sim/sequence: the recorded sequence format (reader, writer, PFM ground truth) and the replay
# HAL (camera, turntable, odometry over a recorded sequence). Format: docs/sequence-format.md.
marvel_library(marvel_sequence
  SOURCES
    src/file_util.cpp
    src/pfm.cpp
    src/replay_camera.cpp
    src/replay_odometry.cpp
    src/replay_session.cpp
    src/replay_turntable.cpp
    src/sequence.cpp
    src/sequence_error.cpp
    src/sequence_reader.cpp
    src/sequence_writer.cpp
  PUBLIC_DEPS marvel_hal marvel_sim marvel_imageio
  PRIVATE_DEPS marvel_config)
