# Sources of the stereo module (thesis Ch. 3), added to marvel_core.
set(MARVEL_CORE_STEREO_SOURCES
  edges.cpp
  disparity_space.cpp
  matcher.cpp)
