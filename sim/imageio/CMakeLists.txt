# sim/imageio: PGM and PNG reading and writing for sim, tools and tests (never linked into the
# core). libpng stays private: the public headers only use the core image views.
marvel_library(marvel_imageio
  SOURCES
    src/codec.cpp
    src/draw.cpp
    src/error.cpp
    src/pgm.cpp
    src/png.cpp
    src/read.cpp
    src/write.cpp
  PUBLIC_DEPS marvel_core
  PRIVATE_DEPS PNG::PNG)
