# tests/core/stereo: placeholder
