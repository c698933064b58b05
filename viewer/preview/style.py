"""The preview window's look, shared by its parts: window and column sizes, colours.
Plain constants; imports nothing (no imgui), so any part and the tests can read them."""

WINDOW_SIZE = (1400, 1000)  # two 512² panels side by side fit at ~470 px
CONTROLS_WIDTH = 410  # the left column: controls and readouts
ERROR_COLOUR = (1.0, 0.42, 0.36, 1.0)
DIM_COLOUR = (0.62, 0.64, 0.68, 1.0)
BACKGROUND = (0.11, 0.12, 0.13, 1.0)  # hello_imgui's dark window background
