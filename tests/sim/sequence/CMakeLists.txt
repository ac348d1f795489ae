# tests/sim/sequence: the recorded sequence format (round trip, atomic manifest, broken
# manifests) and the replay HAL (conformance suites, view selection, fault injection).
marvel_test(test_sim_sequence
  SOURCES
    synthetic_sequence.cpp
    test_replay.cpp
    test_sequence_format.cpp
  DEPS marvel_sequence marvel_hal_conformance marvel_imageio)
