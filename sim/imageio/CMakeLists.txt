# sim/imageio: placeholder
