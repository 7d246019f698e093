"""What it looks like: bodies, segment hulls, distance field, meshing, pre-positioning, cloth."""
