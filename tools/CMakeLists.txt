# tools: host programs (render, stereo, eval, calibrate, console). None yet beyond set-up scripts.
