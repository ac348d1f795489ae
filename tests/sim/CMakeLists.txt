# Sim tests: the image I/O library on the real Middlebury PNGs, round trips and broken files.
marvel_test(test_image_io
  SOURCES
    test_image_io.cpp
    test_image_io_data.cpp
    test_image_io_errors.cpp
  DEPS marvel_imageio
  LABELS unit)
