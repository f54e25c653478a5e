"""Pictures of polygons, states and traces (matplotlib; floats only for drawing)."""
