"""The one unit conversion: patterns are in centimetres, every 3D mesh in metres (y up,
the body facing +z). Convert once, at the pattern-to-mesh boundary."""

CM = 0.01  # metres per centimetre
