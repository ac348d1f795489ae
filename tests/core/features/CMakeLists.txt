# tests/core/features: placeholder
